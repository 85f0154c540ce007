"""agents/: gait metrics, PPO training (fresh and resumed) and policy evaluation."""

import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from PIL import Image
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

from agents import evaluate, metrics, study, train
from cilia_gym.policies import ThesisPolicy

AGENT_CONFIG = Path(__file__).resolve().parent.parent / "configs" / "agents" / "ppo.yml"


# -- metrics -------------------------------------------------------------------------------
def test_uniform_90_degree_lag_is_perfect_order():
    lags = np.full((50, 8), 90.0)
    assert metrics.metachronal_order(np.radians(lags)) == pytest.approx(1.0, abs=1e-12)
    assert metrics.circular_mean_deg(lags) == pytest.approx(90.0, abs=1e-9)
    assert metrics.circular_spread_deg(lags) == pytest.approx(0.0, abs=1e-5)


def test_random_lags_are_disordered_and_spread_matches_a_known_std():
    rng = np.random.default_rng(0)
    uniform = rng.uniform(-np.pi, np.pi, size=(2000, 8))
    assert 0.2 < metrics.metachronal_order(uniform) < 0.45  # sqrt(pi / 32) = 0.31 expected
    narrow = rng.normal(90.0, 5.0, size=20000)
    assert metrics.circular_spread_deg(narrow) == pytest.approx(5.0, rel=0.05)


def test_circular_mean_across_the_wrap():
    assert abs(metrics.circular_mean_deg([179.0, -179.0])) == pytest.approx(180.0, abs=1e-9)
    assert metrics.circular_mean_deg([-170.0, 170.0, 180.0]) == pytest.approx(180.0, abs=1e-9)
    assert metrics.circular_mean_deg([350.0, 10.0]) == pytest.approx(0.0, abs=1e-9)
    assert metrics.circular_spread_deg([179.0, -179.0]) == pytest.approx(1.0, abs=1e-3)


def synthetic_angles(kind, steps=400, legs=9, dt=0.05):
    time = dt * np.arange(steps + 1)
    rng = np.random.default_rng(0)
    start = -np.radians(90.0) * np.arange(legs)  # the thesis' 90 degree lags
    if kind == "rest":
        return time, np.tile(start, (steps + 1, 1))
    if kind == "synchronous":
        return time, -0.5 * time[:, None] + np.zeros(legs)
    if kind == "wave":
        return time, start - 0.5 * time[:, None]
    if kind == "jitter":  # fast small oscillations about the initial angles: up to 1.6 rad/s, no net turning
        return time, start + 0.05 * np.sin(2.0 * np.pi * 5.0 * time[:, None] + rng.uniform(0.0, 6.3, legs))
    return time, start + np.cumsum(rng.normal(0.0, 1.0, (steps + 1, legs)), axis=0)  # random motion


@pytest.mark.parametrize("kind, low, high, lag", [
    ("rest", 0.0, 0.0, None), ("jitter", 0.0, 0.0, None), ("synchronous", 0.999, 1.0, 0.0), ("wave", 0.999, 1.0, 90.0),
    ("random", 0.0, 0.05, None),
])
def test_wave_order_tells_a_travelling_wave_from_rest_synchrony_and_noise(kind, low, high, lag):
    time, angles = synthetic_angles(kind)
    result = metrics.wave_order(time, angles)
    assert low <= result["wave_order"] <= high
    if lag is not None:
        assert result["wave_lag_deg"] == pytest.approx(lag, abs=1e-6)
    assert result["turning_fraction"] == (0.0 if kind in ("rest", "jitter") else pytest.approx(1.0, abs=0.05))
    # the old order parameter scores the standing or jittering robot as a near-perfect wave
    if kind in ("rest", "jitter"):
        lags = np.degrees(angles[1:, :-1] - angles[1:, 1:])
        assert metrics.metachronal_order(np.radians(lags)) > 0.99


def test_wave_order_needs_its_window_to_ignore_jitter():
    time, angles = synthetic_angles("jitter")
    instantaneous = metrics.wave_order(time, angles, window=0.0)  # the rate over each step alone
    assert instantaneous["turning_fraction"] > 0.5 and instantaneous["wave_order"] > 0.5
    short_time, short_angles = synthetic_angles("wave", steps=10)  # an episode shorter than the window
    assert metrics.wave_order(short_time, short_angles)["wave_order"] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="window"):
        metrics.wave_order(time, angles, window=-1.0)


