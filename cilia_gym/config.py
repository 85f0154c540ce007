"""Typed, validated scene configuration for the cilia robot simulator.

A scene is described by a :class:`SceneConfig`, a frozen dataclass holding one
frozen section per YAML top-level key (``leg``, ``robot``, ``body``, ...).
Defaults reproduce Table 4.1 of the thesis (the Chapter 4 reference run).

Every field is declared with :func:`_param`, which records its unit, thesis
symbol, description and validation rule next to the default value; the same
metadata drives validation in ``__post_init__`` and :data:`PARAMETER_TABLE`.

Typical use::

    cfg = load_config("cantilever_gravity", ["leg.nodes=9", "solver.rtol=1e-6"])
    cfg.leg.nodes                      # 9
    cfg.override({"penalty.mode": "local"}).to_dict()
"""

from __future__ import annotations

import math
import numbers
import re
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, ClassVar, Mapping, Sequence

import yaml

__all__ = [
    "ConfigError", "SceneSection", "LegConfig", "RobotConfig", "BodyConfig",
    "SpringsConfig", "TerrainConfig", "ContactConfig", "PenaltyConfig",
    "ControllerConfig", "ActuationConfig", "GravityConfig", "LoadConfig", "ShearConfig",
    "InitialConfig", "SolverConfig", "SceneConfig", "load_config",
    "available_scenes", "PARAMETER_TABLE", "parameter_table_markdown", "CONFIG_DIR",
]

#: Directory holding the named scene files ``<name>.yaml``.
CONFIG_DIR: Path = Path(__file__).resolve().parent.parent / "configs"

# Validation rules (stored in field metadata).
POSITIVE, NONNEGATIVE, FINITE, UNIT_OPEN, ANY = "> 0", ">= 0", "finite", "0 < x < 1", "any"


class ConfigError(ValueError):
    """Invalid configuration; the message names the dotted key, value and expectation."""


def _param(default: Any, unit: str, symbol: str, doc: str, rule: str = ANY, *,
           choices: tuple[str, ...] | None = None, minimum: int | None = None,
           key: str | None = None) -> Any:
    """Declare a field: default, unit, thesis symbol, description and validation rule."""
    meta = {"unit": unit, "symbol": symbol, "doc": doc, "rule": rule,
            "choices": choices, "minimum": minimum, "key": key}
    return field(default=default, metadata=meta)


def _show(value: Any) -> str:
    return f"{value!r} ({type(value).__name__})"


def _check(key: str, value: Any, kind: type, meta: Mapping[str, Any]) -> Any:
    """Type-check ``value`` for a field of type ``kind``, apply its rule, return it coerced."""
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: expected a boolean (true/false), got {_show(value)}")
        return value
    if kind is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key}: expected a string, got {_show(value)}")
        choices = meta["choices"]
        if choices is not None and value not in choices:
            raise ConfigError(f"{key}: expected one of {', '.join(map(repr, choices))}, got {value!r}")
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise ConfigError(f"{key}: expected an integer, got {_show(value)}")
        value, minimum = int(value), meta["minimum"]
        if minimum is not None and value < minimum:
            raise ConfigError(f"{key}: expected an integer >= {minimum}, got {value!r}")
        return value
    # float field: ints are accepted and converted; bools are not numbers here.
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(f"{key}: expected a number, got {_show(value)}")
    value, rule = float(value), meta["rule"]
    ok, what = {
        POSITIVE: (value > 0, "a positive finite number"),
        NONNEGATIVE: (value >= 0, "a non-negative finite number"),
        UNIT_OPEN: (0 < value < 1, "a finite number with 0 < value < 1"),
    }.get(rule, (True, "a finite number"))
    if not (math.isfinite(value) and ok):
        raise ConfigError(f"{key}: expected {what}, got {value!r}")
    return value


