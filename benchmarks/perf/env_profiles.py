"""What the env's integration profiles cost and what they change for RL.

    python -m benchmarks.perf.env_profiles [--substeps 0,1,2,4] [--seconds 20] [--repeats 3]

For each ``fixed_substeps`` value (0 = the adaptive, error-controlled default):

* the thesis controller on CiliaBotRate-v1 (no reset noise, ``--seconds`` of walking):
  distance, mean speed, mean neighbour phase lag, env steps/s;
* random actions (seeded, full scale) in CiliaBot-v1, CiliaBotRate-v1 and CiliaBotShear-v1:
  env steps/s and integrator steps per env step.

Medians over ``--repeats`` runs. The per-step error of the same profiles against an rtol
1e-6 reference is ``python -m benchmarks.validation.transition_error --v1 ...``. Result:
``benchmarks/results/env_profiles.md``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import ThesisPolicy

from ..common import announce_machine, log, markdown_table, write_report

RANDOM_IDS = ["CiliaBot-v1", "CiliaBotRate-v1", "CiliaBotShear-v1"]


def thesis_walk(substeps: int, seconds: float) -> dict:
    env = gym.make("CiliaBotRate-v1", fixed_substeps=substeps, reset_noise_scale=0.0, episode_seconds=seconds)
    policy = ThesisPolicy(env)
    obs, _ = env.reset(seed=0)
    lags = []
    start = time.perf_counter()
    steps = 0
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.predict(obs)[0])
        lags.append(np.mean(info["phase_lags_deg"]))
        steps += 1
        done = terminated or truncated
    wall = time.perf_counter() - start
    return {"distance": info["distance_travelled"], "speed": info["distance_travelled"] / info["time"],
            "mean_lag": float(np.mean(lags)), "steps_per_s": steps / wall, "ended": info["termination_reason"]}


def random_rate(env_id: str, substeps: int, steps: int) -> dict:
    env = gym.make(env_id, fixed_substeps=substeps)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
    env.reset(seed=0)
    integrator_steps = 0
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
        if terminated or truncated:
            integrator_steps += info["solver_steps"]
            env.reset()
    wall = time.perf_counter() - start
    integrator_steps += info["solver_steps"]
    return {"steps_per_s": steps / wall, "integrator_steps": integrator_steps / steps}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--substeps", default="0,1,2,4")
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--steps", type=int, default=200, help="random-action env steps per run")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    if args.repeats < 3:
        parser.error("--repeats: at least 3 runs are needed for a median")
    info = announce_machine()
    thesis_rows, random_rows = [], []
    for substeps in (int(s) for s in args.substeps.split(",")):
        runs = [thesis_walk(substeps, args.seconds) for _ in range(args.repeats)]
        row = {"substeps": substeps, **{k: runs[0][k] for k in ("distance", "speed", "mean_lag", "ended")},
               "steps_per_s": statistics.median(r["steps_per_s"] for r in runs)}
        log(str(row))
        thesis_rows.append(row)
        row = {"substeps": substeps}
        for env_id in RANDOM_IDS:
            runs = [random_rate(env_id, substeps, args.steps) for _ in range(args.repeats)]
            row[env_id] = statistics.median(r["steps_per_s"] for r in runs)
            row[f"{env_id} steps"] = statistics.median(r["integrator_steps"] for r in runs)
        log(str(row))
        random_rows.append(row)
    lines = [f"## Thesis controller on CiliaBotRate-v1, {args.seconds:g} s, no reset noise", "",
             "fixed_substeps 0 = adaptive (the default). Distance, speed and lag are deterministic; "
             f"env steps/s the median of {args.repeats} runs.", ""]
    lines += markdown_table(thesis_rows, [("substeps", "fixed_substeps"), ("distance", "distance [m]"),
                                          ("speed", "speed [m/s]"), ("mean_lag", "mean phase lag [deg]"),
                                          ("steps_per_s", "env steps/s"), ("ended", "ended")])
    lines += ["", f"## Random actions, {args.steps} env steps per run", ""]
    columns = [("substeps", "fixed_substeps")]
    for env_id in RANDOM_IDS:
        columns += [(env_id, f"{env_id} env steps/s"), (f"{env_id} steps", "integrator steps / env step")]
    lines += markdown_table(random_rows, columns)
    path = write_report("env_profiles", "Integration profiles of the env (CiliaBot-v1)", info, lines)
    log(f"wrote {path}")


if __name__ == "__main__":
    main()
