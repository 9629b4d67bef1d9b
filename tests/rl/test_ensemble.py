"""PolicyEnsemble / load_policy (dart_drake/rl/ensemble.py) and evaluate.py with several
checkpoints: the ensemble acts with the mean of its members' actions, refuses members
that act in another env or see another planner's MPO, and evaluates the same over one
process or two."""

import json
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from dart_drake.envs.dart_env import DartEnv
from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
from dart_drake.rl.ensemble import PolicyEnsemble, load_policy
from dart_drake.rl.evaluation import set_eval_sigma
from dart_drake.rl.loop import load_agent, save_untrained

ROOT = Path(__file__).resolve().parents[2]
INSTANCE = "laptop/seen/001"


def _config(seed: int = 0, family: str | None = None):
    config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
    config.env.horizon = 5
    config.dart = replace(config.dart, seed=seed)
    if family:
        config.env.family = family
        config.env.__post_init__()
    return config


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory):
    """Two untrained checkpoints with different network seeds, and a copy of the first."""
    d = tmp_path_factory.mktemp("ensemble")
    a = save_untrained(_config(0), d / "a.pt")
    b = save_untrained(_config(1), d / "b.pt")
    a2 = shutil.copyfile(a, d / "a_copy.pt")
    return d, str(a), str(b), str(a2)


@pytest.fixture(scope="module")
def obs():
    config = _config()
    env = DartEnv(config=replace(config.env, instances=[INSTANCE]))
    try:
        first, _ = env.reset(seed=3, options={"instance_id": INSTANCE})
    finally:
        env.close()
    return first


def test_the_ensemble_acts_with_the_mean_of_its_members(checkpoints, obs):
    _, a, b, _ = checkpoints
    (agent_a, _), (agent_b, _) = load_agent(a), load_agent(b)
    act_a = agent_a.select_action(obs, deterministic=True, seed=11)
    act_b = agent_b.select_action(obs, deterministic=True, seed=11)
    assert np.abs(act_a - act_b).max() > 1e-3  # the members differ, so the mean is news
    ens, config = load_policy([a, b])
    assert isinstance(ens, PolicyEnsemble) and config.env.family == "laptop"
    np.testing.assert_allclose(ens.select_action(obs, deterministic=True, seed=11),
                               (act_a + act_b) / 2, atol=1e-6)
    batch = {k: np.stack([v, v]) for k, v in obs.items()}  # a batch of two observations
    members = [m.select_action(batch, deterministic=True, seed=11) for m in (agent_a, agent_b)]
    np.testing.assert_allclose(ens.select_action(batch, deterministic=True, seed=11),
                               (members[0] + members[1]) / 2, atol=1e-6)


def test_an_ensemble_of_one_policy_twice_is_that_policy(checkpoints, obs):
    _, a, _, a2 = checkpoints
    single, _ = load_policy(a)
    assert not isinstance(single, PolicyEnsemble)
    twice, _ = load_policy([a, a2])
    np.testing.assert_allclose(twice.select_action(obs, deterministic=True, seed=4),
                               single.select_action(obs, deterministic=True, seed=4),
                               atol=1e-6)


def test_members_with_one_frozen_encoder_share_its_pass_and_others_do_not(
        checkpoints, obs, monkeypatch):
    _, a, b, _ = checkpoints
    (agent_a, _), (agent_b, _), (agent_c, _) = load_agent(a), load_agent(b), load_agent(b)
    assert agent_a.encoder.pointnet is not None  # the default config freezes a PointNet
    with torch.no_grad():  # member c's frozen PointNet differs: its stored form differs
        next(agent_c.encoder.pointnet.parameters()).add_(0.5)
    expected = np.mean([m.select_action(obs, deterministic=True, seed=7)
                        for m in (agent_a, agent_b, agent_c)], axis=0)
    calls = []
    for m in (agent_a, agent_b, agent_c):
        original = m.encoder.compact
        monkeypatch.setattr(m.encoder, "compact",
                            lambda batch, _f=original, _m=m: calls.append(_m) or _f(batch))
    ens = PolicyEnsemble([agent_a, agent_b, agent_c])
    assert ens.compact_leader == [0, 0, 2]
    np.testing.assert_allclose(ens.select_action(obs, deterministic=True, seed=7), expected,
                               atol=1e-6)
    assert calls == [agent_a, agent_c]  # one pass for a and b, one for c


