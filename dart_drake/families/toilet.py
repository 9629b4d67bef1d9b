"""Toilet: open the lid (DexArt's toilet). The long lid needs the oracle's hand to lean back
fastest (``lean=-0.8``); the reset pose starts higher (palm at 0.95 m)."""

from __future__ import annotations

import functools

import numpy as np

from dart_drake.families.spec import FamilySpec
from dart_drake.families.view import FamilyView
from dart_drake.ltl.task_propositions import FamilyPropositions
from dart_drake.models.objects import toilet as model
from dart_drake.models.objects.poses import PoseNoise
from dart_drake.oracle.params import lid_strokes
from dart_drake.systems.rewards import FamilyReward
from dart_drake.tasks.toilet import ToiletTask

SPEC = FamilySpec(
    name="toilet",
    model=model.FAMILY,
    counts=(17, 11),
    task_cls=ToiletTask,
    propositions=FamilyPropositions("toilet_approached", "lid_grasped", "lid_opened"),
    reward=FamilyReward(min_fingers=2, require_palm=False, penalty_scale=0.005,
                        negative_progress=True),
    oracle_strokes=functools.partial(lid_strokes, lean=-0.8),
    pose_noise=PoseNoise(-0.20, 0.20, np.deg2rad(45.0)),
    view=FamilyView(target=(0.80, 0.00, 0.35),
                    azimuth_deg=115.0, elevation_deg=35.0, distance=1.15,
                    crop_lower=(0.10, -0.90, 0.005), crop_upper=(1.70, 0.90, 1.50),
                    start_palm_height=0.95),
)
