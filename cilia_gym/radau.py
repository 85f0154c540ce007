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
solved by block elimination over legs (:mod:`cilia_gym.linalg`). The whole step loop runs
in numba (one call per integration interval), so Python overhead is paid once per call.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .system import contact_flags, contact_gaps, newton_blocks, newton_factor, newton_solve, rhs_in_mode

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
NEWTON_MAXITER = 10  # Hairer uses 7; the P-law nonlinearity converges slowly (contraction ~0.5) but surely
MIN_FACTOR = 0.2
FIRST_STEP_REJECTION_FACTOR = 0.1
MAX_FACTOR = 10.0
SIMULTANEOUS = 1e-6  # step fraction within which contact events count as simultaneous
MAX_IMMEDIATE_SWITCHES = 4
NEWTON_CAP_SHRINK = 0.7
NEWTON_CAP_GROWTH = 1.1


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
    contact_switches: int = 0
    wall_s: float = 0.0

    def as_dict(self) -> dict:
        return dict(self.__dict__)


@njit(cache=True)
def rms_norm(x):
    return np.sqrt(np.mean(x * x))


@njit(cache=True)
def collocation(
    model, inputs, contact_mode, y, h, z0, scale, tol, blocks, factor_real, factor_complex, mu_real, mu_complex, ti, t_matrix
):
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
            f[i] = rhs_in_mode(model, inputs, y + z[i], contact_mode)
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



@njit(cache=True)
def predict_factor(h_abs, h_abs_old, error_norm, error_norm_old):
    """Predictive (Gustafsson) step-size factor; ``h_abs_old < 0`` means no history."""
    if error_norm_old < 0.0 or h_abs_old < 0.0 or error_norm == 0.0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_norm_old / error_norm) ** 0.25
    if error_norm == 0.0:
        return MAX_FACTOR
    return min(1.0, multiplier) * error_norm**-0.25


