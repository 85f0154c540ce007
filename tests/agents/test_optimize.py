"""agents/optimize.py: an Optuna search that trains its trials, prunes, and continues where it stopped."""

import pytest
import yaml

from agents import optimize, train

optuna = pytest.importorskip("optuna")

TINY_STUDY = {
    "tiny": {
        "env": "CiliaBotRate-v0", "n_envs": 1, "n_timesteps": 128, "policy": "MlpPolicy", "normalize": True,
        "n_steps": 64, "batch_size": 32, "n_epochs": 2,
        "policy_kwargs": "dict(log_std_init=-1, net_arch=dict(pi=[16], vf=[16]))",
        "env_kwargs": {"episode_seconds": 1.0},
    }
}


@pytest.fixture
def tiny_config(tmp_path):
    config = tmp_path / "tiny.yml"
    config.write_text(yaml.safe_dump(TINY_STUDY))
    return config


def load_search(out_dir):
    return optuna.load_study(study_name="tiny", storage=optimize._storage(out_dir))


@pytest.mark.slow
def test_a_search_trains_its_trials_and_continues_where_it_stopped(tmp_path, tiny_config):
    out = tmp_path / "search"
    optimize.optimize(tiny_config, "tiny", trials=2, timesteps=128, evaluations=2, out=out)
    search = load_search(out)
    assert [trial.state.name for trial in search.trials] == ["COMPLETE", "COMPLETE"]
    for trial in search.trials:  # each trial trained the entry with its own parameters
        entry = train.load_hyperparams(out / f"trial{trial.number}" / "study.yml", "tiny")
        assert entry.model_kwargs["learning_rate"] == trial.params["learning_rate"]
        assert entry.model_kwargs["target_kl"] == trial.params["target_kl"]
        returns = trial.user_attrs[optimize.EVALUATIONS]
        assert len(returns) == 2 and trial.value == pytest.approx(sum(returns) / 2)
        assert "sde_sample_freq" not in trial.params  # the entry does not use gSDE
    best = train.load_hyperparams(out / "best.yml", "tiny")
    assert best.model_kwargs["learning_rate"] == search.best_trial.params["learning_rate"]
    assert (out / "results.md").read_text().count("| complete |") == 2

    # a trial left running by a stopped process is failed and run again with its parameters
    interrupted = search.ask()
    optimize.sample_hyperparameters(interrupted, TINY_STUDY["tiny"])
    optimize.optimize(tiny_config, "tiny", trials=3, timesteps=128, evaluations=2, out=out)
    states = [trial.state.name for trial in load_search(out).trials]
    assert states == ["COMPLETE", "COMPLETE", "FAIL", "COMPLETE"]
    assert load_search(out).trials[3].params == interrupted.params

    with pytest.raises(ValueError, match="timesteps: the search .* runs with 128, got 256"):
        optimize.optimize(tiny_config, "tiny", trials=4, timesteps=256, evaluations=2, out=out)


def test_a_trial_below_the_median_stops_at_its_second_evaluation(tmp_path, tiny_config):
    out = tmp_path / "search"
    out.mkdir()
    search = optuna.create_study(study_name="tiny", storage=optimize._storage(out), direction="maximize")
    for number in range(3):  # three earlier trials with returns no tiny run reaches
        trial = search.ask()
        for evaluation in (1, 2, 3):
            trial.report(1e6, evaluation)
        search.tell(trial, 1e6)
        (out / f"trial{number}").mkdir()
        (out / f"trial{number}" / "study.yml").write_text(yaml.safe_dump(TINY_STUDY))
    optimize.optimize(tiny_config, "tiny", trials=4, timesteps=192, evaluations=3, out=out)
    pruned = load_search(out).trials[3]
    assert pruned.state.name == "PRUNED" and len(pruned.user_attrs[optimize.EVALUATIONS]) == 2
    assert pruned.user_attrs[optimize.ENV_STEPS] < 192  # training stopped there
    assert "| pruned |" in (out / "results.md").read_text()


@pytest.mark.parametrize("kwargs, message", [({"trials": 0}, "trials: expected >= 1"),
                                             ({"evaluations": 1}, "evaluations: expected >= 2"),
                                             ({"timesteps": 1}, "timesteps: 1 is too few")])
def test_bad_search_settings_are_named(tmp_path, tiny_config, kwargs, message):
    settings = {"trials": 2, "timesteps": 128, "evaluations": 2, **kwargs}
    with pytest.raises(ValueError, match=message):
        optimize.optimize(tiny_config, "tiny", out=tmp_path / "search", **settings)
