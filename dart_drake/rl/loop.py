"""Algorithm 1: collect with rollout workers, update, evaluate, checkpoint, log.

The learner lives in this process; ``make_rollout_workers`` gives the workers (local
processes or Ray actors, same code). With the local backend the workers step while the
learner updates (``step_async`` → updates → ``step_wait``). ``utd`` updates per env step
start after ``warmup_steps`` uniform random actions (with ``bootstrap.enabled`` the
bootstrapped policy acts during the warm-up instead; ``rl/bootstrap.py``).

A run directory holds ``config.yaml`` (what ran), ``commit.txt``, ``metrics.csv`` (long
form: env_steps, wall_s, name, value), ``tb/`` (TensorBoard), ``checkpoints/last.pt``
(networks, optimizers, RNG states, counters, config, commit; buffer if
``save_buffer``), ``checkpoints/bc_policy.pt`` in a ``dart_bootstrap`` run (the policy
after behaviour cloning, networks only, before any online update; with
``bootstrap.bc_ema`` also ``bc_policy_raw.pt``, BC's last iterate, the critic untrained),
and ``eval/`` JSONs.
Checkpoints are written to a temporary file and renamed (atomic), every
``checkpoint_every`` env steps, at the end and on SIGINT/SIGTERM.
``resume=True`` continues from ``checkpoints/last.pt``: the workers restart with fresh
episodes seeded from (seed, env_steps); without a saved buffer the replay refills from
the current policy before updates resume.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from dart_drake.envs import env_id
from dart_drake.envs.diagram import ltl_vocabulary
from dart_drake.envs.rollout import make_rollout_workers
from dart_drake.rl import bootstrap as boot
from dart_drake.rl.buffer import ReplayBuffer
from dart_drake.rl.collect import Collector, EpisodeStats
from dart_drake.rl.config import TrainConfig
from dart_drake.rl.dart import Dart
from dart_drake.rl.demo_set import load_demos
from dart_drake.rl.evaluation import evaluate_policy
from dart_drake.rl.planner import ContactPlanner
from dart_drake.rl.planner_loop import PlannerTracker
from dart_drake.systems.command import ACTION_SIZE

CKPT_FORMAT = "dart_drake.rl.checkpoint/1"


def git_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              cwd=Path(__file__).parent, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def build_agent(config: TrainConfig) -> Dart:
    if config.encoder.vocab_size == 0:
        config.encoder.vocab_size = len(ltl_vocabulary())
    config.encoder.num_camera_points = config.env.num_points
    return Dart(config.dart, config.encoder, ACTION_SIZE, device=config.device)


def _non_default(value: dict, default: dict) -> dict:
    out = {}
    for k, v in value.items():
        d = default.get(k)
        if isinstance(v, dict) and isinstance(d, dict):
            sub = _non_default(v, d)
            if sub:
                out[k] = sub
        elif v != d:
            out[k] = v
    return out


def config_yaml(config: TrainConfig) -> str:
    """The fields that differ from the defaults, as YAML ``load_train_config`` reads
    back into an equal config."""
    import yaml

    diff = _non_default(asdict(config), asdict(TrainConfig()))
    return "# dart_drake.rl.config.TrainConfig (non-default fields)\n" + yaml.safe_dump(
        diff, sort_keys=False)


def save_atomic(obj, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def load_run_checkpoint(path: str | Path, map_location="cpu") -> dict:
    ckpt = torch.load(path, map_location=map_location, weights_only=False)
    if not isinstance(ckpt, dict) or ckpt.get("format") != CKPT_FORMAT:
        raise ValueError(f"{path}: not a {CKPT_FORMAT} checkpoint")
    return ckpt


class MetricsLog:
    """CSV (long form) + TensorBoard."""

    def __init__(self, out: Path, resume: bool) -> None:
        from torch.utils.tensorboard import SummaryWriter

        new = not (resume and (out / "metrics.csv").exists())
        self._file = open(out / "metrics.csv", "w" if new else "a", newline="")  # noqa: SIM115
        self._csv = csv.writer(self._file)
        if new:
            self._csv.writerow(["env_steps", "wall_s", "name", "value"])
        self._tb = SummaryWriter(str(out / "tb"))

    def write(self, step: int, wall: float, metrics: dict[str, float]) -> None:
        for k, v in sorted(metrics.items()):
            self._csv.writerow([step, f"{wall:.1f}", k, f"{v:.6g}"])
            self._tb.add_scalar(k, v, step)
        self._file.flush()

    def close(self) -> None:
        self._file.close()
        self._tb.close()


def train(config: TrainConfig, out: str | Path, resume: bool = False,
          progress: bool = True, final_eval: bool = True) -> dict:
    """Run Algorithm 1 to ``config.env_steps``; returns a summary dict (with
    ``train_env_sps``: env steps/s after the warm-up, updates included)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(config.torch_threads)
    ckpt_path = out / "checkpoints" / "last.pt"
    state = load_run_checkpoint(ckpt_path) if resume else None
    if resume and state is None:
        raise FileNotFoundError(f"--resume: no checkpoint at {ckpt_path}")
    agent = build_agent(config)
    (out / "config.yaml").write_text(config_yaml(config))
    commit = git_commit()
    (out / "commit.txt").write_text(commit + "\n")
    specs = agent.encoder.stored_specs(config.env.ltl_max_len,
                                       config.env.num_points
                                       + 15 * config.env.points_per_finger_link)
    buffer = ReplayBuffer(config.buffer_capacity, specs, ACTION_SIZE, config.buffer_max_gib)
    print(f"replay buffer: {config.buffer_capacity} transitions, "
          f"{buffer.nbytes / 2**30:.2f} GiB (fields {sorted(specs)})", flush=True)
    rng = np.random.default_rng(config.seed)
    env_steps, updates, debt = 0, 0, 0.0
    if state is not None:
        agent.load_state_dict(state["agent"])
        rng.bit_generator.state = state["numpy_rng"]
        env_steps, updates, debt = state["env_steps"], state["updates"], state["debt"]
        if state.get("buffer") is not None:
            buffer.load_state_dict(state["buffer"])
    planner = ContactPlanner(config.contact_planner) if config.planner == "affordance" \
        else None
    log = MetricsLog(out, resume)
    demos, boot_state = None, None if state is None else state.get("bootstrap")
    fresh_boot = False
    if config.bootstrap.enabled:  # dart_bootstrap (rl/bootstrap.py): privileged demos
        from dart_drake.rl.demos import demo_settings

        demos, manifest = load_demos([config.bootstrap.demos, *config.bootstrap.dagger],
                                     specs, ACTION_SIZE, config.dart.gamma,
                                     {**demo_settings(config),
                                      "dagger_expert": config.bootstrap.dagger_expert})
        print(f"demos: {len(demos)} transitions, {len(demos.episodes)} episodes "
              f"(privileged oracle) from {config.bootstrap.demos}"
              + (f" + {len(config.bootstrap.dagger)} DAgger round(s)"
                 if config.bootstrap.dagger else ""), flush=True)
        if boot_state is None:  # a resumed run finds the phases done: no second BC
            t_boot = time.perf_counter()
            boot_state = boot.bootstrap_phases(
                agent, demos, manifest, config, out, rng, planner,
                lambda m: log.write(0, time.perf_counter() - t_boot, m),
                lambda: save_policy(agent, config, out / "checkpoints" / "bc_policy_raw.pt",
                                    planner))
            fresh_boot = True
            # BC alone, kept: the loop's checkpoints overwrite it with the online agent
            save_policy(agent, config, out / "checkpoints" / "bc_policy.pt", planner)
        else:
            boot.load_demo_mpo(demos, boot_state.get("demo_mpo"))
    env_kwargs = {"config": config.env}
    env = make_rollout_workers(config.workers, config.backend, env_id(config.env.family),
                               env_kwargs)
    tracker = None
    if planner is not None:
        tracker = PlannerTracker(planner, env.num_envs, config.env.num_points,
                                 push=lambda p: env.call("set_mpo_provider", p))
        if state is not None and state.get("planner") is not None:
            tracker.load_state_dict(state["planner"])
        tracker.attach()  # before the first reset: its frame gets the planner's MPO
    collector = Collector(env, agent, buffer, seed=config.seed + 7919 * env_steps,
                          stats=EpisodeStats())
    if tracker is not None:
        tracker.start(collector.reset_obs, collector.reset_infos)
    planner_row: dict[str, float] = {}
    stop = {"signal": None}

    def on_signal(signum, frame):
        stop["signal"] = signum

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}

    def checkpoint() -> None:
        save_atomic({"format": CKPT_FORMAT, "agent": agent.state_dict(),
                     "config": asdict(config), "commit": commit, "env_steps": env_steps,
                     "updates": updates, "debt": debt, "numpy_rng": rng.bit_generator.state,
                     "torch_rng": torch.get_rng_state(),
                     "planner": None if tracker is None else tracker.state_dict(),
                     "bootstrap": boot_state,
                     "buffer": buffer.state_dict() if config.save_buffer else None},
                    ckpt_path)

    def evaluate() -> dict:
        res = {}
        for split in ("seen", "unseen"):
            r = evaluate_policy(agent, config.env, split, config.eval_episodes_per_instance,
                                config.eval_seed, max_instances=config.eval_max_instances,
                                mpo_provider=None if tracker is None else tracker.provider())
            (out / "eval").mkdir(exist_ok=True)
            (out / "eval" / f"{split}_{env_steps}.json").write_text(json.dumps(r, indent=1))
            res[f"eval/{split}_success_rate"] = r["success_rate"]
        return res

    if fresh_boot:
        checkpoint()  # the bootstrap phases are never redone once this exists
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=config.env_steps, initial=env_steps, unit="step", smoothing=0.05)
    t_start, next_log = time.perf_counter(), env_steps + config.log_every
    next_eval = env_steps + config.eval_every if config.eval_every else None
    next_ckpt = env_steps + config.checkpoint_every
    update_time, n_upd_window, t_window, steps_window = 0.0, 0, time.perf_counter(), 0
    metrics: dict[str, float] = {}
    t_learn, steps_learn = None, 0
    try:
        while env_steps < config.env_steps and stop["signal"] is None:
            warm = env_steps < config.warmup_steps
            if not warm and t_learn is None:
                t_learn = time.perf_counter()
            # warm-up: uniform actions, or the bootstrapped policy (dart_bootstrap)
            pending = collector.begin(rng if warm and demos is None else None)
            if not warm:
                debt += config.utd * env.num_envs
                t0 = time.perf_counter()
                while debt >= 1.0 and len(buffer) >= config.batch_size:
                    metrics = (agent.train_step(buffer, config.batch_size, rng)
                               if demos is None else boot.mixed_train_step(
                                   agent, buffer, demos, config.batch_size,
                                   config.bootstrap.demo_share, rng,
                                   config.bootstrap.improve_demo_actions,
                                   updates < config.bootstrap.critic_only_updates))
                    debt -= 1.0
                    updates += 1
                    n_upd_window += 1
                update_time += time.perf_counter() - t0
            try:
                result = collector.finish(pending)
            except Exception:
                if stop["signal"] is None:
                    raise
                break  # Ctrl-C reached the worker processes too: keep what we have
            if tracker is not None and tracker.observe(result["obs"], result["infos"],
                                                       result["done"]):
                planner_row.update(tracker.maybe_update())
            env_steps += env.num_envs
            steps_window += env.num_envs
            steps_learn += 0 if warm else env.num_envs
            if bar is not None:
                bar.update(env.num_envs)
            if env_steps >= next_log:
                dt = time.perf_counter() - t_window
                if tracker is not None:
                    planner_row.update(tracker.metrics())
                row = {**metrics, **collector.stats.metrics(), **planner_row,
                       "time/env_sps": steps_window / max(dt, 1e-9),
                       "time/update_ms": 1000 * update_time / max(n_upd_window, 1),
                       "train/updates": float(updates)}
                log.write(env_steps, time.perf_counter() - t_start, row)
                if bar is not None and "rollout/success_rate" in row:
                    bar.set_postfix(success=f"{row['rollout/success_rate']:.2f}")
                next_log += config.log_every
                planner_row = {}
                update_time, n_upd_window, t_window, steps_window = (
                    0.0, 0, time.perf_counter(), 0)
            if next_eval is not None and env_steps >= next_eval:
                log.write(env_steps, time.perf_counter() - t_start, evaluate())
                next_eval += config.eval_every
            if env_steps >= next_ckpt:
                checkpoint()
                next_ckpt += config.checkpoint_every
        checkpoint()
        learn_s = 0.0 if t_learn is None else time.perf_counter() - t_learn
        # (env_steps 0: the bootstrap's BC-only evaluation already scored this policy)
        final = ({} if stop["signal"] is not None or not final_eval or config.env_steps == 0
                 else evaluate())
        if final:
            log.write(env_steps, time.perf_counter() - t_start, final)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if bar is not None:
            bar.close()
        log.close()
        try:
            env.close(**({"terminate": True} if stop["signal"] is not None
                         and hasattr(env, "step_async") else {}))
        except (EOFError, BrokenPipeError, ConnectionError):
            # a signal sent to the whole process group (``timeout``, Ctrl-C in a shell)
            # reaches the workers too; their pipes are gone, the checkpoint is written
            if stop["signal"] is None:
                raise
    bmetrics = {} if boot_state is None else boot_state["metrics"]
    return {"env_steps": env_steps, "updates": updates, "stopped_by_signal": stop["signal"],
            **{k: v for k, v in bmetrics.items() if k.startswith("eval/bc_")},
            "wall_s": time.perf_counter() - t_start, **final,
            "train_env_sps": steps_learn / learn_s if learn_s > 0 else 0.0,
            **collector.stats.metrics()}


