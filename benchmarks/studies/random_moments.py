"""Sensitivity of the thesis robot under random piecewise-constant base moments.

    python -m benchmarks.studies.random_moments

2 s, moments uniform in [-25, 25] N m per leg held over 0.05 s (seed 0), P-law off. Runs at
several tolerances (with and without the velocity-error scaling of the env) against an
rtol 1e-6 run and writes ``benchmarks/results/random_moments.md``: the maximum body-position
difference to that run beside the body's excursion. Where every tolerance differs from the
reference by a sizeable part of the excursion, the trajectories separate (the forcing makes
the motion chaotic) and a whole-trajectory error is no accuracy measure; the per-transition
error of ``benchmarks.validation.transition_error`` is.
"""

from __future__ import annotations

import time

import numpy as np

from cilia_gym import build_scene
from cilia_gym.solver import RadauSolver

from ..common import announce_machine, write_report

SECONDS, CONTROL_DT, SCALE = 2.0, 0.05, 25.0
SETTINGS = [(1e-2, 1e-2, 0.0), (1e-2, 1e-2, 1.0), (1e-3, 1e-3, 1.0), (1e-2, 1e-3, 1.0), (1e-3, 1e-5, 0.0)]


def run(scene, model, moments, rtol, atol, velocity_error_time):
    """(body pose after each control step, wall seconds, integrator steps)."""
    solver = RadauSolver(model, scene.inputs, 0.0, scene.y0, rtol=rtol, atol=atol,
                         velocity_error_time=velocity_error_time)
    start, body = time.perf_counter(), []
    for k, moment in enumerate(moments):
        solver.inputs = scene.inputs._replace(base_moment=moment)
        solver.advance((k + 1) * CONTROL_DT, [])
        body.append(scene.legs_state(solver.y)[2].copy())
    return np.array(body), time.perf_counter() - start, solver.stats.steps


def main() -> None:
    info = announce_machine()
    scene = build_scene("thesis", ["controller.mode=none"])
    model = scene.model._replace(has_base_moment=True)
    moments = SCALE * np.random.default_rng(0).uniform(-1, 1, size=(int(round(SECONDS / CONTROL_DT)), scene.legs))
    reference, _, _ = run(scene, model, moments, 1e-6, 1e-9, 0.0)
    excursion = float(np.abs(reference[:, 1]).max())
    lines = [f"Body excursion of the rtol 1e-6 run: {excursion:.3f} m.", "",
             "| rtol | atol | velocity_error_time [s] | wall [s] | steps | max body difference to rtol 1e-6 [m] |",
             "|---|---|---|---|---|---|"]
    for rtol, atol, velocity_error_time in SETTINGS:
        body, wall, steps = run(scene, model, moments, rtol, atol, velocity_error_time)
        difference = float(np.abs(body[:, :2] - reference[:, :2]).max())
        lines.append(f"| {rtol:g} | {atol:g} | {velocity_error_time:g} | {wall:.2f} | {steps} | {difference:.2e} |")
        print(lines[-1], flush=True)
    write_report("random_moments", "Random base moments: trajectories against tolerance", info, lines)


if __name__ == "__main__":
    main()
