"""The tip friction's step at the terrain surface against a ramp of depth d_f (``contact.friction_depth``).

    python -m benchmarks.studies.friction_ramp [--depths 0 1e-5 1e-4 1e-3] [--steps 400] [--repeats 3]

With the thesis' friction (Eq. 3.22: nu switches on at depth 0) a tip dragged across the
terrain can chatter on the surface: friction on lifts it out, friction off lets it fall
back, and the event-driven integrator switches the contact hundreds of times per control
step, with an amplitude set by the switching hysteresis. The policy a PPO run learns on
CiliaBotRate-v1 does this (agents/checkpoints/v1_ppo_full_rate_seed0, 350k steps). For each
ramp depth this study reports

* the thesis run (50 s, its own tolerances): integrator steps, rejections, wall time,
  distance and its change against the step (d_f = 0);
* env rollouts on CiliaBotRate-v1 with ``config_overrides={"contact.friction_depth": d_f}``
  under the PPO checkpoint (stochastic actions, torch seeded), the thesis controller and
  random actions, and on CiliaBot-v1 under random moments: env steps/s, integrator steps,
  contact switches and rejected steps per env step, the mean and the 99th percentile of the
  kernel time per env step. The trajectories differ between depths, so the counts compare
  motions that differ at the level of the ramp's effect;
* the PPO rollout's step with the most contact switches, replayed with each ramp depth and
  contact hysteresis (``solver.contact_tolerance``) from 1e-6 to 1e-3 m: the chatter's
  switches and its amplitude (the depth range of the chattering tip).

Wall times are medians of ``--repeats`` runs. Result: ``benchmarks/results/friction_ramp.md``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import ThesisPolicy
from cilia_gym.scene import build_scene
from cilia_gym.envs.kernels import clipped_action, control_inputs
from cilia_gym.simulate import simulate
from cilia_gym.system import contact_gaps, integrate_robot

from ..common import announce_machine, log, write_report

CHECKPOINT = Path(__file__).resolve().parents[2] / "agents/checkpoints/v1_ppo_full_rate_seed0/checkpoints/ppo_350000_steps.zip"
ROLLOUTS = (("CiliaBotRate-v1", "ppo 350k"), ("CiliaBotRate-v1", "thesis"), ("CiliaBotRate-v1", "random"),
            ("CiliaBot-v1", "random"))


def thesis_row(depth: float, repeats: int) -> dict:
    scene = build_scene("thesis", {"contact.friction_depth": depth})
    walls, result = [], None
    for _ in range(repeats):
        result = simulate(scene)
        walls.append(result.stats.wall_s)
    summary = result.summary()
    return {"wall": statistics.median(walls), "steps": summary["steps"], "rejected": summary["rejected"],
            "newton_failures": summary["newton_failures"], "switches": summary["contact_switches"],
            "distance": summary["distance_travelled"], "lag": summary["mean_phase_lag_deg"]}


def make_policy(name: str, env: gym.Env):
    if name == "thesis":
        thesis = ThesisPolicy(env)
        return lambda observation: thesis.predict(observation)[0]
    if name == "random":
        rng = np.random.default_rng(0)
        return lambda observation: rng.uniform(-1.0, 1.0, size=env.action_space.shape)
    from agents.evaluate import load_policy

    torch.manual_seed(0)
    model = load_policy(str(CHECKPOINT), env, env.spec.id, {}, 0)
    return lambda observation: model.predict(observation, deterministic=False)[0]


def rollout(env_id: str, policy_name: str, depth: float, steps: int) -> dict:
    env = gym.make(env_id, config_overrides={"contact.friction_depth": depth})
    sim = env.unwrapped
    policy = make_policy(policy_name, env)
    observation, _ = env.reset(seed=1)
    env.step(np.zeros(env.action_space.shape))  # load the kernels outside the timing
    observation, _ = env.reset(seed=1)
    kernel_ms, counts, speeds = [], np.zeros(4), []
    worst = (-1, None, None)  # (contact switches, episode snapshot before the step, action)
    episodes = 0
    for _ in range(steps):
        action = policy(observation)
        snapshot = sim.get_state()
        before = sim.solver_stats
        start = time.perf_counter()
        observation, _, terminated, truncated, info = env.step(action)
        kernel_ms.append(1e3 * (time.perf_counter() - start))
        after = sim.solver_stats
        speeds.append(info["forward_velocity"])
        if after.contact_switches - before.contact_switches > worst[0]:
            worst = (after.contact_switches - before.contact_switches, snapshot, np.array(action, dtype=float))
        counts += [after.steps - before.steps, after.contact_switches - before.contact_switches,
                   after.rejected_event - before.rejected_event, after.rejected_newton - before.rejected_newton]
        if terminated or truncated:
            episodes += 1
            observation, _ = env.reset(seed=1 + episodes)
    kernel_ms = np.array(kernel_ms)
    return {"rate": steps / (kernel_ms.sum() / 1e3), "mean_ms": kernel_ms.mean(), "p99_ms": np.percentile(kernel_ms, 99),
            "steps": counts[0] / steps, "switches": counts[1] / steps, "rejected_event": counts[2] / steps,
            "rejected_newton": counts[3] / steps, "episodes": episodes, "speed": float(np.mean(speeds)), "worst": worst}


def replay(snapshot: dict, action: np.ndarray, depth: float, hysteresis: float, leg: int | None = None,
           samples: int = 5001) -> dict:
    """One control step of CiliaBotRate-v1 from ``snapshot`` with friction ramp ``depth`` and
    contact hysteresis ``hysteresis``: its counts, and the depth range and sign changes of
    tip ``leg`` (None: the tip that changes sign most often) on ``samples`` dense-output times."""
    sim = gym.make("CiliaBotRate-v1", config_overrides={"contact.friction_depth": depth}).unwrapped
    inputs = control_inputs(sim._base_inputs, sim.layout, clipped_action(action)[0])
    options = sim.options._replace(event_tolerance=hysteresis)
    t0 = snapshot["time"]
    times = t0 + np.linspace(0.0, sim.control_dt, samples)
    result = integrate_robot(sim.scene.model, inputs, t0, snapshot["state"], t0 + sim.control_dt, times, options,
                             snapshot["step_size"], np.zeros(1))
    tips = np.array([contact_gaps(sim.scene.model, state)[:sim.scene.legs] for state in result.outputs])
    changes = np.count_nonzero(np.diff(tips >= 0.0, axis=0), axis=0)
    leg = int(np.argmax(changes)) if leg is None else leg
    return {"steps": result.stats.steps, "switches": result.stats.event_switches, "leg": leg,
            "sign_changes": int(changes[leg]), "low": tips[:, leg].min(), "high": tips[:, leg].max()}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--depths", type=float, nargs="+", default=[0.0, 1e-5, 1e-4, 1e-3])
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    info = announce_machine()
    lines = ["## The thesis run (50 s, rtol = atol = 1e-2)", "",
             f"Wall: median of {args.repeats} runs.", "",
             "| d_f [m] | wall [s] | steps | rejected | Newton failures | contact switches | distance [m] "
             "| change of the distance | mean lag [deg] |", "|---|---|---|---|---|---|---|---|---|"]
    reference = None
    for depth in args.depths:
        row = thesis_row(depth, args.repeats)
        reference = row["distance"] if reference is None else reference
        lines.append(f"| {depth:g} | {row['wall']:.2f} | {row['steps']} | {row['rejected']} | {row['newton_failures']} "
                     f"| {row['switches']} | {row['distance']:.6f} | {(row['distance'] - reference) / reference:.1e} "
                     f"| {row['lag']:.4f} |")
        log(lines[-1])
    lines += ["", f"## Env rollouts ({args.steps} control steps of 0.05 s, reset(seed=1), episode ends reset)", "",
              f"Per env step; steps/s and times from the env.step wall time, median over {args.repeats} runs "
              "(the counts are the same in each run).", "",
              "| env | policy | d_f [m] | env steps/s | mean ms | p99 ms | integrator steps | contact switches "
              "| event-rejected | Newton-rejected | mean forward speed [m/s] |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    worst = None
    for env_id, policy_name in ROLLOUTS:
        for depth in args.depths:
            runs = [rollout(env_id, policy_name, depth, args.steps) for _ in range(args.repeats)]
            row = runs[0]
            if policy_name.startswith("ppo") and depth == 0.0:
                worst = row["worst"]
            middle = sorted(runs, key=lambda r: r["rate"])[len(runs) // 2]
            lines.append(f"| {env_id} | {policy_name} | {depth:g} | {middle['rate']:.0f} | {middle['mean_ms']:.2f} "
                         f"| {middle['p99_ms']:.1f} | {row['steps']:.1f} | {row['switches']:.2f} "
                         f"| {row['rejected_event']:.2f} | {row['rejected_newton']:.2f} | {row['speed']:.3f} |")
            log(lines[-1])
    if worst is not None and worst[1] is not None:
        lines += ["", f"## The PPO rollout's step with the most switches ({worst[0]} at d_f = 0), replayed", "",
                  "5,001 dense-output samples over the step; the tip whose depth changes sign most often "
                  "with the thesis friction and the env's hysteresis (1e-5 m).", "",
                  "| d_f [m] | hysteresis [m] | integrator steps | contact switches | tip | sign changes "
                  "| depth range [m] |", "|---|---|---|---|---|---|---|"]
        leg = replay(worst[1], worst[2], 0.0, 1e-5)["leg"]
        for depth in args.depths:
            for hysteresis in (1e-6, 1e-5, 1e-4, 1e-3):
                r = replay(worst[1], worst[2], depth, hysteresis, leg)
                lines.append(f"| {depth:g} | {hysteresis:g} | {r['steps']} | {r['switches']} | {r['leg'] + 1} "
                             f"| {r['sign_changes']} | {r['low']:.2g} ... {r['high']:.2g} |")
                log(lines[-1])
    write_report("friction_ramp", "Tip friction: the thesis' step against a ramp of depth d_f", info, lines)


if __name__ == "__main__":
    main()
