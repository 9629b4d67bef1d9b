"""Bucket: raise the bail and lift the bucket (DexArt's bucket: a free body; the reward's
lift terms, ``FamilyReward.lift_terms``, read ``BucketTask.reward_extras``)."""

from __future__ import annotations

from dart_drake.families.spec import FamilySpec
from dart_drake.families.view import FamilyView
from dart_drake.ltl.task_propositions import FamilyPropositions
from dart_drake.models.objects import bucket as model
from dart_drake.models.objects.poses import PoseNoise
from dart_drake.oracle.params import bucket_strokes
from dart_drake.systems.rewards import FamilyReward
from dart_drake.tasks.bucket import BucketTask

SPEC = FamilySpec(
    name="bucket",
    model=model.FAMILY,
    counts=(11, 8),
    task_cls=BucketTask,
    propositions=FamilyPropositions("bucket_approached", "handle_grasped", "bucket_lifted"),
    reward=FamilyReward(min_fingers=3, require_palm=False, penalty_scale=0.1, lift_terms=True,
                        arm_contact_count=False),
    oracle_strokes=bucket_strokes,
    pose_noise=PoseNoise(-0.05, 0.05, 0.0),
    view=FamilyView(target=(0.80, 0.00, 0.25),
                    azimuth_deg=115.0, elevation_deg=35.0, distance=0.90,
                    crop_lower=(0.40, -0.45, 0.005), crop_upper=(1.20, 0.45, 1.30)),
)
