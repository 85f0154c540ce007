"""Reference policies with the stable-baselines3 ``predict`` interface.

``ThesisPolicy`` is the thesis controller M0 = Kp(-omega - psidot) (Eq. 3.21):

* in ``"rate"`` mode it commands the target rate -omega on every actuated leg; the P-law
  then runs continuously inside the integrator, so CiliaBot with this policy reproduces
  the standalone thesis run;
* in ``"moment"`` mode it is a *sampled* P-law M0 = K (-omega - psidot) held over each
  control step. No sampled gain reproduces the thesis gait: the basal slope is the
  lightest degree of freedom of a leg (the continuous law with Kp = 500 damps it at
  ~1e6 1/s), so a rate fed back once per 0.05 s makes the loop unstable at K >= 1 N m s
  (the base element kinks: local stretch > 400 %, the body is crushed after 1.5 s),
  while the stable gains K <= 0.5 N m s give moments too small to turn the legs against
  gravity and contact: 0.19 m in 10 s against ~4 m with the continuous law
  (``python -m benchmarks.sampled_plaw``, the env's accurate default integration; with
  the fast ``velocity_error_time=1`` K = 1 looks stable, because that option's numerical
  damping of the high modes hides the instability). The default ``sampled_gain`` = 0.5 is
  the largest stable one tried; this policy is a lower baseline, and rate mode is the
  thesis controller.
"""

from __future__ import annotations

import numpy as np


class _Policy:
    def __init__(self, env):
        self.env = env.unwrapped
        self.action_space = env.action_space

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        observation = np.asarray(observation)
        if observation.ndim == 2:
            actions = np.stack([self._act(o) for o in observation])
        else:
            actions = self._act(observation)
        return actions.astype(np.float32), state


class ThesisPolicy(_Policy):
    def __init__(self, env, omega: float = 0.5, sampled_gain: float = 0.5):
        super().__init__(env)
        self.omega = omega
        self.sampled_gain = sampled_gain
        if self.env.action_mode == "shear":
            raise ValueError("ThesisPolicy: the thesis controller acts through base moments ('moment' or 'rate' mode)")

    def _act(self, observation):
        env = self.env
        legs = env.scene.legs
        rate = observation[2 * legs:3 * legs][env.actuated]
        if env.action_mode == "rate":
            return np.full(len(env.actuated), -self.omega / env.max_rate)
        return np.clip(self.sampled_gain * (-self.omega - rate) / env.max_moment, -1.0, 1.0)


class ZeroPolicy(_Policy):
    def _act(self, observation):
        return np.zeros(self.action_space.shape)


class RandomPolicy(_Policy):
    def __init__(self, env, seed: int | None = None):
        super().__init__(env)
        self.rng = np.random.default_rng(seed)

    def _act(self, observation):
        return self.rng.uniform(-1.0, 1.0, size=self.action_space.shape)
