"""Where the friction ramp's Newton failures are, under random base moments.

    python -m benchmarks.studies.ramp_newton [--steps 300] [--depths 0 1e-3]

CiliaBot-v1 (+-40 N m) with ``contact.friction_depth`` d_f, one seeded sequence of random
actions. Each env step is classified by the tips' depths at its start and end: a tip that
entered or left the terrain, a tip within the first millimetre at the start, or neither.
The table gives the Newton-rejected and the accepted integrator steps of each class. The
env step with the most Newton rejections at the last d_f is then replayed one accepted
step at a time (``replay.accepted_steps``). For every accepted step after which the
rejections grew, it lists the tips within 3 mm of the surface, with their depth and
their normal and tangential speeds. Result: ``benchmarks/results/ramp_newton.md``.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.envs.kernels import clipped_action, control_inputs
from cilia_gym.system import contact_gaps

from ..common import announce_machine, log, write_report
from .replay import accepted_steps

CLASSES = ("a tip entered or left", "a tip within 1 mm at the start", "neither")


def classify(depth: float, steps: int) -> tuple[np.ndarray, tuple]:
    """(per class: env steps, Newton rejections, integrator steps), and the env step with
    the most Newton rejections as (count, snapshot, action)."""
    env = gym.make("CiliaBot-v1", config_overrides={"contact.friction_depth": depth}).unwrapped
    rng = np.random.default_rng(0)
    env.reset(seed=1)
    legs = env.scene.legs
    table, worst = np.zeros((3, 3), dtype=int), (-1, None, None)
    for k in range(steps):
        action = rng.uniform(-1.0, 1.0, env.action_space.shape)
        start, snapshot, before = contact_gaps(env.scene.model, env._episode["y"])[:legs], env.get_state(), env.solver_stats
        _, _, terminated, truncated, _ = env.step(action)
        after = env.solver_stats
        end = contact_gaps(env.scene.model, env._episode["y"])[:legs]
        crossed = np.any((start < 0) != (end < 0))
        shallow = np.any((start > 0) & (start < 1e-3))
        row = 0 if crossed else (1 if shallow else 2)
        newton = after.rejected_newton - before.rejected_newton
        table[row] += [1, newton, after.steps - before.steps]
        if newton > worst[0]:
            worst = (newton, snapshot, action)
        if terminated or truncated:
            env.reset(seed=2 + k)
    return table, worst


def replay(depth: float, snapshot: dict, action: np.ndarray) -> list[str]:
    env = gym.make("CiliaBot-v1", config_overrides={"contact.friction_depth": depth}).unwrapped
    model, legs = env.scene.model, env.scene.legs
    inputs = control_inputs(env._base_inputs, env.layout, clipped_action(action)[0])
    nq, free, tip = env.scene.n_positions, model.free_unknowns, model.leg_unknowns - 4 - model.first_dof
    t0, lines, previous = snapshot["time"], [], 0
    steps = accepted_steps(model, inputs, env.options, t0, snapshot["state"], t0 + env.control_dt,
                           snapshot["step_size"])
    for accepted, result in enumerate(steps, start=1):
        rejected = result.stats.rejected_newton
        if rejected > previous:
            gaps = contact_gaps(model, result.y)[:legs]
            near = [f"tip {i + 1}: depth {gaps[i]:.1e} m, v_n {result.y[nq + i * free + tip]:.2f} m/s, "
                    f"v_t {result.y[nq + i * free + tip + 2]:.2f} m/s" for i in np.flatnonzero(np.abs(gaps) < 3e-3)]
            lines.append(f"| {accepted - 1} | {1e3 * (result.t - t0):.2f} | +{rejected - previous} | "
                         f"{'; '.join(near) or '-'} |")
        previous = rejected
    return lines


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--depths", type=float, nargs="+", default=[0.0, 1e-3])
    args = parser.parse_args()
    info = announce_machine()
    lines = [f"{args.steps} random env steps of CiliaBot-v1 (+-40 N m, seed 0) per d_f.", "",
             "| d_f [m] | env steps | " + " | ".join(f"{c}: env steps / Newton rejections / integrator steps"
                                                     for c in CLASSES) + " | total Newton rejections |",
             "|---|---|---|---|---|---|"]
    worst = None
    for depth in args.depths:
        table, worst = classify(depth, args.steps)
        cells = " | ".join(" / ".join(str(v) for v in row) for row in table)
        lines.append(f"| {depth:g} | {args.steps} | {cells} | {table[:, 1].sum()} |")
        log(lines[-1])
    depth = args.depths[-1]
    lines += ["", f"## The env step with the most Newton rejections at d_f = {depth:g} ({worst[0]}), replayed", "",
              "| accepted steps before | time into the step [ms] | Newton rejections | tips within 3 mm "
              "(v_n > 0: into the terrain) |", "|---|---|---|---|"]
    lines += replay(depth, worst[1], worst[2])
    log("\n".join(lines[-6:]))
    write_report("ramp_newton", "Where the friction ramp's Newton failures are", info, lines)


if __name__ == "__main__":
    main()