class _Section:
    """Mixin for config sections: validation, YAML key mapping, dict conversion."""

    KEY: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for f in fields(self):  # type: ignore[arg-type]
            dotted = f"{self.KEY}.{f.metadata['key'] or f.name}"
            value = _check(dotted, getattr(self, f.name), type(f.default), f.metadata)
            object.__setattr__(self, f.name, value)
        self._validate()

    def _validate(self) -> None:
        """Cross-field checks; overridden by sections that need them."""

    @classmethod
    def yaml_keys(cls) -> dict[str, str]:
        """Map YAML key -> attribute name (e.g. ``lambda`` -> ``lambda_``)."""
        return {(f.metadata["key"] or f.name): f.name for f in fields(cls)}  # type: ignore[arg-type]

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> "_Section":
        """Build the section from a mapping with YAML key names; unknown keys are errors."""
        if data is None:
            data = {}
        if not isinstance(data, Mapping):
            raise ConfigError(f"{cls.KEY}: expected a mapping of keys, got {_show(data)}")
        names = cls.yaml_keys()
        for k in data:
            if k not in names:
                raise ConfigError(f"unknown key '{cls.KEY}.{k}'; valid keys for section "
                                  f"'{cls.KEY}': {', '.join(names)}")
        return cls(**{names[k]: v for k, v in data.items()})

    def to_dict(self) -> dict[str, Any]:
        """Plain dict with YAML key names."""
        return {(f.metadata["key"] or f.name): getattr(self, f.name)
                for f in fields(self)}  # type: ignore[arg-type]


@dataclass(frozen=True)
class SceneSection(_Section):
    """Scene identification (``scene``)."""
    KEY: ClassVar[str] = "scene"
    name: str = _param("thesis", "—", "—", "Scene name")
    description: str = _param("", "—", "—", "Free-text description of the scene")


@dataclass(frozen=True)
class LegConfig(_Section):
    """Filament (leg) properties (``leg``)."""
    KEY: ClassVar[str] = "leg"
    length: float = _param(1.0, "m", "ℓ", "Length of each leg", POSITIVE)
    filament_spacing: float = _param(0.05, "m", "a", "Distance between filaments", POSITIVE)
    density: float = _param(1.0, "kg/m", "ρ", "Linear mass density of each leg", POSITIVE)
    bending_rigidity: float = _param(50.0, "N m^2", "K_M", "Bending rigidity of each leg", POSITIVE)
    damping: float = _param(5.0, "N s/m^2", "ζ", "Damping coefficient", NONNEGATIVE)
    internal_damping: float = _param(0.0, "s", "c", "Kelvin-Voigt internal damping of the bending "
                                     "strains κ and r'·r'' (objective): bending moment K_M (κ + c κ̇); a mode of "
                                     "frequency ω gets the damping ratio c ω / 2 (0 = the thesis model)", NONNEGATIVE)
    nodes: int = _param(5, "—", "n", "Number of nodes per leg", minimum=2)
    base: str = _param("springs", "—", "—", "Base boundary condition",
                       choices=("springs", "clamped"))
    clamp_angle: float = _param(90.0, "deg", "ψ", "Tangent angle atan2(Y',X') of a clamped base "
                                "(90 = along +Y, horizontal); only used when base is clamped", FINITE)


@dataclass(frozen=True)
class RobotConfig(_Section):
    """Robot layout and initial shape (``robot``)."""
    KEY: ClassVar[str] = "robot"
    legs: int = _param(9, "—", "N", "Number of legs", minimum=1)
    initial_state: str = _param("thesis", "—", "—", "Initial leg configuration",
                                choices=("thesis", "metachronal", "straight"))
    phase_lag: float = _param(90.0, "deg", "—", "Phase shift between contiguous legs (initial_state metachronal)", FINITE)
    start_angle: float = _param(0.0, "deg", "—", "Basal angle of the first leg at t = 0 (metachronal, straight)", FINITE)

    def _validate(self) -> None:
        # the thesis start is Eq. 4.1's fixed angles: a lag or start angle set beside it would be ignored
        if self.initial_state != "metachronal" and self.phase_lag != 90.0:
            raise ConfigError(f"robot.phase_lag: applies to robot.initial_state 'metachronal', got {self.phase_lag!r} "
                              f"with {self.initial_state!r} (set robot.initial_state: metachronal)")
        if self.initial_state == "thesis" and self.start_angle != 0.0:
            raise ConfigError(f"robot.start_angle: robot.initial_state 'thesis' is Eq. 4.1's start (0 deg), got "
                              f"{self.start_angle!r} (set robot.initial_state: metachronal or straight)")


