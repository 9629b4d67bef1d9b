"""How far apart two policy checkpoints' networks are, per module.

Prints one JSON line per module prefix (``actor.``, ``encoder.``, ``critic.``,
``critic_target.``): the number of tensors and the largest absolute difference of any
entry. 0.0 means bit-identical: e.g. a ``bootstrap.bc_ema`` run's
``checkpoints/bc_policy_raw.pt`` (BC's last iterate) against the same recipe's earlier
run without the average.

  python scripts/diagnostics/weights_diff.py RUN/checkpoints/bc_policy_raw.pt \
      results/train/dart_bootstrap_laptop/part_more_wide_seed1/bc_policy.pt
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch

from dart_drake.rl.loop import load_run_checkpoint

PREFIXES = ("actor.", "encoder.", "critic.", "critic_target.")


def modules(path: Path) -> dict[str, torch.Tensor]:
    """The ``agent.modules`` state dict of a policy checkpoint (``save_policy``)."""
    return load_run_checkpoint(path)["agent"]["modules"]


def weights_diff(a: dict[str, torch.Tensor], b: dict[str, torch.Tensor]) -> list[dict]:
    """Per prefix of :data:`PREFIXES` present in ``a``: tensors and max abs difference.
    Raises on differing key sets or shapes (not the same architecture)."""
    if set(a) != set(b):
        raise ValueError(f"the checkpoints' tensors differ: only in the first "
                         f"{sorted(set(a) - set(b))[:5]}, only in the second "
                         f"{sorted(set(b) - set(a))[:5]}")
    out = []
    for prefix in PREFIXES:
        keys = [k for k in a if k.startswith(prefix)]
        if not keys:
            continue
        diff = 0.0
        for k in keys:
            if a[k].shape != b[k].shape:
                raise ValueError(f"{k}: shape {tuple(a[k].shape)} against "
                                 f"{tuple(b[k].shape)}")
            if a[k].numel():
                diff = max(diff, float((a[k].double() - b[k].double()).abs().max()))
        out.append({"module": prefix.rstrip("."), "tensors": len(keys),
                    "max_abs_diff": diff})
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("first", type=Path, help="a policy checkpoint (.pt, save_policy format)")
    p.add_argument("second", type=Path, help="another one of the same architecture")
    args = p.parse_args()
    for row in weights_diff(modules(args.first), modules(args.second)):
        print(json.dumps(row))


if __name__ == "__main__":
    main()
