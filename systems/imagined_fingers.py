"""Imagined finger points: points fixed on the finger links' visual meshes, posed by FK.

The paper's remedy for fingers occluded from the single camera (Sec. III-B, Fig. 3 (d)):
at construction a fixed number of points is sampled uniformly (by area) on the visual mesh
of every finger link (distal, middle and proximal of the five Shadow Hand fingers: 15
links); every control step they are moved with the links' world poses (the plant's
forward kinematics) into the robot base frame and labeled "hand" (point-cloud class 2).
The result is concatenated with the camera cloud of
:class:`dart_drake.systems.point_cloud.PointCloudSystem` by the observation builder.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
import trimesh
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Body
from pydrake.systems.framework import Context, LeafSystem

from dart_drake.systems.labels import CLASS_OF_LABEL, HAND

#: Finger links of the Shadow Hand that carry imagined points (distal, middle, proximal of
#: five fingers): ``from_shadow_hand(..., points_per_link)`` outputs
#: ``shadow_hand_point_count(points_per_link)`` rows.
SHADOW_HAND_FINGER_LINKS = 15


def shadow_hand_point_count(points_per_link: int) -> int:
    """Imagined points of the Shadow Hand's finger links at ``points_per_link`` each."""
    return SHADOW_HAND_FINGER_LINKS * int(points_per_link)


if TYPE_CHECKING:
    from dart_drake.models.shadow_hand import ShadowHand

#: point-cloud class id of the imagined points (hand)
HAND_CLASS = CLASS_OF_LABEL[HAND]


def sample_link_points(meshes: Mapping[str, trimesh.Trimesh], points_per_link: int,
                       seed: int) -> dict[str, np.ndarray]:
    """``points_per_link`` points uniformly on each mesh surface (mesh frame), seeded.

    Link ``k`` (in the mapping's order) uses ``np.random.default_rng([seed, k])``, so the
    sample of a link does not depend on the other links' meshes.
    """
    if int(points_per_link) != points_per_link or points_per_link < 1:
        raise ValueError(f"points_per_link must be a positive integer, got {points_per_link!r}")
    out = {}
    for k, (name, mesh) in enumerate(meshes.items()):
        if mesh.area <= 0.0:
            raise ValueError(f"mesh of link {name!r} has no surface area")
        points, _ = trimesh.sample.sample_surface(
            mesh, int(points_per_link), seed=np.random.default_rng([int(seed), k]))
        out[name] = np.asarray(points, dtype=np.float64)
    return out


class ImaginedFingersSystem(LeafSystem):
    """Finger-link surface points in the robot base frame, from the plant's body poses.

    Input ports:
      - ``body_poses`` (abstract list of RigidTransform, indexed by BodyIndex): connect the
        MultibodyPlant's ``body_poses`` output port
      - ``X_WBase`` (abstract RigidTransform): pose of the robot base in world
    Output port:
      - ``imagined_points_B`` (abstract ``np.ndarray`` (L·n, 4) float32): x, y, z in the
        robot base frame and the class id 2 (hand); rows grouped by link in the order of
        :attr:`link_names` (n rows per link)

    No state, no randomness after construction: the points are fixed in the link frames.
    """

    def __init__(self, plant: MultibodyPlant, link_meshes: Mapping[Body, trimesh.Trimesh],
                 points_per_link: int = 8, seed: int = 0) -> None:
        """``link_meshes``: visual mesh of each link, expressed in that body's frame."""
        super().__init__()
        if not link_meshes:
            raise ValueError("link_meshes is empty")
        bodies = list(link_meshes)
        self._link_names = [body.name() for body in bodies]
        self._body_indices = [int(body.index()) for body in bodies]
        samples = sample_link_points({body.name(): link_meshes[body] for body in bodies},
                                     points_per_link, seed)
        self._points_per_link = int(points_per_link)
        self._p_L = np.stack([samples[name] for name in self._link_names])  # (L, n, 3)
        self._body_poses_port = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate())
        self._X_WBase_port = self.DeclareAbstractInputPort(
            "X_WBase", AbstractValue.Make(RigidTransform()))
        rows = self._p_L.shape[0] * self._p_L.shape[1]
        self._points_port = self.DeclareAbstractOutputPort(
            "imagined_points_B", lambda: AbstractValue.Make(np.zeros((rows, 4), np.float32)),
            self._calc_points, prerequisites_of_calc={self.all_input_ports_ticket()})

    @classmethod
    def from_shadow_hand(cls, plant: MultibodyPlant, hand: ShadowHand, points_per_link: int = 8,
                         seed: int = 0,
                         meshes: Mapping[str, trimesh.Trimesh] | None = None
                         ) -> ImaginedFingersSystem:
        """The 15 finger links of a :class:`dart_drake.models.shadow_hand.ShadowHand`.

        Links ordered finger by finger (ff, mf, rf, lf, th), proximal -> distal, as
        ``hand.finger_bodies``; ``meshes`` defaults to ``finger_visual_meshes()``.
        """
        if meshes is None:
            from dart_drake.models.shadow_hand import finger_visual_meshes

            meshes = finger_visual_meshes()
        bodies = [body for links in hand.finger_bodies.values() for body in links]
        if len(bodies) != SHADOW_HAND_FINGER_LINKS:
            raise ValueError(f"the hand has {len(bodies)} finger links, expected "
                             f"{SHADOW_HAND_FINGER_LINKS}")
        missing = [body.name() for body in bodies if body.name() not in meshes]
        if missing:
            raise ValueError(f"no visual mesh for finger links {missing}")
        return cls(plant, {body: meshes[body.name()] for body in bodies},
                   points_per_link, seed)

    @property
    def link_names(self) -> list[str]:
        return list(self._link_names)

    @property
    def points_in_link_frames(self) -> np.ndarray:
        """(L, n, 3) sampled points, each in its link's body frame."""
        return self._p_L.copy()

    def _calc_points(self, context: Context, output: AbstractValue) -> None:
        poses = self._body_poses_port.Eval(context)
        X_BaseW = self._X_WBase_port.Eval(context).inverse()
        X_WL = np.array([poses[i].GetAsMatrix34() for i in self._body_indices])  # (L, 3, 4)
        p_W = np.einsum("lij,lnj->lni", X_WL[:, :, :3], self._p_L) + X_WL[:, None, :, 3]
        out = np.empty((p_W.shape[0] * p_W.shape[1], 4), dtype=np.float32)
        out[:, :3] = p_W.reshape(-1, 3) @ X_BaseW.rotation().matrix().T + X_BaseW.translation()
        out[:, 3] = HAND_CLASS
        output.set_value(out)

    def get_body_poses_input_port(self):
        return self._body_poses_port

    def get_X_WBase_input_port(self):
        return self._X_WBase_port

    def get_imagined_points_output_port(self):
        return self._points_port
