"""benchmarks/learner.py --quick runs and reports its config, machine and every timing
(the numbers are not asserted: timings are for the benchmark, not for tests)."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "learner.py"


def test_learner_benchmark_quick_mode(tmp_path):
    out = tmp_path / "learner.json"
    subprocess.run([sys.executable, str(SCRIPT), "--quick", "--out", str(out)], check=True,
                   capture_output=True, text=True, timeout=600)
    report = json.loads(out.read_text())
    assert report["config"]["batch_size"] == report["update"]["batch_size"]
    for key in ("encoder_fwd_bwd_ms", "critic_fwd_bwd_ms", "action_improvement_ms",
                "denoiser_fwd_bwd_ms", "update_ms", "action_ms"):
        assert report["update"][key] > 0, key
    assert report["machine"]["cores"] >= 1
