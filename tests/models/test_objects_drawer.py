"""The drawer family: a prismatic functional joint that pulls the top drawer towards
the robot (−x of the object frame), its parameter checks and its seen/unseen split."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import PrismaticJoint
from pydrake.systems.framework import DiagramBuilder

from dart_drake.models.objects.drawer import SEEN, DrawerParams, build_model
from dart_drake.models.objects.registry import add_object, instance_params, list_instances
from dart_drake.models.objects.splits import unseen_feature


def _added(instance_id: str, X_WO: RigidTransform):
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.004), DiagramBuilder())
    h = add_object(plant, instance_id, X_WO)
    plant.Finalize()
    return plant, h, plant.CreateDefaultContext()


def test_joint_is_prismatic_and_pulls_the_handle_towards_the_front():
    yaw = 0.4
    X_WO = RigidTransform(RollPitchYaw(0.0, 0.0, yaw), [0.8, 0.05, 0.0])
    plant, h, ctx = _added("drawer/seen/003", X_WO)
    p = instance_params("drawer/seen/003")
    assert isinstance(h.joint, PrismaticJoint)
    assert (h.q_start, h.q_goal) == (0.0, p.travel)
    assert h.joint.position_upper_limit() == pytest.approx(p.travel)
    np.testing.assert_allclose(h.joint.translation_axis(), [-1.0, 0.0, 0.0])
    assert h.joint_position(ctx) == 0.0
    g0 = h.grasp_frame.CalcPoseInWorld(ctx).translation()
    h.set_joint_position(ctx, 0.1)
    g1 = h.grasp_frame.CalcPoseInWorld(ctx).translation()
    front_W = X_WO.rotation().multiply([-1.0, 0.0, 0.0])  # the object's front, world
    np.testing.assert_allclose(g1 - g0, 0.1 * front_W, atol=1e-12)
    # the handle stands in front of the cabinet's front face, at the top drawer
    g_O = X_WO.inverse().multiply(g0)
    assert g_O[0] < -p.depth / 2.0 - p.standoff + 1e-9
    assert p.plinth + p.height / 2.0 < g_O[2] < p.plinth + p.height


def test_bounding_box_follows_the_slide():
    p = instance_params("drawer/seen/000")
    spec = build_model(p)
    lo0, hi0 = spec.bounding_box((0.0,))
    lo1, _ = spec.bounding_box((0.0, p.travel))
    assert lo1[0] == pytest.approx(lo0[0] - p.travel)
    assert hi0[0] == pytest.approx(p.depth / 2.0)


def test_parameter_checks_name_the_problem():
    p = DrawerParams()
    with pytest.raises(ValueError, match="travel"):
        dataclasses.replace(p, depth=0.30, travel=0.30)
    with pytest.raises(ValueError, match="num_drawers"):
        dataclasses.replace(p, num_drawers=5)
    with pytest.raises(ValueError, match="drawer fronts"):
        dataclasses.replace(p, num_drawers=4, height=0.25)
    with pytest.raises(ValueError, match="handle_length"):
        dataclasses.replace(p, width=0.30, handle_length=0.28)
    with pytest.raises(ValueError, match="handle_type"):
        dataclasses.replace(p, handle_type="rope")


def test_unseen_split_holds_out_handles_travel_drawer_count_and_height():
    seen = [instance_params(i) for i in list_instances("drawer", "seen")]
    assert {q.handle_type for q in seen} == {"bar", "knob"}
    assert max(q.travel for q in seen) <= SEEN["travel"][1]
    for iid in list_instances("drawer", "unseen"):
        q, feature = instance_params(iid), unseen_feature(iid)
        if feature == "tab_handle":
            assert q.handle_type == "tab"
        elif feature == "long_travel":
            assert q.travel > SEEN["travel"][1]
        elif feature == "four_drawers":
            assert q.num_drawers == 4
        else:
            assert feature == "tall" and q.height > SEEN["height"][1]
