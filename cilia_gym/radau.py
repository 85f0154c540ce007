"""Adaptive Radau IIA of order 5 (Hairer & Wanner's RADAU5), in numba, generic over the system.

Why Radau IIA: the robot's spectrum holds strongly damped modes (the P-law, ~1e6 1/s; the
penalty damping 2 eta mu = 17,500 1/s) *and* lightly damped high-frequency modes close to
the imaginary axis (the legs' axial and bending modes). Radau IIA is L-stable and stiffly
accurate, so it damps the first kind and stays accurate on the second with large steps; BDF
of order > 2 is not A-stable near the imaginary axis (docs/numerics.md).

The integrator follows Hairer & Wanner, Solving ODEs II, Sec. IV.8, and its layout follows
scipy's ``integrate/_ivp/radau.py``: a collocation solve (:func:`solve_collocation`), an
error estimate (:func:`estimate_error`), a dense-output polynomial (:func:`dense_coefficients`,
:func:`dense_state`), a step-size rule (:func:`predict_factor`) and a driver
(:func:`integrate`) that also handles events. It never sees the equations: it calls the
functions a system registers for its model type (:func:`register_system`), so the same
kernels integrate the robot (:func:`cilia_gym.system.integrate_robot`) and the textbook
problems of the tests.

Beyond scipy's Radau:

* RADAU5's rules for the first step after a (re)start or an event: the error estimate is
  filtered a second time, and a rejection shrinks the step tenfold. We apply the tenfold
  shrink to a Newton failure there too, and only a Newton failure of a step that continues
  a smooth solution caps the later steps (the Newton cap): at a restart the failure
  reflects the jump of the inputs or the switch, not the step the nonlinearity allows.
* The Newton matrix may be *refreshed* at every iterate (the system's ``refresh``): the robot
  re-evaluates only the P-law's Jacobian there, which costs a refactorization of a small
  interface system, not of the whole matrix.
* Contact switches are events: the mode of every event function is held fixed within a step
  (a smooth right-hand side), switches are located on the dense output and the step is
  redone up to them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numba.core.errors import TypingError
from numba.extending import overload

from .linalg import lu_factor, lu_solve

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
NEWTON_MAXITER = 10  # Hairer uses 7; the P-law nonlinearity converges slowly but surely
# fixed steps cannot shrink when Newton contracts slowly, so they iterate as long as it contracts
FIXED_STEP_MAXITER = 20
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
FIRST_STEP_REJECTION_FACTOR = 0.1
SIMULTANEOUS = 1e-6  # step fraction within which events count as simultaneous
MAX_IMMEDIATE_SWITCHES = 4
NEWTON_CAP_SHRINK = 0.7
NEWTON_CAP_GROWTH = 1.1
EPS = 2.220446049250313e-16

# status of integrate()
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


# --- the system interface ----------------------------------------------------------------
# The integrator calls seven functions of the system it integrates. A system registers them
# for the class of its ``model`` (a NamedTuple) with :func:`register_system`; numba binds
# each call statically when it compiles the integrator for that model type (an
# ``overload``), so the compiled integrator is specialised per system and stays cacheable
# (dispatchers passed as values would make it uncacheable).
#
#   rhs(model, inputs, y, mode) -> y'
#   jacobian(model, inputs, y, mode) -> J, in any form that factor and solve understand
#   factor(model, J, c) -> F, a factorization of (c I - J) with a boolean field ``ok``
#   refresh(model, inputs, F, c, y) -> F updated at the state y (or F itself)
#   solve(model, J, F, c, b) -> x with (c I - J) x = b
#   gaps(model, y) -> (E,) event functions: >= 0 means "on"
#   modes(model, y) -> (E,) int8 mode (1 on, 0 off) of each event function, from the state
#
# ``model`` and ``inputs`` are passed through untouched; ``mode`` holds each event's side
# fixed within a step; factor, refresh and solve are called with real and complex c and b.

SYSTEM_FUNCTIONS = ("rhs", "jacobian", "factor", "refresh", "solve", "gaps", "modes")
_SYSTEMS: dict = {}


def register_system(model_class, **functions) -> None:
    """Register the numba functions of a system for models of ``model_class``."""
    missing = [name for name in SYSTEM_FUNCTIONS if name not in functions]
    unknown = [name for name in functions if name not in SYSTEM_FUNCTIONS]
    if missing or unknown:
        raise TypeError(f"register_system: expected the functions {SYSTEM_FUNCTIONS}; missing {missing}, unknown {unknown}")
    _SYSTEMS[model_class] = functions


def _registered(model, name):
    model_class = getattr(model, "instance_class", None)
    if model_class not in _SYSTEMS:
        raise TypingError(f"no system registered for models of type {model} (cilia_gym.radau.register_system)")
    return _SYSTEMS[model_class][name]


def system_rhs(model, inputs, y, mode):
    raise NotImplementedError("numba only")


def system_jacobian(model, inputs, y, mode):
    raise NotImplementedError("numba only")


def system_factor(model, jac, c):
    raise NotImplementedError("numba only")


def system_refresh(model, inputs, factor, c, y):
    raise NotImplementedError("numba only")


def system_solve(model, jac, factor, c, b):
    raise NotImplementedError("numba only")


def system_gaps(model, y):
    raise NotImplementedError("numba only")


def system_modes(model, y):
    raise NotImplementedError("numba only")


@overload(system_rhs)
def _rhs(model, inputs, y, mode):
    function = _registered(model, "rhs")
    return lambda model, inputs, y, mode: function(model, inputs, y, mode)


@overload(system_jacobian)
def _jacobian(model, inputs, y, mode):
    function = _registered(model, "jacobian")
    return lambda model, inputs, y, mode: function(model, inputs, y, mode)


@overload(system_factor)
def _factor(model, jac, c):
    function = _registered(model, "factor")
    return lambda model, jac, c: function(model, jac, c)


@overload(system_refresh)
def _refresh(model, inputs, factor, c, y):
    function = _registered(model, "refresh")
    return lambda model, inputs, factor, c, y: function(model, inputs, factor, c, y)


@overload(system_solve)
def _solve(model, jac, factor, c, b):
    function = _registered(model, "solve")
    return lambda model, jac, factor, c, b: function(model, jac, factor, c, b)


@overload(system_gaps)
def _gaps(model, y):
    function = _registered(model, "gaps")
    return lambda model, y: function(model, y)


@overload(system_modes)
def _modes(model, y):
    function = _registered(model, "modes")
    return lambda model, y: function(model, y)


class RadauOptions(NamedTuple):
    rtol: float
    atol: float
    max_step: float
    max_steps: int  # accepted steps, counted over the life of ``counts``
    event_tolerance: float  # an event fires once its gap is this far on the other side
    # second-order systems y = [q, v]: scale the velocity half of the error estimate by
    # min(1, h / velocity_error_time) (0 = off); a speed-for-accuracy option
    velocity_error_time: float
    # > 0: that many equal steps per integrate() call, no error control (fixed_steps); a
    # speed-for-accuracy option. 0: adaptive steps (the accurate default)
    fixed_substeps: int


class RadauStats(NamedTuple):
    """Counts of one :func:`integrate` call (rejected steps by cause)."""

    steps: int
    rejected_error: int
    rejected_newton: int
    rejected_event: int  # steps redone up to an event
    rhs_evals: int
    jac_evals: int
    factorizations: int  # of (c I - J), real and complex counted separately
    linear_solves: int
    newton_iterations: int
    newton_failures: int  # includes failures retried with a fresh Jacobian
    event_switches: int


class RadauResult(NamedTuple):
    status: int
    t: float
    y: np.ndarray
    h_abs: float  # the step size proposed for the next step
    outputs: np.ndarray  # (len(t_out), n)
    filled: int  # number of outputs filled
    stats: RadauStats


class Collocation(NamedTuple):
    converged: bool
    iterations: int
    z: np.ndarray  # (3, n) stage increments Z_i = Y_i - y
    rate: float  # estimated contraction of the Newton iteration (-1: unknown)
    factor_real: object
    factor_complex: object


@njit(cache=True)
def rms_norm(x):
    return np.sqrt(np.mean(x * x))


@njit(cache=True)
def transform(matrix, stages):
    """matrix (3, 3) @ stages (3, n), written out (a BLAS call costs more at this size)."""
    out = np.empty_like(stages)
    for i in range(3):
        out[i] = matrix[i, 0] * stages[0] + matrix[i, 1] * stages[1] + matrix[i, 2] * stages[2]
    return out


@njit(cache=True)
def solve_collocation(model, inputs, mode, y, h, z0, scale, tol, jac, factor_real, factor_complex, max_iterations,
                      predict_failure):
    """Simplified Newton iteration of the 3-stage collocation system (Hairer-Wanner IV.8),
    in the transformed variables W = T^-1 Z; the Newton matrix is refreshed at each iterate
    at the current end-of-step state y + Z_3.

    Gives up when the iteration diverges, after ``max_iterations``, or (with
    ``predict_failure``, Hairer-Wanner's rule for an adaptive driver, which then shrinks the
    step) as soon as its contraction predicts no convergence within ``max_iterations``."""
    n = y.shape[0]
    c_real = MU_REAL / h
    c_complex = MU_COMPLEX / h
    w = transform(TI, z0)
    z = z0.copy()
    f = np.empty((3, n))
    dw = np.empty((3, n))
    dw_norm_old = -1.0
    rate = -1.0
    converged = False
    iterations = 0
    for k in range(max_iterations):
        iterations = k + 1
        finite = True
        for i in range(3):
            f[i] = system_rhs(model, inputs, y + z[i], mode)
            if not np.all(np.isfinite(f[i])):
                finite = False
        if not finite:
            break
        y_end = y + z[2]
        factor_real = system_refresh(model, inputs, factor_real, c_real, y_end)
        factor_complex = system_refresh(model, inputs, factor_complex, c_complex, y_end)
        f_real = TI[0, 0] * f[0] + TI[0, 1] * f[1] + TI[0, 2] * f[2] - c_real * w[0]
        f_complex = (
            (TI[1, 0] + 1j * TI[2, 0]) * f[0] + (TI[1, 1] + 1j * TI[2, 1]) * f[1] + (TI[1, 2] + 1j * TI[2, 2]) * f[2]
        ) - c_complex * (w[1] + 1j * w[2])
        dw_complex = system_solve(model, jac, factor_complex, c_complex, f_complex)
        dw[0] = system_solve(model, jac, factor_real, c_real, f_real)
        dw[1] = dw_complex.real
        dw[2] = dw_complex.imag
        dw_norm = rms_norm((dw / scale).ravel())
        if dw_norm_old >= 0.0:
            rate = dw_norm / dw_norm_old
        if rate >= 1.0 or (predict_failure and rate >= 0.0 and rate ** (max_iterations - k) / (1.0 - rate) * dw_norm > tol):
            break
        w += dw
        z = transform(T, w)
        if dw_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dw_norm < tol):
            converged = True
            break
        dw_norm_old = dw_norm
    return Collocation(converged, iterations, z, rate, factor_real, factor_complex)


@njit(cache=True)
def estimate_error(model, inputs, mode, jac, factor_real, h, y, y_new, f, z, options, filter_twice):
    """Scaled RMS norm of the embedded error estimate (Hairer-Wanner IV.8, Eq. 8.19-8.20);
    ``filter_twice`` applies (c I - J)^-1 once more when the first estimate fails, as
    RADAU5 does on the first and on rejected steps. Returns (norm, rhs evaluations, solves)."""
    n = y.shape[0]
    c_real = MU_REAL / h
    ze = (z[0] * ERROR_WEIGHTS[0] + z[1] * ERROR_WEIGHTS[1] + z[2] * ERROR_WEIGHTS[2]) / h
    scale = options.atol + np.maximum(np.abs(y), np.abs(y_new)) * options.rtol
    error = system_solve(model, jac, factor_real, c_real, f + ze)
    velocity_weight = 1.0
    if options.velocity_error_time > 0.0:
        velocity_weight = min(1.0, h / options.velocity_error_time)
        error[n // 2:] *= velocity_weight
    error_norm = rms_norm(error / scale)
    rhs_evals = 0
    solves = 1
    if filter_twice and error_norm > 1.0:
        error = system_solve(model, jac, factor_real, c_real, system_rhs(model, inputs, y + error, mode) + ze)
        error[n // 2:] *= velocity_weight
        error_norm = rms_norm(error / scale)
        rhs_evals = 1
        solves = 2
    if not np.isfinite(error_norm):
        error_norm = np.inf
    return error_norm, rhs_evals, solves


@njit(cache=True)
def predict_factor(h_abs, h_abs_old, error_norm, error_norm_old):
    """Predictive (Gustafsson) step-size factor; ``h_abs_old < 0`` means no history."""
    if error_norm == 0.0:
        return MAX_FACTOR
    if error_norm_old < 0.0 or h_abs_old < 0.0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_norm_old / error_norm) ** 0.25
    return min(1.0, multiplier) * error_norm**-0.25


@njit(cache=True)
def initial_step(model, inputs, mode, y, f, rtol, atol):
    """Hairer's starting-step heuristic (scipy's select_initial_step for order 5)."""
    scale = atol + np.abs(y) * rtol
    d0 = rms_norm(y / scale)
    d1 = rms_norm(f / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    f1 = system_rhs(model, inputs, y + h0 * f, mode)
    d2 = rms_norm((f1 - f) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.25
    return min(100.0 * h0, h1)


@njit(cache=True)
def dense_coefficients(z):
    """Coefficients q (n, 3) of the collocation polynomial of a step with stages z."""
    n = z.shape[1]
    q = np.empty((n, 3))
    for j in range(n):
        for c in range(3):
            q[j, c] = z[0, j] * DENSE[0, c] + z[1, j] * DENSE[1, c] + z[2, j] * DENSE[2, c]
    return q


@njit(cache=True)
def dense_state(y_old, q, x):
    """Collocation polynomial y_old + x (q0 + x (q1 + x q2)) at the step fraction x."""
    return y_old + x * (q[:, 0] + x * (q[:, 1] + x * q[:, 2]))


@njit(cache=True)
def locate_event(model, y_old, q, event, target_sign):
    """Step fraction in (0, 1] where event function ``event`` first reaches the side
    ``target_sign`` (+1: on, -1: off), by bisection on the dense output of the step."""
    low = 0.0
    high = 1.0
    for _ in range(50):
        mid = 0.5 * (low + high)
        gap = system_gaps(model, dense_state(y_old, q, mid))[event]
        if (gap >= 0.0) == (target_sign > 0):
            high = mid
        else:
            low = mid
    return high


@njit(cache=True)
def first_event(model, y, y_new, q, mode, event_tolerance, fractions):
    """Step fraction of the earliest event in the step (> 1 if none): an event function
    beyond ``event_tolerance`` on the other side of its held mode at the step's end."""
    gaps = system_gaps(model, y_new)
    first = 2.0
    for c in range(mode.shape[0]):
        fractions[c] = 2.0
        if (mode[c] == 1 and gaps[c] < -event_tolerance) or (mode[c] == 0 and gaps[c] > event_tolerance):
            fractions[c] = locate_event(model, y, q, c, 1 if mode[c] == 0 else -1)
            first = min(first, fractions[c])
    return first


