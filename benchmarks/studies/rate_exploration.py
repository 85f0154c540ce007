"""How strongly does exploration noise show in the reward of rate mode (CiliaBotRate-v0)?

    python -m benchmarks.studies.rate_exploration [--seeds 3] [--noise-std 0.37]

Two measurements behind the PPO tuning attempts (README, "Agents"):

* **Step response.** All legs at rest for 1 s, then every target rate at -0.5 rad/s (the
  thesis gait): the body speed (the reward) in each 0.05 s step after the switch, and the
  time until it first reaches the gait's mean speed over the following 10 s.
* **Noise against reward.** Target rates drawn i.i.d. per leg and step from
  N(0, ``noise-std``) (PPO's initial exploration, action std e^-1 = 0.37), clipped to
  [-1, 1], for one 20 s episode per seed at control periods 0.05 s and 0.25 s: the
  correlation between a step's summed action and its reward, and the regression slope
  (m/s per rad/s of summed target rate; negative: backward-turning legs push the body
  forward). For comparison, the thesis gait's constant rates give 0.397 m/s for a summed
  target of 9 x -0.5 rad/s, a slope of -0.088.

Writes ``benchmarks/results/rate_exploration.md``.
"""

from __future__ import annotations

import argparse
import statistics

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)

from ..common import announce_machine, write_report

THESIS_TARGET = -0.5  # rad/s, the thesis omega as a rate-mode action (max_rate = 1 rad/s)


def step_response(rest_seconds: float = 1.0, walk_seconds: float = 10.0) -> tuple[np.ndarray, float, float]:
    """Body speed per step after the switch from rest to the thesis targets, the mean speed
    over ``walk_seconds``, and the time after the switch at which the speed first reaches it."""
    env = gym.make("CiliaBotRate-v0", episode_seconds=rest_seconds + walk_seconds)
    env.reset(seed=0)
    dt = env.unwrapped.control_dt
    legs = env.action_space.shape[0]
    for _ in range(round(rest_seconds / dt)):
        env.step(np.zeros(legs))
    speeds = np.array([env.step(np.full(legs, THESIS_TARGET))[1] for _ in range(round(walk_seconds / dt))])
    env.close()
    mean_speed = float(speeds.mean())
    reached = int(np.argmax(speeds >= mean_speed))
    return speeds, mean_speed, (reached + 1) * dt


def noise_against_reward(control_dt: float, seed: int, noise_std: float) -> tuple[float, float]:
    """(correlation, slope) between a step's summed random target rate and its reward."""
    env = gym.make("CiliaBotRate-v0", control_dt=control_dt)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    summed, rewards = [], []
    truncated = terminated = False
    while not (terminated or truncated):
        action = np.clip(rng.normal(0.0, noise_std, env.action_space.shape), -1.0, 1.0)
        _, reward, terminated, truncated, _ = env.step(action)
        summed.append(action.sum())
        rewards.append(reward)
    env.close()
    return float(np.corrcoef(summed, rewards)[0, 1]), float(np.polyfit(summed, rewards, 1)[0])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--noise-std", type=float, default=0.37)
    args = parser.parse_args()
    info = announce_machine()
    speeds, mean_speed, rise = step_response()
    lines = ["## Step response (rest 1 s, then all targets -0.5 rad/s)", "",
             f"Mean speed over the 10 s after the switch: {mean_speed:.3f} m/s, first reached {rise:.2f} s "
             "after the switch. Body speed [m/s] in the first 10 steps of 0.05 s:", "",
             " ".join(f"{speed:.3f}" for speed in speeds[:10]), "",
             f"## Noise against reward (N(0, {args.noise_std:g}) per leg and step, 20 s, median of "
             f"{args.seeds} seeds)", "",
             "| control period [s] | correlation(summed action, reward) | slope [m/s per rad/s] |", "|---|---|---|"]
    print("\n".join(lines), flush=True)
    for control_dt in (0.05, 0.25):
        results = [noise_against_reward(control_dt, seed, args.noise_std) for seed in range(args.seeds)]
        correlation = statistics.median(r[0] for r in results)
        slope = statistics.median(r[1] for r in results)
        lines.append(f"| {control_dt:g} | {correlation:.3f} | {slope:.4f} |")
        print(lines[-1], flush=True)
    write_report("rate_exploration", "Rate-mode exploration", info, lines)


if __name__ == "__main__":
    main()
