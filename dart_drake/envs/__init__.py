"""Gymnasium environments: ``gymnasium.make("dart_drake/<Family>-v0", split="seen",
instruction_set="full", ...)`` for every registered object family (registered on import;
the id's name is the spec's ``env_name``).

``make_env(family, **kwargs)`` is the plain entry point; ``make_rollout_workers`` the
vectorised / Ray one (``dart_drake.envs.rollout``).
"""

from __future__ import annotations

import gymnasium as gym

from dart_drake.envs.config import EnvConfig
from dart_drake.envs.dart_env import DartEnv
from dart_drake.envs.rollout import make_rollout_workers
from dart_drake.families import family_names, get_family

ENTRY_POINT = "dart_drake.envs:DartEnv"


def env_id(family: str) -> str:
    """``"laptop"`` -> ``"dart_drake/Laptop-v0"`` (the spec's ``env_id()``)."""
    if family not in family_names():
        raise ValueError(f"family must be one of {list(family_names())}, got {family!r}")
    return get_family(family).env_id()


def register_envs() -> None:
    """Register every family of the registry (idempotent; call again after
    ``register_family`` to add a new one)."""
    for family in family_names():
        name = env_id(family)
        if name not in gym.registry:
            gym.register(id=name, entry_point=ENTRY_POINT, kwargs={"family": family},
                         max_episode_steps=None, disable_env_checker=False)


def make_env(family: str, **kwargs) -> DartEnv:
    """A :class:`DartEnv` of ``family`` without the gymnasium wrappers."""
    return DartEnv(family=family, **kwargs)


register_envs()

__all__ = ["DartEnv", "EnvConfig", "ENTRY_POINT", "env_id", "make_env",
           "make_rollout_workers", "register_envs"]
