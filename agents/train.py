"""Train PPO on a CiliaBot env from an rl-zoo3-style hyperparameter file.

    python -m agents.train --config configs/agents/ppo.yml --study v1_ppo_full_rate --seed 0
        [--timesteps T] [--out DIR] [--resume DIR/checkpoints/ppo_N_steps.zip] [--n-envs K]

The YAML file follows rl-zoo3 (``hyperparams/ppo.yml``, YAML anchors for shared defaults):
each top-level entry is a study with its ``env`` id (or, as in rl-zoo3, an entry whose key
is the env id), ``description``, ``n_envs``, ``n_timesteps``, ``normalize`` (bool, or a
string/dict of VecNormalize kwargs), ``env_kwargs``, ``monitor_kwargs``, ``policy_kwargs``
(a string such as ``"dict(net_arch=dict(pi=[64], vf=[64]))"``, evaluated with
``nn``/``th`` = torch.nn/torch in scope), ``lin_<x>`` schedules for
``learning_rate``/``clip_range``/``clip_range_vf``, and ``residual`` (PPO learns a correction
to a reference controller, :mod:`agents.residual`); every other key goes to ``PPO(...)``.
Entries whose key starts with ``_`` are templates for anchors, not studies.

Ids with a native vector env (the ``-v1`` ids) train on it: ``n_envs`` robots in one
process, stepped in parallel over the cores (:class:`cilia_gym.envs.CiliaBotVecEnv`); the
others on SB3's ``SubprocVecEnv``.

DIR (default ``runs/agents/<study>_seed<S>``) gets ``model.zip``, ``vecnormalize.pkl``,
``env.json`` (env id and kwargs, and the residual's reference policy), ``config.yml`` (the study's entry with the anchors
resolved and the env named: ``load_hyperparams`` reads it back), ``args.yml`` (this call's
arguments), ``train_summary.json`` (with the git
commit and package versions), ``monitor/`` (training episodes), ``eval_monitor/``, ``eval/``
(EvalCallback results), ``best/`` (best model and its VecNormalize stats),
``checkpoints/`` and ``logs/`` (progress.csv, plus TensorBoard events when installed).
A run resumed into the directory of the run it continues keeps that run's evaluations up to
the checkpoint in ``eval/evaluations.npz`` and adds its wall-clock time to the summary's.
"""

from __future__ import annotations

import argparse
import importlib.util
import inspect
import json
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure
from stable_baselines3.common.utils import LinearSchedule
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecMonitor, VecNormalize

import cilia_gym  # noqa: F401  (registers the environments, also in subprocesses)
from cilia_gym.envs import CiliaBotVecEnv
from cilia_gym.envs.registration import VECTOR_ENTRY_POINT

from .residual import Residual, ResidualVecEnv, parse_residual

ENV_SPEC_FILE = "env.json"
RUNS_DIR = Path("runs/agents")
#: Episode-end info entries written to the monitor CSVs unless the YAML sets monitor_kwargs.
MONITOR_INFO_KEYWORDS = ("distance_travelled", "total_actuation_work")
SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")
#: rl-zoo3 keys that this trainer does not implement (use rl_zoo3 itself for them).
UNSUPPORTED_ZOO_KEYS = ("frame_stack", "env_wrapper", "vec_env_wrapper", "callback")
PPO_PARAMETERS = set(inspect.signature(PPO.__init__).parameters) - {"self", "env"}


@dataclass
class Hyperparams:
    """One study's entry of a hyperparameter file, split the way rl-zoo3 splits it."""

    source: Path
    study: str  # the entry's key
    env_id: str
    n_envs: int
    n_timesteps: int
    normalize_kwargs: dict[str, Any] | None  # None: no VecNormalize
    env_kwargs: dict[str, Any]
    monitor_kwargs: dict[str, Any]
    model_kwargs: dict[str, Any]  # PPO(...) arguments, schedules and policy_kwargs built
    raw: dict[str, Any] = field(repr=False)  # the entry as written in the file (anchors merged)
    description: str = ""
    residual: Residual | None = None  # None: PPO's action goes to the env as it is


@dataclass
class TrainResult:
    """Where a run was saved, its model's final ``num_timesteps`` and this session's training time."""

    out_dir: Path
    num_timesteps: int
    wall_clock_seconds: float