def test_cost_of_transport():
    assert metrics.cost_of_transport(100.0, 10.0, 4.0) == pytest.approx(2.5)
    assert metrics.cost_of_transport(100.0, 10.0, -4.0) == pytest.approx(2.5)
    assert metrics.cost_of_transport(100.0, 10.0, 0.0) == float("inf")
    with pytest.raises(ValueError, match="weight"):
        metrics.cost_of_transport(1.0, 0.0, 1.0)


def test_episode_metrics_of_a_known_episode():
    time = np.linspace(0.0, 2.0, 41)
    lags = np.full((40, 8), 90.0)
    result = metrics.episode_metrics(time, 1.0 + 0.4 * time, np.full(40, 0.5), lags, weight=10.0, ended_early=True)
    assert result["forward_speed"] == pytest.approx(0.4)
    assert result["distance"] == pytest.approx(0.8)
    assert result["actuation_work"] == pytest.approx(20.0)
    assert result["cost_of_transport"] == pytest.approx(20.0 / (10.0 * 0.8))
    assert result["mean_lag_deg"] == pytest.approx(90.0)
    assert result["metachronal_order"] == pytest.approx(1.0)
    assert result["ended_early"] == 1.0 and result["episode_seconds"] == pytest.approx(2.0)
    with pytest.raises(ValueError, match="T\\+1"):
        metrics.episode_metrics(time[:-1], time[:-1], np.full(40, 0.5), lags, weight=10.0, ended_early=False)


# -- configs ---------------------------------------------------------------------------------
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
        "v2_ppo_full_rate_sde_kl": ("CiliaBotRate-v2", 9),
    }
    # (n_steps, batch, gamma): the 0.25 s control period keeps the 0.05 s configs' horizons in seconds
    rollout = {"ppo_full_rate_dt025": (256, 64, 0.95), "ppo_reduced3_rate_dt025": (256, 64, 0.95),
               **{name: (128, 256, 0.99) for name in expected if name.startswith(("v1_", "v2_"))}}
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
        assert model.use_sde == ("_sde" in name), name
        assert model.target_kl == (0.05 if name.endswith("_kl") else None), name
        assert np.allclose(model.policy.log_std.detach().numpy(), -2.0 if model.use_sde else -1.0)
        assert hp.normalize_kwargs == {"gamma": gamma} and model.gamma == gamma
        env.close()
    for name in ("ppo_full_moment", "ppo_reduced3_moment", "ppo_shear"):  # the fast setting, as documented
        assert train.load_hyperparams(AGENT_CONFIG, name).env_kwargs["velocity_error_time"] == 1.0
    for name, definition in study.STUDIES.items():  # the study evaluates on the env it trained on
        hp = train.load_hyperparams(AGENT_CONFIG, name)
        assert (definition.env_id, definition.env_kwargs, definition.question) == (hp.env_id, hp.env_kwargs,
                                                                                   hp.description), name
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


def test_thesis_rows_run_where_the_thesis_controller_is_defined():
    assert study.thesis_envs("CiliaBotRate-v1", {"actuated_legs": 3}) == (("CiliaBotRate-v1", {"actuated_legs": 3}),)
    assert study.thesis_envs("CiliaBotReduced-v1", {}) == (("CiliaBotReduced-v1", {}),
                                                          ("CiliaBotRate-v1", {"actuated_legs": 3}))
    assert study.thesis_envs("CiliaBotShear-v0", {}) == (("CiliaBotRate-v0", {}),)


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


