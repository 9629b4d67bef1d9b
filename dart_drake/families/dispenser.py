"""Dispenser: turn the pump head (transfers from the faucet: its reward and pose noise)."""

from __future__ import annotations

import numpy as np

from dart_drake.families.spec import FamilySpec
from dart_drake.families.view import FamilyView
from dart_drake.ltl.task_propositions import FamilyPropositions
from dart_drake.models.objects import dispenser as model
from dart_drake.models.objects.poses import PoseNoise
from dart_drake.oracle.params import turn_strokes
from dart_drake.systems.rewards import FamilyReward
from dart_drake.tasks.dispenser import DispenserTask

SPEC = FamilySpec(
    name="dispenser",
    model=model.FAMILY,
    counts=(11, 6),
    task_cls=DispenserTask,
    propositions=FamilyPropositions("dispenser_approached", "pump_grasped", "pump_turned"),
    reward=FamilyReward(min_fingers=2, require_palm=True, penalty_scale=0.01),
    oracle_strokes=turn_strokes,
    pose_noise=PoseNoise(0.0, 0.10, np.deg2rad(90.0)),
    view=FamilyView(target=(0.82, 0.03, 0.20),
                    azimuth_deg=115.0, elevation_deg=40.0, distance=0.50,
                    crop_lower=(0.50, -0.20, 0.005), crop_upper=(1.10, 0.40, 0.85)),
    transfers_from="faucet",
)
