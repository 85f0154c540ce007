"""A cap on the first integrator step of every control step, under random actions.

    python -m benchmarks.studies.first_step_cap [--steps 200] [--caps 1e-3 5e-4 2.5e-4 1e-4 0]

Each control step restarts the integrator with new inputs, from the step size it proposed at
the end of the previous one. This study drives the step kernel of each -v1 env directly
(``cilia_gym.envs.kernels.step_robot``) with one seeded sequence of random actions and hands
it, instead of the proposed step, ``min(proposed, cap)`` (cap 0: Hairer's automatic starting
step). It reports the integrator's counts per env step and the env steps/s. The trajectories
differ at the level of the integration error, and under random moments or shear the contact
switches then differ too, so there the counts compare different motions.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.envs import kernels
from cilia_gym.radau import OK, RadauStats

from ..common import announce_machine, write_report

ENVS = ("CiliaBotRate-v1", "CiliaBot-v1", "CiliaBotShear-v1")
COUNTS = RadauStats._fields  # the order of step_robot's stats row
SHOWN = ("steps", "rejected_error", "rejected_newton", "rhs_evals", "factorizations", "event_switches")


def run(env_id: str, steps: int, cap: float | None) -> tuple[float, np.ndarray]:
    """(env steps/s, mean counts per env step) of ``steps`` random control steps."""
    env = gym.make(env_id)
    sim = env.unwrapped
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, size=(steps, sim.action_space.shape[0]))
    env.reset(seed=0)
    episode = sim._episode
    t, y, h = episode["t"], episode["y"].copy(), episode["h_abs"]
    stats = np.zeros(kernels.STATS_FIELDS, dtype=np.int64)
    # compile or load the kernel outside the timing
    kernels.step_robot(sim.scene.model, sim._base_inputs, sim.layout, sim.options, t, y.copy(), h, actions[0],
                       np.zeros_like(stats))
    start = time.perf_counter()
    for action in actions:
        first = h if cap is None else (min(h, cap) if cap > 0 else 0.0)
        outcome = kernels.step_robot(sim.scene.model, sim._base_inputs, sim.layout, sim.options, t, y, first, action,
                                     stats)
        if outcome.status != OK:
            raise RuntimeError(f"{env_id}, cap {cap}: the integrator stopped at t = {outcome.t} (status {outcome.status})")
        t, y, h = outcome.t, outcome.y, outcome.h_abs
    wall = time.perf_counter() - start
    return steps / wall, stats / steps


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--caps", type=float, nargs="+", default=[1e-3, 5e-4, 2.5e-4, 1e-4, 0.0])
    args = parser.parse_args()
    info = announce_machine()
    lines = [f"{args.steps} random control steps of 0.05 s per row (seed 0), one run each; "
             "'none' = the proposed step (the env's behaviour), 0 = the automatic starting step.", "",
             "| env | cap [s] | env steps/s | " + " | ".join(f"{name} / env step" for name in SHOWN) + " |",
             "|---|---|---|" + "---|" * len(SHOWN)]
    for env_id in ENVS:
        for cap in [None, *args.caps]:
            rate, counts = run(env_id, args.steps, cap)
            cells = " | ".join(f"{counts[COUNTS.index(name)]:.3g}" for name in SHOWN)
            lines.append(f"| {env_id} | {'none' if cap is None else f'{cap:g}'} | {rate:.0f} | {cells} |")
            print(lines[-1], flush=True)
    write_report("first_step_cap", "A cap on the first integrator step of every control step", info, lines)


if __name__ == "__main__":
    main()
