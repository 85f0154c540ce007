"""agents/train.py: the study configs, PPO training on the native vector env, and resuming."""

import json
import os
import shutil
import signal

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

from agents import evaluate, study, train

AGENT_CONFIG = study.CONFIG


#: the energy studies that start from another exploration noise than their family's
LOG_STD_INIT = {"_lowstd": -4.0, "_small_updates": -4.0, "_lowstd_gaussian": -3.5, "_gaussian": -2.4}
#: (target_kl, learning_rate, ent_coef) of the studies that take an Optuna search's best trial
TUNED = {"v2_ppo_energy_rate_residual_w052_tuned_gaussian": (0.1, 2.85e-5, 1e-4)}


@pytest.mark.slow
def test_agent_configs_build_the_intended_ppo_models():
    v1 = {
        "v1_ppo_full_rate": ("CiliaBotRate-v1", 9), "v1_ppo_full_moment": ("CiliaBot-v1", 9),
        "v1_ppo_reduced3_rate": ("CiliaBotRate-v1", 3), "v1_ppo_reduced5_rate": ("CiliaBotRate-v1", 5),
        "v1_ppo_reduced3_moment": ("CiliaBotReduced-v1", 3), "v1_ppo_energy_rate": ("CiliaBotRate-v1", 9),
        "v1_ppo_shear": ("CiliaBotShear-v1", 27),
    }
    expected = {
        "ppo_full_moment": ("CiliaBot-v0", 9), "ppo_full_rate": ("CiliaBotRate-v0", 9),
        "ppo_reduced3_rate": ("CiliaBotRate-v0", 3), "ppo_reduced3_moment": ("CiliaBotReduced-v0", 3),
        "ppo_energy_rate": ("CiliaBotRate-v0", 9), "ppo_shear": ("CiliaBotShear-v0", 27),
        "ppo_reduced5_rate": ("CiliaBotRate-v0", 5), "ppo_full_rate_sde": ("CiliaBotRate-v0", 9),
        "ppo_full_rate_dt025": ("CiliaBotRate-v0", 9), "ppo_reduced3_rate_dt025": ("CiliaBotRate-v0", 3),
        **v1,
        # every -v1 study again on -v2
        **{"v2" + name[2:]: (env_id[:-1] + "2", actions) for name, (env_id, actions) in v1.items()},
        # and with gSDE
        **{"v2" + name[2:] + "_sde": (env_id[:-1] + "2", actions) for name, (env_id, actions) in v1.items()},
        "v2_ppo_full_rate_sde_kl": ("CiliaBotRate-v2", 9), "v2_ppo_full_moment_sde_kl": ("CiliaBot-v2", 9),
        "v2_ppo_reduced3_rate_sde_kl": ("CiliaBotRate-v2", 3), "v2_ppo_reduced5_rate_sde_kl": ("CiliaBotRate-v2", 5),
        "v2_ppo_energy_rate_sde_kl": ("CiliaBotRate-v2", 9), "v2_ppo_shear_sde_kl": ("CiliaBotShear-v2", 27),
        "v2_ppo_reduced3_moment_sde_kl": ("CiliaBotReduced-v2", 3), "v2_ppo_reduced5_moment_sde_kl": ("CiliaBot-v2", 5),
        "v2_ppo_reduced3_torsion_rate_sde_kl": ("CiliaBotRate-v2", 3),
        "v2_ppo_reduced3_torsion50_rate_sde_kl": ("CiliaBotRate-v2", 3),
        "v2_ppo_reduced3_torsion50_moment_sde_kl": ("CiliaBotReduced-v2", 3),
        "v2_ppo_reduced3_torsion50_rate_residual": ("CiliaBotRate-v2", 3),
        "v2_ppo_full_rate_residual": ("CiliaBotRate-v2", 9), "v2_ppo_energy_rate_residual": ("CiliaBotRate-v2", 9),
        "v2_ppo_full_moment_residual_bar": ("CiliaBot-v2", 9),
        "v2_ppo_energy_rate_residual_lowstd": ("CiliaBotRate-v2", 9),
        "v2_ppo_reduced5_rate_residual": ("CiliaBotRate-v2", 5),
        "v2_ppo_energy_rate_residual_small_updates": ("CiliaBotRate-v2", 9),
        "v2_ppo_energy_rate_residual_gaussian": ("CiliaBotRate-v2", 9),
        "v2_ppo_energy_rate_residual_w052_gaussian": ("CiliaBotRate-v2", 9),
        "v2_ppo_energy_rate_residual_w052_tuned_gaussian": ("CiliaBotRate-v2", 9),
        "v2_ppo_energy_rate_residual_w052_lowstd_gaussian": ("CiliaBotRate-v2", 9),
        # the placements of agents.study --placements, k = 1, 2, 3 legs
        **{f"v2_ppo_place{k}_{place}_rate_residual": ("CiliaBotRate-v2", k)
           for k, places in ((1, "rear centre front"), (2, "rear centre spread front"), (3, "rear centre spread front"))
           for place in places.split()},
    }
    # (n_steps, batch, gamma): the 0.25 s control period keeps the 0.05 s configs' horizons in seconds
    rollout = {"ppo_full_rate_dt025": (256, 64, 0.95), "ppo_reduced3_rate_dt025": (256, 64, 0.95),
               **{name: (128, 256, 0.99) for name in expected if name.startswith(("v1_", "v2_"))},
               "v2_ppo_energy_rate_residual_small_updates": (512, 1024, 0.99),
               "v2_ppo_energy_rate_residual_gaussian": (512, 1024, 0.99),
               "v2_ppo_energy_rate_residual_w052_gaussian": (512, 1024, 0.99),
               "v2_ppo_energy_rate_residual_w052_lowstd_gaussian": (512, 1024, 0.99),
               **{name: (64, 512, 0.98) for name in TUNED}}
    assert sorted(study.STUDIES) == sorted(expected)
    for name in expected:
        hp = train.load_hyperparams(AGENT_CONFIG, name)
        assert hp.study == name and hp.description
        env = DummyVecEnv([lambda hp=hp: train.make_env(hp.env_id, **hp.env_kwargs)])
        model = PPO(env=env, **hp.model_kwargs)
        assert (hp.env_id, env.action_space.shape[0]) == expected[name], name
        n_steps, batch_size, gamma = rollout.get(name, (512, 128, 0.99))
        n_envs = 16 if name.startswith(("v1_", "v2_")) else 2
        assert (hp.n_envs, model.n_steps, model.batch_size, model.n_epochs) == (n_envs, n_steps, batch_size, 10)
        # gSDE's log_std is one per (latent feature, action); the tuning attempt starts lower
        residual = "_residual" in name
        small_updates = name.endswith(("_small_updates", "_gaussian"))
        assert model.use_sde == (("_sde" in name or residual) and not name.endswith("_gaussian")), name
        target_kl = 0.01 if small_updates else 0.05 if name.endswith("_kl") or residual else None
        learning_rate = 1e-4 if small_updates else 3e-4
        target_kl, learning_rate, ent_coef = TUNED.get(name, (target_kl, learning_rate, 0.0))
        assert (model.target_kl, model.learning_rate, model.ent_coef) == (target_kl, learning_rate, ent_coef), name
        assert (hp.residual is not None) == residual, name
        log_std = next((value for suffix, value in LOG_STD_INIT.items() if name.endswith(suffix)),
                       -2.0 if model.use_sde else -1.0)
        assert np.allclose(model.policy.log_std.detach().numpy(), log_std), name
        assert hp.normalize_kwargs == {"gamma": gamma} and model.gamma == gamma
        torsion = 50.0 if "_torsion50_" in name else 20.0 if "_torsion_" in name else 0.0
        assert env.envs[0].unwrapped.scene.config.springs.torsion == torsion, name
        env.close()
    for name in ("ppo_full_moment", "ppo_reduced3_moment", "ppo_shear"):  # the fast setting, as documented
        assert train.load_hyperparams(AGENT_CONFIG, name).env_kwargs["velocity_error_time"] == 1.0
    for name, definition in study.STUDIES.items():  # the study evaluates on the env it trained on
        hp = train.load_hyperparams(AGENT_CONFIG, name)
        assert (definition.env_id, definition.env_kwargs, definition.question) == (hp.env_id, hp.env_kwargs,
                                                                                   hp.description), name
    bar = train.load_hyperparams(AGENT_CONFIG, "v2_ppo_full_moment_residual_bar").residual
    assert bar == ("constant", {"action": -1.0}, 2.0)
    # the residuals whose base is not the thesis gait's omega
    for name in ("v2_ppo_energy_rate_residual_w052_gaussian", "v2_ppo_energy_rate_residual_w052_tuned_gaussian",
                 "v2_ppo_energy_rate_residual_w052_lowstd_gaussian"):
        base = train.load_hyperparams(AGENT_CONFIG, name).residual
        assert (base.policy, base.policy_kwargs) == ("thesis", {"omega": 0.52}), name
    energy = train.load_hyperparams(AGENT_CONFIG, "ppo_energy_rate")
    assert 0.005 <= energy.env_kwargs["ctrl_cost_weight"] <= 0.01


