"""The generic Radau IIA integrator on textbook problems with known answers and cost bounds
(in the style of scipy's integrate/_ivp/tests/test_ivp.py)."""

import numpy as np
import pytest

from cilia_gym.radau import NODES, OK, dense_coefficients, dense_state, predict_factor
from cilia_gym.testing import DAMPED_OSCILLATOR, ROBERTSON, VAN_DER_POL, TextbookProblem, integrate_textbook


def oscillator_exact(t, zeta, omega):
    """x'' + 2 zeta omega x' + omega^2 x = 0 with x(0) = 1, x'(0) = 0 (underdamped)."""
    omega_d = omega * np.sqrt(1 - zeta**2)
    decay = np.exp(-zeta * omega * t)
    x = decay * (np.cos(omega_d * t) + zeta * omega / omega_d * np.sin(omega_d * t))
    v = -decay * omega**2 / omega_d * np.sin(omega_d * t)
    return np.stack([x, v], axis=-1)


def test_damped_oscillator_matches_its_exact_solution_and_tightens_with_rtol():
    problem = TextbookProblem(DAMPED_OSCILLATOR, 0.05, 2 * np.pi)
    t_out = np.linspace(0.0, 10.0, 41)
    errors = []
    for rtol in (1e-4, 1e-6, 1e-8):
        result = integrate_textbook(problem, [1.0, 0.0], 10.0, t_out, rtol=rtol, atol=rtol * 1e-3)
        assert result.status == OK and result.filled == t_out.size
        errors.append(np.max(np.abs(result.outputs - oscillator_exact(t_out, 0.05, 2 * np.pi))))
    assert errors[2] < 1e-6
    assert errors[0] > errors[1] > errors[2]


def test_order_five_at_the_step_ends():
    """Fixed steps (max_step with a tolerance that never rejects): the global error of
    Radau IIA falls as h^5 (superconvergence 2s - 1 at the step ends)."""
    problem = TextbookProblem(DAMPED_OSCILLATOR, 0.1, 1.0)
    exact = oscillator_exact(np.array(2.0), 0.1, 1.0)
    errors = []
    steps = (8, 16, 32)
    for count in steps:
        result = integrate_textbook(problem, [1.0, 0.0], 2.0, rtol=0.5, atol=1.0, max_step=2.0 / count * (1 + 1e-12))
        assert result.stats.steps == count
        errors.append(np.max(np.abs(result.y - exact)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 4.6) & (orders < 5.6)), orders


def test_fixed_substeps_take_equal_steps_of_order_five_with_dense_output():
    """fixed_substeps: exactly that many steps, one Jacobian and factorization pair for
    the interval, the global error falling as h^5, outputs on the collocation polynomials."""
    problem = TextbookProblem(DAMPED_OSCILLATOR, 0.1, 1.0)
    t_out = np.linspace(0.0, 2.0, 9)
    errors = []
    for count in (8, 16, 32):
        result = integrate_textbook(problem, [1.0, 0.0], 2.0, t_out, rtol=1e-6, atol=1e-9, fixed_substeps=count)
        assert result.status == OK and result.stats.steps == count and result.filled == t_out.size
        assert result.stats.jac_evals == 1 and result.stats.factorizations == 2
        assert result.h_abs == pytest.approx(2.0 / count)
        errors.append(np.max(np.abs(result.y - oscillator_exact(np.array(2.0), 0.1, 1.0))))
        dense_error = np.max(np.abs(result.outputs - oscillator_exact(t_out, 0.1, 1.0)))
        assert dense_error < 50 * errors[-1] + 1e-12
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 4.6) & (orders < 5.6)), orders


def test_a_fixed_step_that_newton_cannot_take_is_redone_adaptively():
    """Van der Pol at mu = 1e3 over one relaxation: a single fixed step diverges, the
    interval is finished adaptively and the answer matches the adaptive run."""
    problem = TextbookProblem(VAN_DER_POL, 1e3, 0.0)
    adaptive = integrate_textbook(problem, [2.0, 0.0], 1500.0, rtol=1e-6, atol=1e-9)
    fallback = integrate_textbook(problem, [2.0, 0.0], 1500.0, rtol=1e-6, atol=1e-9, fixed_substeps=1)
    assert fallback.status == OK and fallback.stats.newton_failures >= 1
    assert fallback.stats.steps > 10  # the adaptive steps after the failed fixed one
    np.testing.assert_allclose(fallback.y, adaptive.y, rtol=1e-3, atol=1e-3)


