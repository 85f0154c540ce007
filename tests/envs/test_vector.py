"""The native vector env (envs/vector.py) and its SB3 adapter against single envs."""

import gymnasium as gym
import numpy as np
import pytest

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.envs import CiliaBotVecEnv, CiliaBotVectorEnv


def make(num_envs, **kwargs):
    return gym.make_vec("CiliaBot-v1", num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)


def test_make_vec_builds_the_native_vector_env_with_batched_spaces():
    vec = make(3)
    assert isinstance(vec.unwrapped, CiliaBotVectorEnv)
    assert vec.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    obs, info = vec.reset(seed=0)
    assert obs.shape == (3, 32) and vec.observation_space.contains(obs)
    obs, rewards, terminated, truncated, info = vec.step(vec.action_space.sample())
    assert vec.observation_space.contains(obs) and rewards.shape == (3,) and np.all(np.isfinite(rewards))
    assert info["distance_travelled"].shape == (3,) and info["_distance_travelled"].all()
    assert info["tip_contact"].shape == (3, 9) and info["phase_lags_deg"].shape == (3, 8)


def test_each_robot_follows_the_single_env_with_its_seed_across_an_autoreset():
    """Robot i of a batch reset with seed s is bit-identical to a single env reset with
    seed s + i, also after its episode ended and was reset inside the step."""
    kwargs = {"episode_seconds": 0.1, "max_moment": 20.0}
    actions = np.random.default_rng(4).uniform(-1, 1, size=(5, 3, 9))
    vec = make(3, **kwargs)
    obs, _ = vec.reset(seed=7)
    batch_obs, final_obs, rewards = [obs], {}, []
    for k, action in enumerate(actions):
        obs, reward, terminated, truncated, info = vec.step(action)
        batch_obs.append(obs)
        rewards.append(reward)
        if "final_obs" in info:
            final_obs[k] = info["final_obs"]
            assert list(info["final_info"]["termination_reason"][info["_final_info"]]) == ["time limit"] * 3
    assert sorted(final_obs) == [1, 3]  # 2 steps per episode
    for i in range(3):
        env = gym.make("CiliaBot-v1", **kwargs)
        single = [env.reset(seed=7 + i)[0]]
        for k, action in enumerate(actions):
            obs, reward, terminated, truncated, _ = env.step(action[i])
            assert reward == rewards[k][i]
            if terminated or truncated:
                np.testing.assert_array_equal(obs, final_obs[k][i])
                obs, _ = env.reset()
            single.append(obs)
        np.testing.assert_array_equal(np.array(single), np.array(batch_obs)[:, i])


def test_next_step_autoreset_returns_the_last_observation_then_resets_on_the_next_step():
    """autoreset_mode="next_step": the step that ends an episode returns its last observation
    (the same-step mode's final_obs); the next step ignores the action and returns the
    first observation of the new episode (the same-step mode's observation of the ending
    step) with reward 0; then both modes step the same robots with the same actions."""
    kwargs = {"episode_seconds": 0.1, "max_moment": 20.0}
    actions = np.random.default_rng(4).uniform(-1, 1, size=(4, 2, 9))
    same, nxt = make(2, **kwargs), make(2, autoreset_mode="next_step", **kwargs)
    assert nxt.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    np.testing.assert_array_equal(same.reset(seed=3)[0], nxt.reset(seed=3)[0])
    same_steps = [same.step(a) for a in actions[:3]]
    next_steps = [nxt.step(a) for a in actions[:2]]
    next_steps.append(nxt.step(np.full((2, 9), 1.0)))  # ignored: both robots reset
    next_steps.append(nxt.step(actions[2]))
    for k in range(2):
        np.testing.assert_array_equal(next_steps[k][1], same_steps[k][1])
    assert next_steps[1][3].all() and "final_obs" not in next_steps[1][4]
    np.testing.assert_array_equal(next_steps[1][0], np.stack(same_steps[1][4]["final_obs"]))
    obs, reward, terminated, truncated, info = next_steps[2]
    np.testing.assert_array_equal(obs, same_steps[1][0])  # the new episodes' first observations
    assert np.all(reward == 0.0) and not terminated.any() and not truncated.any()
    assert np.all(info["distance_travelled"] == 0.0)
    np.testing.assert_array_equal(next_steps[3][0], same_steps[2][0])
    np.testing.assert_array_equal(next_steps[3][1], same_steps[2][1])


def test_bad_autoreset_mode_raises():
    with pytest.raises(ValueError, match="autoreset_mode"):
        make(2, autoreset_mode="disabled")


def test_bad_batched_actions_raise():
    vec = make(2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 9)))
    with pytest.raises(ValueError, match="finite"):
        vec.step(np.full((2, 9), np.nan))
    with pytest.raises(ValueError, match="num_envs"):
        make(0)


def test_sb3_adapter_trains_ppo_for_a_few_updates():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    venv = VecMonitor(CiliaBotVecEnv("CiliaBotRate-v1", num_envs=2, episode_seconds=0.2))
    venv.seed(0)
    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=8, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=32)
    assert model.num_timesteps == 32
    obs = venv.reset()
    obs, rewards, dones, infos = venv.step(model.predict(obs, deterministic=True)[0])
    assert obs.shape == (2, 32) and np.all(np.isfinite(rewards)) and "distance_travelled" in infos[0]
    for _ in range(3):
        obs, rewards, dones, infos = venv.step(model.predict(obs)[0])
    assert dones.all() and infos[0]["terminal_observation"].shape == (32,) and "episode" in infos[0]
    with pytest.raises(ValueError, match="env_id"):
        CiliaBotVecEnv("CiliaBot-v0")


@pytest.mark.slow
def test_ctrl_c_during_a_batched_step_raises_keyboard_interrupt_and_keeps_the_robots(run_interrupted):
    result = run_interrupted("""
        import gymnasium as gym, cilia_gym
        vec = gym.make_vec("CiliaBotRate-v2", num_envs=2, vectorization_mode="vector_entry_point")
        vec.reset(seed=0)
        vec.action_space.seed(0)
        def step():
            vec.step(vec.action_space.sample())
    """)
    assert result.returncode == 0, result.stdout + result.stderr[-2000:]
    assert "interrupted after" in result.stdout and "stepped again" in result.stdout
