"""Faucet family: a welded faucet body (base plate, column, spout) whose handle on top
of the column turns about the column's vertical axis.

Object frame: origin on the floor (counter) under the column, z up, the spout and the
handle's lever pointing to the front (−x, towards the robot). Joint ``handle_joint``
about +z: q = 0 lever forward, positive turns it towards −y; q_start = 0, q_goal =
π/2 (the upper limit); the task counts the faucet turned when q > 1.5 rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.models.objects.common import (
    FUNCTIONAL_COLOR,
    STEEL,
    Family,
    draw,
    draw_ranges,
    in_ranges,
    validate_ranges,
)
from dart_drake.models.objects.sdf import (
    FrameSpec,
    Link,
    ModelSpec,
    Part,
    RevoluteJointSpec,
    joint_damping,
)

RANGES = {
    "base_radius": (0.025, 0.09),
    "base_height": (0.005, 0.03),
    "column_radius": (0.012, 0.04),
    "column_height": (0.06, 0.32),
    "spout_length": (0.06, 0.28),
    "spout_radius": (0.008, 0.025),
    "spout_height_ratio": (0.4, 0.9),
    "handle_length": (0.03, 0.17),
    "handle_thickness": (0.005, 0.028),
    "handle_pitch": (0.0, 0.6),
    "handle_mass": (0.03, 0.5),
}
CHOICES = {"base_shape": ("round", "square"), "handle_type": ("lever", "paddle", "cross", "knob")}
#: The seen region: lever or paddle handles and every parameter in these ranges.
SEEN = {
    "base_radius": (0.04, 0.065),
    "base_height": (0.008, 0.02),
    "column_radius": (0.018, 0.03),
    "column_height": (0.12, 0.22),
    "spout_length": (0.10, 0.20),
    "spout_radius": (0.010, 0.018),
    "spout_height_ratio": (0.55, 0.85),
    "handle_length": (0.07, 0.12),
    "handle_thickness": (0.008, 0.016),
    "handle_pitch": (0.1, 0.35),
    "handle_mass": (0.08, 0.25),
}
SEEN_HANDLES = ("lever", "paddle")
UNSEEN_FEATURES = ("cross_handle", "knob_handle", "long_handle", "tall")
Q_GOAL = float(np.pi / 2.0)
HUB_H = 0.025


@dataclass(frozen=True)
class FaucetParams:
    """Faucet shape (metres, rad, kg). ``handle_length``: lever length (cross: the
    span of two opposite arms; knob: three knob radii). ``handle_pitch``: upward tilt."""

    base_shape: str = "round"
    handle_type: str = "lever"
    base_radius: float = 0.05
    base_height: float = 0.012
    column_radius: float = 0.024
    column_height: float = 0.16
    spout_length: float = 0.15
    spout_radius: float = 0.014
    spout_height_ratio: float = 0.7
    handle_length: float = 0.095
    handle_thickness: float = 0.012
    handle_pitch: float = 0.2
    handle_mass: float = 0.15

    def __post_init__(self) -> None:
        validate_ranges(self, RANGES, CHOICES)


def joint_targets(p: FaucetParams) -> tuple[float, float]:
    """q_start = 0 (lever forward), q_goal = π/2 (the upper limit)."""
    return 0.0, Q_GOAL


def _handle_parts(p: FaucetParams) -> tuple[list[Part], tuple[float, float, float]]:
    """Parts of the handle link (origin on the column top) and its grasp point."""
    c = FUNCTIONAL_COLOR
    r_hub = 0.85 * p.column_radius
    parts = [Part("cylinder", (r_hub, HUB_H), (0.0, 0.0, HUB_H / 2.0), color=c)]
    length, t, pitch = p.handle_length, p.handle_thickness, p.handle_pitch
    z0 = 0.6 * HUB_H
    d = np.array([-np.cos(pitch), 0.0, np.sin(pitch)])
    if p.handle_type == "lever":
        centre = np.array([0.0, 0.0, z0]) + d * (length / 2.0)
        parts.append(Part("capsule", (t / 2.0, length), tuple(centre),
                          (0.0, -(np.pi / 2.0 - pitch), 0.0), c))
        grasp = np.array([0.0, 0.0, z0]) + d * (0.75 * length)
    elif p.handle_type == "paddle":
        width = max(0.025, 2.5 * t)
        centre = np.array([0.0, 0.0, z0]) + d * (length / 2.0)
        parts.append(Part("box", (length, width, t), tuple(centre), (0.0, pitch, 0.0), c))
        grasp = np.array([0.0, 0.0, z0]) + d * (0.75 * length)
    elif p.handle_type == "cross":
        arm = length / 2.0
        for k in range(4):
            yaw = np.pi / 2.0 * k
            centre = (-np.cos(yaw) * arm / 2.0, -np.sin(yaw) * arm / 2.0, z0 + 0.004)
            parts.append(Part("capsule", (t / 2.0, arm), centre, (0.0, -np.pi / 2.0, yaw), c))
        parts.append(Part("sphere", (r_hub,), (0.0, 0.0, HUB_H), color=c))
        grasp = np.array([-0.8 * arm, 0.0, z0 + 0.004])
    else:  # knob with a pointer ridge
        r_k = max(length / 3.0, r_hub + 0.004)
        h_k = max(0.03, 2.0 * t)
        parts.append(Part("cylinder", (r_k, h_k), (0.0, 0.0, HUB_H + h_k / 2.0), color=c))
        parts.append(Part("box", (r_k, 0.008, 0.008), (-r_k / 2.0, 0.0, HUB_H + h_k + 0.004),
                          color=c))
        grasp = np.array([-0.8 * r_k, 0.0, HUB_H + h_k])
    return parts, tuple(float(v) for v in grasp)


def build_model(p: FaucetParams, name: str = "faucet") -> ModelSpec:
    base = Link("base", (0.0, 0.0, 0.0), mass=2.0)
    bh, br = p.base_height, p.base_radius
    if p.base_shape == "round":
        base.parts.append(Part("cylinder", (br, bh), (0.0, 0.0, bh / 2.0), color=STEEL))
    else:
        base.parts.append(Part("box", (2 * br, 1.6 * br, bh), (0.0, 0.0, bh / 2.0), color=STEEL))
    cr, ch = p.column_radius, p.column_height
    base.parts.append(Part("cylinder", (cr, ch), (0.0, 0.0, bh + ch / 2.0), color=STEEL))
    z_sp = bh + p.spout_height_ratio * ch
    sr, sl = p.spout_radius, p.spout_length
    base.parts.append(Part("cylinder", (sr, sl), (-(cr + sl / 2.0) + sr, 0.0, z_sp),
                           (0.0, np.pi / 2.0, 0.0), STEEL))
    base.parts.append(Part("cylinder", (0.8 * sr, 0.03), (-(cr + sl) + 1.8 * sr, 0.0,
                                                         z_sp - 0.015), color=STEEL))
    parts, grasp = _handle_parts(p)
    handle = Link("handle", (0.0, 0.0, bh + ch), mass=p.handle_mass, parts=parts,
                  balanced=True, mu=1.0)
    axis = (0.0, 0.0, 1.0)
    q_start, q_goal = joint_targets(p)
    joint = RevoluteJointSpec("handle_joint", "base", "handle", axis, q_start, q_goal,
                              joint_damping(handle, axis))
    return ModelSpec(name, [base, handle], joint, [FrameSpec("grasp_point", "handle", grasp)])


def build_faucet(params: FaucetParams, name: str = "faucet") -> str:
    """SDFormat 1.9 text of one faucet."""
    return build_model(params, name).to_sdf()


def in_seen_region(p: FaucetParams) -> bool:
    return p.handle_type in SEEN_HANDLES and in_ranges(p, SEEN)


def sample(split: str, index: int, rng: np.random.Generator) -> FaucetParams:
    """Seen: uniform in ``SEEN``, a lever or paddle handle, round or square base.
    Unseen instance ``index`` changes the seen draw by ``UNSEEN_FEATURES[index % 4]``:
    a cross handle; a knob; a lever longer than any seen one; a taller column."""
    values = draw_ranges(rng, SEEN)
    values["base_shape"] = ("round", "square")[int(rng.integers(2))]
    values["handle_type"] = SEEN_HANDLES[int(rng.integers(2))]
    if split == "unseen":
        feature = UNSEEN_FEATURES[index % len(UNSEEN_FEATURES)]
        if feature == "cross_handle":
            values["handle_type"] = "cross"
        elif feature == "knob_handle":
            values["handle_type"] = "knob"
        elif feature == "long_handle":
            values["handle_length"] = draw(rng, 0.135, 0.17)
        else:
            values["column_height"] = draw(rng, 0.25, 0.32)
    return FaucetParams(**values)


FAMILY = Family("faucet", FaucetParams, build_model, sample, in_seen_region, joint_targets,
                functional_links=("handle",), joint_name="handle_joint",
                unseen_features=UNSEEN_FEATURES, ranges=RANGES, seen_ranges=SEEN)
