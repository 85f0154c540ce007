"""The thesis P-law sampled once per control step in moment mode, for several gains.

    python -m benchmarks.studies.sampled_plaw [--seconds 10] [--gains 0.5 1 2 5] [--velocity-error-times 0 1]

CiliaBot-v0 (base moments, control_dt 0.05 s) with ThesisPolicy(sampled_gain=K), seed 0:
distance, max |V| and max local stretch over the episode, how it ended, and wall time,
per gain and per ``velocity_error_time`` of the env (0 = the accurate default, 1 = the
fast option whose numerical damping of the high modes can hide an instability).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import ThesisPolicy
from cilia_gym.scene import max_local_stretch

from ..common import RESULTS, announce_machine, command_line, header

GAINS = (0.5, 1.0, 2.0, 5.0)


def run(gain: float, seconds: float, velocity_error_time: float) -> str:
    env = gym.make("CiliaBot-v0", episode_seconds=seconds, velocity_error_time=velocity_error_time)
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
    return (f"| {gain:g} | {velocity_error_time:g} | {info['distance_travelled']:.2f} | {max_v:.1e} | {stretch:.2f} "
            f"| {reason} at {info['time']:.2f} s | {time.perf_counter() - start:.1f} |")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--gains", type=float, nargs="+", default=list(GAINS))
    parser.add_argument("--velocity-error-times", type=float, nargs="+", default=[0.0])
    args = parser.parse_args()
    info = announce_machine()
    lines = ["| sampled gain K [N m s] | velocity_error_time [s] | distance [m] | max abs V | max local stretch | end | wall [s] |",
             "|---|---|---|---|---|---|---|"]
    for velocity_error_time in args.velocity_error_times:
        for gain in args.gains:
            lines.append(run(gain, args.seconds, velocity_error_time))
            print(lines[-1], flush=True)
    (RESULTS / "sampled_plaw.md").write_text("\n".join(header("Sampled P-law in moment mode", info, command_line())
                                                      + lines) + "\n")


if __name__ == "__main__":
    main()
