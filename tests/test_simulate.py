"""Running a scene (simulate.py): the trajectory against a stored reference, the summary,
the scipy cross-check methods, and bad run parameters."""

import numpy as np
import pytest

from cilia_gym import ConfigError, build_scene
from cilia_gym.simulate import simulate


def test_short_thesis_run_matches_the_stored_reference():
    """2 s of the thesis run at the default tolerance against the stored rtol 1e-6
    reference (python -m benchmarks.validation.reference thesis --t-final 2 --rtol 1e-6)."""
    from benchmarks.validation.reference import load

    reference = load("thesis", 2.0, 1e-6)
    assert reference["meta"]["check_body_max_deviation"] < 1e-6  # the reference is converged

    result = simulate("thesis", t_final=2.0, dt_out=0.05)
    body = result.diagnostics()["body"]
    distance = reference["body"][-1, 1] - reference["body"][0, 1]
    assert distance > 0.5  # it walks forward along +Y
    assert np.max(np.abs(body[:, :2] - reference["body"][:, :2])) < 1e-3 * distance


def test_the_summary_reports_rejected_steps_by_cause(thesis):
    summary = simulate(thesis, t_final=2.0, dt_out=0.5).summary()
    causes = summary["rejected_by_cause"]
    assert summary["rejected"] == sum(causes.values()) > 0
    assert causes["events"] > 0  # legs touch down in the first two seconds
    assert summary["newton_iterations"] >= summary["steps"]


@pytest.mark.parametrize("method", ["scipy-Radau", "scipy-RK45"])
def test_scipy_methods_agree_with_radau_on_a_short_cantilever_drop(method):
    """The cross-check path (implicit with our Jacobian, explicit without one) reaches the
    same tip positions as radau over 0.05 s."""
    scene = build_scene("cantilever_gravity")
    ours = simulate(scene, t_final=0.05, dt_out=0.01, rtol=1e-8, atol=1e-11)
    theirs = simulate(scene, t_final=0.05, dt_out=0.01, rtol=1e-8, atol=1e-11, method=method)
    tip, tip_ref = theirs.diagnostics()["tip"], ours.diagnostics()["tip"]
    assert np.max(np.abs(tip - tip_ref)) < 1e-8
    assert np.max(np.abs(tip_ref[-1] - tip_ref[0])) > 1e-3  # the tip did move


def test_non_positive_t_final_and_dt_out_beyond_t_final(cantilever_gravity):
    with pytest.raises(ConfigError, match="solver.t_final"):
        simulate(cantilever_gravity, t_final=0.0)
    with pytest.raises(ConfigError, match="solver.dt_out"):
        simulate(cantilever_gravity, t_final=1.0, dt_out=2.0)
