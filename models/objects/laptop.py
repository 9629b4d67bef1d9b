"""Laptop family: a welded base (keyboard half) and a screen on a hinge at the back.

Object frame: origin on the floor under the centre of the base, z up, front (the
screen's free edge, towards the robot) at −x, hinge axis along +y at the back edge.
Joint ``screen_joint``: q = 0 closed (screen lying on the keyboard), positive opens;
q_start = 0, q_goal = ``open_angle`` (the upper limit, 1.85–2.05 rad seen).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.models.objects.common import (
    DARK,
    FUNCTIONAL_COLOR,
    GREY,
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
    "base_depth": (0.18, 0.38),
    "base_width": (0.26, 0.48),
    "base_thickness": (0.008, 0.035),
    "screen_width_ratio": (0.85, 1.0),
    "screen_thickness": (0.003, 0.022),
    "front_lip": (0.0, 0.02),
    "open_angle": (1.6, 2.3),
    "screen_mass": (0.15, 1.2),
}
CHOICES = {"base_shape": ("slab", "rounded"), "hinge_style": ("flush", "barrel")}
#: The seen region: slab bases with a flush hinge and every parameter in these ranges.
SEEN = {
    "base_depth": (0.22, 0.30),
    "base_width": (0.30, 0.40),
    "base_thickness": (0.014, 0.025),
    "screen_width_ratio": (0.9, 0.98),
    "screen_thickness": (0.005, 0.010),
    "front_lip": (0.004, 0.012),
    "open_angle": (1.85, 2.05),
    "screen_mass": (0.3, 0.7),
}
UNSEEN_FEATURES = ("barrel_hinge", "rounded_base", "thick_screen", "large", "small")
HINGE_INSET = 0.008


@dataclass(frozen=True)
class LaptopParams:
    """Laptop shape (metres, rad, kg). ``base_depth`` along x, ``base_width`` along y;
    ``front_lip``: how far the closed screen overhangs the base front (a finger hold)."""

    base_shape: str = "slab"
    hinge_style: str = "flush"
    base_depth: float = 0.26
    base_width: float = 0.35
    base_thickness: float = 0.018
    screen_width_ratio: float = 0.95
    screen_thickness: float = 0.007
    front_lip: float = 0.008
    open_angle: float = 1.95
    screen_mass: float = 0.5

    def __post_init__(self) -> None:
        validate_ranges(self, RANGES, CHOICES)


def joint_targets(p: LaptopParams) -> tuple[float, float]:
    """q_start = 0 (closed), q_goal = ``open_angle`` (fully open, the upper limit)."""
    return 0.0, p.open_angle


def build_model(p: LaptopParams, name: str = "laptop") -> ModelSpec:
    d, w, bt = p.base_depth, p.base_width, p.base_thickness
    base = Link("base", (0.0, 0.0, 0.0), mass=1.5)
    if p.base_shape == "slab":
        base.parts.append(Part("box", (d, w, bt), (0.0, 0.0, bt / 2.0), color=GREY))
    else:
        base.parts.append(Part("box", (d - bt, w, bt), (0.0, 0.0, bt / 2.0), color=GREY))
        for x in (-(d - bt) / 2.0, (d - bt) / 2.0):
            base.parts.append(Part("cylinder", (bt / 2.0, w), (x, 0.0, bt / 2.0),
                                   (np.pi / 2.0, 0.0, 0.0), GREY))
    base.parts.append(Part("box", (0.42 * d, 0.86 * w, 0.001), (0.08 * d, 0.0, bt + 0.0005),
                           color=DARK, collide=False))
    base.parts.append(Part("box", (0.16 * d, 0.32 * w, 0.001), (-0.3 * d, 0.0, bt + 0.0005),
                           color=(0.4, 0.41, 0.44, 1.0), collide=False))
    if p.hinge_style == "flush":
        x_h, z_h, z_panel = d / 2.0 - HINGE_INSET, bt + 0.001, 0.0
    else:  # a raised barrel hinge along the back edge
        r_b = 0.5 * bt + 0.004
        x_h, z_h, z_panel = d / 2.0 - r_b, bt + r_b, -r_b + 0.001
        base.parts.append(Part("cylinder", (r_b, 0.55 * w), (x_h, 0.0, z_h),
                               (np.pi / 2.0, 0.0, 0.0), DARK))
    ls = x_h + d / 2.0 + p.front_lip
    ws, st = p.screen_width_ratio * w, p.screen_thickness
    screen = Link("screen", (x_h, 0.0, z_h), mass=p.screen_mass, balanced=True, mu=1.0)
    screen.parts.append(Part("box", (ls, ws, st), (-ls / 2.0, 0.0, z_panel + st / 2.0),
                             color=FUNCTIONAL_COLOR))
    screen.parts.append(Part("box", (ls - 0.03, ws - 0.03, 0.0006),
                             (-ls / 2.0 - 0.005, 0.0, z_panel - 0.0004),
                             color=(0.1, 0.12, 0.2, 1.0), collide=False, mass_weight=0.0))
    if p.hinge_style == "barrel":
        r_b = -z_panel + 0.001
        for y in (-0.36 * w, 0.36 * w):
            screen.parts.append(Part("cylinder", (r_b, 0.12 * w), (0.0, y, 0.0),
                                     (np.pi / 2.0, 0.0, 0.0), FUNCTIONAL_COLOR))
    axis = (0.0, 1.0, 0.0)
    q_start, q_goal = joint_targets(p)
    joint = RevoluteJointSpec("screen_joint", "base", "screen", axis, q_start, q_goal,
                              joint_damping(screen, axis))
    grasp = FrameSpec("grasp_point", "screen", (-ls + 0.02, 0.0, z_panel + st))
    return ModelSpec(name, [base, screen], joint, [grasp])


def build_laptop(params: LaptopParams, name: str = "laptop") -> str:
    """SDFormat 1.9 text of one laptop."""
    return build_model(params, name).to_sdf()


def in_seen_region(p: LaptopParams) -> bool:
    return p.base_shape == "slab" and p.hinge_style == "flush" and in_ranges(p, SEEN)


def sample(split: str, index: int, rng: np.random.Generator) -> LaptopParams:
    """Seen: uniform in ``SEEN``, slab base, flush hinge. Unseen instance ``index``
    changes the seen draw by ``UNSEEN_FEATURES[index % 5]``: a raised barrel hinge;
    a rounded base; a thick (tablet-like) screen; a large or a small laptop."""
    values = draw_ranges(rng, SEEN)
    values.update(base_shape="slab", hinge_style="flush")
    if split == "unseen":
        feature = UNSEEN_FEATURES[index % len(UNSEEN_FEATURES)]
        if feature == "barrel_hinge":
            values["hinge_style"] = "barrel"
        elif feature == "rounded_base":
            values["base_shape"] = "rounded"
        elif feature == "thick_screen":
            values["screen_thickness"] = draw(rng, 0.013, 0.022)
        elif feature == "large":
            values["base_depth"] = draw(rng, 0.32, 0.38)
            values["base_width"] = draw(rng, 0.42, 0.48)
        else:
            values["base_depth"] = draw(rng, 0.18, 0.205)
            values["base_width"] = draw(rng, 0.26, 0.285)
    return LaptopParams(**values)


FAMILY = Family("laptop", LaptopParams, build_model, sample, in_seen_region, joint_targets,
                functional_links=("screen",), joint_name="screen_joint",
                unseen_features=UNSEEN_FEATURES, ranges=RANGES, seen_ranges=SEEN)
