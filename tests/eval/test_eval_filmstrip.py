"""dart_drake/eval/filmstrip.py and scripts/filmstrip.py: an evaluated episode re-run
with its seeds is the same episode, and the frames show the state they are posed in."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from dart_drake.eval.filmstrip import EpisodeTrace, frame_steps, outline, render_frames, view_of
from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
from dart_drake.rl.evaluation import evaluate_policy
from dart_drake.rl.loop import load_agent, save_untrained
from dart_drake.systems.scenario import Scenario
from dart_drake.systems.station import build_station

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
from filmstrip import main, pick_episodes, replay_mismatch, tally  # noqa: E402

INSTANCE = "laptop/seen/001"


def test_frames_show_the_positions_they_are_given():
    scenario = Scenario(object_instance=INSTANCE, object_base="planar")
    station = build_station(scenario)
    plant = station.plant
    q0 = plant.GetPositions(plant.CreateDefaultContext())
    moved = q0.copy()
    pan = plant.get_joint(plant.GetJointIndices(station.robot.arm)[0])  # the arm's base joint
    moved[pan.position_start()] += 0.6
    opened = q0.copy()
    opened[station.obj.joint.position_start()] = station.obj.q_goal
    eye, target = np.array([1.9, -1.4, 1.3]), np.array([0.6, 0.0, 0.3])
    a, a_again, b, c = render_frames(scenario, [q0, q0, moved, opened], eye, target, 160, 120)
    assert a.shape == (120, 160, 3) and a.dtype == np.uint8
    assert a.std() > 10  # a scene, not a blank frame
    assert np.array_equal(a, a_again)
    for other in (b, c):  # the arm swung, the object's part opened: the pixels move
        assert np.mean(np.any(a != other, axis=2)) > 0.005


def test_views_and_frame_steps():
    assert frame_steps(250, 8)[0] == 0 and frame_steps(250, 8)[-1] == 250
    assert len(frame_steps(250, 8)) == 8 and frame_steps(2, 8) == [0, 1, 2]
    with pytest.raises(ValueError, match="frames must be >= 2, got 1"):
        frame_steps(10, 1)
    with pytest.raises(ValueError, match="view must be one of"):
        view_of(None, "top")


def test_pick_episodes_and_the_replay_check():
    report = {"splits": {s: {"episodes": [
        {"instance": f"x/{s}/000", "seed": k, "success": k % 2 == 0, "steps": 9,
         "max_progress": 0.5} for k in range(4)]} for s in ("seen", "unseen")}}
    picked = pick_episodes(report, failed=3, succeeded=1, split="both")
    # spread over the instances: each one's first failure before anyone's second
    assert [(e["instance"], e["seed"]) for e in picked] == [
        ("x/seen/000", 1), ("x/unseen/000", 1), ("x/seen/000", 3), ("x/seen/000", 0)]
    assert [e["seed"] for e in pick_episodes(report, 5, 0, "unseen")] == [1, 3]
    with pytest.raises(ValueError, match="no episodes of split 'seen'"):
        pick_episodes({"splits": {}}, 1, 0, "seen")
    record = report["splits"]["seen"]["episodes"][1]
    assert replay_mismatch(record, dict(record)) == {}
    assert replay_mismatch(record, {**record, "steps": 8, "success": True}) == {
        "success": [False, True], "steps": [9, 8]}


def test_outline_and_tally_read_the_trace():
    def trace(distance, contacts, progress):
        return EpisodeTrace({}, Scenario(), np.zeros(3), np.zeros(3),
                            progress=progress, stage=[0] * len(distance),
                            contacts=contacts, palm_distance=distance)

    came_and_went = outline(trace([0.5, 0.15, 0.1, 0.3], [0, 0, 2, 0], [0.0] * 4), 0.2)
    assert came_and_went == {"closest_palm_distance": 0.1, "closest_step": 2,
                             "first_contact_step": 2, "contact_steps": 1,
                             "final_palm_distance": 0.3, "got_near": True, "left": True}
    stayed = outline(trace([0.5, 0.1, 0.1], [0, 1, 1], [0.0, 0.2, 0.3]), 0.2)
    assert stayed["got_near"] and not stayed["left"] and stayed["contact_steps"] == 2
    never = outline(trace([0.5, 0.4], [0, 0], [0.0, 0.0]), 0.2)
    assert not never["got_near"] and never["first_contact_step"] is None
    episodes = [{"success": False, "max_progress": m, "outline": o}
                for m, o in ((0.0, came_and_went), (0.3, stayed), (0.0, never))]
    assert tally(episodes + [{"success": True, "max_progress": 0.3, "outline": stayed}]) == {
        "failed": 3, "got_near": 2, "touched_the_part": 2, "moved_the_part": 1,
        "left_after_getting_near": 1}


def test_cli_replays_an_evaluated_episode_exactly(tmp_path):
    """The episode of an evaluation JSON, re-run by the CLI, has the record it had."""
    config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
    config.env.horizon = 6
    ckpt = save_untrained(config, tmp_path / "untrained.pt")
    agent, config = load_agent(ckpt)
    result = evaluate_policy(agent, config.env, "seen", 1, 77, instances=[INSTANCE])
    (tmp_path / "eval.json").write_text(json.dumps(
        {"sigma": 0.0, "splits": {"seen": result}}))
    out = tmp_path / "fs"
    assert main(["--checkpoint", str(ckpt), "--eval", str(tmp_path / "eval.json"),
                 "--failed", "1", "--succeeded", "1", "--frames", "3", "--width", "96",
                 "--height", "72", "--out", str(out)]) == 0
    summary = json.loads((out / "filmstrip.json").read_text())
    (ep,) = summary["episodes"]
    (evaluated,) = result["episodes"]
    assert ep["replay_mismatch"] == {}
    for k in ("instance", "seed", "success", "steps", "max_progress", "max_stage"):
        assert ep[k] == evaluated[k]
    assert len(ep["progress"]) == len(ep["palm_distance"]) == evaluated["steps"] + 1
    assert ep["outline"]["closest_palm_distance"] == min(ep["palm_distance"])
    assert summary["failed_episodes"]["failed"] == int(not evaluated["success"])
    assert ep["frame_steps"] == [0, 3, 6]
    png = Image.open(out / ep["png"])
    assert png.size[0] >= 3 * 96


def test_script_test_mode(tmp_path):
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "filmstrip.py"), "--test",
                          "--out", str(tmp_path)], capture_output=True, text=True,
                         timeout=600, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    (ep,) = json.loads((tmp_path / "filmstrip.json").read_text())["episodes"]
    assert ep["steps"] == 5 and (tmp_path / ep["png"]).stat().st_size > 10_000
