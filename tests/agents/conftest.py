"""Shared by the tests of agents/: a tiny PPO run, trained once per session."""

import copy

import pytest
import yaml

from agents import train

#: a PPO entry of a few updates, small enough for tests
TINY_CONFIG = {
    "CiliaBotRate-v0": {
        "n_envs": 1, "n_timesteps": 256, "policy": "MlpPolicy", "normalize": True, "n_steps": 64,
        "batch_size": 32, "n_epochs": 2, "learning_rate": "lin_3e-4",
        "policy_kwargs": "dict(log_std_init=-1, net_arch=dict(pi=[16], vf=[16]))",
        "env_kwargs": {"episode_seconds": 2.0},
    }
}


@pytest.fixture
def tiny_config():
    """:data:`TINY_CONFIG`, a copy each test may change."""
    return copy.deepcopy(TINY_CONFIG)


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory):
    """(config file, ``train.train`` result) of a 256-step run with evaluations and checkpoints every 128 steps."""
    directory = tmp_path_factory.mktemp("ppo")
    config = directory / "tiny.yaml"
    config.write_text(yaml.safe_dump(TINY_CONFIG))
    result = train.train(config, seed=0, out=directory / "run", eval_freq=128, eval_episodes=1, checkpoint_freq=128)
    return config, result
