"""The registered CiliaBot ids (envs/registration.py)."""

import gymnasium as gym

import cilia_gym  # noqa: F401  (registers the environments)


def test_import_path_registration():
    env = gym.make("cilia_gym:CiliaBot-v0")
    assert env.action_space.shape == (9,)
    assert gym.make("CiliaBotReduced-v0").action_space.shape == (3,)
    assert gym.make("CiliaBotShear-v0").action_space.shape == (27,)


def test_v2_is_v1_with_the_friction_ramp():
    """-v2 changes only the tip friction's ramp depth; every other model field is v1's."""
    import numpy as np

    v1, v2 = gym.make("CiliaBotRate-v1").unwrapped, gym.make("CiliaBotRate-v2").unwrapped
    assert v1.scene.model.contact_friction_depth == 0.0
    assert v2.scene.model.contact_friction_depth == 1e-3
    for name in v1.scene.model._fields:
        if name != "contact_friction_depth":
            assert np.array_equal(getattr(v1.scene.model, name), getattr(v2.scene.model, name)), name
    assert gym.make_vec("CiliaBot-v2", num_envs=2, vectorization_mode="vector_entry_point").num_envs == 2
