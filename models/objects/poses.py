"""Nominal object placement and the per-task pose randomisation at reset.

The robot base is at the world origin facing +x; objects stand on the floor
(z = 0) about 0.8 m in front of it, their front (−x of the object frame) facing
the robot, so the nominal pose is a pure translation. Both the nominal translation
(``FamilySpec.nominal_xyz``) and the noise (``FamilySpec.pose_noise``) are in each
family's spec (``dart_drake/families/<family>.py``), read at call time.

Noise (DexArt's where it has one; ours for the three new families, copied from the
family each one transfers from in the paper: trashcan←toilet, box←laptop,
dispenser←faucet):

=========  ===========================  =========
category   position noise (x and y)     yaw noise
=========  ===========================  =========
toilet     uniform ±0.20 m              ±45°
laptop     uniform ±0.10 m              ±60°
faucet     uniform 0 … +0.10 m          ±90°
bucket     uniform ±0.05 m              0°
trashcan   uniform ±0.20 m              ±45°
box        uniform ±0.10 m              ±60°
dispenser  uniform 0 … +0.10 m          ±90°
=========  ===========================  =========

Yaw is about the object's vertical axis through its origin; z is never perturbed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw


@dataclass(frozen=True)
class PoseNoise:
    """Uniform position noise per horizontal axis in [xy_low, xy_high] (m) and yaw
    noise in [-yaw, yaw] (rad)."""

    xy_low: float
    xy_high: float
    yaw: float

    def __post_init__(self) -> None:
        if not self.xy_low <= self.xy_high:
            raise ValueError(f"xy_low must be <= xy_high, got {self.xy_low}, {self.xy_high}")
        if self.yaw < 0.0:
            raise ValueError(f"yaw must be >= 0, got {self.yaw}")


def nominal_pose(category: str) -> RigidTransform:
    """The family's nominal object pose (a translation, ``FamilySpec.nominal_xyz``)."""
    from dart_drake.families import get_family

    return RigidTransform(list(get_family(category).nominal_xyz))


def pose_noise(category: str) -> PoseNoise:
    """The family's pose randomisation (``FamilySpec.pose_noise``)."""
    from dart_drake.families import get_family

    return get_family(category).pose_noise


def sample_object_pose(category: str, rng: np.random.Generator) -> RigidTransform:
    """X_WO = nominal translation + (dx, dy, 0), rotated by a yaw about the object's
    vertical axis (composed after the nominal rotation)."""
    from dart_drake.families import family_names

    if category not in family_names():
        raise ValueError(f"category must be one of {list(family_names())}, got {category!r}")
    noise = pose_noise(category)
    dx, dy = rng.uniform(noise.xy_low, noise.xy_high, size=2)
    yaw = float(rng.uniform(-noise.yaw, noise.yaw)) if noise.yaw > 0.0 else 0.0
    nominal = nominal_pose(category)
    rotation = nominal.rotation().multiply(RollPitchYaw(0.0, 0.0, yaw).ToRotationMatrix())
    return RigidTransform(rotation, nominal.translation() + np.array([dx, dy, 0.0]))
