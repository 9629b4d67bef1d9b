"""DART update: action improvement (Eq. 11) on a known concave Q with buffer write-back;
checkpoint -> resume gives the identical next update."""

import copy

import numpy as np
import pytest
import torch
from rl_helpers import PROP, filled_buffer, tiny_agent
from torch import nn

from dart_drake.rl.config import DartConfig
from dart_drake.rl.dart import improve_actions


def _target(obs: torch.Tensor) -> torch.Tensor:
    """a*(ǒ) in (−0.8, 0.8)³ from the proprioception part of ǒ."""
    return 0.8 * torch.tanh(obs[:, -PROP:][:, :3])


class ConcaveQ(nn.Module):
    """Q(ǒ, a) = b − ‖a − a*(ǒ)‖² (both heads); argmax a*(ǒ) whatever b."""

    def __init__(self) -> None:
        super().__init__()
        self.bias = nn.Parameter(torch.zeros(()))

    def forward(self, obs, act):
        q = self.bias - ((act - _target(obs)) ** 2).sum(-1)
        return q, q

    def q_min(self, obs, act):
        return self(obs, act)[0]


def test_improve_actions_climbs_to_the_argmax_and_stays_in_bounds():
    g = torch.Generator().manual_seed(0)
    obs = torch.randn(64, 10, generator=g)
    target = 0.8 * torch.tanh(obs[:, :3])
    a0 = torch.rand(64, 3, generator=g) * 2 - 1

    def q(o, a):
        return -((a - 0.8 * torch.tanh(o[:, :3])) ** 2).sum(-1)

    a = improve_actions(q, obs, a0, lr=0.03, steps=150, max_grad_norm=0.3)
    assert (a - target).abs().max() < 0.02
    assert (a0 - target).abs().max() > 0.5  # it had far to go
    # the argmax outside the box: ends on the bound, never beyond
    a_out = improve_actions(lambda o, x: -((x - 3.0) ** 2).sum(-1), obs, a0, 0.05, 100, 1.0)
    assert torch.allclose(a_out, torch.ones_like(a_out))
    # zero steps change nothing
    assert torch.equal(improve_actions(q, obs, a0, 0.03, 0, 0.3), a0)


def test_train_step_writes_improved_actions_back_and_keeps_executed_actions():
    agent = tiny_agent(action_steps=150, action_lr=0.03)
    agent.critic, agent.critic_target = ConcaveQ(), ConcaveQ().requires_grad_(False)
    agent.critic_opt = torch.optim.Adam(agent.critic.parameters(), lr=1e-3)
    buf = filled_buffer(agent, 256)
    executed = buf.actions.copy()
    rng = np.random.default_rng(0)
    batch = buf.sample(128, rng)
    metrics = agent.update(batch)
    buf.write_actions(batch["index"], batch["improved_actions"])
    idx = np.unique(batch["index"])
    with torch.no_grad():
        prop = torch.from_numpy(buf.obs["proprio"][idx])
        target = (0.8 * torch.tanh(prop[:, :3])).numpy()
    assert np.abs(buf.policy_actions[idx] - target).max() < 0.02
    assert np.array_equal(buf.actions, executed)  # the critic's data is untouched
    untouched = np.setdiff1d(np.arange(len(buf)), idx)
    assert np.array_equal(buf.policy_actions[untouched], executed[untouched])
    assert metrics["train/action_improvement_gain"] > 0.1


def test_update_metrics_and_target_network_moves_by_tau():
    agent = tiny_agent(tau=0.5)
    buf = filled_buffer(agent)
    before = [p.clone() for p in agent.critic_target.parameters()]
    metrics = agent.train_step(buf, 64, np.random.default_rng(1))
    for key in ("train/critic_loss", "train/diffusion_loss", "train/q_mean",
                "train/action_improvement_gain"):
        assert np.isfinite(metrics[key]), key
    for b, pt, p in zip(before, agent.critic_target.parameters(), agent.critic.parameters(),
                        strict=True):
        assert torch.allclose(pt, 0.5 * b + 0.5 * p, atol=1e-6)
    # the LTL Transformer gets gradients (trained by the RL losses)
    assert any(p.grad is not None and p.grad.abs().sum() > 0
               for p in agent.encoder.ltl.parameters())


