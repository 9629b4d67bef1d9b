"""Progress and success of every task at start, goal and in between."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform
from tasks_testlib import make_scene

from dart_drake.families import all_families, family_names, get_family
from dart_drake.tasks import make_task
from dart_drake.tasks.base import FINGERS

SECTIONS = ("Task Description", "Randomizations", "Success", "Propositions")


@pytest.mark.parametrize("split", ["seen", "unseen"])
@pytest.mark.parametrize("category", family_names())
def test_success_false_at_start_true_at_goal(category, split):
    scene = make_scene(f"{category}/{split}/001")
    task, h, ctx = scene.task, scene.obj, scene.context
    assert task.joint_angle(ctx) == pytest.approx(h.q_start)
    assert task.progress(ctx) == 0.0 and not task.is_success(ctx)
    for frac in (0.25, 0.5, 0.9):
        scene.set_joint(h.q_start + frac * (h.q_goal - h.q_start))
        assert task.progress(ctx) == pytest.approx(frac)
    scene.set_joint(h.q_goal)
    assert task.progress(ctx) == pytest.approx(1.0)
    if category == "bucket":
        assert not task.is_success(ctx)  # handle up but still on the floor
        X = scene.plant.GetFreeBodyPose(ctx, h.base_body)
        scene.plant.SetFreeBodyPose(ctx, h.base_body,
                                    RigidTransform(X.rotation(), X.translation() + [0, 0, 0.3]))
        assert task.lift_height(ctx) == pytest.approx(0.3)
    assert task.is_success(ctx)
    # within limits the joint cannot pass the goal of the lids/turn tasks: upper limit
    if category != "bucket":
        assert h.joint.position_upper_limit() == pytest.approx(h.q_goal)
        assert h.joint.position_lower_limit() == pytest.approx(h.q_start)


def test_thresholds():
    scene = make_scene("toilet/seen/000")
    h, task, ctx = scene.obj, scene.task, scene.context
    span = h.q_goal - h.q_start
    scene.set_joint(h.q_start + 0.94 * span)
    assert not task.is_success(ctx)
    scene.set_joint(h.q_start + 0.96 * span)
    assert task.is_success(ctx)
    for category in ("faucet", "dispenser"):
        scene = make_scene(f"{category}/seen/000")
        scene.set_joint(1.49)
        assert scene.task.turned(scene.context) == pytest.approx(1.49)
        assert not scene.task.is_success(scene.context)
        scene.set_joint(1.51)
        assert scene.task.is_success(scene.context)
        assert scene.task.progress(scene.context) == pytest.approx(1.51 / (np.pi / 2))
    scene = make_scene("bucket/seen/000")
    h, task, ctx = scene.obj, scene.task, scene.context
    X = scene.plant.GetFreeBodyPose(ctx, h.base_body)
    scene.plant.SetFreeBodyPose(ctx, h.base_body,
                                RigidTransform(X.rotation(), X.translation() + [0, 0, 0.26]))
    scene.set_joint(h.q_start * 0.31)  # progress 0.69
    assert not task.is_success(ctx)
    scene.set_joint(h.q_start * 0.29)  # progress 0.71
    assert task.is_success(ctx)
    scene.set_joint(-h.q_start * 0.29)  # past upright on the other side: also fine
    assert task.is_success(ctx)
    scene.plant.SetFreeBodyPose(ctx, h.base_body,
                                RigidTransform(X.rotation(), X.translation() + [0, 0, 0.24]))
    assert not task.is_success(ctx)


def test_docstrings_and_constructor_checks():
    for category, cls in ((s.name, s.task_cls) for s in all_families()):
        assert cls.family == category
        for section in SECTIONS:
            assert f"**{section}:**" in cls.__doc__, (category, section)
    scene = make_scene("laptop/seen/000")
    fingers = {f: [b] for f, b in scene.fingers.items()}
    with pytest.raises(ValueError, match="category"):
        get_family("toilet").task_cls(scene.plant, scene.obj, scene.palm, fingers, scene.arm)
    with pytest.raises(ValueError, match="finger_bodies"):
        make_task(scene.plant, scene.obj, scene.palm, {"ff": fingers["ff"]}, scene.arm)
    task = make_task(scene.plant, scene.obj, scene.palm, fingers, scene.arm,
                     palm_point=[0.0, 0.0, 0.05])
    assert task.handle_frame.name() == "grasp_point" and task.joint.name() == "screen_joint"
    scene.place(scene.palm, task.handle_position(scene.context) - [0.0, 0.0, 0.05])
    assert task.palm_distance(scene.context) == pytest.approx(0.0, abs=1e-12)
    assert set(FINGERS) == {"ff", "mf", "rf", "lf", "th"}
