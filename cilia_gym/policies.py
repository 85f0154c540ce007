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


class _TravellingWave(_Policy):
    """An open-loop travelling wave u_i(t) = bias + amplitude sin(2 pi frequency t - i lag)
    on actuated leg i, in the physical units of the env's action, clipped at its scale. Time
    is the env's own (``get_state()["time"]``), so the policy drives a single env."""

    mode = ""  # the env's action_mode this wave drives

    def __init__(self, env, bias: float, amplitude: float, frequency: float, lag_deg: float):
        super().__init__(env)
        name = type(self).__name__
        if self.env.action_mode != self.mode:
            raise ValueError(f"{name}: expected an env in {self.mode!r} mode, got {self.env.action_mode!r}")
        for key, value in (("bias", bias), ("amplitude", amplitude), ("frequency", frequency), ("lag_deg", lag_deg)):
            if not np.isfinite(value):
                raise ValueError(f"{name}: {key}: expected a finite number, got {value!r}")
        self.bias, self.amplitude, self.frequency, self.lag = bias, amplitude, frequency, np.radians(lag_deg)

    def wave(self, scale, phase_offsets=None):
        """Each actuated leg's value over ``scale``, clipped into [-1, 1]; with
        ``phase_offsets`` (P,) the values (k, P) at those phases behind each leg's."""
        phase = 2 * np.pi * self.frequency * self.env.get_state()["time"] - self.lag * self.env.actuated
        if phase_offsets is not None:
            phase = phase[:, None] - phase_offsets[None, :]
        return np.clip((self.bias + self.amplitude * np.sin(phase)) / scale, -1.0, 1.0)


class MetachronalMomentPolicy(_TravellingWave):
    """An open-loop travelling wave of base moments [N m] (moment mode): a hand-designed
    baseline for the moment-mode studies, where the thesis P-law held over a control step is
    a weak controller (see :class:`ThesisPolicy`). The defaults follow the thesis gait: legs
    turning the way its -omega turns them, 90 degrees apart, at its period 2 pi / 0.5 rad/s;
    ``python -m benchmarks.studies.moment_baseline`` tunes bias and amplitude."""

    mode = "moment"

    def __init__(self, env, bias: float = -10.0, amplitude: float = 10.0, frequency: float = 0.5 / (2 * np.pi),
                 lag_deg: float = 90.0):
        super().__init__(env, bias, amplitude, frequency, lag_deg)

    def _act(self, observation):
        return self.wave(self.env.max_moment)


class MetachronalShearPolicy(_TravellingWave):
    """An open-loop travelling wave of internal shear densities [N/m] (shear mode): the
    cilia-like baseline of the shear studies, tuned by
    ``python -m benchmarks.studies.shear_baseline``. ``lag_along_leg_deg`` is the phase by
    which the leg's last shear node (at the tip) trails its first (at the base), the nodes
    between evenly: 0 gives the same density along the leg (the leg bends back and forth
    through the same shapes), other values a bending wave along it, like a cilium's beat."""

    mode = "shear"

    def __init__(self, env, bias: float = 0.0, amplitude: float = 500.0, frequency: float = 0.5, lag_deg: float = 90.0,
                 lag_along_leg_deg: float = 0.0):
        super().__init__(env, bias, amplitude, frequency, lag_deg)
        if not np.isfinite(lag_along_leg_deg):
            raise ValueError(f"MetachronalShearPolicy: lag_along_leg_deg: expected a finite number, got {lag_along_leg_deg!r}")
        self.node_phases = np.radians(lag_along_leg_deg) * np.linspace(0.0, 1.0, self.env.shear_nodes)

    def _act(self, observation):
        return self.wave(self.env.max_shear, self.node_phases).ravel()


class ConstantPolicy(_Policy):
    """The same normalised action on every dimension at every step (in moment mode -1 is
    the constant -max_moment, the open-loop bar of ``benchmarks.studies.moment_baseline``).
    Needs no clock, so one instance serves a batch of robots."""

    def __init__(self, env, action: float = 0.0):
        super().__init__(env)
        if isinstance(action, bool) or not isinstance(action, (int, float)) or not -1.0 <= action <= 1.0:
            raise ValueError(f"ConstantPolicy: action: expected a number in [-1, 1], got {action!r}")
        self.action = float(action)

    def _act(self, observation):
        return np.full(self.action_space.shape, self.action)


class ZeroPolicy(ConstantPolicy):
    def __init__(self, env):
        super().__init__(env, 0.0)


class RandomPolicy(_Policy):
    def __init__(self, env, seed: int | None = None):
        super().__init__(env)
        self.rng = np.random.default_rng(seed)

    def _act(self, observation):
        return self.rng.uniform(-1.0, 1.0, size=self.action_space.shape)
