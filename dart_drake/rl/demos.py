"""Oracle demonstrations for oracle-bootstrapped DART (``rl/bootstrap.py``), stored in
the learner's own format. PRIVILEGED: the scripted oracle reads the simulator's state
(``DartEnv.privileged()``); every policy trained on these demos used privileged
demonstrations.

One episode is ``dart_drake.oracle.run_env_episode`` on a ``DartEnv`` (perception on,
the training config's env with only that instance) behind :class:`RecordingEnv`, which
keeps what the learner would have seen: every observation, the oracle's action (checked
against the action space [−1, 1]: out-of-range entries are clipped, as the env does,
and counted), the reward, terminated/truncated and the step info's functional contacts.
The next observation of a transition is the step's own observation: one env, no
autoreset, so it is the true o' (the same-step autoreset convention's ``final_obs``).
With ``planner: affordance`` the env carries the configured (initial) contact planner as
its MPO hook, so ``obs["mpo"]`` and r_MPR are those of the planner an online run starts
with; the episode's first-frame object cloud is kept, so the bootstrap can re-plan the
MPO after pretraining the planner on the demos' DGT.

Only SUCCESSFUL episodes (the env's ``is_success``) are stored; the failed ones are
counted. **DAgger** (``policy_checkpoint``; Ross et al. 2011): a trained policy drives
instead (the oracle's own action is executed at a step with probability
``oracle_share``) while the oracle, run on the states the policy reaches, gives the
labels; then EVERY episode is stored (``ep.success`` says which succeeded: only those
feed the critic's Monte-Carlo warm start and the planner's DGT) and the checkpoint's
planner is the MPO hook, so o_MP is the one that policy saw. Observations are stored
in the encoder's stored form (``ObservationEncoder.compact``: frozen PointNet features,
tokens, MPO, proprioception).

Layout of ``OUT``: ``shards/<instance>.npz`` (one per instance: episodes with seeds
``seed .. seed + N − 1``, the oracle evaluation's convention) with its ``.json`` record
written after it (a shard with its JSON is done: a rerun skips it), and
``manifest.json`` (commit, family, split, seeds, instances, success rate, counts, the
config the demos were stored with).
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, replace
from pathlib import Path

import gymnasium as gym
import numpy as np

from dart_drake.rl.config import EXPERTS

MANIFEST_FORMAT = "dart_drake.demos/1"


class RecordingEnv(gym.Wrapper):
    """Keeps the observations, the oracle's actions (``labels``, clipped to [−1, 1];
    ``clipped`` counts the out-of-range entries), the executed actions (``actions``:
    the labels plus N(0, ``action_noise``²) noise when > 0, clipped; seeded by the
    episode seed), rewards, flags and contact sums of one episode.

    The noise is DART-style disturbance injection (Laskey et al. 2017, "DART: Noise
    Injection for Robust Imitation Learning"): the closed-loop oracle corrects the
    disturbed states and the labels are its corrections, so the cloned policy sees the
    states its own errors lead to.

    ``policy(obs, step, episode_seed) -> action`` (DAgger): the executed action is the
    policy's, except with probability ``oracle_share`` per step (seeded by the episode
    seed) the (noised) oracle action; the labels stay the oracle's."""

    def __init__(self, env, action_noise: float = 0.0, policy=None,
                 oracle_share: float = 0.0) -> None:
        super().__init__(env)
        if not action_noise >= 0:
            raise ValueError(f"action_noise must be >= 0, got {action_noise!r}")
        if not 0.0 <= oracle_share <= 1.0:
            raise ValueError(f"oracle_share must be in [0, 1], got {oracle_share!r}")
        self.action_noise = float(action_noise)
        self.policy, self.oracle_share = policy, float(oracle_share)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._seed, self._t = int(kwargs.get("seed") or 0), 0
        self._rng = np.random.default_rng([self._seed, 7919])
        self._mix = np.random.default_rng([self._seed, 31337])
        self.obs, self.actions, self.labels, self.rewards = [obs], [], [], []
        self.terminated, self.truncated, self.infos = [], [], []
        self.first_info = info
        self.clipped = 0
        self.contact_sum, self.contact_count = np.zeros(3), 0
        self.contact_sum_part = np.zeros(3)
        return obs, info

    def step(self, action):
        a = np.asarray(action, np.float64).reshape(-1)
        self.clipped += int(np.sum(np.abs(a) > 1.0))
        a = np.clip(a, -1.0, 1.0)
        self.labels.append(a.astype(np.float32))
        if self.action_noise > 0:
            a = np.clip(a + self.action_noise * self._rng.standard_normal(a.shape), -1.0, 1.0)
        if self.policy is not None and self._mix.random() >= self.oracle_share:
            a = np.clip(np.asarray(self.policy(self.obs[-1], self._t, self._seed),
                                   np.float64).reshape(-1), -1.0, 1.0)
        self._t += 1
        obs, reward, term, trunc, info = self.env.step(a)
        self.obs.append(obs)
        self.actions.append(a.astype(np.float32))
        self.rewards.append(float(reward))
        self.terminated.append(bool(term))
        self.truncated.append(bool(trunc))
        n = int(info.get("functional_contact_count", 0))
        if n:
            self.contact_sum += np.asarray(info["functional_contact_sum_B"], float)
            # NaN when the env gives no part-frame sum: that DGT is then unknown
            self.contact_sum_part += np.asarray(
                info.get("functional_contact_sum_B0", np.full(3, np.nan)), float)
            self.contact_count += n
        self.last_info = info
        return obs, reward, term, trunc, info


