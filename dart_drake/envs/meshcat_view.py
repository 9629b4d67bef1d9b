"""Meshcat framing of an episode: the camera on the robot and the object.

Meshcat's default camera sits far from the origin, so a replay of the station opens with
the scene small in the distance. :func:`frame_robot_and_object` points the camera at the
middle of the robot's palm, its base and the object and backs it off just enough to see
all three (``Meshcat.SetCameraPose``: a static HTML export keeps the pose).
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Meshcat

from dart_drake.envs.privileged import Privileged

#: Direction from the scene's centre to the camera (world frame: in front of the robot
#: on its right, looking down about 30 degrees).
VIEW_DIRECTION = np.array([0.55, -1.0, 0.65])


def framing(view: Privileged, margin: float = 0.35) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, target) in world for the episode of ``view``."""
    points = np.array([view.object_pose().translation(),
                       view.robot.palm_body.EvalPoseInWorld(view.plant_context).translation(),
                       view.scenario.robot_base.GetDeterministicValue().translation()])
    target = points.mean(axis=0)
    radius = float(np.linalg.norm(points - target, axis=1).max()) + margin
    direction = VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION)
    # a 75-degree vertical field of view sees a sphere of radius r from ~1.6 r
    return target + 1.6 * radius * direction, target


def frame_robot_and_object(meshcat: Meshcat, view: Privileged) -> tuple[np.ndarray, np.ndarray]:
    """Point ``meshcat``'s camera at the robot and the object (returns position, target)."""
    position, target = framing(view)
    meshcat.SetCameraPose(position, target)
    return position, target


__all__ = ["VIEW_DIRECTION", "frame_robot_and_object", "framing"]