def _evaluate_python(text: str, key: str, source: Path) -> Any:
    """Evaluate a hyperparameter string the way rl-zoo3 does (``nn`` and ``th`` in scope)."""
    try:
        return eval(text, {"__builtins__": {}, "dict": dict, "list": list, "tuple": tuple, "nn": th.nn, "th": th})
    except Exception as error:
        raise ValueError(f"{source}: {key}: cannot evaluate {text!r}: {error}") from error


def _schedule(value: Any, key: str, source: Path) -> Any:
    if isinstance(value, (int, float)):
        return value
    if isinstance(value, str) and value.startswith("lin_"):
        try:
            return LinearSchedule(float(value[4:]), 0.0, 1.0)
        except ValueError:
            pass
    raise ValueError(f"{source}: {key}: expected a number or 'lin_<initial value>', got {value!r} "
                     "(YAML reads 3e-4 as a string: write !!float 3e-4 or 3.0e-4)")


def load_hyperparams(path: str | Path, study: str | None = None) -> Hyperparams:
    """Read the entry ``study`` (default: the file's only entry) from a hyperparameter file."""
    source = Path(path)
    if not source.is_file():
        raise FileNotFoundError(f"hyperparameter file not found: {source}")
    document = yaml.safe_load(source.read_text())
    if not isinstance(document, dict) or not document:
        raise ValueError(f"{source}: expected a mapping from study names (or env ids) to hyperparameters")
    entries = {key: value for key, value in document.items() if not str(key).startswith("_")}
    if study is None:
        if len(entries) != 1:
            raise ValueError(f"{source}: holds several studies ({', '.join(entries)}); choose one with --study")
        study = next(iter(entries))
    if study not in entries:
        raise ValueError(f"{source}: no study {study!r}; studies: {', '.join(entries)}")
    raw = dict(entries[study] or {})
    env_id = raw.get("env", study)
    entry = dict(raw)
    entry.pop("env", None)
    description = str(entry.pop("description", ""))
    unsupported = [key for key in UNSUPPORTED_ZOO_KEYS if key in entry]
    if unsupported:
        raise ValueError(f"{source}: {', '.join(unsupported)}: not supported by agents.train (use rl_zoo3)")
    if "n_timesteps" not in entry or "policy" not in entry:
        raise ValueError(f"{source}: {env_id}: needs n_timesteps and policy")
    n_envs, n_timesteps = int(entry.pop("n_envs", 1)), int(entry.pop("n_timesteps"))
    normalize = entry.pop("normalize", False)
    if isinstance(normalize, str):
        normalize = _evaluate_python(normalize, "normalize", source)
    normalize_kwargs = dict(normalize) if isinstance(normalize, dict) else ({} if normalize else None)
    if normalize_kwargs is not None and "gamma" in entry:
        normalize_kwargs["gamma"] = entry["gamma"]  # as rl-zoo3: return normalisation uses the PPO discount
    env_kwargs = dict(entry.pop("env_kwargs", None) or {})
    residual = None
    if "residual" in entry:
        residual = parse_residual(entry.pop("residual"), f"{source}: {env_id}")
        if gym.spec(env_id).vector_entry_point != VECTOR_ENTRY_POINT:
            raise ValueError(f"{source}: {env_id}: residual: needs an env id with a native vector env (-v1, -v2)")
    monitor_kwargs = entry.pop("monitor_kwargs", {"info_keywords": MONITOR_INFO_KEYWORDS})
    if isinstance(monitor_kwargs, str):
        monitor_kwargs = _evaluate_python(monitor_kwargs, "monitor_kwargs", source)
    if isinstance(entry.get("policy_kwargs"), str):
        entry["policy_kwargs"] = _evaluate_python(entry["policy_kwargs"], "policy_kwargs", source)
    for key in SCHEDULE_KEYS:
        if key in entry:
            entry[key] = _schedule(entry[key], key, source)
    unknown = sorted(set(entry) - PPO_PARAMETERS)
    if unknown:
        raise ValueError(f"{source}: {env_id}: unknown PPO hyperparameters: {', '.join(unknown)}")
    entry.setdefault("device", "cpu")
    return Hyperparams(source, study if "env" in raw else source.stem, env_id, n_envs, n_timesteps, normalize_kwargs,
                       env_kwargs, dict(monitor_kwargs), entry, raw, description, residual)


def make_env(env_id: str, **env_kwargs: Any) -> gym.Env:
    """``gym.make`` from this module, so that subprocesses import cilia_gym (registration) first."""
    return gym.make(env_id, **env_kwargs)


