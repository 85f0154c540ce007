"""RLlib on this machine against the bare env and SB3, and a scaling model for a cluster (issue: scale-out on Ray).

    .venv-ray/bin/python -m benchmarks.perf.ray_scaling [--study v2_ppo_full_rate] [--envs 16]
        [--iterations 3] [--repeats 3] [--cluster-cpus 8 64 256]

Run it in the Ray venv (``make test-ray`` builds it), on an otherwise idle machine. Every
process runs one numba thread, so that one env runner is one core. It measures, on a local
Ray with all cores:

* Ray's start-up (``ray.init``) and the build of RLlib's PPO (env runners started);
* ``--iterations`` PPO iterations with R = 1 and R = 2 env runners, the study's ``--envs``
  robots split over them (the native vector env, K per runner): env steps per iteration,
  the iteration's wall, and RLlib's own timers for sampling and the learner's update;
* the bare native vector env with the same robots and random actions (env steps/s), for
  RLlib's per-step overhead;
* SB3 PPO (``agents.train``) on the batched env with the same robots, for the same env
  steps as the RLlib runs (one process, one numba thread: compare it with R = 1).

The scaling model: synchronous PPO alternates sampling and one learner update, so an
iteration of S env steps on R runners takes S / (R r) + U, with r the env steps/s of one
runner and U the learner's time per iteration, both measured here at R = 1. With one CPU
kept for the learner, C CPUs give R = C - 1 runners, and env steps/s = S' / (S' / (R r) + U')
where the batch S' = n_steps R K grows with R and U' = U S' / S (the update is linear in the
batch). Assumptions: runners on other nodes sample as fast as here (no network cost), the
learner runs on one CPU, and the env's cost does not depend on the policy.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

# one numba thread in this process and in the env runners Ray starts from it (they inherit
# its environment): each runner then uses one core, and R runners R cores
os.environ["NUMBA_NUM_THREADS"] = "1"

import gymnasium as gym
import numpy as np

from ..common import announce_machine, write_report

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "agents" / "ppo.yml"
TIMER_KEYS = {"sampling": "env_runner_sampling_timer", "learner": "learner_update_timer"}


def seconds(value) -> str:
    return "-" if value is None else f"{value:.2f}"


def bare_env_steps_per_s(env_id: str, env_kwargs: dict, robots: int, steps: int) -> float:
    vec = gym.make_vec(env_id, num_envs=robots, vectorization_mode="vector_entry_point", **env_kwargs)
    rng = np.random.default_rng(0)
    vec.reset(seed=0)
    vec.step(rng.uniform(-1.0, 1.0, vec.action_space.shape))  # compile or load the kernels outside the timing
    start = time.perf_counter()
    for _ in range(steps):
        vec.step(rng.uniform(-1.0, 1.0, vec.action_space.shape))
    wall = time.perf_counter() - start
    vec.close()
    return robots * steps / wall


def rllib_runs(hp, runners: int, robots: int, iterations: int) -> dict:
    import ray

    from agents.rllib_train import ppo_config

    start = time.perf_counter()
    ray.init(num_cpus=None, include_dashboard=False, log_to_driver=False)
    started = time.perf_counter()
    algo = ppo_config(hp, 0, runners, robots // runners).build_algo()
    built = time.perf_counter()
    rows = []
    try:
        for _ in range(iterations):
            before = time.perf_counter()
            result = algo.train()
            timers = result.get("timers", {})
            rows.append({"wall": time.perf_counter() - before,
                         "env_steps": result.get("num_env_steps_sampled_lifetime",
                                                 result.get("env_runners", {}).get("num_env_steps_sampled_lifetime")),
                         **{name: timers.get(key) for name, key in TIMER_KEYS.items()}})
    finally:
        algo.stop()
        ray.shutdown()
    steps = np.diff([0] + [row["env_steps"] for row in rows])
    later = slice(1, None) if iterations > 1 else slice(None)  # the first iteration warms the runners up
    walls = np.array([row["wall"] for row in rows])[later]
    return {"ray_init_s": started - start, "build_s": built - started,
            "steps_per_iteration": float(np.median(steps[later])), "iteration_s": float(np.median(walls)),
            "steps_per_s": float(np.sum(steps[later]) / np.sum(walls)),
            "sampling_s": rows[-1]["sampling"], "learner_s": rows[-1]["learner"]}


def sb3_steps_per_s(hp, robots: int, timesteps: int) -> float:
    from agents.train import train

    with tempfile.TemporaryDirectory() as out:
        result = train(hp, seed=0, timesteps=timesteps, out=out, n_envs=robots, eval_freq=10**9, checkpoint_freq=10**9)
    return result.num_timesteps / result.wall_clock_seconds


def model_steps_per_s(cpus: int, runner_rate: float, learner_s: float, steps_per_iteration: float) -> float:
    runners = max(cpus - 1, 1)
    batch = steps_per_iteration * runners
    return batch / (batch / (runners * runner_rate) + learner_s * runners)


def median_row(rows: list[dict]) -> dict:
    """Each field's median over repeated runs (None where a run had no value)."""
    return {key: None if any(row[key] is None for row in rows) else float(np.median([row[key] for row in rows]))
            for key in rows[0]}


