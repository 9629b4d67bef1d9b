"""dart_drake/eval/pretrain_tables.py and scripts/pretrain_tables.py: results/pretrain.md's
tables from the committed metrics."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from dart_drake.eval.pretrain_tables import data_table, render_tables, segmentation_table
from dart_drake.nn.pretrain_data import CLASSES

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "results" / "pretrain"
SCRIPT = ROOT / "scripts" / "pretrain_tables.py"


def test_segmentation_table_holds_the_committed_numbers():
    m = json.loads((RESULTS / "segmentation" / "metrics.json").read_text())
    rows = segmentation_table(m).splitlines()
    assert rows[0].startswith("| family (unseen) | frames | accuracy | IoU functional |")
    assert len(rows) == 2 + len(m["test"]["per_family"]) + 1
    t = m["test"]
    assert rows[-1] == (f"| **all** | {m['data']['frames']['test']} | **{t['accuracy']:.3f}** | "
                        + " | ".join(f"**{t['iou'][c]:.3f}**" for c in CLASSES)
                        + f" | **{t['mean_iou']:.3f}** |")
    # results/pretrain.md quotes the pooled numbers
    assert f"mean IoU {t['mean_iou']:.3f}" in (ROOT / "results" / "pretrain.md").read_text()


def test_data_table_shares_sum_to_one():
    stats = json.loads((RESULTS / "capture_stats.json").read_text())
    for row in data_table(stats).splitlines()[2:]:
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[0] in ("train", "val", "test")
        assert sum(float(c) for c in cells[5:5 + len(CLASSES)]) == pytest.approx(1.0, abs=3e-3)


def test_render_tables_only_what_exists(tmp_path):
    assert render_tables(tmp_path) == ""
    (tmp_path / "capture_stats.json").write_text((RESULTS / "capture_stats.json").read_text())
    text = render_tables(tmp_path)
    assert text.startswith("## Data") and "## segmentation" not in text
    with pytest.raises(FileNotFoundError, match="nope"):
        render_tables(tmp_path / "nope")


def test_script_test_mode_and_help():
    r = subprocess.run([sys.executable, str(SCRIPT), "--test"], capture_output=True,
                       text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    for head in ("## Data", "## segmentation", "## reconstruction", "## simsiam"):
        assert head in r.stdout
    assert r.stdout.rstrip().endswith("test ok")
    r = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True,
                       text=True, timeout=120, check=True)
    assert "--results" in r.stdout and "--test" in r.stdout
    r = subprocess.run([sys.executable, str(SCRIPT), "--results", "/nonexistent/x"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "/nonexistent/x" in r.stderr
