"""Hyperparameter search of a study with Optuna (the optional ``tune`` extra), resumable.

    python -m agents.optimize --config configs/agents/ppo.yml --study v2_ppo_full_rate_sde \\
        --trials 12 --timesteps 200000 [--evaluations 4] [--seed 0] [--out DIR]

Each trial samples PPO hyperparameters from :func:`sample_hyperparameters` (rl-zoo3's
``sample_ppo_params``, narrowed to the keys the studies set), writes the study entry with
them into ``DIR/trial<N>/study.yml`` and trains it with :func:`agents.train.train` for
``--timesteps`` env steps, evaluating ``--evaluations`` times (3 deterministic episodes
each, as the studies do). After each evaluation its mean return goes to Optuna, whose
median pruner stops a trial that is below the median of the earlier trials at the same
evaluation, from the second evaluation of the fourth trial on. A trial's objective is the mean
of its last two evaluations' returns: one evaluation of 3 episodes is noisy. Every trial
trains with the same ``--seed``, so trials differ by their hyperparameters, and the TPE
sampler is seeded with it too.

The search lives in ``DIR/journal.log`` (Optuna's journal storage): the same command run
again continues it until ``--trials`` trials have completed or been pruned (with the same
``--config``, ``--timesteps``, ``--evaluations`` and ``--seed``: its trials are compared with
each other). A trial that was
running when its process stopped is marked failed and queued again with its parameters.
``DIR/results.md`` (rewritten after every trial) lists every trial with its state,
objective, evaluation returns, parameters, env steps and wall time, the best first, and
``DIR/best.yml`` holds the best trial's study entry. Default DIR: ``runs/optimize/<study>``.

The budget is short against the studies' 1e6 steps, so a search ranks how fast
hyperparameters learn early, not how a run behaves late in training.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import yaml

from .train import RUNS_DIR, load_hyperparams, train
from .tune import with_values

#: what a trial records beside its parameters (Optuna user attributes)
EVALUATIONS, ENV_STEPS, WALL = "evaluation_returns", "env_steps", "wall_s"


def sample_hyperparameters(trial, entry: dict[str, Any]) -> dict[str, Any]:
    """PPO hyperparameters for one trial (keys of a study entry). The rollout length keeps
    ``n_steps * n_envs`` a multiple of every batch size; ``sde_sample_freq`` is searched
    only for entries that use gSDE."""
    values = {
        "learning_rate": trial.suggest_float("learning_rate", 1e-5, 1e-3, log=True),
        "n_steps": trial.suggest_categorical("n_steps", [64, 128, 256]),
        "batch_size": trial.suggest_categorical("batch_size", [128, 256, 512]),
        "n_epochs": trial.suggest_categorical("n_epochs", [5, 10, 20]),
        "gamma": trial.suggest_categorical("gamma", [0.98, 0.99, 0.995]),
        "gae_lambda": trial.suggest_categorical("gae_lambda", [0.9, 0.95, 0.98]),
        "clip_range": trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3]),
        "ent_coef": trial.suggest_categorical("ent_coef", [0.0, 1e-4, 1e-3, 1e-2]),
        "target_kl": trial.suggest_categorical("target_kl", [None, 0.02, 0.05, 0.1]),
    }
    if entry.get("use_sde"):
        values["sde_sample_freq"] = trial.suggest_categorical("sde_sample_freq", [8, 20, 40, 80])
    return values


def _storage(out_dir: Path):
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    return JournalStorage(JournalFileBackend(str(out_dir / "journal.log")))


def _requeue_interrupted(search) -> list[int]:
    """Mark the trials a stopped process left running as failed and queue their parameters again."""
    from optuna.trial import TrialState

    interrupted = search.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    for trial in interrupted:
        search.tell(trial.number, state=TrialState.FAIL)
        search.enqueue_trial(trial.params)
    return [trial.number for trial in interrupted]


def _finished(search) -> int:
    from optuna.trial import TrialState

    return len(search.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))


def optimize(config: str | Path, study: str, trials: int, timesteps: int, evaluations: int = 4, seed: int = 0,
             out: str | Path | None = None, command: str = "") -> Path:
    """Run (or continue) the search until ``trials`` trials have completed or been pruned;
    the directory with ``journal.log``, ``results.md`` and ``best.yml``."""
    import optuna

    if trials < 1:
        raise ValueError(f"trials: expected >= 1, got {trials}")
    if evaluations < 2:
        raise ValueError(f"evaluations: expected >= 2 (the objective averages the last two), got {evaluations}")
    hp = load_hyperparams(config, study)
    if timesteps < evaluations * hp.n_envs:
        raise ValueError(f"timesteps: {timesteps} is too few for {evaluations} evaluations of {hp.n_envs} envs")
    entry = {**hp.raw, "env": hp.env_id}
    out_dir = Path(out or RUNS_DIR.parent / "optimize" / hp.study).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    eval_freq = timesteps // evaluations
    search = optuna.create_study(
        study_name=hp.study, storage=_storage(out_dir), load_if_exists=True, direction="maximize",
        sampler=optuna.samplers.TPESampler(seed=seed),
        # steps are evaluation numbers 1, 2, ...: no pruning on the first evaluation alone
        pruner=optuna.pruners.MedianPruner(n_startup_trials=3, n_warmup_steps=2))
    settings = {"config": str(Path(hp.source).resolve()), "timesteps": timesteps, "evaluations": evaluations, "seed": seed}
    for key, value in settings.items():
        recorded = search.user_attrs.get(key)
        if recorded is None:
            search.set_user_attr(key, value)
        elif recorded != value:
            raise ValueError(f"{key}: the search in {out_dir} runs with {recorded!r}, got {value!r}; "
                             "its trials are compared with each other, so continue it with the same settings "
                             "or pass another --out")
    requeued = _requeue_interrupted(search)
    if requeued:
        print(f"trials {requeued} were running when their process stopped: marked failed and queued again")

    def objective(trial) -> float:
        values = sample_hyperparameters(trial, entry)
        trial_dir = out_dir / f"trial{trial.number}"
        trial_dir.mkdir(exist_ok=True)
        study_file = trial_dir / "study.yml"
        study_file.write_text(yaml.safe_dump({hp.study: with_values(entry, values)}, sort_keys=False))
        returns: list[float] = []
        pruned_at: list[int] = []

        def after_evaluation(num_timesteps: int, mean_return: float) -> bool:
            returns.append(mean_return)
            trial.set_user_attr(EVALUATIONS, returns)
            trial.report(mean_return, len(returns))
            if trial.should_prune():
                pruned_at.append(num_timesteps)
            return not pruned_at

        started = time.perf_counter()
        result = train(load_hyperparams(study_file, hp.study), seed=seed, timesteps=timesteps, out=trial_dir,
                       eval_freq=eval_freq, checkpoint_freq=timesteps, after_evaluation=after_evaluation)
        trial.set_user_attr(ENV_STEPS, result.num_timesteps)
        trial.set_user_attr(WALL, round(time.perf_counter() - started, 1))
        if pruned_at:
            raise optuna.TrialPruned(f"return {returns[-1]:.1f} at {pruned_at[0]} steps")
        return sum(returns[-2:]) / 2

    def report(search, _trial) -> None:
        write_results(search, out_dir, command)

    remaining = trials - _finished(search)
    if remaining > 0:
        search.optimize(objective, n_trials=remaining, callbacks=[report])
    write_results(search, out_dir, command)
    return out_dir


def _cell(value: Any) -> str:
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def write_results(search, out_dir: Path, command: str = "") -> None:
    """``results.md`` (every trial, the best first) and ``best.yml`` of a search."""
    from optuna.trial import TrialState

    from .study import provenance

    trials = sorted(search.get_trials(deepcopy=False),
                    key=lambda t: (t.state != TrialState.COMPLETE, -(t.value or 0.0), t.number))
    keys = sorted({key for trial in trials for key in trial.params})
    steps = sum(trial.user_attrs.get(ENV_STEPS, 0) for trial in trials)
    wall = sum(trial.user_attrs.get(WALL, 0.0) for trial in trials)
    lines = [f"# Optuna search: {search.study_name}", "", provenance(command, "agents.optimize"),
             "", f"{len(trials)} trials, {steps:,} env steps, {wall / 3600:.2f} h of training.", "",
             "| trial | state | objective | evaluation returns | " + " | ".join(keys) + " | env steps | wall [s] |",
             "|---" * (len(keys) + 6) + "|"]
    for trial in trials:
        returns = ", ".join(f"{value:.1f}" for value in trial.user_attrs.get(EVALUATIONS, []))
        objective = "-" if trial.value is None else f"{trial.value:.1f}"
        cells = [str(trial.number), trial.state.name.lower(), objective, returns,
                 *(_cell(trial.params.get(key, "-")) for key in keys),
                 f"{trial.user_attrs.get(ENV_STEPS, 0):,}", str(trial.user_attrs.get(WALL, "-"))]
        lines.append("| " + " | ".join(cells) + " |")
    (out_dir / "results.md").write_text("\n".join(lines) + "\n")
    complete = [trial for trial in trials if trial.state == TrialState.COMPLETE]
    if complete:
        best = out_dir / f"trial{complete[0].number}" / "study.yml"
        (out_dir / "best.yml").write_text(best.read_text())


def main(argv: list[str] | None = None) -> None:
    import sys

    parser = argparse.ArgumentParser(prog="python -m agents.optimize", description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True)
    parser.add_argument("--study", required=True)
    parser.add_argument("--trials", type=int, required=True, help="completed or pruned trials to reach")
    parser.add_argument("--timesteps", type=int, required=True, help="env steps per trial")
    parser.add_argument("--evaluations", type=int, default=4, help="per trial, evenly spaced")
    parser.add_argument("--seed", type=int, default=0, help="of every trial's training and of the sampler")
    parser.add_argument("--out", help="default runs/optimize/<study>")
    args = parser.parse_args(argv)
    try:
        import optuna  # noqa: F401
    except ImportError:
        parser.error("Optuna is not installed: pip install -e '.[tune]'")
    try:
        out_dir = optimize(args.config, args.study, args.trials, args.timesteps, args.evaluations, args.seed,
                           args.out, command=" ".join(sys.argv[1:] if argv is None else argv))
    except (ValueError, FileNotFoundError) as error:
        parser.error(str(error))
    print(f"results in {out_dir / 'results.md'}")


if __name__ == "__main__":
    main()