def main() -> None:
    from agents.train import load_hyperparams

    parser = argparse.ArgumentParser()
    parser.add_argument("--study", default="v2_ppo_full_rate")
    parser.add_argument("--envs", type=int, default=16, help="robots in all, split over the env runners")
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3, help="runs of each measurement; the tables give medians")
    parser.add_argument("--cluster-cpus", type=int, nargs="+", default=[8, 64, 256])
    args = parser.parse_args()
    info = announce_machine()
    hp = load_hyperparams(CONFIG, args.study)
    lines = [f"Study `{args.study}` (`{hp.env_id}`), {args.envs} robots, local Ray with all cores, one numba "
             f"thread per process; {args.iterations} PPO iterations per row, the first one not counted in the "
             f"rates; every number the median of {args.repeats} runs.", ""]
    bare = float(np.median([bare_env_steps_per_s(hp.env_id, hp.env_kwargs, args.envs, 100)
                            for _ in range(args.repeats)]))
    lines += [f"Bare native vector env, {args.envs} robots, random actions: {bare:.0f} env steps/s.", "",
              "| env runners R | robots per runner K | ray.init [s] | build [s] | env steps per iteration "
              "| iteration [s] | env steps/s | sampling timer [s] | learner timer [s] |",
              "|---|---|---|---|---|---|---|---|---|"]
    results = {}
    for runners in (1, 2):
        row = median_row([rllib_runs(hp, runners, args.envs, args.iterations) for _ in range(args.repeats)])
        results[runners] = row
        lines.append(f"| {runners} | {args.envs // runners} | {row['ray_init_s']:.1f} | {row['build_s']:.1f} "
                     f"| {row['steps_per_iteration']:.0f} | {row['iteration_s']:.1f} | {row['steps_per_s']:.0f} "
                     f"| {seconds(row['sampling_s'])} | {seconds(row['learner_s'])} |")
        print(lines[-1], flush=True)
    total = int(results[1]["steps_per_iteration"] * args.iterations)
    sb3 = float(np.median([sb3_steps_per_s(hp, args.envs, total) for _ in range(args.repeats)]))
    one = results[1]
    lines += ["", f"SB3 PPO on the batched env, {args.envs} robots, {total} env steps: {sb3:.0f} env steps/s "
              f"(RLlib with 1 runner: {one['steps_per_s']:.0f}, with 2: {results[2]['steps_per_s']:.0f}).", ""]
    if one["sampling_s"] and one["learner_s"]:
        runner_rate = one["steps_per_iteration"] / one["sampling_s"]
        overhead_us = 1e6 * (1.0 / runner_rate - 1.0 / bare)
        lines += [f"One runner samples {runner_rate:.0f} env steps/s against the bare env's {bare:.0f}: "
                  f"RLlib adds {overhead_us:.0f} us per env step. The learner takes {one['learner_s']:.2f} s "
                  f"per iteration of {one['steps_per_iteration']:.0f} env steps.", "",
                  "## Scaling model (module docstring)", "",
                  "| CPUs | env runners | env steps/s | of linear scaling |", "|---|---|---|---|"]
        for cpus in args.cluster_cpus:
            rate = model_steps_per_s(cpus, runner_rate, one["learner_s"], one["steps_per_iteration"])
            linear = (cpus - 1) * runner_rate
            lines.append(f"| {cpus} | {cpus - 1} | {rate:.0f} | {rate / linear:.0%} |")
    else:
        lines += ["RLlib's result had no sampling or learner timer: no scaling model."]
    write_report("ray_scaling", "RLlib throughput and a scaling model", info, lines)


if __name__ == "__main__":
    main()
