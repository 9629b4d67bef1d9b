"""Task formula sets and the family proposition table."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import pytest

from dart_drake.families import family_names, get_family
from dart_drake.ltl import (
    FALSE,
    INSTRUCTION_SETS,
    TRUE,
    family_propositions,
    instruction_formulas,
    instruction_set,
    is_co_safe,
    normalize,
    parse,
    propositions,
    to_dfa,
)
from dart_drake.ltl.tasks import TEMPLATES

FAMILIES = family_names()

DOC = Path(__file__).resolve().parents[2] / "docs" / "ltl.md"
EXPECTED = {
    "toilet": ("toilet_approached", "lid_grasped", "lid_opened"),
    "laptop": ("laptop_approached", "screen_grasped", "screen_opened"),
    "faucet": ("faucet_approached", "handle_grasped", "handle_turned"),
    "bucket": ("bucket_approached", "handle_grasped", "bucket_lifted"),
    "trashcan": ("trashcan_approached", "lid_grasped", "lid_opened"),
    "box": ("box_approached", "lid_grasped", "lid_opened"),
    "dispenser": ("dispenser_approached", "pump_grasped", "pump_turned"),
    "drawer": ("drawer_approached", "handle_grasped", "drawer_opened"),
}


def test_proposition_table() -> None:
    assert {k: tuple(get_family(k).propositions) for k in EXPECTED} == EXPECTED
    assert family_propositions("toilet") == frozenset(EXPECTED["toilet"]) | {
        "arm_contact", "hand_released"}
    with pytest.raises(ValueError, match="family"):
        family_propositions("chair")


def _shortest_accepted_word_length(f) -> int | None:
    dfa = to_dfa(f)
    dist = {dfa.initial: 0}
    queue = deque([dfa.initial])
    while queue:
        q = queue.popleft()
        if q in dfa.accepting:
            return dist[q]
        for r in dfa.transitions[q]:
            if int(r) not in dist:
                dist[int(r)] = dist[q] + 1
                queue.append(int(r))
    return None


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("name", INSTRUCTION_SETS)
def test_instruction_sets(family: str, name: str) -> None:
    texts = instruction_set(family, name)
    formulas = instruction_formulas(family, name)
    assert len(texts) >= 5 and len(set(formulas)) == len(formulas)
    allowed = family_propositions(family)
    success = get_family(family).propositions.success
    for text, f in zip(texts, formulas, strict=True):
        assert parse(str(f)) == f and parse(text) == f
        assert is_co_safe(f), text
        assert propositions(f) <= allowed and success in propositions(f), text
        assert normalize(f) not in (TRUE, FALSE)
        n = _shortest_accepted_word_length(f)
        assert n is not None and n >= 1, text            # satisfiable, not trivial
        k = len(propositions(f))
        assert to_dfa(f).num_states <= 2**k + 2, text    # small closure


def test_full_set_starts_with_paper_example() -> None:
    assert instruction_set("toilet", "full")[0] == (
        "F (toilet_approached & F (lid_grasped & F lid_opened))")


def test_complex_formulas_need_more_stages_than_full() -> None:
    for family in FAMILIES:
        full = max(len(propositions(f)) for f in instruction_formulas(family, "full"))
        comp = min(len(propositions(f)) for f in instruction_formulas(family, "complex"))
        assert comp >= 4 > full


def test_unknown_names() -> None:
    with pytest.raises(ValueError, match="family"):
        instruction_set("chair", "full")
    with pytest.raises(ValueError, match="name"):
        instruction_set("toilet", "simple")


def test_every_template_is_documented() -> None:
    doc = DOC.read_text()
    for name, templates in TEMPLATES.items():
        assert f"### {name}" in doc.lower() or name in doc.lower()
        for template, _ in templates:
            assert f"`{template}`" in doc, template
