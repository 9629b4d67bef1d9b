"""Bucket family: a free (floating) open bucket resting on the floor with a bail
handle pivoting on two side lugs.

Object frame (= the bucket body frame): origin at the centre of the bottom, z up.
The pivot axis is +y; the handle lies lowered towards the front (−x, the robot) at
rest. Joint ``handle_joint``: q_start = −1.25 rad (lowered, the lower limit), q_goal
= 0 (upright), limits ±1.25 rad. The task also needs the bucket lifted 0.25 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.models.objects.common import (
    BLUE,
    FUNCTIONAL_COLOR,
    GREY,
    Family,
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
    "top_radius": (0.08, 0.21),
    "taper": (0.55, 1.0),
    "height": (0.14, 0.42),
    "wall_thickness": (0.003, 0.012),
    "handle_radius": (0.003, 0.013),
    "handle_rise": (0.6, 1.4),
    "pivot_drop": (0.0, 0.06),
    "mass": (0.2, 2.0),
    "handle_mass": (0.03, 0.3),
}
CHOICES = {"body_shape": ("round", "square"), "handle_shape": ("arc", "square")}
#: The seen region: round buckets with an arc handle and every parameter in these ranges.
SEEN = {
    "top_radius": (0.11, 0.16),
    "taper": (0.72, 0.9),
    "height": (0.20, 0.32),
    "wall_thickness": (0.004, 0.008),
    "handle_radius": (0.005, 0.009),
    "handle_rise": (0.85, 1.1),
    "pivot_drop": (0.01, 0.03),
    "mass": (0.5, 1.0),
    "handle_mass": (0.05, 0.12),
}
UNSEEN_FEATURES = ("square_body", "square_handle", "thick_handle", "wide_low")
Q_START = -1.25
SIDES = 16
ARC_SEGMENTS = 10
LUG = 0.014
FOOT_R = 0.004
FOOT_STIFFNESS = 2.0e4


@dataclass(frozen=True)
class BucketParams:
    """Bucket shape (metres, kg). ``top_radius``: inner radius (or half side) at the
    rim; ``taper`` = bottom/top radius; ``handle_rise`` = apex height / half-span."""

    body_shape: str = "round"
    handle_shape: str = "arc"
    top_radius: float = 0.13
    taper: float = 0.8
    height: float = 0.26
    wall_thickness: float = 0.006
    handle_radius: float = 0.007
    handle_rise: float = 1.0
    pivot_drop: float = 0.02
    mass: float = 0.8
    handle_mass: float = 0.08

    def __post_init__(self) -> None:
        validate_ranges(self, RANGES, CHOICES)


def joint_targets(p: BucketParams) -> tuple[float, float]:
    """q_start = −1.25 rad (handle lowered to the front), q_goal = 0 (upright)."""
    return Q_START, 0.0


def _segment(a: np.ndarray, b: np.ndarray, radius: float, color) -> Part:
    """A capsule from a to b (both in the y–z plane of the handle link)."""
    d = b - a
    gamma = float(np.arctan2(-d[1], d[2]))
    return Part("capsule", (radius, float(np.linalg.norm(d))), tuple((a + b) / 2.0),
                (gamma, 0.0, 0.0), color)


def build_model(p: BucketParams, name: str = "bucket") -> ModelSpec:
    square = p.body_shape == "square"
    h, t = p.height, p.wall_thickness
    r_top, r_bot = p.top_radius, p.top_radius * p.taper
    tb = max(0.006, 1.5 * t)
    base = Link("base", (0.0, 0.0, 0.0), mass=p.mass, mu=0.8)
    # The bottom plate is drawn full height but collides only above the floor; the
    # bucket stands on eight small feet (well-posed point contacts, no rocking).
    for z0, collide, visual in ((0.0, False, True), (FOOT_R, True, False)):
        shape = ("box", (2 * (r_bot + t), 2 * (r_bot + t), tb - z0)) if square else \
            ("cylinder", (r_bot + t, tb - z0))
        base.parts.append(Part(shape[0], shape[1], (0.0, 0.0, (tb + z0) / 2.0), color=BLUE,
                               collide=collide, visual=visual))
    r_feet = r_bot + t - 1.5 * FOOT_R
    for k in range(8):
        phi = np.pi / 4.0 * k
        scale = 1.0 if not square else 1.0 / max(abs(np.cos(phi)), abs(np.sin(phi)))
        base.parts.append(Part("sphere", (FOOT_R,), (scale * r_feet * np.cos(phi),
                                                     scale * r_feet * np.sin(phi), FOOT_R),
                               color=BLUE, visual=False, stiffness=FOOT_STIFFNESS))
    r_tb = r_bot + (r_top - r_bot) * tb / h
    base.parts += ring_walls(r_tb, r_top, tb, h, t, SIDES, BLUE, square=square)
    z_p = h - p.pivot_drop
    r_p = r_bot + (r_top - r_bot) * z_p / h + t
    a = r_p + LUG
    for y in (-1.0, 1.0):
        base.parts.append(Part("cylinder", (0.011, LUG + 0.004), (0.0, y * (r_p + LUG / 2.0), z_p),
                               (np.pi / 2.0, 0.0, 0.0), GREY))
    rise, hr = p.handle_rise * a, p.handle_radius
    handle = Link("handle", (0.0, 0.0, z_p), mass=p.handle_mass, balanced=True, mu=1.0)
    c = FUNCTIONAL_COLOR
    if p.handle_shape == "arc":
        phis = np.linspace(0.0, np.pi, ARC_SEGMENTS + 1)
        pts = [np.array([0.0, a * np.cos(f), rise * np.sin(f)]) for f in phis]
        handle.parts += [_segment(pts[i], pts[i + 1], hr, c) for i in range(ARC_SEGMENTS)]
    else:
        corners = [np.array([0.0, -a, 0.0]), np.array([0.0, -a, rise]),
                   np.array([0.0, a, rise]), np.array([0.0, a, 0.0])]
        handle.parts += [_segment(corners[i], corners[i + 1], hr, c) for i in range(3)]
    handle.parts.append(Part("cylinder", (1.9 * hr, 0.35 * a), (0.0, 0.0, rise),
                             (np.pi / 2.0, 0.0, 0.0), (0.2, 0.2, 0.22, 1.0)))
    axis = (0.0, 1.0, 0.0)
    q_start, _ = joint_targets(p)
    joint = RevoluteJointSpec("handle_joint", "base", "handle", axis, q_start, -q_start,
                              joint_damping(handle, axis, minimum=0.005))
    grasp = FrameSpec("grasp_point", "handle", (0.0, 0.0, rise))
    return ModelSpec(name, [base, handle], joint, [grasp])


def build_bucket(params: BucketParams, name: str = "bucket") -> str:
    """SDFormat 1.9 text of one bucket."""
    return build_model(params, name).to_sdf()


def in_seen_region(p: BucketParams) -> bool:
    return p.body_shape == "round" and p.handle_shape == "arc" and in_ranges(p, SEEN)


def sample(split: str, index: int, rng: np.random.Generator) -> BucketParams:
    """Seen: uniform in ``SEEN``, round body, arc handle. Unseen instance ``index``
    changes the seen draw by ``UNSEEN_FEATURES[index % 4]``: a square bucket; a
    square (U-shaped) handle; a thicker handle rod; a wide, low bucket."""
    values = draw_ranges(rng, SEEN)
    values.update(body_shape="round", handle_shape="arc")
    if split == "unseen":
        feature = UNSEEN_FEATURES[index % len(UNSEEN_FEATURES)]
        if feature == "square_body":
            values["body_shape"] = "square"
        elif feature == "square_handle":
            values["handle_shape"] = "square"
        elif feature == "thick_handle":
            values["handle_radius"] = draw(rng, 0.0105, 0.013)
        else:
            values["top_radius"] = draw(rng, 0.17, 0.21)
            values["height"] = draw(rng, 0.14, 0.185)
    return BucketParams(**values)


FAMILY = Family("bucket", BucketParams, build_model, sample, in_seen_region, joint_targets,
                functional_links=("handle",), joint_name="handle_joint", floating=True,
                unseen_features=UNSEEN_FEATURES, ranges=RANGES, seen_ranges=SEEN)
