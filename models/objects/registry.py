"""Instance registry: stable instance ids, seeded parameters, and ``add_object``.

An instance id is ``"<category>/<split>/<index>"`` with a 3-digit index, e.g.
``laptop/seen/007``. The categories, their model generators and split sizes come from
the family registry (``dart_drake.families``: ``FamilySpec.model``, ``.counts``), read at
call time (the family modules import this module, so it never imports them at import
time). Its parameters come from ``np.random.default_rng`` seeded by
the SHA-256 of the id string, so one id always gives bit-identical model text in
every process and on every machine (``splits.json`` holds the hashes that prove
it). ``list_instances`` returns the committed splits; any larger index is also a
valid id (the families generate as many instances as anyone wants).

An instance whose model does not come from the family's generator (a URDF asset) is
added with :func:`register_instance` and an :class:`InstanceSource`: its id names the
family and any split word (``laptop/urdf/000``); ``add_object`` then adds the source's
model with the family's task, labels and rewards.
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

from dart_drake.models.objects.common import Family
from dart_drake.models.objects.instance_source import InstanceSource
from dart_drake.models.objects.sdf import ModelSpec
from dart_drake.systems.labels import FUNCTIONAL, OBJECT, label_bodies

SPLITS: tuple[str, ...] = ("seen", "unseen")

_ID_RE = re.compile(r"^([a-z]+)/([a-z]+)/(\d{3,})$")


def categories() -> tuple[str, ...]:
    """Every registered family name (``dart_drake.families.family_names``)."""
    from dart_drake.families import family_names

    return family_names()


def family_model(category: str) -> Family:
    """The procedural model generator of ``category`` (its spec's ``model``)."""
    from dart_drake.families import family_names, get_family

    if category not in family_names():
        raise ValueError(f"category must be one of {list(family_names())}, got {category!r}")
    return get_family(category).model


def split_counts(category: str) -> tuple[int, int]:
    """Committed split sizes (seen, unseen) of ``category`` (its spec's ``counts``)."""
    from dart_drake.families import get_family

    family_model(category)
    return get_family(category).counts


_SOURCES: dict[str, InstanceSource] = {}


def register_instance(instance_id: str, source: InstanceSource, replace: bool = False) -> None:
    """Make ``instance_id`` (``<family>/<split word>/<index>``) an instance of a registered
    family whose model comes from ``source``. The split word may be anything but
    ``seen``/``unseen`` (those ids are the family's generator's); ValueError if the id
    is taken and not ``replace``."""
    m = _ID_RE.match(instance_id)
    if m is None:
        raise ValueError(f"instance_id must look like 'laptop/urdf/000', got {instance_id!r}")
    family_model(m.group(1))
    if m.group(2) in SPLITS:
        raise ValueError(f"instance_id {instance_id!r}: the splits {list(SPLITS)} belong to "
                         f"the family's generator; use another split word (e.g. 'urdf')")
    if not isinstance(source, InstanceSource):
        raise ValueError(f"source must be an InstanceSource, got {type(source).__name__}")
    if instance_id in _SOURCES and not replace:
        raise ValueError(f"instance {instance_id!r} is already registered")
    _SOURCES[instance_id] = source


def unregister_instance(instance_id: str) -> None:
    if instance_id not in _SOURCES:
        raise ValueError(f"instance {instance_id!r} is not a registered instance")
    del _SOURCES[instance_id]


def registered_instances(category: str | None = None) -> list[str]:
    """Ids added with :func:`register_instance` (of one family, or all)."""
    return [i for i in _SOURCES if category is None or i.split("/")[0] == category]


def parse_instance_id(instance_id: str) -> tuple[str, str, int]:
    """``"laptop/seen/007"`` -> ``("laptop", "seen", 7)``; ValueError if malformed, if the
    family is unknown, or if the split is neither seen/unseen nor a registered one."""
    m = _ID_RE.match(instance_id) if isinstance(instance_id, str) else None
    if m is None:
        raise ValueError(f"instance_id must look like 'laptop/seen/007', got {instance_id!r}")
    try:
        family_model(m.group(1))
    except ValueError as err:
        raise ValueError(f"instance_id {instance_id!r}: {err}") from None
    if m.group(2) not in SPLITS and instance_id not in _SOURCES:
        raise ValueError(f"instance_id {instance_id!r}: split {m.group(2)!r} is not one of "
                         f"{list(SPLITS)} and the id is not a registered instance")
    return m.group(1), m.group(2), int(m.group(3))


def list_instances(category: str, split: str) -> list[str]:
    """The committed instance ids of one category and split, in index order (for another
    split word: the registered instances of that split)."""
    family_model(category)
    if split not in SPLITS:
        ids = sorted(i for i in registered_instances(category) if i.split("/")[1] == split)
        if ids:
            return ids
        raise ValueError(f"split must be one of {list(SPLITS)}, got {split!r}")
    n = split_counts(category)[SPLITS.index(split)]
    return [f"{category}/{split}/{i:03d}" for i in range(n)]


def all_instances() -> list[str]:
    """Every committed (generated) instance of every family."""
    return [i for c in categories() for s in SPLITS for i in list_instances(c, s)]


def instance_seed(instance_id: str) -> int:
    """64-bit seed from SHA-256 of the id (not Python's salted ``hash``)."""
    return int.from_bytes(hashlib.sha256(instance_id.encode("utf-8")).digest()[:8], "little")


def instance_params(instance_id: str) -> Any:
    """The parameters dataclass of an instance (deterministic in the id; a registered
    instance: its source's ``params``)."""
    category, split, index = parse_instance_id(instance_id)
    if instance_id in _SOURCES:
        return _SOURCES[instance_id].params
    rng = np.random.default_rng(instance_seed(instance_id))
    return family_model(category).sample(split, index, rng)


def model_name(instance_id: str) -> str:
    return instance_id.replace("/", "_")


def instance_model(instance_id: str, name: str | None = None) -> ModelSpec:
    """The procedural model description of a generated instance."""
    category, _, _ = parse_instance_id(instance_id)
    if instance_id in _SOURCES:
        raise ValueError(f"instance {instance_id!r} is registered from an InstanceSource; it "
                         f"has no procedural model")
    return family_model(category).build_model(instance_params(instance_id),
                                              name or model_name(instance_id))


def instance_sdf(instance_id: str, name: str | None = None) -> str:
    """SDFormat text of an instance (model name defaults to the id with '_'); a
    registered instance: its source's ``model_text``."""
    source = _SOURCES.get(instance_id)
    if source is not None:
        parse_instance_id(instance_id)
        if source.model_text is None:
            raise ValueError(f"instance {instance_id!r}: its InstanceSource has no model_text")
        return source.model_text(name or model_name(instance_id))
    return instance_model(instance_id, name).to_sdf()


def geometry_hash(instance_id: str) -> str:
    """SHA-256 of the instance's canonical model text (primitives only, no meshes)."""
    return hashlib.sha256(instance_sdf(instance_id).encode("utf-8")).hexdigest()


def joint_targets(instance_id: str) -> tuple[float, float]:
    return instance_source(instance_id).joint_targets


def instance_source(instance_id: str) -> InstanceSource:
    """How ``add_object`` makes the instance: its registered source, or one built from the
    family's generator (the SDF text of ``instance_sdf``)."""
    category, _, _ = parse_instance_id(instance_id)
    if instance_id in _SOURCES:
        return _SOURCES[instance_id]
    family = family_model(category)
    params = instance_params(instance_id)

    def add_model(parser: Parser, name: str) -> ModelInstanceIndex:
        (instance,) = parser.AddModelsFromString(family.build_model(params, name).to_sdf(),
                                                 "sdf")
        return instance

    return InstanceSource(add_model=add_model, joint_name=family.joint_name,
                          functional_links=tuple(family.functional_links),
                          joint_targets=tuple(family.joint_targets(params)),
                          base_link=family.base_link, grasp_frame=family.grasp_frame,
                          floating=family.floating, params=params,
                          model_text=lambda name: family.build_model(params, name).to_sdf())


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

    ``joint``: the functional joint (revolute or prismatic, one dof); ``grasp_frame``:
    the frame on the functional part at its handle/functional point; ``X_WO``: the pose it was added
    at (for the free bucket: its default pose; ``rest_height`` is X_WO's z).
    """

    instance_id: str
    category: str
    model_instance: ModelInstanceIndex
    joint: Joint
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

    def joint_position(self, plant_context) -> float:
        """The functional joint's coordinate (angle or translation) in a context."""
        return float(self.joint.GetOnePosition(plant_context))

    def set_joint_position(self, plant_context, q: float, v: float = 0.0) -> None:
        """Set the functional joint's coordinate and rate (revolute or prismatic)."""
        plant = self.base_body.GetParentPlant()
        positions = plant.GetPositions(plant_context)
        positions[self.joint.position_start()] = q
        plant.SetPositions(plant_context, positions)
        velocities = plant.GetVelocities(plant_context)
        velocities[self.joint.velocity_start()] = v
        plant.SetVelocities(plant_context, velocities)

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
    source = instance_source(instance_id)
    if name is not None and plant.HasModelInstanceNamed(name):
        raise ValueError(f"name {name!r} is already a model instance of this plant")
    base_name = name or model_name(instance_id)
    unique, k = base_name, 0
    while plant.HasModelInstanceNamed(unique):
        k += 1
        unique = f"{base_name}_{k}"
    instance = source.add_model(Parser(plant), unique)
    X_WO = RigidTransform() if X_WO is None else X_WO
    base_body = plant.GetBodyByName(source.base_link, instance)
    base_joint = None
    if source.floating:
        plant.SetDefaultFloatingBaseBodyPose(base_body, X_WO)
    elif base == "planar":
        F = plant.AddFrame(FixedOffsetFrame(f"{unique}_base_plane", plant.world_frame(),
                                            RigidTransform([0.0, 0.0, X_WO.translation()[2]])))
        base_joint = plant.AddJoint(PlanarJoint(f"{unique}_base", F, base_body.body_frame(),
                                                np.zeros(3)))
        base_joint.set_default_pose(*planar_coordinates(F.GetFixedPoseInBodyFrame(), X_WO))
    else:
        plant.WeldFrames(plant.world_frame(), base_body.body_frame(), X_WO)
    joint = plant.GetJointByName(source.joint_name, instance)
    if joint.num_positions() != 1:
        raise ValueError(f"{instance_id}: functional joint {source.joint_name!r} must have one "
                         f"dof, has {joint.num_positions()}")
    q_start, q_goal = source.joint_targets
    joint.set_default_positions([q_start])
    functional = [plant.GetBodyByName(n, instance) for n in source.functional_links]
    if scene_graph is not None:
        rest = [plant.get_body(b) for b in plant.GetBodyIndices(instance)
                if plant.get_body(b).name() not in source.functional_links]
        label_bodies(scene_graph, plant, functional, FUNCTIONAL)
        label_bodies(scene_graph, plant, rest, OBJECT)
    return ObjectHandle(instance_id=instance_id, category=category, model_instance=instance,
                        joint=joint, functional_bodies=functional, base_body=base_body,
                        q_start=q_start, q_goal=q_goal,
                        grasp_frame=plant.GetFrameByName(source.grasp_frame, instance),
                        X_WO=X_WO, floating=source.floating, params=source.params,
                        base_joint=base_joint)
