"""The PPO studies: committed models against the thesis, zero and random policies.

    python -m agents.study [--study NAME ...] [--episodes 3] [--seed 100]
    python -m agents.study --collect runs/agents/ppo_full_rate_seed1 ...   # copy a run into agents/models/
    python -m agents.study --springs    # thesis controller on k legs against basal spring stiffness
    python -m agents.study --placements [MODEL ...]  # thesis controller (and models) on k = 1, 2, 3 legs
    python -m agents.study --torsion    # thesis controller on k legs against basal torsion spring stiffness
    python -m agents.study --curve runs/agents/v1_ppo_full_rate_seed0 [...]   # runs' curves, also unfinished
    python -m agents.study --pareto [MODEL ...]   # the thesis controller's speed / CoT front against models
    python -m agents.study --updates RUN_DIR [...]  # PPO's update sizes (KL, clip fraction, std) along runs
    python -m agents.study --energy [RUN_DIR ...]  # the thesis gait under the energy reward: rate, lag, noise
    python -m agents.study --seeds MODEL MODEL [...]  # a study's seeds: mean, std, interval over seeds

For each study, evaluates every committed model under ``agents/models/<study>_seed*/``
and the named policies on the study's env (episodes seeded ``seed``, ``seed + 1``, ...),
writes ``agents/results/<study>.md`` (one row per policy: mean ± std over episodes, and
per model its training time; a row of the mean ± std over seeds of the models' means)
and ``agents/results/<study>_learning.png`` (EvalCallback returns of each seed against
timesteps, with their mean and spread, and against training wall-clock hours). A GIF of the best model's first evaluation episode
goes to ``agents/results/<study>.gif``.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import shutil
import textwrap
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from cilia_gym.policies import ThesisPolicy

from .evaluate import evaluate_policy_metrics, resolve_env, run_episode, summarize
from .metrics import circular_mean_deg, circular_spread_deg, robot_weight
from .train import git_commit, load_hyperparams, make_env

ROOT = Path(__file__).resolve().parent
MODELS, RESULTS = ROOT / "models", ROOT / "results"
#: what a committed run directory needs (``agents.train`` writes them, evaluations under eval/)
RUN_FILES = ("model.zip", "vecnormalize.pkl", "env.json", "train_summary.json", "eval/evaluations.npz")
GIF_FRAME_SECONDS = 0.2  # simulated time between GIF frames


CONFIG = ROOT.parent / "configs" / "agents" / "ppo.yml"


class NamedPolicy(NamedTuple):
    """A reference row of a study table: a named policy of ``agents.evaluate`` with its arguments."""

    label: str
    policy: str
    policy_kwargs: dict[str, Any] | None = None
    #: its legend entry when learning curves draw its return as a reference line (None: not drawn)
    curve_label: str | None = None


@dataclass(frozen=True)
class Study:
    env_id: str
    env_kwargs: dict[str, Any]
    question: str
    #: envs of the "thesis" rows: the study's env where it has a thesis controller, and the
    #: rate-mode env of the same version where the study's actions are not target rates
    #: (there the thesis controller is the continuous P-law, see ThesisPolicy)
    thesis_envs: tuple[tuple[str, dict[str, Any]], ...]
    #: the reference rows beside the study's PPO rows (see :func:`named_policies`)
    named: tuple[NamedPolicy, ...]


#: the fastest hand-designed moment controller of ``benchmarks.studies.moment_baseline``
#: (by speed; per episode every constant from -max_moment / 2 walks about as far, docs/agents.md):
#: the constant moment -max_moment on every driven leg
OPEN_LOOP_BAR = NamedPolicy("constant -1 = -max_moment on every driven leg (the open-loop bar)", "constant",
                            {"action": -1.0}, "open-loop bar (constant -max_moment)")


def spec_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """Every kwarg ``gymnasium.make(env_id, **env_kwargs)`` passes to the env: the registered
    defaults of ``env_id`` updated with ``env_kwargs``."""
    return {**gym.spec(env_id).kwargs, **env_kwargs}


def named_policies(env_id: str, env_kwargs: dict[str, Any]) -> tuple[NamedPolicy, ...]:
    """The thesis controller, the zero and the random action, and in moment mode the open-loop bar."""
    moment_mode = spec_kwargs(env_id, env_kwargs)["action_mode"] == "moment"
    thesis = NamedPolicy("thesis", "thesis", curve_label="sampled thesis P-law" if moment_mode else "thesis controller")
    return (thesis, NamedPolicy("zero", "zero"), NamedPolicy("random", "random")) + ((OPEN_LOOP_BAR,) if moment_mode else ())


def thesis_envs(env_id: str, env_kwargs: dict[str, Any]) -> tuple[tuple[str, dict[str, Any]], ...]:
    kwargs = spec_kwargs(env_id, env_kwargs)
    if kwargs["action_mode"] == "rate":
        return ((env_id, env_kwargs),)
    # the same robot: its driven legs and its config (e.g. torsion springs) carry over
    rate_env = (f"CiliaBotRate-{env_id.rsplit('-', 1)[1]}",
                {key: kwargs[key] for key in ("actuated_legs", "config_overrides") if kwargs.get(key)})
    return ((rate_env,) if kwargs["action_mode"] == "shear" else ((env_id, env_kwargs), rate_env))


def load_studies(config: Path = CONFIG) -> dict[str, Study]:
    """Every study of the agents' hyperparameter file, with the env (id and kwargs) it trains on."""
    from .train import load_hyperparams

    names = [key for key in yaml.safe_load(config.read_text()) if not str(key).startswith("_")]
    studies = {}
    for name in names:
        hp = load_hyperparams(config, name)
        studies[name] = Study(hp.env_id, hp.env_kwargs, hp.description, thesis_envs(hp.env_id, hp.env_kwargs),
                              named_policies(hp.env_id, hp.env_kwargs))
    return studies


STUDIES = load_studies()
COLUMNS = (("forward_speed", "speed [m/s]", ".3f"), ("distance", "distance [m]", ".2f"),
           ("actuation_work", "work [J]", ".0f"), ("cost_of_transport", "CoT", ".2f"),
           ("mean_lag_deg", "mean lag [deg]", ".1f"), ("lag_spread_deg", "lag spread [deg]", ".1f"),
           ("metachronal_order", "order", ".3f"))


def model_dirs(study: str) -> list[Path]:
    return sorted(path for path in MODELS.glob(f"{study}_seed*") if (path / "model.zip").is_file())


class Curve(NamedTuple):
    """One run's learning curve: its mean deterministic EvalCallback return at each
    evaluation, against training timesteps and training wall-clock hours."""

    name: str
    timesteps: np.ndarray
    returns: np.ndarray
    hours: np.ndarray


def common_evaluations(curves: list[Curve]) -> tuple[np.ndarray, np.ndarray]:
    """A grid of timesteps in the range every seed covers, and each seed's returns there
    (seeds, timesteps). The grid is the evaluation steps of the seed with the fewest of them
    in that range, and the other seeds are linearly interpolated onto it. Runs may use
    different evaluation frequencies or lengths, and a resumed run evaluates at steps offset
    from the resume point."""
    low, high = max(c.timesteps[0] for c in curves), min(c.timesteps[-1] for c in curves)
    in_range = [c.timesteps[(c.timesteps >= low) & (c.timesteps <= high)] for c in curves]
    steps = min(in_range, key=len)
    return steps, np.array([np.interp(steps, curve.timesteps, curve.returns) for curve in curves])


def progress_segments(directory: Path) -> list[tuple[int, list[dict[str, str]]]]:
    """SB3's progress-log rows of a run, one segment per training process in the order they
    ran: (the timestep it resumed at, 0 for the first; its rows). A collected run keeps them
    as ``progress.csv`` and ``progress_resumed_at_<N>.csv``, an ``agents.train`` directory
    as ``logs/progress.csv`` and ``logs_resumed_at_<N>/progress.csv``."""
    segments = []
    for path in [*directory.glob("progress*.csv"), *directory.glob("logs*/progress.csv")]:
        label = path.stem if path.parent == directory else path.parent.name
        start = int(label.rsplit("_", 1)[1]) if "_resumed_at_" in label else 0
        with path.open() as handle:
            segments.append((start, list(csv.DictReader(handle))))
    return sorted(segments, key=lambda segment: segment[0])


