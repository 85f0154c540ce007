"""The robot's integrator as a Python object: validated inputs, statistics, clear failures.

:class:`RadauSolver` drives :func:`cilia_gym.system.integrate_robot` (the generic Radau IIA of
:mod:`cilia_gym.radau` on the robot's equations) over successive intervals whose inputs may
change (an RL env's control steps).
"""

from __future__ import annotations

import sys
import threading
import time
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from .radau import OK, STATUS_TEXT, STEP_UNDERFLOW, RadauOptions, RadauStats
from .system import integrate_robot, integrate_robot_into, state_sizes


class SimulationDiverged(RuntimeError):
    """The integration cannot continue; ``time`` and ``cause`` say where and why."""

    def __init__(self, message: str, time: float, cause: str):
        super().__init__(message)
        self.time = time
        self.cause = cause


@dataclass
class SolverStats:
    """Counts accumulated over every interval of one solver (see :class:`~cilia_gym.radau.RadauStats`)."""

    steps: int = 0
    rejected: int = 0  # all causes
    rejected_error: int = 0
    rejected_newton: int = 0
    rejected_event: int = 0
    rhs_evals: int = 0
    jac_evals: int = 0
    factorizations: int = 0
    linear_solves: int = 0
    newton_iterations: int = 0
    newton_failures: int = 0
    contact_switches: int = 0
    wall_s: float = 0.0

    def add(self, counts) -> None:
        """Add the :class:`~cilia_gym.radau.RadauStats` of one interval."""
        for name in ("steps", "rejected_error", "rejected_newton", "rejected_event", "rhs_evals", "jac_evals",
                     "factorizations", "linear_solves", "newton_iterations", "newton_failures"):
            setattr(self, name, getattr(self, name) + int(getattr(counts, name)))
        self.contact_switches += int(counts.event_switches)
        self.rejected = self.rejected_error + self.rejected_newton + self.rejected_event

    @classmethod
    def from_row(cls, row) -> "SolverStats":
        """Counts given as an int row in RadauStats order (:func:`cilia_gym.envs.kernels.step_robot`)."""
        stats = cls()
        stats.add(RadauStats(*(int(value) for value in row)))
        return stats

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


_ANNOUNCED: set = set()


def is_cached(kernel) -> bool | None:
    """Whether numba's on-disk cache holds compiled code of ``kernel`` (None: unknown, numba's
    internals changed)."""
    try:
        return Path(kernel._cache._cache_file._index_path).exists()
    except AttributeError:
        return None


def announce_compilation(kernel) -> None:
    """Say once per process when a numba kernel is about to be compiled rather than loaded
    from its cache: the first run on a machine compiles for 1-2 minutes in silence."""
    if kernel in _ANNOUNCED:
        return
    _ANNOUNCED.add(kernel)
    if is_cached(kernel) is False and not kernel.signatures:
        print(f"cilia_gym: compiling the numba kernels behind {kernel.__name__} (first run only; "
              "1-2 minutes, later runs load them from the cache)", file=sys.stderr, flush=True)


def checked_inputs(model, inputs):
    """``inputs`` with C-contiguous arrays (any other layout is a different numba type, and
    would compile the integrator again); ValueError names an input whose shape or values
    are wrong."""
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
    return inputs._replace(**{name: np.ascontiguousarray(getattr(inputs, name)) for name in expected})


@dataclass
class RadauSolver:
    """Radau IIA driver for one scene; inputs may change between :meth:`advance` calls.

    Each call integrates with the inputs held constant (zero-order hold) and restarts the
    step history, because the right-hand side jumps when the inputs change; the last step
    size is kept.

    ``event_tolerance`` [m] is the hysteresis of contact switching: a held contact switches
    once its gap is that far on the other side. A tip resting on the terrain oscillates about
    zero depth by tiny amounts (the penalty contact has no normal damping), so without it
    every round-off crossing would be an event. The force held across a switch is at most
    epsilon * event_tolerance (docs/numerics.md). ``velocity_error_time``: see
    :class:`~cilia_gym.radau.RadauOptions`.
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
        nq = int(state_sizes(self.model)[2])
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
        inputs = checked_inputs(self.model, self.inputs)
        progress = np.array([self.t])
        options = RadauOptions(float(self.rtol), float(self.atol), float(self.max_step),
                               int(self.max_steps - self.stats.steps), float(self.event_tolerance),
                               float(self.velocity_error_time), 0)
        args = (self.model, inputs, float(self.t), self.y, float(t_end), t_out, options, float(self.h_abs), progress)
        announce_compilation(integrate_robot_into)
        start = time.perf_counter()
        if on_progress is None:
            result = integrate_robot(*args)
        else:
            box = []
            worker = threading.Thread(target=lambda: box.append(integrate_robot(*args)), daemon=True)
            worker.start()
            while worker.is_alive():
                worker.join(0.1)
                on_progress(float(progress[0]))
            if not box:
                raise SimulationDiverged(f"integration thread failed near t = {progress[0]:.6g}", float(progress[0]), "internal error")
            result = box[0]
            on_progress(float(progress[0]))
        self.stats.wall_s += time.perf_counter() - start
        self.stats.add(result.stats)
        self.t, self.y, self.h_abs = result.t, result.y, result.h_abs
        if result.status != OK:
            raise SimulationDiverged(
                f"integration stopped at t = {result.t:.9g}: {STATUS_TEXT[result.status]}"
                + (f" (h = {result.h_abs:.3g})" if result.status == STEP_UNDERFLOW else ""),
                result.t,
                STATUS_TEXT[result.status],
            )
        return result.outputs
