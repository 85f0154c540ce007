"""Contact-switching hysteresis (``solver.contact_tolerance``): cost and error.

    python -m benchmarks.validation.contact_tolerance [--repeats 3]

(a) The 50 s thesis run (rtol = atol = 1e-2) against the stored rtol 1e-6 reference:
max body-position error over the output times relative to the distance travelled.
(b) 100 env steps (5 s) of CiliaBot-v0 with zero and with random actions (seed 0): wall
time, integrator steps and contact switches. Medians of ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym import build_scene, load_config
from cilia_gym.solver import RadauSolver

from ..common import announce_machine, write_report
from .reference import load

TOLERANCES = (1e-8, 1e-6, 1e-5, 1e-4, 1e-3)


def thesis_run(tolerance: float, repeats: int) -> tuple[float, int, int, float]:
    reference = load("thesis", 50.0, 1e-6)
    scene = build_scene("thesis")
    distance = abs(reference["body"][-1, 1] - reference["body"][0, 1])
    walls = []
    for _ in range(repeats):
        solver = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0, rtol=1e-2, atol=1e-2, event_tolerance=tolerance)
        start = time.perf_counter()
        states = solver.advance(50.0, reference["t"])
        walls.append(time.perf_counter() - start)
    body = np.array([scene.legs_state(y)[2] for y in states])
    error = np.abs(body[:, :2] - reference["body"][:, :2]).max() / distance
    return statistics.median(walls), solver.stats.steps, solver.stats.contact_switches, float(error)


def env_run(tolerance: float, policy: str, repeats: int) -> tuple[float, int, int]:
    config = load_config("thesis", {"solver.contact_tolerance": tolerance})
    env = gym.make("CiliaBot-v0", config=config).unwrapped
    walls = []
    for _ in range(repeats):
        rng = np.random.default_rng(0)
        env.reset(seed=0)
        start = time.perf_counter()
        for _ in range(100):
            action = np.zeros(9) if policy == "zero" else rng.uniform(-1.0, 1.0, 9)
            env.step(action)
        walls.append(time.perf_counter() - start)
    stats = env.solver_stats
    return statistics.median(walls), stats.steps, stats.contact_switches


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    info = announce_machine()
    lines = ["| contact_tolerance [m] | thesis 50 s: wall, steps, switches | error / distance "
             "| env zero, 100 steps: wall, steps, switches | env random: wall, steps, switches |",
             "|---|---|---|---|---|"]
    print("\n".join(lines))
    for tolerance in TOLERANCES:
        wall, steps, switches, error = thesis_run(tolerance, args.repeats)
        zero = env_run(tolerance, "zero", args.repeats)
        random = env_run(tolerance, "random", args.repeats)
        lines.append(f"| {tolerance:g} | {wall:.2f} s, {steps}, {switches} | {error:.1e} "
                     f"| {zero[0]:.2f} s, {zero[1]}, {zero[2]} | {random[0]:.2f} s, {random[1]}, {random[2]} |")
        print(lines[-1], flush=True)
    write_report("contact_tolerance", "Contact-switching hysteresis", info, lines)


if __name__ == "__main__":
    main()
