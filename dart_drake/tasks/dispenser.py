"""Dispenser: turn the pump head."""

from __future__ import annotations

from dart_drake.tasks.base import TurnTask


class DispenserTask(TurnTask):
    """Unlock a dispenser by turning its pump head about the pump axis.

    **Task Description:** the hand reaches the pump head (head and nozzle on a stem),
    grasps or pushes it and turns it by a quarter turn.

    **Randomizations:** the instance; position offset uniform in [0, 0.1] m in x and
    in y, yaw ±90° around the nominal pose (the family spec) (as the faucet, the family it
    transfers from).

    **Success:** turned > 1.5 rad (q_start = 0, q_goal = π/2, the upper limit);
    ``progress`` = turned / (π/2) clipped to [0, 1].

    **Propositions:** ``dispenser_approached`` palm within 0.1 m of the handle frame
    (the nozzle's middle); ``pump_grasped`` ≥ 2 finger groups and the palm touch the
    pump; ``pump_turned`` the success predicate; ``arm_contact``; ``hand_released``.
    """

    family = "dispenser"
