"""Drawer family: a welded cabinet (chest of drawers) whose top drawer slides out
towards the robot on a prismatic joint.

Object frame: origin on the floor under the cabinet's centre, z up, the front (the
drawer fronts and their handles, towards the robot) at −x. The cabinet has
``num_drawers`` drawer openings stacked one above the other; the **top** drawer is
the functional part (link ``drawer``, joint ``drawer_joint`` along −x: q = 0 closed,
positive pulls it out; q_start = 0, q_goal = ``travel``, the upper limit, in metres).
The other drawers are closed fronts with the same handle, part of the cabinet's body
(a model has one functional joint). The handle is a ``bar`` on two posts, a ``knob``
(a head on a neck) or a ``tab`` (a lip with a downturned edge at the front's top).

A horizontal sliding joint feels no gravity along its axis, so the drawer stays where
it is left without mass balancing; joint damping ``b = m / 0.1 s`` (N·s/m) stops a
released drawer within ~0.1 s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dart_drake.models.objects.common import (
    BROWN,
    FUNCTIONAL_COLOR,
    GREY,
    WHITE,
    Family,
    check_choice,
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
    PrismaticJointSpec,
    prismatic_damping,
)

RANGES = {
    "width": (0.30, 0.80),
    "depth": (0.30, 0.55),
    "height": (0.18, 0.75),
    "plinth": (0.0, 0.12),
    "wall_thickness": (0.012, 0.03),
    "front_thickness": (0.012, 0.03),
    "travel": (0.10, 0.32),
    "handle_length": (0.05, 0.30),
    "handle_radius": (0.005, 0.014),
    "knob_radius": (0.010, 0.035),
    "standoff": (0.02, 0.06),
    "drawer_mass": (0.2, 3.0),
}
CHOICES = {"handle_type": ("bar", "knob", "tab")}
NUM_DRAWERS = (1, 2, 3, 4)
#: The seen region: one to three drawers with a bar or knob handle, parameters in these
#: ranges (cabinet tops at most 0.50 m above the floor: below the hand's home pose).
SEEN = {
    "width": (0.40, 0.65),
    "depth": (0.35, 0.50),
    "height": (0.28, 0.42),
    "plinth": (0.02, 0.08),
    "wall_thickness": (0.015, 0.022),
    "front_thickness": (0.015, 0.022),
    "travel": (0.12, 0.22),
    "handle_length": (0.08, 0.16),
    "handle_radius": (0.007, 0.010),
    "knob_radius": (0.015, 0.025),
    "standoff": (0.035, 0.05),
    "drawer_mass": (0.5, 1.5),
}
SEEN_HANDLES = ("bar", "knob")
SEEN_DRAWERS = (1, 2, 3)
UNSEEN_FEATURES = ("tab_handle", "long_travel", "four_drawers", "tall")
GAP = 0.003  # clearance between a drawer front and its opening
SHEET = 0.008  # drawer box sides, bottom and back
CLEARANCE = 0.01  # behind the closed drawer's back
KEEP_IN = 0.03  # drawer box left inside the cabinet at full travel
MIN_FRONT = 0.05  # lowest drawer front


@dataclass(frozen=True)
class DrawerParams:
    """Cabinet shape (metres, kg). ``width`` along y, ``depth`` along x (front to
    back), ``height`` of the carcass above a recessed ``plinth``. ``handle_length``: bar
    or tab length; ``handle_radius``: the bar's radius; ``knob_radius``: the knob head's
    radius (each ignored by the other handle types); ``standoff``: how far the handle
    stands in front of the drawer front. ``travel``: how far the drawer pulls out."""

    handle_type: str = "bar"
    num_drawers: int = 2
    width: float = 0.5
    depth: float = 0.42
    height: float = 0.35
    plinth: float = 0.05
    wall_thickness: float = 0.018
    front_thickness: float = 0.018
    travel: float = 0.18
    handle_length: float = 0.12
    handle_radius: float = 0.008
    knob_radius: float = 0.02
    standoff: float = 0.04
    drawer_mass: float = 1.0

    def __post_init__(self) -> None:
        validate_ranges(self, RANGES, CHOICES)
        check_choice("num_drawers", self.num_drawers, NUM_DRAWERS)
        if self.opening_height() - 2 * GAP < MIN_FRONT:
            raise ValueError(f"height {self.height} with num_drawers {self.num_drawers} gives "
                             f"drawer fronts {self.opening_height() - 2 * GAP:.4f} m high; "
                             f"need >= {MIN_FRONT}")
        if self.travel > self.box_depth() - KEEP_IN:
            raise ValueError(f"travel must be <= the drawer box depth - {KEEP_IN} = "
                             f"{self.box_depth() - KEEP_IN:.4f} m for depth {self.depth}, "
                             f"got {self.travel}")
        if self.handle_length > self.width - 2 * self.wall_thickness - 0.04:
            raise ValueError(f"handle_length must be <= width - 2 wall_thickness - 0.04 = "
                             f"{self.width - 2 * self.wall_thickness - 0.04:.4f}, "
                             f"got {self.handle_length}")

    def opening_height(self) -> float:
        """Height of one drawer opening (the carcass interior split by dividers)."""
        t = self.wall_thickness
        return (self.height - 2 * t - (self.num_drawers - 1) * t) / self.num_drawers

    def box_depth(self) -> float:
        """Depth of a drawer's box behind its front."""
        return self.depth - self.wall_thickness - self.front_thickness - CLEARANCE


