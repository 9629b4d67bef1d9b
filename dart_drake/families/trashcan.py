"""Trashcan: open the hinged lid (transfers from the toilet: its reward and pose noise)."""

from __future__ import annotations

import functools

import numpy as np

from dart_drake.families.spec import FamilySpec
from dart_drake.families.view import FamilyView
from dart_drake.ltl.task_propositions import FamilyPropositions
from dart_drake.models.objects import trashcan as model
from dart_drake.models.objects.poses import PoseNoise
from dart_drake.oracle.params import lid_strokes
from dart_drake.systems.rewards import FamilyReward
from dart_drake.tasks.trashcan import TrashcanTask

SPEC = FamilySpec(
    name="trashcan",
    model=model.FAMILY,
    counts=(11, 6),
    task_cls=TrashcanTask,
    propositions=FamilyPropositions("trashcan_approached", "lid_grasped", "lid_opened"),
    reward=FamilyReward(min_fingers=2, require_palm=False, penalty_scale=0.005,
                        negative_progress=True),
    oracle_strokes=functools.partial(lid_strokes, lean=-0.5),
    pose_noise=PoseNoise(-0.20, 0.20, np.deg2rad(45.0)),
    view=FamilyView(target=(0.80, 0.00, 0.40),
                    azimuth_deg=115.0, elevation_deg=35.0, distance=1.15,
                    crop_lower=(0.10, -0.70, 0.005), crop_upper=(1.50, 0.70, 1.55),
                    start_palm_height=0.85),
    transfers_from="toilet",
)
