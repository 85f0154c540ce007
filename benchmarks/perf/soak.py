"""Soak test of the batched env: many random-action env steps, counting what goes wrong.

    python -m benchmarks.perf.soak [--env CiliaBot-v1] [--steps 1000000] [--num-envs 16] [--seed 0]

Steps ``gym.make_vec(env, num_envs, vectorization_mode="vector_entry_point")`` with seeded
uniform random actions at full scale until ``--steps`` env steps (summed over the robots)
are done, and counts non-finite observations or rewards (goal: 0), episode ends by reason
and the wall time. Writes ``benchmarks/results/soak_<env>.md`` every ``--report-every``
seconds and at the end, so an interrupted soak still leaves its counts so far.
"""

from __future__ import annotations

import argparse
import collections
import time

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)

from ..common import announce_machine, log, write_report


def report(args, info, done_steps, wall, non_finite, ends, integrator_steps, finished) -> None:
    lines = [f"{'Finished' if finished else 'In progress (partial counts)'}: {done_steps:,} of {args.steps:,} env steps "
             f"of {args.env} in a native vector env of {args.num_envs} robots, uniform random actions "
             f"(seed {args.seed}), {wall:.0f} s wall ({done_steps / max(wall, 1e-9):.0f} env steps/s), "
             f"{integrator_steps / max(done_steps, 1):.1f} integrator steps per env step.", "",
             f"- non-finite observations or rewards: {non_finite}",
             f"- episode ends: {sum(ends.values())}", ""]
    lines += ["| reason | count |", "|---|---|"] + [f"| {reason} | {count} |" for reason, count in ends.most_common()]
    write_report(f"soak_{args.env}", f"Soak: {args.env}, batched, random actions", info, lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", default="CiliaBot-v1")
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--report-every", type=float, default=300.0, help="seconds between partial reports")
    args = parser.parse_args()
    info = announce_machine()
    vec = gym.make_vec(args.env, num_envs=args.num_envs, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(args.seed)
    vec.reset(seed=args.seed)
    non_finite, done_steps = 0, 0
    ends: collections.Counter = collections.Counter()
    start = last_report = time.perf_counter()
    while done_steps < args.steps:
        obs, rewards, terminated, truncated, infos = vec.step(rng.uniform(-1.0, 1.0, vec.action_space.shape))
        done_steps += args.num_envs
        non_finite += int(np.count_nonzero(~np.isfinite(obs).all(axis=1)) + np.count_nonzero(~np.isfinite(rewards)))
        if "final_info" in infos:
            for reason in infos["termination_reason"][infos["_termination_reason"]]:
                ends[str(reason).split(" at t = ")[0]] += 1
        if time.perf_counter() - last_report > args.report_every:
            report(args, info, done_steps, time.perf_counter() - start, non_finite, ends,
                   vec.unwrapped.solver_stats.steps, False)
            log(f"{done_steps} steps, {non_finite} non-finite, ends {dict(ends)}")
            last_report = time.perf_counter()
    report(args, info, done_steps, time.perf_counter() - start, non_finite, ends, vec.unwrapped.solver_stats.steps, True)
    log(f"done: {done_steps} steps, {non_finite} non-finite, ends {dict(ends)}")


if __name__ == "__main__":
    main()
