"""Contact positions of the end-effector on the functional part (the planner's DGT).

The contact planner (paper Sec. III-D, Eq. CP_loss) learns from where the hand touched
the functional part in the episodes that succeeded, DGT^i(s_eff). This module reads those
positions from a plant context and its contact results; it is Drake-facing and imports
no torch, so an environment may call it at every control step.

:class:`FunctionalContacts` is built once per task (``dart_drake.tasks`` object of one
instance's plant) and precomputes which bodies count:

* the end-effector: the palm and the five finger groups (``bodies="hand"``, the default)
  or the palm alone (``bodies="palm"``);
* the functional part: ``task.obj.functional_bodies`` (lid, screen, handle, pump...).

Point-pair contacts give ``PointPairContactInfo.contact_point()`` (world frame, the
midpoint of the two witness points); hydroelastic contacts give the centroid of their
contact surface. Positions are returned in the robot base frame ``B`` when the
constructor gets ``X_WBase`` (the frame of the env's ``mpo`` and point cloud), in world
otherwise.

:func:`dgt_point` reduces an episode's recorded positions to the single target point of
the CP loss (their mean).

:meth:`FunctionalContacts.points_on_part` gives the same contacts moved with the part
back to its pose at the episode's first frame: points on the part as the planner's
first-frame cloud shows it. A lid's contacts sweep an arc as it opens, so the mean of
the positions as they were lies off that cloud (4–8 cm on Box, Laptop and Toilet;
results/bootstrap.md), where a top-K mean of cloud points cannot reach.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults

BODY_SETS = ("hand", "palm")


class FunctionalContacts:
    """Where the end-effector touches the functional part (see the module docstring).

    ``FunctionalContacts(task, X_WBase=None, bodies="hand")``; call
    :meth:`points` with the plant context (and optionally the contact results already
    evaluated) to get an (M, 3) array, M = the number of end-effector/functional-part
    contacts now (0 when none).
    """

    def __init__(self, task, X_WBase: RigidTransform | None = None,
                 bodies: str = "hand") -> None:
        if bodies not in BODY_SETS:
            raise ValueError(f"bodies must be one of {list(BODY_SETS)}, got {bodies!r}")
        self.task = task
        self.plant = task.plant
        self.bodies = bodies
        self._X_BaseW = None if X_WBase is None else RigidTransform(X_WBase).inverse()
        effector = [task.palm_body]
        if bodies == "hand":
            effector += [self.plant.get_body(i) for i in hand_finger_body_indices(task)]
        self._effector = {b.index() for b in effector}
        self._functional = {b.index() for b in task.obj.functional_bodies}
        if not self._functional:
            raise ValueError(f"the task's object {task.obj.category!r} has no functional body")
        self._body_of_geometry = {
            g: i for i in self._effector | self._functional
            for g in self.plant.GetCollisionGeometriesForBody(self.plant.get_body(i))}

    def _is_pair(self, a, b) -> bool:
        return ((a in self._effector and b in self._functional)
                or (b in self._effector and a in self._functional))

    def _points_and_parts_W(self, plant_context, contact_results: ContactResults | None
                            ) -> tuple[np.ndarray, list]:
        """(M, 3) contact positions in world and the functional body of each."""
        if contact_results is None:
            contact_results = self.plant.get_contact_results_output_port().Eval(plant_context)
        out: list[np.ndarray] = []
        parts: list = []
        for i in range(contact_results.num_point_pair_contacts()):
            info = contact_results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            if self._is_pair(a, b):
                out.append(np.asarray(info.contact_point(), float))
                parts.append(a if a in self._functional else b)
        for i in range(contact_results.num_hydroelastic_contacts()):
            surface = contact_results.hydroelastic_contact_info(i).contact_surface()
            a = self._body_of_geometry.get(surface.id_M())
            b = self._body_of_geometry.get(surface.id_N())
            if self._is_pair(a, b):
                out.append(np.asarray(surface.centroid(), float))
                parts.append(a if a in self._functional else b)
        return np.array(out, float).reshape(-1, 3), parts

    def points_W(self, plant_context, contact_results: ContactResults | None = None
                 ) -> np.ndarray:
        """(M, 3) contact positions in world."""
        return self._points_and_parts_W(plant_context, contact_results)[0]

    def part_poses(self, plant_context) -> dict:
        """Pose in world of every functional body (body index -> RigidTransform): what
        :meth:`points_on_part` takes, read at an episode's first frame."""
        return {i: self.plant.EvalBodyPoseInWorld(plant_context, self.plant.get_body(i))
                for i in self._functional}

    def points_on_part(self, plant_context, X_WF0: dict,
                       contact_results: ContactResults | None = None) -> np.ndarray:
        """(M, 3) contact positions moved with their functional body to its pose
        ``X_WF0`` (:meth:`part_poses` of the first frame): where on the part, as it was
        then, the hand touches it now. Robot base frame (world without ``X_WBase``)."""
        return self.points_and_points_on_part(plant_context, X_WF0, contact_results)[1]

    def points_and_points_on_part(self, plant_context, X_WF0: dict,
                                  contact_results: ContactResults | None = None
                                  ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`points` and :meth:`points_on_part` from one walk over the contacts
        (what an environment needs at each control step)."""
        p_W, parts = self._points_and_parts_W(plant_context, contact_results)
        moved = np.empty_like(p_W)
        for k, (p, i) in enumerate(zip(p_W, parts, strict=True)):
            X_WF = self.plant.EvalBodyPoseInWorld(plant_context, self.plant.get_body(i))
            moved[k] = X_WF0[i].multiply(X_WF.inverse().multiply(p))
        return self._to_base(p_W), self._to_base(moved)

    def _to_base(self, p_W: np.ndarray) -> np.ndarray:
        if self._X_BaseW is None or len(p_W) == 0:
            return p_W
        return (self._X_BaseW.rotation().matrix() @ p_W.T).T + self._X_BaseW.translation()

    def points(self, plant_context, contact_results: ContactResults | None = None
               ) -> np.ndarray:
        """(M, 3) contact positions in the robot base frame (world without ``X_WBase``)."""
        return self._to_base(self.points_W(plant_context, contact_results))


def hand_finger_body_indices(task) -> list:
    """Body indices of the task's five finger groups (every group's links)."""
    # ArticulatedTask keeps its finger map private (``_finger_of``: body index -> group);
    # it is the task's own definition of the finger bodies, so the DGT matches the
    # finger groups its contact summary counts.
    finger_of = getattr(task, "_finger_of", None)
    if finger_of is None:
        raise TypeError(f"{type(task).__name__} has no finger bodies (_finger_of); "
                        "use bodies='palm'")
    return list(finger_of)


def dgt_point(points: np.ndarray | Iterable[np.ndarray]) -> np.ndarray | None:
    """Mean (3,) of an episode's contact positions ((M, 3) or a list of per-step
    (M_t, 3) arrays); None when there is none."""
    if isinstance(points, np.ndarray):
        arr = points
    else:
        parts = [np.asarray(p, float).reshape(-1, 3) for p in points]
        arr = np.concatenate(parts) if parts else np.zeros((0, 3))
    arr = np.asarray(arr, float).reshape(-1, 3)
    if len(arr) == 0:
        return None
    if not np.all(np.isfinite(arr)):
        raise ValueError("contact positions must be finite")
    return arr.mean(axis=0)


__all__ = ["BODY_SETS", "FunctionalContacts", "dgt_point", "hand_finger_body_indices"]
