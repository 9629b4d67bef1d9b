"""Box: open the hinged lid (transfers from the laptop: its reward and pose noise)."""

from __future__ import annotations

import functools

import numpy as np

from dart_drake.families.spec import FamilySpec
from dart_drake.families.view import FamilyView
from dart_drake.ltl.task_propositions import FamilyPropositions
from dart_drake.models.objects import box as model
from dart_drake.models.objects.poses import PoseNoise
from dart_drake.oracle.params import lid_strokes
from dart_drake.systems.rewards import FamilyReward
from dart_drake.tasks.box import BoxTask

SPEC = FamilySpec(
    name="box",
    model=model.FAMILY,
    counts=(11, 6),
    task_cls=BoxTask,
    propositions=FamilyPropositions("box_approached", "lid_grasped", "lid_opened"),
    reward=FamilyReward(min_fingers=2, require_palm=True, penalty_scale=0.01,
                        negative_progress=True),
    oracle_strokes=functools.partial(lid_strokes, lean=-0.5),
    pose_noise=PoseNoise(-0.10, 0.10, np.deg2rad(60.0)),
    view=FamilyView(target=(0.80, 0.00, 0.22),
                    azimuth_deg=115.0, elevation_deg=38.0, distance=0.95,
                    crop_lower=(0.10, -0.75, 0.005), crop_upper=(1.50, 0.75, 1.00)),
    transfers_from="laptop",
)
