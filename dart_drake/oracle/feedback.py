"""A state-feedback expert for DAgger: the stroke oracle's control law with its phase
re-derived from the state at every step, so that its action is a function of the state
alone (no timers, no phase history).

Why: :class:`dart_drake.oracle.controller.Oracle` is a phase machine. On the states a
cloned policy reaches, its label depends on its own phase and the steps it has spent in
it, so the labels describe the oracle's trajectory rather than corrections of the
policy's (``results/bootstrap.md``, "What the runs say" 9). This expert answers "what
should the hand do here" from the palm's pose relative to the stroke's attached pose:

* the part at the stroke's end progress: ``hold`` (zero twist, the release shape);
* the palm *engaged* — the hand touching the part with the palm near the attached pose
  of the part's current angle (lagging it along the anchor's arc, as it does while a
  lid turns under the hook, or ahead of it by at most ``lead`` plus a margin), or the
  palm at the attached pose: ``actuate`` (the lead pose, the grasp shape);
* the palm in the approach corridor — within ``corridor`` of the segment from the
  pre-grasp pose to the attached pose, with the orientation nearly right: ``approach``
  (the attached pose, slow, the pre-grasp shape);
* otherwise ``pregrasp`` (the pre-grasp pose, fast, the pre-grasp shape).

A part that has moved but is off the hook (a slip, or a lid resting ajar) sends the
palm back to the attached pose, or, from further away, to the pre-grasp pose: the
phase machine's stall-and-regrasp, without its timer. Measured on this machine (an
ad-hoc script, not committed): it
solves every seen instance of Box, Trashcan, Toilet and Laptop from a clean start
(1 episode each), and 9/11 Box and 11/11 Trashcan instances after 20
steps of uniform random actions (``tests/test_oracle_feedback.py`` checks a few).
Built and measured for the lids; it accepts any family of one stroke without a lift.
The bucket's two strokes raise ``ValueError`` (the drawer has its own oracle).
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform

from dart_drake.oracle.controller import Oracle
from dart_drake.oracle.geometry import rotation_vector


class FeedbackOracle(Oracle):
    """See the module docstring. ``task``: the episode's task (its contact summary).

    *Near* the attached pose, in :meth:`errors`' frame: |``back``| and |``side``| below
    ``engage`` (m), ``along`` in [−``lag``, ``lead`` + ``margin``] (the palm lags the
    attached pose while a lid turns under the hook) and ``rot`` below ``engage_rot``
    (rad). Then, in order: near and touching the part → ``actuate``; within
    ``arrived`` (m) of the attached pose (``along`` up to half the lead), touching or
    not → ``actuate``; near, not touching, the part moved (progress above ``moved``)
    and ``along`` at most half the lead → ``approach`` (the part is off the hook); in
    the corridor (``corridor`` m from the pre-grasp-to-attached segment, ``rot`` below
    ``corridor_rot``) → ``approach``; else ``pregrasp``."""

    def __init__(self, plant, robot, obj, task, engage: float = 0.05, engage_rot: float = 0.6,
                 lag: float = 0.25, corridor: float = 0.02, corridor_rot: float = 0.2,
                 margin: float = 0.02, arrived: float = 0.012, moved: float = 0.02,
                 **kwargs) -> None:
        super().__init__(plant, robot, obj, **kwargs)
        self.task = task
        if len(self.strokes) != 1 or self.strokes[0].lift is not None:
            raise ValueError(f"FeedbackOracle needs one stroke without a lift; {obj.category} "
                             f"has {len(self.strokes)} stroke(s)")
        for name, v in (("engage", engage), ("engage_rot", engage_rot), ("lag", lag),
                        ("corridor", corridor), ("corridor_rot", corridor_rot),
                        ("margin", margin), ("arrived", arrived), ("moved", moved)):
            if not v > 0.0:
                raise ValueError(f"{name} must be > 0, got {v!r}")
        self.engage, self.engage_rot, self.lag = engage, engage_rot, lag
        self.corridor, self.corridor_rot, self.margin = corridor, corridor_rot, margin
        self.arrived, self.moved = arrived, moved

    def read(self, ctx) -> dict:
        """The state the control step needs, read once: the part's joint state ``js``,
        the palm pose ``X``, the attached pose ``T`` and the pre-grasp pose ``P`` of the
        part's current angle."""
        s = self.strokes[0]
        js = self.joint_state(ctx)
        return {"js": js, "X": self.palm_pose(ctx), "T": self.target_pose(s, js, js.q),
                "P": self.target_pose(s, js, js.q, np.asarray(s.pre_offset, float))}

    def errors(self, ctx, state: dict | None = None) -> dict[str, float]:
        """The palm's error from the attached pose of the part's current angle, in the
        frame (t: the anchor's direction of motion towards the goal; n: towards the
        pre-grasp pose, off t; b = t × n): ``along``, ``back``, ``side``, ``rot``
        (rad), and ``corridor`` (distance from the pre-grasp-to-attached segment).
        ``state``: :meth:`read`'s output for ``ctx`` (read here when omitted)."""
        s = self.strokes[0]
        state = self.read(ctx) if state is None else state
        js, X, T = state["js"], state["X"], state["T"]
        e = X.translation() - T.translation()
        anchor = js.X_WF.multiply(self.anchor_F(s))
        t = self.direction(js.q) * np.cross(js.axis, anchor - js.origin)
        t /= max(np.linalg.norm(t), 1e-9)
        seg = state["P"].translation() - T.translation()
        n = seg - (seg @ t) * t
        n /= max(np.linalg.norm(n), 1e-9)
        u = float(np.clip(e @ seg / max(seg @ seg, 1e-12), 0.0, 1.0))
        return {"along": float(e @ t), "back": float(e @ n),
                "side": float(e @ np.cross(t, n)),
                "rot": float(np.linalg.norm(rotation_vector(
                    T.rotation().matrix() @ X.rotation().matrix().T))),
                "corridor": float(np.linalg.norm(e - u * seg)),
                "progress": self.progress(js.q)}

    def _rotation_path(self, e_r: np.ndarray) -> np.ndarray:
        """The stroke oracle's choice of the long way round, made afresh at every step
        (its memory of the chosen direction would be state outside the plant)."""
        self._rot_dir = None
        return super()._rotation_path(e_r)

    def touching(self, ctx) -> bool:
        """A finger or the palm touches the functional part."""
        summary = self.task.contact_summary(ctx)
        return bool(summary.fingers_on_functional) or summary.palm_on_functional

    def classify(self, ctx, state: dict | None = None) -> str:
        """The phase the state implies (module docstring); ``state`` as in :meth:`errors`."""
        s = self.strokes[0]
        e = self.errors(ctx, state)
        if e["progress"] >= s.end_progress:
            return "hold"
        touching = self.touching(ctx)
        near = -self.engage < e["back"] < self.engage and abs(e["side"]) < self.engage \
            and -self.lag <= e["along"] <= s.lead + self.margin and e["rot"] < self.engage_rot
        if touching and near:
            return "actuate"
        if abs(e["back"]) < self.arrived and abs(e["side"]) < self.arrived \
                and -self.arrived <= e["along"] <= 0.5 * s.lead \
                and e["rot"] < 0.5 * self.corridor_rot:
            return "actuate"  # at the attached pose, not touching yet: lead on
        if near and e["progress"] > self.moved and e["along"] <= 0.5 * s.lead:
            return "approach"  # the part moved and is off the hook: back to its edge
        if e["corridor"] < self.corridor and e["rot"] < self.corridor_rot:
            return "approach"
        return "pregrasp"

    def act(self, ctx) -> np.ndarray:
        self._ctx = ctx
        s = self.strokes[0]
        state = self.read(ctx)
        self.phase = self.classify(ctx, state)
        if self.phase == "hold":
            return self.action(np.zeros(6), self._hand(s.hand_release))
        js, X = state["js"], state["X"]
        if self.phase == "actuate":
            tw, _, _ = self.twist_towards(X, self.lead_pose(s, js), s.v_actuate)
            return self.action(tw, self._hand(s.hand_grasp))
        if self.phase == "approach":
            tw, _, _ = self.twist_towards(X, state["T"], s.v_slow)
            return self.action(tw, self._hand(s.hand_pre))
        goal: RigidTransform = state["P"]
        tw, _, _ = self.twist_towards(X, goal, s.v_fast)
        return self.action(tw, self._hand(s.hand_pre))


def make_feedback_oracle(view) -> FeedbackOracle:
    """The state-feedback expert of an episode (``view``: ``DartEnv.privileged()``)."""
    return FeedbackOracle(view.plant, view.robot, view.obj, view.task)