def test_a_study_entry_overrides_its_anchor_and_templates_are_not_studies(tmp_path):
    config = tmp_path / "studies.yml"
    config.write_text("_base: &base\n  n_timesteps: 10\n  policy: MlpPolicy\n  n_steps: 64\n"
                      "short:\n  <<: *base\n  env: CiliaBotRate-v1\n  n_steps: 32\n"
                      "long:\n  <<: *base\n  env: CiliaBotRate-v0\n")
    short = train.load_hyperparams(config, "short")
    assert (short.study, short.env_id, short.model_kwargs["n_steps"], short.n_timesteps) == ("short", "CiliaBotRate-v1",
                                                                                             32, 10)
    assert train.load_hyperparams(config, "long").model_kwargs["n_steps"] == 64
    with pytest.raises(ValueError, match="several studies \\(short, long\\)"):
        train.load_hyperparams(config)
    with pytest.raises(ValueError, match="no study '_base'"):
        train.load_hyperparams(config, "_base")


def test_v1_study_trains_on_the_native_vector_env(tmp_path):
    hp = train.load_hyperparams(AGENT_CONFIG, "v1_ppo_full_rate")
    assert (hp.env_id, hp.n_envs, hp.n_timesteps) == ("CiliaBotRate-v1", 16, 1_000_000)
    venv = train._vec_env(hp, 2, 0, tmp_path / "monitor", append=False)
    model = PPO(env=venv, **hp.model_kwargs)
    assert type(venv.unwrapped).__name__ == "CiliaBotVecEnv" and venv.action_space.shape == (9,)
    assert (model.n_steps, model.batch_size) == (128, 256)
    venv.close()