@dataclass(frozen=True)
class BodyConfig(_Section):
    """Robot body (``body``)."""
    KEY: ClassVar[str] = "body"
    mode: str = _param("free", "—", "—", "Body dynamics", choices=("free", "clamped", "none"))
    mass: float = _param(0.01, "kg", "m", "Mass of the robot's body", POSITIVE)
    thickness: float = _param(1.0, "m", "τ_T", "Thickness of the robot's body", POSITIVE)
    clearance: float = _param(0.2, "m", "τ_C", "Clearance of the robot's body", POSITIVE)


@dataclass(frozen=True)
class SpringsConfig(_Section):
    """Basal springs coupling legs to the body (``springs``)."""
    KEY: ClassVar[str] = "springs"
    alpha: float = _param(500.0, "N/m", "α", "Spring constant of S_α springs", POSITIVE)
    alpha_length: float = _param(1.0, "m", "L_α", "Initial length of S_α springs", POSITIVE)
    beta: float = _param(500.0, "N/m", "β", "Spring constant of S_β springs", POSITIVE)
    beta_length: float = _param(0.5, "m", "L_β", "Initial length of S_β springs", POSITIVE)
    torsion: float = _param(0.0, "N m/rad", "k_t", "Stiffness of torsion springs between neighbouring legs' "
                            "basal angles, E = k_t (1 - cos(ψ_i - ψ_{i+1} - φ_t)) (not in the thesis; 0 = the "
                            "thesis model, see physics/torsion.py)", NONNEGATIVE)
    torsion_lag: float = _param(90.0, "deg", "φ_t", "Rest value of ψ_i(0) - ψ_{i+1}(0) of the torsion springs "
                                "(90 = the thesis initial state's lag, robot.phase_lag)", FINITE)


@dataclass(frozen=True)
class TerrainConfig(_Section):
    """Flat terrain (``terrain``)."""
    KEY: ClassVar[str] = "terrain"
    enabled: bool = _param(True, "—", "—", "Whether the terrain exists")
    x: float = _param(1.0, "m", "X_terr", "Distance between the basis vector ĵ and the terrain", FINITE)


@dataclass(frozen=True)
class ContactConfig(_Section):
    """Penalty contact with the terrain (``contact``)."""
    KEY: ClassVar[str] = "contact"
    epsilon: float = _param(1000.0, "N/m", "ε", "Penalty constant on the normal force", POSITIVE)
    nu: float = _param(200.0, "N s/m", "ν", "Penalty constant on the frictional force", NONNEGATIVE)
    friction_depth: float = _param(0.0, "m", "—", "Depth over which the tip friction ramps in (0 = the "
                                   "thesis' step at the surface; a deviation, see physics/contact.py)",
                                   NONNEGATIVE)
    body: bool = _param(True, "—", "—", "Body/terrain contact at P1/P2")


@dataclass(frozen=True)
class PenaltyConfig(_Section):
    """Penalty system enforcing filament inextensibility (``penalty``)."""
    KEY: ClassVar[str] = "penalty"
    lambda_: float = _param(1e4, "—", "λ", "Penalty constant of the inextensibility constraint",
                            POSITIVE, key="lambda")
    eta: float = _param(175.0, "—", "η", "Natural frequency of the penalty system", POSITIVE)
    mu: float = _param(50.0, "—", "μ", "Damping ratio of the penalty system", NONNEGATIVE)
    mode: str = _param("global", "—", "—", "Penalty formulation", choices=("global", "local"))


