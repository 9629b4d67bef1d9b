"""Toilet family: a welded toilet whose seat lid opens on a hinge at the back.

Object frame: origin on the floor under the centre of the bowl top, z up, the front
(where the robot stands) towards −x, the hinge axis along +y at the back of the seat.
Joint ``lid_joint``: q = 0 closed (lid on the seat), positive opens; the upper limit
is where the opened lid would touch the tank (at most 1.80 rad), and that limit is
the goal: q_start = 0, q_goal = upper limit (≈ 1.59–1.80 rad).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.models.objects.common import (
    FUNCTIONAL_COLOR,
    GREY,
    WHITE,
    Family,
    check_range,
    draw,
    draw_outside,
    draw_ranges,
    in_ranges,
    stadium_parts,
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
    "bowl_width": (0.30, 0.50),
    "bowl_aspect": (1.0, 1.7),
    "seat_height": (0.30, 0.50),
    "pedestal_ratio": (0.35, 0.85),
    "tank_height": (0.0, 0.45),
    "tank_width_ratio": (0.7, 1.25),
    "tank_depth": (0.10, 0.26),
    "lid_thickness": (0.008, 0.06),
    "lid_overhang": (0.0, 0.03),
    "hinge_gap": (0.02, 0.12),
    "lid_mass": (0.2, 2.0),
}
CHOICES = {"bowl_shape": ("round", "square")}
#: The seen region: round bowls with a tank and every parameter in these ranges.
SEEN = {
    "bowl_width": (0.34, 0.44),
    "bowl_aspect": (1.05, 1.55),
    "seat_height": (0.36, 0.44),
    "pedestal_ratio": (0.45, 0.75),
    "tank_height": (0.25, 0.40),
    "tank_width_ratio": (0.85, 1.15),
    "tank_depth": (0.14, 0.22),
    "lid_thickness": (0.018, 0.035),
    "lid_overhang": (0.005, 0.02),
    "hinge_gap": (0.045, 0.07),
    "lid_mass": (0.4, 0.9),
}
UNSEEN_FEATURES = ("square_bowl", "tankless", "lid_thickness", "large", "compact")
MIN_TANK = 0.12
MAX_OPEN = 1.80
SEAT_T = 0.02
BOWL_H = 0.18


@dataclass(frozen=True)
class ToiletParams:
    """Toilet shape (metres, kg). ``tank_height`` 0 means tankless (wall-hung style),
    otherwise it must be ≥ 0.12. ``bowl_aspect`` = bowl length / width."""

    bowl_shape: str = "round"
    bowl_width: float = 0.38
    bowl_aspect: float = 1.3
    seat_height: float = 0.40
    pedestal_ratio: float = 0.6
    tank_height: float = 0.32
    tank_width_ratio: float = 1.0
    tank_depth: float = 0.18
    lid_thickness: float = 0.025
    lid_overhang: float = 0.01
    hinge_gap: float = 0.055
    lid_mass: float = 0.6

    def __post_init__(self) -> None:
        validate_ranges(self, RANGES, CHOICES)
        if 0.0 < self.tank_height < MIN_TANK:
            raise ValueError(f"tank_height must be 0 (tankless) or in [{MIN_TANK}, 0.45], "
                             f"got {self.tank_height!r}")
        check_range("hinge_gap", self.hinge_gap, self.lid_thickness + 0.01, RANGES["hinge_gap"][1])


def _lid_length(p: ToiletParams) -> float:
    length = p.bowl_width * p.bowl_aspect
    x_hinge = length / 2.0 - 0.03
    return x_hinge + length / 2.0 + p.lid_overhang


def joint_targets(p: ToiletParams) -> tuple[float, float]:
    """q_start = 0 (closed); q_goal = the largest angle ≤ 1.80 rad at which the lid's
    outer back corner stays 5 mm in front of the tank."""
    if p.tank_height == 0.0:
        return 0.0, MAX_OPEN
    ll, t, clearance = _lid_length(p), p.lid_thickness, p.hinge_gap - 0.005
    theta = np.pi / 2.0
    while theta + 1e-3 <= MAX_OPEN and (-ll * np.cos(theta + 1e-3)
                                        + t * np.sin(theta + 1e-3)) <= clearance:
        theta += 1e-3
    return 0.0, round(float(theta), 4)


def build_model(p: ToiletParams, name: str = "toilet") -> ModelSpec:
    w, length = p.bowl_width, p.bowl_width * p.bowl_aspect
    rounded = p.bowl_shape == "round"
    z_seat = p.seat_height
    z_bowl_top = z_seat - SEAT_T
    z_bowl_bot = z_bowl_top - BOWL_H
    x_hinge = length / 2.0 - 0.03
    base = Link("base", (0.0, 0.0, 0.0), mass=25.0)
    base.parts += stadium_parts(length, w, BOWL_H, 0.0, z_bowl_top - BOWL_H / 2.0, WHITE,
                                front_round=rounded)
    base.parts += stadium_parts(length, w + 0.01, SEAT_T, 0.0, z_seat - SEAT_T / 2.0,
                                (0.97, 0.97, 0.95, 1.0), front_round=rounded)
    ped_w, ped_l = p.pedestal_ratio * w, 0.55 * length
    base.parts.append(Part("box", (ped_l, ped_w, z_bowl_bot), (0.1 * length, 0.0, z_bowl_bot / 2),
                           color=WHITE))
    base.parts.append(Part("box", (0.75 * length, ped_w + 0.06, 0.02), (0.1 * length, 0.0, 0.01),
                           color=WHITE))
    x_back = x_hinge + p.hinge_gap
    if p.tank_height > 0.0:
        tw = p.tank_width_ratio * w
        z_tank0 = z_seat - 0.08
        base.parts.append(Part("box", (p.tank_depth, tw, p.tank_height),
                               (x_back + p.tank_depth / 2.0, 0.0, z_tank0 + p.tank_height / 2.0),
                               color=WHITE))
        base.parts.append(Part("box", (p.tank_depth + 0.02, tw + 0.02, 0.025),
                               (x_back + p.tank_depth / 2.0, 0.0, z_tank0 + p.tank_height + 0.0125),
                               color=(0.97, 0.97, 0.95, 1.0)))
        base.parts.append(Part("cylinder", (0.018, 0.01), (x_back + p.tank_depth / 2.0, 0.0,
                                                            z_tank0 + p.tank_height + 0.03),
                               color=GREY, collide=False))
        x_conn1 = x_back + p.tank_depth
    else:  # tankless: a low hinge housing
        base.parts.append(Part("box", (0.06, 0.7 * w, 0.05), (x_back + 0.03, 0.0, z_seat + 0.015),
                               color=WHITE))
        x_conn1 = x_back + 0.06
    x_conn0 = length / 2.0 - 0.08
    base.parts.append(Part("box", (x_conn1 - x_conn0, 0.6 * w, z_seat - 0.08 - z_bowl_bot),
                           ((x_conn0 + x_conn1) / 2.0, 0.0, (z_seat - 0.08 + z_bowl_bot) / 2.0),
                           color=WHITE))
    for y in (-w / 3.0, w / 3.0):
        base.parts.append(Part("cylinder", (0.012, 0.035), (x_hinge, y, z_seat + 0.004),
                               (np.pi / 2.0, 0.0, 0.0), GREY, collide=False))
    ll, t = _lid_length(p), p.lid_thickness
    lid = Link("lid", (x_hinge, 0.0, z_seat + 0.002), mass=p.lid_mass, balanced=True, mu=1.0)
    lid.parts += stadium_parts(ll, w + 0.01, t, -ll / 2.0, t / 2.0, FUNCTIONAL_COLOR,
                               front_round=rounded)
    axis = (0.0, 1.0, 0.0)
    q_start, q_goal = joint_targets(p)
    joint = RevoluteJointSpec("lid_joint", "base", "lid", axis, q_start, q_goal,
                              joint_damping(lid, axis))
    grasp = FrameSpec("grasp_point", "lid", (-ll + 0.04, 0.0, t))
    return ModelSpec(name, [base, lid], joint, [grasp])


def build_toilet(params: ToiletParams, name: str = "toilet") -> str:
    """SDFormat 1.9 text of one toilet."""
    return build_model(params, name).to_sdf()


def in_seen_region(p: ToiletParams) -> bool:
    return p.bowl_shape == "round" and p.tank_height > 0.0 and in_ranges(p, SEEN)


def sample(split: str, index: int, rng: np.random.Generator) -> ToiletParams:
    """Seen: every parameter uniform in ``SEEN``. Unseen instance ``index`` takes the
    seen draw and changes it by feature ``UNSEEN_FEATURES[index % 5]``: a square bowl;
    tankless; a lid thinner or thicker than any seen lid; a large (wide, high) toilet;
    a compact (narrow, low) one."""
    values = draw_ranges(rng, SEEN)
    values["bowl_shape"] = "round"
    if split == "unseen":
        feature = UNSEEN_FEATURES[index % len(UNSEEN_FEATURES)]
        if feature == "square_bowl":
            values["bowl_shape"] = "square"
        elif feature == "tankless":
            values["tank_height"] = 0.0
        elif feature == "lid_thickness":
            values["lid_thickness"] = draw_outside(rng, SEEN["lid_thickness"],
                                                   RANGES["lid_thickness"], 0.003)
        elif feature == "large":
            values["bowl_width"] = draw(rng, 0.46, 0.50)
            values["seat_height"] = draw(rng, 0.45, 0.50)
        else:
            values["bowl_width"] = draw(rng, 0.30, 0.325)
            values["seat_height"] = draw(rng, 0.30, 0.34)
    values["hinge_gap"] = max(values["hinge_gap"], round(values["lid_thickness"] + 0.012, 4))
    return ToiletParams(**values)


FAMILY = Family("toilet", ToiletParams, build_model, sample, in_seen_region, joint_targets,
                functional_links=("lid",), joint_name="lid_joint",
                unseen_features=UNSEEN_FEATURES, ranges=RANGES, seen_ranges=SEEN)
