"""Task definitions, one class per object family (Task Description / Randomizations /
Success / Propositions in each class docstring); a family's spec names its class
(``FamilySpec.task_cls``, ``dart_drake/families/<family>.py``)."""

from __future__ import annotations

from dart_drake.tasks.base import ArticulatedTask, ContactSummary, TurnTask


def make_task(plant, obj, palm_body, finger_bodies, arm_bodies, palm_point=None,
              hand_bodies=None) -> ArticulatedTask:
    """The task of ``obj.category``: its family spec's ``task_cls`` with the spec's
    propositions."""
    from dart_drake.families import get_family

    spec = get_family(obj.category)
    return spec.task_cls(plant, obj, palm_body, finger_bodies, arm_bodies, palm_point,
                         hand_bodies, propositions=spec.propositions)


__all__ = ["ArticulatedTask", "ContactSummary", "TurnTask", "make_task"]
