"""Policy evaluation on DartEnv: σ = 0, fixed episode seeds, per instance and per split.

Episode k of instance i (in the split's order) uses env seed ``seed + 1000·i + k``; the
action of control step t is sampled with the seed :func:`action_seed` (episode seed, t),
so the gym path and the in-diagram ``PolicySystem`` draw the same initial noise.
Training seeds come from ``TrainConfig.seed`` (small integers); evaluation seeds start
at ``TrainConfig.eval_seed`` (10⁹ by default): the two sets are disjoint.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from dart_drake.envs.config import EnvConfig
from dart_drake.envs.dart_env import DartEnv

SEED_STRIDE = 1000


def action_seed(episode_seed: int, step: int) -> int:
    """Seed of the actor's sampling noise at control step ``step`` of an episode."""
    return int((int(episode_seed) * 1_000_003 + int(step)) % (2**63 - 1))


def episode_seed(seed: int, instance_index: int, episode: int) -> int:
    return int(seed) + SEED_STRIDE * int(instance_index) + int(episode)


def seed_index(env_config: EnvConfig, split: str, instance_id: str) -> int:
    """The index that seeds an instance's episodes: its position in the whole split
    (so an instance's seeds do not depend on which others are evaluated with it); an
    id outside the split's generated list (e.g. a URDF) gets a stable index past it."""
    ids = replace(env_config, split=split, instances=[]).instance_ids()
    if instance_id in ids:
        return ids.index(instance_id)
    return len(ids) + zlib.crc32(instance_id.encode()) % 100_000


def action_exec(agent) -> int:
    """How many actions of a chunk ``agent`` executes before sampling again
    (``DartConfig.action_exec``; 1 for a policy without chunks)."""
    return int(getattr(agent.config, "action_exec", 1))


def temporal_decay(agent) -> float | None:
    """``DartConfig.temporal_decay`` of ``agent`` (None: no temporal ensembling)."""
    return getattr(agent.config, "temporal_decay", None)


def temporal_mean(actions: np.ndarray, decay: float) -> np.ndarray:
    """Temporal ensembling's action for a step: the mean of ``actions`` (n, act_dim), what
    the n chunks that cover the step hold for it, OLDEST chunk first, with weights
    exp(−decay·i), i = 0 for the oldest (ACT's; each chunk is clipped to [-1, 1] first)."""
    actions = np.clip(np.asarray(actions, float), -1.0, 1.0)
    w = np.exp(-float(decay) * np.arange(len(actions)))
    return (w[:, None] * actions).sum(axis=0) / w.sum()


def seeded_actor(agent, episode_seed: int) -> Callable[[dict, int], np.ndarray]:
    """``act(obs, step)`` for :func:`run_episode`, one per episode: ``agent``'s action
    (σ = its ``deploy_sigma``) with the evaluation's noise seed :func:`action_seed`
    (episode, step). With ``action_exec`` m > 1 it samples a chunk
    (``agent.select_chunk``, seed of that step) at the first step it sees of each block
    [jm, (j + 1)m) and returns the chunk's actions in turn through the block (steps 0, m,
    2m, … when every step comes to it; a DAgger round's oracle steps skip some). With
    ``temporal_decay`` k it samples a chunk at every step it sees and returns
    :func:`temporal_mean` of the chunks sampled at the last H steps."""
    m, k = action_exec(agent), temporal_decay(agent)
    if k is not None:
        horizon = int(agent.config.action_horizon)
        recent: list[tuple[int, np.ndarray]] = []  # (step sampled, chunk), oldest first

        def act_mean(obs: dict, step: int) -> np.ndarray:
            recent[:] = [(s, c) for s, c in recent if s < step < s + horizon]
            recent.append((step, np.asarray(agent.select_chunk(
                obs, deterministic=True, seed=action_seed(episode_seed, step)), float)))
            return temporal_mean(np.stack([c[step - s] for s, c in recent]), k)
        return act_mean
    if m == 1:
        def act(obs: dict, step: int) -> np.ndarray:
            return agent.select_action(obs, deterministic=True,
                                       seed=action_seed(episode_seed, step))
        return act
    held: dict = {"block": None, "start": 0}

    def act_chunk(obs: dict, step: int) -> np.ndarray:
        if held["block"] != step // m or step < held["start"]:
            held.update(block=step // m, start=step, chunk=agent.select_chunk(
                obs, deterministic=True, seed=action_seed(episode_seed, step)))
        return held["chunk"][step - held["start"]]
    return act_chunk


