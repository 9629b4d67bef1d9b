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