# -- training and evaluation -----------------------------------------------------------------
TINY_CONFIG = {
    "CiliaBotRate-v0": {
        "n_envs": 1, "n_timesteps": 256, "policy": "MlpPolicy", "normalize": True, "n_steps": 64,
        "batch_size": 32, "n_epochs": 2, "learning_rate": "lin_3e-4",
        "policy_kwargs": "dict(log_std_init=-1, net_arch=dict(pi=[16], vf=[16]))",
        "env_kwargs": {"episode_seconds": 2.0},
    }
}


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory):
    directory = tmp_path_factory.mktemp("ppo")
    config = directory / "tiny.yaml"
    config.write_text(yaml.safe_dump(TINY_CONFIG))
    result = train.train(config, seed=0, out=directory / "run", eval_freq=128, eval_episodes=1, checkpoint_freq=128)
    return config, result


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
def test_v1_ids_train_on_the_native_vector_env_and_record_the_run(tmp_path):
    config = tmp_path / "tiny_v1.yaml"
    entry = {**TINY_CONFIG["CiliaBotRate-v0"], "n_envs": 2, "n_timesteps": 128, "env_kwargs": {"episode_seconds": 1.0}}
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
def test_resume_continues_num_timesteps(trained_run, tmp_path):
    config, result = trained_run
    at_end = shutil.copytree(result.out_dir, tmp_path / "run")  # the first run as it finished, 256 steps
    checkpoint = result.out_dir / "checkpoints" / "ppo_128_steps.zip"
    with pytest.raises(ValueError, match="evaluated 1 episodes per evaluation, got 3"):
        train.train(config, seed=0, out=result.out_dir, resume=checkpoint, timesteps=384, eval_episodes=3)
    resumed = train.train(config, seed=0, out=result.out_dir, resume=checkpoint, timesteps=384,
                          eval_freq=128, eval_episodes=1, checkpoint_freq=128)
    assert resumed.num_timesteps == 384
    assert PPO.load(result.out_dir / "model.zip").num_timesteps == 384
    assert (result.out_dir / "checkpoints" / "ppo_384_steps.zip").is_file()
    assert (result.out_dir / "logs_resumed_at_128" / "progress.csv").is_file()
    # the learning curve keeps the first run's evaluation at 128 steps, then the resumed run's
    evaluations = np.load(result.out_dir / "eval" / "evaluations.npz")
    assert evaluations["timesteps"].tolist() == [128, 256, 384]
    assert evaluations["results"].shape == (3, 1)
    summary = json.loads((result.out_dir / "train_summary.json").read_text())
    # resumed from a checkpoint before the first run's end: the first run's time does not count
    assert summary["start_timesteps"] == 128 and not summary["earlier_wall_clock_known"]
    assert summary["wall_clock_seconds"] == summary["segment_wall_clock_seconds"]
    with pytest.raises(ValueError, match="already has 384"):
        train.train(config, out=result.out_dir, resume=result.out_dir / "model.zip", timesteps=384)

    # resumed from the end of the first run: the times add up and the curve grows
    first = json.loads((at_end / "train_summary.json").read_text())
    again = train.train(config, seed=0, out=at_end, resume=at_end / "model.zip", timesteps=384,
                        eval_freq=128, eval_episodes=1, checkpoint_freq=128)
    total = json.loads((at_end / "train_summary.json").read_text())
    assert total["earlier_wall_clock_known"]
    assert total["wall_clock_seconds"] == pytest.approx(first["wall_clock_seconds"] + again.wall_clock_seconds)
    assert np.load(at_end / "eval" / "evaluations.npz")["timesteps"].tolist() == [128, 256, 384]


def test_thesis_policy_evaluation_matches_a_direct_rollout():
    env_kwargs = {"episode_seconds": 5.0}
    rows, summary = evaluate.evaluate_policy_metrics("CiliaBotRate-v0", env_kwargs, "thesis", episodes=1, seed=7)
    env = gym.make("CiliaBotRate-v0", **env_kwargs)
    policy = ThesisPolicy(env)
    observation, _ = env.reset(seed=7)
    done = False
    while not done:
        observation, _, terminated, truncated, info = env.step(policy.predict(observation)[0])
        done = terminated or truncated
    assert rows[0]["distance"] == pytest.approx(info["distance_travelled"], rel=1e-9)
    assert rows[0]["actuation_work"] == pytest.approx(info["total_actuation_work"], rel=1e-9)
    assert rows[0]["distance"] > 1.0 and rows[0]["ended_early"] == 0.0
    assert abs(summary["mean_lag_deg"]["mean"] - 90.0) < 3.0
    assert summary["metachronal_order"]["mean"] > 0.95
    # the thesis gait is a travelling wave of every leg at about 90 degrees
    assert summary["wave_order"]["mean"] > 0.95 and summary["turning_fraction"]["mean"] > 0.95
    assert abs(rows[0]["wave_lag_deg"] - 90.0) < 3.0


