"""Gymnasium environments: ``gymnasium.make("dart_drake/<Family>-v0", split="seen",
instruction_set="full", ...)`` for the eight object families (registered on import).

``make_env(family, **kwargs)`` is the plain entry point; ``make_rollout_workers`` the
vectorised / Ray one (``dart_drake.envs.rollout``).
"""

from __future__ import annotations

import gymnasium as gym

from dart_drake.envs.config import EnvConfig
from dart_drake.envs.dart_env import DartEnv
from dart_drake.envs.rollout import make_rollout_workers

FAMILY_ENV_NAMES: dict[str, str] = {
    "toilet": "Toilet", "laptop": "Laptop", "faucet": "Faucet", "bucket": "Bucket",
    "trashcan": "Trashcan", "box": "Box", "dispenser": "Dispenser", "drawer": "Drawer"}
ENTRY_POINT = "dart_drake.envs:DartEnv"


def env_id(family: str) -> str:
    """``"laptop"`` -> ``"dart_drake/Laptop-v0"``."""
    if family not in FAMILY_ENV_NAMES:
        raise ValueError(f"family must be one of {list(FAMILY_ENV_NAMES)}, got {family!r}")
    return f"dart_drake/{FAMILY_ENV_NAMES[family]}-v0"


def register_envs() -> None:
    """Register every family (idempotent)."""
    for family in FAMILY_ENV_NAMES:
        name = env_id(family)
        if name not in gym.registry:
            gym.register(id=name, entry_point=ENTRY_POINT, kwargs={"family": family},
                         max_episode_steps=None, disable_env_checker=False)


def make_env(family: str, **kwargs) -> DartEnv:
    """A :class:`DartEnv` of ``family`` without the gymnasium wrappers."""
    return DartEnv(family=family, **kwargs)


register_envs()

__all__ = ["DartEnv", "EnvConfig", "ENTRY_POINT", "FAMILY_ENV_NAMES", "env_id", "make_env",
           "make_rollout_workers", "register_envs"]
