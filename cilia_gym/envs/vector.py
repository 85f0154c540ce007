"""K CiliaBots stepped in one numba call: a native Gymnasium vector env and an SB3 VecEnv.

``gym.make_vec("CiliaBot-v1", num_envs=K, vectorization_mode="vector_entry_point", **kwargs)``
builds :class:`CiliaBotVectorEnv`; :func:`cilia_gym.envs.kernels.step_batch` steps all K
robots in parallel over the cores (``prange``), each with its own integrator step size and
contact set. With the same seeds and actions, robot i follows exactly the trajectory of a
single ``CiliaBotEnv`` reset with seed ``seed + i``.

Autoreset (``autoreset_mode``, in ``metadata["autoreset_mode"]``): by default the same step:
a robot whose episode ends is reset inside that ``step``; its last observation and info are
in ``infos["final_obs"]`` and ``infos["final_info"]``. With ``autoreset_mode="next_step"``
(Gymnasium's default for its own vector envs, and what Ray RLlib's env runners expect) the
step that ends an episode returns that episode's last observation, and the next ``step``
resets the robot instead of stepping it: its action is ignored, it returns the first
observation of the new episode with reward 0. :class:`CiliaBotVecEnv` exposes the same-step
batch as a stable-baselines3 ``VecEnv`` (``terminal_observation`` in each done robot's info).
"""

from __future__ import annotations

from numbers import Integral

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from stable_baselines3.common.vec_env import VecEnv

from ..radau import OK, STATUS_TEXT
from ..solver import SolverStats, announce_compilation
from .ciliabot import CiliaBotEnv, step_info
from .kernels import HEALTH_TEXT, HEALTHY, STATS_FIELDS, BatchOutcome, empty_batch, observe_state, step_batch


