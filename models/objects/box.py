"""Box family: a welded open storage box whose lid opens on a hinge at the back.

Object frame: origin on the floor under the box's centre, z up, front (the lid's
handle, towards the robot) at −x, hinge along +y at the top back edge. Joint
``lid_joint``: q = 0 closed, positive opens; q_start = 0, q_goal = ``open_angle``
(the upper limit, 1.8–2.1 rad seen).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.models.objects.common import (
    BROWN,
    FUNCTIONAL_COLOR,
    GREY,
    Family,
    bar_handle,
    box_walls,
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
    "length": (0.12, 0.52),
    "width": (0.12, 0.52),
    "height": (0.05, 0.36),
    "wall_thickness": (0.004, 0.02),
    "lid_thickness": (0.004, 0.045),
    "skirt": (0.01, 0.05),
    "handle_size": (0.02, 0.14),
    "open_angle": (1.5, 2.5),
    "lid_mass": (0.05, 1.0),
}
CHOICES = {"lid_style": ("flat", "cap"), "handle_type": ("lip", "knob", "strap")}
#: The seen region: flat lids with a lip or knob handle, parameters in these ranges.
SEEN = {
    "length": (0.20, 0.40),
    "width": (0.20, 0.40),
    "height": (0.10, 0.25),
    "wall_thickness": (0.006, 0.012),
    "lid_thickness": (0.008, 0.02),
    "skirt": (0.015, 0.04),
    "handle_size": (0.04, 0.10),
    "open_angle": (1.8, 2.1),
    "lid_mass": (0.1, 0.4),
}
SEEN_HANDLES = ("lip", "knob")
UNSEEN_FEATURES = ("cap_lid", "strap_handle", "thick_lid", "flat_wide")
SKIRT_T = 0.006


@dataclass(frozen=True)
class BoxParams:
    """Box shape (metres, rad, kg). ``length`` along x (front to back), ``width`` along
    y. A ``cap`` lid has a skirt of height ``skirt`` hanging over the front and sides
    (flat lids ignore ``skirt``). ``handle_size``: lip/strap width, knob diameter × 2."""

    lid_style: str = "flat"
    handle_type: str = "lip"
    length: float = 0.3
    width: float = 0.3
    height: float = 0.16
    wall_thickness: float = 0.008
    lid_thickness: float = 0.012
    skirt: float = 0.025
    handle_size: float = 0.07
    open_angle: float = 1.95
    lid_mass: float = 0.2

    def __post_init__(self) -> None:
        validate_ranges(self, RANGES, CHOICES)


def joint_targets(p: BoxParams) -> tuple[float, float]:
    """q_start = 0 (closed), q_goal = ``open_angle`` (the upper limit)."""
    return 0.0, p.open_angle


def build_model(p: BoxParams, name: str = "box") -> ModelSpec:
    length, w, h, t = p.length, p.width, p.height, p.wall_thickness
    base = Link("base", (0.0, 0.0, 0.0), mass=2.0)
    tb = max(0.006, t)
    base.parts.append(Part("box", (length, w, tb), (0.0, 0.0, tb / 2.0), color=BROWN))
    base.parts += box_walls(length, w, tb, h, t, BROWN)
    cap = p.lid_style == "cap"
    margin = SKIRT_T + 0.002 if cap else 0.005
    ll, wl, lt = length + 2 * margin, w + 2 * margin, p.lid_thickness
    x_h = length / 2.0 + margin
    for y in (-w / 4.0, w / 4.0):
        base.parts.append(Part("cylinder", (0.008, 0.04), (x_h, y, h + 0.003),
                               (np.pi / 2.0, 0.0, 0.0), GREY, collide=False))
    c = FUNCTIONAL_COLOR
    lid = Link("lid", (x_h, 0.0, h + 0.001), mass=p.lid_mass, balanced=True, mu=1.0)
    lid.parts.append(Part("box", (ll, wl, lt), (-ll / 2.0, 0.0, lt / 2.0), color=c))
    if cap:
        sk = p.skirt
        lid.parts.append(Part("box", (SKIRT_T, wl, sk), (-ll + SKIRT_T / 2.0, 0.0, -sk / 2.0),
                              color=c))
        for y in (-(wl - SKIRT_T) / 2.0, (wl - SKIRT_T) / 2.0):
            lid.parts.append(Part("box", (ll, SKIRT_T, sk), (-ll / 2.0, y, -sk / 2.0), color=c))
    x_front = -ll
    if p.handle_type == "lip":
        lid.parts.append(Part("box", (0.03, p.handle_size, 0.005),
                              (x_front - 0.015, 0.0, lt - 0.0025), color=c))
        grasp = (x_front - 0.015, 0.0, lt)
    elif p.handle_type == "knob":
        r = p.handle_size / 4.0
        lid.parts.append(Part("cylinder", (r, 0.02), (x_front + 0.035, 0.0, lt + 0.01), color=c))
        grasp = (x_front + 0.035, 0.0, lt + 0.02)
    else:
        parts, grasp = bar_handle(x_front + 0.03, lt, p.handle_size, 0.006, 0.02, c)
        lid.parts += parts
    axis = (0.0, 1.0, 0.0)
    q_start, q_goal = joint_targets(p)
    joint = RevoluteJointSpec("lid_joint", "base", "lid", axis, q_start, q_goal,
                              joint_damping(lid, axis))
    return ModelSpec(name, [base, lid], joint, [FrameSpec("grasp_point", "lid", grasp)])


def build_box(params: BoxParams, name: str = "box") -> str:
    """SDFormat 1.9 text of one box."""
    return build_model(params, name).to_sdf()


def in_seen_region(p: BoxParams) -> bool:
    return p.lid_style == "flat" and p.handle_type in SEEN_HANDLES and in_ranges(p, SEEN)


def sample(split: str, index: int, rng: np.random.Generator) -> BoxParams:
    """Seen: uniform in ``SEEN``, flat lid, lip or knob handle. Unseen instance
    ``index`` changes the seen draw by ``UNSEEN_FEATURES[index % 4]``: a cap lid with
    a skirt; a strap (bar) handle; a lid thicker than any seen one; a flat, wide box."""
    values = draw_ranges(rng, SEEN)
    values["lid_style"] = "flat"
    values["handle_type"] = SEEN_HANDLES[int(rng.integers(2))]
    if split == "unseen":
        feature = UNSEEN_FEATURES[index % len(UNSEEN_FEATURES)]
        if feature == "cap_lid":
            values["lid_style"] = "cap"
        elif feature == "strap_handle":
            values["handle_type"] = "strap"
        elif feature == "thick_lid":
            values["lid_thickness"] = draw(rng, 0.026, 0.045)
        else:
            values["height"] = draw(rng, 0.05, 0.09)
            values["length"] = draw(rng, 0.44, 0.52)
    return BoxParams(**values)


FAMILY = Family("box", BoxParams, build_model, sample, in_seen_region, joint_targets,
                functional_links=("lid",), joint_name="lid_joint",
                unseen_features=UNSEEN_FEATURES, ranges=RANGES, seen_ranges=SEEN)
