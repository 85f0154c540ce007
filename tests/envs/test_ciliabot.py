"""CiliaBot-v0/-v1 and their variants: API conformance, determinism, errors, reference policy."""

import warnings

import gymnasium as gym
import numpy as np
import pytest

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import ThesisPolicy
from cilia_gym.simulate import simulate

# the -v0 ids (kept for the committed models) run in the slow tier only
VARIANTS = [pytest.param(f"{name}-v{version}", marks=pytest.mark.slow if version == 0 else ())
            for version in (0, 1) for name in ("CiliaBot", "CiliaBotReduced", "CiliaBotRate", "CiliaBotShear")]


@pytest.mark.parametrize("env_id", VARIANTS)
def test_variant_steps_and_checkers_pass(env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checkers must pass without warnings
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs) and info
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs) and np.isfinite(reward)
    for key in ("reward_forward", "reward_ctrl", "distance_travelled", "actuation_work", "tip_contact",
                "phase_lags_deg", "max_abs_V", "max_local_stretch", "solver_steps"):
        assert key in info
    # v0 kept its registry time limit; v1 ends its episodes itself (episode_seconds)
    assert env.spec.max_episode_steps == (400 if env_id.endswith("-v0") else None)
    assert env.unwrapped.metadata["render_fps"] == 20


@pytest.mark.slow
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
    with pytest.raises(ValueError, match="velocity_error_time"):
        gym.make("CiliaBot-v0", velocity_error_time=-1.0)


@pytest.mark.slow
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


def test_rgb_render_returns_a_frame():
    env = gym.make("CiliaBot-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3 and frame.shape[0] > 100
    assert frame.std() > 0
    env.close()


def test_human_render_draws_and_returns_none():
    env = gym.make("CiliaBot-v0", render_mode="human")
    env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # Agg (no display here) "cannot be shown"
        assert env.render() is None
    figure = env.unwrapped._figure
    assert figure is not None and len(figure.axes[0].lines) > 0
    env.close()
    assert env.unwrapped._figure is None


def test_record_video_writes_an_mp4(tmp_path):
    from gymnasium.wrappers import RecordVideo

    env = gym.make("CiliaBot-v0", render_mode="rgb_array", episode_seconds=0.25)
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda episode: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(9, dtype=np.float32))
        done = terminated or truncated
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_async_vector_env_matches_single_envs():
    actions = np.random.default_rng(3).uniform(-1, 1, size=(3, 2, 1)).astype(np.float32)
    vec = gym.make_vec("CiliaBotReduced-v0", num_envs=2, vectorization_mode="async", actuated_legs=1)
    obs, _ = vec.reset(seed=[5, 6])
    vec_obs = [obs]
    for action in actions:
        obs, reward, *_ = vec.step(action)
        assert np.all(np.isfinite(reward))
        vec_obs.append(obs)
    vec.close()
    for index, seed in enumerate((5, 6)):
        env = gym.make("CiliaBotReduced-v0", actuated_legs=1)
        single = [env.reset(seed=seed)[0]] + [env.step(action[index])[0] for action in actions]
        np.testing.assert_array_equal(np.array(single), np.array(vec_obs)[:, index])  # bit-identical across processes


@pytest.mark.slow
def test_sb3_subproc_vec_env_steps():
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # SubprocVecEnv starts its workers by forkserver: the "cilia_gym:" prefix imports the
    # package (and so registers the ids) in each worker
    vec = make_vec_env("cilia_gym:CiliaBotRate-v0", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv)
    obs = vec.reset()
    assert obs.shape == (2, vec.observation_space.shape[0])
    for _ in range(2):
        obs, rewards, dones, infos = vec.step(np.full((2, 9), -0.5, dtype=np.float32))
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(rewards)) and "distance_travelled" in infos[0]
    vec.close()