@pytest.mark.slow
def test_van_der_pol_mu_1000_is_stiff_but_cheap():
    """mu = 1e3 over [0, 3000] (one and a half relaxation cycles): against scipy's Radau at
    rtol 1e-10, and within a step budget an explicit method would exceed many times over."""
    from scipy.integrate import solve_ivp

    mu = 1e3
    problem = TextbookProblem(VAN_DER_POL, mu, 0.0)
    t_out = np.linspace(0.0, 3000.0, 31)

    def f(t, y):
        return [y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]]

    def jac(t, y):
        return [[0.0, 1.0], [-2 * mu * y[0] * y[1] - 1.0, mu * (1 - y[0] ** 2)]]

    reference = solve_ivp(f, (0.0, 3000.0), [2.0, 0.0], method="Radau", jac=jac, t_eval=t_out, rtol=1e-10, atol=1e-10)
    result = integrate_textbook(problem, [2.0, 0.0], 3000.0, t_out, rtol=1e-6, atol=1e-6)
    assert result.status == OK
    assert np.max(np.abs(result.outputs[:, 0] - reference.y[0])) < 1e-3
    assert result.stats.steps < 1500
    assert result.stats.rejected_error + result.stats.rejected_newton < 0.2 * result.stats.steps


def test_robertson_keeps_the_mass_and_matches_the_reference_values():
    """Hairer-Wanner II, IV.1: reference values at t = 40 and conservation of y1 + y2 + y3."""
    problem = TextbookProblem(ROBERTSON, 0.0, 0.0)
    result = integrate_textbook(problem, [1.0, 0.0, 0.0], 40.0, [40.0], rtol=1e-8, atol=1e-12)
    assert result.status == OK
    y = result.outputs[0]
    np.testing.assert_allclose(y, [0.7158270687, 9.185534764e-6, 0.2841637457], rtol=1e-6)
    assert abs(np.sum(y) - 1.0) < 1e-10
    assert result.stats.steps < 300


def test_dense_output_passes_through_the_stage_values_and_the_step_end():
    rng = np.random.default_rng(0)
    y_old = rng.standard_normal(5)
    z = rng.standard_normal((3, 5))
    q = dense_coefficients(z)
    for i in range(3):
        np.testing.assert_allclose(dense_state(y_old, q, NODES[i]), y_old + z[i], atol=1e-13)
    np.testing.assert_array_equal(dense_state(y_old, q, 0.0), y_old)


def test_dense_output_agrees_with_the_integration_restarted_at_an_output_time():
    problem = TextbookProblem(DAMPED_OSCILLATOR, 0.05, 2 * np.pi)
    t_out = np.array([0.37, 1.1, 2.0])
    dense = integrate_textbook(problem, [1.0, 0.0], 2.0, t_out, rtol=1e-9, atol=1e-12).outputs
    direct = [integrate_textbook(problem, [1.0, 0.0], t, rtol=1e-9, atol=1e-12).y for t in t_out]
    np.testing.assert_allclose(dense, direct, atol=1e-8)


@pytest.mark.parametrize("error, old, expected", [(0.0, -1.0, 10.0), (1.0, -1.0, 1.0), (16.0, -1.0, 0.5)])
def test_step_size_factor_is_the_fourth_root_rule_without_history(error, old, expected):
    assert predict_factor(1e-3, -1.0, error, old) == pytest.approx(expected)


def test_a_system_must_register_all_seven_functions():
    from cilia_gym.radau import register_system
    from cilia_gym.testing import textbook_rhs

    with pytest.raises(TypeError, match=r"missing \['jacobian'"):
        register_system(TextbookProblem, rhs=textbook_rhs)


def test_integrating_a_model_without_a_registered_system_is_a_typing_error():
    from typing import NamedTuple

    from numba.core.errors import TypingError

    from cilia_gym.radau import RadauOptions, integrate

    class Unregistered(NamedTuple):
        a: float

    options = RadauOptions(1e-6, 1e-9, np.inf, 100, 0.0, 0.0, 0)
    with pytest.raises(TypingError, match="no system registered"):
        integrate(Unregistered(1.0), np.zeros(0), 0.0, np.zeros(2), 1.0, np.zeros(0), options, 0.0, np.zeros(1))
