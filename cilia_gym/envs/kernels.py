"""One control step of CiliaBot as numba kernels: actuation from the action, integration,
observation, reward terms, actuation work and health, for one robot or a batch.

Plain functions on arrays (the Gymnasium classes in :mod:`cilia_gym.envs.ciliabot` and
:mod:`cilia_gym.envs.vector` only orchestrate). :func:`step_robot` is the single env's
step (:func:`step_one` calls it from Python); :func:`step_batch` runs it for K robots with
``prange`` (each robot with its own integrator step size and contact set), so a robot of a
batch follows exactly the trajectory of a single env with the same state and actions.
They write their arrays into arrays from Python (:func:`empty_step_arrays`,
:func:`empty_batch`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from ..physics.actuation import basal_angle_rate
from ..physics.body import body_point
from ..physics.contact import penetration
from ..physics.filament import internal_shear_power
from ..physics.inextensibility import inextensibility_measure, local_stretch
from ..radau import OK, integrate
from ..system import Inputs, contact_flags

MOMENT, SHEAR, RATE = 0, 1, 2  # ControlLayout.action_mode
HEALTHY, FLIPPED, CRUSHED, OVERSTRETCHED = 0, 1, 2, 3  # StepOutcome.health
HEALTH_TEXT = {
    FLIPPED: "body flipped",
    CRUSHED: "body crushed into the terrain",
    OVERSTRETCHED: "leg stretched beyond max_leg_stretch: the model left its valid range",
}
STATS_FIELDS = 11  # RadauStats as an int row


class ControlLayout(NamedTuple):
    """Everything about the env's control step that does not change during an episode."""

    action_mode: int  # MOMENT, SHEAR or RATE
    actuated: np.ndarray  # (k,) int64 leg indices
    action_scale: float  # max_moment [N m], max_shear [N/m] or max_rate [rad/s]
    shear_basis: np.ndarray  # (shear_nodes, E, Q): F(s) of a unit density at each control point
    control_dt: float
    sample_offsets: np.ndarray  # (S,) times of the work samples after the step's start, 0 .. control_dt
    forward_reward_weight: float
    ctrl_cost_weight: float
    include_tips: bool
    include_contacts: bool
    observation_low: np.ndarray
    observation_high: np.ndarray
    terrain_x: float
    max_body_penetration: float
    max_leg_stretch: float
    stretch_samples: np.ndarray  # (S, 4) Hermite slope shape functions at sample points of an element


class StepOutcome(NamedTuple):
    """What one control step returns."""

    status: int  # the integrator's (cilia_gym.radau OK, ...); the other fields are then those of y
    t: float
    y: np.ndarray
    h_abs: float
    clipped: int  # action entries outside [-1, 1] (clipped before use)
    observation: np.ndarray  # float64, clipped into the bounds
    reward: float
    forward_velocity: float
    work: float  # positive work of the actuators over the step [J]
    body_q: np.ndarray  # (3,)
    basal_angles: np.ndarray  # (N,)
    phase_lags_deg: np.ndarray  # (N - 1,) psi_i - psi_{i+1} wrapped to [-180, 180)
    tip_contact: np.ndarray  # (N,) int8
    max_abs_V: float
    max_stretch: float
    health: int  # HEALTHY, FLIPPED, CRUSHED or OVERSTRETCHED


@njit(cache=True)
def control_inputs(base_inputs, layout, action):
    """The integrator's inputs for an action in [-1, 1] (zero-order hold over the step)."""
    legs = base_inputs.base_moment.shape[0]
    base_moment = base_inputs.base_moment
    rate_target = base_inputs.rate_target
    shear_resultant = base_inputs.shear_resultant
    if layout.action_mode == MOMENT:
        base_moment = np.zeros(legs)
        for i in range(layout.actuated.shape[0]):
            base_moment[layout.actuated[i]] = action[i] * layout.action_scale
    elif layout.action_mode == RATE:
        rate_target = np.zeros(legs)
        for i in range(layout.actuated.shape[0]):
            rate_target[layout.actuated[i]] = action[i] * layout.action_scale
    else:
        shear_resultant = np.zeros_like(base_inputs.shear_resultant)
        nodes = layout.shear_basis.shape[0]
        for i in range(layout.actuated.shape[0]):
            leg = layout.actuated[i]
            for c in range(nodes):
                value = action[i * nodes + c] * layout.action_scale
                shear_resultant[leg] += value * layout.shear_basis[c]
    return Inputs(base_moment, rate_target, base_inputs.rate_gain, shear_resultant)


