"""Task definitions, one class per object family (Task Description / Randomizations /
Success / Propositions in each class docstring)."""

from __future__ import annotations

from dart_drake.tasks.base import ArticulatedTask, ContactSummary, TurnTask
from dart_drake.tasks.box import BoxTask
from dart_drake.tasks.bucket import BucketTask
from dart_drake.tasks.dispenser import DispenserTask
from dart_drake.tasks.drawer import DrawerTask
from dart_drake.tasks.faucet import FaucetTask
from dart_drake.tasks.laptop import LaptopTask
from dart_drake.tasks.toilet import ToiletTask
from dart_drake.tasks.trashcan import TrashcanTask

TASKS: dict[str, type[ArticulatedTask]] = {
    "toilet": ToiletTask, "laptop": LaptopTask, "faucet": FaucetTask, "bucket": BucketTask,
    "trashcan": TrashcanTask, "box": BoxTask, "dispenser": DispenserTask,
    "drawer": DrawerTask}


def make_task(plant, obj, palm_body, finger_bodies, arm_bodies, palm_point=None,
              hand_bodies=None) -> ArticulatedTask:
    """The task of ``obj.category`` (``TASKS[obj.category](...)``)."""
    if obj.category not in TASKS:
        raise ValueError(f"obj.category must be one of {list(TASKS)}, got {obj.category!r}")
    return TASKS[obj.category](plant, obj, palm_body, finger_bodies, arm_bodies, palm_point,
                               hand_bodies)


__all__ = ["ArticulatedTask", "ContactSummary", "TurnTask", "TASKS", "make_task",
           "BoxTask", "BucketTask", "DispenserTask", "DrawerTask", "FaucetTask", "LaptopTask",
           "ToiletTask", "TrashcanTask"]
