"""The scripted oracle's strategy for sliding parts (the drawer's prismatic joint).

``SlideOracle`` is the phase machine of :class:`dart_drake.oracle.Oracle` with the
part's motion model changed from a rotation about the joint axis to a translation
along it: the attached palm pose moves with the part by ``dq`` along the axis (no
turning: ``follow``, ``offset_follow`` and ``tilt`` do not apply), and the actuation
lead points along the axis towards the goal. Joint positions, ``overshoot`` and
``stall_angle`` are in metres.

``drawer_strokes``: one stroke, an under-hook. The hand lies horizontal in front of
the handle, palm up, fingers pointing into the cabinet (+x of the object frame) in the
``hook`` shape; it comes up from below so that the curled fingertips rise behind the
bar (or behind a knob's head, under its neck; under a tab's downturned edge), then
pulls the drawer out along its axis.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from dart_drake.models.objects.joints import joint_axis, joint_position
from dart_drake.models.objects.registry import ObjectHandle
from dart_drake.oracle import JointState, Oracle
from dart_drake.oracle_geometry import palm_rotation
from dart_drake.oracle_params import Stroke

#: Palm centre minus the fingertip hook's inner corner (O axes, hook shape, palm up).
HOOK_REACH = np.array([-0.105, 0.0, -0.030])


def drawer_strokes(obj: ObjectHandle) -> tuple[Stroke, ...]:
    """The under-hook stroke of a drawer instance (see the module docstring)."""
    p = obj.params
    if p.handle_type == "bar":
        behind = p.handle_radius + 0.5 * p.standoff  # bar centre -> middle of the gap
        up = 0.0
    elif p.handle_type == "knob":
        behind = 0.007 + 0.5 * p.standoff  # head centre -> middle of the neck
        up = -0.4 * p.knob_radius  # fingertips under the neck
    else:
        behind, up = -0.010, 0.0  # under the tab, in front of its downturned edge
    offset = tuple(HOOK_REACH + np.array([behind, 0.0, up]))
    hook = Stroke(anchor="grasp", palm_offset=offset, offset_follow=0.0, normal=(0.0, 0.0, 1.0),
                  fingers=(1.0, 0.0, 0.0), follow=0.0, pre_offset=(0.0, 0.0, -0.06),
                  hand_pre="hook", hand_grasp="hook", lead=0.04, end_progress=0.9,
                  overshoot=0.02, stall_steps=30, stall_angle=0.004, v_actuate=0.12,
                  retreat=(0.0, 0.0, -0.05), timeout=80)
    return (hook,)


class SlideOracle(Oracle):
    """The oracle for an object whose functional joint is prismatic."""

    def __init__(self, plant, robot, obj: ObjectHandle, strokes=None, **kw) -> None:
        super().__init__(plant, robot, obj,
                         drawer_strokes(obj) if strokes is None else strokes, **kw)

    def _axis_O(self) -> np.ndarray:
        return joint_axis(self.obj.joint)

    def joint_state(self, ctx) -> JointState:
        joint = self.obj.joint
        X_WJ = joint.frame_on_parent().CalcPoseInWorld(ctx)
        axis = X_WJ.rotation().matrix() @ joint_axis(joint)
        return JointState(q=joint_position(joint, ctx), origin=X_WJ.translation(),
                          axis=axis / np.linalg.norm(axis),
                          X_WF=self.obj.functional_bodies[0].EvalPoseInWorld(ctx),
                          X_WO=self.obj.base_body.EvalPoseInWorld(ctx))

    def target_pose(self, s: Stroke, js: JointState, q_ref: float,
                    extra_offset: np.ndarray | None = None) -> RigidTransform:
        """Palm-centre pose of stroke ``s`` with the part at position ``q_ref``."""
        anchor = js.X_WF.multiply(self.anchor_F(s)) + (q_ref - js.q) * js.axis
        R_WO = js.X_WO.rotation().matrix()
        offset = np.asarray(s.palm_offset, float)
        if extra_offset is not None:
            offset = offset + extra_offset
        R = R_WO @ palm_rotation(np.asarray(s.normal, float), np.asarray(s.fingers, float))
        return RigidTransform(RotationMatrix(R), anchor + R_WO @ offset)

    def lead_pose(self, s: Stroke, js: JointState) -> RigidTransform:
        """The attached pose moved ``lead`` metres along the axis towards the goal
        (tapering to zero over the last 2 cm before the stroke's end position)."""
        X = self.target_pose(s, js, js.q)
        d = self.direction(js.q)
        left = d * (self.q_end(s, js.q) - js.q)
        lead = s.lead * float(np.clip(left / 0.02, 0.0, 1.0))
        return RigidTransform(X.rotation(), X.translation() + lead * d * js.axis)