class FixedStepResult(NamedTuple):
    finished: bool  # False: a substep's Newton iteration failed; (t, y) is where
    t: float
    y: np.ndarray
    filled: int
    stats: RadauStats


@njit(cache=True)
def fixed_steps(model, inputs, t, y, t_end, t_out, options, out):
    """``options.fixed_substeps`` equal Radau IIA steps from t to t_end, without error
    control or event location: the contact set is taken from the state at the start of each
    substep, the Jacobian is re-evaluated only when that set changes (or Newton fails), and
    every substep reuses one factorization. A speed-for-accuracy mode (fixed-step implicit
    integration, as DisMech-RL does); its error is measured, not controlled
    (``python -m benchmarks.validation.transition_error``). Stops early (``finished`` False) when a
    substep's Newton iteration fails (:func:`integrate` then goes on adaptively)."""
    filled = 0
    while filled < t_out.shape[0] and t_out[filled] <= t:
        out[filled] = y
        filled += 1
    substeps = options.fixed_substeps
    h = (t_end - t) / substeps
    newton_tol = max(10.0 * EPS / options.rtol, min(0.03, options.rtol**0.5))
    steps = rhs_evals = jac_evals = factorizations = linear_solves = newton_iterations = newton_failures = 0
    switches = 0
    mode = system_modes(model, y)
    jac = system_jacobian(model, inputs, y, mode)
    factor_real = system_factor(model, jac, MU_REAL / h)
    factor_complex = system_factor(model, jac, MU_COMPLEX / h)
    jac_evals += 1
    factorizations += 2
    z0 = np.zeros((3, y.shape[0]))
    t_start = t
    for k in range(substeps):
        t_new = t_end if k == substeps - 1 else t_start + (k + 1) * h
        new_mode = system_modes(model, y)
        changed = False
        for c in range(mode.shape[0]):
            if new_mode[c] != mode[c]:
                changed = True
                switches += 1
        fresh = k == 0
        if changed:
            mode = new_mode
        scale = options.atol + np.abs(y) * options.rtol
        for attempt in range(2):
            if changed or attempt == 1:
                jac = system_jacobian(model, inputs, y, mode)
                factor_real = system_factor(model, jac, MU_REAL / h)
                factor_complex = system_factor(model, jac, MU_COMPLEX / h)
                jac_evals += 1
                factorizations += 2
                fresh = True
                if changed:
                    z0[:, :] = 0.0
            solution = solve_collocation(model, inputs, mode, y, h, z0, scale, newton_tol, jac, factor_real,
                                         factor_complex, FIXED_STEP_MAXITER, False)
            rhs_evals += 3 * solution.iterations
            linear_solves += 2 * solution.iterations
            newton_iterations += solution.iterations
            if solution.converged:
                break
            newton_failures += 1
            if fresh:
                break  # a fresh Jacobian did not help either
        if not solution.converged:
            break
        factor_real = solution.factor_real
        factor_complex = solution.factor_complex
        y_new = y + solution.z[2]
        if not np.all(np.isfinite(y_new)):
            break
        q = dense_coefficients(solution.z)
        while filled < t_out.shape[0] and t_out[filled] <= t_new:
            out[filled] = dense_state(y, q, (t_out[filled] - t) / h)
            filled += 1
        # the next substep starts from the collocation polynomial extrapolated
        for i in range(3):
            z0[i] = dense_state(y, q, 1.0 + NODES[i]) - y_new
        t = t_new
        y = y_new
        steps += 1
    stats = RadauStats(steps, 0, newton_failures, 0, rhs_evals, jac_evals, factorizations, linear_solves,
                       newton_iterations, newton_failures, switches)
    return FixedStepResult(t >= t_end, t, y, filled, stats)


