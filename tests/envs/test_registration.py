"""The registered CiliaBot ids (envs/registration.py)."""

import gymnasium as gym

import cilia_gym  # noqa: F401  (registers the environments)


def test_import_path_registration():
    env = gym.make("cilia_gym:CiliaBot-v0")
    assert env.action_space.shape == (9,)
    assert gym.make("CiliaBotReduced-v0").action_space.shape == (3,)
    assert gym.make("CiliaBotShear-v0").action_space.shape == (27,)
