"""Env steps per second per variant and policy: one process, and two worker processes.

    python -m benchmarks.env_throughput [--steps 100] [--repeats 3]

Median over repeats of (steps / wall time) for episodes started with reset(seed=0);
the first call (numba cache load) happens before timing. "2 processes" runs
``gym.make_vec(..., num_envs=2, vectorization_mode="async")`` and counts the steps of both
workers (the machine has 2 cores).
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import RandomPolicy, ThesisPolicy, ZeroPolicy

from .common import announce_machine, write_report

FAST = {"velocity_error_time": 1.0}  # the env's speed-for-accuracy option (see CiliaBotEnv)
MOMENT_10 = {"max_moment": 10.0}  # the moment agent configs' action scale
CASES = [("CiliaBotRate-v0", "thesis", {}), ("CiliaBotRate-v0", "random", {}), ("CiliaBot-v0", "zero", {}),
         ("CiliaBot-v0", "random", {}), ("CiliaBot-v0", "random", FAST), ("CiliaBot-v0", "random", MOMENT_10),
         ("CiliaBot-v0", "random", {**MOMENT_10, **FAST}), ("CiliaBotReduced-v0", "random", {}),
         ("CiliaBotShear-v0", "random", {}), ("CiliaBotShear-v0", "random", FAST)]


def make_policy(name: str, env):
    return {"thesis": ThesisPolicy, "zero": ZeroPolicy, "random": lambda e: RandomPolicy(e, seed=0)}[name](env)


def throughput(env_id: str, policy_name: str, steps: int, env_kwargs: dict) -> float:
    env = gym.make(env_id, **env_kwargs)
    policy = make_policy(policy_name, env)
    obs, _ = env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            obs, _ = env.reset()
    return steps / (time.perf_counter() - start)


def throughput_two_processes(env_id: str, policy_name: str, steps: int, env_kwargs: dict) -> float:
    """Total env steps per second of an async vector env with 2 worker processes."""
    vec = gym.make_vec(f"cilia_gym:{env_id}", num_envs=2, vectorization_mode="async", **env_kwargs)
    policy = make_policy(policy_name, gym.make(env_id))
    obs, _ = vec.reset(seed=0)
    vec.step(policy.predict(obs)[0])  # workers load the numba cache
    start = time.perf_counter()
    for _ in range(steps):
        action, _ = policy.predict(obs)
        obs, *_ = vec.step(action)  # autoreset handles episode ends
    rate = 2 * steps / (time.perf_counter() - start)
    vec.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    info = announce_machine()
    throughput("CiliaBot-v0", "zero", 1, {})  # load the numba cache
    lines = ["| env | kwargs | policy | env steps/s, 1 process (median) | real-time factor | env steps/s, 2 processes |",
             "|---|---|---|---|---|---|"]
    print("\n".join(lines))
    for env_id, policy, kwargs in CASES:
        rate = statistics.median(throughput(env_id, policy, args.steps, kwargs) for _ in range(args.repeats))
        rate2 = statistics.median(throughput_two_processes(env_id, policy, args.steps, kwargs)
                                  for _ in range(args.repeats))
        lines.append(f"| {env_id} | {kwargs or ''} | {policy} | {rate:.1f} | {rate * 0.05:.1f} | {rate2:.1f} |")
        print(lines[-1], flush=True)
    write_report("env_throughput", "Env throughput", info, lines)


if __name__ == "__main__":
    main()
