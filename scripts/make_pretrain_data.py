#!/usr/bin/env python
"""Capture the PointNet pretraining data set from the RL environment (paper Sec. III-B).

For every family, every SEEN instance runs --seen-episodes episodes (train, and the last
--val-fraction of each instance's episodes as val: split by episodes) and every UNSEEN
instance --unseen-episodes episodes (test), each through
``gymnasium.make("dart_drake/<Family>-v0")`` with a random object pose (the env's reset),
a random functional-joint angle in [q_start, q_goal] and smooth random actions mixed with
a privileged "move the palm towards a point near the handle" term
(dart_drake/pretrain_capture.py). Frames are the 512 labeled camera points of
``obs["point_cloud"]`` (no imagined fingers), written as compressed shards with a
manifest (dart_drake/nn/pretrain_data.py format). The library behind this CLI is
dart_drake/pretrain_generate.py.

Examples:
    python scripts/make_pretrain_data.py --out data/pretrain            # small default
    python scripts/make_pretrain_data.py --out data/pretrain --full     # DexArt's size
    python scripts/make_pretrain_data.py --test                         # smoke, seconds

Writes DIR/manifest.json, DIR/<split>_<family>_<k>.npz and DIR/capture_stats.json
(timings and per-split class statistics; everything else is a function of the seed).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile

from dart_drake.families import family_names
from dart_drake.pretrain_capture import CaptureConfig
from dart_drake.pretrain_generate import FULL, check_readback, generate, preview


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", help="output directory (required unless --test)")
    p.add_argument("--families", nargs="+", choices=family_names(),
                   default=list(family_names()), help="object families (default: all)")
    p.add_argument("--seen-episodes", type=int, default=2,
                   help="episodes per seen instance, train + val (default 2; --full 250)")
    p.add_argument("--unseen-episodes", type=int, default=1,
                   help="episodes per unseen instance, test (default 1; --full 50)")
    p.add_argument("--max-seen-instances", type=int, default=None,
                   help="use only the first K seen instances of each family (default all)")
    p.add_argument("--max-unseen-instances", type=int, default=None,
                   help="use only the first K unseen instances of each family (default all)")
    p.add_argument("--val-fraction", type=float, default=0.2,
                   help="fraction of each seen instance's episodes that go to val "
                   "(rounded; default 0.2)")
    p.add_argument("--steps", type=int, default=40,
                   help="control steps per episode (default 40 = 1.6 s; --full 160)")
    p.add_argument("--first-frame", type=int, default=5,
                   help="control step of the first saved frame (default 5)")
    p.add_argument("--frame-every", type=int, default=5,
                   help="control steps between saved frames (default 5: 8 frames per "
                   "40-step episode; --full: 32 frames per episode)")
    p.add_argument("--approach-weight", type=float, nargs=2, default=[0.4, 1.0],
                   metavar=("LO", "HI"), help="range of the per-episode weight of the "
                   "approach term vs. random palm motion (default 0.4 1.0)")
    p.add_argument("--target-radius", type=float, default=0.15,
                   help="radius [m] of the random approach-target offset around the "
                   "handle (default 0.15)")
    p.add_argument("--no-joint-randomization", action="store_true",
                   help="keep the functional joint at q_start at reset")
    p.add_argument("--shard-frames", type=int, default=2048,
                   help="maximum frames per shard file (default 2048)")
    p.add_argument("--lock-joint-prob", type=float, default=0.5,
                   help="probability that an episode keeps the functional joint locked at "
                   "its random angle (default 0.5; otherwise it moves freely)")
    p.add_argument("--retries", type=int, default=2,
                   help="re-runs of an episode whose worker process crashed (default 2)")
    p.add_argument("--in-process", action="store_true",
                   help="capture in this process instead of a spawned worker (no crash "
                   "isolation; for debugging)")
    p.add_argument("--seed", type=int, default=0, help="base seed of every episode")
    p.add_argument("--full", action="store_true",
                   help="DexArt's size: 250 episodes x 32 frames per seen instance "
                   "(overrides --seen-episodes --unseen-episodes --steps --first-frame "
                   "--frame-every); hours of CPU")
    p.add_argument("--preview", metavar="PNG", default=None,
                   help="also write scatter plots of a few test frames per family to PNG")
    p.add_argument("--preview-only", action="store_true",
                   help="with --preview: only plot the existing data set in --out")
    p.add_argument("--no-progress", action="store_true", help="hide the tqdm progress bar")
    p.add_argument("--test", action="store_true",
                   help="smoke mode: laptop + faucet, 1 seen instance x 2 episodes, 1 unseen "
                   "x 1, 2 frames each, into a temporary directory unless --out; checks "
                   "the result loads")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if not args.test and args.out is None:
        _parser().error("--out is required (or use --test)")
    if args.preview_only:
        if not args.preview:
            _parser().error("--preview-only needs --preview PNG")
        print(preview(args.out, args.preview))
        return 0
    if args.full:
        for k, v in FULL.items():
            setattr(args, k, v)
    tmp = None
    families, max_seen, max_unseen = args.families, args.max_seen_instances, \
        args.max_unseen_instances
    if args.test:
        families = ["laptop", "faucet"] if args.families == list(family_names()) else args.families
        args.seen_episodes, args.unseen_episodes, max_seen, max_unseen = 2, 1, 1, 1
        args.steps, args.first_frame, args.frame_every, args.val_fraction = 10, 5, 5, 0.5
        if args.out is None:
            tmp = tempfile.TemporaryDirectory(prefix="pretrain_data_test_")
            args.out = tmp.name
    config = CaptureConfig(steps=args.steps, first_frame=args.first_frame,
                           frame_every=args.frame_every,
                           approach_weight=tuple(args.approach_weight),
                           target_radius=args.target_radius,
                           randomize_joint=not args.no_joint_randomization,
                           lock_joint_prob=args.lock_joint_prob)
    summary = generate(args.out, families, args.seen_episodes, args.unseen_episodes, config,
                       seed=args.seed, val_fraction=args.val_fraction, max_seen=max_seen,
                       max_unseen=max_unseen, shard_frames=args.shard_frames,
                       progress=not args.no_progress, retries=args.retries,
                       in_process=args.in_process)
    if args.preview:
        preview(args.out, args.preview)
    if args.test:
        check_readback(args.out, summary)
    print(json.dumps({k: summary[k] for k in ("wall_s", "episodes", "frames",
                                              "worker_crashes", "crashed_episodes")}
                     | {"out": str(args.out)}, indent=1))
    if tmp is not None:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
