"""Learner cost: ms per DART update at the config's batch (encoder, critic, action
improvement, denoiser separately, and whole), ms per action, and end-to-end training
env-steps/s against the bare rollout workers' env-steps/s.

  python benchmarks/learner.py --config configs/dart/laptop.yaml \
      --out results/learner_benchmark.json
  python benchmarks/learner.py --quick       # update timings only, few repetitions

Synthetic stored observations of the real shapes (frozen PointNet features of random
clouds, LTL tokens of the family's instructions) feed the update timings: an update's cost
does not depend on the values. Median of ``--reps`` timed runs after 2 warm-ups;
torch single-threaded (the learner shares the machine with the workers).
"""

from __future__ import annotations

import argparse
import copy
import statistics
import sys
import time
from dataclasses import asdict

import numpy as np
import torch

from dart_drake.bench import emit, machine_info
from dart_drake.envs import env_id
from dart_drake.envs.diagram import ltl_vocabulary
from dart_drake.envs.rollout import make_rollout_workers
from dart_drake.ltl import parse
from dart_drake.rl.buffer import ReplayBuffer
from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
from dart_drake.rl.dart import improve_actions
from dart_drake.rl.encoder import to_tensors
from dart_drake.rl.loop import build_agent, train
from dart_drake.systems.command import ACTION_SIZE


def timed(fn, reps: int) -> float:
    for _ in range(2):
        fn()
    samples = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        samples.append(1000 * (time.perf_counter() - t))
    return round(statistics.median(samples), 3)


def fake_env_obs(config, rng: np.random.Generator, b: int) -> dict:
    n = config.env.num_points + 15 * config.env.points_per_finger_link
    texts = config.env.instruction_texts()
    vocab = ltl_vocabulary()
    tokens = np.stack([vocab.encode_formula(parse(texts[i % len(texts)]),
                                            config.env.ltl_max_len) for i in range(b)])
    return {"point_cloud": rng.normal(scale=0.3, size=(b, n, 4)).astype(np.float32),
            "proprioception": rng.normal(size=(b, 46)).astype(np.float32),
            "ltl_tokens": tokens, "mpo": rng.normal(size=(b, 3)).astype(np.float32)}


def update_timings(config, reps: int) -> dict:
    agent = build_agent(config)
    rng = np.random.default_rng(0)
    b = config.batch_size
    n_pts = config.env.num_points + 15 * config.env.points_per_finger_link
    buf = ReplayBuffer(4 * b, agent.encoder.stored_specs(config.env.ltl_max_len, n_pts),
                       ACTION_SIZE)
    for _ in range(4):
        o, o2 = (agent.encoder.compact(fake_env_obs(config, rng, b)) for _ in range(2))
        buf.add(o, rng.uniform(-1, 1, (b, ACTION_SIZE)), rng.normal(size=b), o2,
                rng.random(b) < 0.05)
    batch = buf.sample(b, rng)
    obs_t = to_tensors(batch["obs"])
    act = torch.as_tensor(batch["actions"])
    c = config.dart

    def encoder_fwd_bwd():
        agent.encoder(obs_t).sum().backward()

    with torch.no_grad():
        o = agent.encoder(obs_t)

    def critic_fwd_bwd():  # target sample + both heads + backward
        with torch.no_grad():
            agent.actor.sample(o, 1.0, agent.generator)
        q1, q2 = agent.critic(o, act)
        (q1.square().mean() + q2.square().mean()).backward()

    def action_improvement():
        improve_actions(agent.critic.q_min, o, act, c.action_lr, c.action_steps,
                        c.action_grad_ratio * ACTION_SIZE)

    def denoiser_fwd_bwd():
        agent.actor.loss(act, o, agent.generator).backward()

    def full_update():
        agent.update(copy.copy(batch))

    one = fake_env_obs(config, rng, 1)
    single = {k: v[0] for k, v in one.items()}
    workers = fake_env_obs(config, rng, config.workers)
    return {
        "batch_size": b, "action_steps": c.action_steps, "diffusion_steps": c.diffusion_steps,
        "encoder_fwd_bwd_ms": timed(encoder_fwd_bwd, reps),
        "critic_fwd_bwd_ms": timed(critic_fwd_bwd, reps),
        "action_improvement_ms": timed(action_improvement, reps),
        "denoiser_fwd_bwd_ms": timed(denoiser_fwd_bwd, reps),
        "update_ms": timed(full_update, reps),
        "action_ms": timed(lambda: agent.select_action(single), reps),
        "pointnet_feature_per_obs_ms": round(timed(
            lambda: agent.encoder.compact(workers), reps) / config.workers, 3),
    }


def bare_workers_sps(config, steps: int, skip: int) -> float:
    """Random actions; the first ``skip`` env steps untimed (as the training run's
    warm-up), so both runs time the same episodes (same seeds, same autoresets)."""
    env = make_rollout_workers(config.workers, config.backend, env_id(config.env.family),
                               {"config": config.env})
    n = config.workers
    try:
        env.reset(seed=config.seed)
        rng = np.random.default_rng(0)
        for _ in range(-(-skip // n)):
            env.step(rng.uniform(-1, 1, (n, ACTION_SIZE)).astype(np.float32))
        t = time.perf_counter()
        for _ in range(steps // n):
            env.step(rng.uniform(-1, 1, (n, ACTION_SIZE)).astype(np.float32))
        return (steps // n) * n / (time.perf_counter() - t)
    finally:
        env.close()


def training_sps(config, steps: int, out: str) -> dict:
    cfg = copy.deepcopy(config)
    cfg.env_steps, cfg.warmup_steps = steps + cfg.batch_size, cfg.batch_size
    cfg.eval_every, cfg.eval_max_instances, cfg.eval_episodes_per_instance = 0, 1, 1
    cfg.checkpoint_every, cfg.log_every = 10 * steps, steps // 2
    cfg.buffer_capacity = max(steps, 2 * cfg.batch_size)
    # random warm-up fills one batch; train_env_sps counts the steps after it
    t = time.perf_counter()
    summary = train(cfg, out, progress=False, final_eval=False)
    return {"env_steps": summary["env_steps"], "updates": summary["updates"],
            "wall_s": round(time.perf_counter() - t, 1),
            "env_sps": round(summary["train_env_sps"], 2)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", default=str(DEFAULT_TRAIN_CONFIG))
    p.add_argument("--reps", type=int, default=10)
    p.add_argument("--steps", type=int, default=200, help="env steps of each e2e run")
    p.add_argument("--quick", action="store_true", help="update timings, 3 reps")
    p.add_argument("--run-dir", default="/tmp/learner_benchmark_run")
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    config = load_train_config(filename=args.config)
    report = {"benchmark": "learner", "config": asdict(config), "machine": machine_info(),
              "torch_threads": torch.get_num_threads()}
    report["update"] = update_timings(config, 3 if args.quick else args.reps)
    if not args.quick:
        bare = bare_workers_sps(config, args.steps, config.batch_size)
        e2e = training_sps(config, args.steps, args.run_dir)
        report["end_to_end"] = {"workers": config.workers, "backend": config.backend,
                                "utd": config.utd, "bare_workers_env_sps": round(bare, 2),
                                "training": e2e,
                                "training_fraction_of_bare": round(e2e["env_sps"] / bare, 3)}
    report["machine"]["load_average_1min_at_end"] = round(__import__("os").getloadavg()[0],
                                                          2)
    emit(report, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