def straight_through_rows(directory: Path) -> list[dict[str, str]]:
    """The progress-log rows of the run that went straight through: a segment resumed at
    step N replaces the rows past N of the segments before it (lost work of a stopped process)."""
    rows: list[dict[str, str]] = []
    for start, segment in progress_segments(directory):
        rows = [row for row in rows if float(row["time/total_timesteps"]) <= start] + segment
    return rows


def wall_clock_hours(directory: Path, timesteps: np.ndarray) -> np.ndarray:
    """Training wall-clock hours of a collected run when it reached ``timesteps``.

    From SB3's progress logs (``progress.csv`` and, for each resumed segment,
    ``progress_resumed_at_<N>.csv``; in a run's own directory ``logs/`` and
    ``logs_resumed_at_<N>/``): a segment resumed at step N starts at the time the
    run had reached at N, so the hours are those of a run that went straight through (work
    done past a checkpoint and lost with a stopped process does not count). Without logs
    (the runs collected before logs were kept): linear in the total of
    ``train_summary.json``."""
    segments = []
    for start, rows in progress_segments(directory):
        rows = [row for row in rows if row.get("time/time_elapsed")]
        steps = np.array([float(row["time/total_timesteps"]) for row in rows])
        seconds = np.array([float(row["time/time_elapsed"]) for row in rows])
        segments.append((start, steps, seconds))
    if not segments or segments[0][0] != 0:
        summary = json.loads((directory / "train_summary.json").read_text())
        return timesteps * summary["wall_clock_seconds"] / summary["num_timesteps"] / 3600.0
    points = [(0.0, 0.0)]  # (timesteps, seconds) of the run that went straight through
    for i, (start, steps, seconds) in enumerate(segments):
        end = segments[i + 1][0] if i + 1 < len(segments) else np.inf
        points = [point for point in points if point[0] <= start]
        offset = np.interp(start, *np.array(points).T)
        points += [(step, offset + second) for step, second in zip(steps, seconds) if start < step <= end]
    return np.interp(timesteps, *np.array(points).T) / 3600.0


def load_curves(directories: list[Path]) -> list[Curve]:
    """The :class:`Curve` of each directory with ``evaluations.npz`` (collected runs) or
    ``eval/evaluations.npz`` (``agents.train`` output directories)."""
    curves = []
    for directory in directories:
        # an agents.train directory that is still training (or stopped) keeps the evaluations
        # before its last resume in eval/evaluations_until_<N>.npz until it finishes
        paths = [directory / "evaluations.npz"] if (directory / "evaluations.npz").is_file() else sorted(
            (directory / "eval").glob("evaluations_until_*.npz"),
            key=lambda path: int(path.stem.rsplit("_", 1)[1])) + [directory / "eval" / "evaluations.npz"]
        timesteps, returns = [], []
        last = -1  # the last timestep kept so far
        for path in filter(Path.is_file, paths):
            # evaluations_until_<N>: only up to N (a run resumed at N dropped what came after)
            until = int(path.stem.rsplit("_", 1)[1]) if path.stem.startswith("evaluations_until_") else np.inf
            with np.load(path) as data:
                keep = (data["timesteps"] <= until) & (data["timesteps"] > last)
                timesteps.append(data["timesteps"][keep])
                returns.append(data["results"].mean(axis=1)[keep])
            if timesteps[-1].size:
                last = timesteps[-1][-1]
        if timesteps:
            steps = np.concatenate(timesteps)
            curves.append(Curve(directory.name, steps, np.concatenate(returns), wall_clock_hours(directory, steps)))
    return curves


def learning_curves(study: str, curves: list[Curve], out: Path,
                    references: list[tuple[str, float]] = ()) -> Path | None:
    """PNG ``out`` of the evaluation return against training timesteps (left: per seed, with
    the mean and min-max band over seeds) and against training wall-clock hours (right, per
    seed), with each (label, return) of ``references`` (reference policies on the same env)
    as a dashed line; None without curves."""
    from cilia_gym.plotting import subplots

    if not curves:
        return None
    figure, (by_steps, by_hours) = subplots(1, 2, figsize=(11.0, 4.5), sharey=True)
    for curve in curves:
        # markers, so that a run with a single evaluation (e.g. stopped early) shows
        by_steps.plot(curve.timesteps, curve.returns, "o-", lw=1, ms=3, alpha=0.6, label=curve.name)
        by_hours.plot(curve.hours, curve.returns, "o-", lw=1, ms=3, alpha=0.6, label=curve.name)
    if len(curves) > 1:
        steps, stacked = common_evaluations(curves)
        by_steps.plot(steps, stacked.mean(axis=0), "ko-", lw=2, ms=4, label="mean over seeds")
        by_steps.fill_between(steps, stacked.min(axis=0), stacked.max(axis=0), color="0.8", label="min-max over seeds")
    for (label, value), colour in zip(references, ("k", "tab:red", "tab:purple")):
        for axes in (by_steps, by_hours):
            axes.axhline(value, color=colour, ls="--", lw=1, label=label)
    by_steps.set_xlabel("training timesteps")
    by_steps.set_ylabel("evaluation return (deterministic)")
    by_hours.set_xlabel("training wall clock [h] (this 2-core machine, shared with other jobs)")
    for axes in (by_steps, by_hours):
        axes.grid(alpha=0.3)
    by_steps.legend(fontsize=8)
    figure.suptitle(textwrap.fill(f"{study}: {STUDIES[study].question}", 150), fontsize=9)
    figure.tight_layout()
    figure.savefig(out, dpi=110)
    return out


