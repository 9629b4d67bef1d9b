"""dart_drake/eval/selection.py and scripts/select_policy.py: choosing between a run's
checkpoints on validation seeds."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dart_drake.envs.config import EnvConfig
from dart_drake.eval import selection
from dart_drake.eval.selection import VALIDATION_SEED, choose, select_run

ROOT = Path(__file__).resolve().parents[2]


def test_choose_takes_the_highest_rate_and_breaks_ties_to_the_last():
    assert choose({"bc_policy": (7, 10), "last": (3, 10)}) == "bc_policy"
    assert choose({"bc_policy": (3, 10), "last": (7, 10)}) == "last"
    assert choose({"bc_policy": (5, 10), "last": (5, 10)}) == "last"
    assert choose({"a": (1, 2), "b": (2, 4), "c": (1, 4)}) == "b"  # rates, not counts
    with pytest.raises(ValueError, match="no candidates"):
        choose({})
    with pytest.raises(ValueError, match="'x': 3 successes of 2"):
        choose({"x": (3, 2)})


def _fake_run(tmp_path: Path) -> Path:
    (tmp_path / "checkpoints").mkdir()
    for name in ("bc_policy", "last"):
        (tmp_path / "checkpoints" / f"{name}.pt").write_bytes(name.encode())
    return tmp_path


def test_select_run_copies_the_winner_and_records_every_candidate(tmp_path, monkeypatch):
    run = _fake_run(tmp_path)
    seen = []

    def fake_eval(path, env, split, episodes, seed, workers, progress):
        seen.append((Path(path).name, split, seed))
        wins = 2 if Path(path).name == "bc_policy.pt" else 1
        eps = [{"instance": "laptop/seen/000", "seed": seed + k, "success": k < wins,
                "steps": 10} for k in range(episodes)]
        return {"episodes": eps, "per_instance": {"laptop/seen/000": wins / episodes}}
    monkeypatch.setattr(selection, "evaluate_checkpoint", fake_eval)
    report = select_run(run, ["bc_policy", "last"], EnvConfig(family="laptop"), 3)
    assert seen == [("bc_policy.pt", "seen", VALIDATION_SEED), ("last.pt", "seen",
                                                                 VALIDATION_SEED)]
    assert report["selected"] == "bc_policy"
    assert (run / "checkpoints" / "selected.pt").read_bytes() == b"bc_policy"
    on_disk = json.loads((run / "selection.json").read_text())
    assert on_disk["candidates"]["bc_policy"]["successes"] == 2
    assert on_disk["candidates"]["last"]["success_rate"] == pytest.approx(1 / 3)


def test_select_run_refuses_evaluation_seeds_and_missing_checkpoints(tmp_path):
    run = _fake_run(tmp_path)
    env = EnvConfig(family="laptop")
    with pytest.raises(ValueError, match="seed 1000000000"):
        select_run(run, ["bc_policy", "last"], env, 1, seed=1_000_000_000)
    with pytest.raises(FileNotFoundError, match="best.pt"):
        select_run(run, ["bc_policy", "best"], env, 1)
    with pytest.raises(ValueError, match="distinct"):
        select_run(run, ["last", "last"], env, 1)


def test_select_policy_script_smoke_and_bad_seed():
    script = ROOT / "scripts" / "select_policy.py"
    r = subprocess.run([sys.executable, str(script), "--test"], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "selected last" in r.stdout and "bc_policy: 0/1" in r.stdout
    r = subprocess.run([sys.executable, str(script), "--run", ".", "--seed", "5"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "--seed must be >= 2000000000" in r.stderr
