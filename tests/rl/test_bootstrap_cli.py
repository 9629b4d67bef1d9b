"""dart_bootstrap end to end on the real env at smoke budgets: scripts/collect_demos.py
--test (oracle demos in the learner's stored form, manifest, resumable shards), a
bootstrap training run (BC, critic warm start, planner pretraining, the BC-only
evaluation, mixed online batches, metrics, bootstrap.json), --resume that does not redo
BC, and scripts/evaluate.py on its checkpoint."""

import copy
import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from dart_drake.rl.config import load_train_config, smoke_overrides
from dart_drake.rl.demo_set import load_demos
from dart_drake.rl.demos import demo_settings
from dart_drake.rl.loop import load_planner, train

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "configs" / "dart_bootstrap" / "laptop.yaml"


def _collect(out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "collect_demos.py"),
                           "--test", "--config", str(CONFIG), "--out", str(out),
                           "--no-progress", *extra], capture_output=True, text=True,
                          timeout=600, cwd=ROOT)


def _stored_specs(demos: Path) -> dict:
    with np.load(demos / "shards" / "laptop_seen_000.npz") as z:
        return {k[len("obs."):]: z[k] for k in z.files if k.startswith("obs.")}


def _rows(run: Path, name: str) -> list[dict]:
    return [r for r in csv.DictReader(open(run / "metrics.csv")) if r["name"] == name]


