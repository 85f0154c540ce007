"""The env's step kernels (envs/kernels.py): against independent numpy formulas, and
loaded from numba's cache by a new process."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.envs.kernels import actuation_power, clipped_action, control_inputs, observe_state, phase_lags_deg
from cilia_gym.scene import basal_angles, basal_rates, tip_positions
from cilia_gym.simulate import neighbour_phase_lags


def moving_env(env_id, **kwargs):
    env = gym.make(env_id, **kwargs).unwrapped
    env.reset(seed=3)
    rng = np.random.default_rng(3)
    for _ in range(3):
        env.step(rng.uniform(-1, 1, env.action_space.shape))
    return env, env.get_state()["state"], rng.uniform(-1, 1, env.action_space.shape)


@pytest.mark.parametrize("reaction", [False, True])
def test_moment_power_is_the_positive_part_of_moment_times_relative_rate(reaction):
    env, y, action = moving_env("CiliaBot-v1", reaction_on_body=reaction)
    inputs = control_inputs(env._base_inputs, env.layout, action)
    np.testing.assert_array_equal(inputs.base_moment, action * env.max_moment)
    q_legs, v_legs, _, body_v = env.scene.legs_state(y)
    relative = basal_rates(q_legs, v_legs) - (body_v[2] if reaction else 0.0)
    expected = np.sum(np.maximum(inputs.base_moment * relative, 0.0))
    assert expected > 0
    assert actuation_power(env.scene.model, inputs, env.layout.action_mode, y) == pytest.approx(expected, rel=1e-12)


def test_rate_power_uses_the_p_law_moment():
    env, y, action = moving_env("CiliaBotRate-v1", reaction_on_body=False)
    inputs = control_inputs(env._base_inputs, env.layout, action)
    q_legs, v_legs, _, _ = env.scene.legs_state(y)
    rate = basal_rates(q_legs, v_legs)
    moment = inputs.rate_gain * (action * env.max_rate - rate)
    expected = np.sum(np.maximum(moment * rate, 0.0))
    assert actuation_power(env.scene.model, inputs, env.layout.action_mode, y) == pytest.approx(expected, rel=1e-12)


def test_shear_power_is_a_int_f_kappadot_per_leg():
    env, y, action = moving_env("CiliaBotShear-v1")
    inputs = control_inputs(env._base_inputs, env.layout, action)
    mesh = env.scene.mesh
    values = action.reshape(9, env.shear_nodes) * env.max_shear
    np.testing.assert_allclose(inputs.shear_resultant, np.tensordot(values, env.layout.shear_basis, axes=1),
                               rtol=1e-12, atol=1e-12)
    q_legs, v_legs, _, _ = env.scene.legs_state(y)
    expected = 0.0
    for k in range(9):
        q, v = q_legs[k], v_legs[k]
        xs, ys = q[mesh.x_dofs] @ mesh.dphi.T, q[mesh.y_dofs] @ mesh.dphi.T
        xc, yc = q[mesh.x_dofs] @ mesh.ddphi.T, q[mesh.y_dofs] @ mesh.ddphi.T
        xsd, ysd = v[mesh.x_dofs] @ mesh.dphi.T, v[mesh.y_dofs] @ mesh.dphi.T
        xcd, ycd = v[mesh.x_dofs] @ mesh.ddphi.T, v[mesh.y_dofs] @ mesh.ddphi.T
        kappa_rate = xsd * yc + xs * ycd - ysd * xc - ys * xcd
        expected += max(0.0, env.scene.model.filament_spacing
                        * np.sum(inputs.shear_resultant[k] * kappa_rate * mesh.qp_weight))
    assert expected > 0
    assert actuation_power(env.scene.model, inputs, env.layout.action_mode, y) == pytest.approx(expected, rel=1e-10)


def test_the_observation_follows_observation_structure():
    env, y, _ = moving_env("CiliaBot-v1", include_tips=True, include_contacts=True)
    observation, angles, _, contact, _, _ = observe_state(env.scene.model, env.layout, y)
    q_legs, v_legs, body_q, body_v = env.scene.legs_state(y)
    psi = basal_angles(q_legs)
    x_terr = env.scene.config.terrain.x
    expected = np.concatenate([np.cos(psi), np.sin(psi), basal_rates(q_legs, v_legs), [body_q[0] - x_terr],
                               [body_q[2]], body_v, x_terr - tip_positions(q_legs)[:, 0], contact.astype(float)])
    assert observation.size == sum(env.observation_structure.values()) == expected.size
    np.testing.assert_allclose(observation, np.clip(expected, env.layout.observation_low, env.layout.observation_high),
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(angles, psi)


def test_phase_lags_match_the_numpy_helper_and_wrap_into_half_open_range():
    angles = np.array([0.0, -np.pi / 2, 2.5, 0.1, -2.9, 3.0, -3.0])  # lags beyond +-180 deg too
    np.testing.assert_allclose(phase_lags_deg(angles), neighbour_phase_lags(angles), rtol=0, atol=1e-12)
    assert phase_lags_deg(np.array([np.pi, 0.0]))[0] == -180.0  # [-180, 180): +180 wraps to -180
    assert phase_lags_deg(np.array([0.3])).shape == (0,)


def test_clipped_action_clips_into_unit_box_and_counts():
    action = np.array([-3.0, -1.0, 0.5, 1.0, 1.0 + 1e-12])
    clipped, count = clipped_action(action)
    np.testing.assert_array_equal(clipped, [-1.0, -1.0, 0.5, 1.0, 1.0])
    assert count == 2
    np.testing.assert_array_equal(action, [-3.0, -1.0, 0.5, 1.0, 1.0 + 1e-12])  # the caller's array is kept


@pytest.mark.slow
def test_a_new_process_loads_the_integrator_from_the_numba_cache():
    gym.make("CiliaBot-v0").reset(seed=0)  # makes sure this session's kernels are cached
    env = gym.make("CiliaBot-v0")
    env.reset(seed=0)
    env.step(np.zeros(9, dtype=np.float32))
    script = (
        "import gymnasium as gym, numpy as np, cilia_gym\n"
        "from cilia_gym.envs.kernels import step_one\n"
        "env = gym.make('CiliaBot-v0'); env.reset(seed=0); env.step(np.zeros(9, dtype=np.float32))\n"
        "print(sum(step_one.stats.cache_misses.values()), sum(step_one.stats.cache_hits.values()))\n"
    )
    output = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout
    misses, hits = map(int, output.split())
    assert misses == 0 and hits >= 1