@njit(cache=True)
def initial_step(model, inputs, contact_mode, y, f, rtol, atol):
    """Hairer's starting-step heuristic (scipy's select_initial_step for order 5)."""
    scale = atol + np.abs(y) * rtol
    d0 = rms_norm(y / scale)
    d1 = rms_norm(f / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    f1 = rhs_in_mode(model, inputs, y + h0 * f, contact_mode)
    d2 = rms_norm((f1 - f) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.25
    return min(100.0 * h0, h1)


# status codes of radau_integrate
OK = 0
STEP_UNDERFLOW = 1
NON_FINITE = 2
MAX_STEPS = 3
SINGULAR = 4
STATUS_TEXT = {
    STEP_UNDERFLOW: "step size underflow",
    NON_FINITE: "non-finite state",
    MAX_STEPS: "max steps",
    SINGULAR: "singular Newton matrix",
}
# indices of the statistics array
STAT_STEPS, STAT_REJECTED, STAT_RHS, STAT_JAC, STAT_LU, STAT_SOLVES, STAT_NEWTON_FAIL, STAT_SWITCHES = range(8)


@njit(cache=True)
def dense_state(y_old, q, x):
    """Collocation polynomial y_old + x (q0 + x (q1 + x q2)) at the step fraction x."""
    return y_old + x * (q[:, 0] + x * (q[:, 1] + x * q[:, 2]))


@njit(cache=True)
def locate_event(model, y_old, q, contact, target_sign):
    """Step fraction in (0, 1] where the gap of ``contact`` first reaches the side
    ``target_sign`` (+1: into contact, -1: out of contact), by bisection on the dense
    output of the tentative step."""
    low = 0.0
    high = 1.0
    for _ in range(50):
        mid = 0.5 * (low + high)
        gap = contact_gaps(model, dense_state(y_old, q, mid))[contact]
        if (gap >= 0.0) == (target_sign > 0):
            high = mid
        else:
            low = mid
    return high


@njit(cache=True, nogil=True)
def radau_integrate(
    model, inputs, t, y, t_end, t_out, rtol, atol, h_abs, max_step, max_steps, event_tolerance,
    velocity_error_time, stats, progress
):
    """Integrate y' = rhs(y) from t to t_end with inputs held constant.

    ``t_out`` (sorted, within [t, t_end]) are the output times (dense output). ``h_abs``
    <= 0 asks for an automatic first step. ``stats`` (8 ints) is updated in place, and
    ``progress[0]`` holds the current time (the GIL is released, so another thread can
    show it).
    Returns (status, t, y, h_abs, outputs (len(t_out), n), number of outputs filled).

    Contact switches (Eqs. 3.22, 3.52) make the right-hand side non-smooth. The contact set
    is therefore held fixed within each step (``contact_mode``); when a tentative step
    ends with a gap beyond ``event_tolerance`` (m) on the other side, the switching time is located on
    the step's dense output, the step is redone up to that time, and the contact set is
    switched there, with a fresh Jacobian and step history.
    """
    n = y.shape[0]
    out = np.empty((t_out.shape[0], n))
    filled = 0
    while filled < t_out.shape[0] and t_out[filled] <= t:
        out[filled] = y
        filled += 1
    newton_tol = max(10.0 * 2.220446049250313e-16 / rtol, min(0.03, rtol**0.5))
    contact_mode = contact_flags(model, y)
    n_contacts = contact_mode.shape[0]
    switching = np.zeros(n_contacts, dtype=np.bool_)
    fractions = np.empty(n_contacts)
    f = rhs_in_mode(model, inputs, y, contact_mode)
    stats[STAT_RHS] += 1
    if h_abs <= 0.0:
        h_abs = initial_step(model, inputs, contact_mode, y, f, rtol, atol)
        stats[STAT_RHS] += 1
    blocks = newton_blocks(model, inputs, y, contact_mode)
    stats[STAT_JAC] += 1
    current_jac = True
    h_abs_old = -1.0
    error_norm_old = -1.0
    have_dense = False
    dense_t = t
    dense_h = 1.0
    dense_y = y.copy()
    dense_q = np.zeros((n, 3))
    step_q = np.zeros((n, 3))
    factor_h = -1.0
    factor_real = newton_factor(model, blocks, 1.0)
    factor_complex = newton_factor(model, blocks, 1.0 + 0.0j)
    # Step sizes at which the simplified Newton iteration failed (with a fresh Jacobian):
    # the nonlinearity, not the error estimate, limits the step there, so growth beyond
    # that size is relaxed slowly instead of retried at once.
    newton_cap = np.inf
    while t < t_end:
        if t_end - t <= 100.0 * (np.nextafter(t_end, np.inf) - t_end):
            # a remainder at round-off level (e.g. after an event-truncated step): finish it
            # with an explicit update instead of an implicit step of ~1e-14 s
            y = y + (t_end - t) * f
            t = t_end
            break
        if stats[STAT_STEPS] >= max_steps:
            return MAX_STEPS, t, y, h_abs, out, filled
        min_step = 10.0 * (np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
            h_abs_old = -1.0
            error_norm_old = -1.0
        elif h_abs < min_step:
            h_abs = min_step
            h_abs_old = -1.0
            error_norm_old = -1.0
        if h_abs > newton_cap:
            h_abs = newton_cap
        rejected = False
        truncated = False
        immediate_switches = 0
        while True:
            if h_abs < min_step:
                return STEP_UNDERFLOW, t, y, h_abs, out, filled
            t_new = t + h_abs
            # never leave a sliver of the interval for a last step: a step of ~1e-14 s makes
            # the Newton matrix (~1/h^2) round-off dominated and the iteration "diverge"
            if t_new > t_end or t_end - t_new < 1e-6 * h_abs:
                t_new = t_end
            h = t_new - t
            h_abs = h
            z0 = np.zeros((3, n))
            if have_dense:
                for i in range(3):
                    z0[i] = dense_state(dense_y, dense_q, (t + h * NODES[i] - dense_t) / dense_h) - y
            scale = atol + np.abs(y) * rtol
            converged = False
            n_iter = 0
            rate = -1.0
            z = z0
            while not converged:
                if factor_h != h:
                    factor_real = newton_factor(model, blocks, MU_REAL / h)
                    factor_complex = newton_factor(model, blocks, MU_COMPLEX / h)
                    stats[STAT_LU] += 2
                    factor_h = h
                    if not (factor_real[0][5] and factor_complex[0][5]):
                        return SINGULAR, t, y, h_abs, out, filled
                converged, n_iter, z, rate, evals = collocation(
                    model, inputs, contact_mode, y, h, z0, scale, newton_tol, blocks, factor_real, factor_complex,
                    MU_REAL, MU_COMPLEX, TI, T,
                )
                stats[STAT_RHS] += evals
                stats[STAT_SOLVES] += 2 * n_iter
                if not converged:
                    stats[STAT_NEWTON_FAIL] += 1
                    if current_jac:
                        break
                    blocks = newton_blocks(model, inputs, y, contact_mode)
                    stats[STAT_JAC] += 1
                    current_jac = True
                    factor_h = -1.0
            if not converged:
                newton_cap = NEWTON_CAP_SHRINK * h
                h_abs *= 0.5
                factor_h = -1.0
                stats[STAT_REJECTED] += 1
                continue
            y_new = y + z[2]
            ze = (z[0] * ERROR_WEIGHTS[0] + z[1] * ERROR_WEIGHTS[1] + z[2] * ERROR_WEIGHTS[2]) / h
            error = newton_solve(model, blocks, factor_real, MU_REAL / h, f + ze)
            stats[STAT_SOLVES] += 1
            if velocity_error_time > 0.0:
                error[n // 2:] *= min(1.0, h / velocity_error_time)
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            error_norm = rms_norm(error / scale)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            # Hairer's RADAU5 filters the estimate once more on a rejected step *and* on the
            # first step after a (re)start or a contact switch (scipy does only the former):
            # there the stiff components jump to their new quasi-steady values, and the
            # unfiltered estimate reports that jump as error.
            if (rejected or not have_dense) and error_norm > 1.0:
                error = newton_solve(
                    model, blocks, factor_real, MU_REAL / h, rhs_in_mode(model, inputs, y + error, contact_mode) + ze
                )
                stats[STAT_RHS] += 1
                stats[STAT_SOLVES] += 1
                if velocity_error_time > 0.0:
                    error[n // 2:] *= min(1.0, h / velocity_error_time)
                error_norm = rms_norm(error / scale)
            if not np.isfinite(error_norm):
                error_norm = np.inf
            if error_norm > 1.0:
                if have_dense:
                    factor = predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
                    h_abs *= max(MIN_FACTOR, safety * factor)
                else:
                    # as RADAU5: a rejected first step after a (re)start or a switch shrinks
                    # tenfold; the asymptotic h^4 prediction does not hold across the jump
                    h_abs *= FIRST_STEP_REJECTION_FACTOR
                factor_h = -1.0
                rejected = True
                stats[STAT_REJECTED] += 1
                continue
            for j in range(n):
                for c in range(3):
                    step_q[j, c] = z[0, j] * DENSE[0, c] + z[1, j] * DENSE[1, c] + z[2, j] * DENSE[2, c]
            # contact events: a gap beyond event_tolerance on the other side of the held contact set
            if truncated:
                break
            gaps = contact_gaps(model, y_new)
            first = 2.0
            for c in range(n_contacts):
                fractions[c] = 2.0
                if (contact_mode[c] == 1 and gaps[c] < -event_tolerance) or (
                    contact_mode[c] == 0 and gaps[c] > event_tolerance
                ):
                    fractions[c] = locate_event(model, y, step_q, c, 1 if contact_mode[c] == 0 else -1)
                    first = min(first, fractions[c])
            if first > 1.0:
                break
            # events within SIMULTANEOUS of the first one switch together
            for c in range(n_contacts):
                switching[c] = fractions[c] <= first + SIMULTANEOUS
            if first * h <= 10.0 * min_step or first * h <= SIMULTANEOUS * h:
                if immediate_switches >= MAX_IMMEDIATE_SWITCHES:
                    # chattering at the switching surface: accept and let the next step decide
                    truncated = True
                    break
                # the event sits at the start of the step: switch there and redo the step
                immediate_switches += 1
                for c in range(n_contacts):
                    if switching[c]:
                        contact_mode[c] = 1 - contact_mode[c]
                        stats[STAT_SWITCHES] += 1
                f = rhs_in_mode(model, inputs, y, contact_mode)
                blocks = newton_blocks(model, inputs, y, contact_mode)
                stats[STAT_RHS] += 1
                stats[STAT_JAC] += 1
                current_jac = True
                factor_h = -1.0
                have_dense = False
                rejected = False
                continue
            # redo the step up to just past the event
            h_abs = first * h * (1.0 + 1e-9)
            truncated = True
            factor_h = -1.0
            stats[STAT_REJECTED] += 1

        recompute_jac = n_iter > 2 and rate > 1e-3
        factor = min(MAX_FACTOR, safety * predict_factor(h_abs, h_abs_old, error_norm, error_norm_old))
        if not recompute_jac and factor < 1.2:
            factor = 1.0
        else:
            factor_h = -1.0
        switched = False
        if truncated:
            for c in range(n_contacts):
                if switching[c]:
                    contact_mode[c] = 1 - contact_mode[c]
                    stats[STAT_SWITCHES] += 1
                    switched = True
        f_new = rhs_in_mode(model, inputs, y_new, contact_mode)
        stats[STAT_RHS] += 1
        if not (np.all(np.isfinite(y_new)) and np.all(np.isfinite(f_new))):
            return NON_FINITE, t, y, h_abs, out, filled
        if recompute_jac or switched:
            blocks = newton_blocks(model, inputs, y_new, contact_mode)
            stats[STAT_JAC] += 1
            current_jac = True
            factor_h = -1.0
        else:
            current_jac = False
        h_abs_old = h_abs
        error_norm_old = error_norm
        dense_t = t
        dense_h = h
        dense_y = y
        dense_q[:, :] = step_q
        t = t_new
        y = y_new
        f = f_new
        h_abs = h_abs * factor
        newton_cap *= NEWTON_CAP_GROWTH
        stats[STAT_STEPS] += 1
        progress[0] = t
        while filled < t_out.shape[0] and t_out[filled] <= t:
            out[filled] = dense_state(dense_y, dense_q, (t_out[filled] - dense_t) / dense_h)
            filled += 1
        if switched:
            # the solution has a kink here: no extrapolation or step history across it
            have_dense = False
            h_abs_old = -1.0
            error_norm_old = -1.0
        else:
            have_dense = True
    while filled < t_out.shape[0]:  # only times at the end of the interval remain
        out[filled] = y
        filled += 1
    return OK, t, y, h_abs, out, filled


def check_inputs(model, inputs) -> None:
    """Raise ValueError naming the input whose shape or values are wrong."""
    legs = model.legs
    expected = {
        "base_moment": (legs,),
        "rate_target": (legs,),
        "rate_gain": (legs,),
        "shear_resultant": (legs, model.x_dofs.shape[0], model.qp_weight.shape[0]),
    }
    for name, shape in expected.items():
        value = getattr(inputs, name)
        if not isinstance(value, np.ndarray) or value.shape != shape or value.dtype != np.float64:
            raise ValueError(f"inputs.{name}: expected a float64 array of shape {shape}, got {np.shape(value)}")
        if not np.all(np.isfinite(value)):
            raise ValueError(f"inputs.{name}: expected finite values, got {value.ravel()[:6]}...")


@dataclass
class RadauSolver:
    """Radau IIA driver for one scene; inputs may change between :meth:`advance` calls.

    Each call integrates with the inputs held constant (zero-order hold) and restarts the
    step history, because the right-hand side jumps when the inputs change; the last step
    size is kept.

    ``event_tolerance`` [m] is the hysteresis of contact switching. A tip resting on the
    terrain oscillates about zero depth by tiny amounts (the penalty contact has no normal
    damping); with a hysteresis of 1e-8 m every such crossing was an event, and a robot
    with passive legs spent ~90 % of its steps on them. At the default 1e-5 m the force
    held across a switch is at most epsilon * 1e-5 (0.01 N for the thesis' epsilon = 1e3,
    0.1 % of a leg's weight); the 50 s thesis run changes by < 1e-5 of the distance
    (README, benchmarks/contact_tolerance.py).
    """

    model: object
    inputs: object
    t: float
    y: np.ndarray
    rtol: float = 1e-4
    atol: float = 1e-7
    max_step: float = np.inf
    max_steps: int = 1_000_000
    h_abs: float = 0.0
    event_tolerance: float = 1e-5
    velocity_error_time: float = 0.0
    stats: SolverStats = field(default_factory=SolverStats)

    def __post_init__(self):
        self.y = np.ascontiguousarray(self.y, dtype=float)
        self._counts = np.zeros(8, dtype=np.int64)
        nq = self.model.legs * (self.model.x_dofs.shape[0] * 4 + 4 - self.model.first_dof) + (
            3 if self.model.body_mode == 2 else 0
        )
        if self.y.shape != (2 * nq,):
            raise ValueError(f"state: expected shape ({2 * nq},) for this scene, got {self.y.shape}")
        if not np.all(np.isfinite(self.y)):
            bad = np.flatnonzero(~np.isfinite(self.y))
            raise ValueError(f"state: expected finite values, got non-finite entries at indices {bad[:10].tolist()}")
        if not (0 < self.rtol < 1 and self.atol > 0):
            raise ValueError(f"rtol, atol: expected 0 < rtol < 1 and atol > 0, got {self.rtol}, {self.atol}")

    def advance(self, t_end: float, t_out=(), on_progress=None) -> np.ndarray:
        """Integrate to ``t_end``; return states (len(t_out), n) at the requested times.

        ``on_progress(t)``, if given, is called about ten times a second from this thread
        while the integration runs in a worker thread (the numba loop releases the GIL).
        """
        t_out = np.ascontiguousarray(t_out, dtype=float)
        if not t_end > self.t:
            raise ValueError(f"t_end: expected a time after the current t = {self.t}, got {t_end}")
        if t_out.size and (np.any(np.diff(t_out) < 0) or t_out[0] < self.t or t_out[-1] > t_end):
            raise ValueError(f"t_out: expected sorted times within [{self.t}, {t_end}]")
        check_inputs(self.model, self.inputs)
        progress = np.array([self.t])
        args = (
            self.model, self.inputs, float(self.t), self.y, float(t_end), t_out,
            float(self.rtol), float(self.atol), float(self.h_abs), float(self.max_step), int(self.max_steps),
            float(self.event_tolerance), float(self.velocity_error_time), self._counts, progress,
        )
        start = time.perf_counter()
        if on_progress is None:
            status, t, y, h_abs, out, filled = radau_integrate(*args)
        else:
            box = []
            worker = threading.Thread(target=lambda: box.append(radau_integrate(*args)), daemon=True)
            worker.start()
            while worker.is_alive():
                worker.join(0.1)
                on_progress(float(progress[0]))
            if not box:
                raise SimulationDiverged(f"integration thread failed near t = {progress[0]:.6g}", float(progress[0]), "internal error")
            status, t, y, h_abs, out, filled = box[0]
            on_progress(float(progress[0]))
        self.stats.wall_s += time.perf_counter() - start
        c = self._counts
        self.stats.steps, self.stats.rejected = int(c[STAT_STEPS]), int(c[STAT_REJECTED])
        self.stats.rhs_evals, self.stats.jac_evals = int(c[STAT_RHS]), int(c[STAT_JAC])
        self.stats.factorizations, self.stats.linear_solves = int(c[STAT_LU]), int(c[STAT_SOLVES])
        self.stats.newton_failures = int(c[STAT_NEWTON_FAIL])
        self.stats.contact_switches = int(c[STAT_SWITCHES])
        self.t, self.y, self.h_abs = t, y, h_abs
        if status != OK:
            raise SimulationDiverged(
                f"integration stopped at t = {t:.9g}: {STATUS_TEXT[status]}"
                + (f" (h = {h_abs:.3g})" if status == STEP_UNDERFLOW else ""),
                t,
                STATUS_TEXT[status],
            )
        return out
