"""Pretraining data capture from the RL env (dart_drake/pretrain_capture.py and
scripts/make_pretrain_data.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dart_drake.pretrain_capture import (
    CaptureConfig,
    ExplorationPolicy,
    capture_episode,
    episode_seed,
    plan_episodes,
)

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "make_pretrain_data.py"


@pytest.fixture(scope="module")
def laptop_env():
    import gymnasium

    from dart_drake.envs import env_id

    env = gymnasium.make(env_id("laptop"), split="seen", max_cached_diagrams=1)
    yield env
    env.close()


def test_config_validation():
    with pytest.raises(ValueError, match="steps"):
        CaptureConfig(steps=0)
    with pytest.raises(ValueError, match="first_frame"):
        CaptureConfig(steps=4, first_frame=5)
    with pytest.raises(ValueError, match="approach_weight"):
        CaptureConfig(approach_weight=(0.5, 1.5))
    with pytest.raises(ValueError, match="noise_theta"):
        CaptureConfig(noise_theta=0.0)
    assert CaptureConfig(steps=40, first_frame=5, frame_every=5).frame_steps() == \
        [5, 10, 15, 20, 25, 30, 35, 40]


def test_episode_seed_depends_on_instance_and_episode_only():
    a = episode_seed(0, "laptop/seen/000", 3)
    assert a == episode_seed(0, "laptop/seen/000", 3)
    assert len({a, episode_seed(1, "laptop/seen/000", 3), episode_seed(0, "laptop/seen/001", 3),
                episode_seed(0, "laptop/seen/000", 4)}) == 4
    assert 0 <= a < 2**31
    with pytest.raises(ValueError):
        episode_seed(0, "not-an-id", 0)


def test_plan_splits_by_episode():
    inst = {"seen": ["laptop/seen/000", "faucet/seen/001"], "unseen": ["laptop/unseen/000"]}
    plan = plan_episodes(inst, seen_episodes=5, unseen_episodes=2, val_fraction=0.4)
    by = {(p.instance_id, p.episode): p.split for p in plan}
    assert [by[("laptop/seen/000", e)] for e in range(5)] == ["train"] * 3 + ["val"] * 2
    assert {p.split for p in plan if "unseen" in p.instance_id} == {"test"}
    assert sum(p.split == "test" for p in plan) == 2
    assert {p.family for p in plan} == {"laptop", "faucet"}
    with pytest.raises(ValueError, match="val_fraction"):
        plan_episodes(inst, 2, 1, 1.0)


def test_policy_approaches_target_without_noise():
    """With w = 1 the linear command points at the target and saturates at norm 1."""
    cfg = CaptureConfig(approach_weight=(1.0, 1.0), target_radius=0.0, target_lift=(0.0, 0.0))
    pol = ExplorationPolicy(np.random.default_rng(0), cfg)
    a = pol.act(np.array([0.8, 0.0, 0.6]), np.array([0.8, 0.0, 0.1]))
    np.testing.assert_allclose(a[:3], [0.0, 0.0, -1.0], atol=1e-12)
    near = pol.act(np.array([0.8, 0.0, 0.11]), np.array([0.8, 0.0, 0.1]))
    np.testing.assert_allclose(near[:3], [0.0, 0.0, -3.0 * 0.01 / 0.5], atol=1e-12)
    assert a.shape == (26,) and np.all(np.abs(a) <= 1.0)


def test_capture_labels_objects_and_hand(laptop_env):
    """Frames are the camera rows of the env's cloud: object classes always, the hand
    in most frames, and the hand ends up near the functional part."""
    cfg = CaptureConfig(steps=30, first_frame=6, frame_every=6)
    base = laptop_env.unwrapped
    frames, near = [], []
    for e in range(2):
        ep = capture_episode(laptop_env, "laptop/seen/000",
                             episode_seed(0, "laptop/seen/000", e), cfg)
        assert ep.failure is None
        assert ep.points.shape == (5, base.config.num_points, 3)
        assert ep.points.dtype == np.float32 and ep.labels.dtype == np.int8
        frames.append(ep.class_counts())
        lo, hi = sorted((base.current.task.q_start, base.current.task.q_goal))
        assert lo <= ep.joint_q0 <= hi
        pc = base.plant_context
        near.append(np.linalg.norm(base.current.task.palm_position(pc)
                                   - base.current.task.handle_position(pc)))
    cc = np.concatenate(frames)
    assert np.all(cc[:, 0] > 0) and np.all(cc[:, 1] > 0)  # functional part and rest
    assert np.mean(cc[:, 2] > 0) >= 0.5  # the hand is in view in most frames
    assert min(near) < 0.35
    # the cloud is in the robot base frame (the world here) and inside the crop box
    from dart_drake.families import get_family

    view = get_family("laptop").view
    assert np.all(ep.points >= np.asarray(view.crop_lower) - 1e-5)
    assert np.all(ep.points <= np.asarray(view.crop_upper) + 1e-5)


def test_locked_joint_stays_at_its_random_angle(laptop_env):
    base = laptop_env.unwrapped
    cfg = CaptureConfig(steps=10, first_frame=10, frame_every=5, lock_joint_prob=1.0)
    ep = capture_episode(laptop_env, "laptop/seen/000", 123, cfg)
    assert ep.joint_locked
    assert base.current.task.joint.get_angle(base.plant_context) == ep.joint_q0
    free = capture_episode(laptop_env, "laptop/seen/000", 123,
                           CaptureConfig(steps=10, first_frame=10, lock_joint_prob=0.0))
    assert not free.joint_locked and not base.current.task.joint.is_locked(base.plant_context)


def test_same_seed_same_frames(laptop_env):
    cfg = CaptureConfig(steps=10, first_frame=5, frame_every=5)
    s = episode_seed(7, "laptop/seen/001", 0)
    a = capture_episode(laptop_env, "laptop/seen/001", s, cfg)
    capture_episode(laptop_env, "laptop/seen/001", s + 1, cfg)  # something in between
    b = capture_episode(laptop_env, "laptop/seen/001", s, cfg)
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.labels, b.labels)
    assert a.joint_q0 == b.joint_q0


def _run(out: Path, *extra: str) -> dict:
    r = subprocess.run([sys.executable, str(SCRIPT), "--test", "--no-progress", "--out",
                        str(out), *extra], capture_output=True, text=True, timeout=300,
                       cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout[r.stdout.index("{"):])


def test_script_test_mode_end_to_end_and_deterministic(tmp_path):
    from dart_drake.nn.pretrain_data import PretrainDataset, read_manifest

    s1 = _run(tmp_path / "a", "--shard-frames", "1")  # 2 frames per add: 2 flushes
    _run(tmp_path / "b", "--shard-frames", "1")
    assert s1["frames"] == {"train": 4, "val": 4, "test": 4}
    m = read_manifest(tmp_path / "a")
    assert m == read_manifest(tmp_path / "b")
    assert m["families"] == ["laptop", "faucet"] and m["num_points"] == 512
    assert [s["num_frames"] for s in m["shards"]] == [1] * 12
    src = m["source"]  # provenance: commit and uncommitted source files of the env code
    assert len(src["git_commit"]) in (0, 40)
    assert all(p.split("/")[0] in ("dart_drake", "systems", "models") for p in src["git_dirty"])
    for shard in m["shards"]:
        with np.load(tmp_path / "a" / shard["file"]) as za, \
                np.load(tmp_path / "b" / shard["file"]) as zb:
            for key in ("points", "labels", "family", "instance_id"):
                np.testing.assert_array_equal(za[key], zb[key])
    test = PretrainDataset(tmp_path / "a", "test")
    assert {str(i).split("/")[1] for i in test.instance_id} == {"unseen"}
    train = PretrainDataset(tmp_path / "a", "train")
    assert {str(i).split("/")[1] for i in train.instance_id} == {"seen"}
    assert set(np.unique(train.labels)) >= {0, 1}
    stats = json.loads((tmp_path / "a" / "capture_stats.json").read_text())
    assert stats["episodes"] == 6


def test_script_help_lists_every_flag():
    r = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True,
                       text=True, timeout=60, cwd=ROOT)
    assert r.returncode == 0
    for flag in ("--out", "--families", "--seen-episodes", "--unseen-episodes", "--full",
                 "--test", "--seed", "--val-fraction", "--frame-every", "--shard-frames"):
        assert flag in r.stdout


def test_capture_module_does_not_import_torch():
    code = ("import sys, dart_drake.pretrain_capture, dart_drake.envs; "
            "sys.exit(int('torch' in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], timeout=120, cwd=ROOT).returncode == 0
