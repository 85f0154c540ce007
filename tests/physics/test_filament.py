"""Single-filament validation against analytic references (issue: filament core, Sec. 7)."""

import numpy as np
import pytest

from cilia_gym import build_scene
from cilia_gym.analytic import (
    clamped_free_frequency,
    elastica_tip_load,
    internally_driven_curvature,
    self_weight_tip_deflection,
)
from cilia_gym.simulate import simulate
from cilia_gym.statics import static_equilibrium
from cilia_gym.system import dense_jacobian, rhs
from cilia_gym.testing import finite_difference_jacobian


def tip_of(scene, y):
    q = scene.legs_state(y)[0][0]
    return q[-4], q[-2], np.arctan2(q[-3], q[-1])  # X, Y, rotation of the tip tangent from +Y


def test_small_deflection_under_self_weight():
    g = 0.0981  # small load: geometric nonlinearity ~ (w/l)^2 ~ 1e-7
    scene = build_scene("cantilever_gravity", [f"gravity.g={g}"])
    y = static_equilibrium(scene)
    x_tip, _, _ = tip_of(scene, y)
    expected = self_weight_tip_deflection(1.0, g, 1.0, 50.0)
    # cubic Hermite elements are nodally exact for Euler-Bernoulli beams
    assert x_tip == pytest.approx(expected, rel=1e-5)


def test_cantilever_drop_settles_at_static_deflection():
    result = simulate("cantilever_gravity", t_final=2.0, dt_out=0.5, rtol=1e-5, atol=1e-8)
    scene = result.scene
    x_final = tip_of(scene, result.y[-1])[0]
    x_static = tip_of(scene, static_equilibrium(scene))[0]
    # damping decay rate zeta/(2 rho) = 2.5 1/s: after 2 s the transient is ~e^-5 of 0.025
    assert abs(x_final - x_static) < 5e-4
    assert x_final > 0  # gravity along +X pulls the tip towards the terrain


def bending_frequencies(nodes):
    scene = build_scene("free_vibration", [f"leg.nodes={nodes}", "initial.perturbation=0.0"])
    jac = dense_jacobian(scene.model, scene.inputs, scene.y0)
    nq = scene.n_positions
    # the leg lies along +Y: transverse (bending) unknowns are X and X' (local dofs 0, 1 mod 4)
    transverse = np.array([i for i in range(nq) if (i + scene.model.first_dof) % 4 in (0, 1)])
    stiffness = -jac[nq:, :nq][np.ix_(transverse, transverse)]
    return np.sort(np.sqrt(np.linalg.eigvals(stiffness).real))


def test_kelvin_voigt_damping_gives_each_bending_mode_the_ratio_c_omega_over_2():
    """Stiffness-proportional damping: eigenvalues -c w^2/2 +- i w sqrt(1 - (c w/2)^2) of
    the transverse linearisation, with w the undamped frequencies."""
    c = 2e-3
    scene = build_scene("free_vibration", ["leg.nodes=9", "initial.perturbation=0.0", f"leg.internal_damping={c}"])
    jac = dense_jacobian(scene.model, scene.inputs, scene.y0)
    nq = scene.n_positions
    transverse = np.array([i for i in range(nq) if (i + scene.model.first_dof) % 4 in (0, 1)])
    block = np.ix_(transverse, transverse)
    stiffness, damping = -jac[nq:, :nq][block], -jac[nq:, nq:][block]
    first_order = np.block([[np.zeros_like(stiffness), np.eye(len(transverse))], [-stiffness, -damping]])
    eigenvalues = np.linalg.eigvals(first_order)
    undamped = bending_frequencies(9)
    for omega in undamped[:2]:
        ratio = c * omega / 2
        expected = -ratio * omega + 1j * omega * np.sqrt(1 - ratio**2)
        assert np.min(np.abs(eigenvalues - expected)) < 1e-6 * omega
    # the mesh's highest bending mode is overdamped: all its eigenvalues are real
    assert c * undamped[-1] / 2 > 1
    assert np.max(np.abs(eigenvalues.imag)) < undamped[-1] * 0.5


def test_clamped_free_frequencies_converge_at_fourth_order():
    exact = np.array([clamped_free_frequency(k, 1.0, 1.0, 50.0) for k in (1, 2)])
    errors = []
    for nodes in (3, 5, 9, 17):
        omega = bending_frequencies(nodes)[:2]
        errors.append(np.abs(omega - exact) / exact)
    errors = np.array(errors)
    assert errors[-1].max() < 1e-5
    # halving h divides the frequency error by ~2^4 = 16 for cubic Hermite elements
    ratios = errors[:-1] / errors[1:]
    assert np.all(ratios[1:] > 12.0), ratios
    assert np.all(ratios[1:] < 20.0), ratios


@pytest.mark.parametrize("load_parameter", [1.0, 2.0, 5.0, 10.0])
def test_large_deflection_tip_load_matches_elastica(load_parameter):
    reference = elastica_tip_load(load_parameter)
    errors = []
    for nodes in (3, 5, 9):
        scene = build_scene(
            "cantilever_tip_load", [f"load.tip_force={50.0 * load_parameter}", f"leg.nodes={nodes}", "penalty.mode=local"]
        )
        y = static_equilibrium(scene, load_steps=20)
        x_tip, y_tip, angle = tip_of(scene, y)
        errors.append(
            max(
                abs((1.0 - y_tip) - reference.axial_shortening),
                abs(x_tip - reference.transverse_deflection),
                abs(angle - reference.tip_angle),
            )
        )
    assert errors[-1] < 1e-3 * max(1.0, load_parameter / 2)
    assert errors[0] > errors[1] > errors[2]  # converging with n


