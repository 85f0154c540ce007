"""Evaluate a policy on a CiliaBot env: gait metrics per episode and their summary.

    python -m agents.evaluate --policy {thesis,zero,random,PATH/model.zip,RUN/checkpoints/steps_N} [--env CiliaBot-v0]
        [--env-kwargs '{"episode_seconds": 5}'] --episodes K --seed S [--out DIR] [--video]

Episode i is reset with seed S + i. A model is loaded with ``PPO.load``, with the
VecNormalize statistics saved beside it (observations normalised, as in training) and, by
default, the env id and kwargs of its ``env.json``; ``--env-kwargs`` overrides single kwargs.
A model trained as a residual on a reference controller (:mod:`agents.residual`, recorded in
``env.json``) acts through that controller, as in training.
An RLlib checkpoint directory (:mod:`agents.rllib_train`, the Ray extra) is evaluated the
same way, with its saved observation filter.
DIR gets ``episodes.csv`` (one row per episode), ``summary.json`` and, with ``--video``,
``episode0.gif``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import time
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from cilia_gym.policies import (ConstantPolicy, MetachronalMomentPolicy, MetachronalShearPolicy, RandomPolicy,
                                ThesisPolicy, ZeroPolicy)

from .metrics import episode_metrics, leg_turns, robot_weight
from .residual import ResidualPolicy, build_policy
from .rllib_train import RLlibCheckpointPolicy, is_rllib_checkpoint
from .train import make_env, read_env_spec, read_residual, vecnormalize_path

NAMED_POLICIES = {"thesis": ThesisPolicy, "zero": ZeroPolicy, "random": RandomPolicy, "constant": ConstantPolicy,
                  "metachronal_moment": MetachronalMomentPolicy, "metachronal_shear": MetachronalShearPolicy}
METRICS = ("forward_speed", "distance", "actuation_work", "cost_of_transport", "mean_lag_deg",
           "lag_spread_deg", "metachronal_order", "wave_order", "turning_fraction", "episode_seconds",
           "episode_return")


class Predictor(Protocol):
    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


class NormalizedModelPolicy:
    """A trained model that sees observations normalised by its training VecNormalize."""

    def __init__(self, model: PPO, normalizer: VecNormalize | None):
        self.model, self.normalizer = model, normalizer

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if self.normalizer is not None:
            observation = self.normalizer.normalize_obs(observation)
        return self.model.predict(observation, state, episode_start, deterministic)


def resolve_env(policy: str, env_id: str | None, env_kwargs: dict[str, Any] | None) -> tuple[str, dict[str, Any]]:
    """Env id and kwargs to evaluate on: for a model, its training env (``env.json``) unless
    ``env_id`` names another env, updated with ``env_kwargs``; for a named policy, or a model
    without ``env.json``, ``env_id`` is required (ValueError without it: never a guess)."""
    trained_on = None if policy in NAMED_POLICIES else read_env_spec(_model_path(policy))
    if trained_on is not None and env_id in (None, trained_on[0]):
        return trained_on[0], {**trained_on[1], **(env_kwargs or {})}
    if env_id is None:
        what = (f"the named policy {policy!r} fits several envs" if policy in NAMED_POLICIES
                else f"{policy} has no env.json beside it")
        raise ValueError(f"env: {what}; name the env to evaluate on (--env, e.g. CiliaBotRate-v1)")
    return env_id, dict(env_kwargs or {})


def _model_path(policy: str) -> Path:
    path = Path(policy)
    if not (path.is_file() or is_rllib_checkpoint(path)):
        raise FileNotFoundError(f"policy: {policy!r} is neither one of {', '.join(NAMED_POLICIES)} "
                                "nor an existing model file or RLlib checkpoint directory")
    return path


def load_policy(policy: str, env: gym.Env, env_id: str, env_kwargs: dict[str, Any], seed: int,
                policy_kwargs: dict[str, Any] | None = None) -> Predictor:
    """A named reference policy for ``env`` (constructed with ``policy_kwargs``, e.g.
    ``{"omega": 1.0}`` for the thesis controller), or the PPO model at path ``policy``
    (through its reference controller when it was trained as a residual on one)."""
    if policy in NAMED_POLICIES:
        if policy == "random":
            policy_kwargs = {"seed": seed, **(policy_kwargs or {})}
        return build_policy(NAMED_POLICIES, policy, env, policy_kwargs or {}, "policy_kwargs")
    if policy_kwargs:
        raise ValueError(f"policy_kwargs: {policy_kwargs} given for a model file; they are for named policies only")
    path = _model_path(policy)
    if path.is_dir():
        return RLlibCheckpointPolicy(path)  # needs the Ray extra
    model = PPO.load(path, device="cpu")
    statistics = vecnormalize_path(path)
    normalizer = None
    if statistics.is_file():
        normalizer = VecNormalize.load(str(statistics), DummyVecEnv([lambda: make_env(env_id, **env_kwargs)]))
        normalizer.training, normalizer.norm_reward = False, False
    residual = read_residual(path)
    if residual is not None:
        return ResidualPolicy(NormalizedModelPolicy(model, normalizer), residual, env)
    return NormalizedModelPolicy(model, normalizer)


def run_episode(env: gym.Env, policy: Predictor, seed: int, weight: float,
                frames: list[np.ndarray] | None = None) -> dict[str, Any]:
    """One deterministic episode from ``reset(seed=seed)``; appends rendered frames to ``frames``."""
    observation, info = env.reset(seed=seed)
    times, y_positions, step_work, lags = [info["time"]], [info["y_position"]], [], []
    angles, actions = [info["basal_angles"]], []
    episode_return, terminated, truncated = 0.0, False, False
    if frames is not None:
        frames.append(env.render())
    while not (terminated or truncated):
        action, _ = policy.predict(observation, deterministic=True)
        actions.append(np.clip(np.asarray(action, dtype=float).ravel(), -1.0, 1.0))  # as the env applies it
        observation, reward, terminated, truncated, info = env.step(action)
        episode_return += reward
        times.append(info["time"])
        y_positions.append(info["y_position"])
        step_work.append(info["actuation_work"])
        lags.append(info["phase_lags_deg"])
        angles.append(info["basal_angles"])
        if frames is not None:
            frames.append(env.render())
    reason = info.get("termination_reason", "time limit")  # the TimeLimit wrapper adds no reason
    metrics = episode_metrics(times, y_positions, step_work, lags, weight, ended_early=reason != "time limit",
                              basal_angles=angles)
    return {"seed": seed, **metrics, "episode_return": episode_return, "termination_reason": reason,
            "mean_action": np.mean(actions, axis=0).round(4).tolist(),
            "leg_turns": leg_turns(angles).round(4).tolist()}


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean and (population) std over episodes of each metric, and the fraction ended early."""
    summary: dict[str, Any] = {"episodes": len(rows)}
    for name in METRICS:
        values = np.array([row[name] for row in rows], dtype=float)
        with np.errstate(invalid="ignore"):  # an infinite cost of transport has a nan std
            summary[name] = {"mean": float(np.mean(values)), "std": float(np.std(values))}
    summary["fraction_ended_early"] = float(np.mean([row["ended_early"] for row in rows]))
    # which action dimensions the policy uses, and how hard (a policy that drives one leg shows it here)
    summary["mean_action"] = np.mean([row["mean_action"] for row in rows], axis=0).round(4).tolist()
    summary["leg_turns"] = np.mean([row["leg_turns"] for row in rows], axis=0).round(4).tolist()
    return summary