@njit(cache=True, nogil=True)
def integrate(model, inputs, t, y, t_end, t_out, options, h_abs, progress):
    """Integrate y' = rhs(y) from t to t_end with the inputs held constant.

    ``t_out`` (sorted, within [t, t_end]) are the output times (dense output). ``h_abs``
    <= 0 asks for an automatic first step. ``progress[0]`` holds the current time (the GIL
    is released, so another thread can show it). Returns a :class:`RadauResult`.

    Events: the mode of every event function is held fixed within each step; when a
    tentative step ends with a gap beyond ``options.event_tolerance`` on the other side,
    the switching time is located on the step's dense output, the step is redone up to
    that time and the mode switched there, with a fresh Jacobian and no step history.

    With ``options.fixed_substeps`` > 0 the interval is covered by :func:`fixed_steps`
    instead, and adaptively from where a fixed step fails.
    """
    out = np.empty((t_out.shape[0], y.shape[0]))
    if options.fixed_substeps > 0:
        fixed = fixed_steps(model, inputs, t, y, t_end, t_out, options, out)
        if fixed.finished:
            return RadauResult(OK, t_end, fixed.y, (t_end - t) / options.fixed_substeps, out, fixed.filled, fixed.stats)
        rest = adaptive(model, inputs, fixed.t, fixed.y, t_end, t_out, options, 0.0, progress, out, fixed.filled)
        return RadauResult(rest.status, rest.t, rest.y, rest.h_abs, rest.outputs, rest.filled,
                           add_stats(fixed.stats, rest.stats))
    return adaptive(model, inputs, t, y, t_end, t_out, options, h_abs, progress, out, 0)


