"""Faucet: turn the handle."""

from __future__ import annotations

from dart_drake.tasks.base import TurnTask


class FaucetTask(TurnTask):
    """Turn on a faucet by turning its handle about the column axis.

    **Task Description:** the hand reaches the handle on top of the faucet (a lever,
    a paddle, a cross or a knob), grasps or pushes it and turns it by a quarter turn.

    **Randomizations:** the instance; position offset uniform in [0, 0.1] m in x and
    in y, yaw ±90° around the nominal pose (the family spec) (DexArt's faucet noise).

    **Success:** turned > 1.5 rad, turned = q − q_start (q_start = 0, q_goal = π/2,
    the upper limit); ``progress`` = turned / (π/2) clipped to [0, 1].

    **Propositions:** ``faucet_approached`` palm within 0.2 m of the handle frame;
    ``handle_grasped`` ≥ 2 finger groups and the palm touch the handle;
    ``handle_turned`` the success predicate; ``arm_contact``; ``hand_released``.
    """

    family = "faucet"