def test_collect_train_resume_evaluate(tmp_path):
    demos = tmp_path / "demos"
    res = _collect(demos)
    assert res.returncode == 0, res.stderr
    manifest = json.loads((demos / "manifest.json").read_text())
    assert manifest["privileged"] and manifest["family"] == "laptop"
    assert manifest["episodes"] == 1 and manifest["instances"] == ["laptop/seen/000"]
    assert manifest["successful_episodes"] == 1, manifest  # the oracle solves laptop
    assert manifest["transitions"] > 50 and manifest["clipped_action_entries"] >= 0
    with np.load(demos / "shards" / "laptop_seen_000.npz") as z:
        n = manifest["transitions"]
        assert z["obs.pn_feat"].shape == (n, 256) and z["actions"].shape == (n, 26)
        assert np.abs(z["actions"]).max() <= 1.0 and z["terminated"][-1]
        assert not z["terminated"][:-1].any()
        # o' of step t is o of step t+1 (one env, no autoreset)
        np.testing.assert_array_equal(z["next_obs.proprio"][:-1], z["obs.proprio"][1:])
        assert z["ep.contacts"][0] > 0 and np.all(np.isfinite(z["ep.dgt"]))
    again = _collect(demos)  # resumable: the finished shard is skipped
    assert again.returncode == 0 and "1 shards done, 0 to collect" in again.stdout

    config = load_train_config(filename=str(CONFIG))
    smoke_overrides(config)
    config.bootstrap.demos, config.env_steps = str(demos), 16
    # smoke_overrides keeps one of the configs' 500 critic-only updates, so the actor's
    # later online updates still move it away from BC alone (checked below)
    assert config.bootstrap.critic_only_updates == 1
    run = tmp_path / "run"
    summary = train(config, run, progress=False)
    assert summary["updates"] > 0 and "eval/bc_seen_success_rate" in summary
    boot = json.loads((run / "bootstrap.json").read_text())
    assert boot["privileged"] and boot["method"] == "dart_bootstrap"
    for key in ("bootstrap/bc_loss", "bootstrap/critic_loss", "bootstrap/planner_mpo_error",
                "eval/bc_seen_success_rate", "eval/bc_unseen_success_rate"):
        assert key in boot["metrics"] and _rows(run, key), key
    assert (run / "eval" / "seen_bc.json").exists()
    ckpt = torch.load(run / "checkpoints" / "last.pt", weights_only=False)
    assert ckpt["bootstrap"]["done"] and ckpt["config"]["bootstrap"]["enabled"]
    n_bc = len(_rows(run, "bootstrap/bc_loss"))
    # BC alone is kept beside the online checkpoint, networks and planner only
    bc = torch.load(run / "checkpoints" / "bc_policy.pt", weights_only=False)
    assert set(bc["agent"]) == {"modules"} and bc["env_steps"] == 0 and bc["updates"] == 0
    assert load_planner(run / "checkpoints" / "bc_policy.pt") is not None
    bc_net, online_net = bc["agent"]["modules"], ckpt["agent"]["modules"]
    actor = [k for k in bc_net if k.startswith("actor.")]
    assert actor and any(not torch.equal(bc_net[k], online_net[k]) for k in actor)

    # a DAgger round: the BC policy drives, the oracle labels, the episode is kept
    dagger = tmp_path / "dagger"
    res = _collect(dagger, "--policy", str(run / "checkpoints" / "bc_policy.pt"),
                   "--oracle-share", "0", "--action-noise", "0")
    assert res.returncode == 0, res.stderr
    dm = json.loads((dagger / "manifest.json").read_text())
    assert dm["policy"].endswith("bc_policy.pt") and dm["episodes"] == 1
    (rec,) = dm["shards"]
    assert rec["kept"] == 1 and rec["successes"] == dm["successful_episodes"]
    with np.load(dagger / "shards" / "laptop_seen_000.npz") as z:
        assert z["labels"].shape == z["actions"].shape == (dm["transitions"], 26)
        assert not np.allclose(z["labels"], z["actions"])  # executed: the policy's
        assert list(z["ep.success"]) == [bool(rec["successes"])]
    both, bm = load_demos([str(demos), str(dagger)], {k: (v.shape[1:], v.dtype) for k, v in
                                                       _stored_specs(demos).items()},
                          26, 0.99, expect=demo_settings(config))
    assert len(both) == manifest["transitions"] + dm["transitions"] and len(bm["dagger"]) == 1
    with pytest.raises(ValueError, match="labelled by the 'oracle' expert"):
        load_demos(str(demos), {k: (v.shape[1:], v.dtype) for k, v in
                                _stored_specs(demos).items()}, 26, 0.99,
                   expect={**demo_settings(config), "expert": "feedback"})
    n_ok = manifest["transitions"] + (dm["transitions"] if rec["successes"] else 0)
    assert len(both.mc_rows) == n_ok  # a failed DAgger episode stays out of the MC targets
    # the state-feedback expert acts and labels instead of the phase machine
    fb = tmp_path / "feedback"
    res = _collect(fb, "--expert", "feedback")
    assert res.returncode == 0, res.stderr
    fm = json.loads((fb / "manifest.json").read_text())
    assert fm["expert"] == "feedback" and fm["shards"][0]["expert"] == "feedback"
    assert manifest["expert"] == "oracle"
    # its labels join the oracle's demos as a DAgger round only when the run names it
    specs = {k: (v.shape[1:], v.dtype) for k, v in _stored_specs(demos).items()}
    with pytest.raises(ValueError, match="labelled by the 'feedback' expert.*dagger_expert"):
        load_demos([str(demos), str(fb)], specs, 26, 0.99, expect=demo_settings(config))
    mixed = {**demo_settings(config), "dagger_expert": "feedback"}
    fb_too, _ = load_demos([str(demos), str(fb)], specs, 26, 0.99, expect=mixed)
    assert len(fb_too) == manifest["transitions"] + fm["transitions"]
    with pytest.raises(ValueError, match="labelled by the 'feedback' expert"):  # not first
        load_demos([str(fb), str(demos)], specs, 26, 0.99, expect=mixed)
    bad = _collect(tmp_path / "x", "--policy", str(tmp_path / "missing.pt"))
    assert bad.returncode == 2 and "missing.pt" in bad.stderr

    # the next round's policy: the bootstrap phases alone (env_steps 0) on demos + DAgger
    round2 = copy.deepcopy(config)
    round2.bootstrap.dagger, round2.env_steps = [str(dagger)], 0
    round2.__post_init__()
    bc_only = train(round2, tmp_path / "round2", progress=False)
    assert bc_only["env_steps"] == 0 and bc_only["updates"] == 0
    boot2 = json.loads((tmp_path / "round2" / "bootstrap.json").read_text())
    assert boot2["metrics"]["bootstrap/demo_transitions"] == len(both)
    assert (tmp_path / "round2" / "checkpoints" / "bc_policy.pt").exists()
    plain = load_train_config(filename=str(ROOT / "configs" / "dart" / "laptop.yaml"))
    plain.env_steps = 0  # DART without a bootstrap has nothing to do in 0 steps
    with pytest.raises(ValueError, match="env_steps"):
        plain.__post_init__()

    config.env_steps = 24
    resumed = train(config, run, resume=True, progress=False)
    assert resumed["env_steps"] == 24
    assert len(_rows(run, "bootstrap/bc_loss")) == n_bc  # BC not redone

    out = tmp_path / "eval.json"
    ev = subprocess.run([sys.executable, str(ROOT / "scripts" / "evaluate.py"),
                         "--checkpoint", str(run / "checkpoints" / "last.pt"),
                         "--instances", "laptop/seen/000", "--episodes-per-instance", "1",
                         "--out", str(out)], capture_output=True, text=True, timeout=600,
                        cwd=ROOT)
    assert ev.returncode == 0, ev.stderr
    assert json.loads(out.read_text())["splits"]["seen"]["episodes"][0]["steps"] == 6

    # demos collected under another reward would feed the critic wrong returns: refused
    other = load_train_config(filename=str(CONFIG))
    smoke_overrides(other)
    other.env.reward.mpr_weight = 0.0
    with pytest.raises(ValueError, match="reward"):
        load_demos(str(demos), {}, 26, 0.99, expect=demo_settings(other))
