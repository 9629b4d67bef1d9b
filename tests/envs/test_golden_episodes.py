"""The env reproduces the recorded golden episodes (observations, rewards, LTL and task
outputs; floats to 1e-9 of their scale, the rest exactly) — the guard of every refactor
of the env. Re-record
(``python scripts/record_golden.py``) only for a documented, intended change."""

from pathlib import Path

import numpy as np
import pytest

from dart_drake.eval.golden import compare_golden, record_golden
from dart_drake.families import family_names

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "golden"


@pytest.mark.parametrize("family", [f for f in family_names() if (GOLDEN / f"{f}.npz").exists()])
def test_env_reproduces_the_golden_episode(family):
    expected = dict(np.load(GOLDEN / f"{family}.npz"))
    actual = record_golden(family)
    assert compare_golden(expected, actual) == []


def test_every_family_has_a_golden_episode():
    assert sorted(p.stem for p in GOLDEN.glob("*.npz")) == sorted(family_names())


def test_compare_golden_names_the_changed_key_and_step():
    a = {"reward": np.zeros(5), "x": np.ones(3)}
    b = {"reward": np.array([0, 0, 1e-6, 0, 0.0]), "x": np.ones(3)}
    assert compare_golden(a, b) == ["reward first at step 2"]
    # last-bit differences (another CPU's BLAS kernels) pass; digests compare exactly
    c = {"reward": np.array([0, 0, 1e-15, 0, 0.0]), "x": np.ones(3) * (1 + 1e-15)}
    assert compare_golden(a, c) == []
    assert compare_golden({"d": np.array(["ab", "cd"])}, {"d": np.array(["ab", "ce"])}) \
        == ["d first at step 1"]
    assert compare_golden(a, {"reward": np.zeros(5)}) == ["x (missing)"]


def test_record_golden_script_smoke(tmp_path):
    from scripts.record_golden import main

    main(["--test", "--out", str(tmp_path)])
    rec = np.load(tmp_path / "laptop.npz")
    assert rec["reward"].shape == (3,) and len(rec["cloud_sha256"]) == 3
