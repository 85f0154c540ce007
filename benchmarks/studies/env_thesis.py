"""The thesis controller through the environment against the standalone 50 s reference.

    python -m benchmarks.studies.env_thesis

CiliaBotRate-v0 without reset noise, 1,000 control steps of 0.05 s with ThesisPolicy;
prints the final body pose error relative to the distance of the stored rtol 1e-6 run.
"""

from __future__ import annotations

import time

import gymnasium as gym

import cilia_gym  # noqa: F401  (registers the environments)
from benchmarks.validation.reference import load
from cilia_gym.policies import ThesisPolicy


def main() -> None:
    reference = load("thesis", 50.0, 1e-6)
    distance = reference["body"][-1, 1] - reference["body"][0, 1]
    env = gym.make("CiliaBotRate-v0", reset_noise_scale=0.0, episode_seconds=50.0, max_episode_steps=1000)
    policy = ThesisPolicy(env)
    obs, _ = env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(1000):
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated:
            break
    wall = time.perf_counter() - start
    print(f"t = {info['time']:.2f} s, reason: {info.get('termination_reason')}, wall {wall:.1f} s")
    print(f"Y error / distance {abs(info['y_position'] - reference['body'][-1, 1]) / distance:.2e}, "
          f"X error / distance {abs(info['x_position'] - reference['body'][-1, 0]) / distance:.2e}")


if __name__ == "__main__":
    main()
