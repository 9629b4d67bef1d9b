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
manifest (dart_drake/nn/pretrain_data.py format).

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
import multiprocessing
import sys
import tempfile
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import numpy as np
from tqdm import tqdm

from dart_drake.families import family_names
from dart_drake.models.objects.registry import list_instances
from dart_drake.pretrain_capture import (
    NUM_CLASSES,
    CaptureConfig,
    capture_in_worker,
    episode_seed,
    plan_episodes,
)

#: DexArt's pretraining size: 250 episodes x 32 frames per seen instance.
FULL = {"seen_episodes": 250, "unseen_episodes": 50, "steps": 160, "first_frame": 5,
        "frame_every": 5}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", help="output directory (required unless --test)")
    p.add_argument("--families", nargs="+", choices=family_names(), default=list(family_names()),
                   help="object families (default: all seven)")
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


def _instances(families, max_seen, max_unseen) -> dict[str, list[str]]:
    out = {"seen": [], "unseen": []}
    for fam in families:
        out["seen"] += list_instances(fam, "seen")[:max_seen]
        out["unseen"] += list_instances(fam, "unseen")[:max_unseen]
    return out


class _ShardWriter:
    """Buffers frames per (split, family) and writes shards of at most ``limit`` frames."""

    def __init__(self, root: Path, limit: int) -> None:
        from dart_drake.nn.pretrain_data import write_shard  # torch: only in this script

        self._write, self.root, self.limit = write_shard, root, limit
        self.buf: dict[tuple[str, str], list] = defaultdict(list)
        self.count: dict[tuple[str, str], int] = defaultdict(int)
        self.entries: list[dict] = []

    def add(self, split: str, family: str, points, labels, instance_id: str) -> None:
        self.buf[(split, family)].extend(
            (p, lab, instance_id) for p, lab in zip(points, labels, strict=True))
        while len(self.buf[(split, family)]) >= self.limit:
            self._flush(split, family, self.limit)

    def _flush(self, split: str, family: str, n: int) -> None:
        key = (split, family)
        rows, self.buf[key] = self.buf[key][:n], self.buf[key][n:]
        pts, labs, inst = zip(*rows, strict=True)
        name = f"{split}_{family}_{self.count[key]:03d}.npz"
        self.count[key] += 1
        self.entries.append(self._write(self.root, name, split, np.stack(pts), np.stack(labs),
                                        [family] * len(rows), list(inst)))

    def close(self) -> list[dict]:
        for split, family in sorted(self.buf):
            if self.buf[(split, family)]:
                self._flush(split, family, len(self.buf[(split, family)]))
        return sorted(self.entries, key=lambda e: e["file"])


def _stats_update(stats: dict, split: str, family: str, ep, seconds: float) -> None:
    s = stats.setdefault(split, {}).setdefault(family, {
        "episodes": 0, "frames": 0, "failures": 0, "seconds": 0.0,
        "class_points": [0] * NUM_CLASSES, "frames_with_hand": 0,
        "frames_with_functional": 0})
    cc = ep.class_counts()
    s["episodes"] += 1
    s["frames"] += ep.num_frames
    s["failures"] += int(ep.failure is not None)
    s["seconds"] += seconds
    s["class_points"] = [int(a + b) for a, b in zip(s["class_points"], cc.sum(0), strict=True)]
    s["frames_with_hand"] += int((cc[:, 2] > 0).sum())
    s["frames_with_functional"] += int((cc[:, 0] > 0).sum())


def _provenance() -> dict:
    """The git commit of the tree the env code came from and its uncommitted source files
    (the data set depends on the env's station, camera and crop box)."""
    import subprocess

    root = Path(__file__).resolve().parents[1]

    def git(*a: str) -> str:  # not stripped: porcelain lines start with a status column
        try:
            return subprocess.run(["git", *a], cwd=root, capture_output=True, text=True,
                                  timeout=30).stdout
        except (OSError, subprocess.SubprocessError):
            return ""

    dirty = git("status", "--porcelain", "--", "dart_drake", "systems", "models")
    return {"git_commit": git("rev-parse", "HEAD").strip(),
            "git_dirty": sorted(line[3:] for line in dirty.splitlines() if line.endswith(".py"))}


class _Worker:
    """One spawned worker process running :func:`capture_in_worker` (or in-process)."""

    def __init__(self, in_process: bool) -> None:
        self.in_process, self.pool = in_process, None

    def run(self, *args):
        if self.in_process:
            return capture_in_worker(*args)
        if self.pool is None:
            self.pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
        return self.pool.submit(capture_in_worker, *args).result()

    def restart(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=False, cancel_futures=True)
        self.pool = None

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown()


