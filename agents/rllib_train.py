"""Train Ray RLlib's PPO on a study of the agents' hyperparameter file (the optional ``ray`` extra).

    python -m agents.rllib_train --config configs/agents/ppo.yml --study v2_ppo_full_rate --seed 0
        [--timesteps T] [--num-env-runners R] [--num-envs-per-env-runner K] [--address auto]
        [--out DIR] [--resume DIR/checkpoints/steps_N]

The study entry is the one :mod:`agents.train` reads (one config format for both engines).
Its SB3 hyperparameters map onto RLlib's PPO (new API stack) as follows:

* ``n_steps`` -> ``rollout_fragment_length``; one iteration samples
  ``n_steps x R x K`` env steps (SB3: ``n_steps x n_envs``). ``batch_size`` ->
  ``minibatch_size``, ``n_epochs`` -> ``num_epochs``, ``gae_lambda`` -> ``lambda_``,
  ``clip_range`` -> ``clip_param``, ``ent_coef`` -> ``entropy_coeff``, ``learning_rate``
  -> ``lr``; ``gamma`` is the same.
* ``policy_kwargs.net_arch.pi`` sets the hidden layers (tanh, no shared layers between
  policy and value function, as SB3's MlpPolicy). The log std is a free parameter, as in
  SB3, but it starts at 0 (SB3's ``log_std_init`` has no RLlib equivalent).
* ``normalize`` -> RLlib's ``MeanStdFilter`` on the observations. SB3's reward
  normalisation has no RLlib equivalent and is not applied.
* ``lin_<x>`` schedules are not mapped: a study with one is refused.

R env runners (default 1) with K robots each (default ``n_envs / R``). A -v1/-v2 id runs
K robots per runner in one numba call (:mod:`cilia_gym.envs.rllib`). ``--address auto``
joins a running Ray cluster (docs/ray.md); without it, Ray starts locally.

DIR (default ``runs/agents/<study>_rllib_seed<S>``) gets ``config.yml``, ``args.yml``,
``env.json`` and ``train_summary.json`` (git commit, package versions), as :mod:`agents.train`
writes them. ``progress.csv`` holds one row per iteration: env steps, episodes,
mean return and length, and, as means over the episodes that ended, the monitor keywords
(``distance_travelled``, ``total_actuation_work``) and agents.evaluate's gait metrics
(speed, cost of transport, mean lag and lag spread, metachronal and wave order, the
fraction ended early). ``checkpoints/steps_N`` are
RLlib checkpoints (``Algorithm.save_to_path``). A resumed run continues from one and
appends to ``progress.csv``. ``python -m agents.evaluate --policy DIR/checkpoints/steps_N``
evaluates one (:class:`RLlibCheckpointPolicy`) with the same table as an SB3 model.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

from .metrics import robot_weight
from .train import RUNS_DIR, Hyperparams, git_commit, load_hyperparams, package_versions

MAPPED = {"n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range", "ent_coef", "learning_rate",
          "policy_kwargs", "policy", "device"}


def _refuse_unmapped(hp: Hyperparams) -> None:
    if hp.residual is not None:
        raise ValueError(f"{hp.source}: {hp.study}: residual: a residual on a reference controller is trained "
                         "with agents.train only (no RLlib mapping)")
    unmapped = sorted(set(hp.model_kwargs) - MAPPED)
    if unmapped:
        raise ValueError(f"{hp.source}: {hp.study}: {', '.join(unmapped)} have no RLlib mapping in agents.rllib_train")
    for key in ("learning_rate", "clip_range"):
        if not isinstance(hp.model_kwargs.get(key, 0.0), (int, float)):
            raise ValueError(f"{hp.source}: {hp.study}: {key}: schedules are not mapped to RLlib; give a number")


#: agents.evaluate's gait metrics, logged at every episode end (means over the episodes that ended)
GAIT_METRICS = ("forward_speed", "cost_of_transport", "mean_lag_deg", "lag_spread_deg", "metachronal_order",
                "wave_order", "ended_early")


def _episode_end_metrics(keywords: tuple[str, ...], weight: float):
    """An ``on_episode_end`` callback logging the monitor keywords of the last info and the
    gait metrics of :func:`agents.metrics.episode_metrics` over the whole episode."""

    def on_episode_end(*, episode, metrics_logger=None, **kwargs) -> None:
        from .metrics import episode_metrics

        infos = episode.get_infos()  # the reset's info, then one per step
        for key in keywords:
            if key in infos[-1]:
                metrics_logger.log_value(key, float(infos[-1][key]), reduce="mean")
        if len(infos) < 2:
            return
        gait = episode_metrics([i["time"] for i in infos], [i["y_position"] for i in infos],
                               [i["actuation_work"] for i in infos[1:]], [i["phase_lags_deg"] for i in infos[1:]],
                               weight, ended_early=infos[-1].get("termination_reason") != "time limit",
                               basal_angles=[i["basal_angles"] for i in infos])
        for key in GAIT_METRICS:
            metrics_logger.log_value(key, float(gait[key]), reduce="mean")

    return on_episode_end


def ppo_config(hp: Hyperparams, seed: int, num_env_runners: int, envs_per_runner: int):
    """RLlib's ``PPOConfig`` for a study (the mapping in the module docstring)."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.connectors.env_to_module import MeanStdFilter
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    from cilia_gym.envs import rllib

    _refuse_unmapped(hp)
    kw = hp.model_kwargs
    n_steps = int(kw.get("n_steps", 2048))
    hidden = list((kw.get("policy_kwargs") or {}).get("net_arch", {}).get("pi", [64, 64]))
    vector = gym.spec(hp.env_id).vector_entry_point is not None
    keywords = tuple(hp.monitor_kwargs.get("info_keywords", ()))
    weight = robot_weight(gym.make(hp.env_id, **hp.env_kwargs).unwrapped.scene.config)
    return (
        PPOConfig()
        .environment(rllib.register(), env_config={"env_id": hp.env_id, "env_kwargs": hp.env_kwargs})
        .env_runners(num_env_runners=num_env_runners, num_envs_per_env_runner=envs_per_runner,
                     gym_env_vectorize_mode="vector_entry_point" if vector else "sync",
                     rollout_fragment_length=n_steps,
                     # a sample takes as long as its robots need: RLlib's default of 60 s
                     # discards slower samples (one core stepping 16 robots comes close)
                     sample_timeout_s=None,
                     env_to_module_connector=(lambda env, spaces=None, device=None: MeanStdFilter())
                     if hp.normalize_kwargs is not None else None)
        .training(train_batch_size_per_learner=n_steps * max(num_env_runners, 1) * envs_per_runner,
                  minibatch_size=int(kw.get("batch_size", 64)), num_epochs=int(kw.get("n_epochs", 10)),
                  gamma=float(kw.get("gamma", 0.99)), lambda_=float(kw.get("gae_lambda", 0.95)),
                  clip_param=float(kw.get("clip_range", 0.2)), entropy_coeff=float(kw.get("ent_coef", 0.0)),
                  lr=float(kw.get("learning_rate", 3e-4)), vf_clip_param=float("inf"))
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=hidden, fcnet_activation="tanh",
                                                   vf_share_layers=False, free_log_std=True))
        .callbacks(on_episode_end=_episode_end_metrics(keywords, weight))
        .debugging(seed=seed)
    )