def test_evaluate_cli_writes_csv_json_and_gif(tmp_path):
    evaluate.main(["--policy", "zero", "--env", "CiliaBotRate-v0", "--env-kwargs", '{"episode_seconds": 0.5}',
                   "--episodes", "2", "--seed", "3", "--out", str(tmp_path), "--video"])
    episodes = (tmp_path / "episodes.csv").read_text().splitlines()
    assert len(episodes) == 3 and episodes[1].startswith("3,") and episodes[2].startswith("4,")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["episodes"] == 2 and summary["fraction_ended_early"] == 0.0
    assert summary["episode_seconds"]["mean"] == pytest.approx(0.5)
    with Image.open(tmp_path / "episode0.gif") as gif:
        assert gif.n_frames == 11  # reset + 10 steps


def test_named_policy_kwargs_reach_the_policy_and_bad_ones_are_named():
    kwargs = {"episode_seconds": 0.5}
    _, slow = evaluate.evaluate_policy_metrics("CiliaBotRate-v0", kwargs, "thesis", 1, 0, policy_kwargs={"omega": 0.25})
    _, fast = evaluate.evaluate_policy_metrics("CiliaBotRate-v0", kwargs, "thesis", 1, 0, policy_kwargs={"omega": 1.0})
    assert slow["policy_kwargs"] == {"omega": 0.25}
    assert fast["distance"]["mean"] > 2.0 * slow["distance"]["mean"] > 0.0
    # in rate mode the thesis controller is the constant action -omega / max_rate on every leg
    np.testing.assert_allclose(slow["mean_action"], [-0.25] * 9)
    np.testing.assert_allclose(fast["mean_action"], [-1.0] * 9)
    with pytest.raises(ValueError, match="policy_kwargs.*'zero'"):
        evaluate.evaluate_policy_metrics("CiliaBotRate-v0", kwargs, "zero", 1, 0, policy_kwargs={"omega": 1.0})


@pytest.mark.parametrize("argv, message", [
    (["--policy", "nonsense"], "neither one of thesis, zero, random"),
    (["--policy", "missing/model.zip"], "nor an existing model file"),
    (["--policy", "zero", "--env-kwargs", "{bad json"], "--env-kwargs: invalid JSON"),
    (["--policy", "thesis", "--policy-kwargs", "[1]"], "--policy-kwargs: expected a JSON object"),
    (["--policy", "thesis"], "--env: env: the named policy 'thesis' fits several envs"),
])
def test_evaluate_cli_rejects_bad_input(argv, message, capsys):
    with pytest.raises(SystemExit):
        evaluate.main([*argv, "--episodes", "1", "--seed", "0"])
    assert message in capsys.readouterr().err


def test_study_learning_curves_are_drawn_from_the_evaluations(tmp_path):
    directories = []
    for seed in range(2):
        directory = tmp_path / f"ppo_full_rate_seed{seed}"
        directory.mkdir()
        np.savez(directory / "evaluations.npz", timesteps=np.array([1000, 2000, 3000]),
                 results=np.array([[1.0, 1.2], [2.0, 2.1], [3.0 + seed, 3.1]]))
        (directory / "train_summary.json").write_text(json.dumps({"num_timesteps": 3000, "wall_clock_seconds": 360.0}))
        directories.append(directory)
    curves = study.load_curves(directories)
    out = study.learning_curves("ppo_full_rate", curves, tmp_path / "curves.png", thesis_return=159.0)
    assert out is not None and out.stat().st_size > 10_000
    assert study.load_curves([tmp_path / "missing"]) == []
    assert study.learning_curves("ppo_full_rate", [], tmp_path / "none.png") is None
    # seed means 1.1, 2.05, 3.05 and 1.1, 2.05, 3.55: over seeds 1.1, 2.05, 3.3
    assert study.mean_curve_text(curves).endswith("1000: 1.1, 2000: 2.0, 3000: 3.3.")
    np.testing.assert_allclose(curves[0].hours, [1 / 30, 2 / 30, 0.1])  # no progress logs: linear in the total


