"""Parser: round trip, precedence/associativity, error positions."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from ltl_testlib import any_formulas

from dart_drake.ltl import (
    FALSE,
    MAX_NESTING_DEPTH,
    TRUE,
    Always,
    And,
    Eventually,
    Formula,
    LtlSyntaxError,
    Next,
    Not,
    Or,
    Prop,
    Until,
    nesting_depth,
    parse,
)

a, b, c = Prop("a"), Prop("b"), Prop("c")


@settings(max_examples=2_000, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(any_formulas(max_leaves=10))
def test_round_trip(f: Formula) -> None:
    text = str(f)
    g = parse(text)
    assert g == f, (text, f, g)
    assert hash(g) == hash(f)
    assert str(g) == text


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("a | b & c", Or((a, And((b, c))))),
        ("a & b | c", Or((And((a, b)), c))),
        ("a & b & c", And((a, b, c))),
        ("(a & b) & c", And((And((a, b)), c))),
        ("a U b U c", Until(a, Until(b, c))),
        ("(a U b) U c", Until(Until(a, b), c)),
        ("a U b & c", And((Until(a, b), c))),
        ("F a U b", Until(Eventually(a), b)),
        ("!a U b", Until(Not(a), b)),
        ("X F G !a", Next(Eventually(Always(Not(a))))),
        ("XFa", Next(Eventually(a))),
        ("!!a", Not(Not(a))),
        ("true | false", Or((TRUE, FALSE))),
        ("  (( a ))  ", a),
        ("true_x & f1_b", And((Prop("true_x"), Prop("f1_b")))),
        (
            "F (toilet_approached & F (lid_grasped & F lid_opened))",
            Eventually(And((
                Prop("toilet_approached"),
                Eventually(And((Prop("lid_grasped"), Eventually(Prop("lid_opened"))))),
            ))),
        ),
    ],
)
def test_precedence_and_associativity(text: str, expected: Formula) -> None:
    assert parse(text) == expected


def test_canonical_print_of_paper_formula() -> None:
    text = "F (toilet_approached & F (lid_grasped & F lid_opened))"
    assert str(parse(text)) == text
    assert str(parse("F(toilet_approached&F(lid_grasped&F lid_opened))")) == text


@pytest.mark.parametrize(
    ("text", "position", "token"),
    [
        ("", 0, "<end of input>"),
        ("   ", 3, "<end of input>"),
        ("a &", 3, "<end of input>"),
        ("& a", 0, "&"),
        ("(a", 2, "<end of input>"),
        ("a)", 1, ")"),
        ("a b", 2, "b"),
        ("F", 1, "<end of input>"),
        ("a U", 3, "<end of input>"),
        ("A", 0, "A"),
        ("a # b", 2, "#"),
        ("()", 1, ")"),
        ("a & & b", 4, "&"),
        ("1a", 0, "1"),
        ("F (a & G b))", 11, ")"),
        ("a || b", 3, "|"),
        ("a U U b", 4, "U"),
        ("lid-grasped", 3, "-"),
        ("X (a | ) ", 7, ")"),
    ],
)
def test_error_position_and_token(text: str, position: int, token: str) -> None:
    with pytest.raises(LtlSyntaxError) as info:
        parse(text)
    err = info.value
    assert (err.position, err.token) == (position, token), str(err)
    assert f"position {position}" in str(err) and repr(token) in str(err)


def test_constructor_validation() -> None:
    with pytest.raises(ValueError, match="Prop.name"):
        Prop("Lid")
    with pytest.raises(ValueError, match="keyword"):
        Prop("true")
    with pytest.raises(ValueError, match=">= 2"):
        And((a,))
    with pytest.raises(TypeError, match="Formula"):
        Next("a")
    with pytest.raises(TypeError):
        parse(3)


def test_nodes_are_frozen_and_hashable() -> None:
    f = parse("F (a & b)")
    with pytest.raises(AttributeError):
        f.arg = a
    assert {f: 1}[parse("F (a & b)")] == 1
    assert And([a, b]) == And((a, b))        # lists are converted to tuples
    assert parse("a & b") != parse("b & a")  # the AST keeps operand order


# ---- nesting limit ------------------------------------------------------------------
D = MAX_NESTING_DEPTH


def _nested(kind: str, depth: int) -> str:
    """Text nested exactly ``depth`` levels, by one kind of nesting."""
    if kind == "eventually":
        return "F " * depth + "a"
    if kind == "not":
        return "!" * depth + "a"
    if kind == "parens":
        return "(" * depth + "a" + ")" * depth
    if kind == "until":
        return " U ".join(["a"] * (depth + 1))
    if kind == "chain":  # the instructions' shape: F (a & F (a & ... b))
        assert depth % 2 == 0
        return "F (a & " * (depth // 2) + "b" + ")" * (depth // 2)
    if kind == "mixed":
        assert depth % 2 == 0
        return "X G " * (depth // 2) + "a"
    raise ValueError(kind)


KINDS = ("eventually", "not", "parens", "until", "chain", "mixed")


def test_nesting_depth_counts_levels() -> None:
    assert nesting_depth("a & b & c | d") == 0
    assert nesting_depth("F (a & X b)") == 3
    assert nesting_depth("a U b U c") == 2 and nesting_depth("(a U b) U c") == 2
    for kind in KINDS:
        assert nesting_depth(_nested(kind, 10)) == 10, kind


def test_committed_instructions_are_far_below_the_limit() -> None:
    from dart_drake.ltl.tasks import TEMPLATES

    depths = [nesting_depth(t.format(a="a", g="g", s="s", c="c", r="r"))
              for templates in TEMPLATES.values() for t, _ in templates]
    assert max(depths) == 12 and 12 * 8 < D


@pytest.mark.parametrize("kind", KINDS)
def test_formula_at_the_limit_parses_prints_and_progresses(kind: str) -> None:
    from dart_drake.ltl import normalize, progress, progress_word, tokens

    assert D % 2 == 0

    text = _nested(kind, D)
    f = parse(text)
    assert nesting_depth(text) == D
    assert parse(str(f)) == f
    normalize(f)
    assert len(tokens(f)) >= 1
    # progression still works at the limit and gives the formula's meaning
    a_then_b = [{"a"}] * (D // 2) + [{"a", "b"}]
    never_a = [set()] * (D + 2)
    if kind == "mixed":  # X G X G ... a: a at every step from the second on
        assert progress_word(f, [{"a"}] * (D + 2)) not in (TRUE, FALSE)
        assert progress_word(f, never_a) == FALSE
    elif kind == "chain":  # F (a & F (a & ... F (a & b)))
        assert progress_word(f, a_then_b) == TRUE
        assert progress_word(f, [{"a"}] * (D + 2) + [{"b"}]) not in (TRUE, FALSE)
    elif kind == "eventually":
        assert progress_word(f, [set(), {"a"}]) == TRUE
        assert progress_word(f, never_a) not in (TRUE, FALSE)
    else:  # !^D a (D even), (((a))), a U a U ... a: all mean "a now"
        assert progress(f, frozenset({"a"})) == TRUE
        assert progress(f, frozenset()) == FALSE


@pytest.mark.parametrize("kind", KINDS)
def test_formula_past_the_limit_raises_naming_the_depth(kind: str) -> None:
    text = _nested(kind, D + 2)
    with pytest.raises(LtlSyntaxError, match=f"nested {D + 1} levels deep, more than "
                       f"MAX_NESTING_DEPTH = {D}") as err:
        parse(text)
    assert err.value.depth == D + 1 and err.value.text == text
    assert err.value.token in ("F", "!", "(", "U", "X", "G")
    assert text[err.value.position] == err.value.token


def test_the_issue_example_is_a_syntax_error_not_a_recursion_error() -> None:
    with pytest.raises(LtlSyntaxError, match="nested 101 levels deep") as err:
        parse("F " * 2000 + "a")
    assert err.value.position == 200 and err.value.depth == D + 1 == 101
    assert LtlSyntaxError("m", 0, "a", "a").depth is None  # ordinary syntax errors
