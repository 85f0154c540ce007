"""Reference policies with the stable-baselines3 ``predict`` interface.

``ThesisPolicy`` is the thesis controller M0 = Kp(-omega - psidot) (Eq. 3.21):

* in ``"rate"`` mode it commands the target rate -omega on every actuated leg; the P-law
  then runs continuously inside the integrator, so CiliaBot with this policy reproduces
  the standalone thesis run;
* in ``"moment"`` mode it is a *sampled* P-law M0 = K (-omega - psidot) held over each
  control step, a lower baseline rather than the thesis controller. The basal slope is the
  lightest degree of freedom of a leg (the continuous law with Kp = 500 damps it within
  microseconds), so a rate fed back once per control step destabilises the loop at large
  gains, while small gains give moments too small to turn the legs against gravity and
  contact. ``sampled_gain`` defaults to the largest gain that stayed stable in
  ``python -m benchmarks.studies.sampled_plaw`` (results in ``benchmarks/results/sampled_plaw.md``).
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


class MetachronalMomentPolicy(_Policy):
    """An open-loop travelling wave of base moments (moment mode),
    M_i(t) = bias + amplitude sin(2 pi frequency t - i lag) on actuated leg i: a
    hand-designed baseline for the moment-mode studies, where the thesis P-law held over a
    control step is a weak controller (see :class:`ThesisPolicy`). The defaults follow the
    thesis gait: legs turning the way its -omega turns them, 90 degrees apart, at its period
    2 pi / 0.5 rad/s; ``python -m benchmarks.studies.moment_baseline`` tunes bias and amplitude.
    Time is the env's own (``get_state()["time"]``), so the policy drives a single env."""

    def __init__(self, env, bias: float = -10.0, amplitude: float = 10.0, frequency: float = 0.5 / (2 * np.pi),
                 lag_deg: float = 90.0):
        super().__init__(env)
        if self.env.action_mode != "moment":
            raise ValueError(f"MetachronalMomentPolicy: expected an env in 'moment' mode, got {self.env.action_mode!r}")
        for name, value in (("bias", bias), ("amplitude", amplitude), ("frequency", frequency), ("lag_deg", lag_deg)):
            if not np.isfinite(value):
                raise ValueError(f"MetachronalMomentPolicy: {name}: expected a finite number, got {value!r}")
        self.bias, self.amplitude, self.frequency, self.lag = bias, amplitude, frequency, np.radians(lag_deg)

    def _act(self, observation):
        env = self.env
        phase = 2 * np.pi * self.frequency * env.get_state()["time"] - self.lag * env.actuated
        return np.clip((self.bias + self.amplitude * np.sin(phase)) / env.max_moment, -1.0, 1.0)


class ZeroPolicy(_Policy):
    def _act(self, observation):
        return np.zeros(self.action_space.shape)


class RandomPolicy(_Policy):
    def __init__(self, env, seed: int | None = None):
        super().__init__(env)
        self.rng = np.random.default_rng(seed)

    def _act(self, observation):
        return self.rng.uniform(-1.0, 1.0, size=self.action_space.shape)
