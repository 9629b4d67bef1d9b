"""Toilet: open the seat lid."""

from __future__ import annotations

from dart_drake.tasks.base import ArticulatedTask


class ToiletTask(ArticulatedTask):
    """Open the lid of a toilet.

    **Task Description:** the hand approaches the front edge of the closed seat lid,
    gets fingers and palm on it and swings it up about its back hinge until it is
    fully open (resting at its upper limit in front of the tank).

    **Randomizations:** the instance (a toilet of the seen or unseen split, see
    docs/objects.md); its position uniform ±0.2 m in x and y and its yaw ±45°
    around the nominal pose (the family spec).

    **Success:** lid progress > 0.95, progress = 1 − |q − q_goal| / |q_start − q_goal|
    clipped to [0, 1] with q_start = 0 (closed) and q_goal = the lid's upper limit.

    **Propositions:** ``toilet_approached`` palm within 0.1 m of the handle frame;
    ``lid_grasped`` ≥ 2 finger groups and the palm touch the lid; ``lid_opened`` the
    success predicate; ``arm_contact`` an arm body touches anything;
    ``hand_released`` no hand body touches the toilet.
    """

    family = "toilet"
