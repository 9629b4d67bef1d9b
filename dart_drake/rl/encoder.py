"""Observation encoder: the env's observation dict (batched) -> ǒ = (o_pn, φ_θ, o_MP, s_prop).

Two stages, so that the expensive part runs once per observation:

* :meth:`ObservationEncoder.compact` (no grad, at collection time) turns the env's numpy
  dict into the *stored form*: ``pn_feat`` float16 (B, 256) — the frozen PointNet's
  feature (default) — or ``xyz`` float16 (B, N, C) when the PointNet is fine-tuned; plus
  ``ltl_tokens`` int16, ``mpo`` float32 (B, 3), ``proprio`` float32 (B, P). The replay
  buffer keeps this form.
* :meth:`ObservationEncoder.forward` (with grad) turns a stored-form batch of tensors into
  ǒ (B, obs_dim): [o_pn | φ_θ | o_MP | s_prop].

The PointNet's input is xyz (+ with ``observed_flag`` a 0/1 column: 1 for the camera's
first ``num_camera_points`` rows, 0 for imagined finger points). Column 3 of the env's
``point_cloud`` (the simulator's ground-truth class label) is **never** read: labels are
for pretraining and evaluation only.

φ_θ is the Transformer LTL encoder on the tokens of the *remaining* formula, trained by
the actor's and the critic's gradients. It runs once per *distinct* token row of a batch
(the progression closure of an instruction set is small) and is scattered back.
``ltl="zero"`` replaces φ_θ by zeros of the same size (the "LTL input zeroed" control).

``part_feature`` adds ``part`` float32 (B, 8) to the stored form and to the end of ǒ: the
points the segmentation checkpoint's head labels functional or object, relative to the palm
(:mod:`dart_drake.rl.part_feature`); one PointNet pass gives the feature and the labels.

Departure from DexArt (which fine-tunes its PointNet during RL): the default is the
frozen pretrained PointNet, because fine-tuning costs ~0.9 s per batch-256 update on this
CPU (issue 13); ``finetune_pointnet: true`` is a working switch.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from dart_drake.nn.checkpoint import load_pretrained_encoder, read_checkpoint
from dart_drake.nn.ltl_seq import TransformerLtlConfig, TransformerLtlEncoder
from dart_drake.rl.config import DEFAULT_POINTNET, LTL_MODES, EncoderConfig
from dart_drake.rl.part_feature import (
    PART_FEATURE_DIM,
    load_segmentation_head,
    part_features,
    predicted_classes,
)

__all__ = ["DEFAULT_POINTNET", "LTL_MODES", "EncoderConfig", "ObservationEncoder", "to_tensors"]


class ObservationEncoder(nn.Module):
    """See the module docstring. ``obs_dim`` is the length of ǒ."""

    def __init__(self, config: EncoderConfig) -> None:
        super().__init__()
        self.config = c = config
        if c.vocab_size == 0:
            raise ValueError("EncoderConfig.vocab_size is 0: fill it in (len(ltl_vocabulary()))"
                             " before building the encoder")
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(c.seed)
            self.pointnet = None
            if c.has_pointnet:
                freeze = not c.trains_pointnet
                self.pointnet = load_pretrained_encoder(
                    resolve_checkpoint(c.pointnet), size=c.pointnet_size,
                    in_channels=4 if c.observed_flag else 3, seed=c.seed, freeze=freeze)
            self.ltl = TransformerLtlEncoder(TransformerLtlConfig(
                vocab_size=c.vocab_size, d_model=c.ltl_d_model, nhead=c.ltl_nhead,
                num_layers=c.ltl_layers, dim_feedforward=c.ltl_ff, out_dim=c.ltl_out))
        if c.ltl == "zero":
            self.ltl.requires_grad_(False)
        self.seg_head = None
        if c.part_feature:
            self.seg_head = load_segmentation_head(read_checkpoint(resolve_checkpoint(
                c.pointnet)))
        self.pn_dim = 256 if self.pointnet is not None else 0
        self.part_dim = PART_FEATURE_DIM if c.part_feature else 0
        self.obs_dim = (self.pn_dim + c.ltl_out + (3 if c.use_mpo else 0) + c.proprio_dim
                        + self.part_dim)

    # ---- collection side (numpy in, stored form out) --------------------------------
    def pointnet_input(self, point_cloud: np.ndarray) -> np.ndarray:
        """(B, N, 4) env cloud -> (B, N, 3|4) float32: xyz (+ observed flag); no labels."""
        pc = np.asarray(point_cloud, np.float32)
        if pc.ndim != 3 or pc.shape[-1] < 3:
            raise ValueError(f"point_cloud must be (B, N, >=3), got shape {pc.shape}")
        xyz = pc[..., :3]
        if not self.config.observed_flag:
            return np.ascontiguousarray(xyz)
        flag = np.zeros(pc.shape[:2] + (1,), np.float32)
        flag[:, : self.config.num_camera_points] = 1.0
        return np.concatenate([xyz, flag], axis=-1)

    @torch.no_grad()
    def compact(self, obs: dict) -> dict[str, np.ndarray]:
        """Batched env observation dict -> the stored form (module docstring)."""
        c = self.config
        prop = np.asarray(obs["proprioception"], np.float32)
        if prop.ndim != 2 or prop.shape[1] != c.proprio_dim:
            raise ValueError(f"proprioception must be (B, {c.proprio_dim}), got {prop.shape}")
        out = {"ltl_tokens": np.asarray(obs["ltl_tokens"]).astype(np.int16),
               "proprio": prop}
        if c.use_mpo:
            out["mpo"] = np.asarray(obs["mpo"], np.float32).reshape(len(prop), 3)
        if self.pointnet is not None:
            pts = self.pointnet_input(obs["point_cloud"])
            if c.trains_pointnet:
                out["xyz"] = pts.astype(np.float16)
            else:
                dev = self._device()
                local, feat = self.pointnet.forward_local(torch.from_numpy(pts).to(dev))
                out["pn_feat"] = feat.cpu().numpy().astype(np.float16)
                if self.seg_head is not None:
                    out["part"] = part_features(
                        pts[..., :3], predicted_classes(self.seg_head, local, feat), prop,
                        c.num_camera_points)
        return out

    def stored_specs(self, ltl_len: int, num_points: int) -> dict[str, tuple[tuple, np.dtype]]:
        """name -> (per-item shape, dtype) of the stored form (for the replay buffer)."""
        c = self.config
        specs = {"ltl_tokens": ((ltl_len,), np.dtype(np.int16)),
                 "proprio": ((c.proprio_dim,), np.dtype(np.float32))}
        if c.use_mpo:
            specs["mpo"] = ((3,), np.dtype(np.float32))
        if self.pointnet is not None:
            if c.trains_pointnet:
                specs["xyz"] = ((num_points, 4 if c.observed_flag else 3),
                                np.dtype(np.float16))
            else:
                specs["pn_feat"] = ((256,), np.dtype(np.float16))
        if c.part_feature:
            specs["part"] = ((PART_FEATURE_DIM,), np.dtype(np.float32))
        return specs

    # ---- learner side (tensors of the stored form -> ǒ) -----------------------------
    def encode_ltl(self, tokens: torch.Tensor) -> torch.Tensor:
        """φ_θ (B, ltl_out), the Transformer run once per distinct token row."""
        tokens = tokens.long()
        if self.config.ltl == "zero":
            return torch.zeros(tokens.shape[0], self.config.ltl_out, device=tokens.device)
        uniq, inverse = torch.unique(tokens, dim=0, return_inverse=True)
        return self.ltl(uniq)[inverse]

    def forward(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        parts = []
        if self.pointnet is not None:
            if "xyz" in batch:
                parts.append(self.pointnet(batch["xyz"].float()))
            else:
                parts.append(batch["pn_feat"].float())
        parts.append(self.encode_ltl(batch["ltl_tokens"]))
        if self.config.use_mpo:
            parts.append(batch["mpo"].float())
        prop = batch["proprio"].float()
        if not self.config.time_input:
            prop = torch.cat([prop[:, :-1], torch.zeros_like(prop[:, -1:])], dim=-1)
        parts.append(prop)
        if self.seg_head is not None:
            parts.append(batch["part"].float())
        return torch.cat(parts, dim=-1)

    def trainable_parameters(self) -> list[nn.Parameter]:
        return [p for p in self.parameters() if p.requires_grad]

    def _device(self) -> torch.device:
        return next(self.parameters()).device


def resolve_checkpoint(path: str) -> str:
    """``none`` as is; a relative path that does not exist from the working directory is
    taken from the repository root (where ``results/`` lives)."""
    if str(path).lower() == "none" or Path(path).is_absolute() or Path(path).exists():
        return path
    candidate = Path(__file__).resolve().parents[2] / path
    if not candidate.exists():
        raise FileNotFoundError(f"PointNet checkpoint {path!r} not found (nor {candidate})")
    return str(candidate)


def to_tensors(stored: dict[str, np.ndarray], device: str | torch.device = "cpu"
               ) -> dict[str, torch.Tensor]:
    """Stored-form numpy dict -> tensors (float16 stays float16; forward upcasts)."""
    return {k: torch.from_numpy(np.ascontiguousarray(v)).to(device) for k, v in stored.items()}
