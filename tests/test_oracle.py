"""The scripted oracle: geometry helpers against independent references, the phase
machine's bookkeeping, closed-loop episodes on seen instances, the env backend, the
evaluation summary and the scripts/oracle.py smoke mode."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RotationMatrix

from dart_drake.families import family_names
from dart_drake.models.objects.registry import instance_params, list_instances
from dart_drake.oracle.episode import (
    episode_pose,
    make_episode_env,
    run_env_episode,
    run_episode,
)
from dart_drake.oracle.evaluation import (
    EvalConfig,
    markdown_table,
    merge_shards,
    missing_episodes,
    summarize,
)
from dart_drake.oracle.geometry import (
    front_gap,
    palm_rotation,
    rotation_about,
    rotation_vector,
)
from dart_drake.oracle.params import HAND_SHAPES, Stroke, hand_vector

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "oracle.py"
RECORDS = Path(__file__).resolve().parents[1] / "results" / "oracle.json"

#: results/oracle.json was recorded on another machine: progress agrees to ~1e-4 there
#: (laptop/seen/000: 0.95270 vs 0.95262), the discrete outcome exactly
PROGRESS_TOL = 2e-3


def _view(instance_id: str, seed: int = 0):
    """The privileged view of a reset oracle episode (fast backend)."""
    env = make_episode_env(instance_id)
    env.reset(seed=seed, options={"instance_id": instance_id,
                                  "object_pose": episode_pose(instance_id, seed)})
    return env.privileged()


def _committed_record(instance_id: str, seed: int) -> dict:
    records = json.loads(RECORDS.read_text())["episodes"]
    return next(r for r in records if r["instance_id"] == instance_id and r["seed"] == seed)


# ---- geometry helpers ----------------------------------------------------------------
def test_rotation_about_matches_drake_angle_axis():
    rng = np.random.default_rng(0)
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(-3.0, 3.0)
        ref = RotationMatrix(AngleAxis(angle, axis)).matrix()
        np.testing.assert_allclose(rotation_about(axis, angle), ref, atol=1e-12)
        np.testing.assert_allclose(rotation_vector(ref), axis * angle, atol=1e-9)


def test_palm_rotation_puts_normal_and_fingers_on_the_palm_axes():
    normal, fingers = np.array([1.0, 0.0, 0.2]), np.array([0.0, 0.0, -1.0])
    R = palm_rotation(normal, fingers)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 2], fingers)  # +z_palm along the fingers
    np.testing.assert_allclose(-R[:, 1], [1.0, 0.0, 0.0], atol=1e-12)  # -y_palm = normal ⊥


@pytest.mark.parametrize("instance_id, overhang", [
    ("toilet/seen/000", "lid_overhang"), ("toilet/seen/004", "lid_overhang"),
    ("laptop/seen/002", "front_lip"), ("trashcan/seen/001", "lid_overhang")])
def test_front_gap_is_the_modelled_overhang(instance_id, overhang):
    """The overhang the hook slides under, measured from the model's parts, equals the
    family parameter that made it (toilet/trashcan lid overhang, laptop front lip)."""
    view = _view(instance_id)
    from dart_drake.oracle import Oracle

    oracle = Oracle(view.plant, view.robot, view.obj)
    stroke = oracle.strokes[0]
    gap = front_gap(view.obj, oracle.anchor_F(stroke))
    assert gap == pytest.approx(getattr(instance_params(instance_id), overhang), abs=2e-4)


# ---- parameters ----------------------------------------------------------------------
def test_every_family_has_strokes_with_known_hand_shapes():
    names = ["WRJ1", "WRJ0", "FFJ3", "FFJ2", "FFJ1", "MFJ3", "MFJ2", "MFJ1", "RFJ3", "RFJ2",
             "RFJ1", "LFJ4", "LFJ3", "LFJ2", "LFJ1", "THJ4", "THJ3", "THJ2", "THJ1", "THJ0"]
    assert set(family_names()) == {"toilet", "laptop", "faucet", "bucket", "trashcan", "box",
                                   "dispenser", "drawer"}
    for shape in HAND_SHAPES.values():
        assert hand_vector(shape, names).shape == (20,)
    with pytest.raises(ValueError, match="unknown joints"):
        hand_vector({"XXJ9": 1.0}, names)


def test_stroke_validation():
    with pytest.raises(ValueError, match="anchor"):
        Stroke(anchor="middle")
    with pytest.raises(ValueError, match="hand_grasp"):
        Stroke(hand_grasp="fist_of_fury")
    with pytest.raises(ValueError, match="end_progress"):
        Stroke(end_progress=1.5)


def test_bucket_motion_sense_flips_past_upright():
    """A bail handle swung past upright (q > q_goal = 0) is driven back, not further."""
    from dart_drake.oracle import make_oracle

    oracle = make_oracle(_view("bucket/seen/000"))
    assert oracle.direction(-1.0) == 1.0
    assert oracle.direction(0.4) == -1.0
    push = oracle.strokes[0]
    assert oracle.q_end(push, -1.0) < 0.0 < oracle.q_end(push, 0.4)


# ---- closed-loop episodes -------------------------------------------------------------
def test_not_solved_at_reset():
    view = _view("laptop/seen/000")
    assert not view.task.is_success(view.plant_context)
    assert view.task.progress(view.plant_context) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("instance_id, seed", [("laptop/seen/000", 0), ("faucet/seen/000", 0)])
def test_oracle_solves_a_seen_lid_and_turn_instance(instance_id, seed):
    """The fast backend (the env without perception) solves it, and reproduces the
    committed env-backend episode of results/oracle.json exactly."""
    result = run_episode(instance_id, seed)
    assert result.failure is None
    assert result.success, result.to_dict()
    assert result.success_step is not None and result.success_step <= 250
    assert result.max_progress > 0.95
    got, ref = result.to_dict(), _committed_record(instance_id, seed)
    for key in ("success", "steps", "success_step", "interventions", "failure", "extra"):
        assert got[key] == ref[key], key
    # contact amplifies other CPUs' last-bit differences to ~1e-4 over an episode
    for key in ("final_progress", "max_progress"):
        assert got[key] == pytest.approx(ref[key], abs=PROGRESS_TOL), key
    assert [list(p) for p in got["phases"]] == ref["phases"]


def test_episodes_are_deterministic():
    a, b = run_episode("dispenser/seen/001", 3), run_episode("dispenser/seen/001", 3)
    assert (a.success, a.success_step, a.phases) == (b.success, b.success_step, b.phases)
    assert a.final_progress == b.final_progress


def test_env_backend_solves_a_seen_instance():
    from dart_drake.envs import make_env

    env = make_env("box", split="seen")
    result = run_env_episode(env, "box/seen/002", 1)
    env.close()
    assert result.success, result.to_dict()
    assert result.extra["env_is_success"]  # the env terminated on its own success flag
    assert result.steps == result.success_step
    ref = _committed_record("box/seen/002", 1)
    assert (result.steps, result.extra) == (ref["steps"], ref["extra"])
    assert result.final_progress == pytest.approx(ref["final_progress"], abs=PROGRESS_TOL)


@pytest.mark.slow
@pytest.mark.parametrize("family", sorted(family_names()))
def test_oracle_solves_every_family(family):
    for seed in (0, 1):
        result = run_episode(f"{family}/seen/001", seed)
        assert result.success, result.to_dict()


# ---- evaluation bookkeeping and the script ---------------------------------------------
def test_eval_config_jobs_and_validation():
    cfg = EvalConfig(families=("laptop",), splits=("seen",), episodes=3, seed=5,
                     max_instances=2)
    assert cfg.jobs() == [("laptop", "seen", f"laptop/seen/00{i}", s)
                          for i in range(2) for s in (5, 6, 7)]
    with pytest.raises(ValueError, match="families"):
        EvalConfig(families=("chair",))
    with pytest.raises(ValueError, match="backend"):
        EvalConfig(backend="mujoco")
    named = EvalConfig(instance_ids=("dispenser/unseen/050", "box/seen/001"), episodes=2)
    assert named.jobs() == [("dispenser", "unseen", "dispenser/unseen/050", 0),
                            ("dispenser", "unseen", "dispenser/unseen/050", 1),
                            ("box", "seen", "box/seen/001", 0), ("box", "seen", "box/seen/001", 1)]
    with pytest.raises(ValueError, match="sofa/seen/003"):
        EvalConfig(instance_ids=("sofa/seen/003",))


def test_script_evaluates_the_named_instance(tmp_path):
    """--instance is evaluated (any split and index), not ignored; a bad id is refused."""
    bad = subprocess.run([sys.executable, str(SCRIPT), "--instance", "sofa/seen/003"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--instance" in bad.stderr and "sofa" in bad.stderr
    out = tmp_path / "one.json"
    subprocess.run([sys.executable, str(SCRIPT), "--instance", "laptop/unseen/040",
                    "--episodes-per-instance", "1", "--backend", "station", "--no-progress",
                    "--out", str(out)], capture_output=True, text=True, check=True)
    episodes = json.loads(out.read_text())["episodes"]
    assert [(e["instance_id"], e["split"], e["seed"]) for e in episodes] == [
        ("laptop/unseen/040", "unseen", 0)]


def test_summarize_counts_and_table():
    recs = [{"family": "box", "split": "seen", "instance_id": f"box/seen/00{i}",
             "success": ok, "success_step": 100 if ok else None, "wall_s": 1.0,
             "failure": None} for i, ok in enumerate([True, True, False, True])]
    s = summarize(recs)["box"]["seen"]
    assert (s["episodes"], s["successes"], s["success_rate"]) == (4, 3, 0.75)
    assert s["per_instance"]["box/seen/002"] == 0.0
    assert "| box | seen | 4 | 4 | **0.750** (3/4) | box/seen/002 (0.00)" in markdown_table(
        summarize(recs))


def _shard(instances_seeds, **meta):
    base = {"episodes_per_instance": 2, "seeds": "0..1", "horizon_control_steps": 250,
            "backend": "env", "command": "python scripts/oracle.py ...", "git_commit": "x"}
    return {"meta": {**base, **meta}, "episodes": [
        {"family": i.split("/")[0], "split": i.split("/")[1], "instance_id": i, "seed": s,
         "success": True, "steps": 100 + s, "success_step": 100 + s, "final_progress": 0.9,
         "failure": None, "wall_s": 1.0} for i, s in instances_seeds]}


def test_merge_shards_dedups_identical_and_rejects_disagreement():
    a = _shard([("box/seen/000", 0), ("box/seen/000", 1)])
    b = _shard([("box/seen/000", 1), ("laptop/seen/000", 0)])
    records, meta = merge_shards([a, b], names=["a.json", "b.json"])
    assert [(r["instance_id"], r["seed"]) for r in records] == [
        ("box/seen/000", 0), ("box/seen/000", 1), ("laptop/seen/000", 0)]
    assert meta["duplicate_episodes_checked_identical"] == 1
    assert [s["file"] for s in meta["shards"]] == ["a.json", "b.json"]
    assert missing_episodes(records, ["laptop"], ["seen"], 2)[:1] == [("laptop/seen/000", 1)]
    b["episodes"][0]["steps"] = 7
    with pytest.raises(ValueError, match=r"box/seen/000 seed 1 differs.*steps"):
        merge_shards([a, b], names=["a.json", "b.json"])
    with pytest.raises(ValueError, match="backend"):
        merge_shards([a, _shard([], backend="station")])


def test_script_merge(tmp_path):
    paths = []
    for name, eps in (("a", [("box/seen/000", 0)]), ("b", [("box/seen/000", 1)])):
        paths.append(tmp_path / f"{name}.json")
        paths[-1].write_text(json.dumps(_shard(eps)))
    out, report = tmp_path / "all.json", tmp_path / "all.md"
    r = subprocess.run([sys.executable, str(SCRIPT), "--merge", *map(str, paths), "--out",
                        str(out), "--report", str(report)], capture_output=True, text=True,
                       check=True)
    assert "| box | seen | 1 | 2 | **1.000** (2/2)" in r.stdout
    data = json.loads(out.read_text())
    assert data["summary"]["box"]["seen"]["episodes"] == 2 and len(data["meta"]["shards"]) == 2
    assert data["meta"]["missing_episodes"] == 2 * len(list_instances("box", "seen")) - 2
    assert "--merge" in report.read_text()


def test_script_smoke_mode(tmp_path):
    out = tmp_path / "oracle.json"
    r = subprocess.run([sys.executable, str(SCRIPT), "--test", "--no-progress", "--out",
                        str(out)], capture_output=True, text=True, check=True)
    assert "| laptop | seen | 1 | 1 | **1.000** (1/1)" in r.stdout
    data = json.loads(out.read_text())
    assert data["meta"]["backend"] == "station" and data["meta"]["seeds"] == "0..0"
    assert data["episodes"][0]["success"] is True


def test_script_help_lists_flags():
    r = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True, text=True,
                       check=True)
    for flag in ("--family", "--split", "--episodes-per-instance", "--seed", "--out",
                 "--meshcat", "--record", "--test", "--backend"):
        assert flag in r.stdout
