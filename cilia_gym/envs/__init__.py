"""Gymnasium environments."""

from .ciliabot import CiliaBotEnv

__all__ = ["CiliaBotEnv"]
