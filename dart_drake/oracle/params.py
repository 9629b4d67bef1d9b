"""Parameters of the scripted oracle: hand shapes, the ``Stroke`` record and the stroke
builders the family specs use (``FamilySpec.oracle_strokes``).

Offsets and directions are in the object frame O (x to the back, away from the
robot; y to the left; z up) with the part at its start angle; they turn with the
part (offsets fully, palm orientations ``follow`` times the joint angle).
Palm orientation is given by the palm's inner normal and the finger direction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.models.objects.registry import ObjectHandle

Vec = tuple[float, float, float]

#: Hand shapes: joint name -> target angle (rad); unnamed joints are 0 (open, straight).
#: J2 is the finger's MCP flexion, J1 its PIP flexion (J0 follows J1), J3 abduction.
HAND_SHAPES: dict[str, dict[str, float]] = {
    "open": {},
    # a flat hook: proximal straight, middle bent 46°, distal horizontal.
    "hook": {**{f"{f}J1": 0.8 for f in ("FF", "MF", "RF", "LF")},
             "THJ4": 1.0, "THJ3": 0.0},
    # fingers bent 80° at the knuckles, straight after: a wall below the knuckle line.
    "wall": {**{f"{f}J2": 1.4 for f in ("FF", "MF", "RF", "LF")},
             **{f"{f}J1": 0.2 for f in ("FF", "MF", "RF", "LF")}, "THJ4": 1.0},
    # power wrap around a bar across the fingers, thumb opposing.
    # the hook closed round a bar: middle phalanx horizontal, distal curled up behind it.
    "wrap": {**{f"{f}J2": 0.2 for f in ("FF", "MF", "RF", "LF")},
             **{f"{f}J1": 1.5 for f in ("FF", "MF", "RF", "LF")}, "THJ4": 1.0},
    # the middle finger straight, the others curled into the palm out of its way.
    "point": {**{f"{f}J2": 1.5 for f in ("FF", "RF", "LF")},
              **{f"{f}J1": 1.5 for f in ("FF", "RF", "LF")}, "THJ4": 1.0, "THJ3": 0.6},
    # straight fingers, thumb folded against the palm (a paddle).
    "flat": {"THJ4": 1.0, "THJ3": 0.6},
}


def hand_vector(shape: dict[str, float], joint_names: list[str]) -> np.ndarray:
    """The 20 actuated joint targets of a hand shape, in ``joint_names`` order."""
    unknown = set(shape) - set(joint_names)
    if unknown:
        raise ValueError(f"hand shape names unknown joints {sorted(unknown)}")
    return np.array([shape.get(n, 0.0) for n in joint_names])


@dataclass(frozen=True)
class Stroke:
    """One grasp-and-actuate stroke of the oracle.

    anchor: the reference point on the part — ``grasp`` (the model's grasp frame) or
      ``front_bottom`` (the part's front edge at its bottom face, from its collision
      parts).
    palm_offset: palm centre minus anchor (O axes at the start angle), plus
      ``offset_extent`` times how far the part reaches beyond the anchor in +x/+y/+z,
      plus ``offset_gap`` times the overhang in front of the rest of the object
      (``front_gap``). The offset turns with the part ``offset_follow`` times its angle
      (1: rigidly attached; 0: fixed in the object frame, for round handles).
    normal, fingers: palm inner normal and finger direction (O axes, start angle).
    follow: the palm turns ``follow`` × the angle turned about the joint axis
      (negative: the hand leans back as a lid opens); ``tilt`` turns the whole hand
      pose (orientation and palm offset) about the anchor, about the same axis.
    pre_offset: extra offset of the pre-grasp pose (approach from there).
    lead: the actuation target is the attached pose moved ``lead`` metres along the
      anchor's circle about the joint axis, towards the goal, until the end angle.
    end_progress: the stroke ends at this task progress (release, next stroke);
      overshoot (rad) lets the target run past it.
    lift: after actuation, move the palm by this (O axes at the lift's start; the
      bucket), no release.
    v_fast / v_slow / v_actuate: palm speed limits (m/s) of pre-grasp / approach,
      grasp and release / actuation and lift; timeout: steps per approach phase.
    stall_steps / stall_angle: actuation with less joint motion than stall_angle over
      stall_steps control steps re-grasps (at most max_regrasps times).
    retreat: the palm's release motion (O axes).
    """

    anchor: str = "grasp"
    palm_offset: Vec = (0.0, 0.0, 0.0)
    offset_extent: Vec = (0.0, 0.0, 0.0)
    offset_gap: Vec = (0.0, 0.0, 0.0)
    offset_follow: float = 1.0
    normal: Vec = (0.0, 0.0, -1.0)
    fingers: Vec = (1.0, 0.0, 0.0)
    follow: float = 1.0
    tilt: float = 0.0
    pre_offset: Vec = (0.0, 0.0, 0.06)
    hand_pre: str = "open"
    hand_grasp: str = "open"
    hand_release: str = "open"
    lead: float = 0.05
    end_progress: float = 1.0
    overshoot: float = 0.1
    lift: Vec | None = None
    v_fast: float = 0.3
    v_slow: float = 0.1
    v_actuate: float = 0.2
    timeout: int = 60
    grasp_steps: int = 8
    stall_steps: int = 30
    stall_angle: float = 0.02
    max_regrasps: int = 3
    retreat: Vec = (-0.06, 0.0, 0.04)

    def __post_init__(self) -> None:
        if self.anchor not in ("grasp", "front_bottom"):
            raise ValueError(f"anchor must be grasp/front_bottom, got {self.anchor!r}")
        for name in ("hand_pre", "hand_grasp", "hand_release"):
            if getattr(self, name) not in HAND_SHAPES:
                raise ValueError(f"{name} must be one of {list(HAND_SHAPES)}, "
                                 f"got {getattr(self, name)!r}")
        if not 0.0 < self.end_progress <= 1.0:
            raise ValueError(f"end_progress must be in (0, 1], got {self.end_progress}")


def lid_strokes(obj: ObjectHandle, lean: float = -0.5) -> tuple[Stroke, ...]:
    """Hook the front edge from below (hand pointing down, palm to the lid, fingers
    hooked under the overhang), then lift it along its arc, the forearm leaning back.

    ``lean``: how fast the hand leans back (towards the robot) as the lid opens (the
    stroke's ``follow``); a family spec sets it (the toilet's long lid needs the most
    lean, -0.8, or the arm runs out of reach at the top; -0.5 for the others)."""
    hook = Stroke(anchor="front_bottom", palm_offset=(-0.034, 0.0, 0.113),
                  offset_gap=(1.0, 0.0, 0.0), normal=(1.0, 0.0, 0.0), fingers=(0.0, 0.0, -1.0),
                  follow=lean, tilt=-0.3, pre_offset=(-0.06, 0.0, 0.0),
                  hand_pre="hook", hand_grasp="hook", lead=0.06, timeout=80)
    return (hook,)


def turn_strokes(obj: ObjectHandle) -> tuple[Stroke, ...]:
    """Hand pointing down, finger pads on the leading side of the lever / nozzle (outer
    part, clear of the hub): push it round, the hand turning with it about the axis.
    Short cross arms and knobs (unseen faucets) are pushed by the middle finger alone
    (the others curled away from the hub): on a cross arm's side, on a knob's pointer
    ridge with the fingertip on the knob's top."""
    common = dict(anchor="grasp", normal=(0.0, -1.0, 0.0), fingers=(0.0, 0.0, -1.0),
                  follow=1.0, pre_offset=(0.0, 0.02, 0.06), lead=0.03, end_progress=0.98)
    handle = getattr(obj.params, "handle_type", "lever")
    if handle == "cross":
        return (Stroke(palm_offset=(0.011, 0.0, 0.152), offset_extent=(0.0, 1.0, 0.0),
                       hand_pre="point", hand_grasp="point", **common),)
    if handle == "knob":
        return (Stroke(palm_offset=(0.011, 0.003, 0.161), hand_pre="point",
                       hand_grasp="point", **common),)
    return (Stroke(palm_offset=(-0.02, 0.0, 0.144), offset_extent=(0.0, 1.0, 0.0),
                   hand_pre="flat", hand_grasp="flat", **common),)


def bucket_strokes(obj: ObjectHandle) -> tuple[Stroke, ...]:
    """Hand pointing down, palm to the back: the fingertips push the lowered bail's grip
    up and back along its arc (it lies just above the rim, no room under it); then the
    hook goes under the raised grip, closes round it and lifts the bucket."""
    r = 1.9 * obj.params.handle_radius  # the grip's radius
    push = Stroke(anchor="grasp", palm_offset=(0.006 - 0.7 * r, 0.0, 0.149 - 0.7 * r),
                  offset_follow=0.0, normal=(1.0, 0.0, 0.0), fingers=(0.0, 0.0, -1.0),
                  follow=0.0, pre_offset=(-0.04, 0.0, 0.0), hand_pre="flat", hand_grasp="flat",
                  lead=0.03, end_progress=0.75, overshoot=0.0, v_actuate=0.06,
                  retreat=(-0.04, 0.0, 0.0))
    wrap = Stroke(anchor="grasp", palm_offset=(-0.015, 0.0, 0.111 - r), offset_follow=0.0,
                  normal=(1.0, 0.0, 0.0), fingers=(0.0, 0.0, -1.0), follow=0.0,
                  pre_offset=(0.0, 0.0, -0.05), hand_pre="hook", hand_grasp="wrap",
                  end_progress=0.6, lift=(-0.12, 0.0, 0.33), grasp_steps=12, v_actuate=0.15)
    return (push, wrap)

