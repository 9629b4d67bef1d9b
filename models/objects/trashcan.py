"""Trashcan family: a welded open bin whose lid opens on a hinge at the back.

Object frame: origin on the floor under the bin's centre, z up, front (the lid's
handle side, towards the robot) at −x, the hinge along +y at the top back edge.
Joint ``lid_joint``: q = 0 closed, positive opens; q_start = 0, q_goal =
``open_angle`` (the upper limit, 1.5–1.75 rad seen).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.models.objects.common import (
    FUNCTIONAL_COLOR,
    GREEN,
    GREY,
    Family,
    bar_handle,
    box_walls,
    draw,
    draw_ranges,
    in_ranges,
    ring_walls,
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
    "width": (0.20, 0.52),
    "depth_ratio": (0.5, 1.4),
    "height": (0.28, 0.82),
    "wall_thickness": (0.004, 0.015),
    "lid_thickness": (0.008, 0.05),
    "lid_overhang": (0.0, 0.03),
    "handle_size": (0.03, 0.16),
    "open_angle": (1.3, 2.0),
    "lid_mass": (0.1, 1.0),
}
CHOICES = {"body_shape": ("round", "square", "rect"), "handle_type": ("bar", "tab", "knob")}
#: The seen region: round or square bins with a bar handle, parameters in these ranges.
SEEN = {
    "width": (0.26, 0.40),
    "depth_ratio": (0.9, 1.1),
    "height": (0.36, 0.50),
    "wall_thickness": (0.005, 0.01),
    "lid_thickness": (0.015, 0.03),
    "lid_overhang": (0.005, 0.02),
    "handle_size": (0.06, 0.12),
    "open_angle": (1.5, 1.75),
    "lid_mass": (0.2, 0.5),
}
UNSEEN_FEATURES = ("rect_body", "tab_handle", "knob_handle", "short_or_wide")
SIDES = 16


@dataclass(frozen=True)
class TrashcanParams:
    """Trashcan shape (metres, rad, kg). ``width`` along y (the diameter of a round
    bin); ``depth_ratio`` = depth (x) / width, ignored by round bins;
    ``handle_size``: bar length, tab width or knob diameter × 4."""

    body_shape: str = "round"
    handle_type: str = "bar"
    width: float = 0.32
    depth_ratio: float = 1.0
    height: float = 0.5
    wall_thickness: float = 0.007
    lid_thickness: float = 0.02
    lid_overhang: float = 0.01
    handle_size: float = 0.09
    open_angle: float = 1.6
    lid_mass: float = 0.3

    def __post_init__(self) -> None:
        validate_ranges(self, RANGES, CHOICES)


def joint_targets(p: TrashcanParams) -> tuple[float, float]:
    """q_start = 0 (closed), q_goal = ``open_angle`` (the upper limit)."""
    return 0.0, p.open_angle


def _handle(p: TrashcanParams, x_front: float, t: float):
    c = FUNCTIONAL_COLOR
    if p.handle_type == "bar":
        return bar_handle(x_front + 0.04, t, p.handle_size, 0.008, 0.025, c)
    if p.handle_type == "tab":
        part = Part("box", (0.035, p.handle_size, 0.006), (x_front - 0.0175, 0.0, t - 0.003),
                    color=c)
        return [part], (x_front - 0.02, 0.0, t)
    r = max(0.012, p.handle_size / 8.0)
    parts = [Part("cylinder", (0.6 * r, 0.015), (x_front + 0.05, 0.0, t + 0.0075), color=c),
             Part("sphere", (r,), (x_front + 0.05, 0.0, t + 0.015 + 0.7 * r), color=c)]
    return parts, (x_front + 0.05, 0.0, t + 0.015 + 1.7 * r)


def build_model(p: TrashcanParams, name: str = "trashcan") -> ModelSpec:
    w, h, t = p.width, p.height, p.wall_thickness
    round_ = p.body_shape == "round"
    d = w if round_ else w * p.depth_ratio
    tb = max(0.008, 1.5 * t)
    base = Link("base", (0.0, 0.0, 0.0), mass=3.0)
    if round_:
        base.parts.append(Part("cylinder", (w / 2.0, tb), (0.0, 0.0, tb / 2.0), color=GREEN))
        base.parts += ring_walls(w / 2.0 - t, w / 2.0 - t, tb, h, t, SIDES, GREEN)
        base.parts.append(Part("cylinder", (w / 2.0 + 0.006, 0.03), (0.0, 0.0, 0.015),
                               color=GREY))
    else:
        base.parts.append(Part("box", (d, w, tb), (0.0, 0.0, tb / 2.0), color=GREEN))
        base.parts += box_walls(d, w, tb, h, t, GREEN)
        base.parts.append(Part("box", (d + 0.012, w + 0.012, 0.03), (0.0, 0.0, 0.015),
                               color=GREY))
    ov, lt = p.lid_overhang, p.lid_thickness
    x_h = d / 2.0 + ov
    for y in (-w / 4.0, w / 4.0):
        base.parts.append(Part("cylinder", (0.01, 0.04), (x_h, y, h + 0.004),
                               (np.pi / 2.0, 0.0, 0.0), GREY, collide=False))
    lid = Link("lid", (x_h, 0.0, h + 0.001), mass=p.lid_mass, balanced=True, mu=1.0)
    if round_:
        r_l = w / 2.0 + ov
        lid.parts.append(Part("cylinder", (r_l, lt), (-r_l, 0.0, lt / 2.0),
                              color=FUNCTIONAL_COLOR))
        x_front = -2.0 * r_l
    else:
        lid.parts.append(Part("box", (d + 2 * ov, w + 2 * ov, lt), (-(d / 2.0 + ov), 0.0, lt / 2),
                              color=FUNCTIONAL_COLOR))
        x_front = -(d + 2 * ov)
    parts, grasp = _handle(p, x_front, lt)
    lid.parts += parts
    axis = (0.0, 1.0, 0.0)
    q_start, q_goal = joint_targets(p)
    joint = RevoluteJointSpec("lid_joint", "base", "lid", axis, q_start, q_goal,
                              joint_damping(lid, axis))
    return ModelSpec(name, [base, lid], joint, [FrameSpec("grasp_point", "lid", grasp)])


def build_trashcan(params: TrashcanParams, name: str = "trashcan") -> str:
    """SDFormat 1.9 text of one trashcan."""
    return build_model(params, name).to_sdf()


def in_seen_region(p: TrashcanParams) -> bool:
    return (p.body_shape in ("round", "square") and p.handle_type == "bar"
            and in_ranges(p, SEEN))


def sample(split: str, index: int, rng: np.random.Generator) -> TrashcanParams:
    """Seen: uniform in ``SEEN``, round or square body, bar handle. Unseen instance
    ``index`` changes the seen draw by ``UNSEEN_FEATURES[index % 4]``: a rectangular
    (narrow) bin; a tab (lip) handle; a knob handle; a shorter or a wider bin. (Seen
    heights stop at 0.50 m so that no closed bin reaches the robot's home hand pose,
    about 0.6 m above the floor at the nominal position.)"""
    values = draw_ranges(rng, SEEN)
    values["body_shape"] = ("round", "square")[int(rng.integers(2))]
    values["handle_type"] = "bar"
    if split == "unseen":
        feature = UNSEEN_FEATURES[index % len(UNSEEN_FEATURES)]
        if feature == "rect_body":
            values["body_shape"] = "rect"
            values["depth_ratio"] = draw(rng, 0.55, 0.8)
        elif feature == "tab_handle":
            values["handle_type"] = "tab"
        elif feature == "knob_handle":
            values["handle_type"] = "knob"
        elif rng.integers(2) == 0:
            values["height"] = draw(rng, 0.28, 0.33)
        else:
            values["width"] = draw(rng, 0.44, 0.52)
    return TrashcanParams(**values)


FAMILY = Family("trashcan", TrashcanParams, build_model, sample, in_seen_region, joint_targets,
                functional_links=("lid",), joint_name="lid_joint",
                unseen_features=UNSEEN_FEATURES, ranges=RANGES, seen_ranges=SEEN)