def set_eval_sigma(agent, sigma: float | None) -> None:
    """Evaluate ``agent`` with σ = ``sigma`` in its reverse chain (None: keep its
    config's ``deploy_sigma``, the paper's 0). The seeded per-step noise of
    :func:`action_seed` drives the chain either way, so runs stay repeatable."""
    if sigma is None:
        return
    if isinstance(sigma, bool) or not isinstance(sigma, (int, float)) or not sigma >= 0:
        raise ValueError(f"sigma must be a number >= 0, got {sigma!r}")
    agent.config = replace(agent.config, deploy_sigma=float(sigma))


def set_eval_exec(agent, n: int | None, decay: float | None = None) -> None:
    """Execute ``n`` actions of each chunk before sampling the next (None: keep the
    config's ``action_exec``); 1 ≤ n ≤ the policy's ``action_horizon``. ``decay`` (None:
    keep the config's ``temporal_decay``): temporal ensembling with that decay (n must
    be None or 1)."""
    if n is None and decay is None:
        return
    horizon = int(getattr(agent.config, "action_horizon", 1))
    if n is not None and (isinstance(n, bool) or not isinstance(n, int)
                          or not 1 <= n <= horizon):
        raise ValueError(f"action_exec must be an int in [1, {horizon}] (the policy's "
                         f"action_horizon), got {n!r}")
    if decay is None:
        agent.config = replace(agent.config, action_exec=n, temporal_decay=None)
        return
    if n not in (None, 1):
        raise ValueError(f"temporal ensembling samples a chunk every step: action_exec "
                         f"must be 1, got {n!r}")
    agent.config = replace(agent.config, action_exec=1, temporal_decay=decay)


def policy_factory(agent) -> Callable:
    """``DartEnv(policy_factory=...)`` for the in-diagram path: a σ = 0
    ``systems/policy_system.PolicySystem`` of ``agent`` per built diagram."""
    from dart_drake.systems.policy_system import PolicySystem

    return lambda: PolicySystem(agent, deterministic=True)


def run_episode(env: DartEnv, act: Callable[[dict, int], np.ndarray] | None,
                instance_id: str, seed: int, record_actions: int = 0,
                on_step: Callable[[int, dict], None] | None = None) -> dict:
    """One episode; ``act(obs, step)`` gives the action, or ``act=None``: the env's
    diagrams hold the policy (``DartEnv(policy_factory=...)``, its episode seed ``seed``)
    and ``step_policy`` advances. Returns the episode record (with ``actions``, the
    first ``record_actions`` actions applied, when > 0). ``max_stage`` (the reward's
    stage: 1 reach, 2 near, 3 firm contact), ``max_progress`` and ``ltl_violated`` say how
    far a failed episode got. ``on_step(t, info)``, if given, is called after the reset
    (t = 0, the reset's info) and after each control step t = 1, 2, … (that step's
    info), with the env at that state (``dart_drake/eval/filmstrip.py`` reads it)."""
    options = {"instance_id": instance_id, **({} if act is not None
                                              else {"policy_seed": int(seed)})}
    obs, info = env.reset(seed=seed, options=options)
    if on_step is not None:
        on_step(0, info)
    total, step, success, failure, actions = 0.0, 0, False, None, []
    max_stage, max_progress = 0, 0.0
    while True:
        if act is None:
            obs, reward, term, trunc, info = env.step_policy()
            applied = info.pop("action")
        else:
            applied = np.clip(np.asarray(act(obs, step), float), -1.0, 1.0)
            obs, reward, term, trunc, info = env.step(applied)
        if step < record_actions:
            actions.append([float(x) for x in applied])
        total += reward
        step += 1
        if on_step is not None:
            on_step(step, info)
        success = success or bool(info.get("is_success", False))
        max_stage = max(max_stage, int(info.get("stage", 0)))
        max_progress = max(max_progress, float(info.get("progress", 0.0)))
        if term or trunc:
            failure = info.get("failure")
            break
    record = {"instance": instance_id, "seed": int(seed), "success": bool(success),
              "steps": step, "return": float(total), "instruction": info.get("instruction"),
              "failure": failure, "max_stage": max_stage, "max_progress": max_progress,
              "ltl_violated": bool(info.get("ltl_violated", False))}
    if record_actions:
        record["actions"] = actions
    return record


