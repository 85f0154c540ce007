"""The valid envelope of base moments: the largest ``max_moment`` under which random actions
keep the model in its valid range.

    python -m benchmarks.validation.moment_envelope [--moments 5,10,20,30,50] [--steps 1000] [--penalties global,local]

For each penalty formulation and moment scale: one episode of CiliaBot-v1 (its dynamics:
reaction on the body, Kelvin-Voigt damping) with ``--steps`` seeded uniform random actions
at full scale, with the stretch termination switched off (``max_leg_stretch=inf``) so that
the run measures it. Valid = every leg's local stretch | |r'| - 1 | (sampled at the control
times) stays below ``--stretch`` and the episode neither terminates nor fails. A run stops at
the first invalid step, or after ``--wall`` seconds. Result: ``benchmarks/results/moment_envelope.md``.
"""

from __future__ import annotations

import argparse
import math
import time

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)

from ..common import announce_machine, log, markdown_table, write_report

SEED = 0


def run(max_moment: float, penalty: str, steps: int, stretch_limit: float, wall_limit: float) -> dict:
    env = gym.make("CiliaBot-v1", max_moment=max_moment, max_leg_stretch=math.inf,
                   episode_seconds=steps * 0.05, penalty_mode=penalty).unwrapped
    rng = np.random.default_rng(SEED)
    env.reset(seed=SEED)
    start = time.perf_counter()
    worst, done, ended = 0.0, 0, ""
    while done < steps:
        _, _, terminated, truncated, info = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
        done += 1
        worst = max(worst, info["max_local_stretch"])
        if worst >= stretch_limit:
            ended = f"stretch {worst:.3f} at t = {info['time']:.2f} s"
            break
        if terminated or (truncated and info["termination_reason"] != "time limit"):
            ended = f"{info['termination_reason']} at t = {info['time']:.2f} s"
            break
        if time.perf_counter() - start > wall_limit:
            ended = f"stopped after {wall_limit:g} s wall at t = {info['time']:.2f} s"
            break
    wall = time.perf_counter() - start
    return {"penalty": penalty, "max_moment": max_moment, "env_steps": done, "max_stretch": worst,
            "valid": not ended, "ended": ended, "integrator_steps_per_env_step": env.solver_stats.steps / done,
            "wall_s": wall}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--moments", default="5,10,20,30,50", help="max_moment values [N m], comma-separated")
    parser.add_argument("--penalties", default="global,local")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--stretch", type=float, default=0.05, help="local stretch that makes a run invalid")
    parser.add_argument("--wall", type=float, default=300.0, help="wall-time budget per run [s]")
    args = parser.parse_args()
    info = announce_machine()
    rows = []
    for penalty in args.penalties.split(","):
        for moment in (float(m) for m in args.moments.split(",")):
            row = run(moment, penalty, args.steps, args.stretch, args.wall)
            log(str(row))
            rows.append(row)
    lines = [f"{args.steps} env steps of CiliaBot-v1 (control_dt 0.05 s) with uniform random actions "
             f"(seed {SEED}) at full scale; valid = local stretch < {args.stretch:g} at every control time "
             "and no termination or solver failure.", ""]
    lines += markdown_table(rows, [("penalty", "penalty.mode"), ("max_moment", "max_moment [N m]"),
                                   ("valid", "valid"), ("env_steps", "env steps run"),
                                   ("max_stretch", "max local stretch"),
                                   ("integrator_steps_per_env_step", "integrator steps / env step"),
                                   ("wall_s", "wall [s]"), ("ended", "ended")])
    for penalty in args.penalties.split(","):
        valid = [r["max_moment"] for r in rows if r["penalty"] == penalty and r["valid"]]
        lines += ["", f"Largest valid max_moment with the {penalty} penalty: "
                  + (f"{max(valid):g} N m" if valid else "none of those tried")]
    path = write_report("moment_envelope", "Valid envelope of the base moments (CiliaBot-v1)", info, lines)
    log(f"wrote {path}")


if __name__ == "__main__":
    main()