@njit(cache=True)
def actuation_power(model, inputs, action_mode, y):
    """Positive mechanical power of the actuators at one state [W], leg by leg:
    base moments max(M0 (psidot(0) - thetadot), 0) (the relative rate when the motor sits in
    the body, ``reaction_on_body``; Eqs. 3.21, 3.25), internal shear max(a int F kappadot ds, 0)
    (Eq. 3.13). The env's legs have free bases, so each leg's unknowns are a slice of y."""
    free, body, nq = model.free_unknowns, model.body_unknowns, model.position_unknowns
    body_rate = 0.0
    if body == 3 and model.reaction_on_body:
        body_rate = y[2 * nq - 1]
    power = 0.0
    for k in range(model.legs):
        q = y[k * free:(k + 1) * free]
        v = y[nq + k * free:nq + (k + 1) * free]
        if action_mode == SHEAR:
            power += max(0.0, internal_shear_power(q, v, model.x_dofs, model.y_dofs, model.qp_weight, model.dphi,
                                                   model.ddphi, inputs.shear_resultant[k], model.filament_spacing))
        else:
            rate = basal_angle_rate(q, v)
            if action_mode == MOMENT:
                moment = inputs.base_moment[k]
            else:
                moment = inputs.rate_gain[k] * (inputs.rate_target[k] - rate)
            power += max(0.0, moment * (rate - body_rate))
    return power


@njit(cache=True)
def observe(model, layout, y, observation, basal_angles, tip_contact):
    """Fill the observation (layout: see CiliaBotEnv), the basal angles and contact flags."""
    free, nq = model.free_unknowns, model.position_unknowns
    legs = model.legs
    f0 = model.first_dof
    flags = contact_flags(model, y)
    for k in range(legs):
        o = k * free - f0
        xs = y[o + 1]
        ys = y[o + 3]
        psi = np.arctan2(ys, xs)
        basal_angles[k] = psi
        observation[k] = np.cos(psi)
        observation[legs + k] = np.sin(psi)
        observation[2 * legs + k] = basal_angle_rate(y[o:o + 4], y[nq + o:nq + o + 4])  # free bases: o >= 0
        tip_contact[k] = flags[k]
    i = 3 * legs
    b = legs * free
    observation[i] = y[b] - layout.terrain_x
    observation[i + 1] = y[b + 2]
    for a in range(3):
        observation[i + 2 + a] = y[nq + b + a]
    i += 5
    tip = model.leg_unknowns - 4
    if layout.include_tips:
        for k in range(legs):
            observation[i + k] = layout.terrain_x - y[k * free - f0 + tip]
        i += legs
    if layout.include_contacts:
        for k in range(legs):
            observation[i + k] = flags[k]
    for j in range(observation.shape[0]):
        observation[j] = min(max(observation[j], layout.observation_low[j]), layout.observation_high[j])


@njit(cache=True)
def leg_measures(model, layout, y):
    """(max |V| over legs (Eq. 3.40), max local stretch | |r'| - 1 | over legs and s)."""
    free = model.free_unknowns
    m = model.leg_unknowns
    q = np.empty(m)
    worst_v = 0.0
    worst_stretch = 0.0
    for k in range(model.legs):
        for d in range(m):
            q[d] = model.clamped_q[k, d] if d < model.first_dof else y[k * free + d - model.first_dof]
        worst_v = max(worst_v, abs(inextensibility_measure(q, model.x_dofs, model.y_dofs, model.qp_weight, model.dphi)))
        worst_stretch = max(worst_stretch, local_stretch(q, model.x_dofs, model.y_dofs, layout.stretch_samples))
    return worst_v, worst_stretch


@njit(cache=True)
def body_health(model, layout, y, max_stretch):
    free, body = model.free_unknowns, model.body_unknowns
    if body == 3:
        body_q = y[model.legs * free:model.legs * free + 3]
        if abs(body_q[2]) > np.pi / 2:
            return FLIPPED
        for c in range(2):
            px, py, _, _ = body_point(body_q, model.contact_point_offsets[c, 0], model.contact_point_offsets[c, 1])
            depth, _, _ = penetration(px, py, np.array([layout.terrain_x]))
            if depth > layout.max_body_penetration:
                return CRUSHED
    if max_stretch > layout.max_leg_stretch:
        return OVERSTRETCHED
    return HEALTHY


@njit(cache=True)
def clipped_action(action):
    """(the action clipped into [-1, 1], the number of entries that were outside)."""
    clipped = np.empty_like(action)
    count = 0
    for i in range(action.shape[0]):
        clipped[i] = min(max(action[i], -1.0), 1.0)
        if clipped[i] != action[i]:
            count += 1
    return clipped, count


@njit(cache=True)
def phase_lags_deg(basal_angles):
    """Neighbour phase lags psi_i - psi_{i+1} [deg], wrapped to [-180, 180) (as
    :func:`cilia_gym.simulate.neighbour_phase_lags`)."""
    lags = np.empty(basal_angles.shape[0] - 1)
    for k in range(lags.shape[0]):
        lags[k] = (np.degrees(basal_angles[k] - basal_angles[k + 1]) + 180.0) % 360.0 - 180.0
    return lags


