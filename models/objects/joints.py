"""One-degree-of-freedom functional joints, revolute or prismatic, behind one API.

The functional joint of every family but the drawer is a ``RevoluteJoint`` (position
in rad); the drawer's is a ``PrismaticJoint`` (position in m). Code that reads or sets
a functional joint's position, rate or axis uses these helpers so it works for both;
for a revolute joint each helper is exactly the joint's own ``get_angle`` /
``set_angle`` / ... call (no change in value or behaviour).
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import Joint, PrismaticJoint, RevoluteJoint

FunctionalJoint = RevoluteJoint | PrismaticJoint


def is_prismatic(joint: Joint) -> bool:
    """True for a sliding (prismatic) joint, False for a revolute one; ValueError
    naming the joint for any other joint type."""
    if isinstance(joint, PrismaticJoint):
        return True
    if isinstance(joint, RevoluteJoint):
        return False
    raise ValueError(f"functional joint {joint.name()!r} must be revolute or prismatic, "
                     f"got {joint.type_name()!r}")


def joint_position(joint: FunctionalJoint, context) -> float:
    """The joint's position: the angle (rad) or the translation (m)."""
    if is_prismatic(joint):
        return float(joint.get_translation(context))
    return float(joint.get_angle(context))


def set_joint_position(joint: FunctionalJoint, context, q: float) -> None:
    if is_prismatic(joint):
        joint.set_translation(context, q)
    else:
        joint.set_angle(context, q)


def joint_rate(joint: FunctionalJoint, context) -> float:
    """The joint's rate: rad/s or m/s."""
    if is_prismatic(joint):
        return float(joint.get_translation_rate(context))
    return float(joint.get_angular_rate(context))


def set_joint_rate(joint: FunctionalJoint, context, v: float) -> None:
    if is_prismatic(joint):
        joint.set_translation_rate(context, v)
    else:
        joint.set_angular_rate(context, v)


def set_default_joint_position(joint: FunctionalJoint, q: float) -> None:
    if is_prismatic(joint):
        joint.set_default_translation(q)
    else:
        joint.set_default_angle(q)


def joint_axis(joint: FunctionalJoint) -> np.ndarray:
    """The joint's unit axis in its parent-side frame (rotation or translation axis)."""
    axis = joint.translation_axis() if is_prismatic(joint) else joint.revolute_axis()
    return np.asarray(axis, float)
