"""Proposition names: the shared ones and the ``FamilyPropositions`` record.

Each family has three stage propositions ``(approached, grasped, success)``, named in
its spec (``dart_drake/families/<family>.py``, ``FamilySpec.propositions``); today:

=========  ======================  ==============  ==============
family     approached              grasped         success
=========  ======================  ==============  ==============
toilet     toilet_approached       lid_grasped     lid_opened
laptop     laptop_approached       screen_grasped  screen_opened
faucet     faucet_approached       handle_grasped  handle_turned
bucket     bucket_approached       handle_grasped  bucket_lifted
trashcan   trashcan_approached     lid_grasped     lid_opened
box        box_approached          lid_grasped     lid_opened
dispenser  dispenser_approached    pump_grasped    pump_turned
=========  ======================  ==============  ==============

and two shared propositions: ``arm_contact`` (a body of the arm, i.e.
anything but the hand, touches any other body) and ``hand_released`` (no
hand–object contact). Task classes, the labeling system and the formula sets
read the stage names from the family registry (``dart_drake.families``).
"""

from __future__ import annotations

from typing import NamedTuple


class FamilyPropositions(NamedTuple):
    approached: str
    grasped: str
    success: str


ARM_CONTACT = "arm_contact"
HAND_RELEASED = "hand_released"
SHARED_PROPOSITIONS: tuple[str, ...] = (ARM_CONTACT, HAND_RELEASED)


def family_propositions(family: str) -> frozenset[str]:
    """Every proposition a task of ``family`` can label (stages + shared)."""
    from dart_drake.families import get_family

    return get_family(family).all_propositions


#: The families whose propositions form the sorted core of the shared vocabulary: the
#: first seven. A family registered later appends its new names (in registry order), so
#: adding a family never changes the token id of an existing name.
VOCABULARY_CORE_FAMILIES: tuple[str, ...] = (
    "toilet", "laptop", "faucet", "bucket", "trashcan", "box", "dispenser")


def vocabulary_propositions() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(core, appended): the sorted names of the core families plus the shared ones, and
    the names that the other registered families add, in registry order (for
    ``Vocabulary(core, appended=appended)``)."""
    from dart_drake.families import all_families

    specs = all_families()
    core = set(SHARED_PROPOSITIONS)
    for spec in specs:
        if spec.name in VOCABULARY_CORE_FAMILIES:
            core |= set(spec.propositions)
    later = [n for spec in specs if spec.name not in VOCABULARY_CORE_FAMILIES
             for n in spec.propositions if n not in core]
    return tuple(sorted(core)), tuple(dict.fromkeys(later))


def all_propositions() -> frozenset[str]:
    """Union of the propositions of all registered families (e.g. for a shared
    Vocabulary)."""
    from dart_drake.families import all_families

    out: set[str] = set(SHARED_PROPOSITIONS)
    for spec in all_families():
        out |= set(spec.propositions)
    return frozenset(out)
