"""Add a registered URDF instance (``<family>/urdf/<index>``) to a plant as the same
:class:`ObjectHandle` a procedural instance gives (``registry.add_object`` dispatches
here for URDF ids)."""

from __future__ import annotations

import re

from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, ModelInstanceIndex

from dart_drake.models.objects.registry import (
    FAMILIES,
    ObjectHandle,
    attach_base,
    model_name,
    unique_model_name,
)
from dart_drake.models.objects.urdf_instances import RegisteredAsset, registered_asset
from dart_drake.models.objects.urdf_io import ROOT_LINK
from dart_drake.systems.labels import FUNCTIONAL, OBJECT, label_bodies

GRASP_FRAME = "grasp_point"


def urdf_model_text(reg: RegisteredAsset, name: str) -> str:
    """The converted URDF with its robot (model instance) name set to ``name``."""
    return re.sub(r'(<robot\b[^>]*?\bname=")[^"]*"', lambda m: m.group(1) + name + '"',
                  reg.drake_urdf.read_text(), count=1)


def add_urdf_model(parser: Parser, reg: RegisteredAsset, name: str) -> ModelInstanceIndex:
    """Parse the converted URDF as model instance ``name`` and add its ``grasp_point``
    frame (on the grasp link, at the asset's grasp point)."""
    plant = parser.plant()
    (instance,) = parser.AddModelsFromString(urdf_model_text(reg, name), "urdf")
    body = plant.GetBodyByName(reg.checked.grasp_link, instance)
    plant.AddFrame(FixedOffsetFrame(GRASP_FRAME, body.body_frame(),
                                    RigidTransform(list(reg.checked.grasp_xyz))))
    return instance


def add_urdf_object(plant: MultibodyPlant, instance_id: str, X_WO: RigidTransform | None = None,
                    scene_graph: SceneGraph | None = None, name: str | None = None,
                    base: str = "weld") -> ObjectHandle:
    """``add_object`` for a URDF instance: same arguments, same handle. The object frame
    is the converted model's ``object_frame`` link; ``grasp_frame`` is ``grasp_point``;
    ``params`` is the :class:`CheckedAsset`."""
    reg = registered_asset(instance_id)
    checked = reg.checked
    family = FAMILIES[checked.asset.family]
    unique = unique_model_name(plant, name or model_name(instance_id), name is not None)
    instance = add_urdf_model(Parser(plant), reg, unique)
    X_WO = RigidTransform() if X_WO is None else X_WO
    base_body = plant.GetBodyByName(ROOT_LINK, instance)
    base_joint = attach_base(plant, base_body, X_WO, family.floating, base, unique)
    joint = plant.GetJointByName(checked.asset.functional_joint, instance)
    joint.set_default_positions([checked.q_start])
    functional = [plant.GetBodyByName(n, instance) for n in checked.functional_links]
    if scene_graph is not None:
        names = set(checked.functional_links)
        rest = [plant.get_body(b) for b in plant.GetBodyIndices(instance)
                if plant.get_body(b).name() not in names]
        label_bodies(scene_graph, plant, functional, FUNCTIONAL)
        label_bodies(scene_graph, plant, rest, OBJECT)
    return ObjectHandle(instance_id=instance_id, category=checked.asset.family,
                        model_instance=instance, joint=joint, functional_bodies=functional,
                        base_body=base_body, q_start=checked.q_start, q_goal=checked.q_goal,
                        grasp_frame=plant.GetFrameByName(GRASP_FRAME, instance), X_WO=X_WO,
                        floating=family.floating, params=checked, base_joint=base_joint)
