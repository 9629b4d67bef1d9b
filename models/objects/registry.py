"""Instance registry: stable instance ids, seeded parameters, and ``add_object``.

An instance id is ``"<category>/<split>/<index>"`` with a 3-digit index, e.g.
``laptop/seen/007``. Its parameters come from ``np.random.default_rng`` seeded by
the SHA-256 of the id string, so one id always gives bit-identical model text in
every process and on every machine (``splits.json`` holds the hashes that prove
it). ``list_instances`` returns the committed splits; any larger index is also a
valid id (the families generate as many instances as anyone wants).
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    Body,
    FixedOffsetFrame,
    Frame,
    Joint,
    ModelInstanceIndex,
    PlanarJoint,
)

from dart_drake.models.objects import (
    box,
    bucket,
    dispenser,
    drawer,
    faucet,
    laptop,
    toilet,
    trashcan,
)
from dart_drake.models.objects.common import Family
from dart_drake.models.objects.joints import FunctionalJoint, set_default_joint_position
from dart_drake.models.objects.sdf import ModelSpec
from dart_drake.systems.labels import FUNCTIONAL, OBJECT, label_bodies

FAMILIES: dict[str, Family] = {f.name: f for f in (
    toilet.FAMILY, laptop.FAMILY, faucet.FAMILY, bucket.FAMILY,
    trashcan.FAMILY, box.FAMILY, dispenser.FAMILY, drawer.FAMILY)}
CATEGORIES: tuple[str, ...] = tuple(FAMILIES)
SPLITS: tuple[str, ...] = ("seen", "unseen")
#: Committed split sizes (seen, unseen); at least DexArt's for its four categories.
COUNTS: dict[str, tuple[int, int]] = {
    "toilet": (17, 11), "faucet": (11, 7), "laptop": (11, 6), "bucket": (11, 8),
    "trashcan": (11, 6), "box": (11, 6), "dispenser": (11, 6), "drawer": (11, 6)}

_ID_RE = re.compile(r"^([a-z]+)/(seen|unseen)/(\d{3,})$")


def _check_category(category: str) -> Family:
    if category not in FAMILIES:
        raise ValueError(f"category must be one of {list(CATEGORIES)}, got {category!r}")
    return FAMILIES[category]


def parse_instance_id(instance_id: str) -> tuple[str, str, int]:
    """``"laptop/seen/007"`` -> ``("laptop", "seen", 7)``; ValueError if malformed."""
    m = _ID_RE.match(instance_id)
    if m is None:
        raise ValueError(f"instance_id must look like 'laptop/seen/007', got {instance_id!r}")
    _check_category(m.group(1))
    return m.group(1), m.group(2), int(m.group(3))


def list_instances(category: str, split: str) -> list[str]:
    """The committed instance ids of one category and split, in index order."""
    _check_category(category)
    if split not in SPLITS:
        raise ValueError(f"split must be one of {list(SPLITS)}, got {split!r}")
    n = COUNTS[category][SPLITS.index(split)]
    return [f"{category}/{split}/{i:03d}" for i in range(n)]


def all_instances() -> list[str]:
    return [i for c in CATEGORIES for s in SPLITS for i in list_instances(c, s)]


def instance_seed(instance_id: str) -> int:
    """64-bit seed from SHA-256 of the id (not Python's salted ``hash``)."""
    return int.from_bytes(hashlib.sha256(instance_id.encode("utf-8")).digest()[:8], "little")


def instance_params(instance_id: str) -> Any:
    """The parameters dataclass of an instance (deterministic in the id)."""
    category, split, index = parse_instance_id(instance_id)
    rng = np.random.default_rng(instance_seed(instance_id))
    return FAMILIES[category].sample(split, index, rng)


def model_name(instance_id: str) -> str:
    return instance_id.replace("/", "_")


def instance_model(instance_id: str, name: str | None = None) -> ModelSpec:
    category, _, _ = parse_instance_id(instance_id)
    return FAMILIES[category].build_model(instance_params(instance_id),
                                          name or model_name(instance_id))


def instance_sdf(instance_id: str, name: str | None = None) -> str:
    """SDFormat text of an instance (model name defaults to the id with '_')."""
    return instance_model(instance_id, name).to_sdf()


def geometry_hash(instance_id: str) -> str:
    """SHA-256 of the instance's canonical model text (primitives only, no meshes)."""
    return hashlib.sha256(instance_sdf(instance_id).encode("utf-8")).hexdigest()


def joint_targets(instance_id: str) -> tuple[float, float]:
    category, _, _ = parse_instance_id(instance_id)
    return FAMILIES[category].joint_targets(instance_params(instance_id))


def planar_coordinates(X_WF: RigidTransform, X_WO: RigidTransform) -> tuple[np.ndarray, float]:
    """(xy, yaw) of a planar joint on frame F that puts the object frame at ``X_WO``.

    ValueError if X_WO is not a translation in F's xy plane plus a rotation about F's z.
    """
    X_FO = X_WF.InvertAndCompose(X_WO)
    p, R = X_FO.translation(), X_FO.rotation().matrix()
    if abs(p[2]) > 1e-9 or abs(R[2, 2] - 1.0) > 1e-9:
        raise ValueError(f"object pose {X_WO} is not a planar (x, y, yaw) offset from the "
                         f"base plane {X_WF}")
    return p[:2].copy(), float(np.arctan2(R[1, 0], R[0, 0]))


@dataclass
class ObjectHandle:
    """Handles on one object added to a plant.

    ``joint``: the functional joint (revolute; prismatic for the drawer: positions in m,
    read and set them through ``dart_drake.models.objects.joints``); ``grasp_frame``: the frame on the
    functional part at its handle/functional point; ``X_WO``: the pose it was added
    at (for the free bucket: its default pose; ``rest_height`` is X_WO's z).
    """

    instance_id: str
    category: str
    model_instance: ModelInstanceIndex
    joint: FunctionalJoint
    functional_bodies: list[Body]
    base_body: Body
    q_start: float
    q_goal: float
    grasp_frame: Frame | None = None
    X_WO: RigidTransform = field(default_factory=RigidTransform)
    floating: bool = False
    params: Any = None
    #: the planar joint of the base when added with ``base="planar"`` (else None).
    base_joint: Joint | None = None

    @property
    def rest_height(self) -> float:
        return float(self.X_WO.translation()[2])

    def lock_base(self, plant_context) -> None:
        """Lock a ``base="planar"`` object's base joint in this context (SAP removes
        its dofs); locks are context data: call it after every context reset."""
        if self.base_joint is None:
            raise ValueError("lock_base needs an object added with base='planar'")
        self.base_joint.Lock(plant_context)

    def set_pose(self, plant_context, X_WO: RigidTransform) -> None:
        """Move a free (bucket) or ``base="planar"`` object in a context, at rest.

        ValueError for a planar base when ``X_WO`` is not an (x, y, yaw) pose at the
        base plane's height."""
        plant = self.base_body.GetParentPlant()
        if self.floating:
            plant.SetFreeBodyPose(plant_context, self.base_body, X_WO)
            plant.SetFreeBodySpatialVelocity(plant_context, self.base_body,
                                             SpatialVelocity.Zero())
            return
        if self.base_joint is None:
            raise ValueError("set_pose needs the bucket or an object added with "
                             "base='planar'; welded objects are placed by add_object")
        X_WF = self.base_joint.frame_on_parent().CalcPoseInWorld(plant_context)
        self.base_joint.set_pose(plant_context, *planar_coordinates(X_WF, X_WO))
        self.base_joint.set_translational_velocity(plant_context, np.zeros(2))
        self.base_joint.set_angular_velocity(plant_context, 0.0)

    @property
    def bodies(self) -> list[Body]:
        plant = self.base_body.GetParentPlant()
        return [plant.get_body(b) for b in plant.GetBodyIndices(self.model_instance)]


def add_object(plant: MultibodyPlant, instance_id: str, X_WO: RigidTransform | None = None,
               scene_graph: SceneGraph | None = None, name: str | None = None,
               base: str = "weld") -> ObjectHandle:
    """Add an instance to an unfinalised ``plant`` at ``X_WO`` (object frame in world).

    Fixed objects have their base welded to the world at ``X_WO``; the bucket is free
    with ``X_WO`` as its default pose. The functional joint's default angle is
    q_start. With ``scene_graph`` every visual of the functional bodies gets render
    label 1 and the rest of the object label 2. Callable several times on one plant:
    the model instance is named ``name`` (default: the id with '_'), renamed with a
    numeric suffix if taken; an explicit ``name`` that is taken is a ValueError.

    ``base="planar"`` (fixed families only) attaches the base by a ``PlanarJoint``
    (x, y, yaw — exactly the degrees of freedom the pose randomisation draws) from a
    world-aligned frame at X_WO's height instead of a weld, so one built plant can take
    a new pose per episode: ``handle.set_pose(ctx, X)`` then ``handle.lock_base(ctx)``
    (a locked joint is removed from the dynamics by the discrete SAP solver).
    """
    if base not in ("weld", "planar"):
        raise ValueError(f"base must be 'weld' or 'planar', got {base!r}")
    category, _, _ = parse_instance_id(instance_id)
    family = FAMILIES[category]
    params = instance_params(instance_id)
    if name is not None and plant.HasModelInstanceNamed(name):
        raise ValueError(f"name {name!r} is already a model instance of this plant")
    base_name = name or model_name(instance_id)
    unique, k = base_name, 0
    while plant.HasModelInstanceNamed(unique):
        k += 1
        unique = f"{base_name}_{k}"
    sdf_text = family.build_model(params, unique).to_sdf()
    (instance,) = Parser(plant).AddModelsFromString(sdf_text, "sdf")
    X_WO = RigidTransform() if X_WO is None else X_WO
    base_body = plant.GetBodyByName(family.base_link, instance)
    base_joint = None
    if family.floating:
        plant.SetDefaultFloatingBaseBodyPose(base_body, X_WO)
    elif base == "planar":
        F = plant.AddFrame(FixedOffsetFrame(f"{unique}_base_plane", plant.world_frame(),
                                            RigidTransform([0.0, 0.0, X_WO.translation()[2]])))
        base_joint = plant.AddJoint(PlanarJoint(f"{unique}_base", F, base_body.body_frame(),
                                                np.zeros(3)))
        base_joint.set_default_pose(*planar_coordinates(F.GetFixedPoseInBodyFrame(), X_WO))
    else:
        plant.WeldFrames(plant.world_frame(), base_body.body_frame(), X_WO)
    joint = plant.GetJointByName(family.joint_name, instance)
    q_start, q_goal = family.joint_targets(params)
    set_default_joint_position(joint, q_start)
    functional = [plant.GetBodyByName(n, instance) for n in family.functional_links]
    if scene_graph is not None:
        rest = [plant.get_body(b) for b in plant.GetBodyIndices(instance)
                if plant.get_body(b).name() not in family.functional_links]
        label_bodies(scene_graph, plant, functional, FUNCTIONAL)
        label_bodies(scene_graph, plant, rest, OBJECT)
    return ObjectHandle(instance_id=instance_id, category=category, model_instance=instance,
                        joint=joint, functional_bodies=functional, base_body=base_body,
                        q_start=q_start, q_goal=q_goal,
                        grasp_frame=plant.GetFrameByName(family.grasp_frame, instance),
                        X_WO=X_WO, floating=family.floating, params=params,
                        base_joint=base_joint)
