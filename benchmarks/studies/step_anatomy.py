"""What the integrator steps of an env step under random actions are spent on.

    python -m benchmarks.studies.step_anatomy [--steps 200] [--replay 8]

Part 1: the integrator's counts per env step for CiliaBot-v2, CiliaBotRate-v2 and
CiliaBotShear-v2 under ``--steps`` seeded random actions at full scale (one run each): steps,
rejections by cause, Newton iterations, right-hand sides, factorizations, contact switches.

Part 2: ``--replay`` env steps of CiliaBot-v2 (after 10 warm-up steps) replayed one accepted
step at a time (``max_steps`` = 1, 2, ...: each replay repeats the same steps, so the k-th
replay ends after the k-th step; ``replay.accepted_steps``). For each env step it lists the accepted step sizes and
splits the steps into

* the climb after the control step's start (the new action): the steps until the step size
  first reaches half the env step's median step size,
* the climbs after contact switches, counted the same way from each switch,
* the rest.

Result: ``benchmarks/results/step_anatomy.md``.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.envs.kernels import clipped_action, control_inputs
from cilia_gym.radau import RadauStats

from ..common import announce_machine, markdown_table, write_report
from .replay import accepted_steps

COUNT_ENVS = ("CiliaBot-v2", "CiliaBotRate-v2", "CiliaBotShear-v2")
COUNTS = ("steps", "rejected_error", "rejected_newton", "rejected_event", "newton_iterations", "newton_failures",
          "rhs_evals", "factorizations", "jac_evals", "contact_switches")
REPLAY_ENV = "CiliaBot-v2"
WARM_UP = 10
SEED = 0


def counts_per_env_step(env_id: str, steps: int) -> dict:
    env = gym.make(env_id).unwrapped
    env.reset(seed=SEED)
    rng = np.random.default_rng(SEED)
    totals = dict.fromkeys(COUNTS, 0)
    ends = 0
    for i in range(steps):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
        if terminated or truncated or i == steps - 1:
            stats = env.solver_stats.as_dict()
            for name in COUNTS:
                totals[name] += stats[name]
        if terminated or truncated:
            ends += 1
            env.reset(seed=SEED + i + 1)
    return {"env": env_id, "episode ends": ends, **{name: totals[name] / steps for name in COUNTS}}


def replay_step(env, inputs, t0: float, y0: np.ndarray, h0: float) -> list[dict]:
    """The accepted steps of one control step: size, rejections by cause, switches."""
    steps, previous_t, previous = [], t0, RadauStats(*np.zeros(len(RadauStats._fields), dtype=int))
    for result in accepted_steps(env.scene.model, inputs, env.options, t0, y0, t0 + env.control_dt, h0):
        stats = result.stats
        steps.append({"h": result.t - previous_t, "rejected_error": stats.rejected_error - previous.rejected_error,
                      "rejected_newton": stats.rejected_newton - previous.rejected_newton,
                      "rejected_event": stats.rejected_event - previous.rejected_event,
                      "switches": stats.event_switches - previous.event_switches})
        previous, previous_t = stats, result.t
    return steps


def classify(steps: list[dict]) -> dict:
    """Steps of the climb after the start, of the climbs after switches, and the rest."""
    plateau = 0.5 * float(np.median([s["h"] for s in steps]))
    kind, labels = "start", []
    for s in steps:
        if kind != "rest" and s["h"] >= plateau:
            kind = "rest"
        labels.append(kind)
        if s["switches"]:
            kind = "switch"
    return {"steps": len(steps), "climb after the action": labels.count("start"),
            "climbs after switches": labels.count("switch"), "rest": labels.count("rest"),
            "switches": sum(s["switches"] for s in steps), "median h [s]": 2.0 * plateau,
            "h sequence [ms]": " ".join(f"{1e3 * s['h']:.2g}" for s in steps)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--replay", type=int, default=8)
    args = parser.parse_args()
    info = announce_machine()
    lines = [f"## Counts per env step, {args.steps} seeded random actions at full scale", ""]
    rows = [counts_per_env_step(env_id, args.steps) for env_id in COUNT_ENVS]
    lines += markdown_table(rows, [(key, key) for key in rows[0]]) + [""]
    print("\n".join(lines), flush=True)

    env = gym.make(REPLAY_ENV).unwrapped
    env.reset(seed=SEED)
    rng = np.random.default_rng(SEED)
    replayed = []
    for i in range(WARM_UP + args.replay):
        action = rng.uniform(-1.0, 1.0, env.action_space.shape)
        if i >= WARM_UP:
            e = env._episode
            inputs = control_inputs(env._base_inputs, env.layout, clipped_action(action)[0])
            replayed.append({"env step": i, **classify(replay_step(env, inputs, e["t"], e["y"].copy(), e["h_abs"]))})
        env.step(action)
    lines += [f"## {REPLAY_ENV}: the accepted steps of {args.replay} env steps, replayed", "",
              "A climb lasts until the step size first reaches half the env step's median step size.", ""]
    lines += markdown_table(replayed, [(key, key) for key in replayed[0]]) + [""]
    totals = {key: sum(r[key] for r in replayed) for key in ("steps", "climb after the action", "climbs after switches", "rest")}
    lines.append("Totals: " + ", ".join(f"{key} {value}" for key, value in totals.items()) + ".")
    print("\n".join(lines[-args.replay - 6:]), flush=True)
    write_report("step_anatomy", "What the integrator steps of an env step are spent on", info, lines)


if __name__ == "__main__":
    main()
