"""A tiny primitive-based model description and its SDFormat 1.9 writer.

Object families describe their models as links made of primitive parts (boxes,
cylinders, capsules, spheres), one revolute joint and named frames; this module
computes masses and inertias from the parts and writes deterministic SDFormat
text (fixed 6-decimal formatting, so the same description always gives the same
bytes — the geometry hashes in ``splits.json`` are hashes of this text).

Functional links can be *mass-balanced* about their joint: the link's centre of
mass is placed on the joint axis (at the joint origin) and its rotational
inertia is the parts' inertia about that point. Gravity then exerts no torque on
the joint, so with joint damping a lid stays where it is left (Drake 1.51 reads
only ``<damping>`` from ``<axis><dynamics>``; joint ``<friction>`` is ignored, and a
``RevoluteSpring`` would pull the lid back to its rest angle). This is the
simulation counterpart of a spring-counterbalanced or friction hinge.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

RGBA = tuple[float, float, float, float]


@dataclass(frozen=True)
class Part:
    """One primitive. ``size``: box (x, y, z); cylinder/capsule (radius, length along
    local z); sphere (radius,). Pose (xyz, rpy) is in the owning link's frame."""

    kind: str
    size: tuple[float, ...]
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    color: RGBA = (0.8, 0.8, 0.8, 1.0)
    collide: bool = True
    visual: bool = True
    mass_weight: float = 1.0
    #: point-contact stiffness (N/m) of this collision geometry; None: the plant's default.
    stiffness: float | None = None

    def __post_init__(self) -> None:
        n = {"box": 3, "cylinder": 2, "capsule": 2, "sphere": 1}.get(self.kind)
        if n is None:
            raise ValueError(f"Part.kind must be box/cylinder/capsule/sphere, got {self.kind!r}")
        if len(self.size) != n or min(self.size) <= 0:
            raise ValueError(f"Part.size for {self.kind} needs {n} positive values, "
                             f"got {self.size!r}")

    def volume(self) -> float:
        s = self.size
        if self.kind == "box":
            return s[0] * s[1] * s[2]
        if self.kind == "cylinder":
            return np.pi * s[0] ** 2 * s[1]
        if self.kind == "capsule":
            return np.pi * s[0] ** 2 * s[1] + 4.0 / 3.0 * np.pi * s[0] ** 3
        return 4.0 / 3.0 * np.pi * s[0] ** 3

    def rotation(self) -> np.ndarray:
        return rpy_to_matrix(self.rpy)

    def unit_inertia_local(self) -> np.ndarray:
        """Inertia per unit mass about the part's centre, in its own frame."""
        s = self.size
        if self.kind == "box":
            x, y, z = s
            return np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) / 12.0
        if self.kind in ("cylinder", "capsule"):
            r, h = s
            if self.kind == "capsule":  # treat as a cylinder of the capsule's full length
                h = h + 2.0 * r
            ixx = (3.0 * r * r + h * h) / 12.0
            return np.diag([ixx, ixx, 0.5 * r * r])
        return np.eye(3) * 0.4 * s[0] ** 2

    def half_extents_world(self) -> np.ndarray:
        """Half extents of the part's axis-aligned bounding box (link frame)."""
        s = self.size
        if self.kind == "box":
            local = np.array(s) / 2.0
        elif self.kind == "cylinder":
            local = np.array([s[0], s[0], s[1] / 2.0])
        elif self.kind == "capsule":
            local = np.array([s[0], s[0], s[1] / 2.0 + s[0]])
        else:
            local = np.array([s[0]] * 3)
        return np.abs(self.rotation()) @ local


@dataclass
class Link:
    """A rigid body. ``xyz``: origin in the model frame (links are never rotated).
    ``balanced``: put the centre of mass on the link origin (the joint point)."""

    name: str
    xyz: tuple[float, float, float]
    mass: float
    parts: list[Part] = field(default_factory=list)
    balanced: bool = False
    mu: float = 0.9

    def mass_properties(self) -> tuple[np.ndarray, np.ndarray]:
        """(centre of mass, inertia about it) in the link frame."""
        weights = np.array([p.volume() * p.mass_weight for p in self.parts])
        if weights.sum() <= 0:
            raise ValueError(f"link {self.name!r} has no massive parts")
        masses = self.mass * weights / weights.sum()
        centres = np.array([p.xyz for p in self.parts], dtype=float)
        com = np.zeros(3) if self.balanced else masses @ centres / self.mass
        inertia = np.zeros((3, 3))
        for m, c, p in zip(masses, centres, self.parts, strict=True):
            rot = p.rotation()
            inertia += m * rot @ p.unit_inertia_local() @ rot.T
            d = c - com
            inertia += m * (d @ d * np.eye(3) - np.outer(d, d))
        return com, inertia

    def axis_inertia(self, axis: tuple[float, float, float]) -> float:
        """Moment of inertia about the axis through the link origin."""
        com, inertia = self.mass_properties()
        a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        i_origin = inertia + self.mass * (com @ com * np.eye(3) - np.outer(com, com))
        return float(a @ i_origin @ a)


