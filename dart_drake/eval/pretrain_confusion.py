"""Per-family confusion matrices and per-instance functional IoU of a segmentation
checkpoint on one split of a pretraining data set (results/pretrain.md).

:func:`confusion_report` runs the segmenter of a ``scripts/pretrain_pointnet.py
--method segmentation`` checkpoint on every frame of the split and returns, per family,
the confusion matrix (rows: true class, columns: predicted class, in the order of
:data:`dart_drake.nn.pretrain_data.CLASSES`) and, per instance, the functional-part IoU
and the share of functional points per frame. Uses torch (not Drake-facing).

CLI: ``scripts/pretrain_confusion.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from dart_drake.nn.pretrain import PretrainConfig, build_model
from dart_drake.nn.pretrain_data import CLASSES, PretrainDataset

#: Frames per forward pass.
BATCH = 256


def load_segmenter(checkpoint: str | Path, num_points: int) -> torch.nn.Module:
    """The segmentation model of ``checkpoint`` (``{"config", "model"}``), in eval mode."""
    ck = torch.load(checkpoint, weights_only=True, map_location="cpu")
    method = ck["config"].get("method", "segmentation")
    if method != "segmentation":
        raise ValueError(f"checkpoint {str(checkpoint)!r} is a {method!r} model, not a "
                         "segmentation one")
    model = build_model(PretrainConfig(method="segmentation", encoder=ck["config"]["encoder"]),
                        num_points)
    model.load_state_dict(ck["model"])
    return model.eval()


def predict(model: torch.nn.Module, points: torch.Tensor) -> torch.Tensor:
    """Class id per point, (n, P), in batches of :data:`BATCH` frames."""
    with torch.no_grad():
        return torch.cat([model(points[i:i + BATCH]).argmax(-1)
                          for i in range(0, len(points), BATCH)])


def confusion_report(model: torch.nn.Module, dataset: PretrainDataset) -> dict:
    """Confusion matrix per family and functional IoU per instance of ``dataset``."""
    pts, lab, fam = dataset.tensors()
    pred = predict(model, pts).numpy()
    lab, fam = lab.numpy(), fam.numpy()
    k = len(CLASSES)
    out: dict = {"split": dataset.split, "rows": "true class", "cols": "predicted class",
                 "classes": list(CLASSES), "families": {}}
    for f, name in enumerate(dataset.family_names):
        sel = fam == f
        if not sel.any():
            continue
        cm = np.zeros((k, k), np.int64)
        np.add.at(cm, (lab[sel].ravel(), pred[sel].ravel()), 1)
        per_inst = {}
        for iid in sorted(set(dataset.instance_id[sel])):
            s = sel & (dataset.instance_id == iid)
            t, q = lab[s] == 0, pred[s] == 0
            per_inst[iid] = {"functional_iou": float((t & q).sum() / max((t | q).sum(), 1)),
                             "functional_points_per_frame": float(t.sum() / s.sum())}
        out["families"][name] = {"confusion": cm.tolist(), "instances": per_inst}
    return out


def checkpoint_confusion(checkpoint: str | Path, data: str | Path, split: str = "test"
                         ) -> dict:
    """:func:`confusion_report` of ``checkpoint`` on ``split`` of the data set ``data``,
    with the checkpoint's path recorded under ``"checkpoint"``."""
    dataset = PretrainDataset(data, split)
    model = load_segmenter(checkpoint, dataset.points.shape[1])
    return {"checkpoint": str(checkpoint), **confusion_report(model, dataset)}
