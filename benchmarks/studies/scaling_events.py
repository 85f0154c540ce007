"""What the integrator does for robots of N legs: the counts behind core_speed's scaling part.

    python -m benchmarks.studies.scaling_events [--legs 3 9 27 81 243] [--t-final 1]

The thesis robot with N legs (n = 5 nodes, metachronal start, rtol = atol = 1e-2), simulated
for ``--t-final`` seconds: accepted and rejected steps by cause, contact switches and the
solver's wall time, to tell a numerical cause of a large step count from the motion's own
events (contact switches restart the step sequence).
"""

from __future__ import annotations

import argparse

from cilia_gym import build_scene
from cilia_gym.simulate import simulate

from ..common import announce_machine, write_report

COUNTS = ("steps", "rejected_error", "rejected_newton", "rejected_event", "contact_switches", "newton_failures",
          "jac_evals", "factorizations")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--legs", type=int, nargs="+", default=[3, 9, 27, 81, 243])
    parser.add_argument("--t-final", type=float, default=1.0)
    args = parser.parse_args()
    info = announce_machine()
    lines = [f"Thesis robot, n = 5, metachronal start, {args.t_final:g} s, one run per row.", "",
             "| legs N | " + " | ".join(COUNTS) + " | wall [s] |", "|---|" + "---|" * (len(COUNTS) + 1)]
    for legs in args.legs:
        scene = build_scene("thesis", [f"robot.legs={legs}", "leg.nodes=5", "robot.initial_state=metachronal"])
        simulate(scene, t_final=0.01, dt_out=0.01)  # compile or load the kernels outside the timing
        stats = simulate(scene, t_final=args.t_final, dt_out=0.05).stats
        lines.append(f"| {legs} | " + " | ".join(str(getattr(stats, name)) for name in COUNTS)
                     + f" | {stats.wall_s:.2f} |")
        print(lines[-1], flush=True)
    write_report("scaling_events", "Integrator counts against the number of legs", info, lines)


if __name__ == "__main__":
    main()
