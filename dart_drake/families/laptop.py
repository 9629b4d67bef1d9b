"""Laptop: open the screen (DexArt's laptop)."""

from __future__ import annotations

import functools

import numpy as np

from dart_drake.families.spec import FamilySpec
from dart_drake.families.view import FamilyView
from dart_drake.ltl.task_propositions import FamilyPropositions
from dart_drake.models.objects import laptop as model
from dart_drake.models.objects.poses import PoseNoise
from dart_drake.oracle.params import lid_strokes
from dart_drake.systems.rewards import FamilyReward
from dart_drake.tasks.laptop import LaptopTask

SPEC = FamilySpec(
    name="laptop",
    model=model.FAMILY,
    counts=(11, 6),
    task_cls=LaptopTask,
    propositions=FamilyPropositions("laptop_approached", "screen_grasped", "screen_opened"),
    reward=FamilyReward(min_fingers=2, require_palm=True, penalty_scale=0.01,
                        negative_progress=True),
    oracle_strokes=functools.partial(lid_strokes, lean=-0.5),
    pose_noise=PoseNoise(-0.10, 0.10, np.deg2rad(60.0)),
    view=FamilyView(target=(0.82, 0.00, 0.12),
                    azimuth_deg=115.0, elevation_deg=45.0, distance=0.75,
                    crop_lower=(0.20, -0.60, 0.005), crop_upper=(1.40, 0.60, 0.90)),
)
