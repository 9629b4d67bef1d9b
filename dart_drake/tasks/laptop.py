"""Laptop: open the screen."""

from __future__ import annotations

from dart_drake.tasks.base import ArticulatedTask


class LaptopTask(ArticulatedTask):
    """Open the screen of a closed laptop.

    **Task Description:** the hand reaches the front edge of the closed screen, lifts
    it (the edge overhangs the base by ``front_lip`` as a finger hold) and swings it
    about the back hinge until it is fully open.

    **Randomizations:** the instance; position uniform ±0.1 m in x and y, yaw ±60°
    around the nominal pose (the family spec).

    **Success:** screen progress > 0.95 with q_start = 0 (closed) and q_goal =
    ``open_angle`` (the upper limit, 1.85–2.05 rad in the seen split).

    **Propositions:** ``laptop_approached`` palm within 0.2 m of the handle frame (as
    DexArt stages the laptop); ``screen_grasped`` ≥ 2 finger groups and the palm touch
    the screen; ``screen_opened`` the success predicate; ``arm_contact``;
    ``hand_released``.
    """

    family = "laptop"
