"""The PointNet pretraining data set, end to end (paper Sec. III-B): plan the episodes,
capture each in a crash-isolated worker (:mod:`dart_drake.pretrain_capture`), write
shards, the manifest and the capture statistics.

For every family, every SEEN instance runs ``seen_episodes`` episodes (train, and the
last ``val_fraction`` of each instance's episodes as val: split by episodes) and every
UNSEEN instance ``unseen_episodes`` episodes (test). Frames are written as compressed
shards of at most ``shard_frames`` frames per (split, family) with a manifest in the
:mod:`dart_drake.nn.pretrain_data` format, plus ``capture_stats.json`` (timings and
per-split class statistics; everything else is a function of the seed).

:func:`generate` imports torch only to write the shards (``dart_drake.nn.pretrain_data``);
importing this module does not. CLI: ``scripts/make_pretrain_data.py``.
"""

from __future__ import annotations

import json
import multiprocessing
import subprocess
import time
from collections import defaultdict
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import numpy as np
from tqdm import tqdm

from dart_drake.models.objects.registry import list_instances
from dart_drake.pretrain_capture import (
    CaptureConfig,
    EpisodeFrames,
    capture_in_worker,
    episode_seed,
    plan_episodes,
)
from dart_drake.systems.labels import NUM_CLASSES

#: DexArt's pretraining size: 250 episodes x 32 frames per seen instance.
FULL = {"seen_episodes": 250, "unseen_episodes": 50, "steps": 160, "first_frame": 5,
        "frame_every": 5}
#: The source folders the data depend on (the env's station, camera and crop box).
SOURCE_DIRS = ("dart_drake", "systems", "models")
GENERATOR = "scripts/make_pretrain_data.py"


def select_instances(families: Iterable[str], max_seen: int | None = None,
                     max_unseen: int | None = None) -> dict[str, list[str]]:
    """``{"seen": [...], "unseen": [...]}``: the first ``max_*`` committed instances of
    each family and split (all when None)."""
    out: dict[str, list[str]] = {"seen": [], "unseen": []}
    for fam in families:
        out["seen"] += list_instances(fam, "seen")[:max_seen]
        out["unseen"] += list_instances(fam, "unseen")[:max_unseen]
    return out


class ShardWriter:
    """Buffers frames per (split, family) and writes shards of at most ``limit`` frames
    named ``<split>_<family>_<k>.npz``."""

    def __init__(self, root: Path, limit: int) -> None:
        from dart_drake.nn.pretrain_data import write_shard  # torch: only when writing

        if limit < 1:
            raise ValueError(f"shard_frames must be >= 1, got {limit}")
        self._write, self.root, self.limit = write_shard, Path(root), limit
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
        """Write what is left; return every shard's manifest entry, sorted by file."""
        for split, family in sorted(self.buf):
            if self.buf[(split, family)]:
                self._flush(split, family, len(self.buf[(split, family)]))
        return sorted(self.entries, key=lambda e: e["file"])


def update_stats(stats: dict, split: str, family: str, ep: EpisodeFrames,
                 seconds: float) -> None:
    """Add one episode to ``stats[split][family]`` (episodes, frames, failures, seconds,
    points per class, frames with the hand / the functional part in view)."""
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


def provenance(root: str | Path | None = None) -> dict:
    """The git commit of the tree the env code comes from and its uncommitted ``*.py``
    files under :data:`SOURCE_DIRS` (empty outside a git checkout, e.g. a wheel)."""
    root = Path(root) if root is not None else Path(__file__).resolve().parents[1]

    def git(*a: str) -> str:  # not stripped: porcelain lines start with a status column
        try:
            return subprocess.run(["git", *a], cwd=root, capture_output=True, text=True,
                                  timeout=30).stdout
        except (OSError, subprocess.SubprocessError):
            return ""

    dirty = git("status", "--porcelain", "--", *SOURCE_DIRS)
    return {"git_commit": git("rev-parse", "HEAD").strip(),
            "git_dirty": sorted(line[3:] for line in dirty.splitlines() if line.endswith(".py"))}


class CaptureWorker:
    """One spawned worker process running :func:`capture_in_worker` (or in-process)."""

    def __init__(self, in_process: bool) -> None:
        self.in_process, self.pool = in_process, None

    def run(self, *args) -> EpisodeFrames:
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


def generate(out: str | Path, families: Iterable[str], seen_episodes: int,
             unseen_episodes: int, config: CaptureConfig, seed: int = 0,
             val_fraction: float = 0.2, max_seen: int | None = None,
             max_unseen: int | None = None, shard_frames: int = 2048, progress: bool = True,
             retries: int = 2, in_process: bool = False) -> dict:
    """Capture the data set under ``out``; return the capture statistics (also written
    to ``out/capture_stats.json``).

    Episodes run in a spawned worker process; one whose worker dies (a segfault in
    Drake) is retried ``retries`` times in a fresh worker, then skipped and listed in
    the manifest's ``crashed_episodes``."""
    from dart_drake.nn.pretrain_data import write_manifest

    if retries < 0:
        raise ValueError(f"retries must be >= 0, got {retries}")
    families = list(families)
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    instances = select_instances(families, max_seen, max_unseen)
    plan = plan_episodes(instances, seen_episodes, unseen_episodes, val_fraction)
    writer = ShardWriter(root, shard_frames)
    stats: dict = {}
    crashed, crashes = [], 0
    worker = CaptureWorker(in_process)
    source = provenance()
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
        update_stats(stats, item.split, item.family, ep, time.time() - t)
        if ep.num_frames:
            writer.add(item.split, item.family, ep.points, ep.labels, item.instance_id)
    worker.close()
    shards = writer.close()
    if not shards:
        raise RuntimeError(f"no frames captured ({len(plan)} episodes planned, "
                           f"{len(crashed)} crashed)")
    with np.load(root / shards[0]["file"]) as z:
        num_points = int(z["points"].shape[1])
    write_manifest(root, shards, num_points, families=families, generator=GENERATOR,
                   seed=seed, capture=config.to_dict(), seen_episodes=seen_episodes,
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


def check_readback(out: str | Path, summary: dict) -> dict[str, int]:
    """Load every split of the data set in ``out`` and check its frame count against the
    capture ``summary``; return ``{split: frames}``. RuntimeError when they differ."""
    from dart_drake.nn.pretrain_data import PretrainDataset

    sizes = {s: len(PretrainDataset(out, s)) for s in summary["frames"]}
    if sizes != summary["frames"]:
        raise RuntimeError(f"frames read back {sizes} != captured {summary['frames']}")
    return sizes


def preview(root: str | Path, png: str | Path, split: str = "test", per_family: int = 3,
            seed: int = 0) -> Path:
    """Scatter plots (x-z, coloured by class) of ``per_family`` random frames of each
    family of ``split`` in the data set ``root``, saved to ``png``."""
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
    if not fams:
        raise ValueError(f"no frames of split {split!r} in {root}")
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
