"""CiliaBot on Ray RLlib: the env creator its env runners call (the optional ``ray`` extra).

Ray's worker processes do not see the Gymnasium registry of the driver, so RLlib builds envs
through a creator registered with ``ray.tune.registry.register_env``; :func:`register`
registers :func:`make_rllib_env` under the name ``"cilia_gym"``. Its ``env_config`` names the
CiliaBot id and its kwargs::

    from ray.rllib.algorithms.ppo import PPOConfig
    from cilia_gym.envs import rllib

    rllib.register()
    config = (PPOConfig()
              .environment("cilia_gym", env_config={"env_id": "CiliaBotRate-v2", "env_kwargs": {}})
              .env_runners(num_env_runners=2, num_envs_per_env_runner=16,
                           gym_env_vectorize_mode="vector_entry_point"))

With ``gym_env_vectorize_mode="vector_entry_point"`` RLlib asks the creator for
``num_envs`` robots at once, and gets the native vector env
(:class:`~cilia_gym.envs.vector.CiliaBotVectorEnv`), which steps them in one numba call. It
resets robots on the step after their episode ends (``autoreset_mode="next_step"``), the
convention RLlib's env runners record episodes in. Without that mode RLlib wraps single envs
in Gymnasium's ``SyncVectorEnv``. This module does not import Ray: the creator runs in any
process that has cilia_gym.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

ENV_NAME = "cilia_gym"
CONFIG_KEYS = ("env_id", "env_kwargs", "num_envs")


def make_rllib_env(env_config: dict[str, Any]) -> gym.Env | gym.vector.VectorEnv:
    """A CiliaBot env from RLlib's ``env_config`` (a dict or an ``EnvContext``):
    ``{"env_id": "CiliaBotRate-v2", "env_kwargs": {...}}``, plus ``"num_envs"`` when RLlib
    asks for a vector env (``gym_env_vectorize_mode="vector_entry_point"``)."""
    import cilia_gym  # noqa: F401  (registers the ids in this worker's Gymnasium registry)

    config = dict(env_config)
    unknown = set(config) - set(CONFIG_KEYS)
    if unknown:
        raise ValueError(f"env_config: unknown keys {sorted(unknown)}; expected {list(CONFIG_KEYS)}")
    env_id = config.get("env_id")
    if not isinstance(env_id, str) or env_id not in gym.registry or not env_id.startswith("CiliaBot"):
        raise ValueError(f"env_config['env_id']: expected a registered CiliaBot id (e.g. 'CiliaBotRate-v2'), "
                         f"got {env_id!r}")
    env_kwargs = config.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict):
        raise ValueError(f"env_config['env_kwargs']: expected a dict of env kwargs, got {env_kwargs!r}")
    num_envs = config.get("num_envs")
    if num_envs is None:
        return gym.make(env_id, **env_kwargs)
    if gym.spec(env_id).vector_entry_point is None:
        raise ValueError(f"env_config['env_id']: {env_id} has no native vector env; use a -v1 or -v2 id, or "
                         "gym_env_vectorize_mode='sync'")
    return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                        autoreset_mode="next_step", **env_kwargs)


def register(name: str = ENV_NAME) -> str:
    """Register :func:`make_rllib_env` with Ray Tune's registry under ``name`` (Ray required)."""
    from ray.tune.registry import register_env

    register_env(name, make_rllib_env)
    return name
