"""The command line (cilia_gym/__main__.py): outputs, exit codes and error messages."""

import json

import numpy as np
import pytest

from cilia_gym.__main__ import main


def test_simulate_writes_the_run_and_prints_its_summary(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["simulate", "thesis", "--t-final", "0.1", "--dt-out", "0.05", "--no-figures", "--out", str(out),
                 "--set", "contact.friction_depth=0.001"])
    assert code == 0
    printed = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scene"] == "thesis" and summary["t_final"] == pytest.approx(0.1)
    assert f'"steps": {summary["steps"]}' in printed
    trajectory = np.load(out / "trajectory.npz")
    assert np.allclose(trajectory["t"], [0.0, 0.05, 0.1])
    assert np.all(np.isfinite(trajectory["q"]))
    assert not list(out.glob("*.png"))  # --no-figures
    config = (out / "config.yaml").read_text()
    assert "friction_depth: 0.001" in config  # the override is recorded with the run


@pytest.mark.parametrize("argv, names", [
    (["simulate", "thesis", "--set", "leg.stiffness=1"], "leg.stiffness"),
    (["simulate", "thesis", "--set", "contact.friction_depth=-1"], "contact.friction_depth"),
    (["simulate", "no_such_scene"], "no_such_scene"),
])
def test_bad_input_exits_2_with_a_message_naming_it(argv, names, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path), "--no-figures"]) == 2
    error = capsys.readouterr().err
    assert error.startswith("error: ") and names in error
    assert not (tmp_path / "summary.json").exists()


def test_a_run_that_stops_exits_3_and_says_where(tmp_path, capsys):
    code = main(["simulate", "thesis", "--t-final", "1", "--set", "solver.max_steps=5", "--no-figures",
                 "--out", str(tmp_path)])
    assert code == 3
    error = capsys.readouterr().err
    assert error.startswith("error: simulation stopped:") and "t = " in error
    assert not (tmp_path / "summary.json").exists()
