"""CiliaBot-v0: the thesis robot as a Gymnasium environment."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from ..config import SceneConfig, load_config
from ..solver import RadauSolver, SimulationDiverged
from ..scene import Scene, basal_angles, basal_rates, build_scene, inextensibility_measure, tip_positions
from ..simulate import neighbour_phase_lags
from ..system import contact_flags

ACTION_MODES = ("moment", "shear", "rate")
OBS_RATE_BOUND = 100.0  # rad/s or m/s
OBS_LENGTH_BOUND = 20.0  # m


class CiliaBotEnv(gym.Env, EzPickle):
    """A planar robot walking on N flexible, cilia-inspired legs (thesis Ch. 3-4).

    ## Description
    Each leg is an inextensible-by-penalty Euler elastica (cubic-Hermite finite elements),
    mounted on linear springs to its neighbours and to a rigid U-shaped body; leg tips touch
    the terrain X = X_terr through penalty contact with viscous friction. X points down to
    the terrain, the robot walks along +Y. The integrator (Radau IIA, adaptive) takes as many
    internal steps per control step as it needs; the action is held constant over
    ``control_dt`` (zero-order hold).

    ## Action space
    ``Box(-1, 1, (k * per_leg,))`` for the ``k`` actuated legs, scaled to physical units:

    * ``"moment"``: base moments M0_i = action_i * ``max_moment`` [N m] (Eq. 3.25). Legs
      that are not actuated get no moment: they move only through springs, contact, gravity.
    * ``"shear"``: internal shear densities f_i(s) [N/m] at ``shear_nodes`` evenly spaced
      points along each actuated leg (linear interpolation), times ``max_shear`` (Eq. 3.9).
    * ``"rate"``: target basal rates omega_i = action_i * ``max_rate`` [rad/s], tracked by
      the thesis P-law M0 = Kp (omega_i - psidot_i) inside the integrator (continuous time,
      so Kp = 500 is stable at any ``control_dt``).

    Actions outside [-1, 1] are clipped (``info["action_clipped"]`` counts the clipped
    entries); non-finite or wrong-shaped actions raise ``ValueError``.

    ## Observation space
    ``observation_structure`` gives the layout (N legs)::

        basal_cos   N   cos psi_i(0)
        basal_sin   N   sin psi_i(0)
        basal_rate  N   psidot_i(0) [rad/s]
        body_x      1   X_body - X_terr [m] (height above the terrain, negative)
        body_theta  1   theta [rad]
        body_vel    3   (Xdot, Ydot, thetadot) of the body
        (tip_height N   X_terr - X_tip, with include_tips)
        (contact    N   1 if the tip touches, with include_contacts)

    The absolute Y of the body is excluded (as MuJoCo excludes x), so that policies are
    translation invariant. Bounds: +-1 for cos/sin, +-100 for rates and velocities, +-20 m
    for lengths, +-pi for theta; observations are clipped into them.

    ## Rewards
    ``reward = forward_reward_weight * forward_velocity - ctrl_cost_weight * actuation_work / control_dt``
    with forward_velocity = (Y_body(t + dt) - Y_body(t)) / dt and actuation_work the positive
    mechanical work of the actuation over the step (base moments: int max(M0 psidot, 0) dt,
    per leg; shear: int max(a int F kappadot ds, 0) dt), estimated by the trapezoidal rule on
    ``work_samples`` dense-output points. ``info`` holds ``reward_forward``,
    ``reward_ctrl``, ``forward_velocity``, ``actuation_work``, ``distance_travelled``,
    ``tip_contact``, ``phase_lags_deg``, ``max_abs_V``, ``solver_steps``, ``solver_rejected``.

    ## Episode end
    ``terminated`` when the body flips (|theta| > pi/2) or sinks into the terrain deeper
    than ``max_body_penetration``; ``truncated`` at ``episode_seconds`` (the registered
    ``max_episode_steps``) or when the integrator fails: then ``info["termination_reason"]``
    names the failure and the last finite observation is returned with reward 0.

    ## Starting state
    The config's initial state (thesis: Eq. 4.1), with uniform noise of
    ``reset_noise_scale`` on the leg and body velocities from the seeded ``np_random``.

    ## Arguments
    config: scene name, path, dict or SceneConfig (default "thesis"); its controller is
        replaced by the action mode.
    action_mode: "moment", "shear" or "rate".
    actuated_legs: None (all), an int k (k evenly spaced legs) or a sequence of indices.
    control_dt: control period [s] (default 0.05).
    episode_seconds: episode length [s] (default 20).
    max_moment, max_shear, max_rate: action scales (N m, N/m, rad/s).
    shear_nodes: shear values per actuated leg in "shear" mode.
    forward_reward_weight, ctrl_cost_weight: reward weights.
    include_tips, include_contacts: extra observation entries.
    reset_noise_scale: velocity noise at reset.
    rtol, atol: integrator tolerances (defaults from the work-precision study: the thesis
        scene's own tolerance).
    max_body_penetration: depth of the body corner in the terrain that ends the episode [m].
    work_samples: dense-output samples per control step for the work estimate.
    velocity_error_time: a speed-for-accuracy option (default 0 = off): scales the
        integrator's velocity error estimate by h / T (T in s). Step changes of base
        moments or shear excite the highest bending modes of the discretisation
        (thousands of rad/s, almost undamped); without the P-law's damping, resolving
        them costs hundreds of integrator steps per control step. With T = 1 Radau's
        L-stability damps them instead, 5-7x faster under random moments or shear, but
        one env step is then less accurate (``python -m benchmarks.transition_error``,
        random actions, rtol = atol = 1e-2; max body error over 40 steps relative to the
        step's median motion): moments |M0| <= 10 N m 2.8 % with T = 1 against 0.07 %
        with T = 0; shear 14 % against 0.3 %. Rate mode gains nothing from it.
    render_mode: None, "rgb_array" or "human".
    config_overrides: dotted config keys applied to ``config``, e.g.
        ``{"springs.alpha": 50.0}`` (JSON-friendly, so training and evaluation files can
        name a variant of the thesis robot).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 20}

    def __init__(
        self,
        config: str | dict | SceneConfig | None = "thesis",
        action_mode: str = "moment",
        actuated_legs: int | list[int] | None = None,
        control_dt: float = 0.05,
        episode_seconds: float = 20.0,
        max_moment: float = 50.0,
        max_shear: float = 500.0,
        max_rate: float = 1.0,
        shear_nodes: int = 3,
        forward_reward_weight: float = 1.0,
        ctrl_cost_weight: float = 0.0,
        include_tips: bool = False,
        include_contacts: bool = False,
        reset_noise_scale: float = 1e-3,
        rtol: float | None = None,
        atol: float | None = None,
        max_body_penetration: float = 0.2,
        work_samples: int = 5,
        velocity_error_time: float = 0.0,
        render_mode: str | None = None,
        config_overrides: dict[str, Any] | None = None,
    ):
        EzPickle.__init__(
            self, config, action_mode, actuated_legs, control_dt, episode_seconds, max_moment, max_shear,
            max_rate, shear_nodes, forward_reward_weight, ctrl_cost_weight, include_tips, include_contacts,
            reset_noise_scale, rtol, atol, max_body_penetration, work_samples, velocity_error_time, render_mode,
            config_overrides,
        )
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode: expected one of {ACTION_MODES}, got {action_mode!r}")
        if not control_dt > 0 or not episode_seconds >= control_dt:
            raise ValueError(f"control_dt: expected 0 < control_dt <= episode_seconds, got {control_dt}, {episode_seconds}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        base = load_config(config, config_overrides)
        if base.body.mode != "free" or base.leg.base != "springs":
            raise ValueError("config: CiliaBot needs spring-mounted legs and a free body (body.mode: free)")
        self.scene: Scene = build_scene(base.override({"controller.mode": "p_law" if action_mode == "rate" else "none"}))
        legs = self.scene.legs
        self.actuated = _actuated_indices(actuated_legs, legs)
        self.action_mode = action_mode
        self.control_dt = float(control_dt)
        self.episode_seconds = float(episode_seconds)
        self.max_moment, self.max_shear, self.max_rate = float(max_moment), float(max_shear), float(max_rate)
        self.shear_nodes = int(shear_nodes)
        self.forward_reward_weight, self.ctrl_cost_weight = float(forward_reward_weight), float(ctrl_cost_weight)
        self.include_tips, self.include_contacts = bool(include_tips), bool(include_contacts)
        self.reset_noise_scale = float(reset_noise_scale)
        self.rtol = float(rtol if rtol is not None else base.solver.rtol)
        self.atol = float(atol if atol is not None else base.solver.atol)
        self.max_body_penetration = float(max_body_penetration)
        self.work_samples = max(2, int(work_samples))
        if not (np.isfinite(velocity_error_time) and velocity_error_time >= 0.0):
            raise ValueError(f"velocity_error_time: expected a finite value >= 0 (s, 0 = off), got {velocity_error_time}")
        self.velocity_error_time = float(velocity_error_time)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.control_dt))}

        model = self.scene.model._replace(
            has_base_moment=action_mode == "moment",
            has_shear=action_mode == "shear",
            has_rate_control=action_mode == "rate",
        )
        self.scene = Scene(self.scene.config, self.scene.mesh, model, self.scene.inputs, self.scene.y0, self.scene.body)
        gains = np.zeros(legs)
        if action_mode == "rate":
            gains[self.actuated] = base.controller.kp
        self._base_inputs = self.scene.inputs._replace(
            base_moment=np.zeros(legs), rate_gain=gains, rate_target=np.zeros(legs),
            shear_resultant=np.zeros_like(self.scene.inputs.shear_resultant),
        )
        per_leg = self.shear_nodes if action_mode == "shear" else 1
        self.action_space = spaces.Box(-1.0, 1.0, shape=(len(self.actuated) * per_leg,), dtype=np.float32)
        self.observation_structure = {
            "basal_cos": legs, "basal_sin": legs, "basal_rate": legs, "body_x": 1, "body_theta": 1, "body_vel": 3,
            **({"tip_height": legs} if self.include_tips else {}),
            **({"contact": legs} if self.include_contacts else {}),
        }
        bounds = {  # generous physical bounds; observations are clipped into them
            "basal_cos": 1.0, "basal_sin": 1.0, "basal_rate": OBS_RATE_BOUND, "body_x": OBS_LENGTH_BOUND,
            "body_theta": np.pi, "body_vel": OBS_RATE_BOUND, "tip_height": OBS_LENGTH_BOUND, "contact": 1.0,
        }
        high = np.concatenate([np.full(n, bounds[k]) for k, n in self.observation_structure.items()]).astype(np.float32)
        low = -high
        if self.include_contacts:
            low[-legs:] = 0.0
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self._shear_basis = _hat_basis(self.scene.mesh, self.shear_nodes) if action_mode == "shear" else None
        self._solver: RadauSolver | None = None
        self._figure = None

    # -- helpers --------------------------------------------------------------------------
    def _inputs_for(self, action: np.ndarray):
        inputs = self._base_inputs
        if self.action_mode == "moment":
            moment = np.zeros(self.scene.legs)
            moment[self.actuated] = action * self.max_moment
            return inputs._replace(base_moment=moment)
        if self.action_mode == "rate":
            target = np.zeros(self.scene.legs)
            target[self.actuated] = action * self.max_rate
            return inputs._replace(rate_target=target)
        resultant = np.zeros_like(inputs.shear_resultant)
        values = action.reshape(len(self.actuated), self.shear_nodes) * self.max_shear
        for leg, nodal in zip(self.actuated, values):
            resultant[leg] = np.tensordot(nodal, self._shear_basis, axes=1)
        return inputs._replace(shear_resultant=resultant)

    def _observation(self, y: np.ndarray) -> np.ndarray:
        q_legs, v_legs, body_q, body_v = self.scene.legs_state(y)
        psi = basal_angles(q_legs)
        rate = basal_rates(q_legs, v_legs)
        x_terr = self.scene.config.terrain.x
        parts = [np.cos(psi), np.sin(psi), rate, [body_q[0] - x_terr], [body_q[2]], body_v]
        if self.include_tips:
            parts.append(x_terr - tip_positions(q_legs)[:, 0])
        if self.include_contacts:
            parts.append(contact_flags(self.scene.model, y)[: self.scene.legs].astype(float))
        observation = np.concatenate(parts).astype(np.float32)
        return np.clip(observation, self.observation_space.low, self.observation_space.high)

    def _actuation_power(self, y: np.ndarray, inputs) -> float:
        """Positive mechanical power of the actuators at one state [W]."""
        q_legs, v_legs, _, _ = self.scene.legs_state(y)
        if self.action_mode == "shear":
            mesh = self.scene.mesh
            power = 0.0
            for leg in self.actuated:
                q, v = q_legs[leg], v_legs[leg]
                xs, ys = q[mesh.x_dofs] @ mesh.dphi.T, q[mesh.y_dofs] @ mesh.dphi.T
                xc, yc = q[mesh.x_dofs] @ mesh.ddphi.T, q[mesh.y_dofs] @ mesh.ddphi.T
                xsd, ysd = v[mesh.x_dofs] @ mesh.dphi.T, v[mesh.y_dofs] @ mesh.dphi.T
                xcd, ycd = v[mesh.x_dofs] @ mesh.ddphi.T, v[mesh.y_dofs] @ mesh.ddphi.T
                kappa_rate = xsd * yc + xs * ycd - ysd * xc - ys * xcd
                # power of the internal shear: a int F kappadot ds (Eq. 3.13)
                power += max(0.0, self.scene.model.filament_spacing * np.sum(inputs.shear_resultant[leg] * kappa_rate * mesh.qp_weight))
            return power
        rate = basal_rates(q_legs, v_legs)
        if self.action_mode == "moment":
            moment = inputs.base_moment
        else:
            moment = inputs.rate_gain * (inputs.rate_target - rate)
        return float(np.sum(np.maximum(moment * rate, 0.0)))

    # -- Gymnasium API --------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset to the config's initial state plus velocity noise.

        ``options`` may hold ``"state"`` (a full state vector, finite and of the right
        length), ``"time"`` and ``"step_size"``, as returned by :meth:`get_state`.
        """
        super().reset(seed=seed)
        if options and "state" in options:
            y0 = np.asarray(options["state"], dtype=float)
            if y0.shape != self.scene.y0.shape or not np.all(np.isfinite(y0)):
                raise ValueError(f"options['state']: expected a finite array of shape {self.scene.y0.shape}")
            t0 = float(options.get("time", 0.0))
            step_size = float(options.get("step_size", 0.0))
        else:
            y0 = self.scene.y0.copy()
            nq = self.scene.n_positions
            y0[nq:] += self.reset_noise_scale * self.np_random.uniform(-1.0, 1.0, size=nq)
            t0 = 0.0
            step_size = 0.0
        self._solver = RadauSolver(self.scene.model, self._base_inputs, t0, y0, rtol=self.rtol, atol=self.atol,
                                   event_tolerance=self.scene.config.solver.contact_tolerance,
                                   velocity_error_time=self.velocity_error_time, h_abs=step_size)
        self._start_y = self.scene.legs_state(y0)[2][1]
        self._work = 0.0
        self._observation_now = self._observation(y0)
        return self._observation_now, self._info(y0, 0.0, 0.0, 0.0, 0)

    def _info(self, y, forward_velocity, work, reward_ctrl, clipped):
        q_legs, _, body_q, _ = self.scene.legs_state(y)
        stats = self._solver.stats
        return {
            "reward_forward": self.forward_reward_weight * forward_velocity,
            "reward_ctrl": reward_ctrl,
            "forward_velocity": forward_velocity,
            "actuation_work": work,
            "total_actuation_work": self._work,
            "distance_travelled": float(body_q[1] - self._start_y),
            "x_position": float(body_q[0]),
            "y_position": float(body_q[1]),
            "tip_contact": contact_flags(self.scene.model, y)[: self.scene.legs].astype(bool),
            "phase_lags_deg": neighbour_phase_lags(basal_angles(q_legs)),
            "max_abs_V": float(np.max(np.abs(inextensibility_measure(self.scene.mesh, q_legs)))),
            "solver_steps": stats.steps,
            "solver_rejected": stats.rejected,
            "action_clipped": clipped,
            "time": float(self._solver.t),
        }

    def step(self, action):
        if self._solver is None:
            raise RuntimeError("call reset() before step()")
        action = np.asarray(action, dtype=float)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action: expected shape {self.action_space.shape}, got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action: expected finite values, got {action}")
        clipped = int(np.sum(np.abs(action) > 1.0))
        action = np.clip(action, -1.0, 1.0)
        inputs = self._inputs_for(action)
        solver = self._solver
        y_before = solver.y
        y_body_before = self.scene.legs_state(y_before)[2][1]
        t0 = solver.t
        samples = np.linspace(t0, t0 + self.control_dt, self.work_samples)
        solver.inputs = inputs
        try:
            states = solver.advance(t0 + self.control_dt, samples)
        except SimulationDiverged as error:
            info = self._info(y_before, 0.0, 0.0, 0.0, clipped)
            info["termination_reason"] = f"solver failure: {error}"
            return self._observation_now, 0.0, False, True, info
        y = solver.y
        power = np.array([self._actuation_power(s, inputs) for s in states])
        work = float(np.trapezoid(power, samples))
        self._work += work
        body_q = self.scene.legs_state(y)[2]
        forward_velocity = float((body_q[1] - y_body_before) / self.control_dt)
        reward_forward = self.forward_reward_weight * forward_velocity
        reward_ctrl = -self.ctrl_cost_weight * work / self.control_dt
        reward = reward_forward + reward_ctrl
        observation = self._observation(y)
        self._observation_now = observation
        info = self._info(y, forward_velocity, work, reward_ctrl, clipped)
        terminated = False
        if abs(body_q[2]) > np.pi / 2:
            terminated, info["termination_reason"] = True, "body flipped"
        else:
            corners = self.scene.body.contact_point_offsets
            c, s = np.cos(body_q[2]), np.sin(body_q[2])
            depth = body_q[0] + c * corners[:, 0] - s * corners[:, 1] - self.scene.config.terrain.x
            if np.max(depth) > self.max_body_penetration:
                terminated, info["termination_reason"] = True, "body crushed into the terrain"
        truncated = solver.t >= self.episode_seconds - 1e-9
        if truncated and not terminated:
            info["termination_reason"] = "time limit"
        if self.render_mode == "human":
            self.render()
        return observation, float(reward), terminated, truncated, info

    def get_state(self) -> dict:
        """Snapshot of the episode: ``reset(options=env.get_state())`` restores it exactly
        (state, time and the integrator's next step size)."""
        return {"state": self._solver.y.copy(), "time": float(self._solver.t), "step_size": float(self._solver.h_abs)}

    def render(self):
        """``"rgb_array"``: the current frame as an (H, W, 3) uint8 array; ``"human"``: draw
        it in a matplotlib window (interactive backend) and return None."""
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode")
            return None
        from ..plotting import render_frame

        human = self.render_mode == "human"
        frame, self._figure = render_frame(self.scene, self._solver.y, self._figure, show=human)
        return None if human else frame

    def close(self):
        if self._figure is not None and self.render_mode == "human":
            import matplotlib.pyplot as plt

            plt.close(self._figure)
        self._figure = None


def _actuated_indices(actuated_legs, legs: int) -> np.ndarray:
    if actuated_legs is None:
        return np.arange(legs)
    if isinstance(actuated_legs, (int, np.integer)):
        if not 1 <= actuated_legs <= legs:
            raise ValueError(f"actuated_legs: expected an int in [1, {legs}], got {actuated_legs}")
        return np.unique(np.round(np.linspace(0, legs - 1, int(actuated_legs))).astype(int))
    indices = np.asarray(actuated_legs, dtype=int)
    if indices.size == 0 or indices.min() < 0 or indices.max() >= legs or len(set(indices.tolist())) != indices.size:
        raise ValueError(f"actuated_legs: expected distinct leg indices in [0, {legs - 1}], got {actuated_legs}")
    return np.sort(indices)


def _hat_basis(mesh, count: int) -> np.ndarray:
    """F(s) at the quadrature points (count, E, Q) for unit shear density at each of
    ``count`` evenly spaced control points (piecewise-linear hat functions)."""
    from ..scene import shear_resultant

    control = np.linspace(0.0, mesh.length, count)
    basis = []
    for k in range(count):
        unit = np.zeros(count)
        unit[k] = 1.0
        basis.append(shear_resultant(mesh, np.interp(mesh.node_s, control, unit)))
    return np.array(basis)
