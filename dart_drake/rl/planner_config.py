"""The contact planner's settings (:class:`PlannerConfig`) and the choices they name.

Kept apart from :mod:`dart_drake.rl.planner` (the planner itself, which needs torch) so
that configs load and validate without torch; the settings are explained in that
module's docstring.
"""

from dataclasses import dataclass

import numpy as np

CANDIDATES = ("functional", "object")
CP_LOSSES = ("expected", "soft_mpo")
#: DGT frames: ``world`` the contacts where they were (the paper's DGT^i(s_eff)); ``part``
#: moved with the part back to its first-frame pose (dart_drake.tasks.contacts)
DGT_FRAMES = ("world", "part")
#: PointNet++ backbones of the ActionabilityNet: ``ssg`` the default of
#: dart_drake.nn.pointnet2; ``ssg_small`` half the centres and widths (tests, CPU).
BACKBONES: dict[str, dict] = {
    "ssg": {},
    "ssg_small": {"sa": ((64, 0.05, 16, (32, 32, 64)), (16, 0.15, 16, (64, 64, 128)),
                         (None, 0.0, 0, (128, 128))),
                  "fp": ((128, 128), (128, 64), (64, 64))},
}


@dataclass
class PlannerConfig:
    """Contact planner settings (see the module docstring).

    No reference values exist for these (the paper gives none): top_k 10 of 256 points
    averages a ~4 % patch of the object. ``backbone="ssg_small"``: on the synthetic
    plate task of tests/rl/test_planner.py (6 examples, 60 steps, batch 6 x 128 points,
    one thread of the shared 2-core machine) it took 6.3 s against 22.7 s for ``"ssg"``
    and reached the same top-K error on held-out clouds (1.39 vs 1.36 cm).
    ``temperature`` 0.1 (on logits) and ``cp_loss="soft_mpo"``: the fastest of
    {soft_mpo, expected} x {1.0, 0.1} there (1.8 cm after 20 steps).
    ``dgt_frame``: ``world`` (the paper's DGT, the default) or ``part`` (``DGT_FRAMES``).
    """

    top_k: int = 10
    num_points: int = 256
    min_points: int = 32
    use_gt_labels: bool = False
    segmenter: str = "default"
    part_flag: bool = True
    candidates: str = "functional"
    dgt_frame: str = "world"
    window: int = 20
    min_episodes: int = 10
    threshold: float = 0.3
    update_every: int = 10
    lr: float = 1e-3
    steps: int = 20
    batch_size: int = 16
    temperature: float = 0.1
    cp_loss: str = "soft_mpo"
    backbone: str = "ssg_small"
    max_examples: int = 20
    seed: int = 0
    device: str = "cpu"

    def __post_init__(self) -> None:
        for name in ("top_k", "num_points", "min_points", "window", "min_episodes",
                     "update_every", "steps", "batch_size", "max_examples"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"PlannerConfig.{name} must be a positive int, got {v!r}")
        if self.top_k > self.num_points:
            raise ValueError(f"PlannerConfig.top_k must be <= num_points "
                             f"({self.num_points}), got {self.top_k!r}")
        if self.min_points < self.top_k:
            raise ValueError(f"PlannerConfig.min_points must be >= top_k ({self.top_k}), "
                             f"got {self.min_points!r}")
        if self.min_episodes > self.window:
            raise ValueError(f"PlannerConfig.min_episodes must be <= window "
                             f"({self.window}), got {self.min_episodes!r}")
        if not 0.0 <= self.threshold <= 1.0:
            raise ValueError(f"PlannerConfig.threshold must be in [0, 1], "
                             f"got {self.threshold!r}")
        for name in ("lr", "temperature"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and np.isfinite(v) and v > 0):
                raise ValueError(f"PlannerConfig.{name} must be finite and > 0, got {v!r}")
        for name, choices in (("candidates", list(CANDIDATES)), ("dgt_frame", list(DGT_FRAMES)),
                              ("cp_loss", list(CP_LOSSES)), ("backbone", sorted(BACKBONES))):
            v = getattr(self, name)
            if v not in choices:
                raise ValueError(f"PlannerConfig.{name} must be one of {choices}, got {v!r}")
        if self.device != "cpu" and not str(self.device).startswith("cuda"):
            raise ValueError(f"PlannerConfig.device must be cpu or cuda[:i], "
                             f"got {self.device!r}")
        if not self.use_gt_labels and not self.segmenter:
            raise ValueError("PlannerConfig.segmenter must name a segmentation checkpoint "
                             "unless use_gt_labels")
