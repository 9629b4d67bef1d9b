"""The affordance contact planner (paper Sec. III-D, Algorithm 1 line 15, Eq. CP_loss).

At the first frame of an episode the object's points go through
:class:`~dart_drake.nn.affordance.ActionabilityNet`; the mean of the ``top_k``
highest-scoring points is the max-affordance point observation (MPO, robot base frame,
the frame of the env's ``obs["mpo"]`` and of r_MPR). The object's points are the camera
points whose class is the functional part (0) or the rest of the object (1): by
default the classes the pretrained PointNet segmenter *predicts* from xyz alone
(``segmenter``: a checkpoint path, or ``"default"``: this checkout's
``results/pretrain/segmentation/best.pt``); ``use_gt_labels`` takes the simulator's labels instead
(column 3 of ``obs["point_cloud"]``), for evaluation and ablations.

Object cloud: the selected points are brought to ``num_points`` (farthest-point sampling
from index 0 when there are more, the points repeated in order when fewer; clouds with
fewer than ``min_points`` object points give no MPO). With ``part_flag`` each point
carries one input feature, 1 where its class is the functional part. ``candidates``
says where the MPO may come from: ``"functional"`` (the top-K is taken among the
functional-part points, falling back to the whole object when fewer than ``top_k`` are
predicted) or ``"object"``.

Learning (Eq. CP_loss): :meth:`ContactPlanner.record_episode` stores, per instance i,
the outcome of the episode in a window of ``window`` episodes (sr^i is their success
rate) and, for a successful episode with contacts, the example (object cloud of its first
frame, DGT = mean contact position of the end-effector on the functional part,
:mod:`dart_drake.tasks.contacts`). :meth:`ContactPlanner.maybe_update` runs ``steps`` Adam
steps once the rolling success rate of the last ``window`` episodes (all instances) is at
least ``threshold``, on

    L = Σ_e sr^{i(e)} ‖soft_mpo(CP(o_e)) − DGT_e‖₂ / Σ_e sr^{i(e)},

a batch of examples e drawn among the instances with sr^i > 0. Departures from the
printed equation, forced by its form: the top-K mean has no gradient w.r.t. the scores,
so the loss uses w = softmax(logits / ``temperature``) over the candidate points (the
head's pre-sigmoid output: the same order as the scores, without the sigmoid's
saturation), as the soft MPO ‖Σ_j w_j x_j − DGT‖ (``cp_loss="soft_mpo"``, the default)
or as the expected distance Σ_j w_j ‖x_j − DGT‖ (``"expected"``, an upper bound that
forces the weight itself onto the DGT), while the policy gets the top-K mean; and the
object pose is drawn anew every episode, so each example pairs the DGT with the cloud of
its own episode rather than one cloud per instance.
"""

from collections import deque
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np
import torch

from dart_drake.nn.affordance import ActionabilityNet, soft_mpo, top_k_mpo
from dart_drake.nn.checkpoint import read_checkpoint
from dart_drake.nn.pointnet import PointNetConfig, PointNetSegmenter
from dart_drake.nn.pointnet2 import PointNet2Config, farthest_point_sample
from dart_drake.rl.planner_config import BACKBONES, PlannerConfig

STATE_FORMAT = "dart_drake.planner/1"
FUNCTIONAL, OBJECT = 0, 1
#: the step-info key of each frame's contact sum (DartEnv)
DGT_SUM_KEYS = {"world": "functional_contact_sum_B", "part": "functional_contact_sum_B0"}
DEFAULT_SEGMENTER = str(Path(__file__).resolve().parents[2]
                        / "results" / "pretrain" / "segmentation" / "best.pt")


@dataclass
class ObjectCloud:
    """The planner's input for one frame: points (P, 3) float32 in the robot base frame,
    ``part`` (P,) bool (functional-part class), ``candidates`` (P,) bool (MPO support)."""

    points: np.ndarray
    part: np.ndarray
    candidates: np.ndarray


def _resample(n: int, m: int, xyz: np.ndarray) -> np.ndarray:
    """m indices into n points: FPS (start 0) when n > m, the points in order otherwise."""
    if n > m:
        return farthest_point_sample(torch.from_numpy(xyz)[None], m)[0].numpy()
    return np.resize(np.arange(n), m)