def mean_curve_text(curves: list[Curve]) -> str:
    """The mean evaluation return over seeds at the timesteps all seeds share, as one line
    (the numbers behind the black curve, for comparing studies at equal budgets)."""
    steps, stacked = common_evaluations(curves)
    stride = -(-len(steps) // 12)  # at most 12 points, always the last
    chosen = list(range(len(steps) - 1, -1, -stride))[::-1]
    points = ", ".join(f"{steps[i]}: {stacked[:, i].mean():.1f}" for i in chosen)
    return f"Mean evaluation return over the {len(curves)} seeds (deterministic EvalCallback episodes): {points}."


def mean_over_seeds(key: str, values: list[float]) -> float:
    """Mean of the seeds' values; circular for the mean phase lag (an angle)."""
    return circular_mean_deg(values) if key == "mean_lag_deg" else float(np.mean(values))


def spread_over_seeds(key: str, values: list[float]) -> float:
    """Standard deviation over seeds; circular spread for the mean phase lag."""
    return circular_spread_deg(values) if key == "mean_lag_deg" else float(np.std(values))


def collect_run(run_dir: Path, models: Path = MODELS) -> Path:
    """Copy the files of an ``agents.train`` output directory that evaluation and the
    learning curves need into ``models/<run name>/`` (default ``agents/models/``): the
    ``RUN_FILES`` and SB3's progress logs (``progress.csv``, ``progress_resumed_at_<N>.csv``)."""
    missing = [name for name in RUN_FILES if not (run_dir / name).is_file()]
    if missing:
        raise FileNotFoundError(f"{run_dir}: missing {', '.join(missing)} (is it an agents.train output directory?)")
    target = models / run_dir.name
    target.mkdir(parents=True, exist_ok=True)
    for name in RUN_FILES:
        shutil.copy2(run_dir / name, target / Path(name).name)
    for log in sorted(run_dir.glob("logs*/progress.csv")):  # logs/ and logs_resumed_at_<N>/: wall-clock curves
        segment = log.parent.name
        shutil.copy2(log, target / ("progress.csv" if segment == "logs" else f"progress_{segment[len('logs_'):]}.csv"))
    return target


def metric_cells(summary: dict[str, Any]) -> str:
    """The COLUMNS of one evaluation summary as table cells, mean ± std over episodes."""
    return " | ".join(f"{summary[key]['mean']:{spec}} ± {summary[key]['std']:{spec}}" for key, _, spec in COLUMNS)


def named_policy_summaries(definition: Study, env_id: str, env_kwargs: dict[str, Any], episodes: int,
                           seed: int) -> Iterator[tuple[str, dict[str, Any]]]:
    """(label, evaluation summary) of each named policy of ``definition`` on ``env_id`` with
    ``env_kwargs``, and of the thesis controller also on the study's other thesis envs,
    labelled "thesis (on <env>)"."""
    for named in definition.named:
        for on_env in definition.thesis_envs if named.policy == "thesis" else ((env_id, env_kwargs),):
            summary = evaluate_policy_metrics(*on_env, named.policy, episodes, seed,
                                              policy_kwargs=named.policy_kwargs)[1]
            yield (named.label if on_env == (env_id, env_kwargs) else f"{named.label} (on {on_env[0]})"), summary


def curve_references(definition: Study, summary_of) -> list[tuple[str, float]]:
    """(legend label, mean evaluation return) of the named policies of ``definition`` that
    learning curves draw (a ``curve_label``), the thesis controller only where the study's
    env has one (not in shear mode); ``summary_of(named)``: that policy's evaluation summary
    on the study's env."""
    return [(named.curve_label, summary_of(named)["episode_return"]["mean"]) for named in definition.named
            if named.curve_label and (named.policy != "thesis"
                                      or (definition.env_id, definition.env_kwargs) in definition.thesis_envs)]


def run_study(study: str, episodes: int, seed: int) -> str:
    definition = STUDIES[study]
    env_id, env_kwargs = definition.env_id, definition.env_kwargs
    directories = model_dirs(study)
    RESULTS.mkdir(parents=True, exist_ok=True)
    header = "| policy | " + " | ".join(label for _, label, _ in COLUMNS) + " | ended early | training |"
    lines = [f"## {study}: {definition.question}", "", f"`{env_id}` with {env_kwargs or 'default kwargs'}, "
             f"{episodes} episodes of 20 s from seed {seed} (mean ± std over episodes).", "",
             provenance(f"--study {study} --episodes {episodes} --seed {seed}"), "", header,
             "|" + "---|" * (len(COLUMNS) + 3)]

    def add_row(name: str, summary: dict[str, Any], training: str = "") -> None:
        lines.append(f"| {name} | {metric_cells(summary)} | {summary['fraction_ended_early']:.2f} | {training} |")
        print(lines[-1], flush=True)

    model_summaries = []
    for directory in directories:
        _, summary = evaluate_policy_metrics(env_id, env_kwargs, str(directory / "model.zip"), episodes, seed)
        train = json.loads((directory / "train_summary.json").read_text())
        add_row(directory.name, summary, f"{train['num_timesteps']} steps, {train['wall_clock_seconds'] / 60:.0f} min")
        model_summaries.append(summary)
    if len(directories) > 1:
        cells = []
        for key, _, spec in COLUMNS:
            values = [summary[key]["mean"] for summary in model_summaries]
            cells.append(f"{mean_over_seeds(key, values):{spec}} ± {spread_over_seeds(key, values):{spec}}")
        lines.append(f"| **PPO, mean ± std over {len(directories)} seeds** | " + " | ".join(cells) + " | | |")
    on_study_env = {}
    for label, summary in named_policy_summaries(definition, env_id, env_kwargs, episodes, seed):
        add_row(label, summary)
        on_study_env[label] = summary
    references = curve_references(definition, lambda named: on_study_env[named.label])

    curves = load_curves(directories)
    figure = learning_curves(study, curves, RESULTS / f"{study}_learning.png", references)
    if figure is not None:
        lines += ["", f"![learning curves]({figure.name})", "", mean_curve_text(curves)]
    if directories:
        speeds = [summary["forward_speed"]["mean"] for summary in model_summaries]
        fastest = directories[int(np.argmax(speeds))] / "model.zip"
        # about 5 frames per simulated second, played back in real time
        control_dt = spec_kwargs(env_id, env_kwargs)["control_dt"]
        stride = max(1, round(GIF_FRAME_SECONDS / control_dt))
        evaluate_policy_metrics(env_id, env_kwargs, str(fastest), 1, seed, video=RESULTS / f"{study}.gif",
                                video_stride=stride)
        lines += ["", f"![best learned gait]({study}.gif)"]
    text = "\n".join(lines) + "\n"
    (RESULTS / f"{study}.md").write_text(text)
    return text


#: (actuated legs, spring constant alpha = beta [N/m]) of the spring-stiffness study
SPRING_CASES = [(k, stiffness) for k in (3, 5, 9) for stiffness in (50.0, 500.0, 5000.0)]
SPRING_ENV = "CiliaBotRate-v0"


def provenance(arguments: str, program: str = "agents.study") -> str:
    """The line that says which command wrote a results table, when, and from which commit."""
    import datetime

    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return f"Written by `python -m {program} {arguments}` on {now} at commit {git_commit()}."


def write_table(name: str, lines: list[str]) -> str:
    """Write ``lines`` to ``agents/results/<name>`` and return the text."""
    text = "\n".join(lines) + "\n"
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / name).write_text(text)
    return text


def spring_study(episodes: int, seed: int) -> str:
    """The thesis controller (rate mode) on k evenly spaced legs, the others passive, with
    both basal spring constants (leg-leg alpha, leg-body beta; thesis 500 N/m) scaled
    together: how much coordination do the springs carry? ``agents/results/springs.md``."""
    header = "| actuated legs | alpha = beta [N/m] | " + " | ".join(label for _, label, _ in COLUMNS) + " | ended early |"
    lines = ["## Basal spring stiffness: the thesis controller on k of 9 legs", "",
             f"`{SPRING_ENV}` with `actuated_legs` = k and `config_overrides` = {{springs.alpha, springs.beta}}, "
             f"{episodes} episodes of 20 s from seed {seed} (mean ± std over episodes).", "",
             provenance(f"--springs --episodes {episodes} --seed {seed}"), "", header,
             "|" + "---|" * (len(COLUMNS) + 3)]
    for legs, stiffness in SPRING_CASES:
        env_kwargs = {"actuated_legs": legs, "config_overrides": {"springs.alpha": stiffness, "springs.beta": stiffness}}
        _, summary = evaluate_policy_metrics(SPRING_ENV, env_kwargs, "thesis", episodes, seed)
        lines.append(f"| {legs} | {stiffness:g} | {metric_cells(summary)} | {summary['fraction_ended_early']:.2f} |")
        print(lines[-1], flush=True)
    return write_table("springs.md", lines)


#: where k actuated legs sit (leg indices; leg 1 is the rearmost, leg 9 the front one)
PLACEMENTS = {
    1: {"rear": [0], "centre": [4], "front": [8]},
    2: {"rear": [0, 1], "centre": [4, 5], "spread (rear and front)": [0, 8], "front": [7, 8]},
    3: {"rear": [0, 1, 2], "centre": [3, 4, 5], "spread": [0, 4, 8], "front": [6, 7, 8]},
    5: {"odd legs (v2_ppo_reduced5_rate's)": [0, 2, 4, 6, 8]},
    9: {"all (the reference)": list(range(9))},
}
PLACEMENT_ENV = "CiliaBotRate-v2"
PLACEMENT_COLUMNS = (("forward_speed", "speed [m/s]", ".3f"), ("cost_of_transport", "CoT", ".2f"),
                     ("wave_order", "wave order", ".2f"), ("turning_fraction", "turning fraction", ".2f"))


def placement_models(models: list[Path]) -> dict[tuple[int, ...], list[Path]]:
    """The trained ``models`` by the legs they drive (sorted indices), each checked to have
    trained on ``PLACEMENT_ENV`` with nothing but ``actuated_legs`` set; ValueError otherwise."""
    by_legs: dict[tuple[int, ...], list[Path]] = {}
    for model in models:
        env_id, env_kwargs = resolve_env(str(model), None, None)
        if env_id != PLACEMENT_ENV or set(env_kwargs) != {"actuated_legs"}:
            raise ValueError(f"{model} trained on {env_id} {env_kwargs}, not on {PLACEMENT_ENV} with actuated_legs only")
        env = make_env(env_id, **env_kwargs)
        by_legs.setdefault(tuple(env.unwrapped.actuated.tolist()), []).append(model)
        env.close()
    return by_legs