@njit(cache=True)
def step_robot(model, base_inputs, layout, options, t, y, h_abs, action, stats):
    """One control step of one robot from (t, y) with the integrator's proposed step size
    ``h_abs``: a :class:`StepOutcome`. ``action`` (finite, checked by the caller) is
    clipped into [-1, 1]; the step's RadauStats are added into ``stats``
    ((STATS_FIELDS,) int64, e.g. the episode's counts)."""
    action, clipped = clipped_action(action)
    inputs = control_inputs(base_inputs, layout, action)
    free, body = model.free_unknowns, model.body_unknowns
    samples = t + layout.sample_offsets
    samples[-1] = t + layout.control_dt
    progress = np.zeros(1)
    result = integrate(model, inputs, t, y, t + layout.control_dt, samples, options, h_abs, progress)
    for i in range(len(result.stats)):
        stats[i] += result.stats[i]
    legs = model.legs
    observation = np.zeros(layout.observation_low.shape[0])
    basal_angles = np.zeros(legs)
    tip_contact = np.zeros(legs, dtype=np.int8)
    body_q = np.zeros(3)
    y_end = result.y
    if result.status != OK:
        y_end = y  # the last finite state: the step's start
    observe(model, layout, y_end, observation, basal_angles, tip_contact)
    lags = phase_lags_deg(basal_angles)
    max_abs_v, max_stretch = leg_measures(model, layout, y_end)
    if body == 3:
        for a in range(3):
            body_q[a] = y_end[legs * free + a]
    if result.status != OK:
        return StepOutcome(result.status, result.t, y, result.h_abs, clipped, observation, 0.0, 0.0, 0.0, body_q,
                           basal_angles, lags, tip_contact, max_abs_v, max_stretch, HEALTHY)
    # trapezoidal rule over the dense-output samples
    work = 0.0
    previous = actuation_power(model, inputs, layout.action_mode, result.outputs[0])
    for s in range(1, samples.shape[0]):
        current = actuation_power(model, inputs, layout.action_mode, result.outputs[s])
        work += 0.5 * (samples[s] - samples[s - 1]) * (previous + current)
        previous = current
    forward_velocity = 0.0
    if body == 3:
        forward_velocity = (y_end[legs * free + 1] - y[legs * free + 1]) / layout.control_dt
    reward = (layout.forward_reward_weight * forward_velocity
              - layout.ctrl_cost_weight * work / layout.control_dt)
    health = body_health(model, layout, y_end, max_stretch)
    if health != HEALTHY:
        reward = 0.0  # a step that leaves the valid range earns nothing (no reward to hack)
    return StepOutcome(OK, result.t, y_end, result.h_abs, clipped, observation, reward, forward_velocity, work, body_q,
                       basal_angles, lags, tip_contact, max_abs_v, max_stretch, health)


class BatchOutcome(NamedTuple):
    """:class:`StepOutcome` of K robots, one row each (scalars as (K,) arrays), and each
    robot's RadauStats of the step as a (K, STATS_FIELDS) row."""

    status: np.ndarray
    t: np.ndarray
    y: np.ndarray
    h_abs: np.ndarray
    stats: np.ndarray
    clipped: np.ndarray
    observation: np.ndarray
    reward: np.ndarray
    forward_velocity: np.ndarray
    work: np.ndarray
    body_q: np.ndarray
    basal_angles: np.ndarray
    phase_lags_deg: np.ndarray
    tip_contact: np.ndarray
    max_abs_V: np.ndarray
    max_stretch: np.ndarray
    health: np.ndarray


def empty_batch(count: int, state_size: int, observation_size: int, legs: int) -> BatchOutcome:
    """A :class:`BatchOutcome` of ``count`` rows for a step kernel to fill. The step kernels
    write into arrays from Python instead of returning new ones: numba boxes a returned
    array with a call into Python code, and a Ctrl-C (KeyboardInterrupt) that lands there
    crashes the process (:func:`cilia_gym.system.integrate_robot` says how)."""
    return BatchOutcome(
        np.zeros(count, dtype=np.int64), np.zeros(count), np.zeros((count, state_size)), np.zeros(count),
        np.zeros((count, STATS_FIELDS), dtype=np.int64), np.zeros(count, dtype=np.int64),
        np.zeros((count, observation_size)), np.zeros(count), np.zeros(count), np.zeros(count), np.zeros((count, 3)),
        np.zeros((count, legs)), np.zeros((count, legs - 1)), np.zeros((count, legs), dtype=np.int8),
        np.zeros(count), np.zeros(count), np.zeros(count, dtype=np.int64),
    )


