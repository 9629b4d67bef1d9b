"""results/oracle_failures.py: the replay of failed oracle episodes and its classifier."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "results" / "oracle_failures.py"


def _module():
    spec = importlib.util.spec_from_file_location("oracle_failures", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_classify_order():
    mod = _module()
    probe = mod.ContactProbe()
    assert mod.classify(probe, 0.5, 50.0) == "other"
    assert mod.classify(probe, 0.05, 50.0) == "on the part, no progress"
    probe.max_actuate_no_contact = 21
    assert mod.classify(probe, 0.05, 50.0) == "off the part while actuating"
    assert mod.classify(probe, 0.9, 50.0) == "lost contact near the goal"
    probe.max_arm_force = 51.0
    assert mod.classify(probe, 0.9, 50.0) == "arm blocks the object"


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
    row = json.loads(out.read_text())["failures"][0]
    assert row["cause"] == "replay mismatch" and row["max_arm_object_force_n"] == 0.0


def test_help_and_bad_threshold():
    r = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True, text=True,
                       check=True)
    assert "--arm-force" in r.stdout and "--records" in r.stdout
    r = subprocess.run([sys.executable, str(SCRIPT), "--arm-force", "-1"], capture_output=True,
                       text=True)
    assert r.returncode == 2 and "-1" in r.stderr