def placement_study(episodes: int, seed: int, models: list[Path] = ()) -> str:
    """The thesis controller (rate mode) on k = 1, 2, 3, 5 (and all 9) actuated legs at the places of
    ``PLACEMENTS``, the others passive on the basal springs: which legs carry the gait? Each
    of ``models`` (trained on one of these placements, see :func:`placement_models`) gets a
    row below the thesis controller's on its legs. ``agents/results/placements.md``."""
    by_legs = placement_models(list(models))
    placed = {tuple(sorted(legs)) for places in PLACEMENTS.values() for legs in places.values()}
    unplaced = [str(model) for legs, found in by_legs.items() if legs not in placed for model in found]
    if unplaced:
        raise ValueError(f"{', '.join(unplaced)}: driven legs are none of the placements")
    header = ("| k | placement | legs | policy | " + " | ".join(label for _, label, _ in PLACEMENT_COLUMNS)
              + " | net turns, driven legs | net turns, passive legs | ended early |")
    lines = [f"## Which legs to actuate: the thesis controller on k of 9 legs ({PLACEMENT_ENV})", "",
             f"`{PLACEMENT_ENV}` with `actuated_legs` = the listed legs (1 = rearmost), the others passive, "
             f"{episodes} episodes of 20 s from seed {seed} (mean ± std over episodes). Net turns: each leg's "
             "net rotation over the episode (`agents.metrics.leg_turns`, negative in the gait's sense), "
             "averaged over episodes, then the range over the driven and over the passive legs. Below the thesis "
             "controller (omega = 0.5 rad/s), the trained models on the same legs.", "",
             provenance(" ".join(["--placements", *map(str, models), f"--episodes {episodes} --seed {seed}"])), "",
             header, "|" + "---|" * (len(PLACEMENT_COLUMNS) + 7)]
    bars: list[PlacementBar] = []
    for k, places in PLACEMENTS.items():
        for place, legs in places.items():
            trained = list(map(str, by_legs.get(tuple(sorted(legs)), [])))
            summaries = []
            for policy in ["thesis", *trained]:
                summary = placement_summary(legs, {}, episodes, seed, policy)
                summaries.append(summary)
                name = "thesis controller" if policy == "thesis" else f"`{policy}`"
                lines.append(f"| {k} | {place} | {legs_cell(legs)} | {name} | {placement_cells(summary, legs)} |")
                print(lines[-1], flush=True)
            if trained:
                bars.append(PlacementBar(f"{legs_cell(legs)}\n({place.split(' (')[0]})", summaries[0], summaries[1:]))
    if bars:
        placement_figure(bars, episodes, seed)
        lines += ["", "![speed and cost of transport of each placement](placements.png)"]
    return write_table("placements.md", lines)


class PlacementBar(NamedTuple):
    """One placement in :func:`placement_figure`: its tick label and evaluation summaries."""

    label: str
    thesis: dict[str, Any]
    models: list[dict[str, Any]]


def placement_figure(bars: list[PlacementBar], episodes: int, seed: int) -> Path:
    """``agents/results/placements.png``: speed and cost of transport of the thesis controller
    and of the trained models (their mean, with each model as a dot) on each placement."""
    from cilia_gym.plotting import subplots

    figure, (speed_axes, cost_axes) = subplots(2, 1, figsize=(11.0, 6.5), sharex=True)
    x = np.arange(len(bars))
    for axes, key, label in ((speed_axes, "forward_speed", "speed [m/s]"), (cost_axes, "cost_of_transport", "CoT")):
        thesis = [bar.thesis[key]["mean"] for bar in bars]
        trained = [[model[key]["mean"] for model in bar.models] for bar in bars]
        axes.bar(x - 0.2, thesis, 0.4, color="0.6", label="thesis controller (omega = 0.5 rad/s)")
        axes.bar(x + 0.2, [np.mean(values) for values in trained], 0.4, color="tab:blue",
                 label="trained models (mean; dots: each model)")
        for i, values in enumerate(trained):
            axes.plot(np.full(len(values), x[i] + 0.2), values, "k.", ms=4)
        axes.set_ylabel(label)
        axes.grid(alpha=0.3, axis="y")
    speed_axes.legend(fontsize=8)
    cost_axes.set_xticks(x, [bar.label for bar in bars], fontsize=7)
    cost_axes.set_xlabel("driven legs (1 = rearmost); the others passive")
    speed_axes.set_title(f"Which legs to actuate ({PLACEMENT_ENV}, {episodes} episodes from seed {seed})", fontsize=9)
    figure.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = RESULTS / "placements.png"
    figure.savefig(out, dpi=110)
    return out


def placement_summary(legs: list[int], config_overrides: dict[str, Any], episodes: int, seed: int,
                      policy: str = "thesis") -> dict[str, Any]:
    """The evaluation summary of ``policy`` (the thesis controller, or a model trained on
    these legs) on ``legs`` of ``PLACEMENT_ENV`` with ``config_overrides``."""
    if policy == "thesis":
        env_kwargs = {"actuated_legs": legs, **({"config_overrides": config_overrides} if config_overrides else {})}
        return evaluate_policy_metrics(PLACEMENT_ENV, env_kwargs, "thesis", episodes, seed)[1]
    return evaluate_policy_metrics(None, None, policy, episodes, seed)[1]


def placement_cells(summary: dict[str, Any], legs: list[int]) -> str:
    """A placement's evaluation ``summary`` as table cells: ``PLACEMENT_COLUMNS``, the net
    turns of the driven (``legs``) and of the passive legs, and the fraction ended early."""
    cells = " | ".join(f"{summary[key]['mean']:{spec}} ± {summary[key]['std']:{spec}}"
                       for key, _, spec in PLACEMENT_COLUMNS)
    turns = np.asarray(summary["leg_turns"])
    passive = np.setdiff1d(np.arange(len(turns)), legs)
    return (f"{cells} | {_value_range(turns[legs])} | {_value_range(turns[passive])} "
            f"| {summary['fraction_ended_early']:.2f}")


def legs_cell(legs: list[int]) -> str:
    """Leg indices as the tables print them (1 = rearmost)."""
    return ", ".join(str(leg + 1) for leg in legs)


#: torsion spring stiffnesses [N m/rad] (springs.torsion; 0 = the thesis robot) and the driven legs
TORSION_STIFFNESSES = (0.0, 5.0, 10.0, 20.0, 50.0, 100.0)
TORSION_PLACEMENTS = {1: [4], 3: [0, 4, 8], 5: [0, 2, 4, 6, 8], 9: list(range(9))}


def torsion_study(episodes: int, seed: int) -> str:
    """The thesis controller on k = 1, 3, 5, 9 driven legs with basal torsion springs of
    stiffness k_t between neighbouring legs (``springs.torsion``, physics/torsion.py; rest
    lag 90 deg, the thesis start's): how far do the passive legs follow the driven ones?
    ``agents/results/torsion.md``."""
    header = ("| torsion k_t [N m/rad] | k | legs | " + " | ".join(label for _, label, _ in PLACEMENT_COLUMNS)
              + " | net turns, driven legs | net turns, passive legs | ended early |")
    lines = [f"## Basal torsion springs: the thesis controller on k of 9 legs ({PLACEMENT_ENV})", "",
             f"`{PLACEMENT_ENV}` with `actuated_legs` = the listed legs (1 = rearmost) and `config_overrides` = "
             "{springs.torsion: k_t} (torsion springs between neighbouring legs' basal angles, rest lag 90 deg; "
             f"not in the thesis, whose k_t is 0), {episodes} episodes of 20 s from seed {seed} (mean ± std over "
             "episodes). Net turns as in placements.md.", "",
             provenance(f"--torsion --episodes {episodes} --seed {seed}"), "", header,
             "|" + "---|" * (len(PLACEMENT_COLUMNS) + 6)]
    for stiffness in TORSION_STIFFNESSES:
        for k, legs in TORSION_PLACEMENTS.items():
            overrides = {"springs.torsion": stiffness} if stiffness else {}
            summary = placement_summary(legs, overrides, episodes, seed)
            lines.append(f"| {stiffness:g} | {k} | {legs_cell(legs)} | {placement_cells(summary, legs)} |")
            print(lines[-1], flush=True)
    return write_table("torsion.md", lines)


def _value_range(values: np.ndarray) -> str:
    """'lo to hi' of ``values`` (2 decimals), '-' if there are none."""
    if values.size == 0:
        return "-"
    return f"{values.min():.2f}" if np.ptp(values) < 0.005 else f"{values.min():.2f} to {values.max():.2f}"


PARETO_ENV = "CiliaBotRate-v2"
#: the thesis controller's omega [rad/s] for its speed / cost-of-transport front, up to the action
#: bound 1, in fine steps because its cost of transport is not smooth in omega (docs/agents.md),
#: finer still next to the thesis gait, where the energy-aware runs' gaits are
PARETO_STEPS = ((0.1, 1.0, 0.01), (0.5, 0.54, 0.001))
PARETO_OMEGAS = tuple(sorted({round(start + step * index, 3) for start, stop, step in PARETO_STEPS
                              for index in range(round((stop - start) / step) + 1)}))


