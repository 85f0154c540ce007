"""agents/residual.py: PPO's action as a correction to the thesis controller, in training and evaluation."""

import json

import gymnasium as gym
import numpy as np
import pytest
import yaml

from agents import evaluate, residual, train
from cilia_gym.envs import CiliaBotVecEnv
from cilia_gym.policies import ThesisPolicy

THESIS = {"policy": "thesis", "policy_kwargs": {"omega": 0.5}, "scale": 1.0}


@pytest.mark.parametrize("value, message", [
    ("thesis", "expected a mapping"),
    ({**THESIS, "gain": 2.0}, "unknown keys gain"),
    ({**THESIS, "policy": "metachronal_moment"}, "policy: expected one of thesis, constant"),
    ({**THESIS, "policy_kwargs": [0.5]}, "policy_kwargs: expected a mapping"),
    ({**THESIS, "scale": 0.0}, "scale: expected a finite number > 0"),
    ({**THESIS, "scale": float("nan")}, "scale: expected a finite number > 0"),
    ({**THESIS, "scale": True}, "scale: expected a finite number > 0"),
])
def test_bad_residuals_name_the_field(value, message):
    with pytest.raises(ValueError, match=f"here: residual: {message}"):
        residual.parse_residual(value, "here")


def test_a_residual_needs_a_native_vector_env_and_fitting_policy_kwargs(tmp_path):
    config = tmp_path / "residual.yaml"
    config.write_text(yaml.safe_dump({"CiliaBotRate-v0": {"n_timesteps": 10, "policy": "MlpPolicy", "residual": THESIS}}))
    with pytest.raises(ValueError, match="residual: needs an env id with a native vector env"):
        train.load_hyperparams(config)
    bad = residual.Residual("thesis", {"omgea": 0.5}, 1.0)
    with pytest.raises(ValueError, match="residual: policy_kwargs: .*omgea.* do not fit the 'thesis' policy"):
        residual.base_policy(bad, gym.make("CiliaBotRate-v2"))


def test_the_learned_action_moves_the_thesis_action_and_the_sum_is_clipped():
    base = np.array([-0.5, -0.5, -0.5, -0.5])
    learned = np.array([-1.0, 0.25, 1.0, -3.0])  # the last one outside the action space
    assert np.array_equal(residual.combine(base, learned, 1.0), np.array([-1.0, -0.25, 0.5, -1.0], dtype=np.float32))
    assert np.array_equal(residual.combine(base, learned, 0.2), np.float32(-0.5 + 0.2 * np.clip(learned, -1, 1)))


def test_the_wrapped_vector_env_sends_the_thesis_action_plus_the_learned_one():
    kwargs = {"actuated_legs": 3, "episode_seconds": 0.5}
    thesis = residual.Residual("thesis", {"omega": 0.5}, 1.0)
    wrapped = residual.ResidualVecEnv(CiliaBotVecEnv("CiliaBotRate-v2", 2, **kwargs), thesis,
                                      gym.make("CiliaBotRate-v2", **kwargs))
    raw = CiliaBotVecEnv("CiliaBotRate-v2", 2, **kwargs)
    with pytest.raises(RuntimeError, match="step before reset"):
        wrapped.step_async(np.zeros((2, 3)))
    wrapped.seed(3)
    raw.seed(3)
    observation, raw_observation = wrapped.reset(), raw.reset()
    learned = np.array([[0.0, 0.0, 0.0], [-0.5, 0.2, 1.0]])
    for _ in range(4):
        observation, rewards, dones, _ = wrapped.step(learned)
        raw_observation, raw_rewards, raw_dones, _ = raw.step(np.array([[-0.5, -0.5, -0.5], [-1.0, -0.3, 0.5]], dtype=np.float32))
        assert np.array_equal(observation, raw_observation)
        assert np.array_equal(rewards, raw_rewards) and np.array_equal(dones, raw_dones)
    wrapped.close()
    raw.close()


def test_a_residual_on_the_constant_bar_spans_the_action_range_at_scale_2():
    kwargs = {"episode_seconds": 0.5}
    bar = residual.Residual("constant", {"action": -1.0}, 2.0)
    wrapped = residual.ResidualVecEnv(CiliaBotVecEnv("CiliaBot-v2", 2, **kwargs), bar, gym.make("CiliaBot-v2", **kwargs))
    raw = CiliaBotVecEnv("CiliaBot-v2", 2, **kwargs)
    wrapped.seed(5)
    raw.seed(5)
    wrapped.reset(), raw.reset()
    learned = np.array([np.zeros(9), np.linspace(-1.0, 1.0, 9)])
    for _ in range(2):
        observation, rewards, _, _ = wrapped.step(learned)
        raw_observation, raw_rewards, _, _ = raw.step(np.clip(-1.0 + 2.0 * learned, -1.0, 1.0).astype(np.float32))
        assert np.array_equal(observation, raw_observation) and np.array_equal(rewards, raw_rewards)
    wrapped.close()
    raw.close()


@pytest.mark.slow
def test_a_residual_run_records_its_reference_and_evaluates_through_it(tmp_path, tiny_config):
    entry = {**tiny_config["CiliaBotRate-v0"], "n_envs": 2, "n_timesteps": 128, "residual": THESIS,
             "env_kwargs": {"episode_seconds": 1.0, "actuated_legs": 3}}
    config = tmp_path / "tiny_residual.yaml"
    config.write_text(yaml.safe_dump({"CiliaBotRate-v2": entry}))
    result = train.train(config, seed=0, out=tmp_path / "run", eval_freq=64, eval_episodes=1, checkpoint_freq=64)
    model_path = result.out_dir / "model.zip"
    assert json.loads((result.out_dir / "env.json").read_text())["residual"] == THESIS
    assert json.loads((result.out_dir / "train_summary.json").read_text())["residual"] == THESIS
    assert train.read_residual(result.out_dir / "checkpoints" / "ppo_64_steps.zip") == residual.parse_residual(THESIS, "")

    env = gym.make("CiliaBotRate-v2", **entry["env_kwargs"])
    policy = evaluate.load_policy(str(model_path), env, "CiliaBotRate-v2", entry["env_kwargs"], 0)
    assert isinstance(policy, residual.ResidualPolicy)
    observation, _ = env.reset(seed=0)
    learned, _ = policy.learned.predict(observation)
    thesis, _ = ThesisPolicy(env).predict(observation)
    assert np.array_equal(policy.predict(observation)[0], np.clip(thesis + np.clip(learned, -1, 1), -1, 1))
    rows, summary = evaluate.evaluate_policy_metrics(None, None, str(model_path), episodes=1, seed=0)
    assert summary["residual"] == THESIS and len(rows) == 1
