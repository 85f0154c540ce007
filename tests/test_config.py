"""Tests for cilia_gym.config: defaults, scene files, overrides and validation."""

from __future__ import annotations

import dataclasses
import math

import pytest
import yaml

from cilia_gym.config import (
    CONFIG_DIR,
    PARAMETER_TABLE,
    ConfigError,
    LegConfig,
    SceneConfig,
    SolverConfig,
    available_scenes,
    load_config,
    parameter_table_markdown,
)

# Table 4.1 of the thesis, as dotted keys.
TABLE_4_1 = {
    "leg.length": 1.0,
    "leg.filament_spacing": 0.05,
    "leg.density": 1.0,
    "leg.bending_rigidity": 50.0,
    "body.mass": 0.01,
    "gravity.g": 9.81,
    "leg.damping": 5.0,
    "solver.t_final": 50.0,
    "robot.legs": 9,
    "leg.nodes": 5,
    "springs.alpha": 500.0,
    "springs.alpha_length": 1.0,
    "springs.beta": 500.0,
    "springs.beta_length": 0.5,
    "body.thickness": 1.0,
    "body.clearance": 0.2,
    "terrain.x": 1.0,
    "controller.omega": 0.5,
    "controller.kp": 500.0,
    "contact.epsilon": 1000.0,
    "contact.nu": 200.0,
    "penalty.lambda": 1e4,
    "penalty.eta": 175.0,
    "penalty.mu": 50.0,
}

SCENES = ["thesis", "cantilever_gravity", "cantilever_tip_load", "free_vibration", "internally_driven"]

CANTILEVER = {
    "robot.legs": 1, "leg.base": "clamped", "leg.clamp_angle": 90.0,
    "robot.initial_state": "straight", "body.mode": "none", "terrain.enabled": False,
    "contact.body": False, "controller.mode": "none",
}

# Expected non-default values per scene file.
SCENE_VALUES = {
    "thesis": {"solver.dt_out": 0.05, "solver.rtol": 1e-2, "solver.atol": 1e-2, "robot.legs": 9, "body.mode": "free"},
    "cantilever_gravity": {**CANTILEVER, "gravity.g": 9.81, "solver.t_final": 2.0, "solver.dt_out": 0.01},
    "cantilever_tip_load": {**CANTILEVER, "gravity.g": 0.0, "load.tip_force": 50.0,
                            "solver.t_final": 5.0, "solver.dt_out": 0.05},
    "free_vibration": {**CANTILEVER, "leg.damping": 0.0, "gravity.g": 0.0,
                       "initial.perturbation": 0.01, "solver.t_final": 2.0, "solver.dt_out": 0.002},
    "internally_driven": {**CANTILEVER, "gravity.g": 0.0, "shear.enabled": True,
                          "shear.density": 100.0, "solver.t_final": 5.0, "solver.dt_out": 0.05},
}


def test_defaults_match_table_4_1() -> None:
    cfg = SceneConfig()
    for key, value in TABLE_4_1.items():
        got = cfg.get(key)
        assert got == value and type(got) is type(value), (key, got)
    assert cfg.penalty.lambda_ == 1e4
    assert cfg == load_config() == load_config(None) == load_config({})


def test_scene_files_present() -> None:
    assert set(SCENES) <= set(available_scenes())


@pytest.mark.parametrize("name", SCENES)
def test_each_scene_loads_with_expected_values(name: str) -> None:
    cfg = load_config(name)
    assert cfg.scene.name == name
    assert cfg.scene.description
    for key, value in SCENE_VALUES[name].items():
        assert cfg.get(key) == value, (name, key)
    # Everything not listed (besides scene metadata) keeps its default.
    defaults, listed = SceneConfig().to_dict(), set(SCENE_VALUES[name])
    for section, values in cfg.to_dict().items():
        if section == "scene":
            continue
        for key, value in values.items():
            if f"{section}.{key}" not in listed:
                assert value == defaults[section][key], (name, section, key)


@pytest.mark.parametrize("name", SCENES)
def test_name_and_path_loading_equivalent(name: str) -> None:
    path = CONFIG_DIR / f"{name}.yaml"
    assert load_config(name) == load_config(path) == load_config(str(path))