def test_set_eval_sigma_reaches_every_member(checkpoints):
    _, a, b, _ = checkpoints
    ens, _ = load_policy([a, b])
    set_eval_sigma(ens, 1.0)
    assert ens.config.deploy_sigma == 1.0
    assert [m.config.deploy_sigma for m in ens.members] == [1.0, 1.0]


def test_load_policy_refuses_members_that_do_not_fit(checkpoints):
    d, a, b, _ = checkpoints
    with pytest.raises(ValueError, match="at least one"):
        load_policy([])
    with pytest.raises(ValueError, match="distinct"):
        load_policy([a, a])
    with pytest.raises(ValueError, match="at least 2"):
        PolicyEnsemble([object()])
    faucet = save_untrained(_config(0, family="faucet"), d / "faucet.pt")
    with pytest.raises(ValueError, match=r"faucet\.pt has env\.family 'faucet'"):
        load_policy([a, str(faucet)])
    planned = []
    for name, value in (("p0", 0.0), ("p1", 1.0)):
        ckpt = torch.load(b, map_location="cpu", weights_only=False)
        ckpt["planner"] = {"planner": {"net": {"w": torch.full((3,), value)}}}
        torch.save(ckpt, d / f"{name}.pt")
        planned.append(str(d / f"{name}.pt"))
    with pytest.raises(ValueError, match=r"p1\.pt holds other contact-planner weights"):
        load_policy(planned)
    with pytest.raises(ValueError, match=r"p0\.pt holds other contact-planner weights"):
        load_policy([a, planned[0]])  # a planner against none


def _evaluate(tmp_path, name: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "evaluate.py"),
                           "--out", str(tmp_path / f"{name}.json"), *args],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)


def test_evaluate_cli_runs_an_ensemble_the_same_in_one_process_two_or_the_diagram(
        checkpoints, tmp_path):
    _, a, b, _ = checkpoints
    reports = []
    for workers in (1, 2):
        res = _evaluate(tmp_path, f"w{workers}", "--checkpoint", a, b, "--workers",
                        str(workers), "--instances", INSTANCE, "laptop/unseen/000",
                        "--episodes-per-instance", "1", "--record-actions", "2")
        assert res.returncode == 0, res.stderr
        reports.append(json.loads((tmp_path / f"w{workers}.json").read_text()))
    res = _evaluate(tmp_path, "diagram", "--checkpoint", a, b, "--in-diagram",
                    "--instances", INSTANCE, "laptop/unseen/000",
                    "--episodes-per-instance", "1", "--record-actions", "2")
    assert res.returncode == 0, res.stderr
    diagram = json.loads((tmp_path / "diagram.json").read_text())
    serial, parallel = reports
    assert serial["checkpoint"] == [a, b]
    for split in ("seen", "unseen"):
        assert serial["splits"][split]["episodes"] == parallel["splits"][split]["episodes"]
        (ep,) = serial["splits"][split]["episodes"]
        assert ep["steps"] == 5 and len(ep["actions"]) == 2
        (dg,) = diagram["splits"][split]["episodes"]  # PolicySystem: the same actions
        np.testing.assert_allclose(dg["actions"], ep["actions"], atol=1e-5)
    bad = _evaluate(tmp_path, "bad", "--checkpoint", a, str(tmp_path / "none.pt"))
    assert bad.returncode == 2 and "none.pt" in bad.stderr
