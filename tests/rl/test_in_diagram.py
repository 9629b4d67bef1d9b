"""scripts/evaluate.py --in-diagram (PolicySystem inside the env diagram) gives the gym
path's actions for the same checkpoint and seeds; --record writes a framed Meshcat
replay."""

import base64
import json
import re
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest
import torch

from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
from dart_drake.rl.loop import CKPT_FORMAT, build_agent, save_atomic

ROOT = Path(__file__).resolve().parents[2]
INSTANCE = "laptop/seen/000"


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory):
    """A randomly initialised small DART policy saved as a run checkpoint."""
    config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
    config.env.horizon = 6
    config.dart.hidden, config.dart.layers, config.dart.seed = 64, 2, 5
    torch.manual_seed(5)
    agent = build_agent(config)
    path = tmp_path_factory.mktemp("tiny") / "policy.pt"
    save_atomic({"format": CKPT_FORMAT, "agent": agent.state_dict(),
                 "config": asdict(config), "commit": "test", "env_steps": 0, "updates": 0},
                path)
    return path


def evaluate(tmp_path, checkpoint, *extra) -> tuple[dict, str]:
    out = tmp_path / f"eval{len(list(tmp_path.iterdir()))}.json"
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "evaluate.py"),
                          "--checkpoint", str(checkpoint), "--instances", INSTANCE,
                          "--episodes-per-instance", "1", "--seed", "77",
                          "--record-actions", "6", "--out", str(out), *extra],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert res.returncode == 0, res.stderr[-3000:]
    return json.loads(out.read_text()), res.stdout


def test_in_diagram_gives_the_gym_paths_actions(tmp_path, tiny_checkpoint):
    gym, _ = evaluate(tmp_path, tiny_checkpoint)
    diagram, _ = evaluate(tmp_path, tiny_checkpoint, "--in-diagram")
    assert diagram["in_diagram"] and not gym["in_diagram"]
    (a,) = gym["splits"]["seen"]["episodes"]
    (b,) = diagram["splits"]["seen"]["episodes"]
    assert a["seed"] == b["seed"] == 77 and a["steps"] == b["steps"] == 6
    acts_a, acts_b = np.array(a["actions"]), np.array(b["actions"])
    assert acts_a.shape == (6, 26) and np.abs(acts_a).max() > 0.05  # it does act
    np.testing.assert_allclose(acts_b, acts_a, atol=1e-6)
    assert not np.allclose(acts_a[0], acts_a[1])  # a new action (and seed) every step
    # the same episode: the reward (action terms included) agrees too
    assert b["return"] == pytest.approx(a["return"], abs=1e-6)


def _commands(html: str) -> list[bytes]:
    return [base64.b64decode(m.group(1)) for m in re.finditer(
        r'fetch\("data:application/octet-binary;base64,([^"]*)"', html)]


def test_record_writes_a_framed_meshcat_replay(tmp_path):
    html = tmp_path / "replay.html"
    out = tmp_path / "eval.json"
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "evaluate.py"), "--test",
                          "--split", "seen", "--out", str(out), "--record", str(html)],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert res.returncode == 0, res.stderr[-3000:]
    report = json.loads(out.read_text())
    (ep,) = report["splits"]["seen"]["episodes"]
    replay = report["replay"]
    assert replay["episode"]["seed"] == ep["seed"] and replay["episode"]["steps"] == ep["steps"]
    cmds = _commands(html.read_text())
    assert any(b"set_animation" in c for c in cmds)  # the episode is animated
    assert sum(b"set_object" in c for c in cmds) >= 20  # robot and object geometry
    # the camera looks at the scene from close by (not Meshcat's far default)
    assert any(b"set_target" in c for c in cmds)
    assert any(b"/Cameras/default/rotated/<object>" in c and b"position" in c for c in cmds)
    pos, target = np.array(replay["camera_position"]), np.array(replay["camera_target"])
    assert 0.8 < np.linalg.norm(pos - target) < 4.0


