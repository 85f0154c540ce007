"""Gymnasium environments: the single env, its numba step kernels and the native vector env."""

from .ciliabot import CiliaBotEnv
from .vector import CiliaBotVecEnv, CiliaBotVectorEnv

__all__ = ["CiliaBotEnv", "CiliaBotVecEnv", "CiliaBotVectorEnv"]