def test_config_overrides_name_a_variant_of_the_robot():
    env = gym.make("CiliaBotRate-v0", config_overrides={"springs.alpha": 50.0, "springs.beta": 5000.0}).unwrapped
    assert (env.scene.config.springs.alpha, env.scene.config.springs.beta) == (50.0, 5000.0)
    assert env.scene.config.robot.legs == 9  # the rest is still the thesis robot
    with pytest.raises(ValueError, match="springs.alphaa"):
        gym.make("CiliaBotRate-v0", config_overrides={"springs.alphaa": 50.0})


def test_v1_ends_its_episode_after_episode_seconds_at_any_control_dt():
    env = gym.make("CiliaBotRate-v1", control_dt=0.25, episode_seconds=1.0)
    env.reset(seed=0)
    ends = [env.step(np.zeros(9, dtype=np.float32))[3] for _ in range(4)]
    assert ends == [False, False, False, True]
    env = gym.make("CiliaBotRate-v1", control_dt=0.25, episode_seconds=1.0)
    env.reset(seed=0)
    for _ in range(4):
        *_, truncated, info = env.step(np.zeros(9, dtype=np.float32))
    assert info["termination_reason"] == "time limit" and info["time"] == pytest.approx(1.0)


def test_an_overstretched_leg_ends_the_episode_without_reward():
    env = gym.make("CiliaBot-v1", max_leg_stretch=1e-9)
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(np.ones(9, dtype=np.float32))
    assert terminated and not truncated and reward == 0.0
    assert info["max_local_stretch"] > 1e-9 and "stretched" in info["termination_reason"]


@pytest.mark.parametrize("kwargs, message", [
    ({"max_moment": float("nan")}, "max_moment: expected a finite"),
    ({"max_moment": -5.0}, "max_moment: expected a value > 0"),
    ({"work_samples": 0}, "work_samples: expected an int >= 2"),
    ({"shear_nodes": 2.5}, "shear_nodes"),
    ({"reset_noise_scale": float("nan")}, "reset_noise_scale"),
    ({"control_dt": 0.0}, "control_dt"),
    ({"episode_seconds": 0.01}, "episode_seconds"),
    ({"rtol": 2.0}, "rtol"),
    ({"max_leg_stretch": 0.0}, "max_leg_stretch"),
    ({"internal_damping": -1.0}, "internal_damping"),
    ({"reaction_on_body": "yes"}, "reaction_on_body"),
    ({"penalty_mode": "elastic"}, "penalty.mode"),
    ({"actuated_legs": [[0, 1]]}, "actuated_legs"),
])
def test_bad_kwargs_fail_at_construction_with_the_name_and_the_expectation(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make("CiliaBot-v1", **kwargs)


def test_bad_reset_options_are_named():
    env = gym.make("CiliaBot-v1")
    for options, message in [({"state": {}}, "options\\['state'\\]"), ({"stat": 1}, "options: expected"),
                             ({"state": np.zeros(366), "time": float("nan")}, "options\\['time'\\]")]:
        with pytest.raises(ValueError, match=message):
            env.reset(options=options)


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_copies_keep_the_episode(how):
    import copy
    import pickle

    env = gym.make("CiliaBot-v1").unwrapped
    env.reset(seed=2)
    env.step(np.full(9, 0.5))
    clone = copy.deepcopy(env) if how == "deepcopy" else pickle.loads(pickle.dumps(env))
    assert clone.get_state()["time"] == env.get_state()["time"] == pytest.approx(0.05)
    action = np.linspace(-1, 1, 9)
    np.testing.assert_array_equal(env.step(action)[0], clone.step(action)[0])
    # the generator is copied too: the next reset draws the same noise
    np.testing.assert_array_equal(env.reset()[0], clone.reset()[0])


@pytest.mark.slow
def test_ctrl_c_during_a_step_raises_keyboard_interrupt_and_keeps_the_episode(run_interrupted):
    result = run_interrupted("""
        import gymnasium as gym, cilia_gym
        env = gym.make("CiliaBotRate-v2")
        env.reset(seed=0)
        env.action_space.seed(0)
        def step():
            if any(env.step(env.action_space.sample())[2:4]):
                env.reset()
    """)
    assert result.returncode == 0, result.stdout + result.stderr[-2000:]
    assert "interrupted after" in result.stdout and "stepped again" in result.stdout
