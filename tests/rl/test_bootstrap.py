"""Pieces of oracle-bootstrapped DART (rl/bootstrap.py) on tiny synthetic data: the
Monte-Carlo returns, BC moves the actor to the demos' actions, the MC critic fits the
returns, mixed batches never rewrite the demos' actions, the config is off by default."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
import torch

from dart_drake.rl.bootstrap import bc_pretrain, critic_warm_start, mixed_train_step
from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, BootstrapConfig, load_train_config
from dart_drake.rl.demo_set import discounted_returns
from tests.rl.rl_helpers import filled_buffer, tiny_agent, tiny_demos


def test_discounted_returns_restart_at_each_episode():
    g = discounted_returns(np.array([1.0, 1.0, 1.0, 2.0, 2.0]), np.array([0, 0, 0, 1, 1]),
                           0.5)
    np.testing.assert_allclose(g, [1.75, 1.5, 1.0, 3.0, 2.0])


def test_bc_moves_the_actor_to_the_demo_actions_and_mc_fits_the_returns():
    torch.manual_seed(0)
    agent = tiny_agent(seed=0)
    demos = tiny_demos(agent)
    rng = np.random.default_rng(0)
    stored = demos.buffer.gather(np.arange(16))["obs"]
    before = np.abs(agent.act_stored(stored, deterministic=True) - [0.6, -0.4, 0.2]).mean()
    m = bc_pretrain(agent, demos, 1000, 32, rng, log_every=50)
    after = np.abs(agent.act_stored(stored, deterministic=True) - [0.6, -0.4, 0.2]).mean()
    assert after < 0.1 < before, (before, after, m)
    w = critic_warm_start(agent, demos, 1000, 32, rng, log_every=50)
    b = demos.buffer.gather(np.arange(len(demos)))
    with torch.no_grad():
        from dart_drake.rl.encoder import to_tensors

        o = agent.encoder(to_tensors(b["obs"]))
        q1, _ = agent.critic(o, torch.as_tensor(b["actions"]))
        qt, _ = agent.critic_target(o, torch.as_tensor(b["actions"]))
    err = np.abs(q1.numpy() - demos.returns).mean()
    const = np.abs(demos.returns.mean() - demos.returns).mean()  # the best constant's
    assert err < 0.5 * const, (err, const, w)
    torch.testing.assert_close(q1, qt)  # the target is a copy after the warm start


def _bc_weights(agent):
    from dart_drake.rl.bootstrap import bc_weights

    return [p.detach().clone() for p in bc_weights(agent)]


def test_bc_ema_averages_the_iterates_and_keeps_the_last_one_for_on_raw():
    """Two plain BC steps give the iterates w1, w2; the EMA run from the same seeds ends
    on the warm-up average of (w0, w1, w2) computed here by hand, and ``on_raw`` sees w2
    (the average changes nothing of the training trajectory)."""
    def run(ema, steps):
        torch.manual_seed(0)
        agent = tiny_agent(seed=0)
        demos, rng = tiny_demos(agent), np.random.default_rng(3)
        seen = {}
        w0 = _bc_weights(agent)
        ws = []
        for n in steps:
            bc_pretrain(agent, demos, n, 16, rng, ema=ema,
                        on_raw=lambda: seen.setdefault("raw", _bc_weights(agent)))
            ws.append(_bc_weights(agent))
        return w0, ws, seen.get("raw")

    w0, (w1, w2), raw = run(0.0, [1, 1])
    assert raw is None  # no average, no second checkpoint
    _, (avg,), raw = run(0.99, [2])
    for a, b in zip(raw, w2, strict=True):
        torch.testing.assert_close(a, b)
    d0, d1 = 0.1, 2.0 / 11.0  # min(0.99, (1 + k) / (10 + k)) at k = 0, 1
    for a, x0, x1, x2 in zip(avg, w0, w1, w2, strict=True):
        s1 = d0 * x0 + (1 - d0) * x1
        torch.testing.assert_close(a, d1 * s1 + (1 - d1) * x2)
    assert max(float((a - b).abs().max()) for a, b in zip(avg, w2, strict=True)) > 1e-6


def test_mixed_step_improves_online_rows_only():
    torch.manual_seed(0)
    agent = tiny_agent(seed=0, action_steps=5, action_lr=0.1)
    demos, buf = tiny_demos(agent), filled_buffer(agent, 256)
    before_online = buf.policy_actions[:256].copy()
    rng = np.random.default_rng(0)
    for _ in range(3):
        m = mixed_train_step(agent, buf, demos, 32, 0.25, rng)
    assert np.isfinite(m["train/critic_loss"])
    np.testing.assert_array_equal(demos.buffer.policy_actions, demos.buffer.actions)
    assert np.abs(buf.policy_actions[:256] - before_online).max() > 1e-3  # improved
    # with improve_demo_actions the demo rows' targets move, still not written back
    batch_rows = []
    orig = agent.update

    def spy(batch, **kw):
        out = orig(batch, **kw)
        batch_rows.append(batch)
        return out
    agent.update = spy
    mixed_train_step(agent, buf, demos, 32, 0.25, rng, improve_demo_actions=True)
    b = batch_rows[-1]
    assert "keep_actions" not in b
    assert np.abs(b["improved_actions"][24:] - b["policy_actions"][24:]).max() > 1e-3
    np.testing.assert_array_equal(demos.buffer.policy_actions, demos.buffer.actions)


def test_critic_only_step_trains_the_critic_and_leaves_actor_encoder_and_buffer():
    agent = tiny_agent(seed=2)
    demos = tiny_demos(agent)
    buf = filled_buffer(agent, 256, seed=2)
    stored = buf.policy_actions.copy()
    frozen = {n: p.detach().clone() for n, p in [*agent.actor.named_parameters(),
                                                  *agent.encoder.named_parameters()]}
    critic = [p.detach().clone() for p in agent.critic.parameters()]
    target = [p.detach().clone() for p in agent.critic_target.parameters()]
    rng = np.random.default_rng(0)
    for _ in range(3):
        m = mixed_train_step(agent, buf, demos, 32, 0.25, rng, critic_only=True)
    assert m["train/critic_only"] == 1.0 and "train/diffusion_loss" not in m
    for n, p in [*agent.actor.named_parameters(), *agent.encoder.named_parameters()]:
        assert torch.equal(p, frozen[n]), n
    assert any(not torch.equal(a, b) for a, b in zip(critic, agent.critic.parameters(),
                                                        strict=True))
    assert any(not torch.equal(a, b) for a, b in zip(target,
                                                        agent.critic_target.parameters(),
                                                        strict=True))
    np.testing.assert_array_equal(buf.policy_actions, stored)
    assert agent.num_updates == 3
    # then a full update moves the actor again
    mixed_train_step(agent, buf, demos, 32, 0.25, rng)
    assert any(not torch.equal(p, frozen[n]) for n, p in agent.actor.named_parameters())


def test_bootstrap_off_by_default_and_validated():
    assert not load_train_config(filename=str(DEFAULT_TRAIN_CONFIG)).bootstrap.enabled
    with pytest.raises(ValueError, match="demos"):
        BootstrapConfig(enabled=True)
    with pytest.raises(ValueError, match="demo_share"):
        BootstrapConfig(demo_share=1.0)
    with pytest.raises(ValueError, match="critic_only_updates"):
        BootstrapConfig(critic_only_updates=-1)
    with pytest.raises(ValueError, match="critic_warm_start"):
        BootstrapConfig(critic_warm_start="td")
    with pytest.raises(ValueError, match="bc_ema.*1.0"):
        BootstrapConfig(bc_ema=1.0)


class _EchoEnv(gym.Env):
    """A minimal env: the observation is the last executed action."""

    observation_space = gym.spaces.Box(-1, 1, (3,))
    action_space = gym.spaces.Box(-1, 1, (3,))

    def reset(self, seed=None, options=None):
        return {"a": np.zeros(3)}, {}

    def step(self, a):
        return {"a": np.array(a)}, 0.0, False, False, {"functional_contact_count": 1,
                                                      "functional_contact_sum_B": a}



def test_recording_env_labels_clean_actions_and_disturbs_the_executed_ones():
    from dart_drake.rl.demos import RecordingEnv

    runs = []
    for _ in range(2):
        env = RecordingEnv(_EchoEnv(), action_noise=0.3)
        env.reset(seed=5)
        for a in ([0.2, 1.5, -0.1], [0.0, 0.0, 0.0]):
            env.step(np.array(a))
        runs.append(env)
    a, b = runs
    np.testing.assert_allclose(a.labels[0], [0.2, 1.0, -0.1])  # clipped oracle action
    assert a.clipped == 1
    np.testing.assert_array_equal(a.actions[1], b.actions[1])  # seeded by the episode
    assert np.abs(a.actions[1] - a.labels[1]).max() > 0.01  # disturbed
    np.testing.assert_allclose(a.obs[2]["a"], a.actions[1])  # the executed one was sent
    assert np.abs(np.stack(a.actions)).max() <= 1.0


def test_every_family_has_a_bootstrap_config_with_its_budget():
    from pathlib import Path

    from dart_drake.families import family_names

    root = Path(__file__).resolve().parents[2] / "configs" / "dart_bootstrap"
    for fam in ("toilet", "faucet", "laptop", "trashcan", "dispenser", "box", "bucket",
                "drawer"):
        assert fam in family_names()
        c = load_train_config(filename=str(root / f"{fam}.yaml"))
        b = c.bootstrap
        assert c.env.family == fam and b.enabled and b.demos == f"runs/demos/{fam}"
        assert b.bc_updates > 0 and b.critic_updates > 0 and c.env_steps > 0
        assert b.demo_episodes_per_instance > 0 and "min" in c.reason


def test_part_frame_dgt_needs_demos_that_store_it():
    from dart_drake.rl.bootstrap import episode_dgt

    ep = {"instance": "box/seen/000", "seed": 3, "dgt": np.ones(3), "dgt_part": None,
          "has_dgt_part": False}
    np.testing.assert_array_equal(episode_dgt(ep, "world"), np.ones(3))
    with pytest.raises(ValueError, match="'box/seen/000' seed 3 has none"):
        episode_dgt(ep, "part")
    ep.update(has_dgt_part=True, dgt_part=np.full(3, np.nan))  # the env gave no part sum
    with pytest.raises(ValueError, match="ep.dgt_part"):
        episode_dgt(ep, "part")
    ep["dgt_part"] = np.zeros(3)
    np.testing.assert_array_equal(episode_dgt(ep, "part"), np.zeros(3))


def test_a_demo_directory_named_twice_is_an_error_that_names_it(tmp_path):
    with pytest.raises(ValueError, match="more than once.*rows would enter BC twice"):
        BootstrapConfig(enabled=True, demos="runs/d", dagger=["runs/e", "runs/./d"])
    BootstrapConfig(enabled=True, demos="runs/d", dagger=["runs/e"])  # distinct: fine
    # train.py --dagger DIR with DIR already in the config's bootstrap.dagger
    extra = tmp_path / "extra"
    extra.mkdir()
    (extra / "manifest.json").write_text("{}")
    cfg = tmp_path / "c.yaml"
    cfg.write_text(f"bootstrap:\n  enabled: true\n  demos: {tmp_path / 'demos'}\n"
                   f"  dagger:\n  - {extra}\n")
    r = subprocess.run([sys.executable, "scripts/train.py", "--config", str(cfg),
                        "--dagger", str(extra), "--steps", "0", "--out",
                        str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "more than once" in r.stderr and str(extra) in r.stderr, \
        r.stderr
    assert not (tmp_path / "out").exists()
