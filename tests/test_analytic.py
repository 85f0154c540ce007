"""Tests for :mod:`cilia_gym.analytic` (reference solutions)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from cilia_gym.analytic import (
    ElasticaSolution,
    clamped_free_beta_l,
    clamped_free_frequency,
    elastica_tip_load,
    elastica_tip_load_shape,
    internally_driven_curvature,
    self_weight_tip_deflection,
)

# ---------------------------------------------------------------------------
# self weight
# ---------------------------------------------------------------------------


def test_self_weight_tip_deflection_formula() -> None:
    rho, g, length, k_m = 2.5e-3, 9.81, 0.04, 3.0e-6
    expected = rho * g * length**4 / (8.0 * k_m)
    assert self_weight_tip_deflection(rho, g, length, k_m) == pytest.approx(expected, rel=1e-14)
    # concrete number: 1 * 8 * 1 / (8 * 1)
    assert self_weight_tip_deflection(1.0, 8.0, 1.0, 1.0) == pytest.approx(1.0, rel=1e-15)
    # l^4 scaling and 1/K_M scaling
    assert self_weight_tip_deflection(1.0, 1.0, 2.0, 1.0) == pytest.approx(2.0, rel=1e-15)
    assert self_weight_tip_deflection(1.0, 1.0, 1.0, 0.5) == pytest.approx(0.25, rel=1e-15)


def test_self_weight_matches_beam_equation_quadrature() -> None:
    # w(l) = int_0^l M(s) (l - s) / K_M ds with M(s) = q (l - s)^2 / 2
    rho, g, length, k_m = 1.3, 9.81, 0.7, 0.02
    q = rho * g
    w_tip, _ = quad(lambda s: q * (length - s) ** 2 / 2.0 * (length - s) / k_m, 0.0, length)
    assert self_weight_tip_deflection(rho, g, length, k_m) == pytest.approx(w_tip, rel=1e-12)


def test_self_weight_rejects_bad_geometry() -> None:
    with pytest.raises(ValueError):
        self_weight_tip_deflection(1.0, 9.81, 0.0, 1.0)
    with pytest.raises(ValueError):
        self_weight_tip_deflection(1.0, 9.81, 1.0, -1.0)


# ---------------------------------------------------------------------------
# clamped-free frequencies
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("k", "expected"),
    [(1, 1.875104), (2, 4.694091), (3, 7.854757), (4, 10.995541), (5, 14.137168)],
)
def test_clamped_free_beta_l_listed_values(k: int, expected: float) -> None:
    assert clamped_free_beta_l(k) == pytest.approx(expected, abs=1e-6)


def test_clamped_free_beta_l_high_precision_and_residual() -> None:
    high_precision = [1.8751040687119611, 4.6940911329741746, 7.8547574382376126]
    for k, ref in enumerate(high_precision, start=1):
        x = clamped_free_beta_l(k)
        assert x == pytest.approx(ref, abs=1e-11)
        # residual of the original (unscaled) equation, relative to cosh x
        assert abs(1.0 + math.cos(x) * math.cosh(x)) / math.cosh(x) < 1e-12


def test_clamped_free_beta_l_asymptotics_and_ordering() -> None:
    roots = [clamped_free_beta_l(k) for k in range(1, 13)]
    assert all(b > a for a, b in zip(roots, roots[1:]))
    for k in range(6, 13):
        assert roots[k - 1] == pytest.approx((2 * k - 1) * math.pi / 2.0, abs=1e-4)


@pytest.mark.parametrize("k", [0, -1, 1.5, True])
def test_clamped_free_beta_l_rejects_bad_mode(k: object) -> None:
    with pytest.raises(ValueError):
        clamped_free_beta_l(k)  # type: ignore[arg-type]


def test_clamped_free_frequency() -> None:
    rho, length, k_m = 3.0e-3, 0.05, 2.0e-6
    scale = math.sqrt(k_m / (rho * length**4))
    assert clamped_free_frequency(1, rho, length, k_m) == pytest.approx(
        1.875104068711961**2 * scale, rel=1e-12
    )
    assert clamped_free_frequency(2, rho, length, k_m) == pytest.approx(
        4.694091132974175**2 * scale, rel=1e-12
    )
    # classic ratio omega_2 / omega_1 = 6.2669
    ratio = clamped_free_frequency(2, rho, length, k_m) / clamped_free_frequency(1, rho, length, k_m)
    assert ratio == pytest.approx(6.266893, abs=1e-5)
    # unit beam
    assert clamped_free_frequency(1, 1.0, 1.0, 1.0) == pytest.approx(3.5160152, abs=1e-6)


# ---------------------------------------------------------------------------
# elastica under a perpendicular dead tip load
# ---------------------------------------------------------------------------

# (load, transverse, axial shortening, tip angle): Bisshopp & Drucker (1945),
# Mattiasson (1981).  The lambda = 5 entry of the task brief gave axial
# shortening 0.38545 and tip angle 1.18552; those are inconsistent with the
# first integral x(1) = sqrt(2 sin(theta(1)) / lambda) and with Mattiasson's
# table (0.38763, 1.21537), which is used here.
LITERATURE = [
    (1.0, 0.30172, 0.05643, 0.46135),
    (2.0, 0.49346, 0.16064, 0.78175),
    (3.0, 0.60325, 0.25442, 0.98602),
    (4.0, 0.66996, 0.32894, 1.12124),
    (5.0, 0.71379, 0.38763, 1.21537),
    (10.0, 0.81061, 0.55500, 1.43029),
]


@pytest.mark.parametrize(("lam", "y_ref", "short_ref", "theta_ref"), LITERATURE)
def test_elastica_literature_values(
    lam: float, y_ref: float, short_ref: float, theta_ref: float
) -> None:
    sol = elastica_tip_load(lam)
    assert isinstance(sol, ElasticaSolution)
    assert sol.transverse_deflection == pytest.approx(y_ref, abs=2e-4)
    assert sol.axial_shortening == pytest.approx(short_ref, abs=2e-4)
    assert sol.tip_angle == pytest.approx(theta_ref, abs=2e-4)


def test_elastica_brief_values_lambda_1_and_2_tight() -> None:
    # These two rows of the brief agree to the printed 5 digits.
    for lam, y_ref, short_ref, theta_ref in LITERATURE[:2]:
        sol = elastica_tip_load(lam)
        assert sol.transverse_deflection == pytest.approx(y_ref, abs=6e-6)
        assert sol.axial_shortening == pytest.approx(short_ref, abs=6e-6)
        assert sol.tip_angle == pytest.approx(theta_ref, abs=6e-6)


def test_elastica_lambda_5_transverse_matches_brief_and_rough_lambda_10() -> None:
    sol5 = elastica_tip_load(5.0)
    assert sol5.transverse_deflection == pytest.approx(0.71379, abs=2e-5)
    sol10 = elastica_tip_load(10.0)
    assert sol10.transverse_deflection == pytest.approx(0.81, abs=2e-3)
    assert sol10.axial_shortening == pytest.approx(0.55, abs=1e-2)


def _bisshopp_drucker(lam: float) -> tuple[float, float, float]:
    """Independent elliptic-integral solution: (transverse, shortening, tip angle)."""

    def inv_sqrt_factor(theta: float, theta_t: float) -> float:
        # sqrt((theta_t - theta) / (2 lam (sin theta_t - sin theta))), written with
        # sin a - sin b = 2 cos((a + b) / 2) sin((a - b) / 2) to avoid cancellation.
        half_gap = 0.5 * (theta_t - theta)
        mid = 0.5 * (theta_t + theta)
        sinc = 1.0 if half_gap == 0.0 else math.sin(half_gap) / half_gap
        return 1.0 / math.sqrt(2.0 * lam * math.cos(mid) * sinc)

    def length_for(theta_t: float) -> float:
        # int_0^theta_t dtheta / sqrt(2 lam (sin theta_t - sin theta)); the
        # (theta_t - theta)^(-1/2) singularity is handled by the 'alg' weight.
        val, _ = quad(inv_sqrt_factor, 0.0, theta_t, args=(theta_t,), weight="alg",
                      wvar=(0.0, -0.5), epsabs=1e-13, epsrel=1e-11, limit=200)
        return val

    theta_t = brentq(lambda t: length_for(t) - 1.0, 1e-9, math.pi / 2 - 1e-6, xtol=1e-14)
    y_tip, _ = quad(lambda th: math.sin(th) * inv_sqrt_factor(th, theta_t), 0.0, theta_t,
                    weight="alg", wvar=(0.0, -0.5), epsabs=1e-13, epsrel=1e-11, limit=200)
    x_tip = math.sqrt(2.0 * math.sin(theta_t) / lam)
    return y_tip, 1.0 - x_tip, theta_t


@pytest.mark.parametrize("lam", [0.3, 1.0, 2.0, 5.0, 10.0, 25.0])
def test_elastica_matches_elliptic_integral_solution(lam: float) -> None:
    y_ref, short_ref, theta_ref = _bisshopp_drucker(lam)
    sol = elastica_tip_load(lam)
    assert sol.transverse_deflection == pytest.approx(y_ref, abs=1e-8)
    assert sol.axial_shortening == pytest.approx(short_ref, abs=1e-8)
    assert sol.tip_angle == pytest.approx(theta_ref, abs=1e-8)


@pytest.mark.parametrize("lam", [0.5, 1.0, 5.0, 10.0, 40.0])
def test_elastica_first_integral_consistency(lam: float) -> None:
    sol = elastica_tip_load(lam)
    x_tip = 1.0 - sol.axial_shortening
    # theta'(0)^2 = 2 lam sin(theta(1)) and theta'(0) = lam x(1) (clamp moment)
    assert sol.root_curvature == pytest.approx(math.sqrt(2.0 * lam * math.sin(sol.tip_angle)),
                                               rel=1e-9)
    assert sol.root_curvature == pytest.approx(lam * x_tip, rel=1e-9)
    assert 0.0 < sol.tip_angle < math.pi / 2


@pytest.mark.parametrize("lam", [1e-4, 1e-3, 1e-2])
def test_elastica_small_load_limit(lam: float) -> None:
    sol = elastica_tip_load(lam)
    # linear beam theory; corrections are O(lam^3), i.e. relative O(lam^2)
    assert sol.transverse_deflection == pytest.approx(lam / 3.0, rel=max(lam**2, 1e-9))
    assert sol.tip_angle == pytest.approx(lam / 2.0, rel=max(lam**2, 1e-9))
    # shortening is second order: 1 - x(1) ~ int_0^1 theta^2 / 2 = lam^2 / 15
    assert sol.axial_shortening == pytest.approx(lam**2 / 15.0, rel=max(10 * lam**2, 1e-6))


def test_elastica_deflection_monotone_in_load() -> None:
    loads = [0.5, 1.0, 2.0, 4.0, 8.0, 16.0]
    sols = [elastica_tip_load(lam) for lam in loads]
    for a, b in zip(sols, sols[1:]):
        assert b.transverse_deflection > a.transverse_deflection
        assert b.axial_shortening > a.axial_shortening
        assert b.tip_angle > a.tip_angle


def test_elastica_zero_and_negative_load() -> None:
    zero = elastica_tip_load(0.0)
    assert (zero.transverse_deflection, zero.axial_shortening, zero.tip_angle) == (0.0, 0.0, 0.0)
    pos, neg = elastica_tip_load(2.0), elastica_tip_load(-2.0)
    assert neg.transverse_deflection == pytest.approx(-pos.transverse_deflection, rel=1e-14)
    assert neg.tip_angle == pytest.approx(-pos.tip_angle, rel=1e-14)
    assert neg.axial_shortening == pytest.approx(pos.axial_shortening, rel=1e-14)
    with pytest.raises(ValueError):
        elastica_tip_load(float("nan"))


def test_elastica_solution_is_frozen() -> None:
    sol = elastica_tip_load(1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sol.tip_angle = 0.0  # type: ignore[misc]


@pytest.mark.parametrize("lam", [0.7, 2.0, 5.0, 10.0])
def test_elastica_shape_endpoints_match_tip_values(lam: float) -> None:
    sol = elastica_tip_load(lam)
    axial, transverse = elastica_tip_load_shape(lam, np.array([0.0, 1.0]))
    assert axial[0] == pytest.approx(0.0, abs=1e-14)
    assert transverse[0] == pytest.approx(0.0, abs=1e-14)
    assert axial[1] == pytest.approx(1.0 - sol.axial_shortening, abs=1e-10)
    assert transverse[1] == pytest.approx(sol.transverse_deflection, abs=1e-10)
    # the method on the dataclass gives the same thing
    ax2, tr2 = sol.shape(1.0)
    assert float(ax2) == pytest.approx(axial[1], abs=1e-14)
    assert float(tr2) == pytest.approx(transverse[1], abs=1e-14)


def test_elastica_shape_is_inextensible_and_clamped() -> None:
    lam = 5.0
    sol = elastica_tip_load(lam)
    s = np.linspace(0.0, 1.0, 4001)
    axial, transverse = elastica_tip_load_shape(lam, s)
    assert axial.shape == s.shape and transverse.shape == s.shape
    ds = np.hypot(np.diff(axial), np.diff(transverse))
    # chord lengths of a finely sampled inextensible curve: sum -> 1 from below
    assert 1.0 - 1e-6 < ds.sum() <= 1.0 + 1e-12
    np.testing.assert_allclose(ds, s[1] - s[0], rtol=1e-5)
    # clamp: tangent along e_t at s = 0
    h = 1e-6
    ax_h, tr_h = elastica_tip_load_shape(lam, h)
    assert float(tr_h) / float(ax_h) == pytest.approx(0.0, abs=1e-5)
    # tip tangent angle from finite differences of the shape
    ax_a, tr_a = elastica_tip_load_shape(lam, np.array([1.0 - 1e-5, 1.0]))
    angle = math.atan2(tr_a[1] - tr_a[0], ax_a[1] - ax_a[0])
    assert angle == pytest.approx(sol.tip_angle, abs=1e-5)
    # transverse coordinate is monotone (theta in (0, pi/2))
    assert np.all(np.diff(transverse) > 0.0) and np.all(np.diff(axial) > 0.0)


def test_elastica_shape_small_load_matches_linear_beam() -> None:
    lam = 1e-3
    s = np.linspace(0.0, 1.0, 11)
    axial, transverse = elastica_tip_load_shape(lam, s)
    w_linear = lam * (s**2 / 2.0 - s**3 / 6.0)
    np.testing.assert_allclose(transverse, w_linear, rtol=1e-5, atol=1e-14)
    np.testing.assert_allclose(axial, s, atol=1e-6)


def test_elastica_shape_preserves_input_shape_and_validates() -> None:
    s = np.linspace(0.0, 1.0, 6).reshape(2, 3)
    axial, transverse = elastica_tip_load_shape(1.0, s)
    assert axial.shape == (2, 3) and transverse.shape == (2, 3)
    with pytest.raises(ValueError):
        elastica_tip_load_shape(1.0, [0.0, 1.5])
    with pytest.raises(ValueError):
        elastica_tip_load_shape(1.0, -0.1)
    neg_ax, neg_tr = elastica_tip_load_shape(-1.0, s)
    np.testing.assert_allclose(neg_ax, axial, rtol=1e-14)
    np.testing.assert_allclose(neg_tr, -transverse, rtol=1e-14)


# ---------------------------------------------------------------------------
# internally driven curvature
# ---------------------------------------------------------------------------


def test_internally_driven_curvature_endpoints_and_sign() -> None:
    a, f, length, k_m = 2.0e-4, 3.0, 0.05, 1.5e-6
    k0 = internally_driven_curvature(0.0, a, f, length, k_m)
    kl = internally_driven_curvature(length, a, f, length, k_m)
    assert isinstance(k0, float) and isinstance(kl, float)
    assert k0 == pytest.approx(-a * f * length / k_m, rel=1e-14)
    assert k0 < 0.0  # F(s) = -f (l - s) < 0 for f > 0
    assert kl == pytest.approx(0.0, abs=1e-15)
    # reversed drive reverses curvature
    assert internally_driven_curvature(0.0, a, -f, length, k_m) == pytest.approx(-k0, rel=1e-14)
    # concrete number: a = 1, f = 2, l = 3, K_M = 4: kappa(0) = -1.5, kappa(1) = -1
    assert internally_driven_curvature(0.0, 1.0, 2.0, 3.0, 4.0) == pytest.approx(-1.5)
    assert internally_driven_curvature(1.0, 1.0, 2.0, 3.0, 4.0) == pytest.approx(-1.0)


def test_internally_driven_curvature_vectorised_linear() -> None:
    a, f, length, k_m = 1.0e-3, 0.5, 2.0, 0.25
    s = np.linspace(0.0, length, 9)
    kappa = internally_driven_curvature(s, a, f, length, k_m)
    assert isinstance(kappa, np.ndarray) and kappa.shape == s.shape
    np.testing.assert_allclose(kappa, -a * f * (length - s) / k_m, rtol=1e-14, atol=1e-18)
    # linear in s with slope a f / K_M, zero at the free end
    np.testing.assert_allclose(np.diff(kappa), a * f / k_m * (s[1] - s[0]), rtol=1e-12)
    assert np.all(kappa[:-1] < 0.0)
    with pytest.raises(ValueError):
        internally_driven_curvature(np.array([0.0, 2.5]), a, f, length, k_m)
