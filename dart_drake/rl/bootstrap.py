"""Oracle-bootstrapped DART (``dart_bootstrap``): distil the privileged oracle's
demonstrations (``rl/demos.py``) into DART's networks, then run Algorithm 1 with the
demos kept in every batch. NOT the paper's method (DART learns without
demonstrations): every result of it used privileged demonstrations.

Phases, before the first online step (``TrainConfig.bootstrap``; once per run: a resumed
run finds them done in its checkpoint):

1. **Contact planner** (``planner: affordance``): every demo episode with contacts is
   recorded as a success of its instance (``ContactPlanner.record_episode``: its
   first-frame object cloud and DGT, so sr^i = 1 for every instance that has demos);
   then ``planner_rounds`` × ``ContactPlanner.update``. The demos' o_MP is then
   re-planned with the pretrained planner (the MPO the policy will see online). Their
   rewards keep the r_MPR of the collection-time (initial) planner's MPO: a small
   shaping term, not recomputed.
2. **Behaviour cloning**: ``bc_updates`` steps of the actor's denoising loss (Eq. 10,
   the same loss the online phase uses) on the oracle's actions (with
   ``dart.action_horizon`` H > 1 on chunks: each row's and its episode's next H − 1
   labels, ``DemoSet.chunk_labels``) (the labels: with
   ``collect_demos.py --action-noise`` the executed actions were disturbed, the labels
   are the oracle's corrections; the critic learns from the executed ones); the LTL
   encoder steps with it (``bootstrap/bc_loss``). With ``bc_ema`` the BC ends on an
   exponential moving average of its weights (the last iterate kept beside it). With
   ``bc_obs_noise`` each BC batch's float inputs get Gaussian noise scaled by each
   feature's std over the demos (:func:`noisy_obs`; BC only, not the online phase);
   with ``bc_lr_schedule: cosine`` its learning rates anneal (:func:`bc_lr_factor`).
3. **Critic warm start**, ``mc`` (default): both critics regress the discounted
   Monte-Carlo return G_t = Σ_k γ^k r_{t+k} of the demo transitions; the target critic
   is then a copy. Why not TD with the actor fixed: the kept episodes all *terminate*
   (success), so G_t is the exact value of the oracle's action with no bootstrap, and
   the BC actor imitates that action; TD would need to carry the success reward back
   through ~100–200 steps at Polyak τ = 0.005, i.e. tens of thousands of updates (the
   budget of a whole CPU run), with the first online updates resting on a
   half-propagated critic. Off the demos' actions the MC critic is extrapolated; the
   online phase's TD corrects it where the policy goes (``bootstrap/critic_loss``).
   Only successful episodes' rows enter it (``DemoSet.mc_rows``).

**DAgger rounds** (``bootstrap.dagger``: more ``collect_demos.py --policy`` directories):
their rows join BC (labels: the oracle's actions on the states a cloned policy reached)
and the online batches; their failed episodes stay out of the planner's DGT and the MC
warm start.
4. Optionally (``eval_after_bc``) an evaluation on seen and unseen: what BC alone
   achieves (``eval/bc_{split}_success_rate``, ``eval/<split>_bc.json``).

Online phase: each update's batch takes ``round(demo_share · batch_size)`` rows from the
demos (:func:`mixed_train_step`). Decision on action improvement: the demo rows are
marked ``keep_actions`` (``improve_demo_actions: false``, the default), so the denoiser
keeps fitting the oracle's own actions, an anchor the critic cannot drag while it is
still wrong; online rows are improved and written back as in DART. The critic learns
from the demo rows like any transition.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import torch

from dart_drake.rl.buffer import ReplayBuffer
from dart_drake.rl.dart import Dart, _clip_step
from dart_drake.rl.demo_set import DemoSet
from dart_drake.rl.encoder import to_tensors
from dart_drake.rl.planner import ContactPlanner

LogFn = Callable[[dict[str, float]], None]


# ---- phase 1: the contact planner ------------------------------------------------------
def episode_dgt(ep: dict, frame: str) -> np.ndarray | None:
    """A demo episode's DGT in ``frame`` (``PlannerConfig.dgt_frame``); None without
    contacts. Demos stored before the part-frame DGT existed cannot give it."""
    if frame == "world":
        return ep["dgt"]
    if not ep.get("has_dgt_part", False) or (
            ep["dgt_part"] is not None and not np.all(np.isfinite(ep["dgt_part"]))):
        raise ValueError(f"contact_planner.dgt_frame: part needs demos that store the "
                         f"part-frame DGT (ep.dgt_part); {ep['instance']!r} seed "
                         f"{ep['seed']} has none: collect the demos again")
    return ep["dgt_part"]


def pretrain_planner(planner: ContactPlanner, demos: DemoSet, rounds: int) -> dict:
    """Record the demo episodes as successes, run ``rounds`` planner updates, re-plan the
    demos' o_MP (module docstring). The stored clouds' MPO candidates are re-marked by
    the planner's own ``candidates`` rule, the DGT taken in its ``dgt_frame``. Returns
    ``bootstrap/planner_...`` metrics."""
    n = 0
    for ep in demos.episodes:
        if not ep.get("success", True):
            continue  # a failed DAgger episode's contacts are no DGT
        dgt = episode_dgt(ep, planner.config.dgt_frame)
        pts = np.zeros((0, 3)) if dgt is None else np.asarray(dgt)[None]
        planner.record_episode(ep["instance"], planner.remark(ep["cloud"]), pts, True)
        n += int(ep["cloud"] is not None and dgt is not None)
    out = {"bootstrap/planner_examples": float(n)}
    if n == 0 or rounds == 0:
        return out
    before = planner.mpo_error()
    for _ in range(rounds):
        m = planner.update()
    out.update({"bootstrap/planner_mpo_error_before": float(before),
                "bootstrap/planner_mpo_error": float(planner.mpo_error()),
                "bootstrap/planner_cp_loss": float(m["planner/cp_loss"])})
    replan_demo_mpo(planner, demos)
    return out


def replan_demo_mpo(planner: ContactPlanner, demos: DemoSet) -> None:
    """o_MP of every demo transition (o and o') ← the planner's MPO of its episode's
    first-frame cloud (zeros when the episode has no cloud: the env's "no MPO")."""
    buf = demos.buffer
    if "mpo" not in buf.specs:
        return
    for e, ep in enumerate(demos.episodes):
        mpo = np.zeros(3) if ep["cloud"] is None else planner.mpo_of(planner.remark(ep["cloud"]))
        rows = demos.episode == e
        buf.obs["mpo"][rows] = mpo
        buf.next_obs["mpo"][rows] = mpo


def demo_mpo_state(demos: DemoSet) -> dict | None:
    buf = demos.buffer
    return None if "mpo" not in buf.specs else {"obs": buf.obs["mpo"][: len(buf)].copy(),
                                                "next_obs": buf.next_obs["mpo"][: len(buf)]
                                                .copy()}


def load_demo_mpo(demos: DemoSet, state: dict | None) -> None:
    if state is not None:
        n = len(demos.buffer)
        if len(state["obs"]) != n:
            raise ValueError(f"the run's checkpoint holds o_MP for {len(state['obs'])} demo "
                             f"rows, the demos now have {n}: bootstrap.demos or "
                             "bootstrap.dagger changed since the run started")
        demos.buffer.obs["mpo"][:n] = state["obs"]
        demos.buffer.next_obs["mpo"][:n] = state["next_obs"]


# ---- phases 2-3: behaviour cloning, critic warm start ----------------------------------
def bc_weights(agent: Dart) -> list[torch.Tensor]:
    """The parameters BC steps: the actor's and the encoder's trainable ones."""
    enc = agent.encoder.trainable_parameters() if agent.encoder_opt is not None else []
    return [*agent.actor.parameters(), *enc]


def feature_stds(demos: DemoSet) -> dict[str, np.ndarray]:
    """Per float feature key of the demos' stored-form observations (``pn_feat``,
    ``mpo``, ``proprio``, ``part``), each feature's std over the demo rows (float32, one
    per column). Left out: integer keys (the LTL tokens) and ``xyz``, the raw points of
    a fine-tuned PointNet (unordered rows with a 0/1 flag column: jittering them would
    be a different augmentation)."""
    n = len(demos)
    return {k: np.asarray(v[:n], np.float32).std(axis=0)
            for k, v in demos.buffer.obs.items()
            if k != "xyz" and np.issubdtype(v.dtype, np.floating)}


def noisy_obs(obs: dict[str, np.ndarray], stds: dict[str, np.ndarray], level: float,
              rng: np.random.Generator) -> dict[str, np.ndarray]:
    """``obs`` with N(0, (level · std)²) added to each key of ``stds`` (in its dtype);
    the other keys as they are."""
    out = dict(obs)
    for k, s in stds.items():
        v = obs[k]
        out[k] = (v.astype(np.float32) + rng.standard_normal(v.shape, np.float32)
                  * (level * s)).astype(v.dtype)
    return out


def bc_lr_factor(k: int, updates: int, schedule: str) -> float:
    """The factor on BC's learning rates at update k of ``updates``
    (``BootstrapConfig.bc_lr_schedule``): 1 for ``constant``; for ``cosine``
    0.5 · (1 + cos(π k / updates)), 1 at the first update, towards 0 at the last."""
    if schedule == "constant":
        return 1.0
    if schedule == "cosine":
        return 0.5 * (1.0 + math.cos(math.pi * k / updates))
    raise ValueError(f"unknown BC learning-rate schedule {schedule!r}")


def _scale_lrs(opts: list[torch.optim.Optimizer], base_lrs: list[list[float]],
               factor: float) -> None:
    for o, lrs in zip(opts, base_lrs, strict=True):
        for g, lr in zip(o.param_groups, lrs, strict=True):
            g["lr"] = lr * factor


def bc_pretrain(agent: Dart, demos: DemoSet, updates: int, batch_size: int,
                rng: np.random.Generator, log: LogFn | None = None,
                log_every: int = 100, ema: float = 0.0,
                on_raw: Callable[[], None] | None = None, obs_noise: float = 0.0,
                lr_schedule: str = "constant") -> dict:
    """``updates`` steps of the denoising loss on the demos' actions (actor + encoder).

    ``ema`` > 0 (``BootstrapConfig.bc_ema``) keeps an exponential moving average of
    :func:`bc_weights` (decay ``min(ema, (1 + k) / (10 + k))`` after update k) and ends
    with the agent on it; ``on_raw`` is called just before, with the last iterate in
    place (the loop saves it as ``bc_policy_raw.pt``). ``obs_noise`` > 0
    (``BootstrapConfig.bc_obs_noise``): :func:`noisy_obs` on each batch, from a stream
    spawned off ``rng`` (``rng``'s own draws, the batches, are unchanged).
    ``lr_schedule``: :func:`bc_lr_factor` scales the actor's and the encoder's rates at
    each update; they are restored at the end."""
    bc_lr_factor(0, max(updates, 1), lr_schedule)  # an unknown schedule fails here
    opts = [o for o in (agent.actor_opt, agent.encoder_opt) if o is not None]
    base_lrs = [[g["lr"] for g in o.param_groups] for o in opts]
    window, losses = [], []
    stds = feature_stds(demos) if obs_noise > 0 and updates else None
    noise_rng = rng.spawn(1)[0] if stds is not None else None
    agent.nets.train()
    params = bc_weights(agent)
    shadow = [p.detach().clone() for p in params] if ema > 0 and updates else None
    current = [p.detach() for p in params]  # views: the optimizers step them in place
    for k in range(updates):
        if lr_schedule != "constant":
            _scale_lrs(opts, base_lrs, bc_lr_factor(k, updates, lr_schedule))
        b = demos.sample(batch_size, rng)
        obs = b["obs"] if stds is None else noisy_obs(b["obs"], stds, obs_noise, noise_rng)
        o = agent.encoder(to_tensors(obs, agent.device_))
        horizon = agent.config.action_horizon
        labels = b["policy_actions"] if horizon == 1 else demos.chunk_labels(b["index"],
                                                                            horizon)
        act = torch.as_tensor(labels, dtype=torch.float32, device=agent.device_)
        loss = agent.actor.loss(act, o if agent.encoder_opt is not None else o.detach(),
                                agent.generator)
        agent.actor_opt.zero_grad(set_to_none=True)
        if agent.encoder_opt is not None:
            agent.encoder_opt.zero_grad(set_to_none=True)
        loss.backward()
        _clip_step(agent.actor_opt, list(agent.actor.parameters()), agent.config.grad_clip)
        _clip_step(agent.encoder_opt, agent.encoder.trainable_parameters(),
                   agent.config.grad_clip)
        if shadow is not None:  # the op torch.optim.swa_utils' EMA helper uses
            with torch.no_grad():
                torch._foreach_lerp_(shadow, current, 1.0 - min(ema, (1.0 + k) / (10.0 + k)))
        window.append(float(loss.detach()))
        if (k + 1) % log_every == 0 or k + 1 == updates:
            losses.append(float(np.mean(window)))
            if log is not None:
                log({"bootstrap/bc_loss": losses[-1], "bootstrap/bc_updates": float(k + 1)})
            window = []
    _scale_lrs(opts, base_lrs, 1.0)
    if shadow is not None:
        if on_raw is not None:
            on_raw()
        with torch.no_grad():
            for p, avg in zip(params, shadow, strict=True):
                p.copy_(avg)
    return {"bootstrap/bc_loss": losses[-1]} if losses else {}


def critic_warm_start(agent: Dart, demos: DemoSet, updates: int, batch_size: int,
                      rng: np.random.Generator, log: LogFn | None = None,
                      log_every: int = 100) -> dict:
    """Fitted Q on the demos' Monte-Carlo returns (module docstring), on ǒ without
    gradient into the encoder (the BC actor's features stay as cloned); then the target
    critic ← the critic."""
    window, losses = [], []
    agent.nets.train()
    if updates and not len(demos.mc_rows):
        raise ValueError("critic warm start: the demos have no successful episode")
    for k in range(updates):
        idx = demos.mc_rows[rng.integers(0, len(demos.mc_rows), batch_size)]
        b = demos.buffer.gather(idx)
        with torch.no_grad():
            o = agent.encoder(to_tensors(b["obs"], agent.device_))
        act = torch.as_tensor(b["actions"], dtype=torch.float32, device=agent.device_)
        g = torch.as_tensor(demos.returns[idx], dtype=torch.float32, device=agent.device_)
        q1, q2 = agent.critic(o, act)
        loss = ((q1 - g) ** 2).mean() + ((q2 - g) ** 2).mean()
        agent.critic_opt.zero_grad(set_to_none=True)
        loss.backward()
        _clip_step(agent.critic_opt, list(agent.critic.parameters()), agent.config.grad_clip)
        window.append(float(loss.detach()))
        if (k + 1) % log_every == 0 or k + 1 == updates:
            losses.append(float(np.mean(window)))
            if log is not None:
                log({"bootstrap/critic_loss": losses[-1],
                     "bootstrap/critic_updates": float(k + 1)})
            window = []
    agent.critic_target.load_state_dict(agent.critic.state_dict())
    return {"bootstrap/critic_loss": losses[-1],
            "bootstrap/mc_return_mean": float(demos.returns[demos.mc_rows].mean())} \
        if losses else {}


def run_bootstrap(agent: Dart, demos: DemoSet, config, rng: np.random.Generator,
                  planner: ContactPlanner | None = None, log: LogFn | None = None,
                  on_raw: Callable[[], None] | None = None) -> dict:
    """Phases 1-3 of the module docstring with ``config`` (a BootstrapConfig); returns
    their final metrics. ``on_raw``: :func:`bc_pretrain`'s (with ``config.bc_ema``)."""
    out = {"bootstrap/demo_transitions": float(len(demos)),
           "bootstrap/demo_episodes": float(len(demos.episodes))}
    if planner is not None:
        out.update(pretrain_planner(planner, demos, config.planner_rounds))
    out.update(bc_pretrain(agent, demos, config.bc_updates, config.bc_batch_size, rng, log,
                           config.log_every, config.bc_ema, on_raw, config.bc_obs_noise,
                           config.bc_lr_schedule))
    if config.critic_warm_start == "mc":
        out.update(critic_warm_start(agent, demos, config.critic_updates,
                                     config.bc_batch_size, rng, log, config.log_every))
    return out


# ---- the online phase ------------------------------------------------------------------
def mixed_train_step(agent: Dart, buffer: ReplayBuffer, demos: DemoSet, batch_size: int,
                     demo_share: float, rng: np.random.Generator,
                     improve_demo_actions: bool = False,
                     critic_only: bool = False) -> dict[str, float]:
    """One DART update on online rows + ``round(demo_share · batch_size)`` demo rows;
    only the online rows' improved actions are written back (module docstring).
    ``critic_only``: the critics' TD step alone (``bootstrap.critic_only_updates``)."""
    n_demo = int(round(demo_share * batch_size))
    n_on = batch_size - n_demo
    on = buffer.sample(n_on, rng)
    de = demos.sample(n_demo, rng) if n_demo else None
    if de is None:
        batch = on
    else:
        batch = {"index": on["index"]}
        for key in ("obs", "next_obs"):
            batch[key] = {k: np.concatenate([on[key][k], de[key][k]]) for k in on[key]}
        for key in ("actions", "policy_actions", "rewards", "terminated"):
            batch[key] = np.concatenate([on[key], de[key]])
        if not improve_demo_actions:
            batch["keep_actions"] = np.arange(batch_size) >= n_on
    metrics = agent.update(batch, actor_step=not critic_only)
    if not critic_only:
        buffer.write_actions(on["index"], batch["improved_actions"][:n_on])
    return metrics


def bootstrap_phases(agent: Dart, demos: DemoSet, manifest: dict, config, out,
                     rng: np.random.Generator, planner: ContactPlanner | None,
                     log: LogFn, on_raw: Callable[[], None] | None = None) -> dict:
    """The whole pre-online part of a ``dart_bootstrap`` run (``config``: TrainConfig):
    :func:`run_bootstrap`, then the BC-only evaluation when ``eval_after_bc``. Writes
    ``OUT/bootstrap.json`` (privileged: true, the demos' manifest summary, the metrics);
    returns the checkpoint's ``bootstrap`` entry (done, metrics, the demos' o_MP)."""
    import json
    import time
    from pathlib import Path

    from dart_drake.rl.evaluation import evaluate_policy

    b, t0 = config.bootstrap, time.perf_counter()
    metrics = run_bootstrap(agent, demos, b, rng, planner, log, on_raw)
    metrics["bootstrap/wall_s"] = time.perf_counter() - t0
    metrics["bootstrap/oracle_env_steps"] = float(manifest.get("oracle_env_steps",
                                                               len(demos)))
    if b.eval_after_bc:
        provider = None if planner is None else planner.mpo_provider(config.env.num_points)
        for split in ("seen", "unseen"):
            r = evaluate_policy(agent, config.env, split, config.eval_episodes_per_instance,
                                config.eval_seed, max_instances=config.eval_max_instances,
                                mpo_provider=provider)
            (Path(out) / "eval").mkdir(parents=True, exist_ok=True)
            (Path(out) / "eval" / f"{split}_bc.json").write_text(json.dumps(r, indent=1))
            metrics[f"eval/bc_{split}_success_rate"] = r["success_rate"]
        metrics["bootstrap/wall_with_eval_s"] = time.perf_counter() - t0
    log(metrics)
    summary = {k: manifest.get(k) for k in ("commit", "family", "split", "seed",
                                            "episodes_per_instance", "episodes",
                                            "successful_episodes", "success_rate",
                                            "transitions", "oracle_env_steps",
                                            "clipped_action_entries")}
    (Path(out) / "bootstrap.json").write_text(json.dumps(
        {"method": "dart_bootstrap", "privileged": True,
         "note": "bootstrapped from demonstrations of the privileged scripted oracle",
         "demos": b.demos, "demo_manifest": summary, "metrics": metrics}, indent=1))
    return {"done": True, "metrics": metrics, "demo_mpo": demo_mpo_state(demos)}
