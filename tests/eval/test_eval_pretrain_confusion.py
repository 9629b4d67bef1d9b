"""dart_drake/eval/pretrain_confusion.py and scripts/pretrain_confusion.py: confusion
matrices and functional IoU of a segmentation checkpoint."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from dart_drake.eval.pretrain_confusion import confusion_report
from dart_drake.nn.pretrain_data import CLASSES, PretrainDataset, write_manifest, write_shard

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "pretrain_confusion.py"


class _Oracle(torch.nn.Module):
    """Predicts a fixed class map: class 0 for the first ``k`` points, else 1."""

    def __init__(self, k: int) -> None:
        super().__init__()
        self.k = k

    def forward(self, points: torch.Tensor) -> torch.Tensor:
        logits = torch.zeros(*points.shape[:2], len(CLASSES))
        logits[:, :self.k, 0] = 1.0
        logits[:, self.k:, 1] = 1.0
        return logits


def test_confusion_and_functional_iou_by_hand(tmp_path):
    # one family, two instances, 2 frames of 4 points each
    labels = np.array([[0, 0, 1, 2], [0, 1, 1, 3], [1, 1, 1, 1], [0, 0, 0, 0]])
    pts = np.zeros((4, 4, 3))
    inst = ["box/unseen/000", "box/unseen/000", "box/unseen/001", "box/unseen/001"]
    shard = write_shard(tmp_path, "test_box_000.npz", "test", pts, labels, ["box"] * 4, inst)
    write_manifest(tmp_path, [shard], 4, families=["box"])
    report = confusion_report(_Oracle(2), PretrainDataset(tmp_path, "test"))
    cm = np.array(report["families"]["box"]["confusion"])
    # predictions: points 0-1 -> class 0, points 2-3 -> class 1
    want = np.zeros((4, 4), int)
    for row_l in labels:
        for j, t in enumerate(row_l):
            want[t, 0 if j < 2 else 1] += 1
    np.testing.assert_array_equal(cm, want)
    i0, i1 = (report["families"]["box"]["instances"][f"box/unseen/00{i}"] for i in (0, 1))
    assert i0["functional_iou"] == pytest.approx(3 / 4)  # true {0,1},{0}; predicted {0,1}x2
    assert i0["functional_points_per_frame"] == pytest.approx(3 / 2)
    assert i1["functional_iou"] == pytest.approx(2 / 6)  # true: frame 2's 4; predicted 2x2
    assert i1["functional_points_per_frame"] == pytest.approx(4 / 2)
    assert report["classes"] == list(CLASSES) and report["split"] == "test"


def test_script_test_mode_and_help():
    r = subprocess.run([sys.executable, str(SCRIPT), "--test"], capture_output=True,
                       text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.rstrip().endswith("test ok")
    r = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True,
                       text=True, timeout=120, check=True)
    for flag in ("--data", "--checkpoint", "--split", "--out", "--test"):
        assert flag in r.stdout
    r = subprocess.run([sys.executable, str(SCRIPT)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2 and "--data" in r.stderr


def test_committed_confusion_file_matches_its_classes():
    committed = json.loads((ROOT / "results" / "pretrain" / "segmentation" /
                            "confusion_test.json").read_text())
    assert committed["classes"] == list(CLASSES)
    for fam in committed["families"].values():
        assert np.array(fam["confusion"]).shape == (len(CLASSES), len(CLASSES))
