"""Diffusion actor building blocks: step embedding, noise estimator ε_ξ, twin Q critic.

- :class:`SinusoidalEmbedding` — the transformer sinusoid of the step index.
- :class:`NoiseEstimator` — ε_ξ(a_t, ǒ, t): concat(a_t, ǒ, emb(t)) → 3 × (256, Mish) →
  action dim, with emb(t) = sinusoid(16) → 32 → Mish → 16 (the DIPO / Diffusion-QL MLP).
- :class:`TwinQ` — two independent MLP critics Q(ǒ, a) (3 × 256, Mish); outputs (B,).
- :class:`DiffusionActor` — samples actions with the K-step reverse chain of
  :class:`~dart_drake.nn.diffusion.DDPMScheduler` (σ = 1 while exploring, σ = 0 when
  deployed), clipped to [−1, 1], and gives the denoising loss
  E‖z − ε_ξ(√ᾱ_t a + √(1−ᾱ_t) z, ǒ, t)‖² with t uniform over the K steps
  (``prediction="epsilon"``, the paper's and DIPO's). ``prediction="sample"``: the same
  network predicts the clean action â_0 = tanh(f(a_t, ǒ, t)) and the loss is
  E‖a − â_0‖²; the reverse chain uses ε = (a_t − √ᾱ_t â_0)/√(1 − ᾱ_t), so sampling, σ and
  clipping are unchanged. Up to the tanh, per step t it is the ε loss weighted by
  (1 − ᾱ_t)/ᾱ_t: at the high-noise steps, where ε ≈ a_t and the ε loss says little
  about the action, it still regresses the action on ǒ (measured on the Laptop demos:
  results/train/dart_bootstrap_laptop_pilot/diagnostics/README.md).

ǒ is the already-encoded observation vector (PointNet feature, LTL feature, MPO,
proprioception), built by the learner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import torch
from torch import nn

from dart_drake.nn.diffusion import DDPMScheduler, SchedulerConfig


class SinusoidalEmbedding(nn.Module):
    """t (B,) → (B, dim): [sin(t ω_i), cos(t ω_i)], ω_i = 10000^(−i/(dim/2 − 1))."""

    def __init__(self, dim: int) -> None:
        super().__init__()
        if dim < 4 or dim % 2:
            raise ValueError(f"dim must be an even int >= 4, got {dim!r}")
        half = dim // 2
        freqs = torch.exp(-math.log(10000.0) * torch.arange(half) / (half - 1))
        self.register_buffer("freqs", freqs, persistent=False)

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        arg = t.to(self.freqs.dtype).unsqueeze(-1) * self.freqs
        return torch.cat([arg.sin(), arg.cos()], dim=-1)


def mlp(in_dim: int, hidden: int, layers: int, out_dim: int,
        act: type[nn.Module] = nn.Mish) -> nn.Sequential:
    """``layers`` hidden Linear+act blocks of width ``hidden``, then Linear → out_dim."""
    mods: list[nn.Module] = []
    for _ in range(layers):
        mods += [nn.Linear(in_dim, hidden), act()]
        in_dim = hidden
    mods.append(nn.Linear(in_dim, out_dim))
    return nn.Sequential(*mods)


class NoiseEstimator(nn.Module):
    """ε_ξ(a_t, ǒ, t) → (B, act_dim)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int = 256, layers: int = 3,
                 t_dim: int = 16) -> None:
        super().__init__()
        self.time_mlp = nn.Sequential(SinusoidalEmbedding(t_dim), nn.Linear(t_dim, 2 * t_dim),
                                      nn.Mish(), nn.Linear(2 * t_dim, t_dim))
        self.net = mlp(obs_dim + act_dim + t_dim, hidden, layers, act_dim)

    def forward(self, a_t: torch.Tensor, obs: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([a_t, obs, self.time_mlp(t)], dim=-1))


