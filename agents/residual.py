"""Residual policies: PPO learns a correction to a reference controller (residual policy
learning, Silver et al. 2018, Johannink et al. 2019).

The action sent to the env is ``clip(base(observation) + scale * a, -1, 1)``, where ``base``
is a reference policy of :mod:`cilia_gym.policies` and ``a`` the learned policy's action. A
freshly initialised PPO policy (mean action ~0) therefore starts from the reference gait
instead of from rest, and the env itself is unchanged: the same MDP, with the origin of the
action space moved to the reference controller. A study asks for it with

    residual: {policy: thesis, policy_kwargs: {omega: 0.5}, scale: 1.0}

in its hyperparameter entry; training records it in the run's ``env.json`` and
``agents.evaluate`` applies it to the model's actions.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from cilia_gym.policies import ConstantPolicy, ThesisPolicy

#: Reference policies a residual can be learned on: they act on the observation alone (an
#: open-loop wave needs each env's clock, which a batch of robots does not share).
BASE_POLICIES = {"thesis": ThesisPolicy, "constant": ConstantPolicy}


class Residual(NamedTuple):
    """Which reference policy (a key of :data:`BASE_POLICIES`, with its constructor
    arguments) the learned action corrects, and by how much one unit of it moves the action."""

    policy: str
    policy_kwargs: dict[str, Any]
    scale: float


def parse_residual(value: Any, where: str) -> Residual:
    """A :class:`Residual` from a hyperparameter entry's or an ``env.json``'s ``residual``
    mapping; ValueError naming ``where`` and the bad field otherwise."""
    if not isinstance(value, dict):
        raise ValueError(f"{where}: residual: expected a mapping with policy, policy_kwargs and scale, got {value!r}")
    unknown = sorted(set(value) - set(Residual._fields))
    if unknown:
        raise ValueError(f"{where}: residual: unknown keys {', '.join(unknown)} (expected {', '.join(Residual._fields)})")
    policy = value.get("policy")
    if policy not in BASE_POLICIES:
        raise ValueError(f"{where}: residual: policy: expected one of {', '.join(BASE_POLICIES)}, got {policy!r}")
    policy_kwargs = value.get("policy_kwargs") or {}
    if not isinstance(policy_kwargs, dict):
        raise ValueError(f"{where}: residual: policy_kwargs: expected a mapping, got {policy_kwargs!r}")
    scale = value.get("scale", 1.0)
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not math.isfinite(scale) or scale <= 0:
        raise ValueError(f"{where}: residual: scale: expected a finite number > 0, got {scale!r}")
    return Residual(policy, dict(policy_kwargs), float(scale))


def build_policy(policies: dict[str, type], name: str, env: gym.Env, policy_kwargs: dict[str, Any], where: str):
    """``policies[name](env, **policy_kwargs)``; ValueError naming ``where`` when the
    arguments do not fit the policy's constructor."""
    try:
        return policies[name](env, **policy_kwargs)
    except TypeError as error:
        raise ValueError(f"{where}: {policy_kwargs} do not fit the {name!r} policy ({error})") from None


def base_policy(residual: Residual, env: gym.Env):
    """The reference policy of ``residual`` for a single env (its configuration)."""
    return build_policy(BASE_POLICIES, residual.policy, env, residual.policy_kwargs, "residual: policy_kwargs")


def combine(base_action: np.ndarray, learned_action: np.ndarray, scale: float) -> np.ndarray:
    """The action the env gets: ``clip(base + scale * learned, -1, 1)``."""
    return np.clip(base_action + scale * np.clip(learned_action, -1.0, 1.0), -1.0, 1.0).astype(np.float32)


class ResidualVecEnv(VecEnvWrapper):
    """Adds the reference policy's action to the learner's. Wrap the raw vector env (below
    any ``VecNormalize``), so that the reference policy sees unnormalised observations.
    ``env`` is a single env of the same configuration (the reference policy reads its
    scene, actuated legs and action scales)."""

    def __init__(self, venv: VecEnv, residual: Residual, env: gym.Env):
        super().__init__(venv)
        self.residual = residual
        self.base = base_policy(residual, env)
        self._observation: np.ndarray | None = None

    def reset(self):
        self._observation = self.venv.reset()
        return self._observation

    def step_async(self, actions: np.ndarray) -> None:
        if self._observation is None:
            raise RuntimeError("ResidualVecEnv: step before reset")
        base_actions, _ = self.base.predict(self._observation)
        self.venv.step_async(combine(base_actions, actions, self.residual.scale))

    def step_wait(self):
        # after an episode's end this is the next episode's first observation, as the learner sees it
        self._observation, rewards, dones, infos = self.venv.step_wait()
        return self._observation, rewards, dones, infos


class ResidualPolicy:
    """A learned predictor (``predict(observation) -> (action, state)``) plus its reference
    policy: what a residual run's model does on one env."""

    def __init__(self, learned, residual: Residual, env: gym.Env):
        self.learned, self.residual = learned, residual
        self.base = base_policy(residual, env)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        learned_action, state = self.learned.predict(observation, state, episode_start, deterministic)
        base_action, _ = self.base.predict(observation)
        return combine(base_action, learned_action, self.residual.scale), state
