"""Trashcan: open the lid."""

from __future__ import annotations

from dart_drake.tasks.base import ArticulatedTask


class TrashcanTask(ArticulatedTask):
    """Open the lid of a trashcan.

    **Task Description:** the hand reaches the lid's handle at the front (a bar, a
    tab or a knob), grasps it and swings the lid up about its back hinge until open.

    **Randomizations:** the instance; position uniform ±0.2 m in x and y, yaw ±45°
    around the nominal pose (the family spec) (as the toilet, the family it transfers from).

    **Success:** lid progress > 0.95 with q_start = 0 and q_goal = ``open_angle``.

    **Propositions:** ``trashcan_approached`` palm within 0.1 m of the handle frame;
    ``lid_grasped`` ≥ 2 finger groups and the palm touch the lid; ``lid_opened`` the
    success predicate; ``arm_contact``; ``hand_released``.
    """

    family = "trashcan"
