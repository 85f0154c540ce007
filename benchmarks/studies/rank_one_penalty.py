"""How accurate the banded legs with the global penalty's rank-one term are (Model.rank_one_penalty).

    python -m benchmarks.studies.rank_one_penalty [--nodes 9 17 33] [--t-final 1]

The thesis robot (global penalty) with n nodes per leg, on the banded path (the penalty's
lambda g (.)^T terms kept apart and bordered by one unknown per leg, system.leg_newton_blocks)
and on the dense path (cilia_gym.testing.dense_leg_model), compared:

* Newton solves on the state after 0.3 s: for the Radau IIA real shift gamma / h at
  h = 1e-2, 1e-3, 1e-5 s, the normwise relative backward error ||A x - b|| / (||A|| ||x|| + ||b||)
  of each path's solution against A = gamma / h I - J with J the dense path's Jacobian
  (system.dense_jacobian), and the two solutions' relative difference;
* a ``--t-final`` run from the metachronal start at rtol = atol = 1e-2: steps, Newton
  iterations, and the largest difference of the final states relative to the largest entry.

Wall times are core_speed's (``--parts scaling``), not this study's.
"""

from __future__ import annotations

import argparse

import numpy as np

from cilia_gym import build_scene
from cilia_gym.solver import RadauSolver
from cilia_gym.system import contact_flags, dense_jacobian, newton_blocks, newton_factor, newton_solve
from cilia_gym.testing import dense_leg_model

from ..common import announce_machine, write_report

GAMMA = 3.6378342527444957  # Radau IIA's real eigenvalue of the inverse collocation matrix
STEPS = (1e-2, 1e-3, 1e-5)


def backward_error(matrix: np.ndarray, x: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(matrix @ x - b) / (np.linalg.norm(matrix, 2) * np.linalg.norm(x) + np.linalg.norm(b)))


def solve(model, inputs, y, c, b):
    blocks = newton_blocks(model, inputs, y, contact_flags(model, y))
    return newton_solve(model, blocks, newton_factor(model, blocks, c), c, b)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--nodes", type=int, nargs="+", default=[9, 17, 33])
    parser.add_argument("--t-final", type=float, default=1.0)
    args = parser.parse_args()
    info = announce_machine()
    solve_lines = ["## Newton solves on the state after 0.3 s (random right-hand side, seed 3)", "",
                   "| n | h [s] | backward error, banded | backward error, dense | relative difference |",
                   "|---|---|---|---|---|"]
    run_lines = [f"## {args.t_final:g} s from the metachronal start, rtol = atol = 1e-2", "",
                 "| n | steps banded / dense | Newton iterations banded / dense | final state difference |",
                 "|---|---|---|---|"]
    for nodes in args.nodes:
        scene = build_scene("thesis", [f"leg.nodes={nodes}", "robot.initial_state=metachronal"])
        banded = scene.model
        if not banded.rank_one_penalty:
            raise SystemExit(f"n = {nodes}: the scene does not use the rank-one path (scene.leg_band)")
        dense = dense_leg_model(banded)
        y = RadauSolver(dense, scene.inputs, 0.0, scene.y0, rtol=1e-3, atol=1e-6).advance(0.3, [0.3])[0]
        jacobian = dense_jacobian(dense, scene.inputs, y)
        b = np.random.default_rng(3).standard_normal(y.shape[0])
        for h in STEPS:
            c = GAMMA / h
            matrix = c * np.eye(y.shape[0]) - jacobian
            x_banded = solve(banded, scene.inputs, y, c, b)
            x_dense = solve(dense, scene.inputs, y, c, b)
            difference = np.abs(x_banded - x_dense).max() / np.abs(x_dense).max()
            solve_lines.append(f"| {nodes} | {h:g} | {backward_error(matrix, x_banded, b):.1e} "
                               f"| {backward_error(matrix, x_dense, b):.1e} | {difference:.1e} |")
            print(solve_lines[-1], flush=True)
        finals, stats = [], []
        for model in (banded, dense):
            solver = RadauSolver(model, scene.inputs, 0.0, scene.y0, rtol=1e-2, atol=1e-2)
            finals.append(solver.advance(args.t_final, [args.t_final])[0])
            stats.append(solver.stats)
        difference = np.abs(finals[0] - finals[1]).max() / np.abs(finals[1]).max()
        run_lines.append(f"| {nodes} | {stats[0].steps} / {stats[1].steps} "
                         f"| {stats[0].newton_iterations} / {stats[1].newton_iterations} | {difference:.1e} |")
        print(run_lines[-1], flush=True)
    write_report("rank_one_penalty", "Banded legs with the global penalty against the dense path", info,
                 ["Thesis robot, N = 9, global penalty.", ""] + solve_lines + [""] + run_lines + [""])


if __name__ == "__main__":
    main()
