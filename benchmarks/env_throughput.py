"""Env steps per second (single process) per variant and policy.

    python -m benchmarks.env_throughput [--steps 100] [--repeats 3]

Median over repeats of (steps / wall time) for episodes started with reset(seed=0);
the first call (numba cache load) happens before timing.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import RandomPolicy, ThesisPolicy, ZeroPolicy

CASES = [("CiliaBotRate-v0", "thesis"), ("CiliaBot-v0", "zero"), ("CiliaBot-v0", "random"),
         ("CiliaBotReduced-v0", "random"), ("CiliaBotShear-v0", "random")]


def throughput(env_id: str, policy_name: str, steps: int) -> float:
    env = gym.make(env_id)
    policy = {"thesis": ThesisPolicy, "zero": ZeroPolicy, "random": lambda e: RandomPolicy(e, seed=0)}[policy_name](env)
    obs, _ = env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            obs, _ = env.reset()
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    throughput("CiliaBot-v0", "zero", 1)  # load the numba cache
    print("| env | policy | env steps/s (median) | real-time factor |\n|---|---|---|---|")
    for env_id, policy in CASES:
        rate = statistics.median(throughput(env_id, policy, args.steps) for _ in range(args.repeats))
        print(f"| {env_id} | {policy} | {rate:.1f} | {rate * 0.05:.1f} |", flush=True)


if __name__ == "__main__":
    main()
