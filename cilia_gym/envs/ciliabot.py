"""CiliaBot: the thesis robot as a Gymnasium environment (ids in :mod:`cilia_gym.envs.registration`)."""

from __future__ import annotations

import dataclasses
import math
from numbers import Integral, Real
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from ..config import SceneConfig, load_config
from ..fem import hermite_shape
from ..radau import OK, STATUS_TEXT, RadauOptions
from ..scene import Scene, build_scene, shear_resultant
from ..solver import SolverStats, announce_compilation, checked_inputs
from .kernels import (
    HEALTH_TEXT, HEALTHY, MOMENT, RATE, SHEAR, STATS_FIELDS, ControlLayout, empty_step_arrays, observe_state, step_one,
    step_outcome,
)

ACTION_MODES = {"moment": MOMENT, "shear": SHEAR, "rate": RATE}
OBS_RATE_BOUND = 100.0  # rad/s or m/s
OBS_LENGTH_BOUND = 20.0  # m
MAX_STEPS_PER_CONTROL_STEP = 100_000  # integrator steps; beyond that the step fails instead of hanging
RESET_OPTIONS = ("state", "time", "step_size")


class CiliaBotEnv(gym.Env, EzPickle):
    """A planar robot walking on N flexible, cilia-inspired legs (thesis Ch. 3-4).

    ## Description
    Each leg is an inextensible-by-penalty Euler elastica (cubic-Hermite finite elements),
    mounted on linear springs to its neighbours and to a rigid U-shaped body; leg tips touch
    the terrain X = X_terr through penalty contact with viscous friction. X points down to
    the terrain, the robot walks along +Y. The integrator (Radau IIA, adaptive) takes as many
    internal steps per control step as it needs; the action is held constant over
    ``control_dt`` (zero-order hold). One control step (actuation, integration, observation,
    reward terms, work, health) is one numba call (:mod:`cilia_gym.envs.kernels`).

    ## Action space
    ``Box(-1, 1, (k * per_leg,))`` for the ``k`` actuated legs, scaled to physical units:

    * ``"moment"``: base moments M0_i = action_i * ``max_moment`` [N m] (Eq. 3.25), from
      motors in the body (``reaction_on_body``). Legs that are not actuated get no moment:
      they move only through springs, contact and gravity.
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
    mechanical work of the actuation over the step (base moments: int max(M0 (psidot -
    thetadot), 0) dt per leg, thetadot only with ``reaction_on_body``; shear:
    int max(a int F kappadot ds, 0) dt), by the trapezoidal rule on ``work_samples``
    dense-output points. A step that ends unhealthy earns 0. ``info`` holds
    ``reward_forward``, ``reward_ctrl``, ``forward_velocity``, ``actuation_work``,
    ``total_actuation_work``, ``distance_travelled``, ``x_position``, ``y_position``,
    ``tip_contact``, ``basal_angles`` [rad], ``phase_lags_deg``, ``max_abs_V``, ``max_local_stretch``,
    ``solver_steps``, ``solver_rejected`` (both cumulative over the episode),
    ``action_clipped``, ``time`` and, at the end, ``termination_reason``.

    ## Episode end
    ``terminated`` when the robot is unhealthy: the body flips (|theta| > pi/2), its corner
    sinks deeper than ``max_body_penetration`` into the terrain, or a leg's local stretch
    | |r'| - 1 | exceeds ``max_leg_stretch`` (the model has left its valid range).
    ``truncated`` after ``episode_seconds`` (the env's own limit, counted in control
    steps; the ``-v1`` ids register no ``max_episode_steps``) or when the integrator fails;
    then the last finite observation is returned with reward 0. ``info["termination_reason"]``
    names the cause.

    ## Starting state
    The config's initial state (thesis: Eq. 4.1), with uniform noise of
    ``reset_noise_scale`` on the leg and body velocities from the seeded ``np_random``.
    ``reset(options=env.get_state())`` restores a snapshot; ``copy.deepcopy`` and ``pickle``
    keep the episode.

    ## Arguments
    config: scene name, path, dict or SceneConfig (default "thesis"); its controller is
        replaced by the action mode.
    action_mode: "moment", "shear" or "rate".
    actuated_legs: None (all), an int k (k evenly spaced legs) or a sequence of indices.
    control_dt: control period [s] (default 0.05).
    episode_seconds: episode length [s] (default 20).
    max_moment, max_shear, max_rate: action scales (N m, N/m, rad/s). The default
        max_moment, 40 N m, covers the thesis P-law's moments up to their 99th percentile
        (``python -m benchmarks.studies.thesis_moments``) and lies inside the valid envelope of
        random actions with the local penalty (``python -m benchmarks.validation.moment_envelope``).
    shear_nodes: shear values per actuated leg in "shear" mode (>= 2).
    forward_reward_weight, ctrl_cost_weight: reward weights.
    include_tips, include_contacts: extra observation entries.
    reset_noise_scale: velocity noise at reset (>= 0).
    rtol, atol: integrator tolerances (default: the thesis scene's own, 1e-2).
    max_body_penetration: depth of the body corner in the terrain that ends the episode [m].
    max_leg_stretch: local leg stretch that ends the episode (inf = never).
    work_samples: dense-output samples per control step for the work estimate (>= 2).
    velocity_error_time: a speed-for-accuracy option (default 0 = off): scales the
        integrator's velocity error estimate by h / T (T in s); its error per step is
        measured by ``python -m benchmarks.validation.transition_error`` (docs/numerics.md).
    fixed_substeps: a speed-for-accuracy option (default 0 = off, adaptive steps with error
        control): that many equal Radau IIA steps per control step, without error control or
        event location (the contact set is read at the start of each substep), one Jacobian
        and factorization while the contact set holds; a substep whose Newton iteration
        fails is redone adaptively. Its error per step and its effect on the thesis
        controller are measured in docs/env.md.
    internal_damping: Kelvin-Voigt time c of the legs' bending [s] (``leg.internal_damping``;
        None = the config's). It damps the mesh's highest bending modes, which otherwise set
        the step under changing actions (docs/numerics.md). The -v1 ids set 1e-3.
    reaction_on_body: the body takes the reaction of every base moment
        (``actuation.reaction_on_body``; None = the config's). The -v1 ids set True.
    penalty_mode: "global" (the thesis: one inextensibility constraint per leg) or "local"
        (one per element) (``penalty.mode``; None = the config's). Under random actions
        the global penalty lets legs stretch locally beyond 5 % within seconds even at
        5 N m (``python -m benchmarks.validation.moment_envelope``); the -v1 ids set "local".
    friction_depth: depth [m] over which the tip friction ramps in (``contact.friction_depth``;
        None = the config's, 0 in the thesis scene: the thesis' step at the surface). With the
        step a tip dragged along the terrain can chatter on it, hundreds of contact switches
        per control step (``python -m benchmarks.studies.friction_ramp``); the -v2 ids set 1e-3.
    render_mode: None, "rgb_array" or "human".
    config_overrides: dotted config keys applied to ``config``, e.g.
        ``{"springs.alpha": 50.0}`` (JSON-friendly, so training and evaluation files can
        name a variant of the thesis robot).

    ## Version History
    * v2: the tip friction ramps in over the first millimetre of depth (``friction_depth=1e-3``)
      instead of switching on at the surface; otherwise as v1. Under the policy a PPO run
      learned on CiliaBotRate-v1 this halves the integrator steps per env step (the chatter of
      grazing tips is gone); the thesis run's distance changes by -8e-5 of itself
      (``python -m benchmarks.studies.friction_ramp``).
    * v1: base moments react on the body (``reaction_on_body=True``); Kelvin-Voigt
      damping of the legs (``internal_damping=1e-3`` s); the local penalty
      (``penalty_mode="local"``); ``max_moment`` 40 N m (inside the valid envelope; with
      the thesis' global penalty the envelope ends at 2 N m); an overstretched leg ends the
      episode (``max_leg_stretch=0.25``) with reward 0; the episode length is the env's
      own ``episode_seconds`` (no ``max_episode_steps`` in the registry); kwargs are
      checked at construction; ``deepcopy``/``pickle`` keep the episode; a native vector
      env (``gym.make_vec(..., vectorization_mode="vector_entry_point")``).
    * v0: the thesis dynamics (no reaction, no internal damping, the global penalty),
      ``max_moment`` 50 N m, no stretch termination (``max_leg_stretch=inf``),
      ``max_episode_steps=400`` in the registry.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 20}

    def __init__(
        self,
        config: str | dict | SceneConfig | None = "thesis",
        action_mode: str = "moment",
        actuated_legs: int | list[int] | None = None,
        control_dt: float = 0.05,
        episode_seconds: float = 20.0,
        max_moment: float = 40.0,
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
        max_leg_stretch: float = 0.25,
        work_samples: int = 5,
        velocity_error_time: float = 0.0,
        fixed_substeps: int = 0,
        internal_damping: float | None = None,
        reaction_on_body: bool | None = None,
        penalty_mode: str | None = None,
        friction_depth: float | None = None,
        render_mode: str | None = None,
        config_overrides: dict[str, Any] | None = None,
    ):
        EzPickle.__init__(
            self, config, action_mode, actuated_legs, control_dt, episode_seconds, max_moment, max_shear,
            max_rate, shear_nodes, forward_reward_weight, ctrl_cost_weight, include_tips, include_contacts,
            reset_noise_scale, rtol, atol, max_body_penetration, max_leg_stretch, work_samples,
            velocity_error_time, fixed_substeps, internal_damping, reaction_on_body, penalty_mode, friction_depth,
            render_mode, config_overrides,
        )
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode: expected one of {tuple(ACTION_MODES)}, got {action_mode!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        _positive("control_dt", control_dt)
        _positive("episode_seconds", episode_seconds)
        if episode_seconds < control_dt:
            raise ValueError(f"episode_seconds: expected a value >= control_dt = {control_dt}, got {episode_seconds}")
        for name, value in (("max_moment", max_moment), ("max_shear", max_shear), ("max_rate", max_rate),
                            ("max_body_penetration", max_body_penetration)):
            _positive(name, value)
        if not (isinstance(max_leg_stretch, Real) and max_leg_stretch > 0 and not math.isnan(max_leg_stretch)):
            raise ValueError(f"max_leg_stretch: expected a value > 0 (inf = never end), got {max_leg_stretch!r}")
        for name, value in (("forward_reward_weight", forward_reward_weight), ("ctrl_cost_weight", ctrl_cost_weight)):
            _finite(name, value)
        for name, value in (("reset_noise_scale", reset_noise_scale), ("velocity_error_time", velocity_error_time)):
            _nonnegative(name, value)
        for name, value in (("internal_damping", internal_damping), ("friction_depth", friction_depth)):
            if value is not None:
                _nonnegative(name, value)
        for name, value, low in (("shear_nodes", shear_nodes, 2), ("work_samples", work_samples, 2),
                                 ("fixed_substeps", fixed_substeps, 0)):
            if not isinstance(value, Integral) or isinstance(value, bool) or value < low:
                raise ValueError(f"{name}: expected an int >= {low}, got {value!r}")
        for name, value in (("include_tips", include_tips), ("include_contacts", include_contacts),
                            ("reaction_on_body", True if reaction_on_body is None else reaction_on_body)):
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"{name}: expected a bool, got {value!r}")
        base = load_config(config, config_overrides)
        if base.body.mode != "free" or base.leg.base != "springs":
            raise ValueError("config: CiliaBot needs spring-mounted legs and a free body (body.mode: free)")
        self.rtol = float(rtol if rtol is not None else base.solver.rtol)
        self.atol = float(atol if atol is not None else base.solver.atol)
        if not (0.0 < self.rtol < 1.0 and self.atol > 0.0 and math.isfinite(self.atol)):
            raise ValueError(f"rtol, atol: expected 0 < rtol < 1 and a finite atol > 0, got {rtol!r}, {atol!r}")
        overrides = {"controller.mode": "p_law" if action_mode == "rate" else "none"}
        for key, value in (("leg.internal_damping", internal_damping), ("actuation.reaction_on_body", reaction_on_body),
                           ("penalty.mode", penalty_mode), ("contact.friction_depth", friction_depth)):
            if value is not None:  # None keeps the config's value
                overrides[key] = value
        scene = build_scene(base.override(overrides))
        model = scene.model._replace(has_base_moment=action_mode == "moment", has_shear=action_mode == "shear",
                                     has_rate_control=action_mode == "rate")
        self.scene: Scene = dataclasses.replace(scene, model=model)
        legs = self.scene.legs
        self.actuated = _actuated_indices(actuated_legs, legs)
        self.action_mode = action_mode
        self.control_dt = float(control_dt)
        self.episode_seconds = float(episode_seconds)
        self.episode_steps = int(round(self.episode_seconds / self.control_dt))
        self.max_moment, self.max_shear, self.max_rate = float(max_moment), float(max_shear), float(max_rate)
        self.shear_nodes = int(shear_nodes)
        self.forward_reward_weight, self.ctrl_cost_weight = float(forward_reward_weight), float(ctrl_cost_weight)
        self.include_tips, self.include_contacts = bool(include_tips), bool(include_contacts)
        self.reset_noise_scale = float(reset_noise_scale)
        self.max_body_penetration = float(max_body_penetration)
        self.max_leg_stretch = float(max_leg_stretch)
        self.work_samples = int(work_samples)
        self.velocity_error_time = float(velocity_error_time)
        self.fixed_substeps = int(fixed_substeps)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.control_dt))}

        gains = np.zeros(legs)
        if action_mode == "rate":
            gains[self.actuated] = base.controller.kp
        self._base_inputs = checked_inputs(model, self.scene.inputs._replace(
            base_moment=np.zeros(legs), rate_gain=gains, rate_target=np.zeros(legs),
            shear_resultant=np.zeros_like(self.scene.inputs.shear_resultant),
        ))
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
        mesh = self.scene.mesh
        self.layout = ControlLayout(
            action_mode=ACTION_MODES[action_mode],
            actuated=self.actuated.astype(np.int64),
            action_scale={"moment": self.max_moment, "shear": self.max_shear, "rate": self.max_rate}[action_mode],
            shear_basis=_hat_basis(mesh, self.shear_nodes) if action_mode == "shear" else np.zeros((1,) + mesh.qp_s.shape),
            control_dt=self.control_dt,
            sample_offsets=np.linspace(0.0, self.control_dt, self.work_samples),
            forward_reward_weight=self.forward_reward_weight,
            ctrl_cost_weight=self.ctrl_cost_weight,
            include_tips=self.include_tips,
            include_contacts=self.include_contacts,
            observation_low=low.astype(np.float64),
            observation_high=high.astype(np.float64),
            terrain_x=float(self.scene.config.terrain.x),
            max_body_penetration=self.max_body_penetration,
            max_leg_stretch=self.max_leg_stretch,
            stretch_samples=np.ascontiguousarray(hermite_shape(np.linspace(0.0, 1.0, 9), mesh.element_length)[1]),
        )
        self.options = RadauOptions(self.rtol, self.atol, np.inf, MAX_STEPS_PER_CONTROL_STEP,
                                    float(self.scene.config.solver.contact_tolerance), self.velocity_error_time,
                                    self.fixed_substeps)
        self._episode: dict[str, Any] | None = None
        self._figure = None
        self._step_arrays = empty_step_arrays(2 * self.scene.n_positions, self.layout.observation_low.shape[0],
                                              self.scene.legs)

    # -- episode state ------------------------------------------------------------------
    def initial_state(self) -> np.ndarray:
        """The config's initial state plus the velocity noise, from ``np_random``."""
        y0 = self.scene.y0.copy()
        nq = self.scene.n_positions
        y0[nq:] += self.reset_noise_scale * self.np_random.uniform(-1.0, 1.0, size=nq)
        return y0

    def _start_episode(self, y0: np.ndarray, t0: float, step_size: float, elapsed_steps: int = 0):
        body_y = float(y0[self.scene.n_positions - 2])
        self._episode = {"t": float(t0), "y": np.ascontiguousarray(y0, dtype=float), "h_abs": float(step_size),
                         "start_y": body_y, "work": 0.0, "elapsed_steps": int(elapsed_steps),
                         "stats": np.zeros(STATS_FIELDS, dtype=np.int64)}  # RadauStats order

    @property
    def solver_stats(self) -> SolverStats:
        """The integrator's counts over the current episode."""
        return SolverStats.from_row(self._episode["stats"] if self._episode else np.zeros(STATS_FIELDS, dtype=np.int64))

    def get_state(self) -> dict:
        """Snapshot of the episode: ``reset(options=env.get_state())`` restores it exactly
        (state, time and the integrator's next step size)."""
        if self._episode is None:
            raise RuntimeError("call reset() before get_state()")
        e = self._episode
        return {"state": e["y"].copy(), "time": e["t"], "step_size": e["h_abs"]}

    def __getstate__(self):
        state = EzPickle.__getstate__(self)
        state["episode"] = None if self._episode is None else {
            **self._episode, "y": self._episode["y"].copy(), "stats": self._episode["stats"].copy()}
        state["np_random_state"] = None if self._np_random is None else self._np_random.bit_generator.state
        return state

    def __setstate__(self, state):
        episode, rng_state = state.pop("episode", None), state.pop("np_random_state", None)
        EzPickle.__setstate__(self, state)
        if rng_state is not None:
            self.np_random = np.random.Generator(getattr(np.random, rng_state["bit_generator"])())
            self._np_random.bit_generator.state = rng_state
        self._episode = episode

    # -- Gymnasium API --------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset to the config's initial state plus velocity noise.

        ``options`` may hold ``"state"`` (a full state vector, finite and of the right
        length), ``"time"`` and ``"step_size"``, as returned by :meth:`get_state`.
        """
        super().reset(seed=seed)
        options = options or {}
        if not isinstance(options, dict) or set(options) - set(RESET_OPTIONS):
            raise ValueError(f"options: expected a dict with keys among {RESET_OPTIONS}, got {options!r}")
        if "state" in options:
            y0 = np.asarray(options["state"], dtype=float) if _is_numeric_array(options["state"]) else None
            if y0 is None or y0.shape != self.scene.y0.shape or not np.all(np.isfinite(y0)):
                raise ValueError(f"options['state']: expected a finite array of shape {self.scene.y0.shape}")
            t0 = options.get("time", 0.0)
            step_size = options.get("step_size", 0.0)
            if not (isinstance(t0, Real) and math.isfinite(t0)):
                raise ValueError(f"options['time']: expected a finite number, got {t0!r}")
            if not (isinstance(step_size, Real) and math.isfinite(step_size) and step_size >= 0):
                raise ValueError(f"options['step_size']: expected a finite number >= 0 (0 = automatic), got {step_size!r}")
            elapsed = int(round(float(t0) / self.control_dt))
        else:
            y0, t0, step_size, elapsed = self.initial_state(), 0.0, 0.0, 0
        self._start_episode(y0, float(t0), float(step_size), elapsed)
        announce_compilation(observe_state)
        observation, angles, lags, contact, max_abs_v, max_stretch = observe_state(self.scene.model, self.layout,
                                                                                  self._episode["y"])
        body_q = self._episode["y"][self.scene.n_positions - 3:self.scene.n_positions]
        return observation.astype(np.float32), self._info(body_q, angles, lags, contact, max_abs_v, max_stretch, 0.0,
                                                          0.0, 0)

    def _info(self, body_q, angles, lags, contact, max_abs_v, max_stretch, forward_velocity, work, clipped):
        e = self._episode
        stats = e["stats"]
        return step_info(self, body_q, angles, lags, contact, max_abs_v, max_stretch, forward_velocity, work, e["work"],
                         e["start_y"], int(stats[0]), int(stats[1] + stats[2] + stats[3]), clipped, e["t"])

    def checked_action(self, action) -> np.ndarray:
        """The action as a float64 array (clipped into [-1, 1] by the step kernel);
        ValueError for a wrong shape or non-finite values."""
        action = np.asarray(action, dtype=float)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action: expected shape {self.action_space.shape}, got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action: expected finite values, got {action}")
        return action

    def step(self, action):
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        action = self.checked_action(action)
        e = self._episode
        announce_compilation(step_one)
        outcome = step_outcome(step_one(self.scene.model, self._base_inputs, self.layout, self.options, e["t"], e["y"],
                                        e["h_abs"], action, e["stats"], self._step_arrays), self._step_arrays)
        if outcome.status != OK:
            e["h_abs"] = 0.0
            info = self._info(outcome.body_q, outcome.basal_angles, outcome.phase_lags_deg, outcome.tip_contact,
                              outcome.max_abs_V, outcome.max_stretch, 0.0, 0.0, outcome.clipped)
            info["termination_reason"] = f"solver failure at t = {outcome.t:.6g} s: {STATUS_TEXT[outcome.status]}"
            return outcome.observation.astype(np.float32), 0.0, False, True, info
        e["t"], e["y"], e["h_abs"] = outcome.t, outcome.y, outcome.h_abs
        e["work"] += outcome.work
        e["elapsed_steps"] += 1
        info = self._info(outcome.body_q, outcome.basal_angles, outcome.phase_lags_deg, outcome.tip_contact,
                          outcome.max_abs_V, outcome.max_stretch, outcome.forward_velocity, outcome.work,
                          outcome.clipped)
        terminated = outcome.health != HEALTHY
        truncated = e["elapsed_steps"] >= self.episode_steps
        if terminated:
            info["termination_reason"] = HEALTH_TEXT[outcome.health]
        elif truncated:
            info["termination_reason"] = "time limit"
        if self.render_mode == "human":
            self.render()
        return outcome.observation.astype(np.float32), float(outcome.reward), terminated, truncated, info

    def render(self):
        """``"rgb_array"``: the current frame as an (H, W, 3) uint8 array; ``"human"``: draw
        it in a matplotlib window (interactive backend) and return None."""
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode")
            return None
        from ..plotting import render_frame

        human = self.render_mode == "human"
        frame, self._figure = render_frame(self.scene, self._episode["y"], self._figure, show=human)
        return None if human else frame

    def close(self):
        if self._figure is not None and self.render_mode == "human":
            import matplotlib.pyplot as plt

            plt.close(self._figure)
        self._figure = None


def step_info(env, body_q, angles, lags, contact, max_abs_v, max_stretch, forward_velocity, work, total_work, start_y,
              solver_steps, solver_rejected, clipped, time) -> dict:
    """The ``info`` of a step, for one robot (scalars) or a batch (arrays with a leading
    robot axis)."""
    return {
        "reward_forward": env.forward_reward_weight * forward_velocity,
        "reward_ctrl": -env.ctrl_cost_weight * work / env.control_dt,
        "forward_velocity": forward_velocity,
        "actuation_work": work,
        "total_actuation_work": total_work,
        "distance_travelled": body_q[..., 1] - start_y,
        "x_position": body_q[..., 0],
        "y_position": body_q[..., 1],
        "tip_contact": contact.astype(bool),
        "basal_angles": angles,
        "phase_lags_deg": lags,
        "max_abs_V": max_abs_v,
        "max_local_stretch": max_stretch,
        "solver_steps": solver_steps,
        "solver_rejected": solver_rejected,
        "action_clipped": clipped,
        "time": time,
    }


def _is_numeric_array(value) -> bool:
    try:
        return np.asarray(value).dtype.kind in "iuf"
    except (TypeError, ValueError):
        return False


def _finite(name: str, value) -> None:
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")


def _positive(name: str, value) -> None:
    _finite(name, value)
    if not value > 0:
        raise ValueError(f"{name}: expected a value > 0, got {value!r}")


def _nonnegative(name: str, value) -> None:
    _finite(name, value)
    if value < 0:
        raise ValueError(f"{name}: expected a value >= 0, got {value!r}")


def _actuated_indices(actuated_legs, legs: int) -> np.ndarray:
    if actuated_legs is None:
        return np.arange(legs)
    if isinstance(actuated_legs, (int, np.integer)) and not isinstance(actuated_legs, bool):
        if not 1 <= actuated_legs <= legs:
            raise ValueError(f"actuated_legs: expected an int in [1, {legs}], got {actuated_legs}")
        return np.unique(np.round(np.linspace(0, legs - 1, int(actuated_legs))).astype(int))
    try:
        indices = np.asarray(actuated_legs, dtype=int)
    except (TypeError, ValueError):
        indices = np.empty(0, dtype=int)
    if (indices.ndim != 1 or indices.size == 0 or indices.min() < 0 or indices.max() >= legs
            or len(set(indices.tolist())) != indices.size):
        raise ValueError(f"actuated_legs: expected None, an int or distinct leg indices in [0, {legs - 1}], "
                         f"got {actuated_legs!r}")
    return np.sort(indices)


def _hat_basis(mesh, count: int) -> np.ndarray:
    """F(s) at the quadrature points (count, E, Q) for unit shear density at each of
    ``count`` evenly spaced control points (piecewise-linear hat functions)."""
    control = np.linspace(0.0, mesh.length, count)
    basis = []
    for k in range(count):
        unit = np.zeros(count)
        unit[k] = 1.0
        basis.append(shear_resultant(mesh, np.interp(mesh.node_s, control, unit)))
    return np.ascontiguousarray(np.array(basis))