def joint_damping(link: Link, axis: tuple[float, float, float], tau: float = 0.1,
                  minimum: float = 0.02) -> float:
    """Damping b = I_axis / tau (a released part stops within ~tau seconds), rounded."""
    return round(max(link.axis_inertia(axis) / tau, minimum), 4)


@dataclass(frozen=True)
class RevoluteJointSpec:
    """A revolute joint at the child link's origin; ``axis`` in the model frame."""

    name: str
    parent: str
    child: str
    axis: tuple[float, float, float]
    lower: float
    upper: float
    damping: float
    kind = "revolute"

    def child_rotation(self, q: float) -> np.ndarray:
        """Rotation of the child link about the joint at position ``q``."""
        return axis_angle_matrix(self.axis, q)

    def child_offset(self, q: float) -> np.ndarray:
        """Translation of the child link at position ``q`` (none for a revolute joint)."""
        return np.zeros(3)


@dataclass(frozen=True)
class PrismaticJointSpec:
    """A prismatic joint at the child link's origin: the child translates by q along
    the unit vector ``axis`` (model frame); limits in metres, damping in N·s/m."""

    name: str
    parent: str
    child: str
    axis: tuple[float, float, float]
    lower: float
    upper: float
    damping: float
    kind = "prismatic"

    def child_rotation(self, q: float) -> np.ndarray:
        return np.eye(3)

    def child_offset(self, q: float) -> np.ndarray:
        a = np.asarray(self.axis, dtype=float)
        return q * a / np.linalg.norm(a)


JointSpec = RevoluteJointSpec | PrismaticJointSpec


def prismatic_damping(link: Link, tau: float = 0.1, minimum: float = 0.5) -> float:
    """Damping b = m / tau (N·s/m: a released sliding part stops within ~tau s), rounded."""
    return round(max(link.mass / tau, minimum), 4)


@dataclass(frozen=True)
class FrameSpec:
    name: str
    attached_to: str
    xyz: tuple[float, float, float]


@dataclass
class ModelSpec:
    name: str
    links: list[Link]
    joint: JointSpec
    frames: list[FrameSpec] = field(default_factory=list)

    def link(self, name: str) -> Link:
        for link in self.links:
            if link.name == name:
                return link
        raise KeyError(name)

    def bounding_box(self, angles=(0.0,)) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds (lo, hi) of all parts in the model frame, with the joint's
        child link at each of ``angles`` (joint positions: radians about the axis of a
        revolute joint, metres along the axis of a prismatic one)."""
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for link in self.links:
            moving = link.name == self.joint.child
            for q in (angles if moving else (0.0,)):
                rot = self.joint.child_rotation(q) if moving else np.eye(3)
                shift = self.joint.child_offset(q) if moving else np.zeros(3)
                for p in link.parts:
                    c = np.array(link.xyz) + shift + rot @ np.array(p.xyz)
                    h = np.abs(rot) @ p.half_extents_world()
                    lo, hi = np.minimum(lo, c - h), np.maximum(hi, c + h)
        return lo, hi

    def to_sdf(self) -> str:
        return model_to_sdf(self)


def axis_angle_matrix(axis, angle: float) -> np.ndarray:
    """Rotation by ``angle`` about the unit vector ``axis`` (Rodrigues)."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * k @ k


