"""Instruction (formula) sets per object family: our reading of the paper's
Full / Heterogeneous / Complex task sets (Table "Transfer", Sec. IV).

Every set is a list of templates over the placeholders ``{a}`` (approached),
``{g}`` (grasped), ``{s}`` (success), ``{c}`` (``arm_contact``) and ``{r}``
(``hand_released``), filled in with a family's stage propositions (its spec,
``dart_drake/families/<family>.py``; a family may also give its own sets). All formulas are
co-safe (no ``G``; negation only on propositions). docs/ltl.md explains each.
"""

from __future__ import annotations

from dart_drake.ltl.formula import Formula
from dart_drake.ltl.parser import parse
from dart_drake.ltl.task_propositions import ARM_CONTACT, HAND_RELEASED, FamilyPropositions

# (template, meaning); the first "full" template is the paper's Example 1.
TEMPLATES: dict[str, tuple[tuple[str, str], ...]] = {
    "full": (
        ("F ({a} & F ({g} & F {s}))",
         "approach, then grasp, then succeed (paper's Example 1)"),
        ("F ({g} & F {s})",
         "grasp the part, then succeed (approach left implicit)"),
        ("F ({a} & F {s})",
         "approach, then succeed (grasp left implicit)"),
        ("F {a} & F ({g} & F {s})",
         "approach at some time, and grasp then succeed (the two orders unrelated)"),
        ("F ({a} & X F ({g} & X F {s}))",
         "the chain with each stage at a strictly later control step"),
    ),
    "heterogeneous": (
        ("!{c} U {s}",
         "succeed, with no arm contact before success"),
        ("!{c} U ({a} & (!{c} U ({g} & F {s})))",
         "approach and then grasp without arm contact, then succeed"),
        ("(!{g} U {a}) & F ({g} & F {s})",
         "do not grasp before approaching; grasp, then succeed"),
        ("F ({a} & X (!{c} U ({g} & F {s})))",
         "approach; from the next step avoid arm contact until grasped; then succeed"),
        ("(!{s} U {g}) & F ({a} & F {s})",
         "success must not come before the grasp; approach, then succeed"),
        ("F {a} & (!{c} U ({g} & (!{c} U {s})))",
         "approach; grasp and then succeed, with no arm contact until success"),
    ),
    "complex": (
        ("F ({a} & F ({g} & F ({s} & F {r})))",
         "approach, grasp, succeed, then release the part"),
        ("F ({a} & F ({g} & F ({s} & F ({r} & F !{a}))))",
         "approach, grasp, succeed, release, then retreat (no longer approached)"),
        ("!{c} U ({a} & F ({g} & F ({s} & F {r})))",
         "no arm contact until approached; then grasp, succeed, release"),
        ("F ({a} & F ({g} & F ({s} & X ({s} U ({r} & F !{a})))))",
         "approach, grasp, succeed; keep success until released; then retreat"),
        ("(!{c} U {s}) & F ({a} & F ({g} & F ({s} & F {r})))",
         "the release chain with no arm contact before success"),
        ("(!{g} U {a}) & F ({g} & F ({s} & F ({r} & F !{a})))",
         "no grasp before approaching; grasp, succeed, release, retreat"),
    ),
}

INSTRUCTION_SETS: tuple[str, ...] = tuple(TEMPLATES)


def fill_templates(names: FamilyPropositions) -> dict[str, tuple[str, ...]]:
    """Every instruction set's templates filled in with one family's stage propositions
    (a family spec's default ``instruction_sets``)."""
    return {set_name: tuple(t.format(a=names.approached, g=names.grasped, s=names.success,
                                     c=ARM_CONTACT, r=HAND_RELEASED) for t, _ in templates)
            for set_name, templates in TEMPLATES.items()}


def check_instruction_set(label: str, texts, allowed: frozenset[str]) -> None:
    """ValueError naming ``label`` unless every text parses to a co-safe formula over
    ``allowed`` propositions."""
    from dart_drake.ltl.formula import is_co_safe, propositions

    if not texts:
        raise ValueError(f"{label}: empty instruction set")
    for text in texts:
        f = parse(text)
        extra = propositions(f) - allowed
        if extra:
            raise ValueError(f"{label}: {text!r} names unknown propositions {sorted(extra)}")
        if not is_co_safe(f):
            raise ValueError(f"{label}: {text!r} is not co-safe")


def instruction_set(family: str, name: str) -> list[str]:
    """Formula texts of instruction set ``name`` ("full", "heterogeneous", "complex") of
    ``family`` (its spec's ``instruction_sets``)."""
    from dart_drake.families import get_family

    if name not in TEMPLATES:
        raise ValueError(f"name: unknown instruction set {name!r}; known: {list(INSTRUCTION_SETS)}")
    return list(get_family(family).instruction_sets[name])
def instruction_formulas(family: str, name: str) -> list[Formula]:
    """Parsed formulas of :func:`instruction_set`."""
    return [parse(text) for text in instruction_set(family, name)]


def paper_instruction(family: str) -> Formula:
    """The paper's running-example chain F(approached & F(grasped & F success))."""
    return instruction_formulas(family, "full")[0]
