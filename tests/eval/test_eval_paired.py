"""dart_drake/eval/paired.py and scripts/compare_evals.py: two policies on the same
episodes, the paired sign test, and the committed comparisons the results cite."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dart_drake.eval.paired import compare, fisher_p, load_splits, paired_split, sign_p

ROOT = Path(__file__).resolve().parents[2]
TRAIN = ROOT / "results" / "train"


def _episodes(outcomes: list[bool], instance: str = "box/seen/000", seed0: int = 7) -> list:
    return [{"instance": instance, "seed": seed0 + i, "success": s}
            for i, s in enumerate(outcomes)]


def _eval(tmp: Path, name: str, seen: list[bool], unseen: list[bool] | None = None) -> str:
    splits = {"seen": {"episodes": _episodes(seen)}}
    if unseen is not None:
        splits["unseen"] = {"episodes": _episodes(unseen, "box/unseen/000")}
    path = tmp / name
    path.write_text(json.dumps({"splits": splits}))
    return str(path)


def test_sign_test_matches_the_binomial_by_hand():
    # 10 discordant episodes, all A's: two-sided p = 2 · 0.5**10
    assert sign_p(10, 0) == pytest.approx(2 * 0.5 ** 10)
    assert sign_p(0, 10) == pytest.approx(2 * 0.5 ** 10)
    # 3 vs 1: P(X <= 1) + P(X >= 3) for Binomial(4, 1/2) = (1 + 4 + 4 + 1) / 16
    assert sign_p(3, 1) == pytest.approx(10 / 16)
    assert sign_p(0, 0) == 1.0


def test_fisher_on_equal_counts_is_one_and_on_extreme_counts_small():
    assert fisher_p((5, 5), 10) == pytest.approx(1.0)
    # 10/10 vs 0/10: 2 / C(20, 10)
    assert fisher_p((10, 0), 10) == pytest.approx(2 / 184756)


def test_pairs_by_instance_and_seed_not_by_position(tmp_path):
    a = _eval(tmp_path, "a.json", [True, True, False, False], [True])
    # B lists the same episodes in reverse order, one more, and flips the first
    b_eps = _episodes([False, True, False, False, True])[::-1]
    (tmp_path / "b.json").write_text(json.dumps({"splits": {"seen": {"episodes": b_eps}}}))
    res = compare(a, str(tmp_path / "b.json"))
    assert [r.split for r in res] == ["seen"]          # B has no unseen split
    r = res[0]
    assert (r.episodes, r.wins_a, r.wins_b, r.only_a, r.only_b) == (4, 2, 1, 1, 0)
    assert r.as_dict()["rate_a"] == 0.5


def test_selection_record_needs_a_candidate_when_it_has_several(tmp_path):
    recs = _episodes([True, False, True])
    sel = {"split": "seen", "candidates": {"bc_policy": {"records": recs},
                                           "last": {"records": _episodes([False] * 3)}}}
    path = tmp_path / "selection.json"
    path.write_text(json.dumps(sel))
    with pytest.raises(ValueError, match=r"candidates \['bc_policy', 'last'\]"):
        load_splits(str(path))
    with pytest.raises(ValueError, match="no candidate 'final'"):
        load_splits(f"{path}:final")
    r = paired_split(load_splits(f"{path}:bc_policy"), load_splits(f"{path}:last"), "seen")
    assert (r.wins_a, r.wins_b, r.only_a, r.only_b) == (2, 0, 2, 0)


def test_bad_records_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.json"):
        load_splits(str(tmp_path / "nope.json"))
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"metrics": {}}))
    with pytest.raises(ValueError, match="other.json.*neither"):
        load_splits(str(other))
    a = _eval(tmp_path, "a.json", [True])
    with pytest.raises(ValueError, match="no candidates"):
        load_splits(f"{a}:bc_policy")
    far = tmp_path / "far.json"
    far.write_text(json.dumps({"splits": {"seen": {"episodes": _episodes([True], seed0=99)}}}))
    with pytest.raises(ValueError, match="share no episode"):
        compare(a, str(far))


def test_committed_comparisons_cited_in_the_results():
    """The counts results/bootstrap.md item 12 reports, from the committed records."""
    laptop = compare(str(TRAIN / "dart_bootstrap_laptop/part_feature/eval_bc_policy.json"),
                     str(TRAIN / "dart_bootstrap_laptop/eval.json"))
    seen = laptop[0]
    assert (seen.episodes, seen.wins_a, seen.wins_b, seen.only_a, seen.only_b) == \
        (220, 77, 39, 61, 23)
    assert seen.sign_p < 0.001
    box = compare(str(TRAIN / "dart_bootstrap_box/part_more/eval_bc_policy.json"),
                  str(TRAIN / "dart_bootstrap_box/part_feature/eval_bc_policy.json"))
    assert [(r.only_a, r.only_b) for r in box] == [(64, 38), (26, 14)]
    assert box[0].sign_p == pytest.approx(0.013, abs=0.001)


def test_script_smoke_and_json(tmp_path):
    script = ROOT / "scripts" / "compare_evals.py"
    out = subprocess.run([sys.executable, str(script), "--test"], capture_output=True,
                         text=True, check=True).stdout
    assert "test ok" in out and "| seen | 220 |" in out
    a = _eval(tmp_path, "a.json", [True] * 6, [False])
    b = _eval(tmp_path, "b.json", [False] * 6, [False])
    res = json.loads(subprocess.run([sys.executable, str(script), a, b, "--json"],
                                    capture_output=True, text=True, check=True).stdout)
    assert res["splits"]["seen"]["only_a"] == 6
    assert res["splits"]["seen"]["sign_p"] == pytest.approx(2 * 0.5 ** 6)
    assert res["splits"]["unseen"]["sign_p"] == 1.0
    bad = subprocess.run([sys.executable, str(script), a], capture_output=True, text=True)
    assert bad.returncode == 2 and "two records" in bad.stderr
