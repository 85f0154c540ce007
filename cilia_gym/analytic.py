"""Closed-form and numerically exact reference solutions for filament legs.

These functions are independent of the finite-element simulator and are used
to validate it.  Every filament is a planar, inextensible Euler elastica of
length ``l``, bending rigidity ``K_M`` (= E I) and linear (mass) density
``rho``, clamped at arclength ``s = 0`` and free at ``s = l``.

Contents
--------
* :func:`self_weight_tip_deflection` -- linear cantilever under its own weight.
* :func:`clamped_free_beta_l`, :func:`clamped_free_frequency` -- Euler-Bernoulli
  natural frequencies of a clamped-free beam.
* :func:`elastica_tip_load`, :func:`elastica_tip_load_shape` -- exact large
  deflection of a cantilever under a dead tip force perpendicular to the
  undeformed axis (Bisshopp & Drucker 1945), solved by shooting.
* :func:`internally_driven_curvature` -- static curvature of a clamped-free
  two-filament (axoneme) model driven by a uniform internal shear force
  density.

All functions use only numpy / scipy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import overload

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

__all__ = [
    "ElasticaSolution",
    "clamped_free_beta_l",
    "clamped_free_frequency",
    "elastica_tip_load",
    "elastica_tip_load_shape",
    "internally_driven_curvature",
    "self_weight_tip_deflection",
]

#: Tolerances of the elastica shooting integration (as required by the tests).
_ELASTICA_RTOL = 1e-11
_ELASTICA_ATOL = 1e-12


def _require_positive(**values: float) -> None:
    for name, value in values.items():
        if not (value > 0.0 and math.isfinite(value)):
            raise ValueError(f"{name} must be positive and finite, got {value!r}")


# ---------------------------------------------------------------------------
# 1. Linear cantilever under self weight
# ---------------------------------------------------------------------------


def self_weight_tip_deflection(
    rho: float, g: float, length: float, bending_rigidity: float
) -> float:
    """Small-deflection tip deflection of a cantilever under its own weight.

    With a uniform transverse load ``q = rho g`` (force per unit length) the
    Euler-Bernoulli cantilever ``K_M w'''' = q``, ``w(0) = w'(0) = 0``,
    ``w''(l) = w'''(l) = 0`` has

    .. math::  w(s) = \\frac{q}{24 K_M}(s^4 - 4 l s^3 + 6 l^2 s^2),
               \\qquad w(l) = \\frac{\\rho g l^4}{8 K_M}.

    Source: any strength-of-materials table, e.g. Timoshenko & Gere,
    *Mechanics of Materials*, cantilever with uniformly distributed load.

    Parameters
    ----------
    rho:
        Linear mass density [kg/m].
    g:
        Gravitational acceleration [m/s^2] (sign is kept, so the deflection
        has the sign of the load).
    length:
        Filament length ``l`` [m].
    bending_rigidity:
        ``K_M`` [N m^2].

    Returns
    -------
    float
        Tip deflection along the load direction [m].
    """
    _require_positive(length=length, bending_rigidity=bending_rigidity)
    return float(rho * g * length**4 / (8.0 * bending_rigidity))


# ---------------------------------------------------------------------------
# 2. Clamped-free natural frequencies
# ---------------------------------------------------------------------------


def _frequency_equation(x: float) -> float:
    """``(1 + cos x cosh x) / cosh x`` -- same roots, bounded magnitude."""
    return math.cos(x) + 1.0 / math.cosh(x)


@lru_cache(maxsize=None)
def clamped_free_beta_l(k: int) -> float:
    """k-th root ``beta_k l`` of the clamped-free frequency equation.

    The Euler-Bernoulli beam ``rho w_tt + K_M w'''' = 0`` clamped at ``s = 0``
    and free at ``s = l`` has modes ``w ~ exp(i omega t)`` with
    ``beta^4 = rho omega^2 / K_M`` and the characteristic equation

    .. math::  1 + \\cos(\\beta l)\\cosh(\\beta l) = 0,

    whose roots are ``beta_k l = 1.8751040687, 4.6940911330, 7.8547574382,
    10.9955407349, ...`` (asymptotically ``(2k - 1) pi / 2``).  Source:
    e.g. Rao, *Vibration of Continuous Systems* (2007), Table 11.1.

    The equivalent, well-scaled form ``cos x + 1/cosh x = 0`` is solved with
    :func:`scipy.optimize.brentq` on ``((k - 1) pi, k pi)``, which contains
    exactly the k-th root, to an absolute tolerance of 1e-12.

    Parameters
    ----------
    k:
        Mode number, ``k >= 1``.
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"mode number k must be an integer >= 1, got {k!r}")
    k = int(k)
    lo = (k - 1) * math.pi
    hi = k * math.pi
    root = brentq(_frequency_equation, lo, hi, xtol=1e-13, rtol=4.0 * np.finfo(float).eps,
                  maxiter=200)
    return float(root)


def clamped_free_frequency(
    k: int, rho: float, length: float, bending_rigidity: float
) -> float:
    """Angular natural frequency of the k-th clamped-free bending mode.

    .. math::  \\omega_k = (\\beta_k l)^2 \\sqrt{\\frac{K_M}{\\rho l^4}}
               \\quad [\\mathrm{rad/s}],

    with ``beta_k l`` from :func:`clamped_free_beta_l` and ``rho`` the mass per
    unit length.
    """
    _require_positive(rho=rho, length=length, bending_rigidity=bending_rigidity)
    bl = clamped_free_beta_l(k)
    return float(bl**2 * math.sqrt(bending_rigidity / (rho * length**4)))


# ---------------------------------------------------------------------------
# 3. Exact elastica of a cantilever under a perpendicular dead tip load
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ElasticaSolution:
    """Tip state of the tip-loaded cantilever elastica (all lengths / l).

    Attributes
    ----------
    load_parameter:
        ``lambda = P l^2 / K_M``.
    axial_shortening:
        ``1 - x(1)``, where ``x`` is the projection of the position onto the
        undeformed tangent ``e_t``.
    transverse_deflection:
        ``y(1)``, the tip displacement along the load direction.
    tip_angle:
        ``theta(1)`` [rad], rotation of the tip tangent from ``e_t`` towards
        the load direction.
    root_curvature:
        ``theta'(0) = M(0) l / K_M``, the shooting parameter (nondimensional
        clamp moment); equals ``lambda * x(1)``.
    """

    load_parameter: float
    axial_shortening: float
    transverse_deflection: float
    tip_angle: float
    root_curvature: float

    def shape(self, s: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Deformed centreline at nondimensional arclengths ``s``.

        Same as :func:`elastica_tip_load_shape` for this load parameter.
        """
        return elastica_tip_load_shape(self.load_parameter, s)


def _elastica_rhs(lam: float):
    """Right-hand side for state ``(theta, theta', x, y)`` in ``s in [0, 1]``."""

    def rhs(_s: float, z: npt.NDArray[np.float64]) -> list[float]:
        theta, dtheta = z[0], z[1]
        return [dtheta, -lam * math.cos(theta), math.cos(theta), math.sin(theta)]

    return rhs


def _turning_point_event(_s: float, z: npt.NDArray[np.float64]) -> float:
    return float(z[1])


_turning_point_event.terminal = True  # type: ignore[attr-defined]
_turning_point_event.direction = -1.0  # type: ignore[attr-defined]


def _shooting_residual(c: float, lam: float) -> float:
    """Continuous residual whose unique zero in ``(0, sqrt(2 lam))`` is ``theta'(0)``.

    If ``theta'`` stays positive on ``[0, 1]`` the residual is ``theta'(1) > 0``;
    if ``theta'`` first vanishes at ``S1 < 1`` it is ``S1 - 1 < 0``.  Both
    branches tend to zero at the fundamental solution, and using the first
    turning point excludes the (unstable) higher-mode equilibria on which
    ``theta`` oscillates before reaching the tip.
    """
    sol = _integrate_elastica(lam, c, events=_turning_point_event)
    if sol.t_events[0].size > 0:
        return float(sol.t_events[0][0] - 1.0)
    return float(sol.y[1, -1])


def _integrate_elastica(lam: float, c: float, **options):
    """The elastica (theta, theta', x, y) from the clamp, theta(0) = x(0) = y(0) = 0 and
    theta'(0) = c, over s in [0, 1]: scipy's ``solve_ivp`` result (``options`` go to it)."""
    sol = solve_ivp(_elastica_rhs(lam), (0.0, 1.0), [0.0, c, 0.0, 0.0], method="DOP853", rtol=_ELASTICA_RTOL,
                    atol=_ELASTICA_ATOL, **options)
    if not sol.success:  # pragma: no cover - defensive
        raise RuntimeError(f"elastica integration failed: {sol.message}")
    return sol


@lru_cache(maxsize=256)
def _solve_elastica(lam: float):
    """Shoot for ``theta'(0)`` and return ``(c, dense_solution)`` for ``lam > 0``."""
    # First integral: theta'^2 / 2 + lam sin(theta) = c^2 / 2, and theta'(1) = 0
    # requires sin(theta(1)) = c^2 / (2 lam) < 1, hence 0 < c < sqrt(2 lam).
    # For c -> sqrt(2 lam) theta creeps towards pi/2 and never turns on [0, 1]
    # (logarithmic divergence of the turning arclength), so the residual is
    # positive there; for c -> 0, theta' vanishes at s = c / lam < 1.
    c_max = math.sqrt(2.0 * lam)
    lo = min(0.5 * lam, 0.5 * c_max) * 1e-3
    hi = c_max * (1.0 - 1e-12)
    while _shooting_residual(hi, lam) <= 0.0:  # pragma: no cover - extreme loads
        hi = c_max - 0.1 * (c_max - hi)
        if c_max - hi < 1e-15 * c_max:
            raise RuntimeError("could not bracket the elastica shooting parameter")
    c = brentq(_shooting_residual, lo, hi, args=(lam,), xtol=1e-15, rtol=4.0 * np.finfo(float).eps,
               maxiter=500)
    return float(c), _integrate_elastica(lam, c, dense_output=True)


def elastica_tip_load(load_parameter: float) -> ElasticaSolution:
    """Exact large deflection of a cantilever under a perpendicular dead tip load.

    A cantilever of length ``l`` is clamped at ``s = 0`` with tangent ``e_t``
    and loaded at the free end by a force ``P`` of fixed direction ``e_n``,
    perpendicular to ``e_t`` (no follower effect).  With ``theta(s)`` the
    rotation of the tangent from ``e_t`` towards ``e_n``, nondimensional
    arclength ``s / l`` and ``lambda = P l^2 / K_M``, moment balance
    ``K_M theta'(s) = P (x(l) - x(s))`` gives the elastica boundary value problem

    .. math::  \\theta'' = -\\lambda \\cos\\theta, \\qquad
               \\theta(0) = 0, \\qquad \\theta'(1) = 0,

    with ``x' = cos(theta)``, ``y' = sin(theta)``.  It is solved by shooting on
    ``theta'(0)`` (``solve_ivp``/DOP853, rtol 1e-11, atol 1e-12; ``brentq``).
    The first integral ``theta'^2 = 2 lambda (sin theta(1) - sin theta)`` gives
    the equivalent elliptic-integral form of Bisshopp & Drucker,

    .. math::  \\sqrt{\\lambda} = \\int_0^{\\theta(1)}
               \\frac{d\\theta}{\\sqrt{2(\\sin\\theta(1) - \\sin\\theta)}}, \\qquad
               x(1) = \\sqrt{2 \\sin\\theta(1) / \\lambda}.

    Sources: K. E. Bisshopp & D. C. Drucker, "Large deflection of cantilever
    beams", Q. Appl. Math. 3 (1945) 272-275; K. Mattiasson, "Numerical results
    from large deflection beam and frame problems analysed by means of elliptic
    integrals", Int. J. Numer. Meth. Eng. 17 (1981) 145-153.  Reference values,
    e.g. ``lambda = 1``: ``y(1) = 0.30172``, ``1 - x(1) = 0.05643``,
    ``theta(1) = 0.46135``.  Small loads: ``y(1) ~ lambda / 3``,
    ``theta(1) ~ lambda / 2``.

    A negative ``load_parameter`` reverses the load; the solution is mirrored
    (negative ``transverse_deflection`` and ``tip_angle``).

    Returns
    -------
    ElasticaSolution
        Nondimensional tip quantities (lengths divided by ``l``).
    """
    lam = float(load_parameter)
    if not math.isfinite(lam):
        raise ValueError(f"load_parameter must be finite, got {load_parameter!r}")
    if lam == 0.0:
        return ElasticaSolution(0.0, 0.0, 0.0, 0.0, 0.0)
    sign = 1.0 if lam > 0.0 else -1.0
    c, sol = _solve_elastica(abs(lam))
    theta1, _dtheta1, x1, y1 = sol.y[:, -1]
    return ElasticaSolution(
        load_parameter=lam,
        axial_shortening=float(1.0 - x1),
        transverse_deflection=float(sign * y1),
        tip_angle=float(sign * theta1),
        root_curvature=float(sign * c),
    )


def elastica_tip_load_shape(
    load_parameter: float, s: npt.ArrayLike
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Centreline of the tip-loaded elastica of :func:`elastica_tip_load`.

    Parameters
    ----------
    load_parameter:
        ``lambda = P l^2 / K_M``.
    s:
        Nondimensional arclengths ``s / l`` in ``[0, 1]`` (any shape).

    Returns
    -------
    (axial, transverse):
        Arrays of the shape of ``s`` with the coordinates, divided by ``l``,
        along ``e_t`` (``x(s) = int_0^s cos theta``) and along the load
        direction (``y(s) = int_0^s sin theta``).  At ``s = 1`` they equal
        ``1 - axial_shortening`` and ``transverse_deflection``.
    """
    s_arr = np.asarray(s, dtype=np.float64)
    if np.any(~np.isfinite(s_arr)) or np.any(s_arr < 0.0) or np.any(s_arr > 1.0):
        raise ValueError("arclengths s must lie in [0, 1]")
    lam = float(load_parameter)
    if not math.isfinite(lam):
        raise ValueError(f"load_parameter must be finite, got {load_parameter!r}")
    if lam == 0.0:
        return s_arr.copy(), np.zeros_like(s_arr)
    sign = 1.0 if lam > 0.0 else -1.0
    _c, sol = _solve_elastica(abs(lam))
    flat = s_arr.reshape(-1)
    z = sol.sol(flat)
    axial = np.asarray(z[2], dtype=np.float64).reshape(s_arr.shape)
    transverse = (sign * np.asarray(z[3], dtype=np.float64)).reshape(s_arr.shape)
    return axial, transverse


# ---------------------------------------------------------------------------
# 4. Internally driven (sliding-filament) curvature
# ---------------------------------------------------------------------------


@overload
def internally_driven_curvature(
    s: float, filament_spacing: float, shear_density: float, length: float,
    bending_rigidity: float,
) -> float: ...


@overload
def internally_driven_curvature(
    s: npt.NDArray[np.floating], filament_spacing: float, shear_density: float,
    length: float, bending_rigidity: float,
) -> npt.NDArray[np.float64]: ...


def internally_driven_curvature(
    s: npt.ArrayLike,
    filament_spacing: float,
    shear_density: float,
    length: float,
    bending_rigidity: float,
) -> float | npt.NDArray[np.float64]:
    """Static curvature of a clamped-free filament driven by internal shear.

    Two filaments a distance ``a`` apart (the axoneme doublet model) carry a
    uniform internal shear (sliding) force density ``f`` along ``[0, l]``.  The
    integrated internal force acting at ``s`` is that of the free part beyond
    ``s``,

    .. math::  F(s) = -\\int_s^l f \\, ds' = -f (l - s),

    and torque balance of the free end (no external load) gives the
    equilibrium curvature

    .. math::  \\kappa(s) = \\frac{a F(s)}{K_M} = -\\frac{a f (l - s)}{K_M}

    (thesis Eqs. 3.9-3.13; cf. Camalet & Juelicher, New J. Phys. 2 (2000) 24).
    The curvature is largest in magnitude at the clamp,
    ``kappa(0) = -a f l / K_M``, and vanishes at the free end, ``kappa(l) = 0``.

    Parameters
    ----------
    s:
        Arclength(s) in ``[0, l]`` (dimensional), scalar or array.
    filament_spacing:
        ``a`` [m].
    shear_density:
        ``f`` [N/m].
    length:
        ``l`` [m].
    bending_rigidity:
        ``K_M`` [N m^2].

    Returns
    -------
    float or ndarray
        ``kappa(s)`` [1/m]; a float for scalar ``s``, else an array of its shape.
    """
    _require_positive(length=length, bending_rigidity=bending_rigidity)
    s_arr = np.asarray(s, dtype=np.float64)
    tol = 1e-12 * length
    if np.any(~np.isfinite(s_arr)) or np.any(s_arr < -tol) or np.any(s_arr > length + tol):
        raise ValueError("arclengths s must lie in [0, length]")
    force = -shear_density * (length - s_arr)
    kappa = filament_spacing * force / bending_rigidity
    if s_arr.ndim == 0:
        return float(kappa)
    return np.asarray(kappa, dtype=np.float64)