class ContactPlanner:
    """Object points → affordance map → MPO, and the success-weighted update."""

    def __init__(self, config: PlannerConfig | None = None) -> None:
        self.config = cfg = config or PlannerConfig()
        self.device = torch.device(cfg.device)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(cfg.seed)
            self.net = ActionabilityNet(PointNet2Config(in_channels=int(cfg.part_flag),
                                                        **BACKBONES[cfg.backbone]))
        self.net.to(self.device)
        self.optimizer = torch.optim.Adam(self.net.parameters(), lr=cfg.lr)
        self._generator = torch.Generator().manual_seed(cfg.seed)
        self._segmenter: PointNetSegmenter | None = None
        self._outcomes: dict[str, deque] = {}
        self._examples: dict[str, deque] = {}
        self._recent: deque = deque(maxlen=cfg.window)
        self._since_update = 0
        self.num_updates = 0

    # ---- perception ------------------------------------------------------------------
    def segmenter(self) -> PointNetSegmenter:
        """The frozen pretrained segmenter (loaded on first use)."""
        if self._segmenter is None:
            name = self.config.segmenter
            path = Path(DEFAULT_SEGMENTER if name == "default" else name)
            if not path.is_file():
                raise FileNotFoundError(f"segmentation checkpoint not found: {path}")
            ckpt = read_checkpoint(path)
            if ckpt.get("method") != "segmentation":
                raise ValueError(f"{path}: a {ckpt.get('method')!r} checkpoint, "
                                 "not a segmentation one")
            seg = PointNetSegmenter(PointNetConfig(**ckpt["encoder_config"]))
            seg.load_state_dict(ckpt["model"])
            seg.requires_grad_(False)
            self._segmenter = seg.eval().to(self.device)
        return self._segmenter

    def classes(self, xyz: np.ndarray, labels: np.ndarray | None = None) -> np.ndarray:
        """Per-point classes (N,): ``labels`` with ``use_gt_labels``, else predicted."""
        if self.config.use_gt_labels:
            if labels is None:
                raise ValueError("use_gt_labels needs the cloud's labels")
            return np.rint(np.asarray(labels, float)).astype(np.int64).reshape(-1)
        pts = torch.as_tensor(np.asarray(xyz, np.float32), device=self.device)[None]
        with torch.no_grad():
            return self.segmenter()(pts)[0].argmax(-1).cpu().numpy()

    def object_cloud(self, xyz: np.ndarray, labels: np.ndarray | None = None
                     ) -> ObjectCloud | None:
        """The object's points of one camera cloud xyz (N, 3); None when too few."""
        xyz = np.asarray(xyz, np.float32)
        if xyz.ndim != 2 or xyz.shape[1] != 3 or not np.all(np.isfinite(xyz)):
            raise ValueError(f"xyz must be a finite (N, 3) array, got shape {xyz.shape}")
        cls = self.classes(xyz, labels)
        keep = (cls == FUNCTIONAL) | (cls == OBJECT)
        if int(keep.sum()) < self.config.min_points:
            return None
        pts, part = xyz[keep], cls[keep] == FUNCTIONAL
        idx = _resample(len(pts), self.config.num_points, pts)
        pts, part = np.ascontiguousarray(pts[idx]), part[idx]
        return ObjectCloud(pts, part, self.candidates_of(part))

    def candidates_of(self, part: np.ndarray) -> np.ndarray:
        """The MPO's support among an object cloud's points (``candidates``)."""
        cand = part.copy() if self.config.candidates == "functional" else np.ones_like(part)
        return np.ones_like(part) if int(cand.sum()) < self.config.top_k else cand

    def remark(self, cloud: ObjectCloud | None) -> ObjectCloud | None:
        """``cloud`` with its candidates marked by this planner's ``candidates`` rule (a
        stored cloud may come from a planner with the other rule)."""
        if cloud is None:
            return None
        return ObjectCloud(cloud.points, cloud.part, self.candidates_of(cloud.part))

    def _tensors(self, clouds: list[ObjectCloud]):
        xyz = torch.as_tensor(np.stack([c.points for c in clouds]), device=self.device)
        part = torch.as_tensor(np.stack([c.part for c in clouds]), device=self.device)
        cand = torch.as_tensor(np.stack([c.candidates for c in clouds]), device=self.device)
        feats = part.unsqueeze(-1).float() if self.config.part_flag else None
        return xyz, feats, cand

    def logits(self, xyz: torch.Tensor, feats: torch.Tensor | None) -> torch.Tensor:
        """Pre-sigmoid actionability (B, P): the same order as the scores in (0, 1), but
        no ties and no vanishing gradient where the sigmoid saturates."""
        return self.net.head.mlp(self.net.backbone(xyz, feats)).squeeze(-1)

    def scores(self, cloud: ObjectCloud) -> np.ndarray:
        """The affordance map: actionability in (0, 1) of each point of ``cloud``."""
        xyz, feats, _ = self._tensors([cloud])
        self.net.eval()
        with torch.no_grad():
            return self.net(xyz, feats)[0].cpu().numpy()

    def mpo_of(self, cloud: ObjectCloud) -> np.ndarray:
        """Top-K MPO (3,) float64 of an :class:`ObjectCloud`."""
        xyz, feats, cand = self._tensors([cloud])
        self.net.eval()
        with torch.no_grad():
            logits = self.logits(xyz, feats)
            return top_k_mpo(xyz, logits, self.config.top_k, cand)[0].double().cpu().numpy()

    def mpo(self, xyz: np.ndarray, labels: np.ndarray | None = None) -> np.ndarray | None:
        """MPO (3,) of the camera cloud xyz (N, 3), robot base frame; None if no object."""
        cloud = self.object_cloud(xyz, labels)
        return None if cloud is None else self.mpo_of(cloud)

    def object_cloud_from_observation(self, obs: dict, num_camera_points: int = 512
                                      ) -> ObjectCloud | None:
        """:meth:`object_cloud` of an env observation (its first ``num_camera_points``
        rows of ``point_cloud`` are the camera points; the rest are imagined fingers)."""
        pc = np.asarray(obs["point_cloud"])
        if pc.ndim != 2 or pc.shape[1] != 4 or pc.shape[0] < num_camera_points:
            raise ValueError(f"obs['point_cloud'] must be (>= {num_camera_points}, 4), "
                             f"got {pc.shape}")
        cam = pc[:num_camera_points]
        return self.object_cloud(cam[:, :3], cam[:, 3])

    # ---- success records -------------------------------------------------------------
    def record_episode(self, instance_id: str, cloud: ObjectCloud | None,
                       contact_points: np.ndarray, success: bool) -> float | None:
        """Record one finished episode: its instance, the object cloud of its first frame
        (None when the planner had none), the end-effector's contact positions on the
        functional part over the episode (M, 3), robot base frame, and its success.
        Returns the distance (m) of the current MPO to the episode's DGT (None without
        cloud or contacts): ``planner/mpo_error``."""
        cfg = self.config
        pts = np.asarray(contact_points, float).reshape(-1, 3)
        if not np.all(np.isfinite(pts)):
            raise ValueError(f"contact_points of {instance_id!r} must be finite")
        success = bool(success)
        self._outcomes.setdefault(instance_id, deque(maxlen=cfg.window)).append(success)
        self._recent.append(success)
        self._since_update += 1
        if cloud is None or len(pts) == 0:
            return None
        dgt = pts.mean(axis=0)
        if success:
            self._examples.setdefault(instance_id, deque(maxlen=cfg.max_examples)).append(
                (cloud, dgt))
        return float(np.linalg.norm(self.mpo_of(cloud) - dgt))

    def success_rate(self, instance_id: str) -> float:
        """sr^i over the instance's last ``window`` episodes (0 when none)."""
        out = self._outcomes.get(instance_id)
        return float(np.mean(out)) if out else 0.0

    @property
    def rolling_success_rate(self) -> float:
        """Success rate of the last ``window`` episodes of every instance (0 when none)."""
        return float(np.mean(self._recent)) if self._recent else 0.0

    # ---- learning --------------------------------------------------------------------
    def _pool(self) -> list[tuple[ObjectCloud, np.ndarray, float]]:
        return [(c, d, self.success_rate(iid)) for iid, ex in self._examples.items()
                if self.success_rate(iid) > 0 for c, d in ex]

    def cp_loss(self, pool: list[tuple[ObjectCloud, np.ndarray, float]]) -> torch.Tensor:
        """Eq. CP_loss on examples (cloud, DGT, sr^i): Σ sr · d_e / Σ sr, with d_e
        ``"expected"``: Σ_j w_j ‖x_j − DGT‖ (w = softmax(scores / T) over the candidates),
        or ``"soft_mpo"``: ‖Σ_j w_j x_j − DGT‖."""
        xyz, feats, cand = self._tensors([c for c, _, _ in pool])
        dgt = torch.as_tensor(np.stack([d for _, d, _ in pool]), dtype=xyz.dtype,
                              device=self.device)
        w = torch.tensor([s for _, _, s in pool], dtype=xyz.dtype, device=self.device)
        logits = self.logits(xyz, feats)
        if self.config.cp_loss == "soft_mpo":
            d = (soft_mpo(xyz, logits, self.config.temperature, cand) - dgt).norm(dim=-1)
        else:
            z = (logits / self.config.temperature).masked_fill(~cand, float("-inf"))
            d = (z.softmax(dim=1) * (xyz - dgt.unsqueeze(1)).norm(dim=-1)).sum(dim=1)
        return (w * d).sum() / w.sum()

    def mpo_error(self) -> float | None:
        """sr-weighted mean distance (m) of the top-K MPO to the DGT over the examples."""
        pool = self._pool()
        if not pool:
            return None
        err = [s * np.linalg.norm(self.mpo_of(c) - d) for c, d, s in pool]
        return float(np.sum(err) / np.sum([s for _, _, s in pool]))

    def maybe_update(self) -> dict[str, float]:
        """Run :meth:`update` when due (≥ ``min_episodes`` recent episodes, rolling
        success ≥ ``threshold``, ≥ ``update_every`` episodes since the last update,
        examples with sr > 0); metrics ``planner/...`` either way."""
        cfg = self.config
        metrics = {"planner/rolling_success": self.rolling_success_rate,
                   "planner/num_examples": float(sum(len(e) for e in self._examples.values())),
                   "planner/updated": 0.0}
        due = (len(self._recent) >= cfg.min_episodes
               and self.rolling_success_rate >= cfg.threshold
               and self._since_update >= cfg.update_every and bool(self._pool()))
        if due:
            metrics.update(self.update())
        return metrics

    def update(self) -> dict[str, float]:
        """``steps`` Adam steps of the CP loss on batches of the weighted examples."""
        pool = self._pool()
        if not pool:
            raise RuntimeError("no example of an instance with a success rate > 0")
        self.net.train()
        losses = []
        for _ in range(self.config.steps):
            n = min(self.config.batch_size, len(pool))
            idx = torch.randperm(len(pool), generator=self._generator)[:n].tolist()
            loss = self.cp_loss([pool[i] for i in idx])
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.optimizer.step()
            losses.append(float(loss.detach()))
        self._since_update = 0
        self.num_updates += 1
        return {"planner/updated": 1.0, "planner/cp_loss_first": losses[0],
                "planner/cp_loss": losses[-1], "planner/mpo_error": self.mpo_error(),
                "planner/num_updates": float(self.num_updates)}

    # ---- checkpoints -----------------------------------------------------------------
    def state_dict(self) -> dict:
        """Networks, optimizer, sampler RNG, outcome windows and examples (tensors and
        plain Python only: loadable with ``torch.load(weights_only=True)``)."""
        def ex(c: ObjectCloud, d: np.ndarray) -> dict:
            return {"points": torch.from_numpy(c.points), "part": torch.from_numpy(c.part),
                    "candidates": torch.from_numpy(c.candidates),
                    "dgt": torch.from_numpy(np.asarray(d, np.float64))}
        return {"format": STATE_FORMAT, "config": asdict(self.config),
                "net": self.net.state_dict(), "optimizer": self.optimizer.state_dict(),
                "generator": self._generator.get_state(),
                "outcomes": {k: list(v) for k, v in self._outcomes.items()},
                "examples": {k: [ex(c, d) for c, d in v] for k, v in self._examples.items()},
                "recent": list(self._recent), "since_update": self._since_update,
                "num_updates": self.num_updates}

    def load_state_dict(self, state: dict) -> None:
        if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
            raise ValueError(f"not a {STATE_FORMAT} state dict")
        if bool(state["config"]["part_flag"]) != self.config.part_flag:
            raise ValueError(f"state has part_flag={state['config']['part_flag']!r}, this "
                             f"planner {self.config.part_flag!r}")
        cfg = self.config
        self.net.load_state_dict(state["net"])
        self.optimizer.load_state_dict(state["optimizer"])
        self._generator.set_state(state["generator"])
        self._outcomes = {k: deque(v, maxlen=cfg.window) for k, v in state["outcomes"].items()}
        self._examples = {k: deque(((ObjectCloud(e["points"].numpy(), e["part"].numpy(),
                                                 e["candidates"].numpy()), e["dgt"].numpy())
                                    for e in v), maxlen=cfg.max_examples)
                          for k, v in state["examples"].items()}
        self._recent = deque(state["recent"], maxlen=cfg.window)
        self._since_update = int(state["since_update"])
        self.num_updates = int(state["num_updates"])

    @classmethod
    def from_state_dict(cls, state: dict) -> "ContactPlanner":
        names = {f.name for f in fields(PlannerConfig)}
        planner = cls(PlannerConfig(**{k: v for k, v in state["config"].items()
                                       if k in names}))
        planner.load_state_dict(state)
        return planner

    def mpo_provider(self, num_camera_points: int = 512):
        """A picklable ``DartEnv.set_mpo_provider`` adapter with the current weights
        (:class:`dart_drake.rl.mpo_provider.PlannerMpoProvider`)."""
        from dart_drake.rl.mpo_provider import PlannerMpoProvider

        return PlannerMpoProvider(self.config, self.net.state_dict(), num_camera_points)


__all__ = ["DEFAULT_SEGMENTER", "DGT_SUM_KEYS", "ContactPlanner", "ObjectCloud"]