def vecnormalize_path(model_path: str | Path) -> Path:
    """Where the VecNormalize statistics of a saved model live: beside a checkpoint
    ``<prefix>_<n>_steps.zip`` as ``<prefix>_vecnormalize_<n>_steps.pkl`` (CheckpointCallback's
    naming), beside any other model (``model.zip``, ``best_model.zip``) as ``vecnormalize.pkl``."""
    model_path = Path(model_path)
    checkpoint = re.fullmatch(r"(.+)_(\d+)_steps\.zip", model_path.name)
    if checkpoint:
        return model_path.with_name(f"{checkpoint[1]}_vecnormalize_{checkpoint[2]}_steps.pkl")
    return model_path.with_name("vecnormalize.pkl")


def _env_spec(model_path: str | Path) -> tuple[dict[str, Any], Path] | None:
    """The ``env.json`` of a model's run (in the model's directory or its parent, for
    ``best/`` and ``checkpoints/``) and its path; None when there is none."""
    model_path = Path(model_path)
    for directory in (model_path.parent, model_path.parent.parent):
        spec_file = directory / ENV_SPEC_FILE
        if spec_file.is_file():
            return json.loads(spec_file.read_text()), spec_file
    return None


def read_env_spec(model_path: str | Path) -> tuple[str, dict[str, Any]] | None:
    """(env id, env kwargs) a model was trained on; None without ``env.json``."""
    found = _env_spec(model_path)
    return None if found is None else (found[0]["env_id"], found[0]["env_kwargs"])


def read_residual(model_path: str | Path) -> Residual | None:
    """The reference policy a model's actions correct (:mod:`agents.residual`); None for a
    model whose actions go to the env as they are."""
    found = _env_spec(model_path)
    if found is None or found[0].get("residual") is None:
        return None
    return parse_residual(found[0]["residual"], str(found[1]))


class _ProgressBar(BaseCallback):
    """A tqdm bar over the timesteps of this run (SB3's own bar needs ``rich`` too). Written
    to a file (a background run's log) it redraws once a minute, not ten times a second."""

    def __init__(self, total: int):
        super().__init__()
        self.total = total

    def _on_training_start(self) -> None:
        from tqdm import tqdm

        interactive = sys.stderr.isatty()
        self.bar = tqdm(total=self.total, unit="step", desc="PPO", mininterval=0.1 if interactive else 60.0)

    def _on_step(self) -> bool:
        self.bar.update(self.training_env.num_envs)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


class _SaveVecNormalize(BaseCallback):
    """Saves the training VecNormalize statistics (as EvalCallback's callback_on_new_best)."""

    def __init__(self, path: Path):
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        self.model.get_vec_normalize_env().save(str(self.path))
        return True


class _AfterEvaluation(BaseCallback):
    """Calls ``report(num_timesteps, mean evaluation return)`` after each evaluation (as
    EvalCallback's callback_after_eval); training stops when it returns False."""

    def __init__(self, report: Callable[[int, float], bool]):
        super().__init__()
        self.report = report

    def _on_step(self) -> bool:
        return bool(self.report(self.num_timesteps, float(self.parent.last_mean_reward)))


def _vec_env(hp: Hyperparams, n_envs: int, seed: int, monitor_dir: Path, append: bool) -> VecEnv:
    """The training or evaluation envs: the native batched env (one process, K robots in
    one numba call) for ids that have one, else SB3's vector envs of single envs."""
    if gym.spec(hp.env_id).vector_entry_point == VECTOR_ENTRY_POINT:
        venv = CiliaBotVecEnv(hp.env_id, n_envs, **hp.env_kwargs)
        venv.seed(seed)
        monitor_dir.mkdir(parents=True, exist_ok=True)
        # VecMonitor always starts a new file: a resumed run writes its own beside the first
        name = "vec" if not append else f"vec_resumed_{time.strftime('%Y%m%d_%H%M%S')}"
        keywords = hp.monitor_kwargs.get("info_keywords", MONITOR_INFO_KEYWORDS)
        monitored = VecMonitor(venv, filename=str(monitor_dir / name), info_keywords=tuple(keywords))
        if hp.residual is None:
            return monitored
        return ResidualVecEnv(monitored, hp.residual, venv.vector.env)
    return make_vec_env(
        partial(make_env, hp.env_id), n_envs=n_envs, seed=seed, env_kwargs=hp.env_kwargs,
        monitor_dir=str(monitor_dir), monitor_kwargs={**hp.monitor_kwargs, "override_existing": not append},
        vec_env_cls=SubprocVecEnv if n_envs > 1 else DummyVecEnv,
    )


