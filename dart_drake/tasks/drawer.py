"""Drawer: pull the drawer open."""

from __future__ import annotations

from dart_drake.tasks.base import ArticulatedTask


class DrawerTask(ArticulatedTask):
    """Pull a cabinet's top drawer open.

    **Task Description:** the hand reaches the drawer's handle on its front (a bar, a
    knob or a tab), hooks or grasps it and pulls the drawer straight out towards the
    robot along its prismatic joint.

    **Randomizations:** the instance; position uniform ±0.1 m in x and y, yaw ±30°
    around ``NOMINAL_POSE["drawer"]``.

    **Success:** progress ≥ 0.8 (the drawer pulled out by at least 80 % of its travel),
    with q_start = 0 (closed) and q_goal = ``travel`` (m, the upper limit); progress =
    q / travel clipped to [0, 1] (the joint position is a translation in metres).

    **Propositions:** ``drawer_approached`` palm within 0.2 m of the handle frame;
    ``handle_grasped`` ≥ 2 finger groups and the palm touch the drawer;
    ``drawer_opened`` the success predicate; ``arm_contact``; ``hand_released``.
    """

    family = "drawer"
    success_progress = 0.8

    def is_success(self, plant_context) -> bool:
        return self.progress(plant_context) >= self.success_progress
