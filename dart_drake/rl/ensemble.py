"""A policy ensemble: several trained actors act as one by averaging their actions.

BC policies trained on the same demonstrations with different training seeds (or
numbers of updates) differ by up to 0.12 in success (``results/bootstrap.md`` item 15):
each makes its own mistakes. :class:`PolicyEnsemble` runs every member's σ-chain on the
same observation with the same per-step noise seed and returns the mean of their
actions (each in [-1, 1], so the mean is too). It has the interface the evaluation
tools use (``select_action``, ``config``), so ``evaluate_policy``, the parallel
evaluation and the in-diagram ``PolicySystem`` take it in place of one agent.

Members must act in the same env: the same family, points and action size. The
contact planner's MPO is part of the observation, so their checkpoints must hold the
same planner weights (or none); :func:`load_policy` checks both and names the
checkpoint that differs.

Members whose observation encoders turn an env observation into the same stored form
(equal encoder configs and equal frozen PointNet and segmentation weights: e.g. BCs
that froze one pretrained segmentation checkpoint) share one ``encoder.compact`` pass
per step; the frozen PointNet is the costly part of it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np


class PolicyEnsemble:
    """The mean action of ``members`` (objects with ``select_action`` and ``config``,
    e.g. :class:`dart_drake.rl.dart.Dart`). ``config`` is the first member's; setting
    it (``set_eval_sigma``, ``set_eval_exec``) passes its ``deploy_sigma``,
    ``action_exec`` and ``temporal_decay`` to every member."""

    def __init__(self, members: Sequence) -> None:
        members = list(members)
        if len(members) < 2:
            raise ValueError(f"an ensemble needs at least 2 members, got {len(members)}")
        self.members = members
        #: per member, the index of the first member with the same stored form
        self.compact_leader = _compact_leaders(members)

    @property
    def config(self):
        return self.members[0].config

    @config.setter
    def config(self, value) -> None:
        for m in self.members:
            m.config = replace(m.config, deploy_sigma=value.deploy_sigma,
                               action_exec=getattr(value, "action_exec", 1),
                               temporal_decay=getattr(value, "temporal_decay", None))

    def select_action(self, obs: dict, deterministic: bool = False,
                      seed: int | None = None) -> np.ndarray:
        """The members' mean action for ``obs`` (one observation or a batch); each
        member draws its chain's noise from ``seed`` (the same for all)."""
        return self._mean(obs, deterministic, seed, chunk=False)

    def select_chunk(self, obs: dict, deterministic: bool = False,
                     seed: int | None = None) -> np.ndarray:
        """The members' mean action chunk (``Dart.select_chunk``; equal horizons)."""
        return self._mean(obs, deterministic, seed, chunk=True)

    def _mean(self, obs: dict, deterministic: bool, seed: int | None,
              chunk: bool) -> np.ndarray:
        from dart_drake.rl.dart import as_batch

        single, batch = as_batch(obs)
        stored: dict[int, dict] = {}
        acts = []
        for m, lead in zip(self.members, self.compact_leader, strict=True):
            if lead is None:  # not a Dart: it encodes for itself
                pick = m.select_chunk if chunk else m.select_action
                acts.append(np.asarray(pick(batch, deterministic, seed)))
                continue
            if lead not in stored:
                stored[lead] = self.members[lead].encoder.compact(batch)
            acts.append(m.act_seeded(stored[lead], deterministic, seed, chunk=chunk))
        mean = np.mean(np.asarray(acts, np.float64), axis=0)
        return mean[0] if single else mean


def _compact_key(member) -> tuple | None:
    """What ``encoder.compact`` depends on: the encoder config and the frozen PointNet and
    segmentation weights; None for a member that is not a Dart (it encodes for itself)."""
    if not (hasattr(member, "encoder") and hasattr(member, "act_seeded")):
        return None
    enc = member.encoder
    return enc.config, {name: mod.state_dict() for name in ("pointnet", "seg_head")
                        if (mod := getattr(enc, name, None)) is not None}