class TwinQ(nn.Module):
    """Two critics; forward(obs, act) → (q1 (B,), q2 (B,))."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int = 256, layers: int = 3) -> None:
        super().__init__()
        self.q1 = mlp(obs_dim + act_dim, hidden, layers, 1)
        self.q2 = mlp(obs_dim + act_dim, hidden, layers, 1)

    def forward(self, obs: torch.Tensor, act: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        x = torch.cat([obs, act], dim=-1)
        return self.q1(x).squeeze(-1), self.q2(x).squeeze(-1)

    def q_min(self, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
        q1, q2 = self(obs, act)
        return torch.minimum(q1, q2)


PREDICTIONS = ("epsilon", "sample")


@dataclass
class DiffusionActorConfig:
    """Sizes of :class:`DiffusionActor`; ``scheduler`` holds K, schedule and variance."""

    obs_dim: int
    act_dim: int
    hidden: int = 256
    layers: int = 3
    t_dim: int = 16
    scheduler: SchedulerConfig = field(default_factory=SchedulerConfig)
    prediction: str = "epsilon"

    def __post_init__(self) -> None:
        for name in ("obs_dim", "act_dim", "hidden", "layers", "t_dim"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be a positive int, got {v!r}")
        if self.prediction not in PREDICTIONS:
            raise ValueError(f"prediction must be one of {PREDICTIONS}, got "
                             f"{self.prediction!r}")
        if isinstance(self.scheduler, dict):
            self.scheduler = SchedulerConfig(**self.scheduler)


class DiffusionActor(nn.Module):
    """Diffusion policy π(a | ǒ) over actions in [−1, 1]^act_dim."""

    def __init__(self, config: DiffusionActorConfig) -> None:
        super().__init__()
        self.config = config
        self.scheduler = DDPMScheduler(config.scheduler)
        self.eps = NoiseEstimator(config.obs_dim, config.act_dim, config.hidden,
                                  config.layers, config.t_dim)

    @property
    def num_steps(self) -> int:
        return self.scheduler.num_steps

    def sample(self, obs: torch.Tensor, sigma: float = 1.0,
               generator: torch.Generator | None = None,
               x_init: torch.Tensor | None = None) -> torch.Tensor:
        """Actions (B, act_dim) by K reverse steps; σ = 1 explore, σ = 0 deploy."""
        shape = (obs.shape[0], self.config.act_dim)
        a = self.scheduler.sample(lambda x, t: self.epsilon(x, obs, t), shape, sigma,
                                  generator, obs.device, x_init)
        return a.clamp(-1.0, 1.0)

    def clean_action(self, a_t: torch.Tensor, obs: torch.Tensor, t: torch.Tensor
                     ) -> torch.Tensor:
        """â_0 of ``prediction="sample"``: tanh of the network's output."""
        return torch.tanh(self.eps(a_t, obs, t))

    def epsilon(self, a_t: torch.Tensor, obs: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        """ε(a_t, ǒ, t) for the reverse chain: the network's output, or derived from its
        clean-action prediction (``prediction="sample"``)."""
        if self.config.prediction == "epsilon":
            return self.eps(a_t, obs, t)
        return self.scheduler.eps_from_x0(a_t, self.clean_action(a_t, obs, t), t)

    @torch.no_grad()
    def act(self, obs: torch.Tensor, deterministic: bool = False,
            generator: torch.Generator | None = None) -> torch.Tensor:
        """No-grad sampling: σ = 0 when ``deterministic`` (deployment), else σ = 1.

        σ = 0 removes the per-step noise only; the chain still starts from N(0, I), so
        pass a seeded ``generator`` for repeatable actions.
        """
        return self.sample(obs, 0.0 if deterministic else 1.0, generator)

    def loss(self, actions: torch.Tensor, obs: torch.Tensor,
             generator: torch.Generator | None = None,
             weights: torch.Tensor | None = None) -> torch.Tensor:
        """Denoising loss (ε or â_0 regression, ``config.prediction``); optional
        per-sample ``weights`` (B,) (e.g. QVPO's)."""
        b = actions.shape[0]
        t = torch.randint(0, self.num_steps, (b,), generator=generator, device=actions.device)
        z = torch.randn(actions.shape, generator=generator, device=actions.device,
                        dtype=actions.dtype)
        a_t = self.scheduler.add_noise(actions, z, t)
        if self.config.prediction == "epsilon":
            per = ((self.eps(a_t, obs, t) - z) ** 2).mean(dim=-1)
        else:
            per = ((self.clean_action(a_t, obs, t) - actions) ** 2).mean(dim=-1)
        return per.mean() if weights is None else (weights * per).mean()