def joint_targets(p: DrawerParams) -> tuple[float, float]:
    """q_start = 0 (closed), q_goal = ``travel`` (the upper limit, metres)."""
    return 0.0, p.travel


def _handle(p: DrawerParams, front_h: float, color) -> tuple[list[Part], tuple]:
    """The handle's parts in a drawer-front frame (origin on the front's outer face at
    its centre, −x out of the front) and its grasp point."""
    so = p.standoff
    if p.handle_type == "bar":
        r, half = p.handle_radius, p.handle_length / 2.0
        x = -so - r
        parts = [Part("capsule", (r, p.handle_length), (x, 0.0, 0.0), (np.pi / 2.0, 0.0, 0.0),
                      color)]
        for y in (-(half - r), half - r):
            parts.append(Part("cylinder", (0.6 * r, so + r), (-(so + r) / 2.0, y, 0.0),
                              (0.0, np.pi / 2.0, 0.0), color))
        return parts, (x, 0.0, 0.0)
    if p.handle_type == "knob":
        head = 0.014
        parts = [Part("cylinder", (0.4 * p.knob_radius, so), (-so / 2.0, 0.0, 0.0),
                      (0.0, np.pi / 2.0, 0.0), color),
                 Part("cylinder", (p.knob_radius, head), (-so - head / 2.0, 0.0, 0.0),
                      (0.0, np.pi / 2.0, 0.0), color)]
        return parts, (-so - head / 2.0, 0.0, 0.0)
    # tab: a lip sticking out of the front near its top, with a downturned edge.
    z = front_h / 2.0 - 0.02
    out = so + 0.01
    parts = [Part("box", (out, p.handle_length, 0.006), (-out / 2.0, 0.0, z), color=color),
             Part("box", (0.006, p.handle_length, 0.02), (-out + 0.003, 0.0, z - 0.007),
                  color=color)]
    return parts, (-out + 0.003, 0.0, z - 0.017)


