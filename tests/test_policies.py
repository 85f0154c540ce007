"""Reference policies (cilia_gym/policies.py)."""

import gymnasium as gym
import numpy as np
import pytest

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import (
    ConstantPolicy, MetachronalMomentPolicy, MetachronalShearPolicy, RandomPolicy, ThesisPolicy, ZeroPolicy,
)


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


def test_metachronal_shear_is_a_travelling_wave_uniform_along_each_leg():
    env = gym.make("CiliaBotShear-v2")
    policy = MetachronalShearPolicy(env, bias=100.0, amplitude=300.0, frequency=0.25, lag_deg=90.0)
    observation, _ = env.reset(seed=0)
    action = policy.predict(observation)[0]
    assert action.shape == env.action_space.shape == (9 * 3,)
    per_leg = action.reshape(9, 3)
    assert np.all(per_leg == per_leg[:, :1])  # the same density at each of a leg's 3 shear nodes
    np.testing.assert_allclose(per_leg[:, 0], (100.0 + 300.0 * np.sin(-np.pi / 2 * np.arange(9))) / 500.0, rtol=1e-6)
    along = MetachronalShearPolicy(env, bias=0.0, amplitude=500.0, frequency=0.25, lag_deg=0.0, lag_along_leg_deg=180.0)
    np.testing.assert_allclose(along.predict(observation)[0].reshape(9, 3), [[0.0, -1.0, 0.0]] * 9, atol=1e-6)
    with pytest.raises(ValueError, match="'shear' mode"):
        MetachronalShearPolicy(gym.make("CiliaBot-v2"))
    with pytest.raises(ValueError, match="frequency"):
        MetachronalShearPolicy(env, frequency=float("inf"))


def test_reference_policies_have_the_sb3_interface():
    env = gym.make("CiliaBot-v0")
    obs, _ = env.reset(seed=0)
    for policy in (ThesisPolicy(env), ZeroPolicy(env), RandomPolicy(env, seed=0), ConstantPolicy(env, -1.0)):
        action, state = policy.predict(obs)
        assert env.action_space.contains(action) and state is None
        batch, _ = policy.predict(np.stack([obs, obs]))
        assert batch.shape == (2, 9)
    with pytest.raises(ValueError):
        ThesisPolicy(gym.make("CiliaBotShear-v0"))


def test_the_constant_policy_holds_one_action_in_the_action_range():
    env = gym.make("CiliaBotReduced-v2", actuated_legs=3)
    obs, _ = env.reset(seed=0)
    assert np.array_equal(ConstantPolicy(env, -1.0).predict(obs)[0], np.full(3, -1.0, dtype=np.float32))
    for bad in (1.5, float("nan"), True, "1"):
        with pytest.raises(ValueError, match="action: expected a number in \\[-1, 1\\]"):
            ConstantPolicy(env, bad)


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
