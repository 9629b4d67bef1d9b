"""Box: open the lid."""

from __future__ import annotations

from dart_drake.tasks.base import ArticulatedTask


class BoxTask(ArticulatedTask):
    """Open the lid of a storage box.

    **Task Description:** the hand reaches the lid's front handle (a lip, a knob or
    a strap), lifts it and swings the lid about its back hinge until it is open.

    **Randomizations:** the instance; position uniform ±0.1 m in x and y, yaw ±60°
    around the nominal pose (the family spec) (as the laptop, the family it transfers from).

    **Success:** lid progress > 0.95 with q_start = 0 and q_goal = ``open_angle``.

    **Propositions:** ``box_approached`` palm within 0.1 m of the handle frame;
    ``lid_grasped`` ≥ 2 finger groups and the palm touch the lid; ``lid_opened`` the
    success predicate; ``arm_contact``; ``hand_released``.
    """

    family = "box"
