"""Helpers for the tests: finite-difference Jacobians, and textbook ODEs for the integrator."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .radau import RadauOptions, dense_factor, dense_solve, integrate, keep_factor, no_gaps, no_modes, register_system
from .system import rhs


def finite_difference_jacobian(model, inputs, y: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of :func:`cilia_gym.system.rhs` (relative steps).

    Much smaller steps drown in round-off: the penalty mass lambda g g^T makes cond(M) ~1e10.
    """
    columns = []
    for k in range(y.size):
        d = step * max(1.0, abs(y[k]))
        plus, minus = y.copy(), y.copy()
        plus[k] += d
        minus[k] -= d
        columns.append((rhs(model, inputs, plus) - rhs(model, inputs, minus)) / (2 * d))
    return np.array(columns).T


def dense_leg_model(model):
    """The same model on the dense leg path (dense leg LUs, the penalty's terms folded into
    the leg blocks, Woodbury accelerations): the reference for the banded paths of
    Model.leg_band and Model.rank_one_penalty."""
    interface = model.interface[:-1] if model.rank_one_penalty else model.interface
    return model._replace(leg_band=-1, rank_one_penalty=False, interface=interface, free_mass_ldl=np.zeros((0, 0)))


# --- textbook ODEs for the integrator's tests (cilia_gym.radau is generic over the system) --

DAMPED_OSCILLATOR, VAN_DER_POL, ROBERTSON = 0, 1, 2


class TextbookProblem(NamedTuple):
    """A dense test problem: ``kind`` picks the equations, ``a`` and ``b`` are parameters.

    damped oscillator: y = (x, v), x'' + 2 a b x' + b^2 x = 0 (damping ratio a, frequency b)
    Van der Pol: y = (x, v), x'' = a (1 - x^2) x' - x (mu = a)
    Robertson: the three-species chemical kinetics of Hairer-Wanner II, Sec. IV.1
    """

    kind: int
    a: float
    b: float


@njit(cache=True)
def textbook_rhs(model, inputs, y, mode):
    out = np.empty_like(y)
    if model.kind == DAMPED_OSCILLATOR:
        out[0] = y[1]
        out[1] = -2.0 * model.a * model.b * y[1] - model.b**2 * y[0]
    elif model.kind == VAN_DER_POL:
        out[0] = y[1]
        out[1] = model.a * (1.0 - y[0] ** 2) * y[1] - y[0]
    else:
        out[0] = -0.04 * y[0] + 1e4 * y[1] * y[2]
        out[2] = 3e7 * y[1] ** 2
        out[1] = -out[0] - out[2]
    return out


@njit(cache=True)
def textbook_jacobian(model, inputs, y, mode):
    n = y.shape[0]
    jac = np.zeros((n, n))
    if model.kind == DAMPED_OSCILLATOR:
        jac[0, 1] = 1.0
        jac[1, 0] = -model.b**2
        jac[1, 1] = -2.0 * model.a * model.b
    elif model.kind == VAN_DER_POL:
        jac[0, 1] = 1.0
        jac[1, 0] = -2.0 * model.a * y[0] * y[1] - 1.0
        jac[1, 1] = model.a * (1.0 - y[0] ** 2)
    else:
        jac[0, 0] = -0.04
        jac[0, 1] = 1e4 * y[2]
        jac[0, 2] = 1e4 * y[1]
        jac[2, 1] = 6e7 * y[1]
        jac[1, 0] = -jac[0, 0]
        jac[1, 1] = -jac[0, 1] - jac[2, 1]
        jac[1, 2] = -jac[0, 2]
    return jac


register_system(TextbookProblem, rhs=textbook_rhs, jacobian=textbook_jacobian, factor=dense_factor,
                refresh=keep_factor, solve=dense_solve, gaps=no_gaps, modes=no_modes)


def integrate_textbook(problem: TextbookProblem, y0, t_end: float, t_out=(), rtol=1e-6, atol=1e-9,
                       max_step=np.inf, max_steps=1_000_000, fixed_substeps=0):
    """Run :func:`cilia_gym.radau.integrate` on a textbook problem from t = 0."""
    options = RadauOptions(float(rtol), float(atol), float(max_step), int(max_steps), 0.0, 0.0, int(fixed_substeps))
    return integrate(problem, np.zeros(0), 0.0, np.asarray(y0, dtype=float), float(t_end),
                     np.asarray(t_out, dtype=float), options, 0.0, np.zeros(1))
