"""DART's learner (paper Sec. III-E, Algorithm 1 lines 13-14): diffusion actor with
action improvement, twin critic with a Polyak target.

One :meth:`Dart.update` on a replay batch, in DIPO's order:

1. ǒ = encoder(o) (with grad: the LTL Transformer, and a fine-tuned PointNet, learn
   from both losses below); ǒ' = encoder(o') without grad.
2. Critic (Eq. critic_update): y = r + γ (1 − terminated) min Q̄(ǒ', a'), a' ~ π(·|ǒ')
   with σ = 1 from the current actor; loss (Q1 − y)² + (Q2 − y)² on the *executed*
   actions; the critic steps.
3. Action improvement (Eq. 11, DIPO's form): Adam with lr β on the batch's stored policy
   actions, ``action_steps`` steps ascending min(Q1, Q2) of the updated critic (on ǒ
   detached), gradient-norm clip ``action_grad_ratio · act_dim``, clipped to [−1, 1]
   after every step. They are returned for the buffer's write-back.
4. Denoiser (Eq. 10): the denoising loss on the improved actions; actor and encoder step.
5. Target critic: θ̄ ← (1 − τ) θ̄ + τ θ.

``update(batch, actor_step=False)`` runs 2 and 5 only (``rl/bootstrap.py``'s critic-only
start of the online phase).

Action chunks (``DartConfig.action_horizon`` H > 1, behaviour cloning only): the actor's
diffusion runs over H · act_dim, the current control step's action and the next H − 1
(``rl/bootstrap.py`` labels them from the demo episodes); the critic stays on one action.
:meth:`select_chunk` gives the whole chunk, :meth:`select_action` its first action (what a
caller without episode state executes); ``rl/evaluation.seeded_actor`` and the in-diagram
``PolicySystem`` execute ``action_exec`` of a chunk's actions before sampling the next.
:meth:`update` (the online phase) needs H = 1.

Policy API: :meth:`reset`, :meth:`select_action`, :meth:`select_chunk`, :meth:`update`,
:meth:`state_dict` / :meth:`load_state_dict`.
"""

from __future__ import annotations

import copy
from collections.abc import Callable

import numpy as np
import torch
from torch import nn

from dart_drake.nn.actor import DiffusionActor, DiffusionActorConfig, TwinQ
from dart_drake.nn.diffusion import SchedulerConfig
from dart_drake.rl.config import DartConfig
from dart_drake.rl.encoder import EncoderConfig, ObservationEncoder, to_tensors

QFn = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]


def improve_actions(q_fn: QFn, obs: torch.Tensor, actions: torch.Tensor, lr: float,
                    steps: int, max_grad_norm: float) -> torch.Tensor:
    """Eq. 11 in DIPO's form: Adam(lr) ascent of ``q_fn(obs, a)`` (B,) on a copy of
    ``actions``; the gradient (whole batch) clipped to ``max_grad_norm``; a ∈ [−1, 1]
    after every step. Returns the improved actions (detached)."""
    a = actions.detach().clone().requires_grad_(True)
    opt = torch.optim.Adam([a], lr=lr, eps=1e-5)
    obs = obs.detach()
    for _ in range(int(steps)):
        opt.zero_grad(set_to_none=True)
        (-q_fn(obs, a)).sum().backward()
        nn.utils.clip_grad_norm_([a], max_grad_norm)
        opt.step()
        with torch.no_grad():
            a.clamp_(-1.0, 1.0)
    return a.detach()


def as_batch(obs: dict) -> tuple[bool, dict[str, np.ndarray]]:
    """``(single, batch)``: an env observation dict as a batch of one (``single``) or
    as given when its proprioception is already (B, d)."""
    single = np.asarray(obs["proprioception"]).ndim == 1
    return single, {k: np.asarray(v)[None] if single else np.asarray(v)
                    for k, v in obs.items()}


def _clip_step(opt: torch.optim.Optimizer | None, params: list, clip: float) -> float:
    if opt is None:
        return 0.0
    norm = float(nn.utils.clip_grad_norm_(params, clip)) if params else 0.0
    opt.step()
    return norm


