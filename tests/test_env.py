"""CiliaBot-v0 and its variants: API conformance, determinism, errors, reference policy."""

import gymnasium as gym
import numpy as np
import pytest

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import RandomPolicy, ThesisPolicy, ZeroPolicy
from cilia_gym.simulate import simulate

VARIANTS = ["CiliaBot-v0", "CiliaBotReduced-v0", "CiliaBotRate-v0", "CiliaBotShear-v0"]


@pytest.mark.parametrize("env_id", VARIANTS)
def test_variant_steps_and_checkers_pass(env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=True)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs) and info
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs) and np.isfinite(reward)
    for key in ("reward_forward", "reward_ctrl", "distance_travelled", "actuation_work", "tip_contact",
                "phase_lags_deg", "max_abs_V", "solver_steps"):
        assert key in info
    assert env.spec.max_episode_steps == 400
    assert env.unwrapped.metadata["render_fps"] == 20


def test_import_path_registration():
    env = gym.make("cilia_gym:CiliaBot-v0")
    assert env.action_space.shape == (9,)
    assert gym.make("CiliaBotReduced-v0").action_space.shape == (3,)
    assert gym.make("CiliaBotShear-v0").action_space.shape == (27,)


def test_same_seed_same_episode():
    def episode(seed):
        env = gym.make("CiliaBot-v0")
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(5):
            out.append(env.step(env.action_space.sample())[0])
        return np.array(out)

    a, b = episode(3), episode(3)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, episode(4))


def test_bad_actions_raise_and_out_of_range_is_clipped():
    env = gym.make("CiliaBot-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(8))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full(9, np.nan))
    _, _, _, _, info = env.step(np.full(9, 3.0))
    assert info["action_clipped"] == 9
    with pytest.raises(ValueError, match="action_mode"):
        gym.make("CiliaBot-v0", action_mode="torque")
    with pytest.raises(ValueError, match="actuated_legs"):
        gym.make("CiliaBot-v0", actuated_legs=[0, 0])


def test_snapshot_restores_the_episode_exactly():
    env = gym.make("CiliaBot-v0").unwrapped
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(4, 9))
    env.step(actions[0])
    snapshot = env.get_state()
    first = [env.step(a)[0] for a in actions[1:]]
    env.reset(options=snapshot)
    second = [env.step(a)[0] for a in actions[1:]]
    assert np.array_equal(np.array(first), np.array(second))


def test_thesis_policy_in_rate_mode_reproduces_the_thesis_run():
    seconds = 5.0
    env = gym.make("CiliaBotRate-v0", reset_noise_scale=0.0)
    policy = ThesisPolicy(env)
    obs, _ = env.reset(seed=0)
    for _ in range(int(round(seconds / 0.05))):
        action, _ = policy.predict(obs)
        obs, reward, terminated, truncated, info = env.step(action)
    standalone = simulate("thesis", t_final=seconds, dt_out=seconds)
    body = standalone.diagnostics()["body"][-1]
    distance = standalone.summary()["distance_travelled"]
    assert distance > 1.0
    # the env restarts the integrator every control step; both runs are within tolerance
    assert abs(info["y_position"] - body[1]) < 1e-3 * distance
    assert abs(info["x_position"] - body[0]) < 1e-3 * distance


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


def test_rgb_render_returns_a_frame():
    env = gym.make("CiliaBot-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3 and frame.shape[0] > 100
    assert frame.std() > 0
    env.close()
