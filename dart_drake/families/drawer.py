"""Drawer: pull a cabinet's top drawer out (a prismatic joint; ours, no DexArt
counterpart and no transfer pair — no other family has a sliding part).

The reward: two finger groups on the drawer are firm contact (the oracle's hook behind
the handle pulls without the palm, as the toilet's lid hook), no negative-progress term
(a closed drawer cannot be pushed further in). The pose noise: the box's position noise
and half its yaw, since the drawer is pulled straight out along its axis. The oracle:
``dart_drake.oracle.drawer`` (the stroke controller with a sliding motion model).
"""

from __future__ import annotations

import numpy as np

from dart_drake.families.spec import FamilySpec
from dart_drake.families.view import FamilyView
from dart_drake.ltl.task_propositions import FamilyPropositions
from dart_drake.models.objects import drawer as model
from dart_drake.models.objects.poses import PoseNoise
from dart_drake.oracle.drawer import SlideOracle, drawer_strokes
from dart_drake.systems.rewards import FamilyReward
from dart_drake.tasks.drawer import DrawerTask

SPEC = FamilySpec(
    name="drawer",
    model=model.FAMILY,
    counts=(11, 6),
    task_cls=DrawerTask,
    propositions=FamilyPropositions("drawer_approached", "handle_grasped", "drawer_opened"),
    reward=FamilyReward(min_fingers=2, require_palm=False, penalty_scale=0.01),
    oracle_strokes=drawer_strokes,
    oracle_factory=SlideOracle,
    pose_noise=PoseNoise(-0.10, 0.10, np.deg2rad(30.0)),
    # the cabinet's front and the drawer pulled out towards the robot (x down to 0.09 m
    # at full travel under the pose noise), with room above for the hand.
    view=FamilyView(target=(0.70, 0.00, 0.28),
                    azimuth_deg=115.0, elevation_deg=38.0, distance=1.00,
                    crop_lower=(0.05, -0.70, 0.005), crop_upper=(1.35, 0.70, 1.00)),
)
