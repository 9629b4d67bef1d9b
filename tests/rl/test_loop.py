"""The training loop on the real env (scripts/train.py --test budget): run directory,
namespaced metrics, atomic checkpoint, evaluation JSONs, --resume continues."""

import csv
import json

import numpy as np
import torch

from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config, smoke_overrides
from dart_drake.rl.loop import CKPT_FORMAT, train


def test_train_then_resume(tmp_path):
    config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
    smoke_overrides(config)
    config.env_steps, config.save_buffer = 16, True
    summary = train(config, tmp_path, progress=False)
    assert summary["env_steps"] == 16 and summary["updates"] > 0
    ckpt = torch.load(tmp_path / "checkpoints" / "last.pt", weights_only=False)
    assert ckpt["buffer"]["size"] == 16
    assert ckpt["format"] == CKPT_FORMAT and ckpt["env_steps"] == 16
    assert not (tmp_path / "checkpoints" / "last.pt.tmp").exists()
    assert load_train_config(str(tmp_path / "config.yaml")).env.horizon == 6
    names = {r["name"] for r in csv.DictReader(open(tmp_path / "metrics.csv"))}
    for key in ("rollout/success_rate", "rollout/ep_return", "train/critic_loss",
                "train/diffusion_loss", "train/q_mean", "train/action_improvement_gain",
                "time/env_sps", "time/update_ms", "eval/seen_success_rate",
                "eval/unseen_success_rate"):
        assert key in names, key
    seen = json.loads((tmp_path / "eval" / "seen_16.json").read_text())
    ep = seen["episodes"][0]
    assert {"instance", "seed", "success", "steps"} <= set(ep) and ep["seed"] >= 10**9
    config.env_steps = 24
    resumed = train(config, tmp_path, resume=True, progress=False)
    assert resumed["env_steps"] == 24 and resumed["updates"] > summary["updates"]
    steps = [int(r["env_steps"]) for r in csv.DictReader(open(tmp_path / "metrics.csv"))]
    assert max(steps) == 24 and min(steps) == 8  # appended, not overwritten


def test_exported_policy_and_evaluation_are_repeatable(tmp_path):
    from dart_drake.rl.evaluation import evaluate_policy
    from dart_drake.rl.loop import export_policy, load_agent

    config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
    smoke_overrides(config)
    config.env_steps, config.eval_every = 12, 0
    config.env.horizon = 4
    train(config, tmp_path, progress=False, final_eval=False)
    small = export_policy(tmp_path / "checkpoints" / "last.pt", tmp_path / "policy.pt")
    assert small.stat().st_size < (tmp_path / "checkpoints" / "last.pt").stat().st_size
    full, cfg = load_agent(tmp_path / "checkpoints" / "last.pt")
    net, _ = load_agent(small)
    assert cfg.env.horizon == 4
    runs = [evaluate_policy(a, cfg.env, "unseen", 1, 5000, max_instances=1)
            for a in (full, net)]
    assert runs[0]["episodes"] == runs[1]["episodes"]
    assert runs[0]["episodes"][0]["seed"] == 5000 and runs[0]["episodes"][0]["steps"] == 4


def test_train_with_the_contact_planner_records_episodes_and_resumes_it(tmp_path):
    config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
    smoke_overrides(config)
    config.planner, config.env_steps, config.eval_every = "affordance", 16, 0
    config.save_buffer = True
    config.contact_planner.use_gt_labels = True  # (the default predicts the classes)
    summary = train(config, tmp_path, progress=False, final_eval=False)
    episodes = int(summary["rollout/episodes"])
    assert episodes >= 2  # horizon 6: episodes end at steps 6 and 12 at the latest
    ckpt = torch.load(tmp_path / "checkpoints" / "last.pt", weights_only=False)
    tracked = ckpt["planner"]
    mpo = ckpt["buffer"]["obs"]["mpo"]  # the workers' observations carry the planner's MPO
    assert mpo.shape == (16, 3) and np.all(np.linalg.norm(mpo, axis=1) > 0.05)
    assert tracked["episodes"] == episodes
    assert len(tracked["planner"]["recent"]) == episodes
    assert sum(len(v) for v in tracked["planner"]["outcomes"].values()) == episodes
    rows = list(csv.DictReader(open(tmp_path / "metrics.csv")))
    assert any(r["name"] == "planner/episodes" and float(r["value"]) >= 1 for r in rows)
    config.env_steps = 28
    resumed = train(config, tmp_path, resume=True, progress=False, final_eval=False)
    again = torch.load(tmp_path / "checkpoints" / "last.pt", weights_only=False)["planner"]
    # the loaded records continue: the resumed run's episodes are added to the old ones
    assert again["episodes"] > episodes
    assert again["episodes"] == episodes + int(resumed["rollout/episodes"])
