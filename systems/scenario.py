"""The station's scenario: a typed dataclass, loadable from YAML.

Load a named scenario from a YAML file of ``name: {fields...}`` maps with
``load_scenario(filename, scenario_name)`` (``pydrake.common.yaml.yaml_load_typed``
underneath, so unknown keys are errors and omitted keys keep their defaults).

A Scenario makes no random choice and so has no seed: the station it builds is a
function of its fields. Episode randomness (the object pose, the instruction, the
point-cloud seed) comes from the Gymnasium env's ``reset(seed)``
(dart_drake/envs/dart_env.py), the one seed source of an episode.
"""


import dataclasses as dc
import math

import numpy as np
from pydrake.common.schema import Rotation, Transform
from pydrake.common.yaml import yaml_load_typed
from pydrake.geometry import RenderEngineVtkParams
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.sensors import CameraConfig

from dart_drake.models.objects.registry import parse_instance_id

#: DexArt's camera: 64x64, vertical field of view 69.4 deg.
DEFAULT_FOV_Y_DEG = 69.4
CONTACT_APPROXIMATIONS = ("sap", "lagged", "similar")
OBJECT_BASES = ("weld", "planar")


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> RigidTransform:
    """Pose of a Drake camera body at ``eye`` looking at ``target``.

    Drake's camera frame: +z along the optical axis, +x to the right, +y down.
    """
    eye = np.asarray(eye, float)
    z = np.asarray(target, float) - eye
    if np.linalg.norm(z) < 1e-9:
        raise ValueError(f"look_at: eye {eye.tolist()} equals target")
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, float))
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("look_at: viewing direction is parallel to 'up'")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return RigidTransform(RotationMatrix(np.column_stack([x, y, z])), eye)


def _transform(X: RigidTransform) -> Transform:
    t = Transform()
    t.translation = X.translation()
    t.rotation = Rotation(X.rotation())
    return t


DEFAULT_CAMERA_EYE = (1.45, -0.75, 0.95)
DEFAULT_CAMERA_TARGET = (0.75, 0.0, 0.2)


def default_camera() -> CameraConfig:
    """One 64x64 depth + label camera (VTK, EGL backend) looking at the workspace."""
    return CameraConfig(
        name="camera", width=64, height=64,
        focal=CameraConfig.FovDegrees(y=DEFAULT_FOV_Y_DEG),
        z_near=0.05, z_far=4.0, clipping_near=0.01, clipping_far=10.0,
        X_PB=_transform(look_at(DEFAULT_CAMERA_EYE, DEFAULT_CAMERA_TARGET)),
        renderer_name="vtk", renderer_class=RenderEngineVtkParams(backend="EGL"),
        rgb=False, depth=True, label=True, fps=25.0)


def default_plant_config() -> MultibodyPlantConfig:
    # The fastest configuration found stable by benchmarks/physics.py (results/physics.json,
    # results/physics.md): 5 ms steps (8 per 40 ms control step), SAP's "similar" model.
    return MultibodyPlantConfig(time_step=0.005, contact_model="point",
                                discrete_contact_approximation="similar")


def _default_object_pose() -> Transform:
    return _transform(RigidTransform([0.75, 0.0, 0.0]))


@dc.dataclass
class Scenario:
    """Everything that defines one station.

    Fields:
      plant_config: the MultibodyPlant's time step and contact model; the contact
        approximation must be one of sap/lagged/similar (the hand's coupler
        constraints need a SAP-family solver).
      robot_base: pose of ``ur10e_base`` in the world.
      arm_q0: the UR10e's 6 initial joint angles [rad]; empty = the home pose.
      hand_q0: the Shadow Hand's 20 actuated joint angles [rad]; empty = open hand.
      object_instance: an object instance id (``laptop/seen/007``); empty = a
        placeholder box.
      object_pose: pose of the object's base in the world.
      object_q0: initial angle of the object's functional joint; NaN = its start.
      object_base: "weld" (the object's base is welded at object_pose) or "planar"
        (on a locked planar joint, so ``set_object_pose`` can move it per episode in
        the same diagram; what the Gymnasium envs use).
      camera: the depth + label camera (Drake's CameraConfig: size, intrinsics,
        pose, renderer). The renderer must be a VTK one.

    Invalid values raise ValueError naming the field and the value, at construction
    and in :func:`load_scenario` (an ``object_instance`` of an unknown family or not of
    the form ``<family>/<seen|unseen>/<index of 3+ digits>`` included).
    """

    plant_config: MultibodyPlantConfig = dc.field(default_factory=default_plant_config)
    robot_base: Transform = dc.field(default_factory=Transform)
    arm_q0: list[float] = dc.field(default_factory=list)
    hand_q0: list[float] = dc.field(default_factory=list)
    object_instance: str = ""
    object_pose: Transform = dc.field(default_factory=_default_object_pose)
    object_q0: float = math.nan
    object_base: str = "weld"
    camera: CameraConfig = dc.field(default_factory=default_camera)

    def __post_init__(self) -> None:
        pc = self.plant_config
        if not pc.time_step > 0:
            raise ValueError(f"plant_config.time_step must be > 0 (a discrete plant), "
                             f"got {pc.time_step}")
        if pc.discrete_contact_approximation not in CONTACT_APPROXIMATIONS:
            raise ValueError("plant_config.discrete_contact_approximation must be one of "
                             f"{CONTACT_APPROXIMATIONS} (coupler constraints need SAP), "
                             f"got {pc.discrete_contact_approximation!r}")
        if self.arm_q0 and len(self.arm_q0) != 6:
            raise ValueError(f"arm_q0 must have 6 entries, got {len(self.arm_q0)}")
        if self.hand_q0 and len(self.hand_q0) != 20:
            raise ValueError(f"hand_q0 must have 20 entries, got {len(self.hand_q0)}")
        if not np.all(np.isfinite(self.arm_q0 + self.hand_q0)):
            raise ValueError(f"arm_q0/hand_q0 must be finite, got {self.arm_q0} {self.hand_q0}")
        if self.camera.width <= 0 or self.camera.height <= 0:
            raise ValueError(f"camera size must be positive, got "
                             f"{self.camera.width}x{self.camera.height}")
        if not (self.camera.depth and self.camera.label):
            raise ValueError("camera.depth and camera.label must both be true "
                             "(the point cloud needs both images)")
        if self.object_base not in OBJECT_BASES:
            raise ValueError(f"object_base must be one of {OBJECT_BASES}, got "
                             f"{self.object_base!r}")
        if self.object_base == "planar" and not self.object_instance:
            raise ValueError("object_base 'planar' needs an object_instance (the "
                             "placeholder box is welded)")
        if self.object_instance:
            try:
                parse_instance_id(self.object_instance)
            except ValueError as err:
                raise ValueError(f"object_instance {self.object_instance!r} is not an object "
                                 f"instance id: {err}") from None


def load_scenario(filename: str, scenario_name: str | None = None) -> Scenario:
    """Load a Scenario from YAML; ``scenario_name`` picks one top-level key."""
    scenario = yaml_load_typed(schema=Scenario, filename=filename, child_name=scenario_name,
                               defaults=Scenario())
    scenario.__post_init__()
    return scenario
