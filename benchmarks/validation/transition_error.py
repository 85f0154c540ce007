"""Accuracy of one env step under random actions (issue 4, reference case c).

    python -m benchmarks.validation.transition_error [--action-mode rate|moment|shear] [--seconds 2] [--reference-rtol 1e-6]
        [--max-moment 50] [--settings 1e-2:1,1e-2:0,1e-2:0:2,...] [--v1] [--set key=value ...]

The thesis robot driven by seeded random piecewise-constant actions (uniform in [-1, 1],
held over 0.05 s: base moments |M0| <= ``--max-moment`` (default the env's 50 N m) in
"moment" mode, target rates |omega| <=
1 rad/s tracked by the P-law in "rate" mode, internal shear densities |f| <= 500 N/m at
3 points per leg in "shear" mode). Under random base moments it is sensitive to
perturbations: two runs at different tolerances separate by ~50 % of the body excursion
within 2 s (``python -m benchmarks.studies.random_moments``), so the error of a whole trajectory measures
that sensitivity, not the solver. What an RL agent sees is the *transition*: from the
state at t_k, with action a_k, where is the robot at t_k + dt? So the reference is a
tight-tolerance trajectory y_ref(t_k), k = 0..K (stored under benchmarks/reference/ with a
10x looser check run), and the error of a setting is, per control step, the distance
between one env step started from y_ref(t_k) and y_ref(t_k+1): body position (m), basal
angles (rad), leg tips (m). The table gives the median and the maximum over the K steps,
and wall time per env step. A setting is ``rtol:velocity_error_time[:fixed_substeps]``
(rtol = atol; the last two are the env's speed-for-accuracy options, see CiliaBotEnv).
``--v1`` integrates the dynamics of the -v1 ids (reaction on the body, Kelvin-Voigt damping,
local penalty; ``cilia_gym.envs.registration.V1_KWARGS``) instead of the thesis'.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from cilia_gym import load_config
from cilia_gym.envs.ciliabot import CiliaBotEnv
from cilia_gym.envs.registration import V1_KWARGS
from cilia_gym.scene import basal_angles, tip_positions

from ..common import announce_machine, write_report
from .reference import HERE

SETTINGS = [  # (rtol = atol, velocity_error_time)
    (3e-2, 1.0), (1e-2, 1.0), (1e-3, 1.0), (1e-2, 0.0), (1e-3, 0.0), (1e-4, 0.0),
]
SEED = 0


def make_env(action_mode: str, rtol: float, atol: float, velocity_error_time: float,
             contact_tolerance: float = 1e-5, max_moment: float = 50.0, overrides: dict | None = None,
             fixed_substeps: int = 0, env_kwargs: dict | None = None) -> CiliaBotEnv:
    config = load_config("thesis", {"solver.contact_tolerance": contact_tolerance, **(overrides or {})})
    return CiliaBotEnv(config, action_mode=action_mode, rtol=rtol, atol=atol, velocity_error_time=velocity_error_time,
                       episode_seconds=1e6, reset_noise_scale=0.0, max_moment=max_moment,
                       fixed_substeps=fixed_substeps, max_leg_stretch=float("inf"), **(env_kwargs or {}))


def actions(env: CiliaBotEnv, steps: int) -> np.ndarray:
    return np.random.default_rng(SEED).uniform(-1.0, 1.0, size=(steps, *env.action_space.shape))


def trajectory(env: CiliaBotEnv, steps: int) -> tuple[np.ndarray, str]:
    """States at the control times of one episode with the seeded random actions, up to
    the end of the episode, and why it ended ("" if it ran all ``steps``)."""
    env.reset(seed=SEED)
    states = [env.get_state()["state"]]
    for action in actions(env, steps):
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return np.array(states), f"{info['termination_reason']} at t = {env.get_state()['time']:.2f} s"
        states.append(env.get_state()["state"])
    return np.array(states), ""


def overrides_suffix(overrides: dict) -> str:
    """File-name part naming the config overrides (e.g. ``_leg.internal_damping0.001``)."""
    return "".join(f"_{key}{value:g}" if isinstance(value, float) else f"_{key}{value}"
                   for key, value in sorted(overrides.items()))


def reference(action_mode: str, seconds: float, rtol: float, max_moment: float, overrides: dict,
              env_kwargs: dict | None = None) -> dict:
    scale = f"_M{max_moment:g}" if action_mode == "moment" else ""
    version = "_v1" if env_kwargs else ""
    path = HERE / f"random_{action_mode}{scale}{overrides_suffix(overrides)}{version}_T{seconds:g}_rtol{rtol:g}.npz"
    if path.exists():
        data = np.load(path)
        return {"states": data["states"], "meta": json.loads(str(data["meta"]))}
    steps = int(round(seconds / 0.05))
    env = make_env(action_mode, rtol, rtol * 1e-3, 0.0, contact_tolerance=1e-8, max_moment=max_moment, overrides=overrides,
                   env_kwargs=env_kwargs)
    start = time.perf_counter()
    (states, ended), wall, solver_steps = trajectory(env, steps), time.perf_counter() - start, env.solver_stats.steps
    check = transition_errors(make_env(action_mode, 10 * rtol, 1e-2 * rtol, 0.0, contact_tolerance=1e-8,
                                       max_moment=max_moment, overrides=overrides, env_kwargs=env_kwargs), states)
    meta = {"action_mode": action_mode, "max_moment": max_moment, "overrides": overrides,
            "env_kwargs": env_kwargs or {}, "seconds": seconds,
            "rtol": rtol, "atol": rtol * 1e-3,
            "contact_tolerance": 1e-8, "wall_s": wall, "steps": solver_steps, "ended_early": ended,
            "check_rtol": 10 * rtol,
            "check_max_body_transition_error": float(check["body"].max())}
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, states=states, meta=json.dumps(meta))
    print(json.dumps(meta, indent=2), flush=True)
    return {"states": states, "meta": meta}


def transition_errors(env: CiliaBotEnv, states: np.ndarray) -> dict:
    """Per-step errors of one env step started from each reference state."""
    env.reset(seed=SEED)
    errors = {"body": [], "basal": [], "tip": []}
    scene = env.scene
    step_size = 0.0
    start = time.perf_counter()
    for k, action in enumerate(actions(env, len(states) - 1)):
        env.reset(options={"state": states[k], "time": 0.05 * k, "step_size": step_size})
        env.step(action)
        snapshot = env.get_state()
        step_size = snapshot["step_size"]
        q, _, body, _ = scene.legs_state(snapshot["state"])
        q_ref, _, body_ref, _ = scene.legs_state(states[k + 1])
        errors["body"].append(np.hypot(*(body[:2] - body_ref[:2])))
        errors["basal"].append(np.max(np.abs(np.angle(np.exp(1j * (basal_angles(q) - basal_angles(q_ref)))))))
        errors["tip"].append(np.max(np.linalg.norm(tip_positions(q) - tip_positions(q_ref), axis=-1)))
    result = {key: np.array(value) for key, value in errors.items()}
    result["wall_per_step"] = (time.perf_counter() - start) / (len(states) - 1)
    return result


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=2.0)
    parser.add_argument("--reference-rtol", type=float, default=1e-6)
    parser.add_argument("--action-mode", choices=("moment", "rate", "shear"), default="rate")
    parser.add_argument("--max-moment", type=float, default=50.0, help="moment mode: action scale [N m]")
    parser.add_argument("--settings", default=",".join(f"{r:g}:{v:g}" for r, v in SETTINGS),
                        help="'rtol:velocity_error_time[:fixed_substeps],...' to compare (rtol = atol)")
    parser.add_argument("--v1", action="store_true", help="the dynamics of the -v1 env ids")
    parser.add_argument("--contact-tolerance", type=float, default=1e-5,
                        help="solver.contact_tolerance of the settings (the reference uses 1e-8)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="config override for the reference and every setting, e.g. leg.internal_damping=1e-3")
    args = parser.parse_args()
    overrides = {key: float(value) for key, value in (item.split("=", 1) for item in args.overrides)}
    env_kwargs = dict(V1_KWARGS) if args.v1 else {}
    info = announce_machine()
    ref = reference(args.action_mode, args.seconds, args.reference_rtol, args.max_moment, overrides, env_kwargs)
    states = ref["states"]
    scene = make_env(args.action_mode, 1e-2, 1e-2, 1.0).scene
    body = np.array([scene.legs_state(state)[2][:2] for state in states])
    motion = np.median(np.linalg.norm(np.diff(body, axis=0), axis=1))
    peak_velocity = np.max(np.abs(states[:, scene.n_positions:]))
    scale = (f" with |M0| <= {args.max_moment:g} N m" if args.action_mode == "moment" else "") + "".join(
        f", {key} = {value:g}" for key, value in overrides.items()) + (f", -v1 dynamics {env_kwargs}" if env_kwargs else "")
    lines = [
        f"Action mode {args.action_mode!r}{scale}. Reference: rtol {ref['meta']['rtol']:g}, {ref['meta']['steps']} integrator steps, "
        f"{len(states) - 1} control steps{' (episode ended: ' + ref['meta']['ended_early'] + ')' if ref['meta']['ended_early'] else ''}, "
        f"{ref['meta']['wall_s']:.0f} s; its 10x looser check run has max body transition error "
        f"{ref['meta']['check_max_body_transition_error']:.1e} m. Median body displacement per control step: "
        f"{motion:.2e} m. Settings' contact hysteresis: {args.contact_tolerance:g} m. Largest velocity entry of the reference states (a base-slope rate X'(0), Y'(0) "
        f"in 1/s): {peak_velocity:.1e}.",
        "",
        "| rtol = atol | velocity_error_time [s] | fixed_substeps | ms per env step | body error median / max [m] "
        "| basal angle error median / max [rad] | tip error median / max [m] |",
        "|---|---|---|---|---|---|---|",
    ]
    print("\n".join(lines), flush=True)
    for item in args.settings.split(","):
        fields = [float(x) for x in item.split(":")]
        rtol, velocity_error_time = fields[:2]
        substeps = int(fields[2]) if len(fields) > 2 else 0
        errors = transition_errors(make_env(args.action_mode, rtol, rtol, velocity_error_time,
                                            contact_tolerance=args.contact_tolerance,
                                            max_moment=args.max_moment, overrides=overrides,
                                            fixed_substeps=substeps, env_kwargs=env_kwargs), states)
        lines.append(
            f"| {rtol:g} | {velocity_error_time:g} | {substeps} | {1e3 * errors['wall_per_step']:.1f} "
            f"| {np.median(errors['body']):.1e} / {errors['body'].max():.1e} "
            f"| {np.median(errors['basal']):.1e} / {errors['basal'].max():.1e} "
            f"| {np.median(errors['tip']):.1e} / {errors['tip'].max():.1e} |"
        )
        print(lines[-1], flush=True)
    suffix = ((f"_M{args.max_moment:g}" if args.action_mode == "moment" else "") + overrides_suffix(overrides)
              + ("_v1" if env_kwargs else "")
              + (f"_contact{args.contact_tolerance:g}" if args.contact_tolerance != 1e-5 else ""))
    write_report(f"transition_error_{args.action_mode}{suffix}",
                 f"One-step (transition) error under random actions, {args.action_mode} mode", info, lines)


if __name__ == "__main__":
    main()
