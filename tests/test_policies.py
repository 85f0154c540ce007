"""Reference policies (cilia_gym/policies.py)."""

import gymnasium as gym
import numpy as np
import pytest

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import MetachronalMomentPolicy, RandomPolicy, ThesisPolicy, ZeroPolicy


def test_metachronal_moments_are_a_travelling_wave_in_the_env_time():
    env = gym.make("CiliaBot-v1")
    policy = MetachronalMomentPolicy(env, bias=-10.0, amplitude=20.0, frequency=0.25, lag_deg=90.0)
    observation, _ = env.reset(seed=0)
    legs = np.arange(9)
    expected = (-10.0 + 20.0 * np.sin(-np.pi / 2 * legs)) / 40.0  # t = 0: -0.75, -0.25, 0.25, -0.25, ...
    np.testing.assert_allclose(policy.predict(observation)[0], expected, rtol=1e-6)
    for _ in range(20):  # 1 s: the phase has turned by 2 pi f t = pi / 2
        observation = env.step(policy.predict(observation)[0])[0]
    np.testing.assert_allclose(policy.predict(observation)[0],
                               (-10.0 + 20.0 * np.sin(np.pi / 2 - np.pi / 2 * legs)) / 40.0, rtol=1e-5)
    strong = MetachronalMomentPolicy(env, bias=-60.0, amplitude=0.0)
    assert np.all(strong.predict(observation)[0] == -1.0)  # clipped at max_moment


def test_metachronal_moments_only_in_moment_mode_and_with_finite_parameters():
    with pytest.raises(ValueError, match="'moment' mode"):
        MetachronalMomentPolicy(gym.make("CiliaBotRate-v1"))
    with pytest.raises(ValueError, match="amplitude"):
        MetachronalMomentPolicy(gym.make("CiliaBot-v1"), amplitude=float("nan"))


def test_reference_policies_have_the_sb3_interface():
    env = gym.make("CiliaBot-v0")
    obs, _ = env.reset(seed=0)
    for policy in (ThesisPolicy(env), ZeroPolicy(env), RandomPolicy(env, seed=0)):
        action, state = policy.predict(obs)
        assert env.action_space.contains(action) and state is None
        batch, _ = policy.predict(np.stack([obs, obs]))
        assert batch.shape == (2, 9)
    with pytest.raises(ValueError):
        ThesisPolicy(gym.make("CiliaBotShear-v0"))


@pytest.mark.slow
def test_sampled_p_law_at_its_default_gain_stays_bounded_in_moment_mode():
    env = gym.make("CiliaBot-v0", episode_seconds=3.0)
    policy = ThesisPolicy(env)
    obs, _ = env.reset(seed=0)
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.predict(obs)[0])
        # at K = 1 N m s the basal rates reach the 100 rad/s clip within 0.5 s and |V| ~1
        assert info["max_abs_V"] < 1e-3 and np.all(np.abs(obs[18:27]) < 20.0)
        done = terminated or truncated
    assert info["termination_reason"] == "time limit"