class ParetoPoint(NamedTuple):
    name: str
    speed: float  # m/s, mean over episodes
    cost_of_transport: float


def pareto_front(points: list[ParetoPoint]) -> list[ParetoPoint]:
    """The points of ``points`` that no other one dominates (as fast at no more cost, or
    faster at the same cost), by rising cost: along them the speed rises too."""
    front: list[ParetoPoint] = []
    for point in sorted(points, key=lambda point: (point.cost_of_transport, -point.speed)):
        if not front or point.speed > front[-1].speed:
            front.append(point)
    return front


def front_speed(sweep: list[ParetoPoint], cost_of_transport: float) -> float | None:
    """The speed of the front of ``sweep`` (:func:`pareto_front`) at ``cost_of_transport``:
    linear between its points, its top speed beyond its costliest point (more cost buys no
    more speed within the action bound), None below its cheapest point."""
    front = pareto_front(sweep)
    if cost_of_transport < front[0].cost_of_transport:
        return None
    return float(np.interp(cost_of_transport, [point.cost_of_transport for point in front],
                           [point.speed for point in front]))


def front_cost(sweep: list[ParetoPoint], speed: float) -> float | None:
    """The cost of transport of the front of ``sweep`` at ``speed``: linear between its
    points, its cheapest cost below its slowest point, None beyond its fastest point. A point
    is faster than the front at its own cost exactly when it is cheaper than the front at its
    own speed: along the front, speed and cost rise together."""
    front = pareto_front(sweep)
    if speed > front[-1].speed:
        return None
    return float(np.interp(speed, [point.speed for point in front], [point.cost_of_transport for point in front]))


