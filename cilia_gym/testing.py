"""Helpers for checking the analytic derivatives."""

from __future__ import annotations

import numpy as np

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
