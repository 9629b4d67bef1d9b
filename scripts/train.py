"""Train DART (Algorithm 1) from a YAML config.

Examples:
  python scripts/train.py --config configs/dart/laptop.yaml --out runs/laptop
  python scripts/train.py --config configs/dart/laptop.yaml --out runs/laptop --resume
  python scripts/train.py --config configs/dart/laptop.yaml --steps 20000 --workers 2
  python scripts/train.py --config configs/dart_bootstrap/laptop.yaml --steps 0 \
      --dagger runs/demos/laptop_dagger1    # dart_bootstrap: BC (+ DAgger rows) only
  python scripts/train.py --test          # smoke run: a few steps, 1 worker, tiny eval
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
from pathlib import Path

from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config, smoke_overrides
from dart_drake.rl.loop import train


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", default=str(DEFAULT_TRAIN_CONFIG),
                   help="TrainConfig YAML (default: configs/dart/laptop.yaml)")
    p.add_argument("--out", default=None, help="run directory (default runs/<config name>)")
    p.add_argument("--steps", type=int, default=None,
                   help="total env steps (overrides the config's env_steps)")
    p.add_argument("--workers", type=int, default=None,
                   help="rollout worker processes (overrides the config's workers)")
    p.add_argument("--backend", choices=("local", "ray"), default=None,
                   help="rollout workers as local processes or Ray actors (overrides the config)")
    p.add_argument("--device", choices=("cpu", "cuda"), default=None,
                   help="torch device of the learner (overrides the config)")
    p.add_argument("--dagger", nargs="+", default=None, metavar="DIR",
                   help="dart_bootstrap: add these DAgger rounds (collect_demos.py --policy "
                        "outputs) to the config's bootstrap.dagger")
    p.add_argument("--resume", action="store_true", help="continue OUT/checkpoints/last.pt")
    p.add_argument("--test", action="store_true",
                   help="smoke run: a tiny budget into a temporary directory (seconds)")
    p.add_argument("--no-progress", action="store_true", help="no tqdm bar (for logs)")
    args = p.parse_args(argv)
    config = load_train_config(filename=args.config)
    if args.test:
        smoke_overrides(config)
    for name in ("workers", "backend", "device"):
        if getattr(args, name) is not None:
            setattr(config, name, getattr(args, name))
    if args.steps is not None:
        config.env_steps = args.steps
    if args.dagger:
        if not config.bootstrap.enabled:
            p.error("--dagger needs a dart_bootstrap config (bootstrap.enabled)")
        missing = [d for d in args.dagger if not (Path(d) / "manifest.json").exists()]
        if missing:
            p.error(f"--dagger: no collect_demos.py output (manifest.json) in {missing}")
    try:
        if args.dagger:
            config.bootstrap = dataclasses.replace(
                config.bootstrap, dagger=[*config.bootstrap.dagger, *args.dagger])
        config.__post_init__()
    except ValueError as e:
        p.error(str(e))
    out = args.out or (tempfile.mkdtemp(prefix="dart_test_") if args.test
                       else f"runs/{Path(args.config).stem}")
    summary = train(config, out, resume=args.resume, progress=not args.no_progress)
    print(json.dumps({"out": str(out), **summary}, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