def rpy_to_matrix(rpy: tuple[float, float, float]) -> np.ndarray:
    """SDFormat/Drake roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _f(v: float) -> str:
    s = f"{float(v):.6f}"
    return "0.000000" if s == "-0.000000" else s


def _e(v: float) -> str:
    s = f"{float(v):.9e}"
    return "0.000000000e+00" if float(s) == 0.0 else s


def _vec(values) -> str:
    return " ".join(_f(v) for v in values)


def _geometry(p: Part) -> str:
    s = p.size
    if p.kind == "box":
        return f"<box><size>{_vec(s)}</size></box>"
    if p.kind == "sphere":
        return f"<sphere><radius>{_f(s[0])}</radius></sphere>"
    return f"<{p.kind}><radius>{_f(s[0])}</radius><length>{_f(s[1])}</length></{p.kind}>"


#: inertia entries below this fraction of the largest diagonal entry are written as 0:
#: they are rounding noise (~1e-19 kg m²) whose last bits depend on the CPU's BLAS
#: kernels, and they would make the SDF text (and its committed hash) machine-dependent
INERTIA_NOISE = 1e-12


def clean_inertia(inertia: np.ndarray) -> np.ndarray:
    """``inertia`` with its rounding-noise entries (:data:`INERTIA_NOISE`) set to 0."""
    out = np.array(inertia, dtype=float)
    out[np.abs(out) < INERTIA_NOISE * np.abs(np.diag(out)).max()] = 0.0
    return out


def _link_sdf(link: Link) -> list[str]:
    com, inertia = link.mass_properties()
    inertia = clean_inertia(inertia)
    out = [f'  <link name="{link.name}">',
           f"    <pose>{_vec(link.xyz)} 0 0 0</pose>",
           "    <inertial>",
           f"      <pose>{_vec(com)} 0 0 0</pose>",
           f"      <mass>{_f(link.mass)}</mass>",
           "      <inertia>"
           f"<ixx>{_e(inertia[0, 0])}</ixx><ixy>{_e(inertia[0, 1])}</ixy>"
           f"<ixz>{_e(inertia[0, 2])}</ixz><iyy>{_e(inertia[1, 1])}</iyy>"
           f"<iyz>{_e(inertia[1, 2])}</iyz><izz>{_e(inertia[2, 2])}</izz>"
           "</inertia>",
           "    </inertial>"]
    for i, p in enumerate(link.parts):
        pose = f"<pose>{_vec(p.xyz)} {_vec(p.rpy)}</pose>"
        geom = _geometry(p)
        if p.visual:
            out.append(f'    <visual name="v{i}">{pose}<geometry>{geom}</geometry>'
                       f"<material><diffuse>{_vec(p.color)}</diffuse>"
                       f"<ambient>{_vec(p.color)}</ambient></material></visual>")
        if p.collide:
            out.append(f'    <collision name="c{i}">{pose}<geometry>{geom}</geometry>'
                       "<drake:proximity_properties>"
                       f"<drake:mu_dynamic>{_f(link.mu)}</drake:mu_dynamic>"
                       f"<drake:mu_static>{_f(link.mu)}</drake:mu_static>"
                       + ("" if p.stiffness is None else
                          f"<drake:point_contact_stiffness>{_f(p.stiffness)}"
                          "</drake:point_contact_stiffness>")
                       + "</drake:proximity_properties></collision>")
    out.append("  </link>")
    return out


def model_to_sdf(model: ModelSpec) -> str:
    """Deterministic SDFormat 1.9 text of ``model``."""
    j = model.joint
    lines = ['<?xml version="1.0"?>',
             '<sdf version="1.9" xmlns:drake="http://drake.mit.edu">',
             f'<model name="{model.name}">']
    for link in model.links:
        lines += _link_sdf(link)
    lines += [f'  <joint name="{j.name}" type="{j.kind}">',
              f"    <parent>{j.parent}</parent><child>{j.child}</child>",
              "    <pose>0 0 0 0 0 0</pose>",
              f"    <axis><xyz>{_vec(j.axis)}</xyz>",
              f"      <limit><lower>{_f(j.lower)}</lower><upper>{_f(j.upper)}</upper>"
              "<effort>0</effort></limit>",
              f"      <dynamics><damping>{_f(j.damping)}</damping></dynamics></axis>",
              "  </joint>"]
    for fr in model.frames:
        lines.append(f'  <frame name="{fr.name}" attached_to="{fr.attached_to}">'
                     f'<pose relative_to="{fr.attached_to}">{_vec(fr.xyz)} 0 0 0</pose></frame>')
    lines += ["</model>", "</sdf>", ""]
    return "\n".join(lines)
