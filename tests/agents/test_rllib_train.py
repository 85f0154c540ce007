"""RLlib's PPO on a study of the agents' config (agents/rllib_train.py). The mapping checks
need no Ray; the training test runs where the optional extra is installed (``make test-ray``)."""

import csv
import json
from pathlib import Path

import pytest
import yaml

from agents import evaluate, rllib_train, study, train

AGENT_CONFIG = study.CONFIG
TINY = {"env": "CiliaBotRate-v2", "policy": "MlpPolicy", "normalize": True, "n_timesteps": 128, "n_envs": 4,
        "n_steps": 16, "batch_size": 32, "n_epochs": 2, "learning_rate": 3e-4,
        "policy_kwargs": "dict(log_std_init=-1, net_arch=dict(pi=[32, 32], vf=[32, 32]))",
        "env_kwargs": {"episode_seconds": 0.5}}


def write_study(tmp_path, **changes) -> Path:
    path = tmp_path / "study.yml"
    path.write_text(yaml.safe_dump({"tiny": {**TINY, **changes}}))
    return path


def test_every_vector_env_study_maps_onto_rllib_except_gsde_which_is_refused_by_name():
    """RLlib's PPO has no gSDE: a study that uses it trains with SB3 only, and the RLlib
    path says so instead of training something else."""
    names = [name for name in study.STUDIES if name.startswith(("v1_", "v2_"))]
    assert names
    for name in names:
        hp = train.load_hyperparams(AGENT_CONFIG, name)
        if hp.residual is not None:
            with pytest.raises(ValueError, match=r"residual: .*\(no RLlib mapping\)"):
                rllib_train._refuse_unmapped(hp)
        elif hp.model_kwargs.get("use_sde"):
            with pytest.raises(ValueError, match="sde_sample_freq, (target_kl, )?use_sde have no RLlib mapping"):
                rllib_train._refuse_unmapped(hp)
        else:
            rllib_train._refuse_unmapped(hp)  # raises if not


@pytest.mark.parametrize("changes, message", [({"vf_coef": 0.25}, "vf_coef"),
                                              ({"learning_rate": "lin_3e-4"}, "schedules"),
                                              ({"residual": {"policy": "thesis"}}, "residual")])
def test_a_study_with_an_unmapped_hyperparameter_is_refused(tmp_path, changes, message):
    hp = train.load_hyperparams(write_study(tmp_path, **changes), "tiny")
    with pytest.raises(ValueError, match=message):
        rllib_train._refuse_unmapped(hp)


def test_a_directory_that_is_no_rllib_checkpoint_is_refused(tmp_path):
    (tmp_path / "checkpoints" / "steps_64").mkdir(parents=True)
    assert not rllib_train.is_rllib_checkpoint(tmp_path / "checkpoints" / "steps_64")
    with pytest.raises(SystemExit):
        evaluate.main(["--policy", str(tmp_path / "checkpoints" / "steps_64"), "--episodes", "1", "--seed", "0"])


@pytest.mark.slow
def test_rllib_training_writes_its_records_checkpoints_and_resumes(tmp_path):
    ray = pytest.importorskip("ray", reason="Ray is an optional extra: pip install -e '.[ray]'")
    config, out = write_study(tmp_path), tmp_path / "run"
    try:
        rllib_train.main(["--config", str(config), "--num-env-runners", "2", "--out", str(out),
                          "--checkpoint-freq", "64"])
        rows = list(csv.DictReader((out / "progress.csv").open()))
        assert [float(r["env_steps"]) for r in rows] == [64, 128]  # 2 runners x 2 robots x 16 steps
        assert all(float(r["episodes"]) > 0 and r["distance_travelled_mean"] for r in rows)
        for key in rllib_train.GAIT_METRICS:  # agents.evaluate's metrics, logged at every episode end
            assert all(r[f"{key}_mean"] != "" for r in rows), key
        assert all(float(r["ended_early_mean"]) == 0.0 for r in rows)  # 0.5 s episodes end on time
        assert all(0.0 <= float(r["wave_order_mean"]) <= 1.0 for r in rows)
        assert sorted(p.name for p in (out / "checkpoints").iterdir()) == ["steps_128", "steps_64"]
        summary = json.loads((out / "train_summary.json").read_text())
        assert summary["engine"] == "rllib" and summary["env_id"] == "CiliaBotRate-v2"
        assert summary["versions"]["ray"] == ray.__version__ and summary["git_commit"]
        assert json.loads((out / "env.json").read_text()) == {"env_id": "CiliaBotRate-v2",
                                                              "env_kwargs": {"episode_seconds": 0.5}}
        rllib_train.main(["--config", str(config), "--num-env-runners", "2", "--out", str(out), "--checkpoint-freq",
                          "64", "--resume", str(out / "checkpoints" / "steps_128"), "--timesteps", "192"])
        rows = list(csv.DictReader((out / "progress.csv").open()))
        assert [float(r["env_steps"]) for r in rows] == [64, 128, 192]  # continued, not restarted
        assert (out / "checkpoints" / "steps_192").is_dir()
        evaluate.main(["--policy", str(out / "checkpoints" / "steps_192"), "--episodes", "2", "--seed", "100",
                       "--out", str(tmp_path / "eval")])
        summary = json.loads((tmp_path / "eval" / "summary.json").read_text())
        assert summary["env_id"] == "CiliaBotRate-v2" and summary["env_kwargs"] == {"episode_seconds": 0.5}
        assert summary["episodes"] == 2 and summary["forward_speed"]["mean"] is not None
    finally:
        ray.shutdown()
