"""A part-centred observation feature from the pretrained segmentation PointNet.

The frozen global PointNet feature locates the functional part only coarsely (a linear
probe recovers the part's centroid to ~6 cm on Box and Trashcan; results/bootstrap.md),
while the lid tasks need the palm within centimetres of the lid's edge. This feature
hands the policy the part's position *relative to the palm* directly. It uses only what
the policy sees: the segmentation checkpoint's own head labels the camera points (the
simulator's label column is never read), and the palm pose comes from proprioception.

Layout (``PART_FEATURE_DIM`` = 8; lengths in decimetres, ``SCALE`` = 10 per metre, so
that centimetre offsets are 0.1-sized inputs; "object points": the camera points the
head labels functional or the object's rest, since it often labels a closed lid as the
rest):

====  ==========================================================================
0     share of the camera points labelled functional
1:4   the per-axis median of their offsets from the palm centre in the palm frame
      (zeros when none is labelled functional; robust to stray labels)
4:7   the mean of the ``NEAR`` object points nearest the palm centre, minus the
      palm centre, in the palm frame: the surface the hand is about to touch
7     the distance from the palm centre to the nearest object point
====  ==========================================================================

With no object point the feature is all zeros. Imagined finger points (rows after
``num_camera_points``) are never counted.
"""

from __future__ import annotations

import numpy as np
import torch

from dart_drake.nn.pointnet import SegmentationHead

PART_FEATURE_DIM = 8
SCALE = 10.0
NEAR = 16
FUNCTIONAL, OBJECT = 0, 1  # point-cloud classes (dart_drake.systems.labels)
#: proprioception slices (systems/observation.py): palm centre, R_BasePalm's columns 0, 1
PALM_POS, PALM_C0, PALM_C1 = slice(30, 33), slice(33, 36), slice(36, 39)


def load_segmentation_head(ckpt: dict) -> SegmentationHead:
    """The frozen per-point head of a segmentation checkpoint (``read_checkpoint``)."""
    if ckpt.get("method") != "segmentation":
        raise ValueError(f"encoder.part_feature needs a segmentation checkpoint, got "
                         f"method {ckpt.get('method')!r}")
    state = {k[len("head."):]: v for k, v in ckpt["model"].items() if k.startswith("head.")}
    feat_dim = state["mlp.0.weight"].shape[1] // 2
    head = SegmentationHead(feat_dim, state["mlp.2.weight"].shape[0],
                            state["mlp.0.weight"].shape[0])
    head.load_state_dict(state)
    head.requires_grad_(False)
    return head.eval()


def palm_frames(proprio: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(B, 46) proprioception -> palm centres (B, 3) and R_BasePalm (B, 3, 3)."""
    c0, c1 = proprio[:, PALM_C0], proprio[:, PALM_C1]
    R = np.stack([c0, c1, np.cross(c0, c1)], axis=-1)
    return proprio[:, PALM_POS], R


def part_features(xyz: np.ndarray, classes: np.ndarray, proprio: np.ndarray,
                  num_camera_points: int) -> np.ndarray:
    """The (B, 8) feature of the module docstring.

    ``xyz`` (B, N, 3) points in the robot base frame; ``classes`` (B, N) int, the
    points' classes (0 functional, 1 the object's rest, 2 hand, 3 arm); ``proprio``
    (B, 46)."""
    xyz = np.asarray(xyz, np.float64)
    classes = np.asarray(classes)
    if xyz.ndim != 3 or xyz.shape[-1] != 3 or classes.shape != xyz.shape[:2]:
        raise ValueError(f"xyz must be (B, N, 3) and classes (B, N), got {xyz.shape} "
                         f"and {classes.shape}")
    n_cam = min(num_camera_points, xyz.shape[1])
    p, R = palm_frames(np.asarray(proprio, np.float64))
    out = np.zeros((len(xyz), PART_FEATURE_DIM), np.float32)
    for b in range(len(xyz)):
        cls = classes[b, :n_cam]
        obj = xyz[b, :n_cam][(cls == FUNCTIONAL) | (cls == OBJECT)] - p[b]
        if len(obj) == 0:
            continue
        func = xyz[b, :n_cam][cls == FUNCTIONAL] - p[b]
        if len(func):
            out[b, 0] = len(func) / n_cam
            out[b, 1:4] = SCALE * np.median(func @ R[b], axis=0)  # rows in the palm frame
        dist = np.linalg.norm(obj, axis=1)
        out[b, 4:7] = SCALE * (R[b].T @ obj[np.argsort(dist)[:NEAR]].mean(0))
        out[b, 7] = SCALE * dist.min()
    return out


@torch.no_grad()
def predicted_classes(head: SegmentationHead, local: torch.Tensor,
                      global_feat: torch.Tensor) -> np.ndarray:
    """(B, N) int: the class the head gives each point."""
    return head(local, global_feat).argmax(-1).cpu().numpy()