@dataclass(frozen=True)
class ControllerConfig(_Section):
    """Basal moment controller (``controller``)."""
    KEY: ClassVar[str] = "controller"
    mode: str = _param("p_law", "—", "—", "Controller type", choices=("p_law", "none"))
    omega: float = _param(0.5, "rad/s", "ω", "Frequency of rotation of the legs", FINITE)
    kp: float = _param(500.0, "N m s", "K_p", "Proportional gain of the basal moment", POSITIVE)


@dataclass(frozen=True)
class ActuationConfig(_Section):
    """How base moments act on the robot (``actuation``)."""
    KEY: ClassVar[str] = "actuation"
    reaction_on_body: bool = _param(False, "—", "—", "The reaction -M0 of every base moment (given or "
                                    "P-law) turns the body (a motor mounted in the body); false = the thesis "
                                    "model, where M0 acts on the leg only (Eqs. 3.25, 3.44-3.48)")


@dataclass(frozen=True)
class GravityConfig(_Section):
    """Gravity along +X (``gravity``)."""
    KEY: ClassVar[str] = "gravity"
    g: float = _param(9.81, "m/s^2", "g", "Acceleration due to gravity (0 disables it)", NONNEGATIVE)


@dataclass(frozen=True)
class LoadConfig(_Section):
    """External loads (``load``)."""
    KEY: ClassVar[str] = "load"
    tip_force: float = _param(0.0, "N", "P", "Dead tip load perpendicular to the undeformed leg", FINITE)


@dataclass(frozen=True)
class ShearConfig(_Section):
    """Internal (active) shear forcing (``shear``)."""
    KEY: ClassVar[str] = "shear"
    enabled: bool = _param(False, "—", "—", "Whether internal shear forcing is applied")
    density: float = _param(0.0, "N/m", "f", "Uniform internal shear force density", FINITE)


@dataclass(frozen=True)
class InitialConfig(_Section):
    """Initial-condition tweaks (``initial``)."""
    KEY: ClassVar[str] = "initial"
    perturbation: float = _param(0.0, "m", "—", "Initial transverse tip displacement "
                                 "(free-vibration scene)", FINITE)


#: ``solver.method`` values: the project's Radau and scipy's solve_ivp methods (simulate.py)
SOLVER_METHODS = ("radau", "scipy-Radau", "scipy-BDF", "scipy-LSODA", "scipy-RK45")


@dataclass(frozen=True)
class SolverConfig(_Section):
    """Time integration (``solver``)."""
    KEY: ClassVar[str] = "solver"
    method: str = _param("radau", "—", "—", "Integrator",
                         choices=SOLVER_METHODS)
    rtol: float = _param(1e-4, "—", "—", "Relative tolerance", UNIT_OPEN)
    atol: float = _param(1e-7, "—", "—", "Absolute tolerance", POSITIVE)
    t_final: float = _param(50.0, "s", "t_f", "Integration time", POSITIVE)
    dt_out: float = _param(0.05, "s", "—", "Output sampling interval (<= t_final)", POSITIVE)
    max_steps: int = _param(1_000_000, "—", "—", "Maximum number of integrator steps", minimum=1)
    contact_tolerance: float = _param(1e-5, "m", "—", "Hysteresis of contact switching: a held contact "
                                      "set switches once a gap is this far on the other side", POSITIVE)

    def _validate(self) -> None:
        if self.dt_out > self.t_final:
            raise ConfigError(f"solver.dt_out: expected a value <= solver.t_final "
                              f"({self.t_final!r}), got {self.dt_out!r}")