def write_gif(frames: list[np.ndarray], path: Path, fps: float) -> None:
    """A looping GIF of ``frames`` at ``fps``, within the byte budget of :func:`save_gif`."""
    from cilia_gym.plotting import save_gif

    path.parent.mkdir(parents=True, exist_ok=True)
    save_gif(frames, path, 1.0 / fps)


def evaluate_policy_metrics(
    env_id: str | None,
    env_kwargs: dict[str, Any] | None,
    policy: str,
    episodes: int,
    seed: int,
    video: str | Path | None = None,
    video_stride: int = 1,
    policy_kwargs: dict[str, Any] | None = None,
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Run ``episodes`` episodes (seeds seed, seed+1, ...) of ``policy`` (a name in
    :data:`NAMED_POLICIES` or a model path) and return (one metrics row per episode,
    summary). ``env_id``/``env_kwargs`` as in :func:`resolve_env`; ``video``: GIF path for
    the first episode, keeping every ``video_stride``-th frame (played back in real time);
    ``policy_kwargs``: constructor arguments of a named policy (see :func:`load_policy`)."""
    if episodes < 1:
        raise ValueError(f"episodes: expected >= 1, got {episodes}")
    env_id, env_kwargs = resolve_env(policy, env_id, env_kwargs)
    env = make_env(env_id, **env_kwargs, **({"render_mode": "rgb_array"} if video is not None else {}))
    try:
        predictor = load_policy(policy, env, env_id, env_kwargs, seed, policy_kwargs)
        weight = robot_weight(env.unwrapped.scene.config)
        frames: list[np.ndarray] | None = [] if video is not None else None
        rows = []
        for episode in range(episodes):
            rows.append(run_episode(env, predictor, seed + episode, weight, frames if episode == 0 else None))
        if video is not None:
            write_gif(frames[::video_stride], Path(video), env.unwrapped.metadata["render_fps"] / video_stride)
    finally:
        env.close()
    residual = predictor.residual._asdict() if isinstance(predictor, ResidualPolicy) else None
    summary = {"policy": policy, "policy_kwargs": policy_kwargs or {}, "env_id": env_id, "env_kwargs": env_kwargs,
               "residual": residual, "seed": seed, **summarize(rows)}
    return rows, summary


def markdown_table(summary: dict[str, Any]) -> str:
    lines = ["| metric | mean ± std |", "| --- | --- |"]
    lines += [f"| {name} | {summary[name]['mean']:.4g} ± {summary[name]['std']:.2g} |" for name in METRICS]
    lines.append(f"| fraction ended early | {summary['fraction_ended_early']:.2f} |")
    lines.append(f"| mean action per dimension | {' '.join(f'{a:.2f}' for a in summary['mean_action'])} |")
    lines.append(f"| net turns per leg (1 = rearmost) | {' '.join(f'{a:.2f}' for a in summary['leg_turns'])} |")
    return "\n".join(lines)


def _finite_or_none(value: Any) -> Any:
    """JSON has no inf/nan: write them as null."""
    if isinstance(value, dict):
        return {key: _finite_or_none(item) for key, item in value.items()}
    return None if isinstance(value, float) and not math.isfinite(value) else value


def json_object(parser: argparse.ArgumentParser, option: str, text: str) -> dict[str, Any]:
    """The JSON object ``text`` of command-line ``option``; a parser error otherwise."""
    try:
        value = json.loads(text)
    except json.JSONDecodeError as error:
        parser.error(f"{option}: invalid JSON ({error}): {text}")
    if not isinstance(value, dict):
        parser.error(f"{option}: expected a JSON object, got {text}")
    return value


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m agents.evaluate", description=__doc__.split("\n")[0])
    parser.add_argument("--policy", required=True,
                        help=f"{', '.join(NAMED_POLICIES)}, a model .zip or an RLlib checkpoint directory")
    parser.add_argument("--env", help="env id (default: the model's env.json; required for a named policy)")
    parser.add_argument("--env-kwargs", default="{}", help="JSON object of env kwargs")
    parser.add_argument("--policy-kwargs", default="{}",
                        help='JSON object of a named policy\'s arguments, e.g. \'{"omega": 1.0}\' for thesis')
    parser.add_argument("--episodes", type=int, required=True)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--out", help="output directory, new or empty "
                        "(default: runs/eval/<policy>/<env>_seed<S>_<UTC time>)")
    parser.add_argument("--video", action="store_true", help="write a GIF of the first episode")
    args = parser.parse_args(argv)
    env_kwargs, policy_kwargs = (json_object(parser, name, text) for name, text in
                                 (("--env-kwargs", args.env_kwargs), ("--policy-kwargs", args.policy_kwargs)))
    if args.episodes < 1:
        parser.error(f"--episodes: expected >= 1, got {args.episodes}")
    if args.policy not in NAMED_POLICIES and not (Path(args.policy).is_file() or is_rllib_checkpoint(args.policy)):
        parser.error(f"--policy: {args.policy!r} is neither one of {', '.join(NAMED_POLICIES)} "
                     "nor an existing model file or RLlib checkpoint directory")
    try:
        env_id, _ = resolve_env(args.policy, args.env, env_kwargs)
    except ValueError as error:
        parser.error(f"--env: {error}")
    label = args.policy if args.policy in NAMED_POLICIES else Path(args.policy).parent.name
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    out = Path(args.out) if args.out else Path("runs/eval") / label / f"{env_id}_seed{args.seed}_{stamp}"
    if out.exists() and any(out.iterdir()):
        parser.error(f"--out: {out} already holds results; name a new or empty directory (runs never share one)")
    rows, summary = evaluate_policy_metrics(args.env, env_kwargs, args.policy, args.episodes, args.seed,
                                            video=out / "episode0.gif" if args.video else None,
                                            policy_kwargs=policy_kwargs)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "episodes.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    (out / "summary.json").write_text(json.dumps(_finite_or_none(summary), indent=2))
    print(f"{args.policy} {policy_kwargs or ''} on {summary['env_id']} {summary['env_kwargs']}, "
          f"{args.episodes} episodes from seed {args.seed}\n")
    print(markdown_table(summary))
    print(f"\nsaved to {out}")


if __name__ == "__main__":
    main()