def test_in_diagram_with_the_planners_mpo_matches_the_gym_path(tiny_checkpoint):
    from dart_drake.rl.evaluation import evaluate_policy
    from dart_drake.rl.loop import load_agent
    from dart_drake.rl.planner import ContactPlanner
    from dart_drake.rl.planner_config import PlannerConfig

    agent, config = load_agent(tiny_checkpoint)
    planner = ContactPlanner(PlannerConfig(use_gt_labels=True))
    runs = [evaluate_policy(agent, config.env, "unseen", 1, 91, max_instances=1,
                            mpo_provider=planner.mpo_provider(config.env.num_points),
                            in_diagram=flag, record_actions=4) for flag in (False, True)]
    (a,), (b,) = runs[0]["episodes"], runs[1]["episodes"]
    np.testing.assert_allclose(b["actions"], a["actions"], atol=1e-6)
    assert b["return"] == pytest.approx(a["return"], abs=1e-6)
    # without the MPO the same policy acts differently: the planner's point reaches it
    plain = evaluate_policy(agent, config.env, "unseen", 1, 91, max_instances=1,
                            in_diagram=True, record_actions=4)["episodes"][0]
    assert not np.allclose(plain["actions"], a["actions"], atol=1e-4)


def test_a_chunked_policy_acts_the_same_in_the_diagram_and_on_the_gym_path(tmp_path):
    """dart.action_horizon 4, action_exec 3: evaluate.py's gym path and --in-diagram
    execute the same chunks; --action-exec 1 re-plans every step from the same first
    chunk (step 0 agrees, steps 1-2 do not)."""
    config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
    config.env.horizon = 6
    config.dart.hidden, config.dart.layers, config.dart.seed = 64, 2, 5
    config.dart.action_horizon, config.dart.action_exec = 4, 3
    config.bootstrap.enabled, config.bootstrap.demos, config.env_steps = True, "none", 0
    config.__post_init__()
    torch.manual_seed(5)
    agent = build_agent(config)
    path = tmp_path / "chunked.pt"
    save_atomic({"format": CKPT_FORMAT, "agent": agent.state_dict(),
                 "config": asdict(config), "commit": "test", "env_steps": 0, "updates": 0},
                path)
    gym, _ = evaluate(tmp_path, path)
    diagram, _ = evaluate(tmp_path, path, "--in-diagram")
    replan, _ = evaluate(tmp_path, path, "--action-exec", "1")
    assert (gym["action_horizon"], gym["action_exec"], replan["action_exec"]) == (4, 3, 1)
    a, b, c = (np.array(r["splits"]["seen"]["episodes"][0]["actions"])
               for r in (gym, diagram, replan))
    np.testing.assert_allclose(b, a, atol=1e-6)
    np.testing.assert_allclose(c[0], a[0], atol=1e-6)
    assert not np.allclose(c[1:3], a[1:3], atol=1e-4)
    # temporal ensembling: the same means in the diagram as on the gym path
    mean, _ = evaluate(tmp_path, path, "--temporal-decay", "0.01")
    mean_diagram, _ = evaluate(tmp_path, path, "--temporal-decay", "0.01", "--in-diagram")
    assert (mean["action_exec"], mean["temporal_decay"], gym["temporal_decay"]) == (1, 0.01,
                                                                                   None)
    d, e = (np.array(r["splits"]["seen"]["episodes"][0]["actions"])
            for r in (mean, mean_diagram))
    np.testing.assert_allclose(e, d, atol=1e-6)
    np.testing.assert_allclose(d[0], c[0], atol=1e-6)
    assert not np.allclose(d[1:3], c[1:3], atol=1e-4)
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "evaluate.py"),
                          "--checkpoint", str(path), "--action-exec", "5"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert res.returncode == 2 and "--action-exec: action_exec must be an int in [1, 4]" \
        in res.stderr and "got 5" in res.stderr
    res = subprocess.run([sys.executable, str(ROOT / "scripts" / "evaluate.py"),
                          "--checkpoint", str(path), "--temporal-decay", "0.1",
                          "--action-exec", "2"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert res.returncode == 2 and "--temporal-decay: temporal ensembling samples a chunk" \
        " every step: action_exec must be 1, got 2" in res.stderr, res.stderr[-2000:]
