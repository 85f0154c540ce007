"""cilia_gym: simulator and RL environment for robots with flexible, cilia-inspired legs."""

from .config import ConfigError, SceneConfig, available_scenes, load_config
from .scene import Scene, build_scene

__all__ = ["ConfigError", "SceneConfig", "Scene", "available_scenes", "build_scene", "load_config"]
__version__ = "0.1.0"

from gymnasium.envs.registration import register, registry

_CONTROL_DT = 0.05
_EPISODE_SECONDS = 20.0
_VARIANTS = {
    # all nine legs actuated by base moments
    "CiliaBot-v0": {"action_mode": "moment"},
    # only 3 of the 9 legs (1, 5, 9) actuated; the others passive
    "CiliaBotReduced-v0": {"action_mode": "moment", "actuated_legs": 3},
    # target basal rates tracked by the continuous P-law
    "CiliaBotRate-v0": {"action_mode": "rate"},
    # internal shear densities only (cilia-like actuation), no base moments
    "CiliaBotShear-v0": {"action_mode": "shear"},
}
for _name, _kwargs in _VARIANTS.items():
    if _name not in registry:
        register(
            id=_name,
            entry_point="cilia_gym.envs.ciliabot:CiliaBotEnv",
            max_episode_steps=int(round(_EPISODE_SECONDS / _CONTROL_DT)),
            kwargs={**_kwargs, "control_dt": _CONTROL_DT, "episode_seconds": _EPISODE_SECONDS},
        )
