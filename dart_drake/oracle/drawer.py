"""The scripted oracle's strategy for sliding parts (the drawer's prismatic joint; the
drawer spec's ``oracle_factory`` and ``oracle_strokes``).

``SlideOracle`` is the phase machine of :class:`dart_drake.oracle.Oracle` with the
part's motion model changed from a rotation about the joint axis to a translation
along it: the attached palm pose moves with the part by ``dq`` along the axis (no
turning: ``follow``, ``offset_follow`` and ``tilt`` do not apply), and the actuation
lead points along the axis towards the goal. Joint positions, ``overshoot`` and
``stall_angle`` are in metres.

``drawer_strokes``: one stroke, a wrap from below. The hand points down in front of
the handle, palm towards the cabinet (+x of the object frame), fingers in the ``hook``
shape (tips pointing into the cabinet); after two staging poses in front of the cabinet
(``STAGE_OFFSETS``: high, where it turns, then at the pre-grasp height) it moves in
below the handle and comes up until the middle phalanges are under it, the tips in
the gap behind it; the ``wrap`` shape then curls the tips up behind the bar (the knob's
head, the tab's downturned edge) and the hand pulls the drawer out along its axis.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from dart_drake.models.objects.registry import ObjectHandle
from dart_drake.oracle.controller import JointState, Oracle
from dart_drake.oracle.geometry import palm_rotation
from dart_drake.oracle.params import Stroke

#: The staging poses before the pre-grasp, offsets from it (O axes): first well in front
#: of and above the handle, where the hand turns into its pose clear of the cabinet, then
#: straight down to the pre-grasp height, so that the hand comes in below the handle
#: instead of down through it.
STAGE_OFFSETS = (np.array([-0.12, 0.0, 0.15]), np.array([-0.10, 0.0, 0.0]))


def drawer_strokes(obj: ObjectHandle) -> tuple[Stroke, ...]:
    """The wrap stroke of a drawer instance (see the module docstring): the palm centre
    1.5 cm in front of the handle's grasp point and 0.111 m above the handle's lowest
    point (the bar's or the knob head's bottom, the tab edge's lower end)."""
    p = obj.params
    below = {"bar": p.handle_radius, "knob": p.knob_radius, "tab": 0.0}[p.handle_type]
    hook = Stroke(anchor="grasp", palm_offset=(-0.015, 0.0, 0.111 - below), offset_follow=0.0,
                  normal=(1.0, 0.0, 0.0), fingers=(0.0, 0.0, -1.0), follow=0.0,
                  pre_offset=(0.0, 0.0, -0.05), hand_pre="hook", hand_grasp="wrap",
                  grasp_steps=12, lead=0.04, end_progress=0.9, overshoot=0.02,
                  stall_steps=30, stall_angle=0.004, v_actuate=0.12,
                  retreat=(-0.05, 0.0, 0.0), timeout=80)
    return (hook,)


class SlideOracle(Oracle):
    """The oracle for an object whose functional joint is prismatic."""

    def __init__(self, plant, robot, obj: ObjectHandle, strokes=None, **kw) -> None:
        super().__init__(plant, robot, obj,
                         drawer_strokes(obj) if strokes is None else strokes, **kw)

    def reset(self, plant_context) -> None:
        super().reset(plant_context)
        self._stage = 0  # index into STAGE_OFFSETS; len(STAGE_OFFSETS): staged

    @property
    def _staged(self) -> bool:
        return self._stage >= len(STAGE_OFFSETS)

    def act(self, ctx) -> np.ndarray:
        """``Oracle.act`` with staging poses before every pre-grasp: the palm first goes
        to the pre-grasp pose moved by each of ``STAGE_OFFSETS`` in turn."""
        if self.phase == "release":
            self._stage = 0
        if (self.phase != "pregrasp" or self._staged or self._stroke >= len(self.strokes)):
            return super().act(ctx)
        self._ctx = ctx
        self._t += 1
        s = self.strokes[self._stroke]
        js = self.joint_state(ctx)
        offset = np.asarray(s.pre_offset, float) + STAGE_OFFSETS[self._stage]
        goal = self.target_pose(s, js, js.q, offset)
        tw, ep, er = self.twist_towards(self.palm_pose(ctx), goal, s.v_fast)
        if (ep < 0.03 and er < 0.15) or self._t > s.timeout:
            self._stage, self._t = self._stage + 1, 0
        return self.action(tw, self._hand(s.hand_pre))

    def _axis_O(self) -> np.ndarray:
        return np.asarray(self.obj.joint.translation_axis(), float)

    def joint_state(self, ctx) -> JointState:
        joint = self.obj.joint
        X_WJ = joint.frame_on_parent().CalcPoseInWorld(ctx)
        axis = X_WJ.rotation().matrix() @ self._axis_O()
        return JointState(q=self.obj.joint_position(ctx), origin=X_WJ.translation(),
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
