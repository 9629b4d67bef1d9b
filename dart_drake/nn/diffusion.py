"""A small DDPM / VP noise scheduler for the diffusion actor (paper Sec. III-E).

Indexing: diffusion step ``t`` runs 0 … K−1 with t = K−1 the noisiest; the paper's
denoising iteration k (â_0 = noise → â_K = action) uses ``t = K − 1 − k``.

Forward (closed form):  a_t = √ᾱ_t a_0 + √(1 − ᾱ_t) z,   ᾱ_t = Π_{s≤t} α_s,  α = 1 − β.

Reverse step (paper Eq. "simplified action form"):

    a_{t−1} = 1/√α_t · (a_t − (1 − α_t)/√(1 − ᾱ_t) · ε(a_t, ǒ, t)) + σ · s_t · z

with σ = 1 while training/exploring and σ = 0 at deployment. The noise scale s_t is
``variance="paper"``: √((1 − α_t)/α_t) as printed in the paper, ``"beta"``: √β_t (DDPM
σ² = β), or ``"posterior"``: √β̃_t, β̃_t = β_t (1 − ᾱ_{t−1})/(1 − ᾱ_t) (DDPM's posterior,
what Diffusion-QL/DIPO sample with). No noise is added on the last step (t = 0).

With ``clip_sample=c`` the predicted clean sample â_0 = (a_t − √(1−ᾱ_t) ε)/√ᾱ_t is
clipped to [−c, c] and the mean is the posterior mean of q(a_{t−1} | a_t, â_0); without
clipping that mean equals the paper's expression exactly. The final sample is clipped
to [−c, c] too.

Beta schedules: ``"vp"`` (the discretised VP-SDE of Song et al. that Diffusion-QL uses:
α_t = exp(−β_min/K − ½(β_max − β_min)(2t + 1)/K²), t zero-based), ``"linear"`` and
``"cosine"`` (Nichol & Dhariwal).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import torch

SCHEDULES = ("vp", "linear", "cosine")
VARIANCES = ("paper", "beta", "posterior")


def vp_beta_schedule(num_steps: int, beta_min: float = 0.1, beta_max: float = 10.0
                     ) -> torch.Tensor:
    """β_t of the discretised variance-preserving SDE, t = 0 … K−1 (float64)."""
    k = num_steps
    t = torch.arange(k, dtype=torch.float64)
    alpha = torch.exp(-beta_min / k - 0.5 * (beta_max - beta_min) * (2 * t + 1) / k**2)
    return 1.0 - alpha


def linear_beta_schedule(num_steps: int, beta_start: float = 1e-4, beta_end: float = 2e-2
                         ) -> torch.Tensor:
    """β linearly spaced (DDPM); the endpoints are scaled by 1000/K for short chains."""
    scale = 1000.0 / num_steps
    return torch.linspace(beta_start * scale, min(beta_end * scale, 0.999), num_steps,
                          dtype=torch.float64)


def cosine_beta_schedule(num_steps: int, s: float = 0.008) -> torch.Tensor:
    """β from ᾱ(t) = cos²((t/K + s)/(1 + s) · π/2), clipped to ≤ 0.999."""
    x = torch.arange(num_steps + 1, dtype=torch.float64) / num_steps
    f = torch.cos((x + s) / (1 + s) * math.pi / 2) ** 2
    ab = f / f[0]
    return (1 - ab[1:] / ab[:-1]).clamp(max=0.999)


@dataclass
class SchedulerConfig:
    """Noise scheduler settings (see the module docstring)."""

    num_steps: int = 5
    schedule: str = "vp"
    variance: str = "paper"
    clip_sample: float | None = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.num_steps, int) or self.num_steps < 1:
            raise ValueError(f"num_steps must be a positive int, got {self.num_steps!r}")
        if self.schedule not in SCHEDULES:
            raise ValueError(f"schedule must be one of {SCHEDULES}, got {self.schedule!r}")
        if self.variance not in VARIANCES:
            raise ValueError(f"variance must be one of {VARIANCES}, got {self.variance!r}")
        if self.clip_sample is not None and not self.clip_sample > 0:
            raise ValueError(f"clip_sample must be > 0 or None, got {self.clip_sample!r}")


EpsFn = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]


class DDPMScheduler:
    """Coefficients and the forward / reverse steps for K diffusion steps."""

    def __init__(self, config: SchedulerConfig | None = None) -> None:
        self.config = cfg = config or SchedulerConfig()
        k = cfg.num_steps
        betas = {"vp": vp_beta_schedule, "linear": linear_beta_schedule,
                 "cosine": cosine_beta_schedule}[cfg.schedule](k)
        alphas = 1.0 - betas
        abar = torch.cumprod(alphas, 0)
        abar_prev = torch.cat([torch.ones(1, dtype=torch.float64), abar[:-1]])
        post_var = betas * (1 - abar_prev) / (1 - abar)
        scale = {"paper": (betas / alphas).sqrt(), "beta": betas.sqrt(),
                 "posterior": post_var.sqrt()}[cfg.variance]
        f32 = torch.float32
        self.betas, self.alphas = betas.to(f32), alphas.to(f32)
        self.alphas_cumprod, self.alphas_cumprod_prev = abar.to(f32), abar_prev.to(f32)
        self.noise_scale = scale.to(f32)
        # posterior mean coefficients of q(a_{t-1} | a_t, a_0)
        self._c0 = (betas * abar_prev.sqrt() / (1 - abar)).to(f32)
        self._ct = ((1 - abar_prev) * alphas.sqrt() / (1 - abar)).to(f32)

    @property
    def num_steps(self) -> int:
        return self.config.num_steps

    def _at(self, v: torch.Tensor, t: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
        return v.to(x.device)[t].reshape(-1, *([1] * (x.dim() - 1))).to(x.dtype)

    def add_noise(self, x0: torch.Tensor, noise: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        """q(a_t | a_0) sample: √ᾱ_t a_0 + √(1 − ᾱ_t) noise; t (B,) long."""
        ab = self._at(self.alphas_cumprod, t, x0)
        return ab.sqrt() * x0 + (1 - ab).sqrt() * noise

    def predict_x0(self, x_t: torch.Tensor, eps: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        ab = self._at(self.alphas_cumprod, t, x_t)
        return (x_t - (1 - ab).sqrt() * eps) / ab.sqrt()

    def eps_from_x0(self, x_t: torch.Tensor, x0: torch.Tensor, t: torch.Tensor
                    ) -> torch.Tensor:
        """The ε for which :meth:`predict_x0` gives ``x0``: (a_t − √ᾱ_t x0)/√(1 − ᾱ_t)."""
        ab = self._at(self.alphas_cumprod, t, x_t)
        return (x_t - ab.sqrt() * x0) / (1 - ab).sqrt()

    def step(self, x_t: torch.Tensor, eps: torch.Tensor, t: int, sigma: float = 1.0,
             generator: torch.Generator | None = None) -> torch.Tensor:
        """One reverse step a_t → a_{t−1} (the paper's â_k → â_{k+1})."""
        if not 0 <= t < self.num_steps:
            raise ValueError(f"t must be in [0, {self.num_steps}), got {t!r}")
        tt = torch.full((x_t.shape[0],), t, dtype=torch.long, device=x_t.device)
        c = self.config.clip_sample
        if c is None:
            a, ab = self.alphas[t].item(), self.alphas_cumprod[t].item()
            mean = (x_t - (1 - a) / math.sqrt(1 - ab) * eps) / math.sqrt(a)
        else:
            x0 = self.predict_x0(x_t, eps, tt).clamp(-c, c)
            mean = self._c0[t].item() * x0 + self._ct[t].item() * x_t
        if t == 0 or sigma == 0.0:
            return mean
        z = torch.randn(x_t.shape, generator=generator, device=x_t.device, dtype=x_t.dtype)
        return mean + sigma * self.noise_scale[t].item() * z

    def sample(self, eps_fn: EpsFn, shape: tuple[int, ...], sigma: float = 1.0,
               generator: torch.Generator | None = None, device: torch.device | str = "cpu",
               x_init: torch.Tensor | None = None) -> torch.Tensor:
        """Run the K reverse steps from N(0, I) (or ``x_init``); eps_fn(x_t, t (B,))."""
        x = (torch.randn(shape, generator=generator, device=device) if x_init is None
             else x_init)
        for t in reversed(range(self.num_steps)):
            tt = torch.full((x.shape[0],), t, dtype=torch.long, device=x.device)
            x = self.step(x, eps_fn(x, tt), t, sigma, generator)
        c = self.config.clip_sample
        return x if c is None else x.clamp(-c, c)
