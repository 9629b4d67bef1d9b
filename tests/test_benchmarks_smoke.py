"""Every benchmark's quick mode runs and prints a JSON report with its configuration
and the machine it ran on (the numbers themselves are not asserted: timings are for
benchmarks, not tests)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.mark.parametrize("script, args", [
    ("physics.py", ["--quick"]),
    ("perception.py", ["--quick"]),
    ("ltl.py", ["--test"]),
    ("render_cost.py", ["--quick"]),
])
def test_benchmark_quick_mode_reports_json(script, args, tmp_path):
    out = tmp_path / "report.json"
    subprocess.run([sys.executable, str(BENCH / script), *args, "--out", str(out)],
                   check=True, capture_output=True, text=True, timeout=600)
    report = json.loads(out.read_text())
    assert report["machine"]["cores"] >= 1 and report["machine"]["drake"].startswith("1.")
    assert "config" in report


@pytest.mark.slow
def test_env_benchmark_quick_mode(tmp_path):
    out = tmp_path / "env.json"
    against = []
    if (BENCH.parent / ".git").exists():  # a git checkout: compare against its HEAD
        against = ["--against", "HEAD"]
    subprocess.run([sys.executable, str(BENCH / "env.py"), "--quick", "--no-ray", *against,
                    "--out", str(out)], check=True, capture_output=True, text=True,
                   timeout=1200, cwd=BENCH.parent)
    report = json.loads(out.read_text())
    assert report["config"]["plant"]["time_step_s"] > 0
    family = report["families"][0]
    # resets at the (quick) horizon are part of every exploration workload
    assert all(w["episodes"] >= 2 for w in family["exploration"].values())
    assert family["overhead_ratio"] > 0 and family["advance_split"]["plant_ms"] > 0
    assert any(k.startswith("command:") for k in family["advance_split"]["python_systems_ms"])
    if against:
        comparison = report["against"]
        assert "dart_drake_ref_" in comparison["imported_from"]["reference"]
        assert comparison["families"][family["family"]]["speed_up"] > 0