def test_bad_hyperparameters_name_the_problem(tmp_path):
    config = tmp_path / "bad.yaml"
    config.write_text("CiliaBotRate-v0:\n  n_timesteps: 10\n  policy: MlpPolicy\n  learning_rate: 3e-4\n")
    with pytest.raises(ValueError, match="learning_rate.*!!float"):
        train.load_hyperparams(config)
    config.write_text("CiliaBotRate-v0:\n  n_timesteps: 10\n  policy: MlpPolicy\n  n_stepz: 64\n")
    with pytest.raises(ValueError, match="unknown PPO hyperparameters: n_stepz"):
        train.load_hyperparams(config)
    with pytest.raises(FileNotFoundError, match="missing.yaml"):
        train.load_hyperparams(tmp_path / "missing.yaml")


@pytest.mark.slow
def test_training_writes_a_model_that_evaluates(trained_run):
    _, result = trained_run
    out = result.out_dir
    assert result.num_timesteps == 256
    for name in ("model.zip", "vecnormalize.pkl", "checkpoints/ppo_128_steps.zip",
                 "checkpoints/ppo_vecnormalize_128_steps.pkl", "best/best_model.zip", "best/vecnormalize.pkl",
                 "logs/progress.csv"):
        assert (out / name).is_file(), name
    assert json.loads((out / "env.json").read_text()) == {"env_id": "CiliaBotRate-v0",
                                                          "env_kwargs": {"episode_seconds": 2.0}}
    summary = json.loads((out / "train_summary.json").read_text())
    assert summary["num_timesteps"] == 256 and summary["wall_clock_seconds"] > 0
    monitor = (out / "monitor" / "0.monitor.csv").read_text().splitlines()
    assert monitor[1].split(",")[3:] == ["distance_travelled", "total_actuation_work"]
    assert len(monitor) - 2 == 256 // 40  # completed 2 s (40-step) episodes

    rows, summary = evaluate.evaluate_policy_metrics(None, None, str(out / "model.zip"), episodes=1, seed=0)
    assert (summary["env_id"], summary["env_kwargs"]) == ("CiliaBotRate-v0", {"episode_seconds": 2.0})
    assert len(rows) == 1 and rows[0]["episode_seconds"] == pytest.approx(2.0)
    assert all(np.isfinite(rows[0][name]) for name in evaluate.METRICS)
    env = gym.make("CiliaBotRate-v0", episode_seconds=2.0)
    policy = evaluate.load_policy(str(out / "model.zip"), env, "CiliaBotRate-v0", {"episode_seconds": 2.0}, 0)
    assert policy.normalizer is not None and not policy.normalizer.training


