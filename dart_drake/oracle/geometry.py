"""Geometry helpers of the scripted oracle: rotations, the palm frame, and the
privileged part geometry read from an instance's model description."""

from __future__ import annotations

import numpy as np
from pydrake.math import RotationMatrix

from dart_drake.models.objects.registry import ObjectHandle, instance_model


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix of ``angle`` about the unit vector ``axis`` (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """The axis-angle vector of a rotation matrix (world frame)."""
    aa = RotationMatrix(R).ToAngleAxis()
    return aa.axis() * aa.angle()


def palm_rotation(normal: np.ndarray, fingers: np.ndarray) -> np.ndarray:
    """Palm body orientation from the palm's inner normal (−y_palm) and the finger
    direction (+z_palm); the normal is orthogonalised against the fingers."""
    z = np.asarray(fingers, float) / np.linalg.norm(fingers)
    y = -np.asarray(normal, float)
    y = y - (y @ z) * z
    y /= np.linalg.norm(y)
    return np.column_stack([np.cross(y, z), y, z])


def part_boxes(obj: ObjectHandle) -> np.ndarray:
    """Axis-aligned boxes (n, 2, 3: lo, hi) of the functional link's collision parts in
    its body frame, from the instance's model description (privileged geometry)."""
    link = instance_model(obj.instance_id).link(obj.functional_bodies[0].name())
    boxes = [(np.asarray(p.xyz) - p.half_extents_world(), np.asarray(p.xyz)
              + p.half_extents_world()) for p in link.parts if p.collide]
    return np.array(boxes)


def front_gap(obj: ObjectHandle, anchor_F: np.ndarray, depth: float = 0.004,
              cap: float = 0.03) -> float:
    """How far (+x, object frame) the rest of the object lies beyond ``anchor_F`` (a
    point on the functional part at its start angle) ``depth`` below it: the overhang a
    fingertip can slide under. Capped at ``cap``; ``cap`` where nothing is there."""
    spec = instance_model(obj.instance_id)
    functional = obj.functional_bodies[0].name()
    a = np.asarray(spec.link(functional).xyz) + anchor_F - np.array([0.0, 0.0, depth])
    fronts = []
    for link in spec.links:
        if link.name == functional:
            continue
        for p in link.parts:
            if not p.collide:
                continue
            c, h = np.asarray(link.xyz) + np.asarray(p.xyz), p.half_extents_world()
            lo, hi = c - h, c + h
            if lo[1] <= a[1] <= hi[1] and lo[2] <= a[2] <= hi[2] and hi[0] > a[0]:
                fronts.append(lo[0] - a[0])
    return float(np.clip(min(fronts, default=cap), 0.0, cap))


def upper_extent(boxes: np.ndarray, point: np.ndarray) -> np.ndarray:
    """How far the parts whose x-range contains ``point`` reach beyond it in +x, +y, +z
    (body frame); zeros where no part covers the point."""
    near = [b for b in boxes if b[0, 0] - 1e-6 <= point[0] <= b[1, 0] + 1e-6]
    if not near:
        return np.zeros(3)
    return np.max([b[1] for b in near], axis=0) - point
