"""The PPO studies: committed models against the thesis, zero and random policies.

    python -m agents.study [--study NAME ...] [--episodes 3] [--seed 100]

For each study, evaluates every committed model under ``agents/models/<study>_seed*/``
and the named policies on the study's env (episodes seeded ``seed``, ``seed + 1``, ...),
writes ``agents/results/<study>.md`` (one row per policy: mean ± std over episodes, and
per model its training time) and ``agents/results/<study>_learning.png`` (EvalCallback
returns of each seed against timesteps, their mean and spread). A GIF of the best model's
first evaluation episode goes to ``agents/results/<study>.gif``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from .evaluate import evaluate_policy_metrics

ROOT = Path(__file__).resolve().parent
MODELS, RESULTS = ROOT / "models", ROOT / "results"
#: study name -> (env id, env kwargs, question)
STUDIES = {
    "ppo_full_rate": ("CiliaBotRate-v0", {}, "all 9 legs actuated (target basal rates, P-law servo)"),
    "ppo_reduced3_rate": ("CiliaBotRate-v0", {"actuated_legs": 3},
                          "only legs 1, 5, 9 actuated, the other six passive on the basal springs"),
}
NAMED = ("thesis", "zero", "random")
COLUMNS = (("forward_speed", "speed [m/s]", ".3f"), ("distance", "distance [m]", ".2f"),
           ("actuation_work", "work [J]", ".0f"), ("cost_of_transport", "CoT", ".2f"),
           ("mean_lag_deg", "mean lag [deg]", ".1f"), ("lag_spread_deg", "lag spread [deg]", ".1f"),
           ("metachronal_order", "order", ".3f"))


def model_dirs(study: str) -> list[Path]:
    return sorted(path for path in MODELS.glob(f"{study}_seed*") if (path / "model.zip").is_file())


def learning_curves(study: str, directories: list[Path], out: Path) -> Path | None:
    """PNG ``out`` of the EvalCallback mean return against timesteps, per seed, with the
    mean and min-max band over seeds; None when no directory holds ``evaluations.npz``."""
    from cilia_gym.plotting import subplots

    curves = []
    for directory in directories:
        path = directory / "evaluations.npz"
        if path.is_file():
            data = np.load(path)
            curves.append((directory.name, data["timesteps"], data["results"].mean(axis=1)))
    if not curves:
        return None
    figure, axes = subplots(figsize=(7.0, 4.5))
    for name, steps, returns in curves:
        axes.plot(steps, returns, lw=1, alpha=0.6, label=name)
    length = min(len(c[1]) for c in curves)
    if len(curves) > 1:
        stacked = np.array([c[2][:length] for c in curves])
        steps = curves[0][1][:length]
        axes.plot(steps, stacked.mean(axis=0), "k", lw=2, label="mean over seeds")
        axes.fill_between(steps, stacked.min(axis=0), stacked.max(axis=0), color="0.8", label="min-max over seeds")
    axes.set_xlabel("training timesteps")
    axes.set_ylabel("evaluation return (deterministic)")
    axes.set_title(f"{study}: {STUDIES[study][2]}", fontsize=9)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(out, dpi=110)
    return out


def run_study(study: str, episodes: int, seed: int) -> str:
    env_id, env_kwargs, question = STUDIES[study]
    directories = model_dirs(study)
    RESULTS.mkdir(parents=True, exist_ok=True)
    header = "| policy | " + " | ".join(label for _, label, _ in COLUMNS) + " | ended early | training |"
    lines = [f"## {study}: {question}", "", f"`{env_id}` with {env_kwargs or 'default kwargs'}, {episodes} "
             f"episodes of 20 s from seed {seed} (mean ± std over episodes).", "", header,
             "|" + "---|" * (len(COLUMNS) + 3)]
    best = (-np.inf, None)
    for policy in [str(d / "model.zip") for d in directories] + list(NAMED):
        _, summary = evaluate_policy_metrics(env_id, env_kwargs, policy, episodes, seed)
        cells = [f"{summary[key]['mean']:{spec}} ± {summary[key]['std']:{spec}}" for key, _, spec in COLUMNS]
        training = ""
        if policy not in NAMED:
            directory = Path(policy).parent
            train = json.loads((directory / "train_summary.json").read_text())
            training = f"{train['num_timesteps']} steps, {train['wall_clock_seconds'] / 60:.0f} min"
            name = directory.name
            if summary["forward_speed"]["mean"] > best[0]:
                best = (summary["forward_speed"]["mean"], policy)
        else:
            name = policy
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {summary['fraction_ended_early']:.2f} | {training} |")
        print(lines[-1], flush=True)
    curves = learning_curves(study, directories, RESULTS / f"{study}_learning.png")
    if curves is not None:
        lines += ["", f"![learning curves]({curves.name})"]
    if best[1] is not None:
        evaluate_policy_metrics(env_id, env_kwargs, best[1], 1, seed, video=RESULTS / f"{study}.gif", video_stride=4)
        lines += ["", f"![best learned gait]({study}.gif)"]
    text = "\n".join(lines) + "\n"
    (RESULTS / f"{study}.md").write_text(text)
    return text


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m agents.study", description=__doc__.split("\n")[0])
    parser.add_argument("--study", action="append", choices=sorted(STUDIES), help="default: all")
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=100)
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes: expected >= 1, got {args.episodes}")
    for study in args.study or sorted(STUDIES):
        print(run_study(study, args.episodes, args.seed))


if __name__ == "__main__":
    main()
