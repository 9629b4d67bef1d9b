#!/usr/bin/env python
"""Pick a run's policy on validation seeds: evaluate RUN/checkpoints/<candidate>.pt (by
default bc_policy, BC alone before the online phase, and last, the online phase's end)
on the seen split with validation episode seeds (2·10⁹ + …; disjoint from training and
evaluation seeds), copy the better one to RUN/checkpoints/selected.pt and write
RUN/selection.json; dart_drake/eval/selection.py. Model selection, not learning.

    python scripts/select_policy.py --run runs/dart_bootstrap_laptop --workers 2
    python scripts/select_policy.py --test     # smoke: two untrained checkpoints, 1 step
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

from dart_drake.eval.selection import VALIDATION_SEED, select_run


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run", type=Path, default=None,
                   help="a training run folder (its checkpoints/ holds the candidates)")
    p.add_argument("--candidates", nargs="+", default=["bc_policy", "last"],
                   help="checkpoint names under RUN/checkpoints/ without .pt, in order; a "
                   "tie goes to the last (default: bc_policy last)")
    p.add_argument("--episodes-per-instance", type=int, default=3,
                   help="validation episodes per seen instance and candidate (default 3)")
    p.add_argument("--seed", type=int, default=VALIDATION_SEED,
                   help=f"first validation episode seed (default {VALIDATION_SEED}; lower "
                   "seeds are refused: they are training or evaluation seeds)")
    p.add_argument("--workers", type=int, default=1,
                   help="evaluate the instances in N processes (the same records)")
    p.add_argument("--test", action="store_true",
                   help="smoke mode: two untrained checkpoints in a temporary run folder, "
                   "one instance, episodes cut to one control step")
    args = p.parse_args(argv)
    if args.episodes_per_instance < 1:
        p.error(f"--episodes-per-instance must be >= 1, got {args.episodes_per_instance}")
    if args.workers < 1:
        p.error(f"--workers must be >= 1, got {args.workers}")
    if args.seed < VALIDATION_SEED:
        p.error(f"--seed must be >= {VALIDATION_SEED} (validation seeds), got {args.seed}")
    if args.test:
        from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
        from dart_drake.rl.loop import save_untrained

        config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
        args.run = Path(tempfile.mkdtemp(prefix="dart_select_"))
        for name in args.candidates:
            save_untrained(config, args.run / "checkpoints" / f"{name}.pt")
        env = replace(config.env, horizon=1, instances=[config.env.instance_ids()[0]])
        args.episodes_per_instance = 1
    elif args.run is None:
        p.error("--run is required (or --test)")
    else:
        from dart_drake.rl.loop import load_agent

        path = args.run / "checkpoints" / f"{args.candidates[-1]}.pt"
        if not path.is_file():
            p.error(f"--run: no checkpoint {path}")
        env = load_agent(path)[1].env

    def progress(name: str, episodes: list[dict]) -> None:
        for e in episodes:
            print(f"{name}: {e['instance']} seed {e['seed']}: "
                  f"{'success' if e['success'] else 'fail'} ({e['steps']} steps)", flush=True)
    report = select_run(args.run, args.candidates, env, args.episodes_per_instance,
                        args.seed, args.workers, progress)
    for name, r in report["candidates"].items():
        print(f"{name}: {r['successes']}/{r['episodes']} seen validation episodes")
    print(f"selected {report['selected']} -> {args.run / 'checkpoints' / 'selected.pt'}; "
          f"wrote {args.run / 'selection.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