def test_global_penalty_also_approaches_elastica_for_moderate_load():
    """The thesis' single global constraint only locks the end-to-end stretch; report-only
    comparison lives in the README. Here: at P l^2/K_M = 1 it still lands within 1e-2."""
    reference = elastica_tip_load(1.0)
    scene = build_scene("cantilever_tip_load", ["leg.nodes=9", "penalty.mode=global"])
    x_tip, _, _ = tip_of(scene, static_equilibrium(scene, load_steps=10))
    assert abs(x_tip - reference.transverse_deflection) < 1e-2


def test_internally_driven_filament_rests_at_curvature_aF_over_KM():
    scene = build_scene("internally_driven", ["leg.nodes=9", "penalty.mode=local"])
    y = static_equilibrium(scene, load_steps=5)
    mesh = scene.mesh
    q = scene.legs_state(y)[0][0]
    s = np.linspace(0.02, 0.98, 25)
    slope = mesh.evaluate(q, s, derivative=1)
    curv = mesh.evaluate(q, s, derivative=2)
    kappa = slope[:, 0] * curv[:, 1] - slope[:, 1] * curv[:, 0]
    expected = internally_driven_curvature(s, 0.05, 100.0, 1.0, 50.0)
    assert np.max(np.abs(kappa - expected)) < 2e-3 * np.max(np.abs(expected))


def test_straight_leg_with_internal_shear_stays_finite():
    scene = build_scene("internally_driven")
    f = rhs(scene.model, scene.inputs, scene.y0)
    assert np.all(np.isfinite(f))
    assert np.max(np.abs(f)) > 0  # the shear does bend the straight leg
    jac = dense_jacobian(scene.model, scene.inputs, scene.y0)
    assert np.all(np.isfinite(jac))


@pytest.mark.parametrize("scene, overrides", [
    ("internally_driven", {"shear.density": 500.0}),
    ("thesis", {"controller.mode": "none", "shear.enabled": True, "shear.density": 500.0,
                "robot.initial_state": "straight", "robot.start_angle": 90.0}),
])
def test_straight_leg_internal_shear_is_finite(scene, overrides):
    """kappa = 0 on a straight leg: the thesis' |r''| form divides by zero there; the signed
    curvature gives a finite force that bends the leg."""
    s = build_scene(scene, overrides)
    f = s.rhs(s.y0)
    assert np.all(np.isfinite(f))
    nq = s.n_positions
    assert np.max(np.abs(f[nq:])) > 0  # the shear acts at t = 0
    no_shear = build_scene(scene, {**overrides, "shear.enabled": False})
    assert not np.allclose(f, no_shear.rhs(no_shear.y0))


@pytest.mark.parametrize(
    "name, overrides",
    [
        ("cantilever_tip_load", ["penalty.mode=local"]),
        ("cantilever_tip_load", ["penalty.mode=global"]),
        ("internally_driven", ["gravity.g=9.81"]),
        ("cantilever_tip_load", ["penalty.mode=local", "leg.internal_damping=1e-3"]),
    ],
)
def test_filament_jacobian_matches_finite_differences(name, overrides):
    scene = build_scene(name, overrides)
    rng = np.random.default_rng(3)
    # a bent, moving, slightly stretched leg: the static shape plus noise. (Much larger
    # stretch makes the penalty forces ~1e9 and cond(M) ~ 1e10, and the comparison measures
    # round-off instead of the Jacobian.)
    y = static_equilibrium(scene, load_steps=5)
    nq = scene.n_positions
    y[:nq] += 1e-3 * rng.standard_normal(nq)
    y[nq:] += 0.3 * rng.standard_normal(nq)
    analytic = dense_jacobian(scene.model, scene.inputs, y)
    numeric = finite_difference_jacobian(scene.model, scene.inputs, y, step=1e-5)
    scale = np.abs(numeric).max(axis=1, keepdims=True) + 1e-6
    assert np.max(np.abs(analytic - numeric) / scale) < 1e-5


def test_internal_damping_does_not_brake_a_rigid_rotation():
    """Kelvin-Voigt damping acts on kappadot: turning a bent leg rigidly (kappadot = 0)
    costs no force, while bending it does."""
    from cilia_gym.physics.filament import add_internal_damping

    scene = build_scene("cantilever_tip_load", ["leg.internal_damping=1e-3"])
    model = scene.model
    q = static_equilibrium(scene, load_steps=5)[:scene.n_positions]
    q = np.concatenate([model.clamped_q[0], q])
    x, y = np.arange(q.size) % 4 < 2, np.arange(q.size) % 4 >= 2
    rotation = np.empty_like(q)
    rotation[x], rotation[y] = -q[y], q[x]  # d/dt of R(phi) r at phi = 0, also for the slopes
    bending = np.random.default_rng(0).standard_normal(q.size)
    forces = []
    for v in (rotation, bending):
        force, dq, dv = np.zeros(q.size), np.zeros((1, 1)), np.zeros((1, 1))
        add_internal_damping(q, v, model.x_dofs, model.y_dofs, model.qp_weight, model.dphi, model.ddphi,
                             model.bending_rigidity, model.internal_damping, force, dq, dv, False)
        forces.append(np.max(np.abs(force)))
    assert forces[1] > 1e-3
    assert forces[0] < 1e-12 * forces[1]