def _earlier_run(out_dir: Path, start_timesteps: int) -> tuple[dict[str, np.ndarray] | None, float | None]:
    """What a run resumed at ``start_timesteps`` keeps of the earlier run in ``out_dir``: its
    evaluations up to that step (None without any), and its total wall-clock time if its
    summary ended exactly there (None otherwise: resumed from an earlier checkpoint)."""
    evaluations, wall_clock = None, None
    path = out_dir / "eval" / "evaluations.npz"
    if path.is_file():
        with np.load(path) as data:
            keep = data["timesteps"] <= start_timesteps
            evaluations = {key: data[key][keep] for key in data.files} if keep.any() else None
    summary_path = out_dir / "train_summary.json"
    if summary_path.is_file():
        summary = json.loads(summary_path.read_text())
        if summary.get("num_timesteps") == start_timesteps and summary.get("earlier_wall_clock_known", True):
            wall_clock = float(summary["wall_clock_seconds"])
    return evaluations, wall_clock


def _prepend_evaluations(path: Path, earlier: dict[str, np.ndarray]) -> None:
    """Put ``earlier`` evaluations before those EvalCallback wrote to ``path`` (if any)."""
    new = {}
    if path.is_file():
        with np.load(path) as data:
            new = {key: data[key] for key in data.files}
    np.savez(path, **{key: np.concatenate([values, new[key]]) if key in new else values
                      for key, values in earlier.items()})


