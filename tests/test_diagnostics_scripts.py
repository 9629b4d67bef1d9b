"""scripts/diagnostics/: the BC diagnosis tools behind results/train/
dart_bootstrap_laptop_pilot/diagnostics/. They need demos and trained checkpoints (their
real runs are minutes each), so the default suite checks that each parses and explains
its arguments."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted((ROOT / "scripts" / "diagnostics").glob("*.py"))


def test_there_are_diagnostics_scripts():
    assert {p.stem for p in SCRIPTS} >= {"bc_fit", "observability", "closed_loop",
                                         "dagger_prototype", "bc_union_prototype"}


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_help(script):
    res = subprocess.run([sys.executable, str(script), "--help"], capture_output=True,
                         text=True, timeout=300, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    assert "usage:" in res.stdout and len(res.stdout.splitlines()) > 3


def test_dagger_labels_measures_the_gap_per_third(tmp_path):
    import json

    import numpy as np

    shards = tmp_path / "round" / "shards"
    shards.mkdir(parents=True)
    labels = np.zeros((9, 26), np.float32)
    actions = labels.copy()
    actions[:6, :6] = 0.3          # episode 0 (6 steps): 0.3 off on every arm entry
    actions[6:, :6] = 0.0          # episode 1 (3 steps): no gap ...
    actions[8, :3] = 0.6           # ... except its last step, 0.3 on average
    actions[:, 6:] = 1.0           # hand entries are not counted
    np.savez(shards / "x.npz", actions=actions, labels=labels,
             episode=np.array([0] * 6 + [1] * 3, np.int32),
             **{"ep.success": np.array([True, False])})
    out = tmp_path / "gaps.json"
    script = ROOT / "scripts" / "diagnostics" / "dagger_labels.py"
    res = subprocess.run([sys.executable, str(script), str(tmp_path / "round"), "--out",
                          str(out)], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    got = json.loads(out.read_text())[str(tmp_path / "round")]
    assert got["successful"] == {"episodes": 1, "mean_length": 6.0,
                                 "arm_gap_by_third": [0.3, 0.3, 0.3]}
    assert got["failed"]["arm_gap_by_third"] == [0.0, 0.0, 0.3]
    res = subprocess.run([sys.executable, str(script), str(tmp_path / "nowhere")],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert res.returncode == 2 and "nowhere" in res.stderr


def test_planner_mpo_gap_names_a_checkpoint_without_a_planner(tmp_path):
    from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
    from dart_drake.rl.loop import save_untrained

    ckpt = save_untrained(load_train_config(filename=str(DEFAULT_TRAIN_CONFIG)),
                          tmp_path / "no_planner.pt")
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "diagnostics" /
                                              "planner_mpo_gap.py"), "--a", str(ckpt),
                          "--b", str(ckpt)], capture_output=True, text=True, timeout=300,
                         cwd=ROOT)
    assert res.returncode == 2 and "no contact planner in" in res.stderr
    assert "no_planner.pt" in res.stderr


def _mpo_gap(a: str, b: str) -> dict:
    import json

    lap = ROOT / "results" / "train" / "dart_bootstrap_laptop"
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "diagnostics" /
                                              "planner_mpo_gap.py"),
                          "--a", str(lap / a / "bc_policy.pt"),
                          "--b", str(lap / b / "bc_policy.pt"),
                          "--instances", "1"], capture_output=True, text=True, timeout=300,
                         cwd=ROOT)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def test_planner_mpo_gap_is_zero_for_one_planner_twice_and_not_for_two():
    """The committed Laptop BCs at 40000 and 80000 updates share their planner weights;
    the seed-1 BC's planner, pretrained on demos collected again, does not."""
    out = _mpo_gap("part_more_long", "part_more_long2")
    (frame,) = out["frames"]
    assert frame["instance"] == "laptop/seen/000" and frame["seed"] == 2_000_000_000
    assert frame["gap_m"] == 0.0 and out["max_gap_m"] == 0.0
    assert 0.3 < abs(frame["mpo_a"][0]) < 2.0  # a point in front of the robot, in metres
    (other,) = _mpo_gap("part_more_long", "part_more_long_seed1")["frames"]
    assert other["mpo_a"] == frame["mpo_a"] and other["gap_m"] > 0.01  # centimetres apart


def test_weights_diff_finds_the_changed_module(tmp_path):
    import json

    import torch

    from dart_drake.rl.loop import CKPT_FORMAT

    a = {"actor.w": torch.zeros(2, 3), "encoder.w": torch.ones(4), "critic.b": torch.zeros(1)}
    b = {k: v.clone() for k, v in a.items()}
    b["encoder.w"][2] += 0.25
    for name, mods in (("a.pt", a), ("b.pt", b)):
        torch.save({"format": CKPT_FORMAT, "agent": {"modules": mods}}, tmp_path / name)
    script = ROOT / "scripts" / "diagnostics" / "weights_diff.py"
    res = subprocess.run([sys.executable, str(script), str(tmp_path / "a.pt"),
                          str(tmp_path / "b.pt")], capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    rows = {r["module"]: r for r in map(json.loads, res.stdout.splitlines())}
    assert rows["actor"]["max_abs_diff"] == 0.0 and rows["critic"]["max_abs_diff"] == 0.0
    assert rows["encoder"] == {"module": "encoder", "tensors": 1, "max_abs_diff": 0.25}
    b["actor.w"] = torch.zeros(3, 2)
    torch.save({"format": CKPT_FORMAT, "agent": {"modules": b}}, tmp_path / "b.pt")
    res = subprocess.run([sys.executable, str(script), str(tmp_path / "a.pt"),
                          str(tmp_path / "b.pt")], capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert res.returncode != 0 and "actor.w" in res.stderr
