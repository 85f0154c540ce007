"""Static equilibrium F(q, 0) = 0 by Newton's method with the analytic Jacobian.

Used for the cantilever validation scenes (tip load, self weight, internal shear). With
qdot = 0 the accelerations a(q) = M(q)^-1 F(q, 0) vanish exactly where F does, and the
Jacobian block d a/d q = M^-1 (dF/dq - dM/dq a) of :func:`cilia_gym.system.dense_jacobian`
is the exact derivative of a(q), so the iteration converges quadratically.
"""

from __future__ import annotations

import numpy as np

from .scene import Scene
from .system import dense_jacobian, rhs


class EquilibriumNotFound(RuntimeError):
    """Newton's method did not converge (load too large for the given load steps)."""


def static_equilibrium(scene: Scene, load_steps: int = 1, tol: float = 1e-9, max_iterations: int = 50) -> np.ndarray:
    """Equilibrium state (velocities zero), ramping tip load and shear over ``load_steps``."""
    nq = scene.n_positions
    y = scene.y0.copy()
    y[nq:] = 0.0
    model0 = scene.model
    for step in range(1, load_steps + 1):
        fraction = step / load_steps
        model = model0._replace(tip_force=model0.tip_force * fraction)
        inputs = scene.inputs._replace(shear_resultant=scene.inputs.shear_resultant * fraction)
        previous = np.inf
        residual = rhs(model, inputs, y)[nq:]
        for _ in range(max_iterations):
            jac = dense_jacobian(model, inputs, y)[nq:, :nq]
            dq = np.linalg.solve(jac, -residual)
            # backtracking: the inextensibility penalty makes full steps from a straight leg overshoot
            start = y[:nq].copy()
            for _ in range(30):
                y[:nq] = start + dq
                trial = rhs(model, inputs, y)[nq:]
                if np.linalg.norm(trial) <= np.linalg.norm(residual) or np.max(np.abs(dq)) < tol:
                    break
                dq *= 0.5
            residual = trial
            size = np.max(np.abs(dq))
            scale = max(1.0, np.max(np.abs(y[:nq])))
            # converged, or stalled at round-off (the penalty makes the Jacobian stiff)
            if size < tol * scale or (size < 1e-6 * scale and size > 0.1 * previous):
                break
            previous = size
        else:
            raise EquilibriumNotFound(
                f"no static equilibrium at load fraction {fraction:.3g} after {max_iterations} Newton iterations"
            )
    return y