def generate(out: str | Path, families, seen_episodes: int, unseen_episodes: int,
             config: CaptureConfig, seed: int = 0, val_fraction: float = 0.2,
             max_seen: int | None = None, max_unseen: int | None = None,
             shard_frames: int = 2048, progress: bool = True, retries: int = 2,
             in_process: bool = False) -> dict:
    """Capture the data set under ``out``; return the capture statistics.

    Episodes run in a spawned worker process; one whose worker dies (a segfault in
    Drake) is retried ``retries`` times in a fresh worker, then skipped and listed in
    the manifest's ``crashed_episodes``."""
    from dart_drake.nn.pretrain_data import write_manifest

    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    instances = _instances(families, max_seen, max_unseen)
    plan = plan_episodes(instances, seen_episodes, unseen_episodes, val_fraction)
    writer = _ShardWriter(root, shard_frames)
    stats: dict = {}
    crashed, crashes = [], 0
    worker = _Worker(in_process)
    source = _provenance()
    t0 = time.time()
    for item in tqdm(plan, desc="capture", disable=not progress):
        env_split = "unseen" if item.split == "test" else "seen"
        args = (item.family, env_split, item.instance_id,
                episode_seed(seed, item.instance_id, item.episode), config)
        t, ep = time.time(), None
        for _ in range(retries + 1):
            try:
                ep = worker.run(*args)
                break
            except BrokenProcessPool:
                crashes += 1
                worker.restart()
        if ep is None:
            crashed.append([item.instance_id, item.episode])
            continue
        _stats_update(stats, item.split, item.family, ep, time.time() - t)
        if ep.num_frames:
            writer.add(item.split, item.family, ep.points, ep.labels, item.instance_id)
    worker.close()
    shards = writer.close()
    with np.load(root / shards[0]["file"]) as z:
        num_points = int(z["points"].shape[1])
    write_manifest(root, shards, num_points, families=list(families),
                   generator="scripts/make_pretrain_data.py", seed=seed,
                   capture=config.to_dict(), seen_episodes=seen_episodes,
                   unseen_episodes=unseen_episodes, val_fraction=val_fraction,
                   split_rule="train/val: seen instances, split by episodes (the last "
                   "round(val_fraction*seen_episodes) of each instance); test: unseen",
                   instances=instances, crashed_episodes=crashed, source=source)
    summary = {"wall_s": round(time.time() - t0, 1), "episodes": len(plan),
               "worker_crashes": crashes, "crashed_episodes": crashed,
               "frames": {s: sum(d["frames"] for d in v.values()) for s, v in stats.items()},
               "per_split": stats}
    (root / "capture_stats.json").write_text(json.dumps(summary, indent=1) + "\n")
    return summary


def preview(root: str | Path, png: str | Path, split: str = "test", per_family: int = 3,
            seed: int = 0) -> Path:
    """Scatter plots (x-z and x-y, coloured by class) of a few frames of each family."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    root = Path(root)
    manifest = json.loads((root / "manifest.json").read_text())
    frames: dict[str, list] = defaultdict(list)
    for shard in manifest["shards"]:
        if shard["split"] == split:
            with np.load(root / shard["file"]) as z:
                for p, lab, fam in zip(z["points"], z["labels"], z["family"], strict=True):
                    frames[str(fam)].append((p, lab))
    fams = [f for f in manifest["families"] if frames[f]]
    rng = np.random.default_rng(seed)
    colours = np.array(["tab:orange", "tab:blue", "tab:green", "tab:purple"])
    fig, axes = plt.subplots(len(fams), per_family, figsize=(3 * per_family, 2.6 * len(fams)),
                             squeeze=False)
    for r, fam in enumerate(fams):
        pick = rng.choice(len(frames[fam]), min(per_family, len(frames[fam])), replace=False)
        for c, i in enumerate(pick):
            p, lab = frames[fam][i]
            ax = axes[r, c]
            ax.scatter(p[:, 0], p[:, 2], s=2, c=colours[lab.astype(int)])
            ax.set_aspect("equal")
            ax.set_title(f"{fam} #{i} (x-z)", fontsize=8)
            ax.tick_params(labelsize=6)
    fig.suptitle(f"{split}: functional (orange), object (blue), hand (green), arm (purple)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return Path(png)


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
        from dart_drake.nn.pretrain_data import PretrainDataset

        sizes = {s: len(PretrainDataset(args.out, s)) for s in ("train", "val", "test")}
        if sizes != summary["frames"]:
            raise RuntimeError(f"frames read back {sizes} != captured {summary['frames']}")
    print(json.dumps({k: summary[k] for k in ("wall_s", "episodes", "frames",
                                              "worker_crashes", "crashed_episodes")}
                     | {"out": str(args.out)}, indent=1))
    if tmp is not None:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
