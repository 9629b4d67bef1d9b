"""dart_drake/eval/reward_stages.py and scripts/oracle_reward_stages.py: the oracle's
reward-stage profile."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from dart_drake.envs import make_env
from dart_drake.eval.reward_stages import stage_profile

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "oracle_reward_stages.py"


def test_profile_reproduces_the_committed_row():
    """The committed results/oracle_reward_stages.json row of dispenser seed 0 (the
    shortest episode) comes out again, number for number."""
    committed = json.loads((ROOT / "results" / "oracle_reward_stages.json").read_text())
    (want,) = [r for r in committed["episodes"] if r["family"] == "dispenser"
               and r["seed"] == 0]
    env = make_env("dispenser")
    try:
        got = stage_profile(env, "dispenser/seen/000", 0)
    finally:
        env.close()
    assert {"family": "dispenser", **got} == want
    assert sum(got["steps_per_stage"].values()) == got["steps"]


def test_script_test_mode_and_help():
    r = subprocess.run([sys.executable, str(SCRIPT), "--test"], capture_output=True,
                       text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "laptop seed 0: stages" in r.stdout and r.stdout.rstrip().endswith("test ok")
    r = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True,
                       text=True, timeout=120, cwd=ROOT, check=True)
    for flag in ("--families", "--seeds", "--out", "--test"):
        assert flag in r.stdout
    r = subprocess.run([sys.executable, str(SCRIPT), "--families", "sofa"],
                       capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 2 and "sofa" in r.stderr
