"""Contact summaries and atomic propositions with a stand-in hand (free spheres)."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform
from tasks_testlib import make_scene

from dart_drake.families import family_names, get_family
from dart_drake.ltl.task_propositions import family_propositions

OFFSETS = {"palm": (0.0, 0.0, 0.0), "ff": (0.002, 0.0, 0.0), "mf": (-0.002, 0.0, 0.0),
           "rf": (0.0, 0.002, 0.0), "lf": (0.0, -0.002, 0.0), "th": (0.0, 0.0, 0.002)}


def _touch(scene, names):
    """Put the named hand spheres on the grasp point (the functional part's surface)."""
    p = scene.grasp_point()
    for n in names:
        body = scene.palm if n == "palm" else scene.fingers[n]
        scene.place(body, p + np.array(OFFSETS[n]))


@pytest.mark.parametrize("category", family_names())
def test_grasp_approach_release(category):
    scene = make_scene(f"{category}/seen/000")
    task, h = scene.task, scene.obj
    approached, grasped, success = get_family(category).propositions
    assert task.propositions == family_propositions(category)
    # mid-range: the functional part is clear of the rest of the object
    scene.set_joint(h.q_start + 0.5 * (h.q_goal - h.q_start))

    props = task.true_propositions(scene.context)
    assert props == {"hand_released"}

    _touch(scene, ["palm", "ff", "mf"])
    summary = task.contact_summary(scene.context)
    assert summary.fingers_on_functional == {"ff", "mf"} and summary.palm_on_functional
    assert summary.fingers_on_object == {"ff", "mf"} and summary.hand_on_object
    assert not summary.arm_contact
    props = task.true_propositions(scene.context)
    assert props == {approached, grasped}

    scene.park_all()
    _touch(scene, ["palm", "th"])  # one finger is not a grasp
    assert task.true_propositions(scene.context) == {approached}

    scene.park_all()
    _touch(scene, ["ff", "mf", "rf", "lf", "th"])  # no palm: not a grasp
    summary = task.contact_summary(scene.context)
    assert summary.num_fingers_on_functional == 5 and not summary.palm_on_functional
    assert grasped not in task.true_propositions(scene.context)

    # the palm hovering near the handle without touching: approached and released
    # (some axis direction from the grasp point leads off the part)
    scene.park_all()
    palm_offset = 0.6 * task.approach_distance
    seen, directions = [], np.vstack([np.eye(3), -np.eye(3)])
    for d in directions:
        scene.place(scene.palm, scene.grasp_point() + palm_offset * d)
        assert task.palm_distance(scene.context) == pytest.approx(palm_offset)
        seen.append(task.true_propositions(scene.context))
    assert {approached, "hand_released"} in seen
    assert all(approached in props for props in seen)
    free = directions[seen.index({approached, "hand_released"})]
    scene.place(scene.palm, scene.grasp_point() + 1.05 * task.approach_distance * free)
    assert task.true_propositions(scene.context) == {"hand_released"}

    # another hand body (the wrist) on the part: not released, but no grasp either
    scene.park_all()
    scene.place(scene.wrist, scene.grasp_point())
    summary = task.contact_summary(scene.context)
    assert summary.other_hand_on_object and summary.hand_on_object
    assert not summary.fingers_on_object and not summary.palm_on_object
    assert task.true_propositions(scene.context) == frozenset()  # palm far, hand on object

    # success proposition follows the joint
    scene.set_joint(h.q_goal)
    if category != "bucket":
        assert success in task.true_propositions(scene.context)


def test_approach_distance_is_the_reward_stage_distance():

    for c in family_names():
        assert make_scene(f"{c}/seen/001").task.approach_distance == 0.2
        assert get_family(c).reward.stage_distance == 0.2


def test_contact_with_the_base_is_object_but_not_functional():
    scene = make_scene("box/seen/002")
    base_top = scene.obj.base_body.EvalPoseInWorld(scene.context).translation()
    # a finger pressing the bottom plate inside the open box
    scene.place(scene.fingers["ff"], base_top + [0.0, 0.0, 0.003])
    summary = scene.task.contact_summary(scene.context)
    assert summary.fingers_on_object == {"ff"} and not summary.fingers_on_functional
    assert summary.fingers_on_rest == {"ff"} and not summary.palm_on_rest
    assert "hand_released" not in scene.task.true_propositions(scene.context)
    # on the functional part only: not on the rest
    scene.park_all()
    _touch(scene, ["palm", "ff"])
    summary = scene.task.contact_summary(scene.context)
    assert summary.fingers_on_functional == {"ff"} and not summary.fingers_on_rest
    assert summary.palm_on_functional and not summary.palm_on_rest


def test_arm_links_on_the_object_are_counted():
    scene = make_scene("box/seen/002")
    top = scene.obj.base_body.EvalPoseInWorld(scene.context).translation()
    scene.place(scene.arm[0], top + [0.0, 0.0, 0.003])
    summary = scene.task.contact_summary(scene.context)
    assert summary.arm_on_object and summary.num_arm_links_on_object == 1
    scene.place(scene.arm[1], top + [0.05, 0.0, 0.003])
    summary = scene.task.contact_summary(scene.context)
    assert summary.num_arm_links_on_object == 2


@pytest.mark.parametrize("hydro", [False, True])
def test_arm_contact(hydro):
    scene = make_scene("trashcan/seen/000", hydro_arm=hydro)
    assert "arm_contact" not in scene.task.true_propositions(scene.context)
    scene.place(scene.arm[0], [0.0, 0.0, 0.003])  # pressing on the floor
    results = scene.task.contact_results(scene.context)
    if hydro:
        assert results.num_hydroelastic_contacts() >= 1
    else:
        assert results.num_point_pair_contacts() >= 1
    summary = scene.task.contact_summary(scene.context, results)
    assert summary.arm_contact and not summary.arm_on_object
    assert "arm_contact" in scene.task.true_propositions(scene.context, results)
    # the two arm spheres touching each other is not arm contact
    scene.place(scene.arm[0], [0.0, 0.0, 1.0])
    scene.place(scene.arm[1], [0.0, 0.002, 1.0])
    assert not scene.task.contact_summary(scene.context).arm_contact


def test_pose_of_object_is_respected():
    X = RigidTransform([0.9, -0.2, 0.0])
    scene = make_scene("laptop/seen/000", X_WO=X)
    p = scene.grasp_point()
    assert scene.obj.base_body.EvalPoseInWorld(scene.context).translation()[0] == 0.9
    assert -0.2 - 0.3 < p[1] < -0.2 + 0.3