@dataclass(frozen=True)
class SceneConfig:
    """Complete, validated scene: one frozen section per YAML top-level key."""
    scene: SceneSection = field(default_factory=SceneSection)
    leg: LegConfig = field(default_factory=LegConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    body: BodyConfig = field(default_factory=BodyConfig)
    springs: SpringsConfig = field(default_factory=SpringsConfig)
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    penalty: PenaltyConfig = field(default_factory=PenaltyConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    actuation: ActuationConfig = field(default_factory=ActuationConfig)
    gravity: GravityConfig = field(default_factory=GravityConfig)
    load: LoadConfig = field(default_factory=LoadConfig)
    shear: ShearConfig = field(default_factory=ShearConfig)
    initial: InitialConfig = field(default_factory=InitialConfig)
    solver: SolverConfig = field(default_factory=SolverConfig)

    def __post_init__(self) -> None:
        for f in fields(self):
            cls, value = _SECTIONS[f.name], getattr(self, f.name)
            if isinstance(value, Mapping):
                object.__setattr__(self, f.name, cls.from_dict(value))
            elif not isinstance(value, cls):
                raise ConfigError(f"{f.name}: expected {cls.__name__} or a mapping, got {_show(value)}")

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Nested plain dict with YAML key names; ``load_config(cfg.to_dict()) == cfg``."""
        return {f.name: getattr(self, f.name).to_dict() for f in fields(self)}

    def to_yaml(self) -> str:
        """YAML text of :meth:`to_dict` (loadable with :func:`load_config`)."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False, allow_unicode=True)

    def get(self, dotted: str) -> Any:
        """Value of a dotted key such as ``"penalty.lambda"``."""
        section, name = _resolve_key(dotted)
        return getattr(getattr(self, section), name)

    def override(self, overrides: Mapping[str, Any] | Sequence[str]) -> "SceneConfig":
        """New validated config with dotted-key overrides (mapping or ``"key=value"`` strings).

        String values for non-string fields are parsed as YAML scalars, so
        ``"100"`` -> 100, ``"1e-6"`` -> 1e-06 and ``"true"`` -> True.
        """
        data = self.to_dict()
        for dotted, value in _normalise_overrides(overrides).items():
            section, name = _resolve_key(dotted)
            kind = type(_FIELDS[section][name].default)
            if isinstance(value, str) and kind is not str:
                value = _parse_scalar(value)
            data[section][dotted.split(".", 1)[1]] = value
        return _from_nested(data)


_SECTIONS: dict[str, type[_Section]] = {f.name: f.default_factory for f in fields(SceneConfig)}  # type: ignore[misc]
_FIELDS = {s: {f.name: f for f in fields(cls)} for s, cls in _SECTIONS.items()}  # type: ignore[arg-type]


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e-6`` (no dot) as a float, unlike plain YAML 1.1."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def _parse_scalar(text: str) -> Any:
    """Parse a CLI-style value as YAML; numeric-looking strings YAML misses become floats."""
    try:
        value = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError:
        return text
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def _resolve_key(dotted: str) -> tuple[str, str]:
    """Split ``"section.key"`` (YAML names) into ``(section, attribute name)``."""
    if not isinstance(dotted, str) or "." not in dotted:
        raise ConfigError(f"override key {dotted!r}: expected 'section.key', "
                          f"with sections: {', '.join(_SECTIONS)}")
    section, key = dotted.split(".", 1)
    if section not in _SECTIONS:
        raise ConfigError(f"unknown section '{section}' (in key '{dotted}'); "
                          f"valid sections: {', '.join(_SECTIONS)}")
    names = _SECTIONS[section].yaml_keys()
    if key not in names:
        raise ConfigError(f"unknown key '{dotted}'; valid keys for section "
                          f"'{section}': {', '.join(names)}")
    return section, names[key]


def _normalise_overrides(overrides: Mapping[str, Any] | Sequence[str] | str | None) -> dict[str, Any]:
    if overrides is None:
        return {}
    if isinstance(overrides, Mapping):
        return dict(overrides)
    if isinstance(overrides, str):
        overrides = [overrides]
    result: dict[str, Any] = {}
    for item in overrides:
        if not isinstance(item, str) or "=" not in item:
            raise ConfigError(f"override {item!r}: expected a 'section.key=value' string")
        key, value = item.split("=", 1)
        result[key.strip()] = value.strip()
    return result


def _from_nested(data: Mapping[str, Any] | None) -> SceneConfig:
    """Build a :class:`SceneConfig` from nested sections with YAML key names."""
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"config: expected a mapping of sections, got {_show(data)}")
    for section in data:
        if section not in _SECTIONS:
            raise ConfigError(f"unknown section '{section}'; valid sections: {', '.join(_SECTIONS)}")
    return SceneConfig(**{s: _SECTIONS[s].from_dict(v) for s, v in data.items()})  # type: ignore[arg-type]


def available_scenes() -> list[str]:
    """Names of the scene files in :data:`CONFIG_DIR` (without ``.yaml``)."""
    return sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))


