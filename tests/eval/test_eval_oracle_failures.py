"""dart_drake/eval/oracle_failures.py and scripts/oracle_failures.py: the replay of
failed oracle episodes and its classifier."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dart_drake.eval.oracle_failures import (
    CAUSES,
    ContactProbe,
    cause_table,
    classify,
    failed_records,
)

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "oracle_failures.py"


def test_classify_order():
    probe = ContactProbe()
    assert classify(probe, 0.5, 50.0) == "other"
    assert classify(probe, 0.05, 50.0) == "on the part, no progress"
    probe.max_actuate_no_contact = 21
    assert classify(probe, 0.05, 50.0) == "off the part while actuating"
    assert classify(probe, 0.9, 50.0) == "lost contact near the goal"
    probe.max_arm_force = 51.0
    assert classify(probe, 0.9, 50.0) == "arm blocks the object"
    assert classify(probe, 0.9, 60.0) == "lost contact near the goal"  # below the threshold
    assert set(CAUSES) == {"arm blocks the object", "lost contact near the goal",
                           "off the part while actuating", "on the part, no progress", "other"}
    with pytest.raises(ValueError, match="arm_force.*-1"):
        classify(probe, 0.9, -1.0)


def test_failed_records_and_table():
    records = [{"family": "box", "instance_id": "box/seen/000", "seed": s, "success": ok}
               for s, ok in enumerate([True, False, False])]
    records.append({"family": "laptop", "instance_id": "laptop/seen/001", "seed": 4,
                    "success": False})
    assert [r["seed"] for r in failed_records(records)] == [1, 2, 4]
    assert [r["seed"] for r in failed_records(records, ["laptop"])] == [4]
    rows = [dict(r, cause="other") for r in failed_records(records)]
    table = cause_table(rows).splitlines()
    assert table[2:] == ["| box | other | 2 | 1, 2 |", "| laptop | other | 1 | 4 |"]


def test_replay_flags_a_record_that_does_not_reproduce(tmp_path):
    # laptop/seen/000 seed 0 succeeds; a record claiming it failed must be reported as a
    # replay mismatch, not given a cause.
    records = tmp_path / "records.json"
    records.write_text(json.dumps({"episodes": [
        {"family": "laptop", "split": "seen", "instance_id": "laptop/seen/000", "seed": 0,
         "success": False}]}))
    out = tmp_path / "failures.json"
    r = subprocess.run([sys.executable, str(SCRIPT), "--records", str(records), "--out",
                        str(out)], capture_output=True, text=True, check=True)
    assert "| laptop | replay mismatch | 1 | 0 |" in r.stdout
    data = json.loads(out.read_text())
    row = data["failures"][0]
    assert row["cause"] == "replay mismatch" and row["max_arm_object_force_n"] == 0.0
    assert data["horizon_control_steps"] == 250 and data["arm_force_n"] == 50.0


def test_help_and_bad_arguments():
    r = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True, text=True,
                       check=True)
    for flag in ("--records", "--family", "--arm-force", "--out", "--test"):
        assert flag in r.stdout
    r = subprocess.run([sys.executable, str(SCRIPT), "--arm-force", "-1"], capture_output=True,
                       text=True)
    assert r.returncode == 2 and "-1" in r.stderr
    r = subprocess.run([sys.executable, str(SCRIPT), "--family", "sofa"], capture_output=True,
                       text=True)
    assert r.returncode == 2 and "sofa" in r.stderr


def test_script_test_mode_replays_the_first_committed_failure():
    r = subprocess.run([sys.executable, str(SCRIPT), "--test"], capture_output=True,
                       text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    first = failed_records(json.loads((ROOT / "results" / "oracle.json").read_text())
                           ["episodes"])[0]
    assert f"[1/1] {first['instance_id']} seed {first['seed']}:" in r.stdout
    assert r.stdout.rstrip().endswith("test ok")


def test_drake_facing_eval_modules_do_not_import_torch():
    code = ("import sys, dart_drake.eval.oracle_failures, dart_drake.eval.reward_stages; "
            "sys.exit(int('torch' in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], timeout=120, cwd=ROOT).returncode == 0
