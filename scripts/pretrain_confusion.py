#!/usr/bin/env python
"""Per-family confusion matrices and per-instance functional IoU of a segmentation
checkpoint on one split of a pretraining data set (dart_drake/eval/pretrain_confusion.py);
writes JSON (default: confusion_<split>.json next to the checkpoint, as committed in
results/pretrain/segmentation/confusion_test.json).

    python scripts/pretrain_confusion.py --data /tmp/pt_data/real \\
        [--checkpoint results/pretrain/segmentation/best.pt --split test --out FILE]
    python scripts/pretrain_confusion.py --test      # smoke: synthetic frames, seconds
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import torch

from dart_drake.eval.pretrain_confusion import checkpoint_confusion
from dart_drake.nn.pretrain_data import CLASSES, SPLITS, write_manifest, write_shard

ROOT = Path(__file__).resolve().parents[1]
CHECKPOINT = ROOT / "results" / "pretrain" / "segmentation" / "best.pt"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", default=None,
                   help="pretraining data set folder with manifest.json "
                   "(scripts/make_pretrain_data.py; required unless --test)")
    p.add_argument("--checkpoint", default=str(CHECKPOINT),
                   help="segmentation checkpoint of scripts/pretrain_pointnet.py (default: "
                   "the committed results/pretrain/segmentation/best.pt)")
    p.add_argument("--split", default="test", choices=SPLITS,
                   help="data split to evaluate (default test: the unseen instances)")
    p.add_argument("--out", default=None,
                   help="output JSON (default: confusion_<split>.json next to the "
                   "checkpoint; with --test a temporary file)")
    p.add_argument("--test", action="store_true",
                   help="smoke mode: the checkpoint on a small synthetic data set (2 "
                   "families, random points and labels) in a temporary folder; checks "
                   "that every point is counted once")
    return p


def _synthetic_data(root: Path, split: str, frames: int = 3, points: int = 128) -> int:
    """Two families x two instances of random frames; returns the points per family."""
    rng = np.random.default_rng(0)
    shards = []
    for fam in ("laptop", "faucet"):
        pts = rng.uniform(-0.3, 0.3, (2 * frames, points, 3)) + [0.75, 0.0, 0.2]
        labels = rng.integers(0, len(CLASSES), (2 * frames, points))
        inst = [f"{fam}/unseen/00{i // frames}" for i in range(2 * frames)]
        shards.append(write_shard(root, f"{split}_{fam}_000.npz", split, pts, labels,
                                  [fam] * (2 * frames), inst))
    write_manifest(root, shards, points, families=["laptop", "faucet"])
    return 2 * frames * points


def main(argv: list[str] | None = None) -> int:
    p = _parser()
    args = p.parse_args(argv)
    if not args.test and args.data is None:
        p.error("--data is required (or use --test)")
    torch.set_num_threads(1)
    tmp = None
    if args.test:
        tmp = tempfile.TemporaryDirectory(prefix="pretrain_confusion_test_")
        args.data = str(Path(tmp.name) / "data")
        per_family = _synthetic_data(Path(args.data), args.split)
        if args.out is None:
            args.out = str(Path(tmp.name) / "confusion.json")
    report = checkpoint_confusion(args.checkpoint, args.data, args.split)
    path = Path(args.out) if args.out else \
        Path(args.checkpoint).parent / f"confusion_{args.split}.json"
    path.write_text(json.dumps(report, indent=1) + "\n")
    print(path)
    if args.test:
        counts = {f: int(np.sum(d["confusion"])) for f, d in report["families"].items()}
        if counts != {"laptop": per_family, "faucet": per_family}:
            raise RuntimeError(f"--test: points counted {counts}, expected {per_family} "
                               "per family")
        print("test ok")
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
