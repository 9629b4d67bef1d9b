"""Dispenser family: a welded soap/lotion bottle whose pump head (stem, head and
nozzle) turns about the pump's vertical axis (a twist-lock pump).

Object frame: origin on the floor under the bottle's centre, z up, the nozzle
pointing to the front (−x, towards the robot) at rest. Joint ``pump_joint`` about +z:
q = 0 nozzle forward, positive turns it towards −y; q_start = 0, q_goal = π/2 (the
upper limit); the task counts the pump turned when q > 1.5 rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.models.objects.common import (
    FUNCTIONAL_COLOR,
    WHITE,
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
    "bottle_width": (0.04, 0.15),
    "depth_ratio": (0.4, 1.2),
    "bottle_height": (0.08, 0.32),
    "neck_radius": (0.008, 0.026),
    "neck_height": (0.008, 0.05),
    "stem_height": (0.015, 0.08),
    "head_size": (0.010, 0.036),
    "head_height": (0.01, 0.04),
    "nozzle_length": (0.015, 0.085),
    "nozzle_radius": (0.003, 0.01),
    "pump_mass": (0.01, 0.2),
}
CHOICES = {"bottle_shape": ("round", "square", "oval"), "head_shape": ("round", "square")}
#: The seen region: round or square bottles, round heads, parameters in these ranges.
SEEN = {
    "bottle_width": (0.06, 0.10),
    "depth_ratio": (0.8, 1.0),
    "bottle_height": (0.13, 0.22),
    "neck_radius": (0.012, 0.02),
    "neck_height": (0.012, 0.03),
    "stem_height": (0.025, 0.05),
    "head_size": (0.015, 0.025),
    "head_height": (0.015, 0.025),
    "nozzle_length": (0.03, 0.05),
    "nozzle_radius": (0.004, 0.007),
    "pump_mass": (0.02, 0.06),
}
UNSEEN_FEATURES = ("oval_bottle", "square_head", "long_nozzle", "tall")
Q_GOAL = float(np.pi / 2.0)
BOTTLE_COLORS = ((0.35, 0.62, 0.75, 1.0), (0.55, 0.75, 0.45, 1.0), (0.85, 0.75, 0.55, 1.0))


@dataclass(frozen=True)
class DispenserParams:
    """Dispenser shape (metres, kg). ``bottle_width`` along y; ``depth_ratio`` = depth
    (x) / width for square and oval bottles (round bottles ignore it); ``head_size``:
    head radius (half side for a square head)."""

    bottle_shape: str = "round"
    head_shape: str = "round"
    bottle_width: float = 0.08
    depth_ratio: float = 0.9
    bottle_height: float = 0.17
    neck_radius: float = 0.016
    neck_height: float = 0.02
    stem_height: float = 0.035
    head_size: float = 0.02
    head_height: float = 0.02
    nozzle_length: float = 0.04
    nozzle_radius: float = 0.005
    pump_mass: float = 0.04

    def __post_init__(self) -> None:
        validate_ranges(self, RANGES, CHOICES)


def joint_targets(p: DispenserParams) -> tuple[float, float]:
    """q_start = 0 (nozzle forward), q_goal = π/2 (the upper limit)."""
    return 0.0, Q_GOAL


def build_model(p: DispenserParams, name: str = "dispenser") -> ModelSpec:
    w, h = p.bottle_width, p.bottle_height
    d = p.depth_ratio * w
    color = BOTTLE_COLORS[int(round(p.bottle_height * 1e4)) % len(BOTTLE_COLORS)]
    base = Link("base", (0.0, 0.0, 0.0), mass=0.5)
    if p.bottle_shape == "round":
        base.parts.append(Part("cylinder", (w / 2.0, h), (0.0, 0.0, h / 2.0), color=color))
    elif p.bottle_shape == "square":
        base.parts.append(Part("box", (d, w, h), (0.0, 0.0, h / 2.0), color=color))
    else:  # oval: a flat bottle, a box with round ends along y
        base.parts.append(Part("box", (d, w - d, h), (0.0, 0.0, h / 2.0), color=color))
        for y in (-(w - d) / 2.0, (w - d) / 2.0):
            base.parts.append(Part("cylinder", (d / 2.0, h), (0.0, y, h / 2.0), color=color))
    nr, nh = p.neck_radius, p.neck_height
    base.parts.append(Part("cylinder", (nr, nh), (0.0, 0.0, h + nh / 2.0), color=WHITE))
    base.parts.append(Part("cylinder", (nr + 0.005, 0.012), (0.0, 0.0, h + 0.006), color=WHITE))
    c = FUNCTIONAL_COLOR
    sh, hs, hh = p.stem_height, p.head_size, p.head_height
    pump = Link("pump", (0.0, 0.0, h + nh), mass=p.pump_mass, balanced=True, mu=1.0)
    pump.parts.append(Part("cylinder", (max(0.004, 0.45 * nr), sh), (0.0, 0.0, sh / 2.0),
                           color=WHITE))
    if p.head_shape == "round":
        pump.parts.append(Part("cylinder", (hs, hh), (0.0, 0.0, sh + hh / 2.0), color=c))
    else:
        pump.parts.append(Part("box", (2 * hs, 2 * hs, hh), (0.0, 0.0, sh + hh / 2.0), color=c))
    nl, nzr = p.nozzle_length, p.nozzle_radius
    z_n = sh + 0.6 * hh
    pump.parts.append(Part("cylinder", (nzr, nl + 0.5 * hs), (-(0.5 * hs + nl) / 2.0 - 0.5 * hs,
                                                              0.0, z_n),
                           (0.0, np.pi / 2.0, 0.0), c))
    pump.parts.append(Part("cylinder", (0.8 * nzr, 0.012), (-(hs + nl) + nzr, 0.0, z_n - 0.006),
                           color=c))
    axis = (0.0, 0.0, 1.0)
    q_start, q_goal = joint_targets(p)
    joint = RevoluteJointSpec("pump_joint", "base", "pump", axis, q_start, q_goal,
                              joint_damping(pump, axis))
    grasp = FrameSpec("grasp_point", "pump", (-(hs + nl / 2.0), 0.0, z_n))
    return ModelSpec(name, [base, pump], joint, [grasp])


def build_dispenser(params: DispenserParams, name: str = "dispenser") -> str:
    """SDFormat 1.9 text of one dispenser."""
    return build_model(params, name).to_sdf()


def in_seen_region(p: DispenserParams) -> bool:
    return (p.bottle_shape in ("round", "square") and p.head_shape == "round"
            and in_ranges(p, SEEN))


def sample(split: str, index: int, rng: np.random.Generator) -> DispenserParams:
    """Seen: uniform in ``SEEN``, round or square bottle, round head. Unseen instance
    ``index`` changes the seen draw by ``UNSEEN_FEATURES[index % 4]``: an oval (flat)
    bottle; a square head; a nozzle longer than any seen one; a taller bottle."""
    values = draw_ranges(rng, SEEN)
    values["bottle_shape"] = ("round", "square")[int(rng.integers(2))]
    values["head_shape"] = "round"
    if split == "unseen":
        feature = UNSEEN_FEATURES[index % len(UNSEEN_FEATURES)]
        if feature == "oval_bottle":
            values["bottle_shape"] = "oval"
            values["depth_ratio"] = draw(rng, 0.45, 0.7)
        elif feature == "square_head":
            values["head_shape"] = "square"
        elif feature == "long_nozzle":
            values["nozzle_length"] = draw(rng, 0.06, 0.085)
        else:
            values["bottle_height"] = draw(rng, 0.25, 0.32)
    return DispenserParams(**values)


FAMILY = Family("dispenser", DispenserParams, build_model, sample, in_seen_region,
                joint_targets, functional_links=("pump",), joint_name="pump_joint",
                unseen_features=UNSEEN_FEATURES, ranges=RANGES, seen_ranges=SEEN)
