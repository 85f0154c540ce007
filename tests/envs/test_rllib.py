"""The Ray RLlib env creator (envs/rllib.py). The creator needs no Ray; the RLlib training
test runs where the optional extra is installed (``pip install -e ".[ray]"``)."""

import gymnasium as gym
import numpy as np
import pytest

from cilia_gym.envs import CiliaBotEnv, CiliaBotVectorEnv
from cilia_gym.envs.rllib import make_rllib_env


def test_the_creator_builds_a_single_env_or_the_native_vector_env_with_next_step_resets():
    single = make_rllib_env({"env_id": "CiliaBotRate-v2", "env_kwargs": {"episode_seconds": 1.0}})
    assert isinstance(single.unwrapped, CiliaBotEnv) and single.unwrapped.episode_seconds == 1.0
    vector = make_rllib_env({"env_id": "CiliaBotRate-v2", "env_kwargs": {"episode_seconds": 1.0}, "num_envs": 3})
    assert isinstance(vector.unwrapped, CiliaBotVectorEnv) and vector.num_envs == 3
    assert vector.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert vector.single_observation_space == single.observation_space
    assert vector.single_action_space == single.action_space
    assert vector.unwrapped.env.scene.model.contact_friction_depth == 1e-3  # the -v2 dynamics


@pytest.mark.parametrize("env_config, message", [
    ({"env_id": "CartPole-v1"}, "env_id"),
    ({}, "env_id"),
    ({"env_id": "CiliaBot-v2", "env_kwargs": [1]}, "env_kwargs"),
    ({"env_id": "CiliaBot-v2", "seed": 1}, "unknown keys"),
    ({"env_id": "CiliaBot-v0", "num_envs": 2}, "no native vector env"),
])
def test_bad_env_configs_raise_naming_the_key(env_config, message):
    with pytest.raises(ValueError, match=message):
        make_rllib_env(env_config)


@pytest.mark.slow
def test_rllib_ppo_trains_one_iteration_on_two_env_runners_with_the_vector_env(tmp_path):
    ray = pytest.importorskip("ray", reason="Ray is an optional extra: pip install -e '.[ray]'")
    from ray.rllib.algorithms.ppo import PPOConfig

    from cilia_gym.envs import rllib

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        config = (
            PPOConfig()
            .environment(rllib.register(), env_config={"env_id": "CiliaBotRate-v2",
                                                       "env_kwargs": {"episode_seconds": 0.5}})
            .env_runners(num_env_runners=2, num_envs_per_env_runner=2, gym_env_vectorize_mode="vector_entry_point",
                         rollout_fragment_length=16)
            .training(train_batch_size_per_learner=64, minibatch_size=32, num_epochs=1)
            .debugging(seed=0)
        )
        algo = config.build_algo()
        envs = algo.env_runner_group.foreach_env_runner(
            lambda runner: (type(runner.env.unwrapped).__name__, runner.env.num_envs), local_env_runner=False)
        assert envs == [("CiliaBotVectorEnv", 2)] * 2  # each remote env runner steps 2 robots in one call
        result = algo.train()
        assert result["env_runners"]["num_env_steps_sampled"] >= 64
        assert result["env_runners"]["num_episodes"] >= 4  # 10 steps per episode
        assert np.isfinite(result["env_runners"]["episode_return_mean"])
        checkpoint = algo.save_to_path(str(tmp_path / "checkpoint"))
        assert (tmp_path / "checkpoint").is_dir() and checkpoint
        algo.stop()
    finally:
        ray.shutdown()
