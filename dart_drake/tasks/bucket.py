"""Bucket: raise the handle and lift the bucket."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from dart_drake.tasks.base import ArticulatedTask


class BucketTask(ArticulatedTask):
    """Raise a bucket's bail handle and lift the bucket by it.

    **Task Description:** the bucket stands free on the floor with its handle lowered
    towards the robot. The hand reaches the handle's grip, raises the handle to
    upright and lifts the bucket off the floor.

    **Randomizations:** the instance; position uniform ±0.05 m in x and y, no yaw
    noise (DexArt's bucket noise) around the nominal pose.

    **Success:** handle progress > 0.7 (q_start = −1.25 rad lowered, q_goal = 0
    upright, so |q| < 0.375 rad) and the bucket lifted > 0.25 m (height of its body
    frame above ``obj.rest_height``, the z of the pose it was added at).

    **Propositions:** ``bucket_approached`` palm within 0.1 m of the handle frame (the
    grip); ``handle_grasped`` ≥ 2 finger groups and the palm touch the handle;
    ``bucket_lifted`` the success predicate; ``arm_contact``; ``hand_released``.
    """

    family = "bucket"
    success_progress = 0.7
    success_lift: ClassVar[float] = 0.25

    def lift_height(self, plant_context) -> float:
        """Height of the bucket body above its rest height (m)."""
        z = self.obj.base_body.EvalPoseInWorld(plant_context).translation()[2]
        return float(z - self.obj.rest_height)

    def reward_extras(self, plant_context) -> dict[str, float]:
        """The lift and the bucket body's speed ‖v‖ + ‖ω‖ (DexArt's bucket terms)."""
        V = self.obj.base_body.EvalSpatialVelocityInWorld(plant_context)
        return {"lift": float(self.lift_height(plant_context)),
                "object_speed": float(np.linalg.norm(V.translational())
                                      + np.linalg.norm(V.rotational()))}

    def is_success(self, plant_context) -> bool:
        return (self.progress(plant_context) > self.success_progress
                and self.lift_height(plant_context) > self.success_lift)