def test_terminated_cuts_bootstrap_truncation_does_not():
    agent = tiny_agent(gamma=0.9)
    buf = filled_buffer(agent, 64)
    batch = buf.gather(np.arange(64))
    batch["rewards"][:] = 1.0
    batch["terminated"][:] = True
    agent.update(copy.deepcopy(batch))
    # with every transition terminal the TD target is exactly r
    m = agent.update(copy.deepcopy(batch))
    assert m["train/target_mean"] == pytest.approx(1.0, abs=1e-6)
    batch["terminated"][:] = False
    m = agent.update(copy.deepcopy(batch))
    assert m["train/target_mean"] != pytest.approx(1.0, abs=1e-3)


def test_checkpoint_resume_gives_identical_next_update(tmp_path):
    agent = tiny_agent(seed=3)
    buf = filled_buffer(agent)
    rng = np.random.default_rng(0)
    for _ in range(3):
        agent.train_step(buf, 32, rng)
    torch.save(agent.state_dict(), tmp_path / "ckpt.pt")
    batch = buf.sample(32, rng)
    resumed = tiny_agent(seed=99)  # different init: everything must come from the file
    resumed.load_state_dict(torch.load(tmp_path / "ckpt.pt", weights_only=False))
    m1 = agent.update(copy.deepcopy(batch))
    m2 = resumed.update(copy.deepcopy(batch))
    assert m1 == m2
    for (n1, p1), (n2, p2) in zip(agent.nets.state_dict().items(),
                                  resumed.nets.state_dict().items(), strict=True):
        assert n1 == n2 and torch.equal(p1, p2), n1
    a1 = agent.act_stored(batch["obs"])
    a2 = resumed.act_stored(batch["obs"])
    assert np.array_equal(a1, a2)


def test_select_action_seeded_is_repeatable_and_deterministic_differs_from_explore():
    agent = tiny_agent()
    rng = np.random.default_rng(0)
    from rl_helpers import random_stored
    st = random_stored(rng, 4)
    obs = {"proprioception": st["proprio"], "ltl_tokens": st["ltl_tokens"].astype(np.int64),
           "mpo": st["mpo"]}
    a = agent.select_action(obs, deterministic=True, seed=5)
    assert a.shape == (4, 3) and np.all(np.abs(a) <= 1)
    assert np.array_equal(a, agent.select_action(obs, deterministic=True, seed=5))
    single = agent.select_action({k: v[0] for k, v in obs.items()}, deterministic=True, seed=5)
    assert single.shape == (3,)
    assert not np.array_equal(a, agent.select_action(obs, deterministic=False, seed=5))


def test_critic_encoder_grad_false_keeps_the_td_loss_out_of_the_encoder():
    def encoder_grad(flag: bool) -> float:
        agent = tiny_agent(seed=3, critic_encoder_grad=flag)
        buf = filled_buffer(agent, seed=3)
        # the denoising loss contributes nothing: what the encoder gets is the critic's
        agent.actor.loss = lambda a, o, g: o.sum() * 0.0 + sum(
            p.sum() * 0.0 for p in agent.actor.parameters())
        agent.update(buf.sample(64, np.random.default_rng(0)))
        return sum(float(p.grad.abs().sum()) for p in agent.encoder.trainable_parameters()
                   if p.grad is not None)

    assert encoder_grad(True) > 1e-6
    assert encoder_grad(False) == 0.0


def test_critic_encoder_grad_must_be_a_bool():
    with pytest.raises(ValueError, match="critic_encoder_grad"):
        DartConfig(critic_encoder_grad="no")
