"""Proposition names of every object family (the one place that defines them).

Each family has three stage propositions ``(approached, grasped, success)``:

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
drawer     drawer_approached       handle_grasped  drawer_opened
=========  ======================  ==============  ==============

and two shared propositions: ``arm_contact`` (a body of the arm, i.e.
anything but the hand, touches any other body) and ``hand_released`` (no
hand–object contact). Task classes, the labeling system and the formula sets
import these names from here.
"""

from __future__ import annotations

from typing import NamedTuple


class FamilyPropositions(NamedTuple):
    approached: str
    grasped: str
    success: str


FAMILY_PROPOSITIONS: dict[str, FamilyPropositions] = {
    "toilet": FamilyPropositions("toilet_approached", "lid_grasped", "lid_opened"),
    "laptop": FamilyPropositions("laptop_approached", "screen_grasped", "screen_opened"),
    "faucet": FamilyPropositions("faucet_approached", "handle_grasped", "handle_turned"),
    "bucket": FamilyPropositions("bucket_approached", "handle_grasped", "bucket_lifted"),
    "trashcan": FamilyPropositions("trashcan_approached", "lid_grasped", "lid_opened"),
    "box": FamilyPropositions("box_approached", "lid_grasped", "lid_opened"),
    "dispenser": FamilyPropositions("dispenser_approached", "pump_grasped", "pump_turned"),
    "drawer": FamilyPropositions("drawer_approached", "handle_grasped", "drawer_opened"),
}

FAMILIES: tuple[str, ...] = tuple(FAMILY_PROPOSITIONS)

ARM_CONTACT = "arm_contact"
HAND_RELEASED = "hand_released"
SHARED_PROPOSITIONS: tuple[str, ...] = (ARM_CONTACT, HAND_RELEASED)


def family_propositions(family: str) -> frozenset[str]:
    """Every proposition a task of ``family`` can label (stages + shared)."""
    if family not in FAMILY_PROPOSITIONS:
        raise ValueError(f"family: unknown family {family!r}; known: {list(FAMILIES)}")
    return frozenset(FAMILY_PROPOSITIONS[family]) | frozenset(SHARED_PROPOSITIONS)


#: The families whose propositions form the sorted core of the shared vocabulary: the
#: first seven. A family registered later appends its new names (in registration
#: order), so adding a family never changes the token id of an existing name.
VOCABULARY_CORE_FAMILIES: tuple[str, ...] = (
    "toilet", "laptop", "faucet", "bucket", "trashcan", "box", "dispenser")


def vocabulary_propositions() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(core, appended): the sorted names of the core families plus the shared ones, and
    the names that later families add, in registration order (for
    ``Vocabulary(core, appended=appended)``)."""
    core = set(SHARED_PROPOSITIONS)
    for family in VOCABULARY_CORE_FAMILIES:
        core |= set(FAMILY_PROPOSITIONS[family])
    later = [n for f in FAMILIES if f not in VOCABULARY_CORE_FAMILIES
             for n in FAMILY_PROPOSITIONS[f] if n not in core]
    return tuple(sorted(core)), tuple(dict.fromkeys(later))


def all_propositions() -> frozenset[str]:
    """Union of the propositions of all families (e.g. for a shared Vocabulary)."""
    out: set[str] = set(SHARED_PROPOSITIONS)
    for names in FAMILY_PROPOSITIONS.values():
        out |= set(names)
    return frozenset(out)
