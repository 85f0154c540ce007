"""Adaptive Radau IIA (order 5) for M(q) qdd = F(q, qdot), with structured linear algebra.

Why Radau IIA: the robot's spectrum holds strongly damped modes (the P-law, ~1e6 1/s;
the penalty damping 2 eta mu = 17,500 1/s) *and* lightly damped high-frequency modes close
to the imaginary axis (axial and bending modes of the legs). Radau IIA is L-stable and
stiffly accurate, so it damps the first kind and stays accurate on the second with large
steps; BDF of order > 2 is not A-stable near the imaginary axis and is forced to tiny
steps there (see README, benchmarks/).

The step-size controller, error estimate, Newton iteration and dense output follow
Hairer & Wanner, Solving ODEs II, Sec. IV.8 as implemented in scipy's ``Radau``. What
differs is the linear algebra: each Newton system (c I - J) of the first-order system is
reduced to the positions, E(c) = c^2 M - c dF/dv - dF/dq (size nq instead of 2 nq), and
solved by block elimination over legs (:mod:`cilia_gym.linalg`). The collocation Newton
loop runs in numba.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .system import newton_blocks, newton_factor, newton_solve, rhs

S6 = 6**0.5
NODES = np.array([(4 - S6) / 10, (4 + S6) / 10, 1.0])
ERROR_WEIGHTS = np.array([-13 - 7 * S6, -13 + 7 * S6, -1]) / 3
MU_REAL = 3 + 3 ** (2 / 3) - 3 ** (1 / 3)
MU_COMPLEX = 3 + 0.5 * (3 ** (1 / 3) - 3 ** (2 / 3)) - 0.5j * (3 ** (5 / 6) + 3 ** (7 / 6))
T = np.array(
    [
        [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
        [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
        [1, 1, 0],
    ]
)
TI = np.array(
    [
        [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
        [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
        [0.50287263494578682, -2.57192694985560522, 0.59603920482822492],
    ]
)
DENSE = np.array(
    [
        [13 / 3 + 7 * S6 / 3, -23 / 3 - 22 * S6 / 3, 10 / 3 + 5 * S6],
        [13 / 3 - 7 * S6 / 3, -23 / 3 + 22 * S6 / 3, 10 / 3 - 5 * S6],
        [1 / 3, -8 / 3, 10 / 3],
    ]
)
NEWTON_MAXITER = 6
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0


class SimulationDiverged(RuntimeError):
    """The integration cannot continue; ``time`` and ``cause`` say where and why."""

    def __init__(self, message: str, time: float, cause: str):
        super().__init__(message)
        self.time = time
        self.cause = cause


@dataclass
class SolverStats:
    steps: int = 0
    rejected: int = 0
    rhs_evals: int = 0
    jac_evals: int = 0
    factorizations: int = 0
    linear_solves: int = 0
    newton_failures: int = 0
    wall_s: float = 0.0

    def as_dict(self) -> dict:
        return dict(self.__dict__)


@njit(cache=True)
def rms_norm(x):
    return np.sqrt(np.mean(x * x))


@njit(cache=True)
def collocation(model, inputs, y, h, z0, scale, tol, blocks, factor_real, factor_complex, mu_real, mu_complex, ti, t_matrix):
    """Simplified Newton iteration of the 3-stage collocation system.

    Returns (converged, iterations, Z (3, n), rate, rhs evaluations)."""
    n = y.shape[0]
    c_real = mu_real / h
    c_complex = mu_complex / h
    w = ti @ z0
    z = z0.copy()
    f = np.empty((3, n))
    dw = np.empty((3, n))
    dw_norm_old = -1.0
    rate = -1.0
    converged = False
    evals = 0
    iterations = 0
    for k in range(NEWTON_MAXITER):
        iterations = k + 1
        finite = True
        for i in range(3):
            f[i] = rhs(model, inputs, y + z[i])
            evals += 1
            if not np.all(np.isfinite(f[i])):
                finite = False
        if not finite:
            break
        f_real = ti[0, 0] * f[0] + ti[0, 1] * f[1] + ti[0, 2] * f[2] - c_real * w[0]
        f_complex = (
            (ti[1, 0] + 1j * ti[2, 0]) * f[0] + (ti[1, 1] + 1j * ti[2, 1]) * f[1] + (ti[1, 2] + 1j * ti[2, 2]) * f[2]
        ) - c_complex * (w[1] + 1j * w[2])
        dw_real = newton_solve(model, blocks, factor_real, c_real, f_real)
        dw_complex = newton_solve(model, blocks, factor_complex, c_complex, f_complex.astype(np.complex128))
        dw[0] = dw_real
        dw[1] = dw_complex.real
        dw[2] = dw_complex.imag
        dw_norm = rms_norm((dw / scale).ravel())
        if dw_norm_old >= 0.0:
            rate = dw_norm / dw_norm_old
        if rate >= 0.0 and (rate >= 1.0 or rate ** (NEWTON_MAXITER - k) / (1.0 - rate) * dw_norm > tol):
            break
        w += dw
        z = t_matrix @ w
        if dw_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dw_norm < tol):
            converged = True
            break
        dw_norm_old = dw_norm
    return converged, iterations, z, rate, evals


def _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old):
    if error_norm_old is None or h_abs_old is None or error_norm == 0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_norm_old / error_norm) ** 0.25
    with np.errstate(divide="ignore"):
        return min(1.0, multiplier) * error_norm**-0.25


@dataclass
class RadauSolver:
    """Radau IIA driver for one scene and one set of inputs (set ``inputs`` between calls).

    ``advance(t_end, t_out)`` integrates from the current state to ``t_end`` and returns the
    dense-output states at the requested times ``t_out`` (all within the interval).
    """

    model: object
    inputs: object
    t: float
    y: np.ndarray
    rtol: float = 1e-4
    atol: float = 1e-7
    max_step: float = np.inf
    first_step: float | None = None
    max_steps: int = 1_000_000
    stats: SolverStats = field(default_factory=SolverStats)

    def __post_init__(self):
        self.y = np.ascontiguousarray(self.y, dtype=float)
        self.newton_tol = max(10 * np.finfo(float).eps / self.rtol, min(0.03, self.rtol**0.5))
        self.f = self._rhs(self.y)
        self.h_abs = self.first_step if self.first_step else self._initial_step()
        self.h_abs_old = None
        self.error_norm_old = None
        self.blocks = self._jacobian(self.y)
        self.current_jac = True
        self.factors = None
        self.factor_h = None
        self.dense = None  # (t_old, h, y_old, Q)

    # -- wrappers that count work ------------------------------------------------------
    def _rhs(self, y):
        self.stats.rhs_evals += 1
        return rhs(self.model, self.inputs, y)

    def _jacobian(self, y):
        self.stats.jac_evals += 1
        return newton_blocks(self.model, self.inputs, y)

    def _factor(self, h):
        self.stats.factorizations += 2
        real = newton_factor(self.model, self.blocks, MU_REAL / h)
        complex_ = newton_factor(self.model, self.blocks, MU_COMPLEX / h)
        if not (real[0][-1] and complex_[0][-1]):
            raise SimulationDiverged(f"singular Newton matrix at t = {self.t:.6g}", self.t, "singular Newton matrix")
        return real, complex_

    def _initial_step(self):
        # Hairer's starting step heuristic (as scipy's select_initial_step, order 5)
        scale = self.atol + np.abs(self.y) * self.rtol
        d0 = rms_norm(self.y / scale)
        d1 = rms_norm(self.f / scale)
        h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        y1 = self.y + h0 * self.f
        f1 = self._rhs(y1)
        d2 = rms_norm((f1 - self.f) / scale) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1 / 4)
        return min(100 * h0, h1)

    def reset_inputs(self, inputs):
        """Change the held inputs: the right-hand side jumps, so restart the step memory."""
        self.inputs = inputs
        self.f = self._rhs(self.y)
        self.blocks = self._jacobian(self.y)
        self.current_jac = True
        self.factors = None
        self.dense = None
        self.h_abs_old = None
        self.error_norm_old = None

    # -- one step ------------------------------------------------------------------------
    def step(self, t_bound: float) -> None:
        t, y = self.t, self.y
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if self.h_abs > self.max_step:
            h_abs, h_abs_old, error_norm_old = self.max_step, None, None
        elif self.h_abs < min_step:
            h_abs, h_abs_old, error_norm_old = min_step, None, None
        else:
            h_abs, h_abs_old, error_norm_old = self.h_abs, self.h_abs_old, self.error_norm_old
        rejected = False
        while True:
            if h_abs < min_step:
                raise SimulationDiverged(
                    f"step size underflow at t = {t:.9g} (h = {h_abs:.3g}): the dynamics cannot be resolved",
                    t,
                    "step size underflow",
                )
            h = h_abs
            t_new = t + h
            if t_new > t_bound:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            if self.dense is None:
                z0 = np.zeros((3, y.shape[0]))
            else:
                z0 = self._dense_eval(t + h * NODES) - y
            scale = self.atol + np.abs(y) * self.rtol
            converged = False
            while not converged:
                if self.factors is None or self.factor_h != h:
                    self.factors = self._factor(h)
                    self.factor_h = h
                converged, n_iter, z, rate, evals = collocation(
                    self.model, self.inputs, y, h, z0, scale, self.newton_tol, self.blocks,
                    self.factors[0], self.factors[1], MU_REAL, MU_COMPLEX, TI, T,
                )
                self.stats.rhs_evals += evals
                self.stats.linear_solves += 2 * n_iter
                if not converged:
                    self.stats.newton_failures += 1
                    if self.current_jac:
                        break
                    self.blocks = self._jacobian(y)
                    self.current_jac = True
                    self.factors = None
            if not converged:
                h_abs *= 0.5
                self.factors = None
                self.stats.rejected += 1
                continue
            y_new = y + z[-1]
            ze = (z.T @ ERROR_WEIGHTS) / h
            error = newton_solve(self.model, self.blocks, self.factors[0], MU_REAL / h, self.f + ze)
            self.stats.linear_solves += 1
            scale = self.atol + np.maximum(np.abs(y), np.abs(y_new)) * self.rtol
            error_norm = rms_norm(error / scale)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            if rejected and error_norm > 1:
                error = newton_solve(
                    self.model, self.blocks, self.factors[0], MU_REAL / h, self._rhs(y + error) + ze
                )
                self.stats.linear_solves += 1
                error_norm = rms_norm(error / scale)
            if not np.isfinite(error_norm):
                error_norm = np.inf
            if error_norm > 1:
                factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
                h_abs *= max(MIN_FACTOR, safety * factor)
                self.factors = None
                rejected = True
                self.stats.rejected += 1
                continue
            break

        recompute_jac = n_iter > 2 and rate > 1e-3
        factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
        factor = min(MAX_FACTOR, safety * factor)
        if not recompute_jac and factor < 1.2:
            factor = 1.0
        else:
            self.factors = None
        f_new = self._rhs(y_new)
        if not np.all(np.isfinite(y_new)) or not np.all(np.isfinite(f_new)):
            raise SimulationDiverged(f"non-finite state at t = {t_new:.9g}", t_new, "non-finite state")
        if recompute_jac:
            self.blocks = self._jacobian(y_new)
            self.current_jac = True
        else:
            self.current_jac = False
        self.h_abs_old = self.h_abs
        self.error_norm_old = error_norm
        self.h_abs = h_abs * factor
        self.dense = (t, t_new - t, y, z.T @ DENSE)
        self.t, self.y, self.f = t_new, y_new, f_new
        self.stats.steps += 1

    def _dense_eval(self, times):
        t_old, h, y_old, q = self.dense
        x = (np.atleast_1d(times) - t_old) / h
        powers = np.cumprod(np.tile(x, (3, 1)), axis=0)  # x, x^2, x^3
        return (q @ powers).T + y_old

    def advance(self, t_end: float, t_out=()) -> np.ndarray:
        """Integrate to ``t_end``; return states (len(t_out), n) at the requested times."""
        t_out = np.asarray(t_out, dtype=float)
        out = np.empty((len(t_out), self.y.shape[0]))
        start = time.perf_counter()
        i = 0
        while i < len(t_out) and t_out[i] <= self.t:
            out[i] = self.y
            i += 1
        while self.t < t_end:
            if self.stats.steps >= self.max_steps:
                raise SimulationDiverged(
                    f"reached solver.max_steps = {self.max_steps} at t = {self.t:.6g}", self.t, "max steps"
                )
            self.step(t_end)
            j = i
            while j < len(t_out) and t_out[j] <= self.t:
                j += 1
            if j > i:
                out[i:j] = self._dense_eval(t_out[i:j])
                i = j
        self.stats.wall_s += time.perf_counter() - start
        return out
