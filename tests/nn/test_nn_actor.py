"""Diffusion actor blocks: step embedding, noise estimator, twin Q, sampling and loss."""

import math

import pytest
import torch

from dart_drake.nn.actor import (
    DiffusionActor,
    DiffusionActorConfig,
    NoiseEstimator,
    SinusoidalEmbedding,
    TwinQ,
)
from dart_drake.nn.diffusion import SchedulerConfig


def test_sinusoidal_embedding_values():
    emb = SinusoidalEmbedding(8)
    t = torch.tensor([0, 3])
    e = emb(t)
    assert e.shape == (2, 8)
    freqs = [10000 ** (-i / 3) for i in range(4)]
    expect = [math.sin(3 * f) for f in freqs] + [math.cos(3 * f) for f in freqs]
    assert torch.allclose(e[1], torch.tensor(expect), atol=1e-6)
    assert torch.allclose(e[0], torch.tensor([0.0] * 4 + [1.0] * 4))


def test_noise_estimator_and_twin_q_architecture():
    net = NoiseEstimator(obs_dim=10, act_dim=4)
    lin = [m for m in net.net if isinstance(m, torch.nn.Linear)]
    assert [m.out_features for m in lin] == [256, 256, 256, 4]
    assert lin[0].in_features == 10 + 4 + 16
    assert sum(isinstance(m, torch.nn.Mish) for m in net.net) == 3
    out = net(torch.randn(5, 4), torch.randn(5, 10), torch.randint(0, 5, (5,)))
    assert out.shape == (5, 4)
    q = TwinQ(10, 4)
    q1, q2 = q(torch.randn(5, 10), torch.randn(5, 4))
    assert q1.shape == q2.shape == (5,)
    assert not torch.allclose(q1, q2)  # independent heads
    assert torch.equal(q.q_min(torch.zeros(1, 10), torch.zeros(1, 4)),
                       torch.minimum(*q(torch.zeros(1, 10), torch.zeros(1, 4))))


def test_actor_sampling_seeded_clipped_and_sigma():
    torch.manual_seed(0)
    actor = DiffusionActor(DiffusionActorConfig(6, 3, hidden=32,
                                                scheduler=SchedulerConfig(5)))
    obs = torch.randn(64, 6)
    a1 = actor.act(obs, generator=torch.Generator().manual_seed(7))
    a2 = actor.act(obs, generator=torch.Generator().manual_seed(7))
    a3 = actor.act(obs, generator=torch.Generator().manual_seed(8))
    assert a1.shape == (64, 3) and torch.equal(a1, a2) and not torch.equal(a1, a3)
    assert a1.abs().max() <= 1.0
    # σ = 0 with the same initial noise is deterministic given x_init and differs from σ = 1
    x0 = torch.randn(64, 3, generator=torch.Generator().manual_seed(1))
    d1 = actor.sample(obs, 0.0, torch.Generator().manual_seed(2), x_init=x0)
    d2 = actor.sample(obs, 0.0, torch.Generator().manual_seed(3), x_init=x0)
    s1 = actor.sample(obs, 1.0, torch.Generator().manual_seed(2), x_init=x0)
    assert torch.equal(d1, d2) and not torch.allclose(d1, s1)


def test_actor_learns_conditional_target():
    """Behaviour-cloning toy: a = 0.8 tanh(obs); the σ = 0 chain recovers it."""
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(0)
    actor = DiffusionActor(DiffusionActorConfig(2, 2, hidden=64,
                                                scheduler=SchedulerConfig(5, "vp")))
    opt = torch.optim.Adam(actor.parameters(), lr=3e-3)
    first = None
    for _ in range(600):
        obs = torch.randn(256, 2, generator=g)
        target = 0.8 * torch.tanh(obs)
        loss = actor.loss(target, obs, g)
        first = loss.item() if first is None else first
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert loss.item() < 0.5 * first
    obs = torch.tensor([[1.0, -1.0], [-1.0, 1.0], [0.7, 0.8]]).repeat(20, 1)
    a = actor.act(obs, deterministic=True, generator=torch.Generator().manual_seed(0))
    assert (a - 0.8 * torch.tanh(obs)).abs().max() < 0.1


def test_weighted_loss_and_config_validation():
    actor = DiffusionActor(DiffusionActorConfig(3, 2, hidden=16))
    a, o = torch.zeros(4, 2), torch.zeros(4, 3)
    l0 = actor.loss(a, o, torch.Generator().manual_seed(0), weights=torch.zeros(4))
    assert l0.item() == 0.0
    l1 = actor.loss(a, o, torch.Generator().manual_seed(0))
    l2 = actor.loss(a, o, torch.Generator().manual_seed(0), weights=torch.full((4,), 2.0))
    assert l2.item() == pytest.approx(2 * l1.item(), rel=1e-6)
    with pytest.raises(ValueError, match="act_dim"):
        DiffusionActorConfig(3, 0)
    cfg = DiffusionActorConfig(3, 2, scheduler={"num_steps": 7})
    assert DiffusionActor(cfg).num_steps == 7


def test_sample_prediction_chain_ends_on_the_predicted_clean_action():
    """prediction="sample": the last reverse step's mean is â_0 itself (ᾱ_{−1} = 1), so a
    network that always predicts c gives exactly c, with σ = 0 and σ = 1 alike."""
    actor = DiffusionActor(DiffusionActorConfig(3, 2, hidden=16, prediction="sample"))
    c = torch.tensor([0.3, -0.9])
    actor.eps.forward = lambda a_t, obs, t: torch.atanh(c).expand(a_t.shape[0], 2)
    obs = torch.randn(5, 3)
    for sigma in (0.0, 1.0):
        a = actor.sample(obs, sigma, torch.Generator().manual_seed(4))
        assert torch.allclose(a, c.expand(5, 2), atol=1e-5)
    # the ε handed to the chain is the one whose clean-action estimate is c
    a_t, t = torch.randn(5, 2), torch.full((5,), 3)
    x0 = actor.scheduler.predict_x0(a_t, actor.epsilon(a_t, obs, t), t)
    assert torch.allclose(x0, c.expand(5, 2), atol=1e-5)
    with pytest.raises(ValueError, match="prediction"):
        DiffusionActorConfig(3, 2, prediction="x0")


def _bc_error(prediction: str, updates: int) -> float:
    """σ = 0 error after BC on a saturated, obs-dependent target (like the oracle's arm
    commands, which sit at ±1 and flip with the object's pose)."""
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(0)
    actor = DiffusionActor(DiffusionActorConfig(4, 3, hidden=64, prediction=prediction))
    opt = torch.optim.Adam(actor.parameters(), lr=1e-3)
    w = torch.randn(4, 3, generator=g)

    def target(o):
        return torch.tanh(4.0 * o @ w)
    for _ in range(updates):
        obs = torch.randn(256, 4, generator=g)
        loss = actor.loss(target(obs), obs, g)
        opt.zero_grad()
        loss.backward()
        opt.step()
    obs = torch.randn(512, 4, generator=torch.Generator().manual_seed(99))
    a = actor.act(obs, deterministic=True, generator=torch.Generator().manual_seed(0))
    return float((a - target(obs)).abs().mean())


def test_sample_prediction_clones_a_saturated_target_better_than_epsilon():
    eps_err, sample_err = _bc_error("epsilon", 800), _bc_error("sample", 800)
    print(f"epsilon {eps_err:.4f} sample {sample_err:.4f}")
    assert sample_err < 0.08 and sample_err < 0.7 * eps_err