class CiliaBotVectorEnv(VectorEnv):
    """``num_envs`` robots of one :class:`~cilia_gym.envs.ciliabot.CiliaBotEnv` configuration
    (same kwargs, ``render_mode`` None); observations (K, obs), actions (K, act)."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, autoreset_mode: str | AutoresetMode = AutoresetMode.SAME_STEP,
                 **env_kwargs):
        if not isinstance(num_envs, Integral) or isinstance(num_envs, bool) or num_envs < 1:
            raise ValueError(f"num_envs: expected an int >= 1, got {num_envs!r}")
        autoreset_mode = _autoreset_mode(autoreset_mode)
        if env_kwargs.get("render_mode") is not None:
            raise ValueError("render_mode: the vector env does not render; render a single CiliaBotEnv instead")
        self.env = CiliaBotEnv(**env_kwargs)  # the configuration, spaces and kernels' inputs
        self.num_envs = int(num_envs)
        self.single_observation_space = self.env.observation_space
        self.single_action_space = self.env.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self.metadata = {**self.metadata, "render_fps": self.env.metadata["render_fps"],
                         "autoreset_mode": autoreset_mode}
        n = self.env.scene.y0.shape[0]
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._t = np.zeros(self.num_envs)
        self._y = np.zeros((self.num_envs, n))
        self._h = np.zeros(self.num_envs)
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._start_y = np.zeros(self.num_envs)
        self._work = np.zeros(self.num_envs)
        self._solver_steps = np.zeros(self.num_envs, dtype=np.int64)
        self._solver_rejected = np.zeros(self.num_envs, dtype=np.int64)
        self._pending_reset = np.zeros(self.num_envs, dtype=bool)  # next_step mode: reset at the next step
        self._started = False
        self._stats = np.zeros(STATS_FIELDS, dtype=np.int64)  # over the env's life, RadauStats order

    def _reset_robot(self, i: int, seed: int | None) -> np.ndarray:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        self.env._np_random = self._rngs[i]  # the single env's own noise, from robot i's generator
        y0 = self.env.initial_state()
        self._t[i], self._y[i], self._h[i] = 0.0, y0, 0.0
        self._elapsed[i] = self._solver_steps[i] = self._solver_rejected[i] = 0
        self._start_y[i] = y0[self.env.scene.n_positions - 2]
        self._work[i] = 0.0
        return observe_state(self.env.scene.model, self.env.layout, self._y[i])

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """Reset every robot; an int ``seed`` seeds robot i with ``seed + i``."""
        if options:
            raise ValueError(f"options: the vector env takes no reset options, got {options!r}")
        if seed is None or isinstance(seed, Integral):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: expected an int, None or {self.num_envs} seeds, got {len(seeds)}")
        announce_compilation(observe_state)
        observed = [self._reset_robot(i, s) for i, s in enumerate(seeds)]
        self._pending_reset[:] = False
        self._started = True
        observation = np.array([o[0] for o in observed], dtype=np.float32)
        angles, lags, contact, max_abs_v, max_stretch = (np.array([o[j] for o in observed]) for j in range(1, 6))
        body_q = self._y[:, self.env.scene.n_positions - 3:self.env.scene.n_positions].copy()
        zeros = np.zeros(self.num_envs)
        infos = self._infos(body_q, angles, lags, contact, max_abs_v, max_stretch, zeros, zeros,
                            np.zeros(self.num_envs, dtype=np.int64))
        return observation, infos

    def _infos(self, body_q, angles, lags, contact, max_abs_v, max_stretch, forward_velocity, work, clipped) -> dict:
        info = step_info(self.env, body_q, angles, lags, contact, max_abs_v, max_stretch, forward_velocity, work,
                         self._work.copy(), self._start_y, self._solver_steps.copy(), self._solver_rejected.copy(),
                         clipped, self._t.copy())
        mask = np.ones(self.num_envs, dtype=bool)
        return {**info, **{f"_{key}": mask for key in info}}

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        actions = np.asarray(actions, dtype=float)
        shape = (self.num_envs, *self.single_action_space.shape)
        if actions.shape != shape:
            raise ValueError(f"actions: expected shape {shape}, got {actions.shape}")
        if not np.all(np.isfinite(actions)):
            raise ValueError("actions: expected finite values, got non-finite entries in rows "
                             f"{np.flatnonzero(~np.all(np.isfinite(actions), axis=1)).tolist()}")
        actions = np.ascontiguousarray(actions)
        announce_compilation(step_batch)
        env = self.env
        resetting = self._pending_reset.copy()
        if resetting.any():
            batch = self._step_and_reset(actions, resetting)
        else:
            batch = self._empty_batch(self.num_envs)
            step_batch(env.scene.model, env._base_inputs, env.layout, env.options, self._t, self._y, self._h, actions,
                       batch)
        self._stats += batch.stats.sum(axis=0)
        failed = ~resetting & (batch.status != OK)
        ok = ~resetting & ~failed
        self._t[ok], self._y[ok], self._h[ok] = batch.t[ok], batch.y[ok], batch.h_abs[ok]
        self._h[failed] = 0.0
        self._work[ok] += batch.work[ok]
        self._elapsed[ok] += 1
        self._solver_steps += batch.stats[:, 0]
        self._solver_rejected += batch.stats[:, 1:4].sum(axis=1)
        forward_velocity = np.where(ok, batch.forward_velocity, 0.0)
        work = np.where(ok, batch.work, 0.0)
        rewards = np.where(ok, batch.reward, 0.0)
        terminated = ok & (batch.health != HEALTHY)
        truncated = failed | (ok & ~terminated & (self._elapsed >= env.episode_steps))
        infos = self._infos(batch.body_q, batch.basal_angles, batch.phase_lags_deg, batch.tip_contact, batch.max_abs_V,
                            batch.max_stretch, forward_velocity, work, batch.clipped)
        reasons = np.full(self.num_envs, None, dtype=object)
        for i in np.flatnonzero(terminated | truncated):
            if failed[i]:
                reasons[i] = f"solver failure at t = {batch.t[i]:.6g} s: {STATUS_TEXT[int(batch.status[i])]}"
            elif terminated[i]:
                reasons[i] = HEALTH_TEXT[int(batch.health[i])]
            else:
                reasons[i] = "time limit"
        done = terminated | truncated
        infos["termination_reason"], infos["_termination_reason"] = reasons, done
        observation = batch.observation.astype(np.float32)
        if self.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP:
            self._pending_reset = done
        elif np.any(done):
            final_obs = np.full(self.num_envs, None, dtype=object)
            final_info: dict = {}
            for i in np.flatnonzero(done):
                final_obs[i] = observation[i].copy()
                final_info = self._add_info(final_info, {k: v[i] for k, v in infos.items() if not k.startswith("_")}, i)
                observation[i] = self._reset_robot(i, None)[0]
            infos["final_obs"], infos["_final_obs"] = final_obs, done
            infos["final_info"], infos["_final_info"] = final_info, done
        return observation, rewards.astype(np.float64), terminated, truncated, infos

    def _step_and_reset(self, actions: np.ndarray, resetting: np.ndarray) -> BatchOutcome:
        """next_step mode: step the robots not in ``resetting`` and reset those, as one
        :class:`BatchOutcome` of all K rows (a reset row: its first observation, status OK,
        healthy, no motion, work or solver counts)."""
        env = self.env
        rows = np.flatnonzero(~resetting)
        stepped = self._empty_batch(rows.size)
        step_batch(env.scene.model, env._base_inputs, env.layout, env.options, self._t[rows],
                   np.ascontiguousarray(self._y[rows]), self._h[rows], np.ascontiguousarray(actions[rows]), stepped)
        batch = self._empty_batch(self.num_envs)
        for field, part in zip(batch, stepped):
            field[rows] = part
        nq = env.scene.n_positions
        for i in np.flatnonzero(resetting):
            (batch.observation[i], batch.basal_angles[i], batch.phase_lags_deg[i], batch.tip_contact[i],
             batch.max_abs_V[i], batch.max_stretch[i]) = self._reset_robot(i, None)
            batch.body_q[i] = self._y[i, nq - 3:nq]
            batch.t[i], batch.y[i], batch.h_abs[i] = self._t[i], self._y[i], self._h[i]
        return batch

    def _empty_batch(self, count: int) -> BatchOutcome:
        return empty_batch(count, self._y.shape[1], self.env.layout.observation_low.shape[0], self.env.scene.legs)

    @property
    def solver_stats(self) -> SolverStats:
        """The integrator's counts over all robots and steps of this vector env."""
        return SolverStats.from_row(self._stats)

    def get_state(self, i: int) -> dict:
        """Snapshot of robot i, in the form of :meth:`CiliaBotEnv.get_state`."""
        return {"state": self._y[i].copy(), "time": float(self._t[i]), "step_size": float(self._h[i])}

    def close_extras(self, **kwargs):
        if hasattr(self, "env"):  # not when __init__ rejected its arguments
            self.env.close()