def shard_name(instance_id: str) -> str:
    return instance_id.replace("/", "_")




def expert_factory(expert: str):
    """``oracle_factory`` of :func:`dart_drake.oracle.run_env_episode` for ``expert``."""
    if expert == "feedback":
        from dart_drake.oracle.feedback import make_feedback_oracle

        return make_feedback_oracle
    from dart_drake.oracle.controller import make_oracle

    return make_oracle


def _stack(rows: list[dict]) -> dict:
    return {k: np.stack([np.asarray(r[k]) for r in rows]) for k in rows[0]}


def collect_instance(config, instance_id: str, seeds: list[int], out: str | Path,
                     action_noise: float = 0.0, policy_checkpoint: str | None = None,
                     oracle_share: float = 0.0, expert: str = "oracle") -> dict:
    """Run the oracle on ``instance_id`` for each seed and write its shard (module
    docstring); ``config`` is the TrainConfig whose env/encoder/planner the demos use.
    ``action_noise``: :class:`RecordingEnv`'s disturbance. ``policy_checkpoint``: a
    DAgger round driven by that policy (σ = 0, seeded per episode and step), with
    ``oracle_share``. ``expert``: ``oracle`` (the phase-machine oracle,
    ``make_oracle``) or ``feedback`` (the state-feedback expert,
    ``dart_drake.oracle.feedback``: its labels are a function of the state, the ones a
    DAgger round needs). Returns the shard's record (also written as ``<shard>.json``)."""
    import torch

    from dart_drake.envs.dart_env import DartEnv
    from dart_drake.oracle import run_env_episode
    from dart_drake.rl.evaluation import seeded_actor
    from dart_drake.rl.loop import build_agent, load_agent, load_planner
    from dart_drake.rl.planner import ContactPlanner

    if expert not in EXPERTS:
        raise ValueError(f"expert must be one of {list(EXPERTS)}, got {expert!r}")
    torch.set_num_threads(1)
    out = Path(out) / "shards"
    out.mkdir(parents=True, exist_ok=True)
    env_cfg = replace(config.env, instances=[instance_id])
    env_cfg.__post_init__()
    encoder = build_agent(config).encoder.eval()
    planner = ContactPlanner(config.contact_planner) if config.planner == "affordance" \
        else None
    drive = None
    if policy_checkpoint is not None:
        agent, _ = load_agent(policy_checkpoint)
        planner = load_planner(policy_checkpoint) if planner is not None else None

        actors = {}

        def drive(obs, step, seed):  # one seeded_actor per episode (chunked policies)
            if step == 0 or seed not in actors:
                actors.clear()
                actors[seed] = seeded_actor(agent, seed)
            return actors[seed](obs, step)
    env = RecordingEnv(DartEnv(config=env_cfg), action_noise, drive, oracle_share)
    if planner is not None:
        env.unwrapped.set_mpo_provider(planner.mpo_provider(env_cfg.num_points))
    cloud_planner = planner or ContactPlanner(config.contact_planner)
    trans: dict[str, list] = {k: [] for k in ("obs", "next_obs", "actions", "labels",
                                              "rewards",
                                              "terminated", "truncated", "episode")}
    eps: dict[str, list] = {k: [] for k in ("seed", "length", "return", "dgt", "dgt_part",
                                            "contacts",
                                            "has_cloud", "points", "part", "candidates",
                                            "mpo", "instruction", "success")}
    failed, clipped, wall = [], 0, time.perf_counter()
    try:
        for seed in seeds:
            res = run_env_episode(env, instance_id, int(seed),
                                  oracle_factory=expert_factory(expert))
            clipped += env.clipped
            success = bool(res.extra.get("env_is_success", False))
            if not success:
                failed.append({"seed": int(seed), "steps": res.steps, "failure": res.failure})
                if drive is None:
                    continue  # oracle demos keep the successes; DAgger keeps every episode
            e = len(eps["seed"])
            T = len(env.actions)
            stored = encoder.compact(_stack(env.obs))
            trans["obs"].append({k: v[:T] for k, v in stored.items()})
            trans["next_obs"].append({k: v[1:] for k, v in stored.items()})
            trans["actions"].append(np.stack(env.actions))
            trans["labels"].append(np.stack(env.labels))
            trans["rewards"].append(np.asarray(env.rewards, np.float32))
            trans["terminated"].append(np.asarray(env.terminated, bool))
            trans["truncated"].append(np.asarray(env.truncated, bool))
            trans["episode"].append(np.full(T, e, np.int32))
            cloud = cloud_planner.object_cloud_from_observation(
                {k: np.asarray(v) for k, v in env.obs[0].items()}, env_cfg.num_points)
            n_pts = cloud_planner.config.num_points
            eps["has_cloud"].append(cloud is not None)
            eps["points"].append(np.zeros((n_pts, 3), np.float32) if cloud is None
                                 else cloud.points)
            eps["part"].append(np.zeros(n_pts, bool) if cloud is None else cloud.part)
            eps["candidates"].append(np.zeros(n_pts, bool) if cloud is None
                                     else cloud.candidates)
            eps["seed"].append(int(seed))
            eps["length"].append(T)
            eps["return"].append(float(np.sum(env.rewards)))
            eps["contacts"].append(env.contact_count)
            eps["dgt"].append(env.contact_sum / max(env.contact_count, 1))
            eps["dgt_part"].append(env.contact_sum_part / max(env.contact_count, 1))
            eps["mpo"].append(np.asarray(env.obs[0].get("mpo", np.zeros(3)), np.float32))
            eps["instruction"].append(str(env.first_info.get("instruction", "")))
            eps["success"].append(success)
    finally:
        env.close()
    arrays: dict[str, np.ndarray] = {}
    if eps["seed"]:
        for part in ("obs", "next_obs"):
            for k in trans[part][0]:
                arrays[f"{part}.{k}"] = np.concatenate([d[k] for d in trans[part]])
        for k in ("actions", "labels", "rewards", "terminated", "truncated", "episode"):
            arrays[k] = np.concatenate(trans[k])
        for k, v in eps.items():
            arrays[f"ep.{k}"] = np.asarray(v)
    name = shard_name(instance_id)
    tmp = out / f"{name}.tmp.npz"
    np.savez_compressed(tmp, **arrays)
    os.replace(tmp, out / f"{name}.npz")
    record = {"instance": instance_id, "seeds": [int(s) for s in seeds],
              "action_noise": float(action_noise),
              "policy": policy_checkpoint, "oracle_share": float(oracle_share),
              "expert": expert,
              "kept": len(eps["seed"]), "successes": int(sum(eps["success"])),
              "failed": failed,
              "transitions": int(sum(eps["length"])), "clipped_action_entries": clipped,
              "episodes_without_contacts": int(sum(c == 0 for c in eps["contacts"])),
              "wall_s": round(time.perf_counter() - wall, 1)}
    _write_json(out / f"{name}.json", record)
    return record