def build_model(p: DrawerParams, name: str = "drawer") -> ModelSpec:
    d, w, h, t, z0 = p.depth, p.width, p.height, p.wall_thickness, p.plinth
    base = Link("base", (0.0, 0.0, 0.0), mass=8.0)
    if z0 > 0.0:
        base.parts.append(Part("box", (d - 0.04, w - 0.04, z0), (0.02, 0.0, z0 / 2.0),
                               color=GREY))
    zc = z0 + h / 2.0
    base.parts += [
        Part("box", (d, w, t), (0.0, 0.0, z0 + t / 2.0), color=BROWN),  # bottom
        Part("box", (d, w, t), (0.0, 0.0, z0 + h - t / 2.0), color=BROWN),  # top
        Part("box", (d, t, h - 2 * t), (0.0, -(w - t) / 2.0, zc), color=BROWN),
        Part("box", (d, t, h - 2 * t), (0.0, (w - t) / 2.0, zc), color=BROWN),
        Part("box", (t, w - 2 * t, h - 2 * t), ((d - t) / 2.0, 0.0, zc), color=BROWN)]
    ho, wi = p.opening_height(), w - 2 * t
    fh, fw, ft = ho - 2 * GAP, wi - 2 * GAP, p.front_thickness
    x_face = -d / 2.0  # the cabinet's (and a closed drawer front's) outer face
    centres = [z0 + h - t - ho / 2.0 - k * (ho + t) for k in range(p.num_drawers)]
    for z in centres[1:]:
        base.parts.append(Part("box", (d - t, wi, t), (-t / 2.0, 0.0, z + ho / 2.0 + t / 2.0),
                               color=BROWN))  # divider above drawer k
        base.parts.append(Part("box", (ft, fw, fh), (x_face + ft / 2.0, 0.0, z), color=WHITE))
        parts, _ = _handle(p, fh, GREY)
        base.parts += [Part(q.kind, q.size, (q.xyz[0] + x_face, q.xyz[1], q.xyz[2] + z),
                            q.rpy, q.color) for q in parts]
    c = FUNCTIONAL_COLOR
    drawer = Link("drawer", (x_face, 0.0, centres[0]), mass=p.drawer_mass, mu=1.0)
    drawer.parts.append(Part("box", (ft, fw, fh), (ft / 2.0, 0.0, 0.0), color=c))
    bd, bw, bh = p.box_depth(), fw - 0.01, 0.75 * fh
    xb = ft + bd / 2.0
    zb = -fh / 2.0 + bh / 2.0
    drawer.parts += [
        Part("box", (bd, bw, SHEET), (xb, 0.0, -fh / 2.0 + SHEET / 2.0), color=c),
        Part("box", (bd, SHEET, bh), (xb, -(bw - SHEET) / 2.0, zb), color=c),
        Part("box", (bd, SHEET, bh), (xb, (bw - SHEET) / 2.0, zb), color=c),
        Part("box", (SHEET, bw - 2 * SHEET, bh), (ft + bd - SHEET / 2.0, 0.0, zb), color=c)]
    parts, grasp = _handle(p, fh, c)
    drawer.parts += parts
    q_start, q_goal = joint_targets(p)
    joint = PrismaticJointSpec("drawer_joint", "base", "drawer", (-1.0, 0.0, 0.0), q_start,
                               q_goal, prismatic_damping(drawer))
    return ModelSpec(name, [base, drawer], joint, [FrameSpec("grasp_point", "drawer", grasp)])


def build_drawer(params: DrawerParams, name: str = "drawer") -> str:
    """SDFormat 1.9 text of one cabinet."""
    return build_model(params, name).to_sdf()


def in_seen_region(p: DrawerParams) -> bool:
    return (p.handle_type in SEEN_HANDLES and p.num_drawers in SEEN_DRAWERS
            and in_ranges(p, SEEN))


def sample(split: str, index: int, rng: np.random.Generator) -> DrawerParams:
    """Seen: uniform in ``SEEN``, 1–3 drawers, a bar or knob handle. Unseen instance
    ``index`` changes the seen draw by ``UNSEEN_FEATURES[index % 4]``: a tab handle; a
    travel longer than any seen one (0.25–0.30 m, in a cabinet at least 0.42 m deep);
    four drawers; a taller cabinet (carcass 0.50–0.60 m)."""
    values = draw_ranges(rng, SEEN)
    values["handle_type"] = SEEN_HANDLES[int(rng.integers(2))]
    values["num_drawers"] = SEEN_DRAWERS[int(rng.integers(3))]
    if split == "unseen":
        feature = UNSEEN_FEATURES[index % len(UNSEEN_FEATURES)]
        if feature == "tab_handle":
            values["handle_type"] = "tab"
        elif feature == "long_travel":
            values["travel"] = draw(rng, 0.25, 0.30)
            values["depth"] = draw(rng, 0.42, 0.50)
        elif feature == "four_drawers":
            values["num_drawers"] = 4
            values["height"] = draw(rng, 0.36, 0.42)
        else:
            values["height"] = draw(rng, 0.50, 0.60)
    return DrawerParams(**values)


FAMILY = Family("drawer", DrawerParams, build_model, sample, in_seen_region, joint_targets,
                functional_links=("drawer",), joint_name="drawer_joint",
                unseen_features=UNSEEN_FEATURES, ranges=RANGES, seen_ranges=SEEN)
