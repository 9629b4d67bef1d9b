"""Common logic of the articulated-object tasks: progress, success, contacts and the
atomic propositions the LTL labeling reads.

A task wraps one object (an ``ObjectHandle`` from ``add_object``) and the robot's
hand/arm bodies in a finalised plant. Everything is a pure function of a plant
context (and its contact results), so the same task object serves the reward,
the labeling system and the scripted oracle.

Contacts: point-pair contacts are read from ``bodyA_index()/bodyB_index()``; hydroelastic
contacts from their surfaces' geometry ids, mapped to bodies through the plant's
collision geometries. A finger group counts as touching when any of its bodies
touches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import Body

from dart_drake.ltl.task_propositions import ARM_CONTACT, HAND_RELEASED, FamilyPropositions
from dart_drake.models.objects.registry import ObjectHandle

FINGERS: tuple[str, ...] = ("ff", "mf", "rf", "lf", "th")


@dataclass(frozen=True)
class ContactSummary:
    """Who touches what at one instant.

    ``*_functional``: contact with a functional body (lid, screen, handle, pump);
    ``*_object``: contact with any body of the object (functional or not);
    ``arm_contact``: an arm body touches any body that is not an arm body.
    """

    fingers_on_functional: frozenset[str]
    palm_on_functional: bool
    fingers_on_object: frozenset[str]
    palm_on_object: bool
    arm_contact: bool
    arm_on_object: bool
    #: another hand body (wrist, forearm: ``hand_bodies``) touches the object.
    other_hand_on_object: bool = False
    #: how many arm links touch the object (DexArt's arm-contact penalty counts them).
    num_arm_links_on_object: int = 0
    #: finger groups / the palm touching a non-functional object body (the bucket's
    #: body), whether or not they also touch the functional part.
    fingers_on_rest: frozenset[str] = frozenset()
    palm_on_rest: bool = False

    @property
    def hand_on_object(self) -> bool:
        return self.palm_on_object or bool(self.fingers_on_object) or self.other_hand_on_object

    @property
    def num_fingers_on_functional(self) -> int:
        return len(self.fingers_on_functional)


class ArticulatedTask:
    """Base class; subclasses set ``family`` and, where needed, the success test.

    Constructor: ``Task(plant, obj, palm_body, finger_bodies, arm_bodies, palm_point=None,
    hand_bodies=None)`` with ``finger_bodies`` keyed ``"ff","mf","rf","lf","th"``;
    ``palm_point`` the point of the palm (palm body frame) used for the approach
    distance (default the palm body origin); ``hand_bodies`` optionally every body of
    the hand (palm and fingers may be included): the others (wrist, forearm) count as
    hand for ``hand_released`` but never as palm or finger. ``propositions``: the three
    stage names (default: the family spec's, ``dart_drake.families``).

    The functional joint may be revolute (angle, rad) or prismatic (translation, m):
    progress, success and the reward read ``joint_position``.
    """

    family: ClassVar[str] = ""
    #: palm-to-handle distance (m) below which the object counts as approached: 0.2 m
    #: for every family, the reward's stage distance. The Shadow Hand works a part with
    #: its palm centre 0.11–0.16 m from the handle frame (results/oracle_reward_stages.json),
    #: so the 0.1 m once used for five families was out of reach of every successful
    #: oracle episode of the toilet, trashcan and dispenser.
    approach_distance: ClassVar[float] = 0.2
    success_progress: ClassVar[float] = 0.95

    def __init__(self, plant: MultibodyPlant, obj: ObjectHandle, palm_body: Body,
                 finger_bodies: dict[str, list[Body]], arm_bodies: list[Body],
                 palm_point: np.ndarray | None = None,
                 hand_bodies: list[Body] | None = None,
                 propositions: FamilyPropositions | None = None) -> None:
        if obj.category != self.family:
            raise ValueError(f"obj.category must be {self.family!r} for "
                             f"{type(self).__name__}, got {obj.category!r}")
        missing = set(FINGERS) - set(finger_bodies)
        if missing:
            raise ValueError(f"finger_bodies must have keys {list(FINGERS)}, "
                             f"missing {sorted(missing)}")
        self.plant = plant
        self.obj = obj
        self.joint = obj.joint
        self.handle_frame = obj.grasp_frame
        self.palm_body = palm_body
        self.palm_point = (np.zeros(3) if palm_point is None
                           else np.asarray(palm_point, dtype=float).reshape(3))
        self._X_BPalm = RigidTransform(self.palm_point)
        self._handle_body = self.handle_frame.body()
        self._X_BHandle = self.handle_frame.GetFixedPoseInBodyFrame()
        if propositions is None:
            from dart_drake.families import get_family

            propositions = get_family(self.family).propositions
        names = FamilyPropositions(*propositions)
        self.approached_name, self.grasped_name, self.success_name = names
        self.propositions: frozenset[str] = frozenset((*names, ARM_CONTACT, HAND_RELEASED))
        self._functional = {b.index() for b in obj.functional_bodies}
        self._object = {b.index() for b in obj.bodies}
        self._palm = palm_body.index()
        self._finger_of = {b.index(): f for f in FINGERS for b in finger_bodies[f]}
        self._arm = {b.index() for b in arm_bodies}
        self._other_hand = ({b.index() for b in hand_bodies or []}
                            - {self._palm} - set(self._finger_of))
        known = (self._object | self._arm | {self._palm} | set(self._finger_of)
                 | self._other_hand)
        self._body_of_geometry = {g: i for i in known
                                  for g in plant.GetCollisionGeometriesForBody(plant.get_body(i))}

    # ---- joint state ---------------------------------------------------------------
    @property
    def q_start(self) -> float:
        return self.obj.q_start

    @property
    def q_goal(self) -> float:
        return self.obj.q_goal

    def joint_position(self, plant_context) -> float:
        """The functional joint's coordinate: an angle (rad) or a translation (m)."""
        return float(self.joint.GetOnePosition(plant_context))

    def joint_angle(self, plant_context) -> float:
        """Alias of :meth:`joint_position` (the name from the revolute-only days)."""
        return self.joint_position(plant_context)

    def progress(self, plant_context) -> float:
        """1 − |q − q_goal| / |q_start − q_goal|, clipped to [0, 1]."""
        q = self.joint_position(plant_context)
        span = abs(self.q_start - self.q_goal)
        return min(1.0, max(0.0, 1.0 - abs(q - self.q_goal) / span))  # plain floats: hot path

    def is_success(self, plant_context) -> bool:
        return self.progress(plant_context) > self.success_progress

    # ---- reward hooks (systems/rewards.py) -------------------------------------------
    def reward_progress(self, plant_context, raw: float) -> float:
        """What the reward's progress term pays for: ``raw`` (the unclipped normalised
        progress) clipped to [0, 1]; turn tasks pay the turned angle."""
        return float(np.clip(raw, 0.0, 1.0))

    def reward_extras(self, plant_context) -> dict[str, float]:
        """Extra ``RewardInputs`` fields of the family (the bucket's lift); none here."""
        return {}

    # ---- geometry ------------------------------------------------------------------
    def handle_position(self, plant_context) -> np.ndarray:
        """Position of the handle frame's origin in world."""
        # The body pose is cached by the plant; CalcPoseInWorld of the frame is not.
        return (self._handle_body.EvalPoseInWorld(plant_context)
                @ self._X_BHandle).translation()

    def palm_position(self, plant_context) -> np.ndarray:
        # Composing transforms is ~2x cheaper in pydrake than transforming a numpy point.
        return (self.palm_body.EvalPoseInWorld(plant_context) @ self._X_BPalm).translation()

    def palm_distance(self, plant_context) -> float:
        """Distance from the palm point to the handle frame's origin (m)."""
        d = self.palm_position(plant_context) - self.handle_position(plant_context)
        return math.sqrt(d @ d)  # hot path: np.linalg.norm costs more than the rest

    # ---- contacts ------------------------------------------------------------------
    def _contact_pairs(self, contact_results: ContactResults):
        for i in range(contact_results.num_point_pair_contacts()):
            info = contact_results.point_pair_contact_info(i)
            yield info.bodyA_index(), info.bodyB_index()
        for i in range(contact_results.num_hydroelastic_contacts()):
            surface = contact_results.hydroelastic_contact_info(i).contact_surface()
            yield (self._body_of_geometry.get(surface.id_M()),
                   self._body_of_geometry.get(surface.id_N()))

    def contact_results(self, plant_context) -> ContactResults:
        return self.plant.get_contact_results_output_port().Eval(plant_context)

    def contact_summary(self, plant_context, contact_results: ContactResults | None = None
                        ) -> ContactSummary:
        """Which finger groups, the palm and the arm touch the functional part / object.
        ``contact_results`` defaults to the plant's contact-results output."""
        if contact_results is None:
            contact_results = self.contact_results(plant_context)
        f_func, f_obj, f_rest, arm_links = set(), set(), set(), set()
        palm_func = palm_obj = palm_rest = arm_any = other_obj = False
        for a, b in self._contact_pairs(contact_results):
            for me, other in ((a, b), (b, a)):
                if me is None:
                    continue
                on_func, on_obj = other in self._functional, other in self._object
                if me in self._finger_of:
                    if on_func:
                        f_func.add(self._finger_of[me])
                    if on_obj:
                        f_obj.add(self._finger_of[me])
                        if not on_func:
                            f_rest.add(self._finger_of[me])
                elif me == self._palm:
                    palm_func |= on_func
                    palm_obj |= on_obj
                    palm_rest |= on_obj and not on_func
                elif me in self._arm and other not in self._arm:
                    arm_any = True
                    if on_obj:
                        arm_links.add(me)
                elif me in self._other_hand:
                    other_obj |= on_obj
        return ContactSummary(frozenset(f_func), palm_func, frozenset(f_obj), palm_obj,
                              arm_any, bool(arm_links), other_obj,
                              num_arm_links_on_object=len(arm_links),
                              fingers_on_rest=frozenset(f_rest), palm_on_rest=palm_rest)

    # ---- propositions --------------------------------------------------------------
    def is_approached(self, plant_context) -> bool:
        return self.palm_distance(plant_context) < self.approach_distance

    @staticmethod
    def is_grasped(summary: ContactSummary) -> bool:
        """At least two finger groups and the palm touch the functional part."""
        return summary.num_fingers_on_functional >= 2 and summary.palm_on_functional

    def true_propositions(self, plant_context, contact_results: ContactResults | None = None
                          ) -> frozenset[str]:
        """The subset of ``propositions`` that holds now."""
        summary = self.contact_summary(plant_context, contact_results)
        out = set()
        if self.is_approached(plant_context):
            out.add(self.approached_name)
        if self.is_grasped(summary):
            out.add(self.grasped_name)
        if self.is_success(plant_context):
            out.add(self.success_name)
        if summary.arm_contact:
            out.add(ARM_CONTACT)
        if not summary.hand_on_object:
            out.add(HAND_RELEASED)
        return frozenset(out)


class TurnTask(ArticulatedTask):
    """Tasks whose success is an angle turned (faucet, dispenser)."""

    success_angle: ClassVar[float] = 1.5

    def turned(self, plant_context) -> float:
        """Signed angle turned from q_start towards q_goal (rad)."""
        sign = 1.0 if self.q_goal >= self.q_start else -1.0
        return sign * (self.joint_position(plant_context) - self.q_start)

    def is_success(self, plant_context) -> bool:
        return self.turned(plant_context) > self.success_angle

    def reward_progress(self, plant_context, raw: float) -> float:
        return float(self.turned(plant_context))