@pytest.mark.slow
def test_v1_ids_train_on_the_native_vector_env_and_record_the_run(tmp_path, tiny_config):
    config = tmp_path / "tiny_v1.yaml"
    entry = {**tiny_config["CiliaBotRate-v0"], "n_envs": 2, "n_timesteps": 128, "env_kwargs": {"episode_seconds": 1.0}}
    config.write_text(yaml.safe_dump({"CiliaBotRate-v1": entry}))
    result = train.train(config, seed=0, out=tmp_path / "run", eval_freq=64, eval_episodes=1, checkpoint_freq=64)
    assert result.num_timesteps == 128
    summary = json.loads((result.out_dir / "train_summary.json").read_text())
    recorded = train.load_hyperparams(result.out_dir / "config.yml")  # the run's config rebuilds its hyperparameters
    assert (recorded.study, recorded.env_id, recorded.env_kwargs) == ("tiny_v1", "CiliaBotRate-v1",
                                                                      {"episode_seconds": 1.0})
    assert {k: v for k, v in recorded.raw.items() if k != "env"} == train.load_hyperparams(config).raw
    arguments = yaml.safe_load((result.out_dir / "args.yml").read_text())
    assert (arguments["seed"], arguments["eval_freq"], arguments["resume"]) == (0, 64, None)
    assert summary["vec_env"] == "CiliaBotVecEnv" and summary["env_id"] == "CiliaBotRate-v1"
    assert summary["versions"]["gymnasium"] == gym.__version__ and "git_commit" in summary
    monitor = (result.out_dir / "monitor" / "vec.monitor.csv").read_text().splitlines()
    assert monitor[1].split(",")[3:] == ["distance_travelled", "total_actuation_work"]
    assert len(monitor) - 2 == 2 * (128 // 2 // 20)  # 1 s (20-step) episodes of both robots
    rows, _ = evaluate.evaluate_policy_metrics(None, None, str(result.out_dir / "model.zip"), episodes=1, seed=0)
    assert len(rows) == 1 and all(np.isfinite(rows[0][name]) for name in evaluate.METRICS)


@pytest.mark.slow
def test_ctrl_c_saves_a_checkpoint_that_resumes(tiny_config, tmp_path, capsys):
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(tiny_config))
    out = tmp_path / "run"

    def ctrl_c(num_timesteps, mean_return):
        raise KeyboardInterrupt  # as a Ctrl-C that lands in the training loop

    with pytest.raises(KeyboardInterrupt):
        train.train(config, seed=0, out=out, eval_freq=128, eval_episodes=1, checkpoint_freq=10_000,
                    after_evaluation=ctrl_c)
    checkpoint = out / "checkpoints" / "ppo_128_steps.zip"
    assert f"--resume {checkpoint}" in capsys.readouterr().err
    assert PPO.load(checkpoint).num_timesteps == 128
    assert train.vecnormalize_path(checkpoint).is_file()
    resumed = train.train(config, seed=0, out=out, resume=checkpoint, eval_freq=128, eval_episodes=1,
                          checkpoint_freq=10_000)
    assert resumed.num_timesteps == 256
    assert np.load(out / "eval" / "evaluations.npz")["timesteps"].tolist() == [128, 256]