def load_agent(path: str | Path, device: str = "cpu") -> tuple[Dart, TrainConfig]:
    """The agent and config of a run checkpoint (``checkpoints/last.pt``) or of a
    networks-only export (:func:`export_policy`)."""
    ckpt = load_run_checkpoint(path, device)
    config = TrainConfig(**ckpt["config"])
    config.device = device
    agent = build_agent(config)
    agent.load_state_dict(ckpt["agent"])
    return agent, config


def load_planner(path: str | Path) -> ContactPlanner | None:
    """The contact planner of a run checkpoint or export (None when it has none)."""
    state = load_run_checkpoint(path).get("planner")
    return None if state is None else ContactPlanner.from_state_dict(state["planner"])


def save_policy(agent: Dart, config: TrainConfig, out: str | Path,
                planner: ContactPlanner | None = None, env_steps: int = 0,
                updates: int = 0) -> Path:
    """A networks-only checkpoint of ``agent`` as it is now (and ``planner``'s network),
    in the format of :func:`export_policy`: what ``load_agent``/``load_planner`` read."""
    out = Path(out)
    small = {"format": CKPT_FORMAT, "config": asdict(config), "commit": git_commit(),
             "env_steps": int(env_steps), "updates": int(updates),
             "agent": {"modules": agent.state_dict()["modules"]}}
    if planner is not None:
        small["planner"] = {"planner": planner.state_dict()}
    save_atomic(small, out)
    return out


def save_untrained(config: TrainConfig, out: str | Path) -> Path:
    """A networks-only checkpoint of a freshly built (untrained) agent, in the format of
    :func:`export_policy` (for smoke runs of the tools that load checkpoints)."""
    return save_policy(build_agent(config), config, out)


def export_policy(checkpoint: str | Path, out: str | Path) -> Path:
    """A small checkpoint: networks, config and commit (no optimizers, no buffer)."""
    ckpt = load_run_checkpoint(checkpoint)
    small = {k: ckpt[k] for k in ("format", "config", "commit", "env_steps", "updates")}
    small["agent"] = {"modules": ckpt["agent"]["modules"]}
    if ckpt.get("planner") is not None:  # the planner's network (and its records)
        small["planner"] = ckpt["planner"]
    out = Path(out)
    save_atomic(small, out)
    return out
