"""cilia_gym: simulator and RL environment for robots with flexible, cilia-inspired legs."""

from .config import ConfigError, SceneConfig, available_scenes, load_config
from .scene import Scene, build_scene

__all__ = ["ConfigError", "SceneConfig", "Scene", "available_scenes", "build_scene", "load_config"]
__version__ = "0.1.0"

from .envs.registration import register_envs

register_envs()