def _progress_row(result: dict[str, Any], keywords: tuple[str, ...], wall: float) -> dict[str, Any]:
    runners = result.get("env_runners", {})
    row = {"iteration": result.get("training_iteration"),
           "env_steps": result.get("num_env_steps_sampled_lifetime", runners.get("num_env_steps_sampled_lifetime")),
           "episodes": runners.get("num_episodes_lifetime", runners.get("num_episodes")),
           "episode_return_mean": runners.get("episode_return_mean"),
           "episode_len_mean": runners.get("episode_len_mean"), "wall_s": round(wall, 2)}
    for key in (*keywords, *GAIT_METRICS):
        row[f"{key}_mean"] = runners.get(key)
    return row


def train(config: str | Path, study: str | None, seed: int = 0, timesteps: int | None = None,
          num_env_runners: int = 1, envs_per_runner: int | None = None, out: str | Path | None = None,
          resume: str | Path | None = None, address: str | None = None, checkpoint_freq: int = 50_000) -> Path:
    """Train until ``timesteps`` env steps (default ``n_timesteps``); the run's directory."""
    import ray

    hp = load_hyperparams(config, study)
    if num_env_runners < 0:
        raise ValueError(f"num_env_runners: expected >= 0 (0 = sample in the driver), got {num_env_runners}")
    envs_per_runner = envs_per_runner or max(1, hp.n_envs // max(num_env_runners, 1))
    total = int(timesteps or hp.n_timesteps)
    out_dir = Path(out or RUNS_DIR / f"{hp.study}_rllib_seed{seed}")
    (out_dir / "checkpoints").mkdir(parents=True, exist_ok=True)
    keywords = tuple(hp.monitor_kwargs.get("info_keywords", ()))
    args = {"config": str(config), "study": hp.study, "seed": seed, "timesteps": total,
            "num_env_runners": num_env_runners, "num_envs_per_env_runner": envs_per_runner,
            "resume": None if resume is None else str(resume), "address": address}
    (out_dir / "config.yml").write_text(yaml.safe_dump({hp.study: {**hp.raw, "env": hp.env_id}}, sort_keys=False))
    (out_dir / "args.yml").write_text(yaml.safe_dump(args, sort_keys=False))
    (out_dir / "env.json").write_text(json.dumps({"env_id": hp.env_id, "env_kwargs": hp.env_kwargs}, indent=2))
    commit = git_commit()  # the code the run starts with (HEAD may move while it trains)
    ray.init(address=address, ignore_reinit_error=True, include_dashboard=False, log_to_driver=False)
    start = time.perf_counter()
    algo = ppo_config(hp, seed, num_env_runners, envs_per_runner).build_algo()
    try:
        if resume is not None:
            algo.restore_from_path(str(Path(resume).resolve()))
        progress = out_dir / "progress.csv"
        steps, next_checkpoint, writer = 0, checkpoint_freq, None
        with progress.open("a", newline="") as handle:
            while steps < total:
                row = _progress_row(algo.train(), keywords, time.perf_counter() - start)
                steps = int(row["env_steps"] or 0)
                if writer is None:
                    writer = csv.DictWriter(handle, fieldnames=list(row))
                    if handle.tell() == 0:
                        writer.writeheader()
                writer.writerow(row)
                handle.flush()
                if steps >= next_checkpoint or steps >= total:
                    algo.save_to_path(str((out_dir / "checkpoints" / f"steps_{steps}").resolve()))
                    next_checkpoint = (steps // checkpoint_freq + 1) * checkpoint_freq
        summary = {"engine": "rllib", "study": hp.study, "env_id": hp.env_id, "env_kwargs": hp.env_kwargs,
                   "seed": seed, "env_steps": steps, "wall_clock_seconds": time.perf_counter() - start,
                   "git_commit": commit, "versions": {**package_versions(), "ray": ray.__version__}}
        (out_dir / "train_summary.json").write_text(json.dumps(summary, indent=2))
    finally:
        algo.stop()
    return out_dir


def is_rllib_checkpoint(path: str | Path) -> bool:
    """A directory written by ``Algorithm.save_to_path`` (this module's ``checkpoints/steps_N``)."""
    return (Path(path) / "learner_group" / "learner" / "rl_module" / "default_policy").is_dir()


class RLlibCheckpointPolicy:
    """The policy of an RLlib PPO checkpoint with the SB3 ``predict`` interface, for
    :mod:`agents.evaluate`: the observation filter's statistics as saved (not updated), the
    mean of the action distribution when deterministic, a sample otherwise."""

    def __init__(self, checkpoint: str | Path):
        import pickle

        import tree
        from ray.rllib.core.rl_module.rl_module import RLModule
        from ray.rllib.utils.filter import MeanStdFilter, RunningStat

        checkpoint = Path(checkpoint)
        if not is_rllib_checkpoint(checkpoint):
            raise ValueError(f"policy: {checkpoint} is not an RLlib checkpoint directory (no learner_group/.../"
                             "default_policy)")
        self.module = RLModule.from_checkpoint(checkpoint / "learner_group" / "learner" / "rl_module" /
                                               "default_policy")
        self.filter = None
        state_file = checkpoint / "env_runner" / "env_to_module_connector" / "MeanStdFilter" / "state.pkl"
        if state_file.is_file():
            # the connector's saved state, applied as its set_state() does (one single-agent filter)
            (state,) = pickle.loads(state_file.read_bytes()).values()
            self.filter = MeanStdFilter(state["shape"], demean=state["de_mean_to_zero"],
                                        destd=state["de_std_to_one"], clip=state["clip_by_value"])
            self.filter.running_stats = tree.unflatten_as(
                self.filter.shape, [RunningStat.from_state(s) for s in state["running_stats"]])
        self.rng = np.random.default_rng(0)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        import torch

        observation = np.asarray(observation, dtype=np.float32)
        batch = observation if observation.ndim == 2 else observation[None]
        if self.filter is not None:
            batch = np.stack([self.filter(row, update=False) for row in batch])
        with torch.no_grad():
            inputs = self.module.forward_inference({"obs": torch.as_tensor(batch, dtype=torch.float32)})
        mean, log_std = np.split(inputs["action_dist_inputs"].numpy(), 2, axis=-1)
        actions = mean if deterministic else mean + np.exp(log_std) * self.rng.standard_normal(mean.shape)
        actions = actions.astype(np.float32)
        return (actions if observation.ndim == 2 else actions[0]), state


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True, help="hyperparameter YAML, e.g. configs/agents/ppo.yml")
    parser.add_argument("--study")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timesteps", type=int, help="total env steps (default: n_timesteps of the YAML)")
    parser.add_argument("--num-env-runners", type=int, default=1)
    parser.add_argument("--num-envs-per-env-runner", type=int, help="robots per env runner (default n_envs / R)")
    parser.add_argument("--checkpoint-freq", type=int, default=50_000, help="env steps between checkpoints")
    parser.add_argument("--address", help="a running Ray cluster ('auto'); default: start Ray locally")
    parser.add_argument("--out")
    parser.add_argument("--resume", help="an RLlib checkpoint directory to continue from")
    args = parser.parse_args(argv)
    out = train(args.config, args.study, args.seed, args.timesteps, args.num_env_runners, args.num_envs_per_env_runner,
                args.out, args.resume, args.address, args.checkpoint_freq)
    print(f"saved to {out}")


if __name__ == "__main__":
    main()
