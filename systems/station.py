"""The station: plant + scene graph + robot + one object + the depth/label camera.

``MakeStation(scenario, meshcat=None)`` returns a Diagram named ``station`` whose
exported ports are

================================  ======  ==============================================
port                              kind    what
================================  ======  ==============================================
``arm.desired_state``             input   UR10e PD targets [q(6); v(6)]
``hand.desired_state``            input   Shadow Hand PD targets [q(20); v(20)], actuated
                                          joints in ``ShadowHand.actuated_joints`` order
``plant_state``                   output  the whole plant's [q; v]
``body_poses``                    output  every body's pose in the world
``contact_results``               output  the plant's ContactResults
``camera.depth_image``            output  ImageDepth32F (metres, +inf where nothing)
``camera.label_image``            output  ImageLabel16I (render labels, systems/labels.py)
``camera.rgb_image``              output  ImageRgba8U, only when ``camera.rgb`` is set
``X_WCamera``                     output  pose of the camera body in the world
================================  ======  ==============================================

``build_station`` does the same and also returns the handles (plant, robot, object)
that tasks, rewards and the command interface need.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    Box,
    MakeRenderEngineVtk,
    Meshcat,
    MeshcatVisualizer,
    RenderEngineVtkParams,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
)
from pydrake.multibody.tree import (
    Body,
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.sensors import RgbdSensor

from dart_drake.models.robot import ROBOT_HOME_ARM_Q, Robot, add_robot
from dart_drake.systems import labels
from dart_drake.systems.perception_proxies import (
    merge_perception_per_body,
    use_low_poly_perception,
)
from dart_drake.systems.scenario import Scenario
from dart_drake.systems.settable_pose import add_floor, filter_for_locked_joints


@dataclass
class PlaceholderObject:
    """A fixed box with a 'lid' plate, used when no object instance is given."""

    instance_id: str
    category: str
    model_instance: object
    base_body: Body
    functional_bodies: list[Body]
    joint: RevoluteJoint | None = None
    q_start: float = 0.0
    q_goal: float = 0.0


@dataclass
class Station:
    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    robot: Robot
    obj: object
    sensor: RgbdSensor
    scenario: Scenario
    visualizer: MeshcatVisualizer | None = None
    #: the floor's locking joint (object_base "planar"; see systems/settable_pose.py)
    floor_joint: PrismaticJoint | None = None

    @property
    def base_joint(self):
        """The object's planar base joint (object_base "planar", fixed objects), or None."""
        return getattr(self.obj, "base_joint", None)


def _add_placeholder(plant: MultibodyPlant, X_WO: RigidTransform) -> PlaceholderObject:
    inst = plant.AddModelInstance("placeholder_box")
    size = np.array([0.3, 0.3, 0.25])
    G = SpatialInertia.MakeFromCentralInertia(2.0, np.zeros(3),
                                              UnitInertia.SolidBox(*size) * 2.0)
    base = plant.AddRigidBody("box_base", inst, G)
    lid = plant.AddRigidBody("box_lid", inst, SpatialInertia.SolidBoxWithMass(
        0.2, size[0], size[1], 0.02))
    plant.WeldFrames(plant.world_frame(), base.body_frame(), X_WO)
    plant.WeldFrames(base.body_frame(), lid.body_frame(), RigidTransform([0, 0, size[2] + 0.01]))
    friction = CoulombFriction(0.8, 0.6)
    plant.RegisterCollisionGeometry(base, RigidTransform([0, 0, size[2] / 2]), Box(*size),
                                    "box_base", friction)
    plant.RegisterVisualGeometry(base, RigidTransform([0, 0, size[2] / 2]), Box(*size),
                                 "box_base", np.array([0.6, 0.6, 0.7, 1.0]))
    lid_shape = Box(size[0], size[1], 0.02)
    plant.RegisterCollisionGeometry(lid, RigidTransform(), lid_shape, "box_lid", friction)
    plant.RegisterVisualGeometry(lid, RigidTransform(), lid_shape, "box_lid",
                                 np.array([0.2, 0.6, 0.3, 1.0]))
    return PlaceholderObject("placeholder/box", "placeholder", inst, base, [lid])


def _add_object(plant: MultibodyPlant, scene_graph: SceneGraph, scenario: Scenario):
    X_WO = scenario.object_pose.GetDeterministicValue()
    if not scenario.object_instance:
        obj = _add_placeholder(plant, X_WO)
        return obj
    from dart_drake.models.objects.registry import add_object

    return add_object(plant, scenario.object_instance, X_WO, scene_graph=None,
                      base=scenario.object_base)


