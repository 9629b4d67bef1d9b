"""Faucet: turn the handle a quarter turn (DexArt's faucet; the reward's progress term
pays the turned angle, ``TurnTask.reward_progress``)."""

from __future__ import annotations

import numpy as np

from dart_drake.families.spec import FamilySpec
from dart_drake.families.view import FamilyView
from dart_drake.ltl.task_propositions import FamilyPropositions
from dart_drake.models.objects import faucet as model
from dart_drake.models.objects.poses import PoseNoise
from dart_drake.oracle.params import turn_strokes
from dart_drake.systems.rewards import FamilyReward
from dart_drake.tasks.faucet import FaucetTask

SPEC = FamilySpec(
    name="faucet",
    model=model.FAMILY,
    counts=(11, 7),
    task_cls=FaucetTask,
    propositions=FamilyPropositions("faucet_approached", "handle_grasped", "handle_turned"),
    reward=FamilyReward(min_fingers=2, require_palm=True, penalty_scale=0.01),
    oracle_strokes=turn_strokes,
    pose_noise=PoseNoise(0.0, 0.10, np.deg2rad(90.0)),
    view=FamilyView(target=(0.80, 0.03, 0.16),
                    azimuth_deg=115.0, elevation_deg=40.0, distance=0.48,
                    crop_lower=(0.45, -0.35, 0.005), crop_upper=(1.25, 0.45, 0.85)),
)
