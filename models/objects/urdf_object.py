"""Add a registered URDF instance (``<family>/urdf/<name>``) to a plant as the same
:class:`ObjectHandle` a procedural instance gives (``registry.add_object`` dispatches
here for URDF ids)."""

from __future__ import annotations

import re

from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame

from dart_drake.models.objects.registry import (
    FAMILIES,
    ObjectHandle,
    attach_base,
    unique_model_name,
)
from dart_drake.models.objects.urdf_io import ROOT_LINK, registered_asset
from dart_drake.systems.labels import FUNCTIONAL, OBJECT, label_bodies

GRASP_FRAME = "grasp_point"


def add_urdf_object(plant: MultibodyPlant, instance_id: str, X_WO: RigidTransform | None = None,
                    scene_graph: SceneGraph | None = None, name: str | None = None,
                    base: str = "weld") -> ObjectHandle:
    """``add_object`` for a URDF instance: same arguments, same handle. The object frame
    is the converted model's ``object_frame`` link; ``grasp_frame`` is a frame
    ``grasp_point`` on the asset's grasp link; ``params`` is the checked asset."""
    reg = registered_asset(instance_id)
    checked = reg.checked
    family = FAMILIES[checked.asset.family]
    unique = unique_model_name(plant, name or instance_id.replace("/", "_"), name is not None)
    text = re.sub(r'(<robot\b[^>]*?\bname=")[^"]*"', lambda m: m.group(1) + unique + '"',
                  reg.drake_urdf.read_text(), count=1)
    (instance,) = Parser(plant).AddModelsFromString(text, "urdf")
    X_WO = RigidTransform() if X_WO is None else X_WO
    base_body = plant.GetBodyByName(ROOT_LINK, instance)
    base_joint = attach_base(plant, base_body, X_WO, family.floating, base, unique)
    joint = plant.GetJointByName(checked.asset.functional_joint, instance)
    joint.set_default_positions([checked.q_start])
    functional = [plant.GetBodyByName(n, instance) for n in checked.functional_links]
    if scene_graph is not None:
        names = set(checked.functional_links)
        rest_bodies = [plant.get_body(b) for b in plant.GetBodyIndices(instance)
                       if plant.get_body(b).name() not in names]
        label_bodies(scene_graph, plant, functional, FUNCTIONAL)
        label_bodies(scene_graph, plant, rest_bodies, OBJECT)
    grasp_body = plant.GetBodyByName(checked.grasp_link, instance)
    grasp = plant.AddFrame(FixedOffsetFrame(GRASP_FRAME, grasp_body.body_frame(),
                                            RigidTransform(list(checked.grasp_xyz))))
    return ObjectHandle(instance_id=instance_id, category=checked.asset.family,
                        model_instance=instance, joint=joint, functional_bodies=functional,
                        base_body=base_body, q_start=checked.q_start, q_goal=checked.q_goal,
                        grasp_frame=grasp, X_WO=X_WO, floating=family.floating,
                        params=checked, base_joint=base_joint)
