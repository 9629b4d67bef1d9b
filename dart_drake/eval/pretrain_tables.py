"""Markdown tables of a pretraining results folder (results/pretrain.md's tables).

The folder holds ``capture_stats.json`` (``scripts/make_pretrain_data.py``) and one
``<method>/metrics.json`` per pretraining method (``scripts/pretrain_pointnet.py``:
segmentation, reconstruction, simsiam); :func:`render_tables` turns whichever of them
exist into the Markdown sections of results/pretrain.md. Class names are
:data:`dart_drake.nn.pretrain_data.CLASSES`.

CLI: ``scripts/pretrain_tables.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

from dart_drake.nn.pretrain_data import CLASSES, SPLITS

METHODS = ("segmentation", "reconstruction", "simsiam")


def data_table(stats: dict) -> str:
    """Per split and family: episodes, frames, capture time, class shares of the points
    and the fraction of frames with the hand in view."""
    rows = ["| split | family | episodes | frames | s / episode | "
            + " | ".join(CLASSES) + " | frames with hand |",
            "|---|---|---|---|---|" + "---|" * len(CLASSES) + "---|"]
    for split in SPLITS:
        for fam, d in stats["per_split"].get(split, {}).items():
            tot = sum(d["class_points"])
            share = " | ".join(f"{c / tot:.3f}" for c in d["class_points"])
            rows.append(f"| {split} | {fam} | {d['episodes']} | {d['frames']} | "
                        f"{d['seconds'] / d['episodes']:.2f} | {share} | "
                        f"{d['frames_with_hand'] / d['frames']:.2f} |")
    return "\n".join(rows)


def segmentation_table(m: dict) -> str:
    """Per unseen family and pooled: frames, accuracy, IoU per class and mean IoU."""
    t = m["test"]
    rows = ["| family (unseen) | frames | accuracy | "
            + " | ".join(f"IoU {c}" for c in CLASSES) + " | mean IoU |",
            "|---|---|---|" + "---|" * len(CLASSES) + "---|"]
    for fam, d in t["per_family"].items():
        iou = " | ".join(f"{d['iou'][c]:.3f}" for c in CLASSES)
        rows.append(f"| {fam} | {d['num_frames']} | {d['accuracy']:.3f} | {iou} | "
                    f"{d['mean_iou']:.3f} |")
    iou = " | ".join(f"**{t['iou'][c]:.3f}**" for c in CLASSES)
    rows.append(f"| **all** | {m['data']['frames']['test']} | **{t['accuracy']:.3f}** | {iou} "
                f"| **{t['mean_iou']:.3f}** |")
    return "\n".join(rows)


def reconstruction_table(m: dict) -> str:
    """Per unseen family and pooled: the symmetric squared Chamfer distance."""
    t = m["test"]
    rows = ["| family (unseen) | frames | Chamfer (m², symmetric squared) |", "|---|---|---|"]
    for fam, d in t["per_family"].items():
        rows.append(f"| {fam} | {d['num_frames']} | {d['loss']:.5f} |")
    rows.append(f"| **all** | {m['data']['frames']['test']} | **{t['chamfer']:.5f}** |")
    return "\n".join(rows)


def history_line(m: dict, key: str | None = None) -> str:
    """The validation ``key`` (default: the loss) per epoch, comma-separated."""
    vals = [h["val"][key] if key else h["val"]["loss"] for h in m["history"]]
    return ", ".join(f"{v:.4f}" for v in vals)


def method_section(method: str, m: dict) -> str:
    """The section of one method's ``metrics.json``: its table and per-epoch curves."""
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    out = [f"## {method} (best epoch {m['best_epoch']}, {m['time_s']:.0f} s)\n"]
    if method == "segmentation":
        out += [segmentation_table(m) + "\n",
                "val mean IoU per epoch: " + history_line(m, "mean_iou") + "\n"]
    elif method == "reconstruction":
        out += [reconstruction_table(m) + "\n",
                "val Chamfer per epoch: " + history_line(m) + "\n"]
    else:
        t = m["test"]
        out += [f"test loss {t['loss']:.4f}, z_std {t['z_std']:.4f} (collapse-free "
                f"reference 1/sqrt(256) = {t['z_std_collapse_free']:.4f})\n",
                "train loss per epoch: " + ", ".join(f"{h['train_loss']:.4f}"
                                                     for h in m["history"]),
                "val loss per epoch: " + history_line(m) + "\n"]
    return "\n".join(out)


def render_tables(results_dir: str | Path) -> str:
    """Every section whose input file exists under ``results_dir`` (``## Data`` from
    ``capture_stats.json``, then one per method), as Markdown; '' when none does."""
    root = Path(results_dir)
    if not root.is_dir():
        raise FileNotFoundError(f"results_dir {str(root)!r} is not a directory")
    parts = []
    stats = root / "capture_stats.json"
    if stats.is_file():
        parts.append("## Data\n\n" + data_table(json.loads(stats.read_text())) + "\n")
    for method in METHODS:
        path = root / method / "metrics.json"
        if path.is_file():
            parts.append(method_section(method, json.loads(path.read_text())))
    return "\n".join(parts)
