"""dart_drake/pretrain_generate.py: the data set's instances, shards and statistics
(the end-to-end capture is tests/test_pretrain_capture.py's script test)."""

from __future__ import annotations

import numpy as np
import pytest

from dart_drake.models.objects.registry import list_instances
from dart_drake.nn.pretrain_data import PretrainDataset, write_manifest
from dart_drake.pretrain_capture import EpisodeFrames
from dart_drake.pretrain_generate import (
    ShardWriter,
    provenance,
    select_instances,
    update_stats,
)


def _episode(labels: list[list[int]]) -> EpisodeFrames:
    lab = np.asarray(labels, np.int8)
    return EpisodeFrames("laptop/seen/000", 0, np.zeros((*lab.shape, 3), np.float32), lab, 0.1)


def test_select_instances_takes_the_first_of_each_split():
    inst = select_instances(["laptop", "faucet"], max_seen=2, max_unseen=1)
    assert inst == {"seen": list_instances("laptop", "seen")[:2]
                    + list_instances("faucet", "seen")[:2],
                    "unseen": ["laptop/unseen/000", "faucet/unseen/000"]}
    assert len(select_instances(["box"])["seen"]) == len(list_instances("box", "seen"))


def test_shard_writer_splits_at_the_limit(tmp_path):
    w = ShardWriter(tmp_path, limit=3)
    pts = np.random.default_rng(0).normal(size=(4, 5, 3))
    w.add("train", "laptop", pts, np.zeros((4, 5), np.int8), "laptop/seen/000")
    w.add("train", "laptop", pts[:1], np.ones((1, 5), np.int8), "laptop/seen/001")
    w.add("test", "laptop", pts[:2], np.full((2, 5), 2, np.int8), "laptop/unseen/000")
    shards = w.close()
    assert [(s["file"], s["num_frames"]) for s in shards] == [
        ("test_laptop_000.npz", 2), ("train_laptop_000.npz", 3), ("train_laptop_001.npz", 2)]
    write_manifest(tmp_path, shards, 5, families=["laptop"])
    train = PretrainDataset(tmp_path, "train")
    np.testing.assert_allclose(train.points[:4], pts, rtol=1e-6)  # order kept across shards
    assert list(train.instance_id) == ["laptop/seen/000"] * 4 + ["laptop/seen/001"]
    with pytest.raises(ValueError, match="shard_frames"):
        ShardWriter(tmp_path, limit=0)


def test_update_stats_counts_classes_and_views():
    stats: dict = {}
    update_stats(stats, "train", "laptop", _episode([[0, 1, 1, 2], [1, 1, 3, 3]]), 2.0)
    update_stats(stats, "train", "laptop", _episode([[0, 0, 0, 0]]), 1.0)
    s = stats["train"]["laptop"]
    assert s["episodes"] == 2 and s["frames"] == 3 and s["seconds"] == 3.0
    assert s["class_points"] == [5, 4, 1, 2]
    assert s["frames_with_hand"] == 1 and s["frames_with_functional"] == 2
    assert s["failures"] == 0


def test_provenance_outside_git_is_empty(tmp_path):
    assert provenance(tmp_path) == {"git_commit": "", "git_dirty": []}
    here = provenance()
    assert len(here["git_commit"]) in (0, 40)
