"""Discretisation error against cost for the thesis robot: n = 3, 5, 9, 17 against n = 33.

    python -m benchmarks.validation.robot_discretisation [--t-final 5] [--rtol 1e-5]

The thesis scene (Eq. 4.1 start, which is defined for any n) over ``--t-final`` seconds at
a tolerance tight enough that time-integration error stays below the discretisation error
(``--rtol``, atol = rtol / 100). Error = max over the output times of the body-position
error against the n = 33 run, relative to the distance that run travels; also the leg-tip
error (m). Cost = the solver's wall time (one run each: the n = 33 run is long). Writes
benchmarks/results/robot_discretisation.md and a PNG.
"""

from __future__ import annotations

import argparse

import numpy as np

from cilia_gym import build_scene
from cilia_gym.scene import tip_positions
from cilia_gym.simulate import simulate

from ..common import RESULTS, announce_machine, log, write_report

NODES = (3, 5, 9, 17)
FINEST = 33


def run(nodes: int, t_final: float, rtol: float) -> dict:
    scene = build_scene("thesis", {"leg.nodes": nodes, "solver.max_steps": 10**9})
    result = simulate(scene, t_final=t_final, rtol=rtol, atol=rtol / 100)
    states = [scene.legs_state(y) for y in result.y]
    body = np.array([s[2][:2] for s in states])
    tips = np.array([tip_positions(s[0]) for s in states])
    log(f"n = {nodes}: {result.stats.wall_s:.1f} s, {result.stats.steps} steps")
    return {"body": body, "tips": tips, "wall": result.stats.wall_s, "steps": result.stats.steps,
            "unknowns": result.y.shape[1]}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--t-final", type=float, default=5.0)
    parser.add_argument("--rtol", type=float, default=1e-5)
    args = parser.parse_args(argv)
    info = announce_machine()
    finest = run(FINEST, args.t_final, args.rtol)
    distance = abs(finest["body"][-1, 1] - finest["body"][0, 1])
    rows = []
    for nodes in NODES:
        coarse = run(nodes, args.t_final, args.rtol)
        body_error = np.max(np.linalg.norm(coarse["body"] - finest["body"], axis=1)) / distance
        tip_error = np.max(np.linalg.norm(coarse["tips"] - finest["tips"], axis=-1))
        rows.append((nodes, coarse["unknowns"], coarse["wall"], coarse["steps"], body_error, tip_error))
    lines = [f"{args.t_final:g} s of the thesis scene at rtol {args.rtol:g}, atol {args.rtol / 100:g}; "
             f"the n = {FINEST} run took {finest['wall']:.0f} s ({finest['steps']} steps) and travels {distance:.3f} m.",
             "", "| n | state size | wall [s] | steps | body error / distance | max tip error [m] |", "|---|---|---|---|---|---|"]
    lines += [f"| {n} | {odes} | {wall:.2f} | {steps} | {be:.1e} | {te:.1e} |" for n, odes, wall, steps, be, te in rows]
    print("\n".join(lines))
    write_report("robot_discretisation", "Robot discretisation error against cost", info, lines)
    from cilia_gym.plotting import subplots

    figure, axes = subplots(figsize=(6.0, 4.5))
    walls = [r[2] for r in rows]
    axes.loglog(walls, [r[4] for r in rows], "o-", label="body position / distance")
    for n, wall, error in zip(NODES, walls, (r[4] for r in rows)):
        axes.annotate(f"n = {n}", (wall, error), textcoords="offset points", xytext=(5, 5), fontsize=8)
    axes.set_xlabel("wall time [s]")
    axes.set_ylabel(f"max error against n = {FINEST}")
    axes.set_title(f"Thesis robot, {args.t_final:g} s: discretisation error vs cost")
    axes.grid(alpha=0.3, which="both")
    axes.legend()
    figure.tight_layout()
    figure.savefig(RESULTS / "robot_discretisation.png", dpi=110)


if __name__ == "__main__":
    main()
