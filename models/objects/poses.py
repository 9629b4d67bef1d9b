"""Nominal object placement and the per-task pose randomisation at reset.

The robot base is at the world origin facing +x; objects stand on the floor
(z = 0) about 0.8 m in front of it, their front (−x of the object frame) facing
the robot, so the nominal pose is a pure translation. ``NOMINAL_POSE`` is a module
dict so the station can adjust it (``sample_object_pose`` reads it at call time).

Noise (DexArt's where it has one; ours for the three new families, copied from the
family each one transfers from in the paper: trashcan←toilet, box←laptop,
dispenser←faucet; the drawer's own: the box's position noise, half its yaw, since a
drawer is pulled straight out along its axis and a cabinet turned by 60° would put
its handle out of the arm's reach along that axis):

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
drawer     uniform ±0.10 m              ±30°
=========  ===========================  =========

Yaw is about the object's vertical axis through its origin; z is never perturbed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw

NOMINAL_POSE: dict[str, RigidTransform] = {
    c: RigidTransform([0.8, 0.0, 0.0])
    for c in ("toilet", "laptop", "faucet", "bucket", "trashcan", "box", "dispenser",
              "drawer")}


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


POSE_NOISE: dict[str, PoseNoise] = {
    "toilet": PoseNoise(-0.20, 0.20, np.deg2rad(45.0)),
    "laptop": PoseNoise(-0.10, 0.10, np.deg2rad(60.0)),
    "faucet": PoseNoise(0.0, 0.10, np.deg2rad(90.0)),
    "bucket": PoseNoise(-0.05, 0.05, 0.0),
    "trashcan": PoseNoise(-0.20, 0.20, np.deg2rad(45.0)),
    "box": PoseNoise(-0.10, 0.10, np.deg2rad(60.0)),
    "dispenser": PoseNoise(0.0, 0.10, np.deg2rad(90.0)),
    "drawer": PoseNoise(-0.10, 0.10, np.deg2rad(30.0)),
}


def sample_object_pose(category: str, rng: np.random.Generator) -> RigidTransform:
    """X_WO = nominal translation + (dx, dy, 0), rotated by a yaw about the object's
    vertical axis (composed after the nominal rotation)."""
    if category not in POSE_NOISE:
        raise ValueError(f"category must be one of {list(POSE_NOISE)}, got {category!r}")
    noise = POSE_NOISE[category]
    dx, dy = rng.uniform(noise.xy_low, noise.xy_high, size=2)
    yaw = float(rng.uniform(-noise.yaw, noise.yaw)) if noise.yaw > 0.0 else 0.0
    nominal = NOMINAL_POSE[category]
    rotation = nominal.rotation().multiply(RollPitchYaw(0.0, 0.0, yaw).ToRotationMatrix())
    return RigidTransform(rotation, nominal.translation() + np.array([dx, dy, 0.0]))
