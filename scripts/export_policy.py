"""Export a training checkpoint's networks (actor, critic, encoder, contact planner),
config and commit into a small ``.pt`` for evaluation and ``make run``: no optimizers,
no replay buffer, no RNG states.

  python scripts/export_policy.py --checkpoint runs/laptop/checkpoints/last.pt \\
      --out results/train/dart_laptop/policy.pt
  python scripts/export_policy.py --test   # an untrained agent's checkpoint, exported
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from dart_drake.rl.loop import export_policy, load_agent


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--checkpoint", default=None,
                   help="a run checkpoint written by train.py (RUN/checkpoints/last.pt)")
    p.add_argument("--out", default=None, help="the exported policy file (.pt)")
    p.add_argument("--test", action="store_true",
                   help="smoke run: export a freshly built agent's checkpoint to a temp dir")
    args = p.parse_args(argv)
    if args.test:
        from dataclasses import asdict

        from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
        from dart_drake.rl.loop import CKPT_FORMAT, build_agent, git_commit, save_atomic

        config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
        tmp = Path(tempfile.mkdtemp(prefix="dart_export_"))
        args.checkpoint = str(tmp / "last.pt")
        save_atomic({"format": CKPT_FORMAT, "agent": build_agent(config).state_dict(),
                     "config": asdict(config), "commit": git_commit(), "env_steps": 0,
                     "updates": 0}, Path(args.checkpoint))
        args.out = args.out or str(tmp / "policy.pt")
    if args.checkpoint is None or args.out is None:
        p.error("--checkpoint and --out are required (or --test)")
    if not Path(args.checkpoint).is_file():
        p.error(f"--checkpoint {args.checkpoint!r} is not a file")
    out = export_policy(args.checkpoint, args.out)
    load_agent(out)  # the export loads
    print(f"wrote {out} ({out.stat().st_size / 2**20:.1f} MiB) from {args.checkpoint}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