def test_curve_of_an_unfinished_resumed_run_joins_its_evaluation_files(tmp_path):
    (tmp_path / "eval").mkdir()
    # the first segment evaluated at 100 and 200 and was resumed from its 100-step checkpoint
    np.savez(tmp_path / "eval" / "evaluations_until_100.npz", timesteps=np.array([100, 200]),
             results=np.array([[1.0], [9.0]]))
    np.savez(tmp_path / "eval" / "evaluations.npz", timesteps=np.array([200, 300]), results=np.array([[2.0], [3.0]]))
    (tmp_path / "train_summary.json").write_text(json.dumps({"num_timesteps": 300, "wall_clock_seconds": 3600.0}))
    (curve,) = study.load_curves([tmp_path])
    assert curve.timesteps.tolist() == [100, 200, 300] and curve.returns.tolist() == [1.0, 2.0, 3.0]


def test_wall_clock_of_a_resumed_run_is_that_of_a_run_that_went_straight_through(tmp_path):
    header = "time/iterations,time/total_timesteps,time/time_elapsed,train/loss\n"
    (tmp_path / "progress.csv").write_text(header + "1,2048,10,\n2,4096,20,0.5\n3,6144,30,0.4\n4,8192,40,0.3\n")
    # resumed from the 4096-step checkpoint: its clock restarts, the first run's later rows are lost work
    (tmp_path / "progress_resumed_at_4096.csv").write_text(header + "3,6144,5,0.4\n4,8192,10,0.3\n")
    hours = study.wall_clock_hours(tmp_path, np.array([2048, 4096, 6144, 8192]))
    np.testing.assert_allclose(3600 * hours, [10, 20, 25, 30])


def test_update_statistics_follow_the_run_that_went_straight_through(tmp_path):
    header = "time/total_timesteps,train/approx_kl,train/clip_fraction,train/std\n"
    (tmp_path / "logs").mkdir()
    # the first row has no update yet; the rows past 4096 were lost work of a stopped process
    (tmp_path / "logs" / "progress.csv").write_text(header + "2048,,,\n4096,0.01,0.1,0.5\n6144,0.9,0.9,0.9\n")
    (tmp_path / "logs_resumed_at_4096").mkdir()
    (tmp_path / "logs_resumed_at_4096" / "progress.csv").write_text(header + "6144,0.02,0.2,0.4\n8192,0.04,0.3,0.3\n")
    run = study.update_statistics(tmp_path)
    assert run.timesteps.tolist() == [4096, 6144, 8192]
    assert run.approx_kl.tolist() == [0.01, 0.02, 0.04] and run.std.tolist() == [0.5, 0.4, 0.3]
    assert study.windowed_medians(run.timesteps, run.clip_fraction, 4096) == [(4096, 0.1), (8192, 0.25)]
    with pytest.raises(ValueError, match="no PPO update statistics"):
        study.update_statistics(tmp_path / "missing")


def test_study_collect_copies_what_evaluation_needs(tmp_path):
    from agents.study import RUN_FILES, collect_run

    run = tmp_path / "runs" / "ppo_full_rate_seed7"
    (run / "eval").mkdir(parents=True)
    for name in RUN_FILES:
        (run / name).write_text(name)
    for segment in ("logs", "logs_resumed_at_128"):
        (run / segment).mkdir()
        (run / segment / "progress.csv").write_text(segment)
    target = collect_run(run, models=tmp_path / "models")
    assert sorted(p.name for p in target.iterdir()) == sorted([Path(n).name for n in RUN_FILES]
                                                              + ["progress.csv", "progress_resumed_at_128.csv"])
    assert (target / "progress_resumed_at_128.csv").read_text() == "logs_resumed_at_128"
    assert (target / "evaluations.npz").read_text() == "eval/evaluations.npz"
    (run / "vecnormalize.pkl").unlink()
    with pytest.raises(FileNotFoundError, match="vecnormalize.pkl"):
        collect_run(run, models=tmp_path / "other")