def evaluate_policy(agent, env_config: EnvConfig, split: str, episodes_per_instance: int,
                    seed: int, instances: list[str] | None = None,
                    max_instances: int = 0, progress=None, mpo_provider=None,
                    in_diagram: bool = False, record_actions: int = 0,
                    meshcat=None) -> dict:
    """Success of ``agent`` (σ = its ``deploy_sigma``, 0 unless :func:`set_eval_sigma`)
    on ``split``; returns {"split", "success_rate",
    "per_instance": {id: rate}, "episodes": [...]}. ``mpo_provider``: the contact
    planner's MPO hook (``ContactPlanner.mpo_provider``), None = no MPO.
    ``in_diagram``: the policy runs inside the env diagram
    (``systems/policy_system.PolicySystem``, same seeds, same actions as the gym path).
    ``record_actions``: keep each episode's first N actions. ``meshcat``: show the
    episodes there (``DartEnv(meshcat=...)``)."""
    cfg = replace(env_config, split=split, instances=list(instances or []))
    env = DartEnv(config=cfg, mpo_provider=mpo_provider,
                  policy_factory=policy_factory(agent) if in_diagram else None,
                  meshcat=meshcat)
    ids = cfg.instance_ids()
    if max_instances:
        ids = ids[:max_instances]
    episodes = []
    try:
        for iid in ids:
            i = seed_index(env_config, split, iid)
            for k in range(episodes_per_instance):
                s = episode_seed(seed, i, k)
                act = None if in_diagram else seeded_actor(agent, s)
                episodes.append({"split": split, **run_episode(
                    env, act, iid, s, record_actions)})
                if progress is not None:
                    progress(episodes[-1])
    finally:
        env.close()
    per = {iid: float(np.mean([e["success"] for e in episodes if e["instance"] == iid]))
           for iid in ids}
    return {"split": split, "success_rate": float(np.mean([e["success"] for e in episodes]))
            if episodes else 0.0, "per_instance": per, "episodes": episodes}


def success_table(splits: dict[str, dict], max_rows: int = 60) -> str:
    """A plain-text table of an evaluation (``{split: evaluate_policy(...)}``): one row
    per episode (instance, seed, success, steps, return) when there are at most
    ``max_rows`` episodes, else one row per instance; then one line per split."""
    episodes = [e for r in splits.values() for e in r["episodes"]]
    lines = []
    if len(episodes) <= max_rows:
        lines.append(f"{'instance':<22}{'seed':>12}  {'success':<8}{'steps':>6}{'return':>9}")
        lines += [f"{e['instance']:<22}{e['seed']:>12}  {'yes' if e['success'] else 'no':<8}"
                  f"{e['steps']:>6}{e['return']:>9.2f}" for e in episodes]
    else:
        lines.append(f"{'instance':<22}{'episodes':>9}{'success':>9}  seeds")
        for r in splits.values():
            for iid, rate in r["per_instance"].items():
                seeds = [e["seed"] for e in r["episodes"] if e["instance"] == iid]
                lines.append(f"{iid:<22}{len(seeds):>9}{rate:>9.2f}  "
                             f"{min(seeds)}..{max(seeds)}")
    for split, r in splits.items():
        wins = sum(e["success"] for e in r["episodes"])
        lines.append(f"{split}: {wins}/{len(r['episodes'])} successful "
                     f"(rate {r['success_rate']:.3f})")
    return "\n".join(lines)
