"""Seeds and hyperparameter grids of a study on Ray Tune (the optional ``ray`` extra).

    python -m agents.tune --config configs/agents/ppo.yml --study v2_ppo_full_rate --seeds 3 \\
        [--grid learning_rate=1e-4,3e-4] [--grid env_kwargs.ctrl_cost_weight=0,0.01] \\
        [--engine sb3|rllib] [--timesteps T] [--cpus-per-trial 2] [--address auto] [--out DIR]

One Tune trial per (seed, grid point): each writes the study entry with its grid values
into ``DIR/<grid point>/seed<S>/study.yml`` and trains it with :func:`agents.train.train` (SB3, the default)
or :func:`agents.rllib_train.train` (RLlib, sampling in the trial's process), into that
directory. A grid key
is a dotted path into the study entry (``learning_rate``, ``n_steps``,
``env_kwargs.ctrl_cost_weight``); its values are YAML scalars. Tune runs the trials on the
local Ray (``--address`` unset) or on a cluster (``--address auto``), ``--cpus-per-trial``
CPUs each. The trials' results are collected into ``DIR/results.csv`` and
``DIR/results.md``, one row per trial: the seed, the grid values, the env steps trained,
the last evaluation return (SB3: EvalCallback's mean; RLlib: the last iteration's mean
episode return) and the wall time.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import tempfile
import time
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import yaml

from .train import RUNS_DIR

ENGINES = ("sb3", "rllib")


class TuneResult(NamedTuple):
    out_dir: Path
    rows: list[dict[str, Any]]  # one per trial, sorted by grid point and seed


def parse_grid(items: list[str]) -> dict[str, list[Any]]:
    """``["a.b=1,2", "c=x"]`` -> ``{"a.b": [1, 2], "c": ["x"]}`` (values read as YAML scalars)."""
    grid = {}
    for item in items:
        key, sep, values = item.partition("=")
        if not sep or not key or not values:
            raise ValueError(f"--grid: expected KEY=V1,V2,..., got {item!r}")
        grid[key] = [yaml.safe_load(value) for value in values.split(",")]
    return grid


def with_values(entry: dict[str, Any], values: dict[str, Any]) -> dict[str, Any]:
    """A copy of a study entry with dotted keys set (``env_kwargs.ctrl_cost_weight``)."""
    entry = yaml.safe_load(yaml.safe_dump(entry))  # a deep copy of plain data
    for dotted, value in values.items():
        *parents, leaf = dotted.split(".")
        node = entry
        for key in parents:
            node = node.setdefault(key, {})
            if not isinstance(node, dict):
                raise ValueError(f"--grid: {dotted}: {key} is not a mapping in the study entry")
        node[leaf] = value
    return entry


def _last_eval_return(trial_dir: Path, engine: str) -> float:
    if engine == "sb3":
        path = trial_dir / "eval" / "evaluations.npz"
        return float(np.load(path)["results"][-1].mean()) if path.is_file() else float("nan")
    with (trial_dir / "progress.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    return float(rows[-1]["episode_return_mean"] or "nan") if rows else float("nan")


def run_trial(trial: dict[str, Any]) -> dict[str, Any]:
    """Train one (seed, grid point) of a study; the row of the results table."""
    from . import rllib_train, train

    point = "_".join(f"{key}={value}" for key, value in trial["values"].items()) or "study"
    trial_dir = Path(trial["out"]) / point / f"seed{trial['seed']}"
    trial_dir.mkdir(parents=True, exist_ok=True)
    study_file = trial_dir / "study.yml"
    study_file.write_text(yaml.safe_dump({trial["study"]: with_values(trial["entry"], trial["values"])}, sort_keys=False))
    start = time.perf_counter()
    if trial["engine"] == "sb3":
        hp = train.load_hyperparams(study_file, trial["study"])
        frequency = max(1, (trial["timesteps"] or hp.n_timesteps) // 4)
        steps = train.train(hp, seed=trial["seed"], timesteps=trial["timesteps"], out=trial_dir,
                            eval_freq=frequency, checkpoint_freq=frequency).num_timesteps
    else:
        # sampling in the trial's own process: an env runner actor would need a CPU beyond the trial's
        rllib_train.train(study_file, trial["study"], seed=trial["seed"], timesteps=trial["timesteps"],
                          num_env_runners=0, out=trial_dir)
        with (trial_dir / "progress.csv").open() as handle:
            steps = int(float(list(csv.DictReader(handle))[-1]["env_steps"]))
    return {"seed": trial["seed"], **trial["values"], "env_steps": steps,
            "last_eval_return": _last_eval_return(trial_dir, trial["engine"]),
            "wall_s": round(time.perf_counter() - start, 1), "dir": str(trial_dir)}


def _trainable(param: dict[str, Any]) -> None:
    from ray import tune

    tune.report(run_trial(param["trial"]))


def tune_study(config: str | Path, study: str, seeds: int = 3, grid: dict[str, list[Any]] | None = None,
               engine: str = "sb3", timesteps: int | None = None, cpus_per_trial: float = 1.0,
               address: str | None = None, out: str | Path | None = None) -> TuneResult:
    """Run every (seed, grid point) as a Tune trial; the results table, also written to ``out``."""
    import ray
    from ray import tune

    from .train import load_hyperparams

    if engine not in ENGINES:
        raise ValueError(f"engine: expected one of {ENGINES}, got {engine!r}")
    if seeds < 1:
        raise ValueError(f"seeds: expected >= 1, got {seeds}")
    hp = load_hyperparams(config, study)
    grid = grid or {}
    out_dir = Path(out or RUNS_DIR.parent / "tune" / hp.study).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    entry = {**hp.raw, "env": hp.env_id}
    points = [dict(zip(grid, values)) for values in itertools.product(*grid.values())] or [{}]
    for values in points:
        _check_entry(entry, values, hp.study)
    trials = [{"study": hp.study, "entry": entry, "values": values, "seed": seed, "engine": engine,
               "timesteps": timesteps, "out": str(out_dir)} for seed in range(seeds) for values in points]
    ray.init(address=address, ignore_reinit_error=True, include_dashboard=False, log_to_driver=False)
    tuner = tune.Tuner(tune.with_resources(_trainable, {"cpu": cpus_per_trial}),
                       param_space={"trial": tune.grid_search(trials)},
                       run_config=tune.RunConfig(name=hp.study, storage_path=str(out_dir / "ray_results")))
    results = tuner.fit()
    rows, failures = [], []
    columns = ("seed", *grid, "env_steps", "last_eval_return", "wall_s", "dir")
    for result in results:
        if result.error is None:
            rows.append({key: result.metrics[key] for key in columns})
            continue
        trial = result.config["trial"]  # a failed trial keeps its row, with the error, in the table
        rows.append({"seed": trial["seed"], **trial["values"], "env_steps": None, "last_eval_return": None,
                     "wall_s": None, "dir": f"error: {str(result.error).splitlines()[-1]}"})
        failures.append(f"seed {trial['seed']} {trial['values']}: {result.error}")
    rows.sort(key=lambda row: [str(row[key]) for key in (*grid, "seed")])
    _write_results(rows, out_dir)
    if failures:
        raise RuntimeError(f"{len(failures)} of {len(rows)} Tune trials failed (rows in {out_dir / 'results.md'}): "
                           + "; ".join(failures))
    return TuneResult(out_dir, rows)


def _check_entry(entry: dict[str, Any], values: dict[str, Any], study: str) -> None:
    """Refuse a grid point whose entry ``agents.train`` cannot read, before any trial starts."""
    from .train import load_hyperparams

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "study.yml"
        path.write_text(yaml.safe_dump({study: with_values(entry, values)}, sort_keys=False))
        load_hyperparams(path, study)


def _write_results(rows: list[dict[str, Any]], out_dir: Path) -> None:
    columns = list(rows[0])
    with (out_dir / "results.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(str(row[c]) for c in columns) + " |" for row in rows]
    (out_dir / "results.md").write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m agents.tune", description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True)
    parser.add_argument("--study", required=True)
    parser.add_argument("--seeds", type=int, default=3, help="seeds 0 .. S-1")
    parser.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2", help="repeatable")
    parser.add_argument("--engine", choices=ENGINES, default="sb3")
    parser.add_argument("--timesteps", type=int, help="per trial (default: n_timesteps of the study)")
    parser.add_argument("--cpus-per-trial", type=float, default=1.0)
    parser.add_argument("--address", help="a running Ray cluster ('auto'); default: start Ray locally")
    parser.add_argument("--out", help="default runs/tune/<study>")
    args = parser.parse_args(argv)
    try:
        grid = parse_grid(args.grid)
    except ValueError as error:
        parser.error(str(error))
    result = tune_study(args.config, args.study, args.seeds, grid, args.engine, args.timesteps, args.cpus_per_trial,
                        args.address, args.out)
    print(f"{len(result.rows)} trials; results in {result.out_dir / 'results.md'}")


if __name__ == "__main__":
    main()