def pareto_figure(sweep: list[ParetoPoint], front: list[ParetoPoint], trained: list[ParetoPoint],
                  episodes: int) -> None:
    """``agents/results/pareto_rate.png``: the thesis sweep, its front and the trained models,
    with the gaits next to the thesis gait, where the sweep steps finest, magnified."""
    from cilia_gym.plotting import subplots

    figure, axes = subplots(1, 1, figsize=(10.5, 4.5 + 0.12 * max(len(trained) - 20, 0)))  # room for the legend
    omega_of = dict(zip(sweep, PARETO_OMEGAS))
    fine_start, fine_stop, _ = PARETO_STEPS[-1]
    fine = [point for point in sweep if fine_start <= omega_of[point] <= fine_stop]
    inset = axes.inset_axes([0.55, 0.05, 0.38, 0.5])  # the lower right is free of points
    # the inset shows the fine sweep and every trained gait within 0.03 of its costs
    low, high = min(p.cost_of_transport for p in fine), max(p.cost_of_transport for p in fine)
    shown = fine + [p for p in trained if low - 0.03 <= p.cost_of_transport <= high + 0.03]
    costs, speeds = [p.cost_of_transport for p in shown], [p.speed for p in shown]
    inset.set_xlim(min(costs) - 0.05 * np.ptp(costs), max(costs) + 0.05 * np.ptp(costs))
    inset.set_ylim(min(speeds) - 0.1 * np.ptp(speeds), max(speeds) + 0.05 * np.ptp(speeds))
    # labels closer than about a seventh of the axes' width overlap
    for plot, label_spacing in ((axes, 0.06), (inset, 0.15 * np.ptp(inset.get_xlim()))):
        main = plot is axes
        plot.plot([p.cost_of_transport for p in sweep], [p.speed for p in sweep], ".", color="0.6", markersize=4,
                  label=f"thesis controller, omega = {PARETO_OMEGAS[0]:g} to {PARETO_OMEGAS[-1]:g} rad/s" if main
                  else None)
        plot.plot([p.cost_of_transport for p in front], [p.speed for p in front], "k.-",
                  label="its front (labels: omega [rad/s])" if main else None)
        labelled_cost = -np.inf
        for point in front:
            if (main or point in fine) and point.cost_of_transport - labelled_cost >= label_spacing:
                plot.annotate(f"{omega_of[point]:g}", (point.cost_of_transport, point.speed),
                              textcoords="offset points", xytext=(4, -10), fontsize=7)
                labelled_cost = point.cost_of_transport
        for index, point in enumerate(trained):
            path = Path(point.name)
            run = run_dir_of(path)
            label = run.name if run == path.parent else f"{run.name}, {path.stem}"
            # the colour cycle repeats after 10 points: a new marker for each round of it
            plot.plot(point.cost_of_transport, point.speed, "osD^v"[index // 10 % 5], color=f"C{index % 10}",
                      label=label if main else None)
    inset.tick_params(labelsize=7)
    inset.set_title(f"omega = {fine_start:g} to {fine_stop:g} rad/s", fontsize=7)
    axes.indicate_inset_zoom(inset, edgecolor="0.4")
    axes.set_xlabel("cost of transport")
    axes.set_ylabel("speed [m/s]")
    axes.grid(alpha=0.3)
    axes.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # outside: the points fill the axes
    axes.set_title(f"speed against cost of transport ({PARETO_ENV}, {episodes} episodes each)", fontsize=9)
    figure.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    figure.savefig(RESULTS / "pareto_rate.png", dpi=110, bbox_inches="tight")


def pareto_study(models: list[Path], episodes: int, seed: int) -> str:
    """The thesis controller's (speed, cost of transport) front over ``PARETO_OMEGAS`` on
    ``PARETO_ENV`` against trained models (each on its own env, which must have the front's
    dynamics): ``agents/results/pareto_rate.md`` and ``pareto_rate.png``. A model dominates
    the front where it is faster than the front at its own cost of transport; the front is
    the sweep's points that no other one dominates (:func:`pareto_front`)."""
    for model in models:
        env_id, env_kwargs = resolve_env(str(model), None, None)
        if env_id != PARETO_ENV or set(env_kwargs) - {"ctrl_cost_weight"}:
            raise ValueError(f"{model} trained on {env_id} {env_kwargs}, not on {PARETO_ENV}'s dynamics")
    sweep = []
    for omega in PARETO_OMEGAS:
        _, summary = evaluate_policy_metrics(PARETO_ENV, {}, "thesis", episodes, seed, policy_kwargs={"omega": omega})
        sweep.append(ParetoPoint(f"thesis, omega = {omega:g}", summary["forward_speed"]["mean"],
                                 summary["cost_of_transport"]["mean"]))
    front = pareto_front(sweep)
    lines = [f"## The thesis controller's speed / cost-of-transport front against PPO ({PARETO_ENV})", "",
             provenance(f"--pareto {' '.join(str(model) for model in models)} --episodes {episodes} --seed {seed}"), "",
             f"{episodes} episodes of 20 s from seed {seed}, means over "
             "episodes; the thesis controller at omega = "
             + " and ".join(f"{start:g} to {stop:g} rad/s in steps of {step:g}" for start, stop, step in PARETO_STEPS)
             + f". Its front: the {len(front)} of these {len(sweep)} points "
             "that no other one dominates (as fast at no more cost), marked 'front'. A model dominates the front "
             "where it is faster than the front at its own cost of transport (linear between the front's points, "
             "and its top speed beyond the costliest one), which is the same as cheaper than the front at its own "
             "speed. The margins: how much faster than the front the model is at its own cost of transport, and "
             "how much cheaper at its own speed (the same sign; where the front is steep the first is much the "
             "larger, so the second is then the one to quote).", "",
             "| policy | speed [m/s] | CoT | front's speed at this CoT | front's CoT at this speed | faster [%] | "
             "cheaper [%] | dominates |",
             "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {point.name} | {point.speed:.4f} | {point.cost_of_transport:.4f} | | | | | "
              f"{'front' if point in front else ''} |" for point in sweep]
    trained = []
    for model in models:
        _, summary = evaluate_policy_metrics(None, None, str(model), episodes, seed)
        point = ParetoPoint(str(model), summary["forward_speed"]["mean"], summary["cost_of_transport"]["mean"])
        trained.append(point)
        reference, reference_cost = front_speed(front, point.cost_of_transport), front_cost(front, point.speed)
        verdict = "cheaper than every thesis gait" if reference is None else ("yes" if point.speed > reference else "no")
        faster = "" if reference is None else f"{100 * (point.speed / reference - 1):.1f}"
        cheaper = "" if reference_cost is None else f"{100 * (reference_cost / point.cost_of_transport - 1):.1f}"
        lines.append(f"| {point.name} | {point.speed:.4f} | {point.cost_of_transport:.4f} | "
                     f"{'' if reference is None else f'{reference:.4f}'} | "
                     f"{'faster than every thesis gait' if reference_cost is None else f'{reference_cost:.4f}'} | "
                     f"{faster} | {cheaper} | {verdict} |")
        print(lines[-1], flush=True)
    pareto_figure(sweep, front, trained, episodes)
    text = "\n".join(lines) + "\n"
    (RESULTS / "pareto_rate.md").write_text(text)
    return text


ENERGY_ENV, ENERGY_ENV_KWARGS = "CiliaBotRate-v2", {"ctrl_cost_weight": 0.01}  # the energy studies' env
#: the thesis controller's omega [rad/s] in the energy landscape table (the Pareto front's is finer)
ENERGY_OMEGAS = (0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0)
#: initial neighbour lags [deg] of the thesis controller's legs (robot.phase_lag; the thesis start is 90)
ENERGY_LAGS = (0.0, 45.0, 90.0, 120.0, 180.0, -90.0, -45.0)
#: action stds of the noise on the thesis controller; 0.09 and 0.66 are about the initial gSDE
#: action stds at log_std_init = -4 and -2 (``initial_action_std``, in the same results file)
EXPLORATION_STDS = (0.0, 0.05, 0.09, 0.25, 0.66)
EXPLORATION_HOLD_STEPS = 40  # the -v2 configs' sde_sample_freq: gSDE redraws its noise every 2 s
ENERGY_STUDIES = ("v2_ppo_energy_rate_sde_kl", "v2_ppo_energy_rate_residual", "v2_ppo_energy_rate_residual_lowstd",
                  "v2_ppo_energy_rate_residual_small_updates", "v2_ppo_energy_rate_residual_gaussian")
ENERGY_HEADER = ("| return | speed [m/s] | actuation power [W] | CoT | wave order |", "|---|---|---|---|---|")


class HeldNoisePolicy:
    """``policy``'s action plus Gaussian noise of std ``std`` on each action, redrawn every
    ``hold`` steps from ``rng``: a stand-in for gSDE's exploration with ``sde_sample_freq =
    hold``, whose noise is held for as long but also varies with the state."""

    def __init__(self, policy, std: float, hold: int, rng: np.random.Generator):
        self.policy, self.std, self.hold, self.rng = policy, std, hold, rng
        self._steps, self._noise = 0, None

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = self.policy.predict(observation)
        if self._steps % self.hold == 0:
            self._noise = self.rng.normal(0.0, self.std, np.shape(action))
        self._steps += 1
        return np.clip(action + self._noise, -1.0, 1.0).astype(np.float32), state


def exploring_returns(run_dir: Path) -> list[tuple[int, float, float]]:
    """(timestep, SB3's ``rollout/ep_rew_mean``, the deterministic evaluation return) of an
    ``agents.train`` run at each of its evaluations: the return of the exploring training
    episodes (the mean over the last 100, what PPO improves) beside that of its mean action.
    The progress row nearest each evaluation; ValueError for a run without both logs."""
    rows = [row for row in straight_through_rows(run_dir) if row.get("rollout/ep_rew_mean")]
    curves = load_curves([run_dir])
    if not rows or not curves:
        raise ValueError(f"{run_dir}: expected SB3 progress logs with rollout/ep_rew_mean and evaluations")
    steps = np.array([float(row["time/total_timesteps"]) for row in rows])
    exploring = np.array([float(row["rollout/ep_rew_mean"]) for row in rows])
    return [(int(step), float(exploring[np.argmin(abs(steps - step))]), float(value))
            for step, value in zip(curves[0].timesteps, curves[0].returns)]


def initial_action_std(study: str, seed: int = 0, steps: int = 200) -> float:
    """The exploration of ``study``'s PPO policy before any update (built as ``agents.train``
    builds it, with ``seed``): the median action std over the first ``steps`` states of a
    thesis-gait episode, observations normalised by a fresh VecNormalize as at the start of
    training."""
    hp = load_hyperparams(CONFIG, study)
    venv = DummyVecEnv([lambda: make_env(hp.env_id, **hp.env_kwargs)])
    if hp.normalize_kwargs is not None:
        venv = VecNormalize(venv, **hp.normalize_kwargs)
    thesis = ThesisPolicy(venv.envs[0] if hp.normalize_kwargs is None else venv.venv.envs[0])
    with warnings.catch_warnings():  # one env's rollout is not a multiple of the 16-env batch size
        warnings.simplefilter("ignore", UserWarning)
        model = PPO(env=venv, seed=seed, **hp.model_kwargs)
    observations = [venv.reset()]
    raw = venv.get_original_obs() if hp.normalize_kwargs is not None else observations[0]
    for _ in range(steps - 1):
        action, _ = thesis.predict(raw)
        observation, *_ = venv.step(action)
        observations.append(observation)
        raw = venv.get_original_obs() if hp.normalize_kwargs is not None else observation
    venv.close()
    with torch.no_grad():
        distribution = model.policy.get_distribution(torch.as_tensor(np.concatenate(observations)))
    return float(np.median(distribution.distribution.stddev.numpy()))


def energy_weight() -> float:
    """The weight [N] of ``ENERGY_ENV``'s robot, the one in its cost of transport."""
    env = make_env(ENERGY_ENV, **ENERGY_ENV_KWARGS)
    try:
        return robot_weight(env.unwrapped.scene.config)
    finally:
        env.close()


def energy_cells(config_overrides: dict[str, Any], episodes: int, seed: int, omega: float = 0.5,
                 noise_std: float = 0.0) -> str:
    """The thesis controller at ``omega`` on ``ENERGY_ENV`` with ``config_overrides``, plus
    :class:`HeldNoisePolicy` noise of ``noise_std`` (seeded by each episode's seed): the
    cells of ``ENERGY_HEADER``, mean ± std over episodes."""
    env_kwargs = {**ENERGY_ENV_KWARGS, **({"config_overrides": config_overrides} if config_overrides else {})}
    env = make_env(ENERGY_ENV, **env_kwargs)
    try:
        weight = robot_weight(env.unwrapped.scene.config)
        rows = [run_episode(env, HeldNoisePolicy(ThesisPolicy(env, omega=omega), noise_std, EXPLORATION_HOLD_STEPS,
                                                 np.random.default_rng(seed + episode)), seed + episode, weight)
                for episode in range(episodes)]
    finally:
        env.close()
    summary = summarize(rows)
    power = np.array([row["actuation_work"] / row["episode_seconds"] for row in rows])
    return (f"{summary['episode_return']['mean']:.1f} ± {summary['episode_return']['std']:.1f} "
            f"| {summary['forward_speed']['mean']:.3f} ± {summary['forward_speed']['std']:.3f} "
            f"| {power.mean():.1f} ± {power.std():.1f} | {summary['cost_of_transport']['mean']:.2f} "
            f"| {summary['wave_order']['mean']:.2f}")


def energy_study(run_dirs: list[Path], episodes: int, seed: int) -> str:
    """The thesis gait's neighbourhood under the energy reward (``ENERGY_ENV``): the thesis
    controller over ``ENERGY_OMEGAS``, over initial lags ``ENERGY_LAGS`` and with held
    exploration noise of ``EXPLORATION_STDS``; then the exploring against the deterministic
    returns of ``run_dirs`` (:func:`exploring_returns`). ``agents/results/energy_landscape.md``."""
    lines = [f"## The thesis gait under the energy reward ({ENERGY_ENV}, {ENERGY_ENV_KWARGS})", "",
             "reward = speed - 0.01 x actuation power per control step (400 steps of 0.05 s); "
             f"{episodes} episodes of 20 s from seed {seed}, mean ± std over episodes. Actuation power: positive "
             f"work / 20 s. The robot's weight (cost of transport = work / (weight x distance)): {energy_weight():.1f} N.",
             "",
             provenance(f"--energy {' '.join(str(d) for d in run_dirs)} --episodes {episodes} --seed {seed}"), "",
             "### The thesis controller's rate omega (all legs, the thesis start: lags of 90 deg)", "",
             "| omega [rad/s] " + ENERGY_HEADER[0], "|---" + ENERGY_HEADER[1]]
    for omega in ENERGY_OMEGAS:
        lines.append(f"| {omega:g} | {energy_cells({}, episodes, seed, omega=omega)} |")
        print(lines[-1], flush=True)
    lines += ["", "### Its initial lag (omega = 0.5 rad/s; `robot.initial_state: metachronal`, `robot.phase_lag`)", "",
              "In rate mode the legs keep the lags they start with.", "",
              "| lag [deg] " + ENERGY_HEADER[0], "|---" + ENERGY_HEADER[1]]
    for lag in ENERGY_LAGS:
        overrides = {"robot.initial_state": "metachronal", "robot.phase_lag": lag}
        lines.append(f"| {lag:g} | {energy_cells(overrides, episodes, seed)} |")
        print(lines[-1], flush=True)
    lines += ["", "### Exploration noise (omega = 0.5 rad/s, the thesis start)", "",
              f"Gaussian noise of the given std on each leg's action (-0.5), redrawn every {EXPLORATION_HOLD_STEPS} "
              "control steps (2 s) as gSDE redraws its noise weights (`sde_sample_freq`), seeded by the episode's "
              "seed.", "", "| noise std " + ENERGY_HEADER[0], "|---" + ENERGY_HEADER[1]]
    for std in EXPLORATION_STDS:
        lines.append(f"| {std:g} | {energy_cells({}, episodes, seed, noise_std=std)} |")
        print(lines[-1], flush=True)
    lines += ["", "The initial exploration of the energy studies (`initial_action_std`: the median action std of the "
              "freshly built PPO policy, seed 0, over the first 200 states of a thesis-gait episode):", "",
              "| study | log_std_init | action std |", "|---|---|---|"]
    for study in ENERGY_STUDIES:
        log_std = load_hyperparams(CONFIG, study).model_kwargs["policy_kwargs"]["log_std_init"]
        lines.append(f"| `{study}` | {log_std:g} | {initial_action_std(study):.3f} |")
        print(lines[-1], flush=True)
    for run_dir in run_dirs:
        lines += ["", f"### `{run_dir}`", "",
                  "The return of its exploring training episodes (SB3's `rollout/ep_rew_mean`, the mean over the last "
                  "100, at the progress row nearest each evaluation) and of its deterministic evaluation episodes.", "",
                  "| timestep | exploring return | evaluation return |", "|---|---|---|"]
        lines += [f"| {step} | {exploring:.1f} | {evaluation:.1f} |" for step, exploring, evaluation in
                  exploring_returns(run_dir)]
    return write_table("energy_landscape.md", lines)


def study_of(run_dir: Path) -> str:
    """The study of an ``agents.train`` run directory ``<study>_seed<S>``."""
    return re.sub(r"_seed\d+$", "", run_dir.name)


def run_dir_of(model: Path) -> Path:
    """The ``agents.train`` run directory of a model file: its own directory for
    ``model.zip``, the one above for ``checkpoints/ppo_N_steps.zip`` and ``best/best_model.zip``."""
    return model.parent.parent if model.parent.name in ("checkpoints", "best") else model.parent


# speeds to 0.1 mm/s: the shear gaits walk ~0.015 m/s
# the distance too: an episode that ends early (e.g. the body crushed) walks fast but not far
SEED_COLUMNS = (("forward_speed", "speed [m/s]", ".4f"), ("distance", "distance [m]", ".2f")) + PLACEMENT_COLUMNS[1:]
SEED_INTERVAL = 0.95


def mean_interval(values: list[float], level: float = SEED_INTERVAL) -> tuple[float, float]:
    """The Student-t interval at ``level`` of the mean of ``values`` (seeds: n - 1 degrees of
    freedom, the sample standard deviation); ValueError for fewer than two values."""
    from scipy import stats

    if len(values) < 2:
        raise ValueError(f"an interval over seeds needs at least 2 seeds, got {len(values)}")
    mean = float(np.mean(values))
    half_width = stats.t.ppf(0.5 + level / 2, len(values) - 1) * np.std(values, ddof=1) / np.sqrt(len(values))
    return mean - half_width, mean + half_width


def _seed_cells(summary: dict[str, Any]) -> str:
    """``SEED_COLUMNS`` (mean ± std over episodes) and the fraction ended early."""
    cells = [f"{summary[key]['mean']:{spec}} ± {summary[key]['std']:{spec}}" for key, _, spec in SEED_COLUMNS]
    return " | ".join(cells + [f"{summary['fraction_ended_early']:.2f}"])


def seeds_study(models: list[Path], episodes: int, seed: int) -> str:
    """Models of one study (files of ``<study>_seed<S>/`` run directories, see
    :func:`run_dir_of`, all on one env) on the same held-out episodes: a row per seed, their
    mean ± std over seeds, the Student-t interval of the mean speed over seeds
    (``SEED_INTERVAL``), and the study's named policies on its env:
    ``agents/results/<study>_seeds.md``, or ``<study>_best_seeds.md`` when every model is a
    run's ``best/best_model.zip`` (the model of its best training-time evaluation), so that
    the two selections keep their own tables. ValueError for models of several studies or
    envs, or fewer than two."""
    studies = {study_of(run_dir_of(model)) for model in models}
    if len(studies) != 1 or not studies <= set(STUDIES):
        raise ValueError(f"expected models in <study>_seed<S> directories of one study of {CONFIG}, "
                         f"got {sorted(studies)}")
    if len(models) < 2:
        raise ValueError(f"expected the models of at least 2 seeds, got {len(models)}")
    study = studies.pop()
    envs = {json.dumps(resolve_env(str(model), None, None), sort_keys=True) for model in models}
    if len(envs) > 1:
        raise ValueError(f"the models of {study} were trained on different envs: {sorted(envs)}")
    env_id, env_kwargs = json.loads(envs.pop())
    best = all(model.parent.name == "best" for model in models)
    header = "| policy | " + " | ".join(label for _, label, _ in SEED_COLUMNS) + " | ended early |"
    which = ("the best model of each seed's training-time evaluations (EvalCallback, on other seeds than these)"
             if best else "the seeds")
    lines = [f"# {study}: {which} on held-out episodes", "", f"{STUDIES[study].question}.", "",
             f"`{env_id}` with {env_kwargs or 'default kwargs'}, {episodes} episodes of 20 s from seed {seed} "
             "(mean ± std over episodes).", "",
             provenance(f"--seeds {' '.join(str(model) for model in models)} --episodes {episodes} --seed {seed}"),
             "", header, "|" + "---|" * (len(SEED_COLUMNS) + 2)]
    speeds, distances = [], []
    for model in models:
        summary = evaluate_policy_metrics(None, None, str(model), episodes, seed)[1]
        speeds.append(summary["forward_speed"]["mean"])
        distances.append(summary["distance"]["mean"])
        lines.append(f"| {model} | {_seed_cells(summary)} |")
    low, high = mean_interval(speeds)
    lines.append(f"| **PPO, mean ± std over {len(models)} seeds** | {np.mean(speeds):.4f} ± {np.std(speeds):.4f} | "
                 f"{np.mean(distances):.2f} ± {np.std(distances):.2f} |" + " |" * (len(SEED_COLUMNS) - 1))
    for label, summary in named_policy_summaries(STUDIES[study], env_id, env_kwargs, episodes, seed):
        lines.append(f"| {label} | {_seed_cells(summary)} |")
    lines += ["", f"{SEED_INTERVAL:.0%} interval of the mean speed over the {len(models)} seeds (Student t, "
              f"{len(models) - 1} degrees of freedom, sample std): [{low:.4f}, {high:.4f}] m/s; "
              + ("it excludes 0." if low > 0 or high < 0 else "it contains 0.")]
    return write_table(f"{study}{'_best' if best else ''}_seeds.md", lines)


def curve_study(run_dirs: list[Path], episodes: int, seed: int) -> str:
    """The learning curves of ``agents.train`` run directories ``<study>_seed<S>`` of one
    study, finished or not, with the thesis controller's return on the study's env where it
    has one: ``agents/results/<run>_learning.png`` for one run, ``<study>_runs_learning.png``
    (with the mean over the runs) for several. ValueError for a directory that is no such
    run, or runs of different studies."""
    studies = {study_of(run_dir) for run_dir in run_dirs}
    for run_dir in run_dirs:
        if study_of(run_dir) not in STUDIES:
            raise ValueError(f"{run_dir.name} is not <study>_seed<S> for a study of {CONFIG}")
    if len(studies) > 1:
        raise ValueError(f"expected runs of one study, got {sorted(studies)}")
    study = studies.pop()
    curves = load_curves(run_dirs)
    if len(curves) < len(run_dirs):
        found = {curve.name for curve in curves}
        raise ValueError(f"no evaluations in {', '.join(str(d) for d in run_dirs if d.name not in found)}")
    definition = STUDIES[study]
    references = curve_references(definition, lambda named: evaluate_policy_metrics(
        definition.env_id, definition.env_kwargs, named.policy, episodes, seed, policy_kwargs=named.policy_kwargs)[1])
    RESULTS.mkdir(parents=True, exist_ok=True)
    name = run_dirs[0].name if len(run_dirs) == 1 else f"{study}_runs"
    figure = learning_curves(study, curves, RESULTS / f"{name}_learning.png", references)
    return f"{figure}\n{mean_curve_text(curves)}"


class UpdateStatistics(NamedTuple):
    """SB3 PPO's ``train/*`` statistics of one run at each update, over the run that went
    straight through (a resumed segment replaces the rows past its start)."""

    name: str
    timesteps: np.ndarray
    approx_kl: np.ndarray  # mean approximate KL divergence of the update's minibatches
    clip_fraction: np.ndarray  # fraction of samples whose probability ratio was clipped
    std: np.ndarray  # mean action std (gSDE: of its noise weights)


UPDATE_KEYS = {"approx_kl": "train/approx_kl", "clip_fraction": "train/clip_fraction", "std": "train/std"}


def update_statistics(directory: Path) -> UpdateStatistics:
    """The :class:`UpdateStatistics` of a run directory; ValueError without progress logs."""
    rows = [row for row in straight_through_rows(directory) if all(row.get(key) for key in UPDATE_KEYS.values())]
    if not rows:
        raise ValueError(f"no PPO update statistics (SB3 progress logs) in {directory}")
    columns = {name: np.array([float(row[key]) for row in rows]) for name, key in UPDATE_KEYS.items()}
    return UpdateStatistics(directory.name, np.array([float(row["time/total_timesteps"]) for row in rows]), **columns)


def windowed_medians(timesteps: np.ndarray, values: np.ndarray, window: float) -> list[tuple[float, float]]:
    """(window end, median of ``values`` in it) over consecutive windows of ``window`` timesteps."""
    index = np.ceil(timesteps / window)  # window k holds (k - 1) window < t <= k window
    return [(k * window, float(np.median(values[index == k]))) for k in np.unique(index)]


def updates_study(run_dirs: list[Path], window: float = 2e5) -> str:
    """How large PPO's updates were along each run: approximate KL divergence, clip
    fraction and action std against timesteps, with the evaluation return, for runs of any
    studies. ``agents/results/<studies>_updates.png`` and ``.md`` (medians per ``window``
    timesteps). ValueError for a directory without progress logs."""
    from cilia_gym.plotting import subplots

    statistics = [update_statistics(run_dir) for run_dir in run_dirs]
    curves = {curve.name: curve for curve in load_curves(run_dirs)}
    studies = list(dict.fromkeys(study_of(run_dir) for run_dir in run_dirs))
    name = "_vs_".join(studies) + "_updates"
    figure, axes = subplots(1, 4, figsize=(16.0, 4.0))
    for run in statistics:
        line, = axes[0].semilogy(run.timesteps, run.approx_kl, lw=0.8, label=run.name)
        axes[1].plot(run.timesteps, run.clip_fraction, lw=0.8, color=line.get_color())
        axes[2].semilogy(run.timesteps, run.std, lw=1, color=line.get_color())
        if run.name in curves:
            axes[3].plot(curves[run.name].timesteps, curves[run.name].returns, lw=1, color=line.get_color())
    labels = ("approximate KL per update", "clip fraction", "train/std", "evaluation return")
    for axis, label in zip(axes, labels):
        axis.set_xlabel("training timesteps")
        axis.set_title(label, fontsize=9)
        axis.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    figure.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    figure.savefig(RESULTS / f"{name}.png", dpi=100)
    lines = [f"# PPO update sizes: {', '.join(studies)}", "",
             provenance("--updates " + " ".join(str(run_dir) for run_dir in run_dirs)), "",
             f"Medians over the updates in each window of {window:,.0f} timesteps (SB3 progress logs); "
             f"figure `{name}.png`.", "",
             "| run | window end | approx KL | clip fraction | std |", "|---|---|---|---|---|"]
    for run in statistics:
        columns = [windowed_medians(run.timesteps, values, window)
                   for values in (run.approx_kl, run.clip_fraction, run.std)]
        for (end, kl), (_, clipped), (_, std) in zip(*columns):
            lines.append(f"| {run.name} | {end:,.0f} | {kl:.3f} | {clipped:.2f} | {std:.3f} |")
    text = "\n".join(lines) + "\n"
    (RESULTS / f"{name}.md").write_text(text)
    return text


def _print_or_refuse(parser: argparse.ArgumentParser, option: str, study) -> None:
    """Print what ``study()`` returns; its ValueError or FileNotFoundError (a model or run
    file that is not there) becomes a usage error naming ``--option``."""
    try:
        print(study())
    except (ValueError, FileNotFoundError) as error:
        parser.error(f"--{option}: {error}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m agents.study", description=__doc__.split("\n")[0])
    parser.add_argument("--study", action="append", choices=sorted(STUDIES), help="default: all")
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--collect", nargs="+", type=Path, metavar="RUN_DIR",
                        help="copy these agents.train output directories into agents/models/ and stop")
    parser.add_argument("--springs", action="store_true", help="run the spring-stiffness study and stop")
    parser.add_argument("--placements", nargs="*", type=Path, metavar="MODEL",
                        help="run the leg-placement study (the thesis controller, and these models on their legs) "
                             "and stop")
    parser.add_argument("--torsion", action="store_true", help="run the basal torsion spring study and stop")
    parser.add_argument("--pareto", nargs="*", type=Path, metavar="MODEL",
                        help="the thesis controller's speed / CoT front against these models, and stop")
    parser.add_argument("--curve", nargs="+", type=Path, metavar="RUN_DIR",
                        help="draw the learning curves of agents.train runs of one study (finished or not) and stop")
    parser.add_argument("--updates", nargs="+", type=Path, metavar="RUN_DIR",
                        help="PPO's update sizes (approximate KL, clip fraction, std) along runs, and stop")
    parser.add_argument("--energy", nargs="*", type=Path, metavar="RUN_DIR",
                        help="the thesis gait under the energy reward (its rate, lag and exploration noise; these "
                             "runs' exploring against deterministic returns), and stop")
    parser.add_argument("--seeds", nargs="+", type=Path, metavar="MODEL",
                        help="models of one study's seeds on held-out episodes, with the interval of their mean "
                             "speed over seeds, and stop")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes: expected >= 1, got {args.episodes}")
    if args.springs:
        print(spring_study(args.episodes, args.seed))
        return
    if args.placements is not None:
        return _print_or_refuse(parser, "placements", lambda: placement_study(args.episodes, args.seed, args.placements))
    if args.torsion:
        print(torsion_study(args.episodes, args.seed))
        return
    if args.pareto is not None:
        return _print_or_refuse(parser, "pareto", lambda: pareto_study(args.pareto, args.episodes, args.seed))
    if args.curve:
        return _print_or_refuse(parser, "curve", lambda: curve_study(args.curve, args.episodes, args.seed))
    if args.updates:
        return _print_or_refuse(parser, "updates", lambda: updates_study(args.updates))
    if args.energy is not None:
        return _print_or_refuse(parser, "energy", lambda: energy_study(args.energy, args.episodes, args.seed))
    if args.seeds:
        return _print_or_refuse(parser, "seeds", lambda: seeds_study(args.seeds, args.episodes, args.seed))
    if args.collect:
        for run_dir in args.collect:
            print(f"{run_dir} -> {collect_run(run_dir)}")
        return
    for study in args.study or sorted(STUDIES):
        print(run_study(study, args.episodes, args.seed))


if __name__ == "__main__":
    main()