def test_study_averages_phase_lags_over_seeds_on_the_circle():
    from agents.study import mean_over_seeds, spread_over_seeds

    assert abs(abs(mean_over_seeds("mean_lag_deg", [170.0, -170.0])) - 180.0) < 1e-9  # not 0
    assert spread_over_seeds("mean_lag_deg", [90.0, 90.0]) < 1e-6
    assert mean_over_seeds("forward_speed", [0.1, 0.3]) == pytest.approx(0.2)
    assert spread_over_seeds("forward_speed", [0.1, 0.3]) == pytest.approx(0.1)


def test_study_mean_curve_uses_the_timesteps_all_seeds_share():
    from agents.study import Curve, common_evaluations

    coarse = Curve("seed0", np.array([10, 20, 30]), np.array([1.0, 2.0, 3.0]), np.zeros(3))
    fine = Curve("seed1", np.array([5, 10, 15, 20, 25, 30]), np.array([0.0, 10.0, 0.0, 20.0, 0.0, 30.0]), np.zeros(6))
    steps, returns = common_evaluations([coarse, fine])
    assert steps.tolist() == [10, 20, 30]
    assert returns.tolist() == [[1.0, 2.0, 3.0], [10.0, 20.0, 30.0]]


@pytest.mark.slow
def test_evaluate_never_guesses_the_env_and_never_reuses_an_output_directory(trained_run, tmp_path, capsys):
    _, result = trained_run
    model = tmp_path / "no_spec" / "model.zip"
    model.parent.mkdir()
    shutil.copy(result.out_dir / "model.zip", model)
    with pytest.raises(ValueError, match="has no env.json"):
        evaluate.evaluate_policy_metrics(None, None, str(model), episodes=1, seed=0)
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "summary.json").write_text("{}")
    with pytest.raises(SystemExit):
        evaluate.main(["--policy", "zero", "--env", "CiliaBotRate-v1", "--episodes", "1", "--seed", "0",
                       "--out", str(tmp_path / "used")])
    assert "already holds results" in capsys.readouterr().err


def test_every_leg_placement_actuates_k_distinct_legs():
    for k, places in study.PLACEMENTS.items():
        for place, legs in places.items():
            assert len(set(legs)) == k and all(0 <= leg < 9 for leg in legs), (k, place)
            env = gym.make(study.PLACEMENT_ENV, actuated_legs=legs)
            assert env.action_space.shape == (k,) and env.unwrapped.actuated.tolist() == sorted(legs), (k, place)


def test_curve_study_names_a_directory_that_is_no_run(tmp_path):
    with pytest.raises(ValueError, match="not <study>_seed<S>"):
        study.curve_study([tmp_path / "nonsense"], 1, 0)
    with pytest.raises(ValueError, match="no evaluations in .*v1_ppo_full_rate_seed3"):
        study.curve_study([tmp_path / "v1_ppo_full_rate_seed3"], 1, 0)
    with pytest.raises(ValueError, match="runs of one study"):
        study.curve_study([tmp_path / "v1_ppo_full_rate_seed3", tmp_path / "v2_ppo_full_rate_seed0"], 1, 0)


def test_the_thesis_front_is_linear_between_its_points_and_flat_beyond_them():
    front = [study.ParetoPoint("fast", 0.75, 1.06), study.ParetoPoint("slow", 0.1, 0.4),
             study.ParetoPoint("thesis", 0.4, 0.65)]
    assert study.front_speed(front, 0.65) == pytest.approx(0.4)
    assert study.front_speed(front, 0.855) == pytest.approx(0.575)
    assert study.front_speed(front, 2.0) == pytest.approx(0.75)  # more cost buys no more speed
    assert study.front_speed(front, 0.3) is None  # cheaper than every point of the front


def test_pareto_study_refuses_a_model_of_other_dynamics(tmp_path):
    model = tmp_path / "model.zip"
    model.write_bytes(b"")
    (tmp_path / "env.json").write_text(json.dumps({"env_id": "CiliaBotShear-v2", "env_kwargs": {}}))
    with pytest.raises(ValueError, match="not on CiliaBotRate-v2's dynamics"):
        study.pareto_study([model], episodes=1, seed=0)
