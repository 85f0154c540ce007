"""Basal coupling by linear springs (thesis Eqs. 3.17-3.20 and 3.49-3.50).

A spring of stiffness k and rest length L between points p1 and p2 pulls p1 with
F1 = k (L - gamma)/gamma (p1 - p2), gamma = |p1 - p2| (Eq. 3.20), and p2 with -F1.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def spring_force(p1x, p1y, p2x, p2y, stiffness, rest_length, stiffness_matrix):
    """Force on p1 and ``stiffness_matrix`` = dF1/dp1 (= -dF1/dp2 = dF2/dp2)."""
    dx = p1x - p2x
    dy = p1y - p2y
    gamma = np.sqrt(dx * dx + dy * dy)
    ratio = rest_length / gamma
    fx = stiffness * (ratio - 1.0) * dx
    fy = stiffness * (ratio - 1.0) * dy
    c = stiffness * ratio / (gamma * gamma)
    stiffness_matrix[0, 0] = stiffness * (ratio - 1.0) - c * dx * dx
    stiffness_matrix[0, 1] = -c * dx * dy
    stiffness_matrix[1, 0] = -c * dx * dy
    stiffness_matrix[1, 1] = stiffness * (ratio - 1.0) - c * dy * dy
    return fx, fy
