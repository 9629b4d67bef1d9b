"""The scripted oracle: a privileged controller that solves every family through the
26-D action interface (palm twist + hand joint targets) of ``CommandSystem``.

It reads the true object state — the functional body's pose, the joint's axis,
origin and angle, the part's geometry from its model description — and runs the
same phase machine for every family, with per-family parameters
(``dart_drake.oracle.params``)::

    pregrasp -> approach -> grasp -> actuate [-> lift] -> release -> (next stroke) -> hold

A family's motion is a list of *strokes* (one grasp and one actuation each: lids
and turn handles need one, the bucket two — push the bail up, then wrap and lift).
During a stroke the desired palm pose is attached to the functional part: an anchor
point on the part plus an offset that turns with the part (``offset_follow``), and an
orientation that turns ``follow`` times as fast as the part about the joint axis.
Actuation is a closed-loop P controller on the palm pose (clipped twist) towards that
pose moved ``lead`` metres along the anchor's circle about the true joint axis, until
the joint reaches the stroke's end angle: the hand drives the part and waits when
the part does not follow. A stroke whose joint stalls is released and re-grasped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from dart_drake.models.objects.registry import ObjectHandle
from dart_drake.models.robot import PALM_CENTER_P, Robot
from dart_drake.models.ur10e import UR10E_POSITION_LOWER, UR10E_POSITION_UPPER
from dart_drake.oracle.geometry import (
    front_gap,
    palm_rotation,
    part_boxes,
    rotation_about,
    rotation_vector,
    upper_extent,
)
from dart_drake.oracle.params import HAND_SHAPES, Stroke, hand_vector
from dart_drake.systems.command import MAX_ANGULAR, MAX_LINEAR

ACTION_SIZE = 26


@dataclass
class JointState:
    """The functional joint in world at one instant."""

    q: float
    origin: np.ndarray  # a point on the joint axis
    axis: np.ndarray  # unit axis (world)
    X_WF: RigidTransform  # functional body pose
    X_WO: RigidTransform  # object base pose


class Oracle:
    """Privileged scripted policy for one object in one station.

    ``reset(plant_context)`` at the start of an episode, then ``act(plant_context)``
    each control step returns the 26-D action. ``phase`` names the current phase;
    ``episode_info()`` a small summary (strokes done, regrasps).
    """

    def __init__(self, plant: MultibodyPlant, robot: Robot, obj: ObjectHandle,
                 strokes: tuple[Stroke, ...] | None = None, kp: float = 4.0,
                 kr: float = 3.0) -> None:
        self.plant, self.robot, self.obj = plant, robot, obj
        if strokes is None:
            from dart_drake.families import get_family

            strokes = get_family(obj.category).oracle_strokes(obj)
        self.strokes = strokes
        self.kp, self.kr = kp, kr
        joints = robot.hand.actuated_joints
        self._names = [j.name() for j in joints]
        self._lo = np.array([j.position_lower_limit() for j in joints])
        self._hi = np.array([j.position_upper_limit() for j in joints])
        self._sign = 1.0 if obj.q_goal >= obj.q_start else -1.0
        self._boxes = part_boxes(obj)
        self._lo_part = self._boxes[:, 0].min(axis=0)
        self._X_FG = obj.grasp_frame.GetFixedPoseInBodyFrame()
        self._arm_v = np.array([plant.get_joint(j).velocity_start()
                                for j in plant.GetJointIndices(robot.arm)
                                if plant.get_joint(j).num_velocities() == 1])
        self._scratch = plant.CreateDefaultContext()
        self._q_lo = np.asarray(UR10E_POSITION_LOWER)
        self._q_hi = np.asarray(UR10E_POSITION_UPPER)
        self.reset(None)

    # ---- episode state -------------------------------------------------------------
    def reset(self, plant_context) -> None:
        """Start a new episode (the plant context is not needed: all state is read
        from it at every ``act``)."""
        self.phase = "pregrasp"
        self._stroke = 0
        self._regrasp = False
        self._t = 0  # steps in the current phase
        self._regrasps = 0
        self._hist: list[float] = []
        self._lift_from: np.ndarray | None = None
        self._lift_R = np.eye(3)
        self._rot_dir: np.ndarray | None = None
        self._release_from: RigidTransform | None = None

    def episode_info(self) -> dict:
        return {"stroke": self._stroke, "regrasps": self._regrasps, "phase": self.phase}

    def _goto(self, phase: str) -> None:
        self.phase, self._t, self._hist = phase, 0, []

    # ---- privileged state ------------------------------------------------------------
    def joint_state(self, ctx) -> JointState:
        joint = self.obj.joint
        X_WJ = joint.frame_on_parent().CalcPoseInWorld(ctx)
        axis = X_WJ.rotation().matrix() @ joint.revolute_axis()
        return JointState(q=float(joint.get_angle(ctx)), origin=X_WJ.translation(),
                          axis=axis / np.linalg.norm(axis),
                          X_WF=self.obj.functional_bodies[0].EvalPoseInWorld(ctx),
                          X_WO=self.obj.base_body.EvalPoseInWorld(ctx))

    def palm_pose(self, ctx) -> RigidTransform:
        X_WP = self.robot.palm_body.EvalPoseInWorld(ctx)
        return RigidTransform(X_WP.rotation(), X_WP.multiply(PALM_CENTER_P))

    def progress(self, q: float) -> float:
        span = abs(self.obj.q_goal - self.obj.q_start)
        return float(np.clip(1.0 - abs(q - self.obj.q_goal) / span, 0.0, 1.0))

    def anchor_F(self, s: Stroke) -> np.ndarray:
        """The stroke's anchor point in the functional body frame: the model's grasp
        frame, or the part's front edge (its most −x point, at its bottom face)."""
        if s.anchor == "grasp":
            return self._X_FG.translation()
        lo = self._lo_part
        return np.array([lo[0], 0.0, lo[2]])

    def _extent(self, s: Stroke) -> np.ndarray:
        """The part's upper extent beyond the anchor (O axes at the start angle)."""
        R_OF = rotation_about(self._axis_O(), self.obj.q_start)
        return R_OF @ upper_extent(self._boxes, self.anchor_F(s))

    def _axis_O(self) -> np.ndarray:
        return np.asarray(self.obj.joint.revolute_axis(), float)

    def target_pose(self, s: Stroke, js: JointState, q_ref: float,
                    extra_offset: np.ndarray | None = None) -> RigidTransform:
        """Palm-centre pose of stroke ``s`` with the part at angle ``q_ref``."""
        dq = q_ref - js.q
        R_turn = rotation_about(js.axis, dq)
        anchor = js.origin + R_turn @ (js.X_WF.multiply(self.anchor_F(s)) - js.origin)
        R_WO = js.X_WO.rotation().matrix()
        a_O = self._axis_O()
        turned = abs(q_ref - self.obj.q_start)
        offset = rotation_about(a_O, s.tilt) @ (
            np.asarray(s.palm_offset, float) + np.asarray(s.offset_extent) * self._extent(s)
            + np.asarray(s.offset_gap, float) * front_gap(self.obj, self.anchor_F(s)))
        if extra_offset is not None:
            offset = offset + extra_offset
        p = anchor + R_WO @ rotation_about(a_O, s.offset_follow * (q_ref - self.obj.q_start)
                                           ) @ offset
        R_OP0 = palm_rotation(np.asarray(s.normal, float), np.asarray(s.fingers, float))
        R = R_WO @ rotation_about(a_O, self._sign * s.follow * turned + s.tilt) @ R_OP0
        return RigidTransform(RotationMatrix(R), p)

    def direction(self, q: float) -> float:
        """+1 / −1: the sense of joint motion towards the goal from ``q`` (a bucket
        handle can swing past its upright goal; lids and knobs stop at theirs)."""
        gap = self.obj.q_goal - q
        return self._sign if abs(gap) < 1e-6 else float(np.sign(gap))

    def q_end(self, s: Stroke, q: float) -> float:
        """The joint angle the stroke drives towards from ``q``: its end progress (plus
        ``overshoot``), approached from ``q``'s side of the goal."""
        span = abs(self.obj.q_goal - self.obj.q_start)
        d = self.direction(q)
        return self.obj.q_goal - d * ((1.0 - s.end_progress) * span - s.overshoot)

    def lead_pose(self, s: Stroke, js: JointState) -> RigidTransform:
        """The attached pose moved ``lead`` metres along the anchor's direction of motion
        towards the goal (zero once the joint reached the stroke's end angle)."""
        X = self.target_pose(s, js, js.q)
        anchor = js.X_WF.multiply(self.anchor_F(s))
        d = self.direction(js.q)
        t = d * np.cross(js.axis, anchor - js.origin)
        t /= max(np.linalg.norm(t), 1e-9)
        left = d * (self.q_end(s, js.q) - js.q)
        lead = s.lead * float(np.clip(left / 0.05, 0.0, 1.0))
        return RigidTransform(X.rotation(), X.translation() + lead * t)

    # ---- control law -----------------------------------------------------------------
    def twist_towards(self, X_now: RigidTransform, X_goal: RigidTransform,
                      v_max: float, w_max: float = 1.0) -> tuple[np.ndarray, float, float]:
        """P-control palm twist; returns (twist[6], position error, rotation error)."""
        e_p = X_goal.translation() - X_now.translation()
        e_r = self._rotation_path(rotation_vector(
            X_goal.rotation().matrix() @ X_now.rotation().matrix().T))
        v = self.kp * e_p
        n = np.linalg.norm(v)
        if n > v_max:
            v *= v_max / n
        w = self.kr * e_r
        n = np.max(np.abs(w))  # per component: each axis may turn at MAX_ANGULAR
        if n > w_max:
            w *= w_max / n
        return np.concatenate([v, w]), float(np.linalg.norm(e_p)), float(np.linalg.norm(e_r))

    def _rotation_path(self, e_r: np.ndarray) -> np.ndarray:
        """Turn the long way round when that keeps the arm further from its joint limits
        (for rotations > 2 rad); keep the chosen direction until the turn is done."""
        angle = float(np.linalg.norm(e_r))
        if angle < 2.0:
            self._rot_dir = None
            return e_r
        axis = e_r / angle
        if self._rot_dir is None:
            short, long = self._limit_margin(axis * angle), self._limit_margin(
                -axis * (2.0 * np.pi - angle))
            self._rot_dir = axis if short >= long else -axis
        if axis @ self._rot_dir < 0.0:
            return -axis * (2.0 * np.pi - angle)
        return e_r

    def _limit_margin(self, rotvec: np.ndarray, steps: int = 8) -> float:
        """Smallest distance (rad) of an arm joint to its limit along the palm turning in
        place by ``rotvec``, integrated in ``steps`` damped-least-squares steps."""
        plant = self.plant
        ctx = self._scratch
        q = plant.GetPositions(self._ctx, self.robot.arm).copy()
        frame = self.robot.palm_body.body_frame()
        V = np.concatenate([rotvec / steps, np.zeros(3)])
        margin = np.inf
        for _ in range(steps):
            plant.SetPositions(ctx, self.robot.arm, q)
            J = plant.CalcJacobianSpatialVelocity(
                ctx, JacobianWrtVariable.kV, frame, PALM_CENTER_P, plant.world_frame(),
                plant.world_frame())[:, self._arm_v]
            q = q + np.linalg.solve(J.T @ J + 0.05**2 * np.eye(6), J.T @ V)
            margin = min(margin, float(np.min(np.minimum(q - self._q_lo, self._q_hi - q))))
        return margin

    def hand_action(self, q: np.ndarray) -> np.ndarray:
        return np.clip(2.0 * (q - self._lo) / (self._hi - self._lo) - 1.0, -1.0, 1.0)

    def action(self, twist: np.ndarray, hand_q: np.ndarray) -> np.ndarray:
        a = np.zeros(ACTION_SIZE)
        a[0:3] = twist[0:3] / MAX_LINEAR
        a[3:6] = twist[3:6] / MAX_ANGULAR
        a[6:] = self.hand_action(hand_q)
        return np.clip(a, -1.0, 1.0)

    def _hand(self, name: str) -> np.ndarray:
        return hand_vector(HAND_SHAPES[name], self._names)

    def act(self, ctx) -> np.ndarray:
        self._ctx = ctx
        js = self.joint_state(ctx)
        X = self.palm_pose(ctx)
        self._t += 1
        if self._stroke >= len(self.strokes) or self.phase == "hold":
            self.phase = "hold"
            return self.action(np.zeros(6), self._hand(self.strokes[-1].hand_release))
        s = self.strokes[self._stroke]
        prog = self.progress(js.q)
        if self.phase in ("pregrasp", "approach", "grasp", "actuate") and prog >= s.end_progress \
                and s.lift is None:
            self._goto("release")
        if self.phase == "pregrasp":
            goal = self.target_pose(s, js, js.q, np.asarray(s.pre_offset, float))
            tw, ep, er = self.twist_towards(X, goal, s.v_fast)
            if (ep < 0.02 and er < 0.12) or self._t > s.timeout:
                self._goto("approach")
            return self.action(tw, self._hand(s.hand_pre))
        if self.phase == "approach":
            goal = self.target_pose(s, js, js.q)
            tw, ep, er = self.twist_towards(X, goal, s.v_slow)
            self._hist.append(ep)
            settled = len(self._hist) > 10 and min(self._hist[:-10]) - ep < 0.002
            if (ep < 0.008 and er < 0.08) or settled or self._t > s.timeout:
                self._goto("grasp")
            return self.action(tw, self._hand(s.hand_pre))
        if self.phase == "grasp":
            goal = self.target_pose(s, js, js.q)
            tw, _, _ = self.twist_towards(X, goal, s.v_slow)
            if self._t >= s.grasp_steps:
                self._goto("actuate")
            return self.action(tw, self._hand(s.hand_grasp))
        if self.phase == "actuate":
            goal = self.lead_pose(s, js)
            tw, ep, _ = self.twist_towards(X, goal, s.v_actuate)
            self._hist.append(js.q)
            if s.lift is not None and prog >= s.end_progress:
                self._lift_from = X.translation().copy()
                self._lift_R = js.X_WO.rotation().matrix()
                self._goto("lift")
            elif self._stalled(s):
                self._regrasps += 1
                self._goto("release" if self._regrasps <= s.max_regrasps else "hold")
                self._release_from = None
                self._regrasp = True  # the same stroke again after the release
            return self.action(tw, self._hand(s.hand_grasp))
        if self.phase == "lift":
            goal = RigidTransform(self.target_pose(s, js, js.q).rotation(),
                                  self._lift_from + self._lift_R @ np.asarray(s.lift, float))
            tw, _, _ = self.twist_towards(X, goal, s.v_actuate)
            return self.action(tw, self._hand(s.hand_grasp))
        if self.phase == "release":
            if self._release_from is None:
                self._release_from = X
            R_WO = js.X_WO.rotation().matrix()
            goal = RigidTransform(self._release_from.rotation(), self._release_from.translation()
                                  + R_WO @ np.asarray(s.retreat, float))
            tw, ep, _ = self.twist_towards(X, goal, s.v_slow)
            if ep < 0.01 or self._t > s.timeout:
                self._release_from = None
                if not self._regrasp:
                    self._stroke += 1
                self._regrasp = False
                self._goto("pregrasp")
            return self.action(tw, self._hand(s.hand_release))
        raise RuntimeError(f"unknown phase {self.phase!r}")

    def _stalled(self, s: Stroke) -> bool:
        """No joint progress over the last ``stall_steps`` steps of actuation."""
        n = s.stall_steps
        if len(self._hist) < n:
            return False
        return abs(self._hist[-1] - self._hist[-n]) < s.stall_angle


def make_oracle(view):
    """The oracle of an episode (``view``: ``DartEnv.privileged()``, or anything with
    ``plant``, ``robot`` and ``obj``): the family spec's ``oracle_factory(plant, robot,
    obj)`` when it has one, else the stroke :class:`Oracle`."""
    from dart_drake.families import get_family

    factory = get_family(view.obj.category).oracle_factory
    if factory is not None:
        return factory(view.plant, view.robot, view.obj)
    return Oracle(view.plant, view.robot, view.obj)
