"""A stand-in robot for the task tests: free spheres for the palm and each finger
group, two spheres for the arm, a floor, and one object instance."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder

from dart_drake.families import get_family
from dart_drake.models.objects.registry import ObjectHandle, add_object
from dart_drake.tasks.base import FINGERS, ArticulatedTask

RADIUS = 0.005
FAR = np.array([5.0, 5.0, 3.0])


@dataclass
class Scene:
    plant: object
    context: object
    obj: ObjectHandle
    task: ArticulatedTask
    palm: object
    fingers: dict
    arm: list
    wrist: object = None

    def place(self, body, p_W) -> None:
        self.plant.SetFreeBodyPose(self.context, body, RigidTransform(np.asarray(p_W, float)))

    def park_all(self) -> None:
        bodies = [self.palm, *self.fingers.values(), *self.arm, self.wrist]
        for k, body in enumerate(bodies):
            self.place(body, FAR + [0.1 * k, 0.0, 0.0])

    def grasp_point(self) -> np.ndarray:
        return self.obj.grasp_frame.CalcPoseInWorld(self.context).translation()

    def set_joint(self, q: float) -> None:
        self.obj.set_joint_position(self.context, q)


def _sphere_body(plant, name: str, hydro: bool = False):
    instance = plant.AddModelInstance(name)
    body = plant.AddRigidBody(name, instance, SpatialInertia(0.05, np.zeros(3),
                                                   UnitInertia.SolidSphere(RADIUS)))
    props = ProximityProperties()
    AddContactMaterial(friction=CoulombFriction(1.0, 1.0), properties=props)
    if hydro:
        AddCompliantHydroelasticProperties(0.002, 1e6, props)
    plant.RegisterCollisionGeometry(body, RigidTransform(), Sphere(RADIUS), name, props)
    return body


def make_scene(instance_id: str, X_WO: RigidTransform | None = None,
               hydro_arm: bool = False) -> Scene:
    """Object + stand-in hand/arm; ``hydro_arm``: the arm spheres and the floor are
    hydroelastic (compliant vs rigid) so their contact is a hydroelastic one."""
    # use_sampled_output_ports=False: contact results from the current state, not the
    # last step (there is no step in these tests).
    config = MultibodyPlantConfig(time_step=0.004, discrete_contact_approximation="sap",
                                  use_sampled_output_ports=False,
                                  contact_model="hydroelastic_with_fallback" if hydro_arm
                                  else "point")
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(config, builder)
    floor = ProximityProperties()
    AddContactMaterial(friction=CoulombFriction(1.0, 1.0), properties=floor)
    if hydro_arm:
        AddRigidHydroelasticProperties(0.05, floor)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, -0.05]),
                                    Box(6.0, 6.0, 0.1), "floor", floor)
    obj = add_object(plant, instance_id, X_WO or RigidTransform([0.8, 0.0, 0.0]))
    palm = _sphere_body(plant, "palm")
    fingers = {f: _sphere_body(plant, f"finger_{f}") for f in FINGERS}
    arm = [_sphere_body(plant, f"arm_{k}", hydro=hydro_arm) for k in range(2)]
    wrist = _sphere_body(plant, "wrist")
    plant.Finalize()
    diagram = builder.Build()
    root_context = diagram.CreateDefaultContext()
    context = plant.GetMyMutableContextFromRoot(root_context)
    task = get_family(obj.category).task_cls(
        plant, obj, palm, {f: [b] for f, b in fingers.items()}, arm,
        hand_bodies=[palm, wrist, *fingers.values()])
    scene = Scene(plant, context, obj, task, palm, fingers, arm, wrist)
    scene.diagram, scene.root_context = diagram, root_context
    scene.park_all()
    return scene
