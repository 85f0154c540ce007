"""Replay one control step accepted step by accepted step (shared by the studies).

The integrator is run from the same start with ``max_steps`` = 1, 2, ...: each replay repeats
the same steps, so the k-th replay stops after the k-th accepted step and its statistics
minus the previous replay's are that step's own (its rejections by cause, its switches).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from cilia_gym.system import integrate_robot


def accepted_steps(model, inputs, options, t0: float, y0: np.ndarray, t_end: float, h0: float,
                   limit: int = 500) -> Iterator:
    """Yield the integrator's result after 1, 2, ... accepted steps from (t0, y0) until it
    reaches t_end; raise if that takes more than ``limit`` accepted steps."""
    for k in range(1, limit + 1):
        result = integrate_robot(model, inputs, t0, y0.copy(), t_end, np.array([t_end]),
                                 options._replace(max_steps=k), h0, np.zeros(1))
        yield result
        if result.t >= t_end - 1e-12:
            return
    raise RuntimeError(f"the control step from t = {t0} did not finish within {limit} accepted steps")