def _label_scene(plant: MultibodyPlant, scene_graph: SceneGraph, robot: Robot, obj) -> None:
    labels.label_bodies(scene_graph, plant, robot.arm_bodies, labels.ARM)
    labels.label_model_instance(scene_graph, plant, robot.hand_instance, labels.HAND)
    functional = {b.index() for b in obj.functional_bodies}
    rest = [plant.get_body(b) for b in plant.GetBodyIndices(obj.model_instance)
            if b not in functional]
    labels.label_bodies(scene_graph, plant, rest, labels.OBJECT)
    labels.label_bodies(scene_graph, plant, obj.functional_bodies, labels.FUNCTIONAL)
    labels.label_bodies(scene_graph, plant, [plant.world_body()], labels.BACKGROUND)


def _add_camera(builder: DiagramBuilder, scene_graph: SceneGraph, plant: MultibodyPlant,
                scenario: Scenario) -> RgbdSensor:
    cfg = scenario.camera
    # Mesa's software rasteriser: one thread renders our small frames fastest and keeps
    # each worker process on its own core (the user's setting wins).
    os.environ.setdefault("LP_NUM_THREADS", "0")
    params = cfg.renderer_class
    if not isinstance(params, RenderEngineVtkParams):
        raise ValueError(f"camera.renderer_class must be RenderEngineVtkParams, got {params!r}")
    if not scene_graph.HasRenderer(cfg.renderer_name):
        scene_graph.AddRenderer(cfg.renderer_name, MakeRenderEngineVtk(params))
    color, depth = cfg.MakeCameras()
    X_PB = cfg.X_PB.GetDeterministicValue()
    parent = plant.world_frame()
    if cfg.X_PB.base_frame:
        parent = plant.GetFrameByName(cfg.X_PB.base_frame)
    sensor = RgbdSensor(parent_id=plant.GetBodyFrameIdOrThrow(parent.body().index()),
                        X_PB=parent.GetFixedPoseInBodyFrame() @ X_PB,
                        color_camera=color, depth_camera=depth)
    builder.AddNamedSystem("camera", sensor)
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    return sensor


def _set_initial_state(plant: MultibodyPlant, robot: Robot, obj, scenario: Scenario) -> None:
    arm_q = np.asarray(scenario.arm_q0 or ROBOT_HOME_ARM_Q, float)
    plant.SetDefaultPositions(robot.arm, arm_q)
    for joint, value in zip(robot.hand.actuated_joints, scenario.hand_q0, strict=False):
        joint.set_default_angle(float(value))
    # Coupled distal joints start equal to their drivers.
    for j1, j0 in robot.hand.coupled_pairs:
        j0.set_default_angle(j1.get_default_angle())
    joint = getattr(obj, "joint", None)
    if joint is not None:
        q0 = obj.q_start if np.isnan(scenario.object_q0) else scenario.object_q0
        joint.set_default_positions([float(q0)])


def build_station(scenario: Scenario | None = None, meshcat: Meshcat | None = None) -> Station:
    """Build the station diagram and return it with its handles."""
    scenario = Scenario() if scenario is None else scenario
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    robot = add_robot(plant, scenario.robot_base.GetDeterministicValue())
    floor_joint = add_floor(plant, locked=scenario.object_base == "planar")
    obj = _add_object(plant, scene_graph, scenario)
    merge_perception_per_body(plant, scene_graph, [plant.get_body(b) for m in (
        robot.arm, robot.hand_instance, obj.model_instance) for b in plant.GetBodyIndices(m)])
    use_low_poly_perception(plant, scene_graph)
    plant.Finalize()
    if floor_joint is not None:
        filter_for_locked_joints(plant, scene_graph, obj, floor_joint)
    _set_initial_state(plant, robot, obj, scenario)
    _label_scene(plant, scene_graph, robot, obj)
    if floor_joint is not None:
        labels.label_bodies(scene_graph, plant, [floor_joint.child_body()], labels.BACKGROUND)
    sensor = _add_camera(builder, scene_graph, plant, scenario)

    builder.ExportInput(plant.get_desired_state_input_port(robot.arm), "arm.desired_state")
    builder.ExportInput(plant.get_desired_state_input_port(robot.hand_instance),
                        "hand.desired_state")
    # Actuation inputs not driven by the PD controllers default to zero.
    builder.ExportOutput(plant.get_state_output_port(), "plant_state")
    builder.ExportOutput(plant.get_body_poses_output_port(), "body_poses")
    builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
    builder.ExportOutput(sensor.depth_image_32F_output_port(), "camera.depth_image")
    builder.ExportOutput(sensor.label_image_output_port(), "camera.label_image")
    if scenario.camera.rgb:
        builder.ExportOutput(sensor.color_image_output_port(), "camera.rgb_image")
    builder.ExportOutput(sensor.body_pose_in_world_output_port(), "X_WCamera")
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name("station")
    return Station(diagram, plant, scene_graph, robot, obj, sensor, scenario, visualizer,
                   floor_joint)


def MakeStation(scenario: Scenario | None = None, meshcat: Meshcat | None = None) -> Diagram:
    """The station diagram (see the module docstring for its ports)."""
    return build_station(scenario, meshcat).diagram