class Dart:
    """The DART agent over an :class:`ObservationEncoder` (module docstring)."""

    def __init__(self, config: DartConfig, encoder_config: EncoderConfig, act_dim: int,
                 device: str | torch.device = "cpu") -> None:
        self.config = c = config
        self.act_dim = int(act_dim)
        self.device_ = torch.device(device)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(c.seed)
            self.encoder = ObservationEncoder(encoder_config)
            obs_dim = self.encoder.obs_dim
            self.actor = DiffusionActor(DiffusionActorConfig(
                obs_dim, self.act_dim * c.action_horizon, hidden=c.hidden, layers=c.layers,
                scheduler=SchedulerConfig(num_steps=c.diffusion_steps, schedule=c.schedule,
                                          variance=c.variance), prediction=c.prediction))
            self.critic = TwinQ(obs_dim, self.act_dim, c.hidden, c.layers)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.nets = nn.ModuleDict({"encoder": self.encoder, "actor": self.actor,
                                   "critic": self.critic, "critic_target": self.critic_target})
        self.nets.to(self.device_)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=c.actor_lr, eps=1e-5)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=c.critic_lr, eps=1e-5)
        enc_params = self.encoder.trainable_parameters()
        self.encoder_opt = (torch.optim.Adam(enc_params, lr=c.encoder_lr, eps=1e-5)
                            if enc_params else None)
        self.generator = torch.Generator(device=self.device_).manual_seed(c.seed)
        self.num_updates = 0

    # ---- policy API ------------------------------------------------------------------
    def reset(self) -> None:
        """No per-episode state: the remaining formula arrives in every observation."""

    @torch.no_grad()
    def chunk_stored(self, stored: dict[str, np.ndarray], deterministic: bool = False,
                     generator: torch.Generator | None = None) -> np.ndarray:
        """Action chunks (B, H, act_dim) for stored-form observations (H =
        ``config.action_horizon``; module docstring)."""
        obs = self.encoder(to_tensors(stored, self.device_))
        sigma = self.config.deploy_sigma if deterministic else self.config.explore_sigma
        a = self.actor.sample(obs, sigma, self.generator if generator is None else generator)
        return a.cpu().numpy().astype(np.float32).reshape(len(a), -1, self.act_dim)

    def act_stored(self, stored: dict[str, np.ndarray], deterministic: bool = False,
                   generator: torch.Generator | None = None) -> np.ndarray:
        """Actions (B, act_dim) for stored-form observations: each chunk's first."""
        return self.chunk_stored(stored, deterministic, generator)[:, 0]

    def select_chunk(self, obs: dict, deterministic: bool = False,
                     seed: int | None = None) -> np.ndarray:
        """Env observation dict (one or a batch) -> action chunk(s) (H, act_dim) or
        (B, H, act_dim); ``seed`` as in :meth:`select_action`."""
        single, batch = as_batch(obs)
        a = self.act_seeded(self.encoder.compact(batch), deterministic, seed, chunk=True)
        return a[0] if single else a

    def select_action(self, obs: dict, deterministic: bool = False,
                      seed: int | None = None) -> np.ndarray:
        """Env observation dict (one or a batch) -> action(s) (a chunk's first). ``seed``
        gives a fresh generator (repeatable: the in-diagram PolicySystem passes the same
        seed); otherwise the learner's own generator advances."""
        single, batch = as_batch(obs)
        a = self.act_seeded(self.encoder.compact(batch), deterministic, seed)
        return a[0] if single else a

    def act_seeded(self, stored: dict[str, np.ndarray], deterministic: bool = False,
                   seed: int | None = None, chunk: bool = False) -> np.ndarray:
        """``act_stored`` (``chunk``: ``chunk_stored``) with a fresh generator from
        ``seed`` (None: the learner's)."""
        gen = None if seed is None else torch.Generator(device=self.device_).manual_seed(
            int(seed))
        return (self.chunk_stored if chunk else self.act_stored)(stored, deterministic, gen)

    # ---- learning ----------------------------------------------------------------------
    def update(self, batch: dict, actor_step: bool = True) -> dict[str, float]:
        """One update on a replay batch (``ReplayBuffer.sample``'s dict). Puts the
        improved actions in ``batch["improved_actions"]`` (numpy) for the write-back;
        returns the metrics (``train/...``). An optional ``batch["keep_actions"]`` (B,)
        bool marks rows whose policy actions are not improved (the denoiser fits them
        as stored: the oracle's demonstrations of ``rl/bootstrap.py``). With
        ``actor_step=False`` only steps 2 and 5 run, on ǒ detached (a critic-only
        update: actor, encoder and the stored actions stay; ``improved_actions`` are the
        batch's policy actions)."""
        c, dev, gen = self.config, self.device_, self.generator
        if c.action_horizon != 1:
            raise ValueError(f"dart.action_horizon {c.action_horizon}: action chunks are "
                             "for behaviour cloning only (train.py --steps 0); DART's "
                             "online update needs action_horizon 1")
        self.nets.train()
        obs_t = to_tensors(batch["obs"], dev)
        next_t = to_tensors(batch["next_obs"], dev)
        act = torch.as_tensor(batch["actions"], dtype=torch.float32, device=dev)
        pol = torch.as_tensor(batch["policy_actions"], dtype=torch.float32, device=dev)
        rew = torch.as_tensor(batch["rewards"], dtype=torch.float32, device=dev)
        term = torch.as_tensor(batch["terminated"], dtype=torch.float32, device=dev)

        o = self.encoder(obs_t)
        with torch.no_grad():
            o2 = self.encoder(next_t)
            a2 = self.actor.sample(o2, c.explore_sigma, gen)
            y = rew + c.gamma * (1.0 - term) * self.critic_target.q_min(o2, a2)
        shared = self.encoder_opt is not None and c.critic_encoder_grad and actor_step
        q1, q2 = self.critic(o if shared else o.detach(), act)
        critic_loss = ((q1 - y) ** 2).mean() + ((q2 - y) ** 2).mean()
        self.critic_opt.zero_grad(set_to_none=True)
        if self.encoder_opt is not None:
            self.encoder_opt.zero_grad(set_to_none=True)
        critic_loss.backward(retain_graph=shared)
        critic_norm = _clip_step(self.critic_opt, list(self.critic.parameters()), c.grad_clip)
        if not actor_step:
            self._target_step()
            batch["improved_actions"] = pol.cpu().numpy()
            return {"train/critic_loss": float(critic_loss.detach()),
                    "train/q_mean": float(q1.mean().detach()),
                    "train/target_mean": float(y.mean()), "train/critic_grad_norm": critic_norm,
                    "train/critic_only": 1.0}

        self.critic.requires_grad_(False)
        try:
            with torch.no_grad():
                q_before = self.critic.q_min(o.detach(), pol)
            improved = improve_actions(self.critic.q_min, o, pol, c.action_lr,
                                       c.action_steps, c.action_grad_ratio * self.act_dim)
            keep = batch.get("keep_actions")
            if keep is not None:  # rows whose stored actions stay (bootstrap demos)
                keep_t = torch.as_tensor(np.asarray(keep, bool), device=dev)[:, None]
                improved = torch.where(keep_t, pol, improved)
            with torch.no_grad():
                q_after = self.critic.q_min(o.detach(), improved)
        finally:
            self.critic.requires_grad_(True)

        diffusion_loss = self.actor.loss(improved, o if self.encoder_opt is not None
                                         else o.detach(), gen)
        self.actor_opt.zero_grad(set_to_none=True)
        diffusion_loss.backward()
        actor_norm = _clip_step(self.actor_opt, list(self.actor.parameters()), c.grad_clip)
        _clip_step(self.encoder_opt, self.encoder.trainable_parameters(), c.grad_clip)
        self._target_step()
        batch["improved_actions"] = improved.cpu().numpy()
        return {"train/critic_loss": float(critic_loss.detach()), "train/diffusion_loss":
                float(diffusion_loss.detach()), "train/q_mean": float(q1.mean().detach()),
                "train/target_mean": float(y.mean()),
                "train/action_improvement_gain": float((q_after - q_before).mean()),
                "train/action_shift": float((improved - pol).abs().mean()),
                "train/critic_grad_norm": critic_norm, "train/actor_grad_norm": actor_norm}

    @torch.no_grad()
    def _target_step(self) -> None:
        """Step 5 (Polyak target) and the update count."""
        for p, pt in zip(self.critic.parameters(), self.critic_target.parameters(),
                         strict=True):
            pt.lerp_(p, self.config.tau)
        self.num_updates += 1

    def train_step(self, buffer, batch_size: int, rng: np.random.Generator
                   ) -> dict[str, float]:
        """Sample, :meth:`update`, write the improved actions back into ``buffer``."""
        batch = buffer.sample(batch_size, rng)
        metrics = self.update(batch)
        buffer.write_actions(batch["index"], batch["improved_actions"])
        return metrics

    # ---- checkpoints -----------------------------------------------------------------
    def state_dict(self) -> dict:
        """Networks, optimizers, the generator state and the update count."""
        opts = {"actor_opt": self.actor_opt.state_dict(),
                "critic_opt": self.critic_opt.state_dict()}
        if self.encoder_opt is not None:
            opts["encoder_opt"] = self.encoder_opt.state_dict()
        return {"modules": self.nets.state_dict(), "optimizers": opts,
                "generator": self.generator.get_state(), "num_updates": self.num_updates}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` (optimizers and generator when present)."""
        self.nets.load_state_dict(state["modules"])
        opts = state.get("optimizers", {})
        if "actor_opt" in opts:
            self.actor_opt.load_state_dict(opts["actor_opt"])
            self.critic_opt.load_state_dict(opts["critic_opt"])
        if self.encoder_opt is not None and "encoder_opt" in opts:
            self.encoder_opt.load_state_dict(opts["encoder_opt"])
        if "generator" in state:
            self.generator.set_state(state["generator"])
        self.num_updates = int(state.get("num_updates", 0))
