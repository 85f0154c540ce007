"""Seeds and grids on Ray Tune (agents/tune.py). The grid parsing needs no Ray; the sweep
test runs where the optional extra is installed (``make test-ray``)."""

import csv

import pytest
import yaml

from agents import tune
from tests.agents.test_rllib_train import write_study


def test_grid_values_are_yaml_scalars_and_dotted_keys_reach_into_the_entry():
    grid = tune.parse_grid(["learning_rate=1e-4,3.0e-4", "env_kwargs.ctrl_cost_weight=0,0.01", "normalize=true"])
    assert grid == {"learning_rate": ["1e-4", 3e-4], "env_kwargs.ctrl_cost_weight": [0, 0.01], "normalize": [True]}
    entry = {"n_steps": 16, "env_kwargs": {"episode_seconds": 0.5}}
    changed = tune.with_values(entry, {"env_kwargs.ctrl_cost_weight": 0.01, "n_steps": 32})
    assert changed == {"n_steps": 32, "env_kwargs": {"episode_seconds": 0.5, "ctrl_cost_weight": 0.01}}
    assert entry == {"n_steps": 16, "env_kwargs": {"episode_seconds": 0.5}}  # a copy
    with pytest.raises(ValueError, match="not a mapping"):
        tune.with_values(entry, {"n_steps.x": 1})


@pytest.mark.parametrize("item", ["learning_rate", "=1,2", "n_steps="])
def test_a_malformed_grid_item_is_refused(item):
    with pytest.raises(ValueError, match="KEY=V1,V2"):
        tune.parse_grid([item])


@pytest.mark.slow
def test_a_sweep_runs_one_trial_per_seed_and_grid_point_and_collects_them(tmp_path):
    ray = pytest.importorskip("ray", reason="Ray is an optional extra: pip install -e '.[ray]'")
    try:
        result = tune.tune_study(write_study(tmp_path), "tiny", seeds=2, grid={"n_epochs": [1, 2]}, timesteps=64,
                                 out=tmp_path / "sweep")
        assert [(row["n_epochs"], row["seed"]) for row in result.rows] == [(1, 0), (1, 1), (2, 0), (2, 1)]
        for row in result.rows:
            assert row["env_steps"] >= 64 and row["last_eval_return"] == row["last_eval_return"]  # not NaN
            trial = yaml.safe_load((tmp_path / "sweep" / f"n_epochs={row['n_epochs']}" / f"seed{row['seed']}" /
                                    "study.yml").read_text())
            assert trial["tiny"]["n_epochs"] == row["n_epochs"]
        table = list(csv.DictReader((result.out_dir / "results.csv").open()))
        assert len(table) == 4 and (result.out_dir / "results.md").is_file()
        with pytest.raises(ValueError, match="unknown PPO hyperparameters"):
            tune.tune_study(write_study(tmp_path), "tiny", seeds=1, grid={"n_epoch": [1]}, out=tmp_path / "bad")
        # a trial that fails at run time (the env refuses max_rate -1) keeps its row, with the error
        with pytest.raises(RuntimeError, match="1 of 1 Tune trials failed"):
            tune.tune_study(write_study(tmp_path), "tiny", seeds=1, grid={"env_kwargs.max_rate": [-1.0]},
                            timesteps=64, out=tmp_path / "failing")
        table = (tmp_path / "failing" / "results.md").read_text()
        assert "| error: " in table and "max_rate: expected" in table
    finally:
        ray.shutdown()


def test_the_example_cluster_config_is_valid_ray_cluster_yaml():
    pytest.importorskip("ray", reason="Ray is an optional extra: pip install -e '.[ray]'")
    from pathlib import Path

    from ray.autoscaler._private.util import prepare_config, validate_config

    path = Path(__file__).resolve().parents[1] / "configs" / "ray" / "aws_cluster.yaml"
    config = yaml.safe_load(path.read_text())
    validate_config(prepare_config(config))  # raises on a schema error
    assert config["docker"]["image"].startswith("rayproject/ray:2.60.0-py311")  # the extra's Ray, our Python
