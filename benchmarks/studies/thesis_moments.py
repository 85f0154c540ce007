"""Base moments the thesis controller applies (sets the scale of case (c) in moment mode).

    python -m benchmarks.studies.thesis_moments [--seconds 20]

Runs the thesis scene and evaluates M0 = Kp (-omega - psidot(0)) (Eq. 3.21) at every
output time (0.01 s) on every leg: max, 99th and 90th percentile, median of |M0| and the
RMS. Writes ``benchmarks/results/thesis_moments.md``.
"""

from __future__ import annotations

import argparse

import numpy as np

from cilia_gym import build_scene
from cilia_gym.scene import basal_rates
from cilia_gym.simulate import simulate

from ..common import announce_machine, write_report


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=20.0)
    args = parser.parse_args(argv)
    info = announce_machine()
    scene = build_scene("thesis")
    result = simulate(scene, t_final=args.seconds, dt_out=0.01)
    moment = scene.inputs.rate_gain * (scene.inputs.rate_target - basal_rates(result.q_legs, result.qdot_legs))
    size = np.abs(moment)
    line = (f"| {args.seconds:g} | {size.max():.1f} | {np.percentile(size, 99):.1f} | {np.percentile(size, 90):.1f} "
            f"| {np.median(size):.1f} | {np.sqrt(np.mean(moment**2)):.1f} |")
    at = float(result.t[np.argmax(size.max(axis=1))])
    lines = ["| seconds | max abs M0 [N m] | 99th percentile | 90th percentile | median | RMS |",
             "|---|---|---|---|---|---|", line,
             "", f"The maximum is at t = {at:g} s (Kp omega = {scene.config.controller.kp * scene.config.controller.omega:g} N m "
             "for legs at rest)."]
    print("\n".join(lines))
    write_report("thesis_moments", "Thesis controller base moments", info, lines)


if __name__ == "__main__":
    main()
