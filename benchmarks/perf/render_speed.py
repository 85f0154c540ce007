"""Cost of ``render_mode="rgb_array"`` frames against the env step they record.

    python -m benchmarks.perf.render_speed [--frames 100]

CiliaBotRate-v0 with the thesis policy (the fastest stepping case): median wall time of
``env.step`` and of ``env.render`` over ``--frames`` steps, after one warm-up frame.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import ThesisPolicy

from ..common import announce_machine, write_report


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=100)
    args = parser.parse_args()
    info = announce_machine()
    env = gym.make("CiliaBotRate-v0", render_mode="rgb_array")
    policy = ThesisPolicy(env)
    observation, _ = env.reset(seed=0)
    frame = env.render()
    step_times, render_times = [], []
    for _ in range(args.frames):
        start = time.perf_counter()
        observation, *_ = env.step(policy.predict(observation)[0])
        step_times.append(time.perf_counter() - start)
        start = time.perf_counter()
        frame = env.render()
        render_times.append(time.perf_counter() - start)
    step_ms, render_ms = 1e3 * statistics.median(step_times), 1e3 * statistics.median(render_times)
    lines = [f"Frame {frame.shape[1]} x {frame.shape[0]} px. Median over {args.frames} steps: env.step "
             f"{step_ms:.2f} ms, env.render {render_ms:.2f} ms (render / step = {render_ms / step_ms:.1f})."]
    print(lines[0])
    write_report("render_speed", "Render speed", info, lines)


if __name__ == "__main__":
    main()
