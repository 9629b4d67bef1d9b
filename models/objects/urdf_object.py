"""The registry's ``InstanceSource`` of a registered URDF asset: ``add_object`` adds the
converted URDF with it and returns the same :class:`ObjectHandle` as for a procedural
instance (base body: the ``object_frame`` link; grasp frame: ``grasp_point``; ``params``:
the :class:`CheckedAsset`)."""

from __future__ import annotations

import re

from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.tree import FixedOffsetFrame, ModelInstanceIndex

from dart_drake.models.objects.registry import InstanceSource, family_model
from dart_drake.models.objects.urdf_instances import RegisteredAsset
from dart_drake.models.objects.urdf_io import ROOT_LINK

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


def urdf_source(reg: RegisteredAsset) -> InstanceSource:
    """How ``add_object`` makes a registered URDF instance."""
    checked = reg.checked
    return InstanceSource(
        add_model=lambda parser, name: add_urdf_model(parser, reg, name),
        joint_name=checked.asset.functional_joint,
        functional_links=tuple(checked.functional_links),
        joint_targets=(checked.q_start, checked.q_goal),
        base_link=ROOT_LINK, grasp_frame=GRASP_FRAME,
        floating=family_model(checked.asset.family).floating, params=checked,
        model_text=lambda name: urdf_model_text(reg, name))