@njit(cache=True)
def add_stats(a, b):
    return RadauStats(a.steps + b.steps, a.rejected_error + b.rejected_error, a.rejected_newton + b.rejected_newton,
                      a.rejected_event + b.rejected_event, a.rhs_evals + b.rhs_evals, a.jac_evals + b.jac_evals,
                      a.factorizations + b.factorizations, a.linear_solves + b.linear_solves,
                      a.newton_iterations + b.newton_iterations, a.newton_failures + b.newton_failures,
                      a.event_switches + b.event_switches)


@njit(cache=True)
def adaptive(model, inputs, t, y, t_end, t_out, options, h_abs, progress, out, filled):  # noqa: C901
    """The adaptive stepping of :func:`integrate`, filling ``out`` from row ``filled`` on.

    One loop on purpose: the step history, factorizations and dense output it carries would
    otherwise travel between kernels by value at every step."""
    n = y.shape[0]
    while filled < t_out.shape[0] and t_out[filled] <= t:
        out[filled] = y
        filled += 1
    steps = rejected_error = rejected_newton = rejected_event = 0
    rhs_evals = jac_evals = factorizations = linear_solves = newton_iterations = newton_failures = switches = 0
    newton_tol = max(10.0 * EPS / options.rtol, min(0.03, options.rtol**0.5))
    mode = system_modes(model, y)
    switching = np.zeros(mode.shape[0], dtype=np.bool_)
    fractions = np.empty(mode.shape[0])
    f = system_rhs(model, inputs, y, mode)
    rhs_evals += 1
    if h_abs <= 0.0:
        h_abs = initial_step(model, inputs, mode, y, f, options.rtol, options.atol)
        rhs_evals += 1
    jac = system_jacobian(model, inputs, y, mode)
    jac_evals += 1
    current_jac = True
    # factor for the step size the first attempt will take (see the step loop)
    factor_h = min(h_abs, options.max_step)
    if t + factor_h > t_end or t_end - (t + factor_h) < 1e-6 * factor_h:
        factor_h = t_end - t
    factor_real = system_factor(model, jac, MU_REAL / factor_h)
    factor_complex = system_factor(model, jac, MU_COMPLEX / factor_h)
    factorizations += 2
    h_abs_old = -1.0
    error_norm_old = -1.0
    have_dense = False  # False on the first step after a (re)start or a switch
    dense_t = t
    dense_h = 1.0
    dense_y = y.copy()
    dense_q = np.zeros((n, 3))
    # Step sizes at which the simplified Newton iteration failed with a fresh Jacobian: the
    # nonlinearity, not the error estimate, limits the step there, so growth beyond that
    # size is relaxed slowly instead of retried at once.
    newton_cap = np.inf
    status = OK
    while t < t_end:
        if t_end - t <= 100.0 * (np.nextafter(t_end, np.inf) - t_end):
            # a remainder at round-off level (e.g. after an event-truncated step): finish it
            # with an explicit update instead of an implicit step of ~1e-14 s
            y = y + (t_end - t) * f
            t = t_end
            break
        if steps >= options.max_steps:
            status = MAX_STEPS
            break
        min_step = 10.0 * (np.nextafter(t, np.inf) - t)
        if h_abs > options.max_step:
            h_abs = options.max_step
            h_abs_old = -1.0
            error_norm_old = -1.0
        elif h_abs < min_step:
            h_abs = min_step
            h_abs_old = -1.0
            error_norm_old = -1.0
        h_abs = min(h_abs, newton_cap)
        rejected = False
        truncated = False
        immediate_switches = 0
        # --- attempt steps until one is accepted ---------------------------------------
        while True:
            if h_abs < min_step:
                status = STEP_UNDERFLOW
                break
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
            scale = options.atol + np.abs(y) * options.rtol
            while True:
                if factor_h != h:
                    factor_real = system_factor(model, jac, MU_REAL / h)
                    factor_complex = system_factor(model, jac, MU_COMPLEX / h)
                    factorizations += 2
                    factor_h = h
                    if not (factor_real.ok and factor_complex.ok):
                        status = SINGULAR
                        break
                solution = solve_collocation(
                    model, inputs, mode, y, h, z0, scale, newton_tol, jac, factor_real, factor_complex, NEWTON_MAXITER, True
                )
                factor_real = solution.factor_real
                factor_complex = solution.factor_complex
                rhs_evals += 3 * solution.iterations
                linear_solves += 2 * solution.iterations
                newton_iterations += solution.iterations
                if solution.converged:
                    break
                newton_failures += 1
                if current_jac:
                    break
                jac = system_jacobian(model, inputs, y, mode)
                jac_evals += 1
                current_jac = True
                factor_h = -1.0
            if status != OK:
                break
            if not solution.converged:
                if have_dense:  # see the module docstring: only a smooth step sets the cap
                    newton_cap = NEWTON_CAP_SHRINK * h
                    h_abs *= 0.5
                else:
                    h_abs *= FIRST_STEP_REJECTION_FACTOR
                factor_h = -1.0
                rejected_newton += 1
                continue
            z = solution.z
            y_new = y + z[2]
            error_norm, evals, solves = estimate_error(
                model, inputs, mode, jac, factor_real, h, y, y_new, f, z, options, rejected or not have_dense
            )
            rhs_evals += evals
            linear_solves += solves
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + solution.iterations)
            if error_norm > 1.0:
                if have_dense:
                    h_abs *= max(MIN_FACTOR, safety * predict_factor(h_abs, h_abs_old, error_norm, error_norm_old))
                else:
                    # RADAU5: the h^4 prediction does not hold across a restart or a switch
                    h_abs *= FIRST_STEP_REJECTION_FACTOR
                factor_h = -1.0
                rejected = True
                rejected_error += 1
                continue
            step_q = dense_coefficients(z)
            if truncated:
                break
            first = first_event(model, y, y_new, step_q, mode, options.event_tolerance, fractions)
            if first > 1.0:
                break
            # events within SIMULTANEOUS of the first one switch together
            for c in range(mode.shape[0]):
                switching[c] = fractions[c] <= first + SIMULTANEOUS
            if first * h <= 10.0 * min_step or first * h <= SIMULTANEOUS * h:
                if immediate_switches >= MAX_IMMEDIATE_SWITCHES:
                    # chattering at the switching surface: accept and let the next step decide
                    truncated = True
                    break
                # the event sits at the start of the step: switch there and redo the step
                immediate_switches += 1
                for c in range(mode.shape[0]):
                    if switching[c]:
                        mode[c] = 1 - mode[c]
                        switches += 1
                f = system_rhs(model, inputs, y, mode)
                jac = system_jacobian(model, inputs, y, mode)
                rhs_evals += 1
                jac_evals += 1
                current_jac = True
                factor_h = -1.0
                have_dense = False
                rejected = False
                continue
            # redo the step up to just past the event
            h_abs = first * h * (1.0 + 1e-9)
            truncated = True
            factor_h = -1.0
            rejected_event += 1
        if status != OK:
            break
        # --- accept the step ----------------------------------------------------------
        recompute_jac = solution.iterations > 2 and solution.rate > 1e-3
        factor = min(MAX_FACTOR, safety * predict_factor(h_abs, h_abs_old, error_norm, error_norm_old))
        if not recompute_jac and factor < 1.2:
            factor = 1.0  # keep h, and with it the factorization
        else:
            factor_h = -1.0
        switched = False
        if truncated:
            for c in range(mode.shape[0]):
                if switching[c]:
                    mode[c] = 1 - mode[c]
                    switches += 1
                    switched = True
        f_new = system_rhs(model, inputs, y_new, mode)
        rhs_evals += 1
        if not (np.all(np.isfinite(y_new)) and np.all(np.isfinite(f_new))):
            status = NON_FINITE
            break
        if recompute_jac or switched:
            jac = system_jacobian(model, inputs, y_new, mode)
            jac_evals += 1
            current_jac = True
            factor_h = -1.0
        else:
            current_jac = False
        h_abs_old = h_abs
        error_norm_old = error_norm
        dense_t = t
        dense_h = h
        dense_y = y
        dense_q = step_q
        t = t_new
        y = y_new
        f = f_new
        h_abs = h_abs * factor
        newton_cap *= NEWTON_CAP_GROWTH
        steps += 1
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
    if status == OK:
        while filled < t_out.shape[0]:  # only times at the end of the interval remain
            out[filled] = y
            filled += 1
    stats = RadauStats(steps, rejected_error, rejected_newton, rejected_event, rhs_evals, jac_evals, factorizations,
                       linear_solves, newton_iterations, newton_failures, switches)
    return RadauResult(status, t, y, h_abs, out, filled, stats)


# --- dense systems: any y' = f(y) with a dense Jacobian (textbook problems, tests) -----------


class DenseFactor(NamedTuple):
    lu: np.ndarray
    pivots: np.ndarray
    ok: bool


@njit(cache=True)
def dense_factor(model, jac, c):
    """Factor (c I - J) of a dense Jacobian (real or complex c)."""
    n = jac.shape[0]
    lu = -(0.0 * c + jac)
    for i in range(n):
        lu[i, i] += c
    pivots = np.empty(n, dtype=np.int64)
    ok = lu_factor(lu, pivots)
    return DenseFactor(lu, pivots, ok)


@njit(cache=True)
def dense_solve(model, jac, factor, c, b):
    x = b.copy()
    lu_solve(factor.lu, factor.pivots, x)
    return x


@njit(cache=True)
def keep_factor(model, inputs, factor, c, y):
    """A ``refresh`` that keeps the Newton matrix of the step (plain RADAU5)."""
    return factor


@njit(cache=True)
def no_gaps(model, y):
    return np.empty(0)


@njit(cache=True)
def no_modes(model, y):
    return np.empty(0, dtype=np.int8)
