"""``Privileged``: the simulator state of a running episode, for privileged tools only
(the scripted oracle, contact probes, data capture, galleries) — never for a policy.

``DartEnv.privileged()`` (after ``reset``) returns one; it stays valid until the next
``reset`` (which may switch to another instance's diagram). Reading through it is the
documented way to look inside an episode; ``env.current`` (the ``EnvDiagram``) is an
implementation detail.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context

from dart_drake.models.objects.registry import ObjectHandle
from dart_drake.models.robot import Robot
from dart_drake.systems.scenario import Scenario
from dart_drake.systems.settable_pose import object_pose, set_object_pose
from dart_drake.tasks.base import ArticulatedTask


@dataclass(frozen=True)
class Privileged:
    """Handles on one episode's simulation.

    ``plant_context`` is the plant's (mutable) context inside the simulator's root
    context: writing to it changes the episode. ``task`` is the family's task on this
    plant (palm point: the palm centre); ``obj`` the object's handle (functional joint,
    bodies, grasp frame, params); ``scenario`` the station's scenario (start pose,
    camera, plant config).
    """

    instance_id: str
    plant: MultibodyPlant
    plant_context: Context
    scene_graph: SceneGraph
    robot: Robot
    obj: ObjectHandle
    task: ArticulatedTask
    scenario: Scenario
    _station: object

    def time(self) -> float:
        """Simulated time of the episode (s)."""
        return self.plant_context.get_time()

    def object_pose(self) -> RigidTransform:
        return object_pose(self._station, self.plant_context)

    def set_object_pose(self, X_WO: RigidTransform) -> None:
        set_object_pose(self._station, self.plant_context, X_WO)

    def state(self) -> np.ndarray:
        """The plant's [q; v] (a copy)."""
        return self.plant.GetPositionsAndVelocities(self.plant_context).copy()
