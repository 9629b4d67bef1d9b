"""Prefix tokens, AST children and the Vocabulary."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from ltl_testlib import any_formulas, co_safe_formulas

from dart_drake.ltl import (
    EDGE_TYPES,
    OPERATOR_WORDS,
    Formula,
    Vocabulary,
    children,
    from_tokens,
    normalize,
    parse,
    progress,
    size,
    tokens,
)

_FAST = dict(derandomize=True, database=None, deadline=None,
             suppress_health_check=[HealthCheck.too_slow])


def test_prefix_tokens_of_paper_formula() -> None:
    f = parse("F (toilet_approached & F (lid_grasped & F lid_opened))")
    assert tokens(f) == ["F", "&", "toilet_approached", "F", "&", "lid_grasped", "F",
                         "lid_opened"]
    assert tokens(parse("!a U X b")) == ["U", "!", "a", "X", "b"]
    assert tokens(parse("a | b | c")) == ["|", "a", "|", "b", "c"]
    assert tokens(parse("true & false")) == ["&", "true", "false"]


@settings(max_examples=1_000, **_FAST)
@given(co_safe_formulas(max_leaves=8))
def test_tokens_round_trip_on_normalized(f: Formula) -> None:
    g = normalize(f)
    assert from_tokens(tokens(g)) == g
    # One token per AST node once n-ary nodes are binarized.
    assert len(tokens(g)) == size(g) + sum(
        max(0, len(n.args) - 2) for n in _nodes(g) if hasattr(n, "args"))


@settings(max_examples=500, **_FAST)
@given(any_formulas(max_leaves=8))
def test_from_tokens_inverts_up_to_flattening(f: Formula) -> None:
    g = from_tokens(tokens(f))
    assert tokens(g) == tokens(f)


def _nodes(f: Formula) -> list[Formula]:
    out = [f]
    for _, c in children(f):
        out.extend(_nodes(c))
    return out


def test_from_tokens_errors() -> None:
    with pytest.raises(ValueError, match="ends early"):
        from_tokens(["&", "a"])
    with pytest.raises(ValueError, match="trailing"):
        from_tokens(["a", "b"])


def test_children_edge_types() -> None:
    a, b = parse("a"), parse("b")
    assert children(parse("F a")) == [("arg", a)]
    assert children(parse("!a")) == [("arg", a)]
    assert children(parse("a U b")) == [("first", a), ("second", b)]
    assert children(parse("a & b & F a")) == [("arg", a), ("arg", b), ("arg", parse("F a"))]
    assert children(a) == []
    assert set(EDGE_TYPES) == {"arg", "first", "second"}


def test_vocabulary_ids_encode_decode(tmp_path) -> None:
    formulas = ["F (toilet_approached & F (lid_grasped & F lid_opened))",
                "!arm_contact U lid_opened"]
    vocab = Vocabulary.from_formulas(formulas)
    assert vocab.pad_id == 0 and vocab.unk_id == 1
    assert vocab.words[:2] == ("<pad>", "<unk>")
    assert vocab.words[2:2 + len(OPERATOR_WORDS)] == OPERATOR_WORDS
    assert vocab.propositions == ("arm_contact", "lid_grasped", "lid_opened",
                                  "toilet_approached")
    assert len(vocab) == 2 + len(OPERATOR_WORDS) + 4
    assert vocab == Vocabulary(["toilet_approached", "lid_opened", "lid_grasped",
                                "arm_contact", "lid_opened"])
    f = parse(formulas[0])
    ids = vocab.encode(tokens(f), max_len=12)
    assert ids.dtype == np.int64 and ids.shape == (12,)
    assert (ids[len(tokens(f)):] == 0).all() and (ids[: len(tokens(f))] >= 2).all()
    assert vocab.decode(ids) == tokens(f)
    assert vocab.encode(["F", "laptop_approached"], 3).tolist() == [vocab.id_of("F"), 1, 0]
    with pytest.raises(ValueError, match="max_len"):
        vocab.encode(tokens(f), max_len=4)
    with pytest.raises(ValueError, match="outside"):
        vocab.decode([len(vocab)])
    path = tmp_path / "vocab.json"
    vocab.save(path)
    assert Vocabulary.load(path) == vocab
    data = json.loads(path.read_text())
    data["words"][2] = "zzz"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="words"):
        Vocabulary.load(path)
    with pytest.raises(ValueError, match="propositions"):
        Vocabulary(["Bad"])


def test_every_progressed_formula_encodes() -> None:
    f = parse("F (toilet_approached & F (lid_grasped & F lid_opened))")
    vocab = Vocabulary.from_formulas([f])
    for sigma in ({"toilet_approached"}, {"lid_grasped"}, {"lid_opened"}):
        f = progress(f, frozenset(sigma))
        assert vocab.decode(vocab.encode_formula(f, 16)) == tokens(f)


def test_appended_names_keep_the_ids_of_the_others_and_round_trip():
    base = Vocabulary(["lid_opened", "box_approached"])
    grown = Vocabulary(["lid_opened", "box_approached"], appended=["drawer_opened", "lid_opened"])
    assert grown.words[:len(base)] == base.words  # appended after the sorted core
    assert grown.propositions == ("box_approached", "lid_opened", "drawer_opened")
    assert Vocabulary.from_dict(grown.to_dict()) == grown
    assert "appended" not in base.to_dict()  # old files stay as they were
    bad = dict(grown.to_dict(), appended=7)
    with pytest.raises(ValueError, match="appended"):
        Vocabulary.from_dict(bad)


def test_env_vocabulary_appends_the_drawer_after_the_first_seven_families():
    from dart_drake.envs.diagram import ltl_vocabulary
    from dart_drake.families import get_family
    from dart_drake.ltl.task_propositions import SHARED_PROPOSITIONS, VOCABULARY_CORE_FAMILIES

    core = set(SHARED_PROPOSITIONS).union(*(get_family(f).propositions
                                            for f in VOCABULARY_CORE_FAMILIES))
    vocab = ltl_vocabulary()
    assert vocab.words[:len(Vocabulary(core))] == Vocabulary(core).words
    assert vocab.propositions[-2:] == ("drawer_approached", "drawer_opened")
