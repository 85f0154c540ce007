"""Soak test of the batched env: many random-action env steps, counting what goes wrong.

    python -m benchmarks.perf.soak [--env CiliaBot-v2] [--steps 1000000] [--num-envs 16] [--continue]

Steps ``gym.make_vec(env, num_envs, vectorization_mode="vector_entry_point")`` with seeded
uniform random actions at full scale, and counts non-finite observations or rewards (goal:
0), episode ends by reason and the wall time, until ``--steps`` env steps (summed over the
robots and over all chunks) are done.

The wall time leaves out the first step, which loads (or compiles) the kernels.

A soak of 1e6 steps takes longer than one working session here, so it runs in chunks: each
run is one chunk with its own seed, and ``--continue`` adds a chunk to the soak of the same
env recorded in ``benchmarks/results/soak_<env>.json`` (new seed, same env and robot count)
instead of starting anew. Each chunk starts from fresh resets; an episode a chunk ends
mid-way is counted in no row of episode ends. The ledger and the report
``benchmarks/results/soak_<env>.md`` are rewritten every ``--report-every`` seconds and at
the end, and when the chunk is stopped (Ctrl-C, SIGTERM), so an interrupted chunk keeps its
counts so far.
"""

from __future__ import annotations

import argparse
import collections
import json
import signal
import threading
import time

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)
from agents.train import git_commit

from ..common import RESULTS, announce_machine, log, write_report


def ledger_path(env_id: str):
    return RESULTS / f"soak_{env_id}.json"


def load_ledger(args) -> dict:
    """The soak to add a chunk to (``--continue``), or a new one."""
    path = ledger_path(args.env)
    if not args.resume:
        return {"env": args.env, "num_envs": args.num_envs, "chunks": []}
    if not path.is_file():
        raise SystemExit(f"--continue: no soak of {args.env} recorded at {path}; run without --continue first")
    ledger = json.loads(path.read_text())
    if ledger["num_envs"] != args.num_envs:
        raise SystemExit(f"--num-envs: the recorded soak of {args.env} steps {ledger['num_envs']} robots, "
                         f"got {args.num_envs}")
    return ledger


def report(args, info, ledger) -> None:
    chunks = ledger["chunks"]
    steps = sum(c["steps"] for c in chunks)
    wall = sum(c["wall_s"] for c in chunks)
    non_finite = sum(c["non_finite"] for c in chunks)
    ends = collections.Counter()
    for chunk in chunks:
        ends.update(chunk["ends"])
    integrator_steps = sum(c["integrator_steps"] for c in chunks)
    # a chunk stopped by a signal keeps whole-step counts, so the soak is done once they add up
    done = steps >= args.steps
    lines = [f"{'Finished' if done else 'In progress (partial counts)'}: {steps:,} of {args.steps:,} env steps "
             f"of {args.env} in a native vector env of {ledger['num_envs']} robots, uniform random actions, "
             f"in {len(chunks)} chunk(s); {wall:.0f} s wall ({steps / max(wall, 1e-9):.0f} env steps/s), "
             f"{integrator_steps / max(steps, 1):.1f} integrator steps per env step.", "",
             f"- non-finite observations or rewards: {non_finite}",
             f"- episode ends: {sum(ends.values())}", ""]
    lines += ["| reason | count |", "|---|---|"] + [f"| {reason} | {count} |" for reason, count in ends.most_common()]
    lines += ["", "## Chunks", "", "| seed | env steps | wall [s] | env steps/s | non-finite | episode ends | "
              "finished | commit | started |", "|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {c['seed']} | {c['steps']:,} | {c['wall_s']:.0f} | {c['steps'] / max(c['wall_s'], 1e-9):.0f} | "
              f"{c['non_finite']} | {sum(c['ends'].values())} | {'yes' if c['finished'] else 'no'} | "
              f"{c['commit']} | {c['date']} |" for c in chunks]
    ledger_path(args.env).write_text(json.dumps(ledger, indent=1) + "\n")
    write_report(f"soak_{args.env}", f"Soak: {args.env}, batched, random actions", info, lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env", default="CiliaBot-v2")
    parser.add_argument("--steps", type=int, default=1_000_000, help="env steps of the whole soak, over all chunks")
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--seed", type=int, default=None, help="this chunk's seed (default: one after the last chunk's)")
    parser.add_argument("--continue", dest="resume", action="store_true",
                        help="add a chunk to the recorded soak of --env instead of starting a new one")
    parser.add_argument("--report-every", type=float, default=300.0, help="seconds between partial reports")
    args = parser.parse_args()
    ledger = load_ledger(args)
    seed = args.seed if args.seed is not None else max((c["seed"] for c in ledger["chunks"]), default=-1) + 1
    if any(c["seed"] == seed for c in ledger["chunks"]):
        raise SystemExit(f"--seed: chunk seed {seed} is already in the soak of {args.env}")
    remaining = args.steps - sum(c["steps"] for c in ledger["chunks"])
    if remaining <= 0:
        raise SystemExit(f"--steps: the soak of {args.env} already has {args.steps:,} env steps")
    info = announce_machine()
    chunk = {"seed": seed, "steps": 0, "wall_s": 0.0, "integrator_steps": 0, "non_finite": 0, "ends": {},
             "finished": False, "commit": git_commit(), "date": info["date"]}
    ledger["chunks"].append(chunk)
    vec = gym.make_vec(args.env, num_envs=ledger["num_envs"], vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(seed)
    vec.reset(seed=seed)
    ends: collections.Counter = collections.Counter()
    start = last_report = time.perf_counter()
    first_step_end = None

    def record(finished: bool) -> None:
        # the first step loads (or compiles) the kernels: its time is kept apart from the soak's
        chunk.update(wall_s=time.perf_counter() - first_step_end, first_step_s=first_step_end - start,
                     integrator_steps=int(vec.unwrapped.solver_stats.steps), ends=dict(ends), finished=finished)
        report(args, info, ledger)

    # Ctrl-C or SIGTERM ends the chunk after the current step, so that its counts cover
    # whole steps
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())
    while chunk["steps"] < remaining and not stop.is_set():
        obs, rewards, terminated, truncated, infos = vec.step(rng.uniform(-1.0, 1.0, vec.action_space.shape))
        chunk["steps"] += ledger["num_envs"]
        if first_step_end is None:
            first_step_end = time.perf_counter()
        chunk["non_finite"] += int(np.count_nonzero(~np.isfinite(obs).all(axis=1))
                                   + np.count_nonzero(~np.isfinite(rewards)))
        if "final_info" in infos:
            for reason in infos["termination_reason"][infos["_termination_reason"]]:
                ends[str(reason).split(" at t = ")[0]] += 1
        if time.perf_counter() - last_report > args.report_every:
            record(False)
            log(f"{chunk['steps']} steps in this chunk, {chunk['non_finite']} non-finite, ends {dict(ends)}")
            last_report = time.perf_counter()
    if stop.is_set():
        record(False)
        raise SystemExit(f"stopped after {chunk['steps']} env steps of this chunk; its counts are in "
                         f"{ledger_path(args.env)}, go on with --continue")
    record(True)
    log(f"chunk done: {chunk['steps']} steps, {chunk['non_finite']} non-finite, ends {dict(ends)}")


if __name__ == "__main__":
    main()
