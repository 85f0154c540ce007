"""Fast cases of the stability suite (benchmarks/validation/stability.py; the full sweep is a benchmark).

Each test runs one case through ``benchmarks.validation.stability.run_case`` (bounded wall time and
steps, diagnostics sampled every 1 ms) and asserts on the recorded quantities. Bounds, at
the thesis tolerance rtol = atol = 1e-2 unless a scene sets its own:

* ``max |V| < 1e-3``: the thesis measure int (|r'|^2 - 1) ds of a 1 m leg, i.e. the leg
  length is kept within 0.05 %; the Table 4.1 run reaches ~2e-4 at this tolerance.
* ``max stretch < 0.1``: twice the 5.3 % local stretch | |r'| - 1 | of the Table 4.1 run
  (the global penalty constrains only the integral of the stretch, Eq. 3.40).
* penetration bounds from the static estimate weight / (legs in contact x epsilon).
"""

import dataclasses

import numpy as np
import pytest

from benchmarks.validation.stability import (
    Case, build_case_scene, chattering_cases, extreme_cases, run_case, warm_up, with_moments,
)
from cilia_gym.solver import RadauSolver, SimulationDiverged

WALL = 60.0  # per case; every case here takes ~1 s


@pytest.fixture(scope="module", autouse=True)
def compiled():
    warm_up()


def named(cases, name, t_final):
    """The suite's case ``name`` over a shorter horizon."""
    return dataclasses.replace(next(c for c in cases if c.name == name), t_final=t_final)


def assert_clean(r, *, v_bound=1e-3, stretch_bound=0.1):
    assert r["status"] == "finished", r.get("cause")
    assert not r["non_finite"] and r["final_state_finite"]
    assert r["max_abs_V"] < v_bound
    if stretch_bound is not None:
        assert r["max_stretch"] < stretch_bound


@pytest.mark.parametrize("overrides", [
    {"penalty.lambda": 1e6},  # 100 x the thesis penalty
    {"body.mass": 1e-4},  # 1/100 of the thesis body mass
    {"leg.nodes": 2},  # one element per leg
    {"robot.legs": 1, "robot.initial_state": "metachronal"},  # N = 1 (2 s: before the body lands)
])
def test_stiffer_lighter_and_smaller_robots_finish(overrides):
    assert_clean(run_case(Case("t", "t", overrides=overrides), t_final=2.0, wall_limit=WALL))


def test_stiff_contact_keeps_penetration_at_the_static_estimate():
    """epsilon = 1e5: the weight (9 legs x 9.81 N) on three tips gives 3e-4 m statically;
    the thesis epsilon 1e3 run peaks at 2.7 x its static depth, so allow 10 x."""
    r = run_case(Case("t", "t", overrides={"contact.epsilon": 1e5}), t_final=2.0, wall_limit=WALL)
    assert_clean(r)
    static = 9 * 9.81 / (3 * 1e5)
    assert 0 < r["max_tip_penetration"] < 10 * static


def test_soft_legs_stay_finite():
    """K_M = 0.5 (1/100): finishes and keeps the global measure; the local stretch is not
    bounded (a floppy leg folds; the global penalty constrains only int |r'|^2 - 1)."""
    r = run_case(Case("t", "t", overrides={"leg.bending_rigidity": 0.5}), t_final=1.0, wall_limit=WALL)
    assert_clean(r, stretch_bound=None)


def test_ten_percent_initial_penetration_recovers():
    """Tips start 0.1 m inside the terrain; after 2 s they are back above the deepest
    penetration of the Table 4.1 run (0.081 m) and the run never got worse than the start."""
    r = run_case(named(extreme_cases(), "initial penetration 10%", 2.0), wall_limit=WALL)
    assert_clean(r, stretch_bound=0.2)
    assert r["max_tip_penetration"] == pytest.approx(0.1, abs=1e-9)  # the start is the worst
    assert r["final_tip_penetration"] < 0.081


@pytest.mark.slow
def test_straight_cantilever_under_max_shear_conserves_its_energy_balance():
    r = run_case(named(extreme_cases(), "cantilever shear 500 N/m (straight)", 1.0), wall_limit=WALL)
    assert_clean(r, v_bound=1e-6, stretch_bound=0.02)
    assert r["energy_error_rel"] < 1e-3  # rtol 1e-4 scene