@contextmanager
def _sigterm_as_ctrl_c() -> Iterator[None]:
    """Within the block, SIGTERM raises ``KeyboardInterrupt`` as Ctrl-C does, so that a run
    stopped by ``kill`` or by a scheduler saves its checkpoint too. (A job that a
    non-interactive shell starts in the background ignores SIGINT, so there SIGTERM is the
    signal that stops it cleanly.) Only the main thread can set handlers: elsewhere, none."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _save_checkpoint(model: PPO, train_env: VecEnv, directory: Path) -> Path:
    """Save the model (and its VecNormalize statistics) as CheckpointCallback names its
    files, so that ``--resume`` takes it; the path of the model file."""
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"ppo_{model.num_timesteps}_steps.zip"
    model.save(path)
    if isinstance(train_env, VecNormalize):
        train_env.save(str(vecnormalize_path(path)))
    return path


def git_commit() -> str | None:
    """HEAD of the repository the package runs from, with "-dirty" for uncommitted changes."""
    import subprocess

    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return commit.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def package_versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    versions = {}
    for package in ("cilia_gym", "gymnasium", "stable-baselines3", "torch", "numpy", "numba", "scipy"):
        try:
            versions[package] = version(package)
        except PackageNotFoundError:
            versions[package] = "not installed"
    return versions


def _importable(*modules: str) -> bool:
    return all(importlib.util.find_spec(name) is not None for name in modules)


def train(
    config: str | Path | Hyperparams,
    *,
    seed: int = 0,
    timesteps: int | None = None,
    out: str | Path | None = None,
    resume: str | Path | None = None,
    n_envs: int | None = None,
    eval_freq: int = 5000,
    eval_episodes: int = 3,
    checkpoint_freq: int = 10000,
    after_evaluation: Callable[[int, float], bool] | None = None,
) -> TrainResult:
    """Train (or, with ``resume``, continue training) PPO; see the module docstring.

    ``timesteps`` (default: the file's ``n_timesteps``) is the run's total: a resumed run
    trains until the model's ``num_timesteps`` reaches it, using the checkpoint's own PPO
    hyperparameters and VecNormalize statistics. ``eval_freq`` and ``checkpoint_freq``
    count env steps summed over the ``n_envs`` envs. ``after_evaluation(num_timesteps,
    mean_return)`` is called after each evaluation; when it returns False, training stops
    there and the run is saved as it is (a hyperparameter search's pruning).
    """
    hp = config if isinstance(config, Hyperparams) else load_hyperparams(config)
    commit = git_commit()  # the code the run starts with (HEAD may move while it trains)
    n_envs = n_envs or hp.n_envs
    total_timesteps = int(timesteps or hp.n_timesteps)
    out_dir = Path(out) if out is not None else RUNS_DIR / f"{hp.study}_seed{seed}"
    (out_dir / "best").mkdir(parents=True, exist_ok=True)
    env_spec = {"env_id": hp.env_id, "env_kwargs": hp.env_kwargs}
    if hp.residual is not None:
        env_spec["residual"] = hp.residual._asdict()
    (out_dir / ENV_SPEC_FILE).write_text(json.dumps(env_spec, indent=2))
    # the entry with its env named, so that load_hyperparams(config.yml) rebuilds this run's hyperparameters
    (out_dir / "config.yml").write_text(yaml.safe_dump({hp.study: {"env": hp.env_id, **hp.raw}}, sort_keys=False))
    arguments = {"config": str(hp.source), "study": hp.study, "seed": seed, "timesteps": timesteps,
                 "out": str(out_dir), "resume": None if resume is None else str(resume), "n_envs": n_envs,
                 "eval_freq": eval_freq, "eval_episodes": eval_episodes, "checkpoint_freq": checkpoint_freq}
    (out_dir / ("args.yml" if resume is None else f"args_resumed_{time.strftime('%Y%m%d_%H%M%S')}.yml")).write_text(
        yaml.safe_dump(arguments, sort_keys=False))

    if resume is not None:
        if not Path(resume).is_file():
            raise FileNotFoundError(f"resume checkpoint not found: {resume}")
        statistics = vecnormalize_path(resume)
        if hp.normalize_kwargs is not None and not statistics.is_file():
            raise FileNotFoundError(f"VecNormalize statistics of {resume} not found: {statistics}")
    train_env = _vec_env(hp, n_envs, seed, out_dir / "monitor", append=resume is not None)
    eval_env = _vec_env(hp, 1, seed + 10_000, out_dir / "eval_monitor", append=resume is not None)
    if hp.normalize_kwargs is not None:
        eval_env = VecNormalize(eval_env, **{**hp.normalize_kwargs, "training": False, "norm_reward": False})
        if resume is None:
            train_env = VecNormalize(train_env, **hp.normalize_kwargs)
        else:
            train_env = VecNormalize.load(str(statistics), train_env)
            train_env.training = True
    if resume is None:
        model = PPO(env=train_env, seed=seed, verbose=1, **hp.model_kwargs)
    else:
        model = PPO.load(resume, env=train_env, device=hp.model_kwargs["device"])
        if model.num_timesteps >= total_timesteps:
            train_env.close()
            eval_env.close()
            raise ValueError(f"checkpoint {resume} already has {model.num_timesteps} >= {total_timesteps} "
                             "timesteps; pass a larger --timesteps")
        model.set_random_seed(seed + model.num_timesteps)  # so the resumed run does not replay the first seeds
    start_timesteps = model.num_timesteps

    formats = ["stdout", "csv"]
    if _importable("tensorboard"):
        formats.append("tensorboard")
    else:
        print("TensorBoard: package not installed (pip install tensorboard); logging to stdout and CSV only")
    log_dir = out_dir / ("logs" if resume is None else f"logs_resumed_at_{start_timesteps}")
    model.set_logger(configure(str(log_dir), formats))
    earlier_evaluations, earlier_wall_clock = _earlier_run(out_dir, start_timesteps) if resume else (None, None)
    if earlier_evaluations is not None and earlier_evaluations["results"].shape[1] != eval_episodes:
        train_env.close()
        eval_env.close()
        raise ValueError(f"eval_episodes: the run in {out_dir} evaluated {earlier_evaluations['results'].shape[1]} "
                         f"episodes per evaluation, got {eval_episodes}; resume with the same number")
    if earlier_evaluations is not None:  # EvalCallback starts a new file; keep the old one beside it
        evaluations_path = out_dir / "eval" / "evaluations.npz"
        evaluations_path.rename(evaluations_path.with_name(f"evaluations_until_{start_timesteps}.npz"))

    save_best_statistics = None
    if hp.normalize_kwargs is not None:
        save_best_statistics = _SaveVecNormalize(out_dir / "best" / "vecnormalize.pkl")
    callbacks = [
        EvalCallback(eval_env, n_eval_episodes=eval_episodes, eval_freq=max(eval_freq // n_envs, 1),
                     deterministic=True, best_model_save_path=str(out_dir / "best"), log_path=str(out_dir / "eval"),
                     callback_on_new_best=save_best_statistics,
                     callback_after_eval=None if after_evaluation is None else _AfterEvaluation(after_evaluation)),
        CheckpointCallback(save_freq=max(checkpoint_freq // n_envs, 1), save_path=str(out_dir / "checkpoints"),
                           name_prefix="ppo", save_vecnormalize=True),
    ]
    callbacks.append(_ProgressBar(total_timesteps - start_timesteps))

    started = time.perf_counter()
    try:
        with _sigterm_as_ctrl_c():
            model.learn(total_timesteps - start_timesteps, callback=callbacks, reset_num_timesteps=resume is None)
    except KeyboardInterrupt:
        checkpoint = _save_checkpoint(model, train_env, out_dir / "checkpoints")
        print(f"Interrupted at {model.num_timesteps} timesteps; saved {checkpoint}; go on with "
              f"--out {out_dir} --resume {checkpoint}", file=sys.stderr, flush=True)
        train_env.close()
        eval_env.close()
        raise
    finally:  # however the run ends, its evaluations file holds the whole run's
        if earlier_evaluations is not None:
            _prepend_evaluations(out_dir / "eval" / "evaluations.npz", earlier_evaluations)
    wall_clock = time.perf_counter() - started
    model.save(out_dir / "model.zip")
    if hp.normalize_kwargs is not None:
        train_env.save(str(out_dir / "vecnormalize.pkl"))
    summary = {
        "config": str(hp.source), "study": hp.study, "env_id": hp.env_id, "env_kwargs": hp.env_kwargs, "hyperparams": hp.raw,
        "residual": None if hp.residual is None else hp.residual._asdict(),
        "seed": seed, "n_envs": n_envs, "resumed_from": str(resume) if resume is not None else None,
        "start_timesteps": start_timesteps, "num_timesteps": model.num_timesteps,
        # from timestep 0 when the earlier run's time is known, else this segment's only
        "wall_clock_seconds": wall_clock + (earlier_wall_clock or 0.0),
        "segment_wall_clock_seconds": wall_clock, "earlier_wall_clock_known": not resume or earlier_wall_clock is not None,
        "tensorboard": "tensorboard" in formats,
        "vec_env": type(train_env.unwrapped).__name__,
        "git_commit": commit,
        "versions": package_versions(),
    }
    (out_dir / "train_summary.json").write_text(json.dumps(summary, indent=2))
    train_env.close()
    eval_env.close()
    print(f"Trained {model.num_timesteps - start_timesteps} timesteps (total {model.num_timesteps}) "
          f"in {wall_clock:.1f} s wall clock; saved to {out_dir}")
    return TrainResult(out_dir, model.num_timesteps, wall_clock)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m agents.train", description=__doc__.split("\n")[0])
    parser.add_argument("--config", required=True, help="hyperparameter YAML, e.g. configs/agents/ppo.yml")
    parser.add_argument("--study", "--env", dest="study",
                        help="entry of the YAML: a study name, or an env id in rl-zoo3 files (default: its only entry)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timesteps", type=int, help="total timesteps (default: n_timesteps of the YAML)")
    parser.add_argument("--out", help=f"output directory (default: {RUNS_DIR}/<study>_seed<S>)")
    parser.add_argument("--resume", help="checkpoint .zip to continue from (its VecNormalize .pkl beside it)")
    parser.add_argument("--n-envs", type=int, help="parallel envs (default: n_envs of the YAML)")
    parser.add_argument("--eval-freq", type=int, default=5000, help="env steps between evaluations")
    parser.add_argument("--eval-episodes", type=int, default=3)
    parser.add_argument("--checkpoint-freq", type=int, default=10000, help="env steps between checkpoints")
    args = parser.parse_args(argv)
    try:
        hp = load_hyperparams(args.config, args.study)
    except (FileNotFoundError, ValueError) as error:
        parser.error(f"--config: {error}")
    if args.resume is not None and not Path(args.resume).is_file():
        parser.error(f"--resume: checkpoint not found: {args.resume}")
    for name in ("timesteps", "n_envs", "eval_freq", "eval_episodes", "checkpoint_freq"):
        value = getattr(args, name)
        if value is not None and value < 1:
            parser.error(f"--{name.replace('_', '-')}: expected >= 1, got {value}")
    train(hp, seed=args.seed, timesteps=args.timesteps, out=args.out, resume=args.resume, n_envs=args.n_envs,
          eval_freq=args.eval_freq, eval_episodes=args.eval_episodes, checkpoint_freq=args.checkpoint_freq)


if __name__ == "__main__":
    main()