@njit(cache=True)
def store_outcome(batch, r, outcome):
    """Write one robot's :class:`StepOutcome` into row ``r`` of ``batch``."""
    batch.status[r] = outcome.status
    batch.t[r] = outcome.t
    batch.y[r, :] = outcome.y
    batch.h_abs[r] = outcome.h_abs
    batch.clipped[r] = outcome.clipped
    batch.observation[r, :] = outcome.observation
    batch.reward[r] = outcome.reward
    batch.forward_velocity[r] = outcome.forward_velocity
    batch.work[r] = outcome.work
    batch.body_q[r, :] = outcome.body_q
    batch.basal_angles[r, :] = outcome.basal_angles
    batch.phase_lags_deg[r, :] = outcome.phase_lags_deg
    batch.tip_contact[r, :] = outcome.tip_contact
    batch.max_abs_V[r] = outcome.max_abs_V
    batch.max_stretch[r] = outcome.max_stretch
    batch.health[r] = outcome.health


class StepArrays(NamedTuple):
    """The arrays of a :class:`StepOutcome`, for :func:`step_one` to fill."""

    y: np.ndarray
    observation: np.ndarray
    body_q: np.ndarray
    basal_angles: np.ndarray
    phase_lags_deg: np.ndarray
    tip_contact: np.ndarray


def empty_step_arrays(state_size: int, observation_size: int, legs: int) -> StepArrays:
    """:class:`StepArrays` for :func:`step_one` (see :func:`empty_batch` for why)."""
    return StepArrays(np.zeros(state_size), np.zeros(observation_size), np.zeros(3), np.zeros(legs),
                      np.zeros(legs - 1), np.zeros(legs, dtype=np.int8))


@njit(cache=True)
def step_one(model, base_inputs, layout, options, t, y, h_abs, action, stats, arrays):
    """:func:`step_robot` of the single env: the outcome's arrays into ``arrays``
    (:class:`StepArrays`), its numbers returned (status, t, h_abs, clipped, reward,
    forward_velocity, work, max_abs_V, max_stretch, health); the step's RadauStats are added
    into ``stats``."""
    outcome = step_robot(model, base_inputs, layout, options, t, y, h_abs, action, stats)
    arrays.y[:] = outcome.y
    arrays.observation[:] = outcome.observation
    arrays.body_q[:] = outcome.body_q
    arrays.basal_angles[:] = outcome.basal_angles
    arrays.phase_lags_deg[:] = outcome.phase_lags_deg
    arrays.tip_contact[:] = outcome.tip_contact
    return (outcome.status, outcome.t, outcome.h_abs, outcome.clipped, outcome.reward, outcome.forward_velocity,
            outcome.work, outcome.max_abs_V, outcome.max_stretch, outcome.health)


def step_outcome(numbers: tuple, arrays: StepArrays) -> StepOutcome:
    """The :class:`StepOutcome` of :func:`step_one`'s numbers and a copy of its arrays."""
    status, t, h_abs, clipped, reward, forward_velocity, work, max_abs_v, max_stretch, health = numbers
    y, observation, body_q, basal_angles, phase_lags_deg, tip_contact = (array.copy() for array in arrays)
    return StepOutcome(status, t, y, h_abs, clipped, observation, reward, forward_velocity, work, body_q, basal_angles,
                       phase_lags_deg, tip_contact, max_abs_v, max_stretch, health)


@njit(cache=True, parallel=True)
def step_batch(model, base_inputs, layout, options, t, y, h_abs, actions, batch):
    """:func:`step_robot` for K robots (rows of ``t``, ``y``, ``h_abs``, ``actions``), in
    parallel over the cores, into the rows of ``batch`` (:func:`empty_batch`); each robot's
    RadauStats of the step go into its row of ``batch.stats``."""
    for r in prange(t.shape[0]):
        store_outcome(batch, r, step_robot(model, base_inputs, layout, options, t[r], y[r], h_abs[r], actions[r],
                                           batch.stats[r]))


@njit(cache=True)
def observe_state(model, layout, y):
    """(observation, basal angles, phase lags, contact flags, max |V|, max stretch) of a
    state (reset)."""
    observation = np.zeros(layout.observation_low.shape[0])
    basal_angles = np.zeros(model.legs)
    tip_contact = np.zeros(model.legs, dtype=np.int8)
    observe(model, layout, y, observation, basal_angles, tip_contact)
    max_abs_v, max_stretch = leg_measures(model, layout, y)
    return observation, basal_angles, phase_lags_deg(basal_angles), tip_contact, max_abs_v, max_stretch


__all__ = ["ControlLayout", "StepOutcome", "BatchOutcome", "StepArrays", "step_robot", "empty_batch",
           "empty_step_arrays", "step_one", "step_outcome", "step_batch", "observe_state", "MOMENT", "SHEAR", "RATE",
           "HEALTH_TEXT"]