def _compact_leaders(members: list) -> list[int | None]:
    """Per member, the index of the first member with an equal :func:`_compact_key` (the
    same stored form on every observation); None where the key is None."""
    keys = [_compact_key(m) for m in members]
    leaders: list[int | None] = []
    for i, key in enumerate(keys):
        leaders.append(None if key is None else next(
            j for j, other in enumerate(keys[:i + 1]) if other is not None
            and other[0] == key[0] and _same_tensors(other[1], key[1])))
    return leaders


def _flat_tensors(state, prefix: str = "") -> dict:
    """Every tensor of a nested state dict, keyed by its path."""
    import torch

    items = enumerate(state) if isinstance(state, (list, tuple)) else state.items()
    out = {}
    for k, v in items:
        if isinstance(v, (dict, list, tuple)):
            out.update(_flat_tensors(v, f"{prefix}{k}."))
        elif torch.is_tensor(v):
            out[f"{prefix}{k}"] = v
    return out


def _same_tensors(a: dict | None, b: dict | None) -> bool:
    """Whether two nested state dicts (or None) hold equal tensors under equal keys."""
    import torch

    if a is None or b is None:
        return a is None and b is None
    fa, fb = _flat_tensors(a), _flat_tensors(b)
    return fa.keys() == fb.keys() and all(
        fa[k].shape == fb[k].shape and torch.equal(fa[k], fb[k]) for k in fa)


def load_policy(checkpoints: str | Path | Sequence[str | Path], device: str = "cpu"):
    """``(policy, config)`` for one checkpoint (``load_agent``'s agent) or several
    (a :class:`PolicyEnsemble` of their agents, the first one's config). Raises
    ``ValueError`` naming the checkpoint whose env, action size or planner differs from
    the first's."""
    from dart_drake.rl.loop import load_agent, load_run_checkpoint

    paths = [checkpoints] if isinstance(checkpoints, (str, Path)) else list(checkpoints)
    if not paths:
        raise ValueError("load_policy needs at least one checkpoint, got none")
    if len(paths) == 1:
        return load_agent(paths[0], device)
    if len(set(map(str, paths))) != len(paths):
        raise ValueError(f"ensemble checkpoints must be distinct, got {list(map(str, paths))}")
    loaded = [load_agent(p, device) for p in paths]
    first = loaded[0][1]
    planner0 = load_run_checkpoint(paths[0]).get("planner")
    for path, (agent, cfg) in zip(paths[1:], loaded[1:], strict=True):
        for field in ("family", "num_points"):
            if getattr(cfg.env, field) != getattr(first.env, field):
                raise ValueError(f"ensemble member {path} has env.{field} "
                                 f"{getattr(cfg.env, field)!r}, the first ({paths[0]}) "
                                 f"{getattr(first.env, field)!r}")
        if agent.act_dim != loaded[0][0].act_dim:
            raise ValueError(f"ensemble member {path} acts in {agent.act_dim} dims, the "
                             f"first ({paths[0]}) in {loaded[0][0].act_dim}")
        for field in ("action_horizon", "action_exec", "temporal_decay"):
            if getattr(cfg.dart, field) != getattr(first.dart, field):
                raise ValueError(f"ensemble member {path} has dart.{field} "
                                 f"{getattr(cfg.dart, field)!r}, the first ({paths[0]}) "
                                 f"{getattr(first.dart, field)!r}")
        if not _same_tensors(planner0, load_run_checkpoint(path).get("planner")):
            raise ValueError(f"ensemble member {path} holds other contact-planner weights "
                             f"than the first ({paths[0]}); the MPO the members see must "
                             "be the same")
    return PolicyEnsemble([a for a, _ in loaded]), first


__all__ = ["PolicyEnsemble", "load_policy"]
