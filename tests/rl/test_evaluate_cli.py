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
    lines = res.stdout.splitlines()
    for split, r in report["splits"].items():  # the success table: a row per episode
        (ep,) = r["episodes"]
        row = next(x.split() for x in lines if x.startswith(ep["instance"]))
        assert row[:4] == [ep["instance"], "123", "yes" if ep["success"] else "no", "5"]
        assert f"{split}: {int(ep['success'])}/1 successful" in res.stdout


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


def _evaluate(tmp_path, name: str, *args: str) -> dict:
    out = tmp_path / f"{name}.json"
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "evaluate.py"), "--test",
                          "--out", str(out), *args], capture_output=True, text=True,
                         timeout=600, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    return json.loads(out.read_text())


def test_evaluate_workers_give_the_serial_records(tmp_path):
    """--workers 2 spreads the instances over processes: same seeds, same episodes, the
    same actions also with the σ = 1 chain (its noise is seeded per episode and step)."""
    ids = ["laptop/seen/001", "laptop/unseen/002"]
    serial, parallel = (_evaluate(tmp_path, f"eval{w}", "--workers", str(w), "--sigma", "1",
                                  "--record-actions", "2", "--episodes-per-instance", "2",
                                  "--instances", *ids) for w in (1, 2))
    assert serial["sigma"] == parallel["sigma"] == 1.0
    for split in ("seen", "unseen"):
        assert serial["splits"][split]["episodes"] == parallel["splits"][split]["episodes"]
    (ep, _) = serial["splits"]["unseen"]["episodes"]
    # the seed index is the instance's position in its whole split, not in --instances
    assert ep["instance"] == "laptop/unseen/002" and ep["seed"] == 1_000_002_000


def test_export_policy_cli_writes_a_loadable_networks_only_file(tmp_path):
    out = tmp_path / "policy.pt"
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "export_policy.py"),
                          "--test", "--out", str(out)], capture_output=True, text=True,
                         timeout=300, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    import torch

    small = torch.load(out, map_location="cpu", weights_only=False)
    assert set(small["agent"]) == {"modules"} and "buffer" not in small
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "export_policy.py"),
                          "--checkpoint", str(tmp_path / "missing.pt"), "--out", str(out)],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert bad.returncode == 2 and "missing.pt" in bad.stderr


def test_evaluate_sigma_changes_the_actions_and_rejects_negative_values(tmp_path):
    ids = ["laptop/seen/000"]
    runs = {name: _evaluate(tmp_path, name, "--record-actions", "3", "--instances", *ids,
                            *(["--sigma", sigma] if sigma else []))
            for name, sigma in (("default", None), ("zero", "0"), ("one", "1"))}

    def actions(r):
        return r["splits"]["seen"]["episodes"][0]["actions"]
    assert runs["default"]["sigma"] == runs["zero"]["sigma"] == 0.0
    assert actions(runs["default"]) == actions(runs["zero"])  # the paper's σ = 0
    assert runs["one"]["sigma"] == 1.0 and actions(runs["one"]) != actions(runs["zero"])
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "evaluate.py"), "--test",
                          "--sigma", "-0.5"], capture_output=True, text=True, timeout=300,
                         cwd=ROOT)
    assert bad.returncode == 2 and "-0.5" in bad.stderr
