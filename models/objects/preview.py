"""Render one object instance with an RgbdSensor (VTK, EGL): colour and label images.

Used by the gallery script and the label tests. The scene is a plant with the
object, a floor slab and one camera looking at the object's front from the left
and above, framed on the model's bounding box.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    Box,
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    PerceptionProperties,
    RenderCameraCore,
    RenderEngineVtkParams,
    RenderLabel,
    Rgba,
    Role,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from dart_drake.models.objects.registry import (
    ObjectHandle,
    add_object,
    instance_model,
    joint_targets,
)

RENDERER = "object_preview_vtk"
FLOOR_LABEL = 0


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> RigidTransform:
    """Camera pose (Drake sensor convention: x right, y down, z forward)."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return RigidTransform(RotationMatrix(np.column_stack([x, y, z])), eye)


@dataclass
class PreviewScene:
    diagram: object
    plant: object
    sensor: RgbdSensor
    handle: ObjectHandle
    simulator: Simulator

    def set_joint(self, q: float) -> None:
        ctx = self.plant.GetMyMutableContextFromRoot(self.simulator.get_mutable_context())
        self.handle.set_joint_position(ctx, q)

    def images(self) -> tuple[np.ndarray, np.ndarray]:
        """(RGB uint8 H×W×3, render labels int32 H×W) at the current state."""
        ctx = self.sensor.GetMyContextFromRoot(self.simulator.get_context())
        rgba = self.sensor.color_image_output_port().Eval(ctx).data
        label = self.sensor.label_image_output_port().Eval(ctx).data
        return np.array(rgba[:, :, :3], dtype=np.uint8), np.array(label[:, :, 0], dtype=np.int32)


def default_view(instance_id: str, fov_y: float) -> tuple[np.ndarray, np.ndarray]:
    """(eye, target) framing the instance's bounding box (closed and open) from the
    front-right, above."""
    q_start, q_goal = joint_targets(instance_id)
    lo, hi = instance_model(instance_id).bounding_box((q_start, 0.5 * (q_start + q_goal), q_goal))
    centre = 0.5 * (lo + hi)
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    direction = np.array([-1.0, 0.8, 0.85])
    direction /= np.linalg.norm(direction)
    distance = 1.05 * radius / np.sin(fov_y / 2.0)
    return centre + distance * direction, centre


def build_preview_scene(instance_id: str, width: int = 320, height: int = 240,
                        fov_y: float = np.deg2rad(45.0), X_WO: RigidTransform | None = None,
                        eye=None, target=None, floor: bool = True) -> PreviewScene:
    """A plant (SAP, 4 ms) with the instance labelled, a floor and an RgbdSensor."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=0.004, discrete_contact_approximation="sap"), builder)
    X_WO = RigidTransform() if X_WO is None else X_WO
    handle = add_object(plant, instance_id, X_WO, scene_graph=scene_graph)
    if floor:
        source = plant.get_source_id()
        gid = plant.RegisterVisualGeometry(plant.world_body(), RigidTransform([0, 0, -0.005]),
                                           Box(4.0, 4.0, 0.01), "preview_floor",
                                           np.array([0.62, 0.6, 0.56, 1.0]))
        scene_graph.RemoveRole(source, gid, Role.kPerception)
        props = PerceptionProperties()
        props.AddProperty("label", "id", RenderLabel(FLOOR_LABEL))
        props.AddProperty("phong", "diffuse", Rgba(0.62, 0.6, 0.56, 1.0))
        scene_graph.AssignRole(source, gid, props)
    plant.Finalize()
    scene_graph.AddRenderer(RENDERER, MakeRenderEngineVtk(RenderEngineVtkParams(backend="EGL")))
    if eye is None or target is None:
        d_eye, d_target = default_view(instance_id, fov_y)
        eye = X_WO.multiply(d_eye) if eye is None else eye
        target = X_WO.multiply(d_target) if target is None else target
    core = RenderCameraCore(RENDERER, CameraInfo(width, height, fov_y),
                            ClippingRange(0.01, 10.0), RigidTransform())
    sensor = builder.AddSystem(RgbdSensor(
        scene_graph.world_frame_id(), look_at(eye, target),
        ColorRenderCamera(core), DepthRenderCamera(core, DepthRange(0.02, 9.0))))
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    return PreviewScene(diagram, plant, sensor, handle, simulator)


def render_instance(instance_id: str, q: float | None = None, width: int = 320,
                    height: int = 240) -> tuple[np.ndarray, np.ndarray]:
    """Colour and label images of one instance, joint at ``q`` (default q_start)."""
    scene = build_preview_scene(instance_id, width, height)
    if q is not None:
        scene.set_joint(q)
    return scene.images()