def test_robot_with_straight_legs_under_max_shear_starts_cleanly():
    r = run_case(named(extreme_cases(), "max shear 500 N/m, straight legs", 0.3), wall_limit=WALL)
    assert_clean(r)


def test_conservative_robot_conserves_energy():
    """No damping, friction, mu or actuation, rtol 1e-6: E - E0 stays at the 1e-6 level of
    the energy that changes form (the balance measure itself is then checked too)."""
    r = run_case(named(extreme_cases(), "thesis conservative, no terrain", 0.05), wall_limit=WALL)
    assert_clean(r, v_bound=1e-2)
    assert r["kinetic_change"] > 1.0  # energy really changes form
    assert r["energy_error_rel"] < 1e-6


def test_grazing_tip_chattering_terminates_in_bounded_steps():
    """A clamped leg's tip exactly on the terrain line, released from a transverse
    perturbation (undamped, frictionless): the tip grazes the line twice a period."""
    r = run_case(named(chattering_cases(), "tip on terrain, grazing, no friction", 0.5), wall_limit=WALL)
    assert_clean(r, stretch_bound=0.01)
    assert r["contact_switches"] > 0  # it really touches
    assert r["steps"] < 20_000 and r["contact_switches"] < 500
    assert r["max_tip_penetration"] < 1e-3
    assert r["energy_error_rel"] < 1e-5  # conservative, rtol 1e-4


def test_tips_resting_exactly_on_the_terrain_do_not_chatter():
    """The thesis state has three tips exactly on the line; a one-leg robot stands on one."""
    r = run_case(Case("t", "t"), t_final=2.0, wall_limit=WALL)
    assert_clean(r)
    assert r["contact_switches"] < 50
    r = run_case(named(chattering_cases(), "N = 1 robot, tip on terrain", 2.0), wall_limit=WALL)
    assert_clean(r)
    assert r["contact_switches"] == 0 and r["steps"] < 200


def test_body_landing_flat_does_not_chatter():
    """With Eq. 3.52's theta-sign condition the contact set jumped at theta = 0 (P1/P2
    switched at every step); corners decided by their own depth do not."""
    r = run_case(named(extreme_cases(), "legs up, free fall", 1.0), wall_limit=WALL)
    assert_clean(r)
    assert r["contact_switches"] < 100


def test_step_budget_exhausted_is_a_typed_failure():
    r = run_case(Case("t", "t"), t_final=1.0, wall_limit=WALL, max_steps=20)
    assert r["status"] == "diverged" and r["failure_cause"] == "max steps"
    assert 0.0 < r["failure_time"] < 1.0 and r["t_reached"] == r["failure_time"]
    assert not r["non_finite"] and r["final_state_finite"]
    assert "leg" in r["offending"]


def test_absurd_penalty_raises_simulation_diverged_with_time_and_cause():
    """lambda = 1e14 (1e10 x the thesis): the penalty's mass term lambda g g^T makes the
    Newton matrix round-off dominated; the solver stops at once, naming why and where."""
    scene = build_case_scene(Case("t", "t", overrides={"penalty.lambda": 1e14}))
    solver = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0, rtol=1e-2, atol=1e-2)
    with pytest.raises(SimulationDiverged) as caught:
        solver.advance(1.0, [0.5, 1.0])
    err = caught.value
    assert err.cause in {"step size underflow", "non-finite state", "singular Newton matrix"}
    assert 0.0 <= err.time < 1.0 and "t = " in str(err) and err.cause in str(err)
    assert np.all(np.isfinite(solver.y)) and solver.t == err.time
    r = run_case(Case("t", "t", overrides={"penalty.lambda": 1e14}), t_final=1.0, wall_limit=WALL)
    assert r["status"] == "diverged" and r["failure_cause"] == err.cause and not r["non_finite"]


@pytest.mark.slow
def test_wall_limit_stops_a_slow_case():
    """Moments of 1e6 N m make the steps tiny; the run stops at the wall limit, not hangs."""
    case = Case("t", "t", overrides={"controller.mode": "none"}, setup=with_moments(lambda n: np.full(n, 1e6)))
    r = run_case(case, t_final=1.0, wall_limit=2.0)
    assert r["status"] == "wall limit" and r["t_reached"] < 1.0
    assert r["total_s"] < 2.0 + 10.0  # one step-budget call (~2 s) past the limit at most
    assert not r["non_finite"]
