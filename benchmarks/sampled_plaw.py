"""The thesis P-law sampled once per control step in moment mode, for several gains.

    python -m benchmarks.sampled_plaw [--seconds 10]

CiliaBot-v0 (base moments, control_dt 0.05 s) with ThesisPolicy(sampled_gain=K), seed 0:
distance, max |V| and max local stretch over the episode, how it ended, and wall time.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import ThesisPolicy
from cilia_gym.scene import max_local_stretch

from .common import RESULTS, announce_machine, command_line, header

GAINS = (0.5, 1.0, 2.0, 5.0)


def run(gain: float, seconds: float) -> str:
    env = gym.make("CiliaBot-v0", episode_seconds=seconds)
    scene = env.unwrapped.scene
    policy = ThesisPolicy(env, sampled_gain=gain)
    observation, _ = env.reset(seed=0)
    start = time.perf_counter()
    max_v = stretch = 0.0
    while True:
        observation, _, terminated, truncated, info = env.step(policy.predict(observation)[0])
        max_v = max(max_v, info["max_abs_V"])
        stretch = max(stretch, max_local_stretch(scene.mesh, scene.legs_state(env.unwrapped.get_state()["state"])[0]))
        if terminated or truncated:
            break
    reason = info.get("termination_reason", "time limit")
    return (f"| {gain:g} | {info['distance_travelled']:.2f} | {max_v:.1e} | {stretch:.2f} "
            f"| {reason} at {info['time']:.2f} s | {time.perf_counter() - start:.1f} |")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    info = announce_machine()
    lines = ["| sampled gain K [N m s] | distance [m] | max abs V | max local stretch | end | wall [s] |",
             "|---|---|---|---|---|---|"]
    for gain in GAINS:
        lines.append(run(gain, args.seconds))
        print(lines[-1], flush=True)
    (RESULTS / "sampled_plaw.md").write_text("\n".join(header("Sampled P-law in moment mode", info, command_line())
                                                      + lines) + "\n")


if __name__ == "__main__":
    main()