def _read_yaml(path: Path) -> Any:
    try:
        return yaml.load(path.read_text(encoding="utf-8"), Loader=_Loader)
    except OSError as exc:
        raise ConfigError(f"cannot read config file {str(path)!r}: {exc}") from exc
    except yaml.YAMLError as exc:
        raise ConfigError(f"invalid YAML in {str(path)!r}: {exc}") from exc


def load_config(name_or_path: str | Path | Mapping[str, Any] | SceneConfig | None = None,
                overrides: Mapping[str, Any] | Sequence[str] | None = None) -> SceneConfig:
    """Load and validate a scene, then apply dotted-key ``overrides``.

    ``name_or_path`` is a scene name (no ``/``, no ``.yaml`` suffix: looked up as
    ``configs/<name>.yaml``), a path to a YAML file, a nested dict of sections,
    an existing :class:`SceneConfig`, or ``None`` for all defaults.
    """
    if isinstance(name_or_path, SceneConfig):
        config = name_or_path
    elif isinstance(name_or_path, (str, Path)):
        text = str(name_or_path)
        is_name = isinstance(name_or_path, str) and "/" not in text and not text.endswith((".yaml", ".yml"))
        path = CONFIG_DIR / f"{text}.yaml" if is_name else Path(name_or_path)
        if is_name and not path.is_file():
            raise ConfigError(f"unknown scene {text!r}; available scenes: "
                              f"{', '.join(available_scenes()) or '(none)'}")
        try:
            config = _from_nested(_read_yaml(path))
        except ConfigError as exc:
            raise ConfigError(f"{exc} (while loading {str(path)!r})") from exc
    else:
        config = _from_nested(name_or_path)
    return config.override(overrides) if overrides else config


def _rule_text(f: Any) -> str:
    meta, kind = f.metadata, type(f.default)
    if meta["choices"]:
        return ", ".join(meta["choices"])
    if kind is bool:
        return "true, false"
    if kind is int:
        return f">= {meta['minimum']}" if meta["minimum"] is not None else "integer"
    if kind is str:
        return "text"
    return meta["rule"] if meta["rule"] != ANY else "finite"


#: ``(dotted_key, unit, default, thesis_symbol, description)`` for every key.
PARAMETER_TABLE: list[tuple[str, str, Any, str, str]] = [
    (f"{s}.{f.metadata['key'] or f.name}", f.metadata["unit"], f.default,
     f.metadata["symbol"], f.metadata["doc"])
    for s, cls in _SECTIONS.items() for f in fields(cls)  # type: ignore[arg-type]
]


def parameter_table_markdown() -> str:
    """Markdown table of all parameters (key, symbol, default, unit, allowed, description)."""
    def fmt(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return f"{v:g}"
        if isinstance(v, str):
            return f"`{v}`" if v else '`""`'
        return str(v)

    def sym(s: str) -> str:
        return re.sub(r"_(\w+)", r"<sub>\1</sub>", s)

    rules = {f"{s}.{f.metadata['key'] or f.name}": _rule_text(f)
             for s, cls in _SECTIONS.items() for f in fields(cls)}  # type: ignore[arg-type]
    lines = ["| Key | Symbol | Default | Unit | Allowed | Description |",
             "|---|---|---|---|---|---|"]
    for key, unit, default, symbol, doc in PARAMETER_TABLE:
        lines.append(f"| `{key}` | {sym(symbol)} | {fmt(default)} | {unit} | {rules[key]} | {doc} |")
    return "\n".join(lines) + "\n"