class CiliaBotVecEnv(VecEnv):
    """:class:`CiliaBotVectorEnv` as a stable-baselines3 ``VecEnv`` (SB3 does not take a
    Gymnasium vector env): same-step reset, ``terminal_observation`` and
    ``TimeLimit.truncated`` in the info of a robot whose episode ended. Wrap it in SB3's
    ``VecMonitor`` for episode statistics.

    ``env_id`` is a registered CiliaBot id (its kwargs first, then ``env_kwargs``)."""

    def __init__(self, env_id: str = "CiliaBot-v1", num_envs: int = 1, **env_kwargs):
        from gymnasium.envs.registration import spec as env_spec

        spec = env_spec(env_id)
        if spec.vector_entry_point != "cilia_gym.envs.vector:CiliaBotVectorEnv":
            raise ValueError(f"env_id: expected a CiliaBot id with a native vector env (e.g. 'CiliaBot-v1'), got {env_id!r}")
        if "autoreset_mode" in env_kwargs:
            raise ValueError("autoreset_mode: CiliaBotVecEnv resets in the same step, as SB3 expects; "
                             "use gym.make_vec for the next-step mode")
        self.env_id = env_id
        self.vector = CiliaBotVectorEnv(num_envs, **{**spec.kwargs, **env_kwargs})
        super().__init__(num_envs, self.vector.single_observation_space, self.vector.single_action_space)
        self._actions: np.ndarray | None = None

    def reset(self):
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        observation, infos = self.vector.reset(seed=seeds)
        self.reset_infos = _per_robot(infos, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return observation

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        observation, rewards, terminated, truncated, infos = self.vector.step(self._actions)
        per_robot = _per_robot(infos, self.num_envs)
        dones = terminated | truncated
        for i in range(self.num_envs):
            per_robot[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            if dones[i]:
                per_robot[i]["terminal_observation"] = infos["final_obs"][i]
        return observation, rewards.astype(np.float32), dones, per_robot

    def close(self) -> None:
        self.vector.close()

    def get_attr(self, attr_name: str, indices=None) -> list:
        return [getattr(self.vector.env, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        raise AttributeError(f"set_attr({attr_name!r}): the robots of a CiliaBotVecEnv share one configuration; "
                             "build a new CiliaBotVecEnv instead")

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
        if method_name == "get_state":
            return [self.vector.get_state(i) for i in self._get_indices(indices)]
        raise AttributeError(f"env_method({method_name!r}): only 'get_state' is supported by CiliaBotVecEnv")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        return [None for _ in range(self.num_envs)]


def _autoreset_mode(value) -> AutoresetMode:
    """SAME_STEP or NEXT_STEP, given as the enum, its value ("SameStep") or its name ("same_step")."""
    for mode in (AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP):
        if value is mode or value == mode.value or (isinstance(value, str) and value.upper() == mode.name):
            return mode
    raise ValueError(f"autoreset_mode: expected 'same_step' or 'next_step' (gymnasium.vector.AutoresetMode), "
                     f"got {value!r}")


def _per_robot(infos: dict, count: int) -> list[dict]:
    """Gymnasium's batched info (arrays with ``_key`` masks) as one dict per robot."""
    keys = [k for k in infos if not k.startswith("_") and k not in ("final_obs", "final_info")]
    return [{k: infos[k][i] for k in keys if infos.get(f"_{k}", np.ones(count, dtype=bool))[i]} for i in range(count)]
