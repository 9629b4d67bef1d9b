"""scripts/evaluate.py --test: success per instance and split, every episode listed."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_evaluate_cli_smoke(tmp_path):
    out = tmp_path / "eval.json"
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "evaluate.py"), "--test",
                          "--out", str(out), "--seed", "123"], capture_output=True,
                         text=True, timeout=600, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    report = json.loads(out.read_text())
    assert set(report["splits"]) == {"seen", "unseen"} and report["sigma"] == 0.0
    for split, r in report["splits"].items():
        (ep,) = r["episodes"]
        assert ep["seed"] == 123 and ep["steps"] == 5 and f"/{split}/" in ep["instance"]
        assert r["per_instance"] == {ep["instance"]: float(ep["success"])}
    assert "seen: success" in res.stdout and "unseen: success" in res.stdout