@pytest.mark.slow
def test_sigterm_saves_a_checkpoint_as_ctrl_c_does(tiny_config, tmp_path, capsys):
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(tiny_config))
    out = tmp_path / "run"
    before = signal.getsignal(signal.SIGTERM)

    def terminate(num_timesteps, mean_return):
        os.kill(os.getpid(), signal.SIGTERM)  # as a scheduler's stop
        return True

    with pytest.raises(KeyboardInterrupt, match="SIGTERM"):
        train.train(config, seed=0, out=out, eval_freq=128, eval_episodes=1, checkpoint_freq=10_000,
                    after_evaluation=terminate)
    checkpoint = out / "checkpoints" / "ppo_128_steps.zip"
    assert f"--resume {checkpoint}" in capsys.readouterr().err
    assert PPO.load(checkpoint).num_timesteps == 128
    assert signal.getsignal(signal.SIGTERM) is before  # the handler lives only while training


@pytest.mark.slow
def test_resume_continues_num_timesteps(trained_run, tmp_path):
    config, result = trained_run
    # copies, as the session's other tests share the first run: as it finished (256 steps), and to resume
    at_end = shutil.copytree(result.out_dir, tmp_path / "run")
    out = shutil.copytree(result.out_dir, tmp_path / "resumed")
    checkpoint = out / "checkpoints" / "ppo_128_steps.zip"
    with pytest.raises(ValueError, match="evaluated 1 episodes per evaluation, got 3"):
        train.train(config, seed=0, out=out, resume=checkpoint, timesteps=384, eval_episodes=3)
    resumed = train.train(config, seed=0, out=out, resume=checkpoint, timesteps=384,
                          eval_freq=128, eval_episodes=1, checkpoint_freq=128)
    assert resumed.num_timesteps == 384
    assert PPO.load(out / "model.zip").num_timesteps == 384
    assert (out / "checkpoints" / "ppo_384_steps.zip").is_file()
    assert (out / "logs_resumed_at_128" / "progress.csv").is_file()
    # the learning curve keeps the first run's evaluation at 128 steps, then the resumed run's
    evaluations = np.load(out / "eval" / "evaluations.npz")
    assert evaluations["timesteps"].tolist() == [128, 256, 384]
    assert evaluations["results"].shape == (3, 1)
    summary = json.loads((out / "train_summary.json").read_text())
    # resumed from a checkpoint before the first run's end: the first run's time does not count
    assert summary["start_timesteps"] == 128 and not summary["earlier_wall_clock_known"]
    assert summary["wall_clock_seconds"] == summary["segment_wall_clock_seconds"]
    with pytest.raises(ValueError, match="already has 384"):
        train.train(config, out=out, resume=out / "model.zip", timesteps=384)

    # resumed from the end of the first run: the times add up and the curve grows
    first = json.loads((at_end / "train_summary.json").read_text())
    again = train.train(config, seed=0, out=at_end, resume=at_end / "model.zip", timesteps=384,
                        eval_freq=128, eval_episodes=1, checkpoint_freq=128)
    total = json.loads((at_end / "train_summary.json").read_text())
    assert total["earlier_wall_clock_known"]
    assert total["wall_clock_seconds"] == pytest.approx(first["wall_clock_seconds"] + again.wall_clock_seconds)
    assert np.load(at_end / "eval" / "evaluations.npz")["timesteps"].tolist() == [128, 256, 384]