def test_unknown_scene_name_lists_available() -> None:
    with pytest.raises(ConfigError) as exc:
        load_config("no_such_scene")
    assert "no_such_scene" in str(exc.value)
    assert "cantilever_gravity" in str(exc.value)


def test_path_outside_configs(tmp_path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text("leg:\n  nodes: 7\nsolver:\n  atol: 1e-9\n")
    cfg = load_config(path)
    assert cfg.leg.nodes == 7
    assert cfg.solver.atol == 1e-9 and isinstance(cfg.solver.atol, float)


def test_overrides_from_mapping() -> None:
    cfg = load_config("thesis", {"leg.bending_rigidity": 100, "penalty.mode": "local",
                                 "penalty.lambda": 2e4})
    assert cfg.leg.bending_rigidity == 100.0 and isinstance(cfg.leg.bending_rigidity, float)
    assert cfg.penalty.mode == "local"
    assert cfg.penalty.lambda_ == 2e4
    assert cfg.leg.nodes == 5  # untouched


def test_overrides_from_strings() -> None:
    cfg = load_config("cantilever_gravity", ["leg.bending_rigidity=100", "penalty.mode=local",
                                             "solver.rtol=1e-6", "leg.nodes=9",
                                             "terrain.enabled=true", "scene.name=yes"])
    assert cfg.leg.bending_rigidity == 100.0
    assert cfg.penalty.mode == "local"
    assert isinstance(cfg.solver.rtol, float) and cfg.solver.rtol == 1e-6
    assert cfg.leg.nodes == 9 and isinstance(cfg.leg.nodes, int)
    assert cfg.terrain.enabled is True
    assert cfg.scene.name == "yes"  # string fields keep the raw text
    assert cfg.robot.legs == 1  # from the file


def test_override_method_returns_new_config() -> None:
    base = load_config("thesis")
    new = base.override({"leg.nodes": 9})
    assert new.leg.nodes == 9 and base.leg.nodes == 5
    assert new.override(["leg.nodes=5"]) == base


def _expect_error(overrides, *fragments: str) -> str:
    with pytest.raises(ConfigError) as exc:
        load_config("thesis", overrides)
    message = str(exc.value)
    for fragment in fragments:
        assert fragment in message, (fragment, message)
    return message


def test_unknown_key() -> None:
    message = _expect_error({"leg.lenght": 1.0}, "leg.lenght", "length", "bending_rigidity")
    assert "valid keys" in message


def test_unknown_section() -> None:
    _expect_error({"legs.length": 1.0}, "legs", "leg", "solver")
    with pytest.raises(ConfigError, match="bogus"):
        load_config({"bogus": {"x": 1}})


def test_unknown_key_in_file(tmp_path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("leg:\n  colour: red\n")
    with pytest.raises(ConfigError, match=r"leg\.colour"):
        load_config(path)


@pytest.mark.parametrize("key, value, shown", [
    ("leg.length", "abc", "'abc'"),
    ("leg.nodes", 5.5, "5.5"),
    ("leg.nodes", 5.0, "5.0"),
    ("robot.legs", "nine", "'nine'"),
    ("terrain.enabled", 1, "1"),
    ("penalty.mode", 3, "3"),
    ("solver.t_final", [1, 2], "[1, 2]"),
])
def test_wrong_type(key: str, value, shown: str) -> None:
    _expect_error({key: value}, key, shown)


@pytest.mark.parametrize("key", ["leg.length", "body.mass", "solver.max_steps", "gravity.g"])
def test_bool_for_number(key: str) -> None:
    _expect_error({key: True}, key, "True")


def test_negative_length() -> None:
    message = _expect_error({"leg.length": -1.0}, "leg.length", "-1.0", "positive")
    assert message.startswith("leg.length: expected a positive finite number, got -1.0")
    with pytest.raises(ConfigError, match=r"leg\.length.*-1\.0"):
        LegConfig(length=-1.0)


@pytest.mark.parametrize("key, value", [
    ("leg.filament_spacing", 0.0), ("leg.damping", -0.1), ("contact.nu", -1.0),
    ("penalty.mu", -5.0), ("gravity.g", -9.81), ("solver.rtol", 1.0), ("solver.atol", 0.0),
    ("controller.kp", -500.0), ("springs.beta_length", 0.0),
])
def test_out_of_range(key: str, value: float) -> None:
    _expect_error({key: value}, key, repr(value))


def test_zero_allowed_where_nonnegative() -> None:
    cfg = load_config(None, {"leg.damping": 0, "gravity.g": 0, "contact.nu": 0, "controller.omega": -1})
    assert cfg.leg.damping == 0.0 and cfg.gravity.g == 0.0 and cfg.controller.omega == -1.0


def test_nodes_one() -> None:
    _expect_error({"leg.nodes": 1}, "leg.nodes", "1", ">= 2")
    _expect_error(["robot.legs=0"], "robot.legs", "0", ">= 1")


@pytest.mark.parametrize("key, value", [
    ("leg.base", "hinged"), ("penalty.mode", "Local"), ("solver.method", "rk45"),
    ("body.mode", "fixed"), ("controller.mode", "pid"), ("robot.initial_state", "curled"),
])
def test_bad_enum(key: str, value: str) -> None:
    _expect_error({key: value}, key, repr(value), "expected one of")


def test_dt_out_greater_than_t_final() -> None:
    _expect_error({"solver.t_final": 1.0, "solver.dt_out": 2.0},
                  "solver.dt_out", "2.0", "solver.t_final")
    with pytest.raises(ConfigError, match=r"solver\.dt_out"):
        SolverConfig(t_final=0.01, dt_out=0.05)


@pytest.mark.parametrize("value", [float("nan"), "nan", float("inf"), "-.inf"])
def test_non_finite(value) -> None:
    message = _expect_error({"leg.bending_rigidity": value}, "leg.bending_rigidity",
                            "expected a positive finite number")
    assert "nan" in message or "inf" in message


def test_nan_in_finite_field() -> None:
    _expect_error({"terrain.x": float("nan")}, "terrain.x", "nan")


def test_bad_override_syntax() -> None:
    _expect_error(["leg.length"], "leg.length")
    _expect_error({"length": 1.0}, "length", "section.key")


def test_configs_are_frozen() -> None:
    cfg = load_config("thesis")
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.leg.length = 2.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.leg = LegConfig()  # type: ignore[misc]


@pytest.mark.parametrize("name", SCENES)
def test_to_dict_round_trip(name: str) -> None:
    cfg = load_config(name)
    data = cfg.to_dict()
    assert "lambda" in data["penalty"] and "lambda_" not in data["penalty"]
    assert load_config(data) == cfg
    assert load_config(yaml.safe_load(cfg.to_yaml())) == cfg
    assert load_config(cfg) == cfg


def test_parameter_table_covers_every_key() -> None:
    keys = [row[0] for row in PARAMETER_TABLE]
    expected = [f"{s}.{k}" for s, section in SceneConfig().to_dict().items() for k in section]
    assert keys == expected
    defaults = SceneConfig()
    for key, unit, default, symbol, description in PARAMETER_TABLE:
        assert default == defaults.get(key) or (isinstance(default, float) and math.isnan(default))
        assert unit and symbol and description
    markdown = parameter_table_markdown()
    assert markdown.count("\n") == len(PARAMETER_TABLE) + 2
    assert "`penalty.lambda`" in markdown and "K<sub>M</sub>" in markdown


def test_every_solver_method_has_an_integrator():
    from cilia_gym.config import SOLVER_METHODS
    from cilia_gym.simulate import SCIPY_METHODS

    assert set(SOLVER_METHODS) == {"radau", *SCIPY_METHODS}


def test_a_lag_or_start_angle_the_initial_state_would_ignore_is_an_error() -> None:
    _expect_error({"robot.phase_lag": 45.0}, "robot.phase_lag", "'thesis'", "metachronal")
    _expect_error({"robot.initial_state": "straight", "robot.phase_lag": 45.0}, "robot.phase_lag", "'straight'")
    _expect_error({"robot.start_angle": 30.0}, "robot.start_angle", "Eq. 4.1")
    cfg = load_config("thesis", {"robot.initial_state": "metachronal", "robot.phase_lag": 45.0, "robot.start_angle": 30.0})
    assert (cfg.robot.phase_lag, cfg.robot.start_angle) == (45.0, 30.0)
    assert load_config("thesis", {"robot.initial_state": "straight", "robot.start_angle": 30.0}).robot.start_angle == 30.0
