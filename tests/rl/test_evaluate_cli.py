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


def test_plot_training_reads_the_metrics_csv(tmp_path):
    (tmp_path / "metrics.csv").write_text(
        "env_steps,wall_s,name,value\n"
        "100,1.0,rollout/success_rate,0.1\n200,2.0,rollout/success_rate,0.4\n"
        "200,2.0,rollout/success_steps,120\n200,2.0,eval/seen_success_rate,0.5\n")
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "plot_training.py"),
                          "--run", str(tmp_path)], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "curve.png").stat().st_size > 1000
