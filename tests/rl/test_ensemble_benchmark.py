"""benchmarks/ensemble.py --test runs on the committed Laptop BCs and reports both
timings; sharing the encoder pass must not change the ensemble's actions (the timings
themselves are for the benchmark, not for tests)."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "ensemble.py"


def test_ensemble_benchmark_smoke_mode(tmp_path):
    out = tmp_path / "ensemble.json"
    subprocess.run([sys.executable, str(SCRIPT), "--test", "--out", str(out)], check=True,
                   capture_output=True, text=True, timeout=600)
    report = json.loads(out.read_text())
    assert report["compact_leader"] == [0, 0]  # the two BCs froze one PointNet
    assert report["max_action_difference"] == 0.0
    assert report["shared_step_ms"] > 0 and report["unshared_step_ms"] > 0
    assert report["config"]["steps"] == 3 and report["machine"]["cores"] >= 1


def test_ensemble_benchmark_names_a_single_checkpoint(tmp_path):
    res = subprocess.run([sys.executable, str(SCRIPT), "--test", "--checkpoint",
                          str(SCRIPT.parents[1] / "results" / "train" / "dart_bootstrap_laptop"
                              / "part_more_long" / "bc_policy.pt")],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 2 and "at least two checkpoints" in res.stderr