def _write_json(path: Path, obj) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1))
    os.replace(tmp, path)


def done_record(out: str | Path, instance_id: str) -> dict | None:
    """The shard record of a finished instance (None when it must be (re)collected)."""
    d = Path(out) / "shards"
    name = shard_name(instance_id)
    if not ((d / f"{name}.npz").exists() and (d / f"{name}.json").exists()):
        return None
    return json.loads((d / f"{name}.json").read_text())


def demo_settings(config) -> dict:
    """What the stored demos depend on (checked when a run loads them)."""
    return {"family": config.env.family, "env": asdict(config.env),
            "encoder": {k: v for k, v in asdict(config.encoder).items()
                        if k in ("pointnet", "pointnet_size", "finetune_pointnet",
                                 "observed_flag", "use_mpo", "proprio_dim")},
            "planner": config.planner, "contact_planner": asdict(config.contact_planner),
            "expert": config.bootstrap.demo_expert}


def write_manifest(out: str | Path, config, records: list[dict], seed: int,
                   episodes_per_instance: int, commit: str, command: str) -> dict:
    """Aggregate the shard records into ``manifest.json``; returns it."""
    episodes = sum(len(r["seeds"]) for r in records)
    succ = sum(r["successes"] for r in records)
    manifest = {
        "format": MANIFEST_FORMAT, "privileged": True,
        "note": "demonstrations of the privileged scripted oracle (dart_drake/oracle)",
        "commit": commit, "command": command, "family": config.env.family,
        "split": config.env.split, "seed": int(seed),
        "episodes_per_instance": int(episodes_per_instance),
        "action_noise": records[0]["action_noise"] if records else 0.0,
        "policy": records[0].get("policy") if records else None,
        "oracle_share": records[0].get("oracle_share", 0.0) if records else 0.0,
        "expert": records[0].get("expert", "oracle") if records else "oracle",
        "instances": [r["instance"] for r in records], "episodes": episodes,
        "successful_episodes": succ, "failed_episodes": episodes - succ,
        "success_rate": succ / episodes if episodes else 0.0,
        "transitions": sum(r["transitions"] for r in records),
        "oracle_env_steps": sum(r["transitions"] + (0 if r.get("policy") else sum(
            f["steps"] for f in r["failed"])) for r in records),  # DAgger keeps failures
        "clipped_action_entries": sum(r["clipped_action_entries"] for r in records),
        "episodes_without_contacts": sum(r["episodes_without_contacts"] for r in records),
        "collect_wall_s": round(sum(r["wall_s"] for r in records), 1),
        "settings": demo_settings(config), "shards": records}
    _write_json(Path(out) / "manifest.json", manifest)
    return manifest


def load_shards(out: str | Path) -> tuple[dict, list[dict]]:
    """(manifest, [shard arrays as dicts]) of a demo directory (shards with episodes)."""
    out = Path(out)
    path = out / "manifest.json"
    if not path.exists():
        raise FileNotFoundError(f"no demo manifest at {path} (run scripts/collect_demos.py)")
    manifest = json.loads(path.read_text())
    if manifest.get("format") != MANIFEST_FORMAT:
        raise ValueError(f"{path}: not a {MANIFEST_FORMAT} manifest")
    shards = []
    for rec in manifest["shards"]:
        if rec.get("kept", rec["successes"]) == 0:
            continue
        with np.load(out / "shards" / f"{shard_name(rec['instance'])}.npz") as z:
            shards.append({"instance": rec["instance"], **{k: z[k] for k in z.files}})
    return manifest, shards
