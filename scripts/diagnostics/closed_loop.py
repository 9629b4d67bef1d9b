"""A policy drives one Laptop episode while a shadow oracle labels every state it visits:
how far the policy's arm command (the 6 palm-twist entries) is from the oracle's, per
phase of the oracle's machine, and how far the lid gets. The episode starts from the
state of a demo episode (same instance, seed and object pose), so step 0 is a training
observation.

  python scripts/diagnostics/closed_loop.py \
      --checkpoint runs/bc_sample/checkpoints/bc_policy.pt --instance laptop/seen/000 --seed 0

Outputs: results/train/dart_bootstrap_laptop_pilot/diagnostics/. Needs a demo set and a
trained checkpoint, so it has no ``--test``; tests/test_diagnostics_scripts.py runs
``--help``.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace

import numpy as np
import torch

from dart_drake.envs.dart_env import DartEnv
from dart_drake.oracle.controller import make_oracle
from dart_drake.oracle.episode import episode_pose
from dart_drake.rl.evaluation import action_seed
from dart_drake.rl.loop import load_agent, load_planner


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--checkpoint", required=True, help="a policy (.pt) with its planner")
    p.add_argument("--instance", default="laptop/seen/000")
    p.add_argument("--seed", type=int, default=0, help="episode seed (demo seeds: 0..N-1)")
    args = p.parse_args()
    torch.set_num_threads(1)
    agent, config = load_agent(args.checkpoint)
    planner = load_planner(args.checkpoint)
    cfg = replace(config.env, instances=[args.instance])
    cfg.__post_init__()
    env = DartEnv(config=cfg, mpo_provider=None if planner is None
                  else planner.mpo_provider(cfg.num_points))
    obs, _ = env.reset(seed=args.seed, options={
        "instance_id": args.instance, "object_pose": episode_pose(args.instance, args.seed)})
    view = env.privileged()
    oracle = make_oracle(view)
    oracle.reset(view.plant_context)
    per_phase: dict[str, list[float]] = {}
    best, success, t = 0.0, False, 0
    for t in range(cfg.horizon):
        label = np.clip(oracle.act(view.plant_context), -1.0, 1.0)
        a = np.clip(agent.select_action(obs, deterministic=True,
                                        seed=action_seed(args.seed, t)), -1.0, 1.0)
        per_phase.setdefault(oracle.phase, []).append(float(np.abs(a[:6] - label[:6]).mean()))
        obs, _, term, trunc, info = env.step(a)
        best = max(best, float(info.get("progress", 0.0)))
        success = success or bool(info.get("is_success", False))
        if term or trunc:
            break
    env.close()
    print(json.dumps({"checkpoint": args.checkpoint, "instance": args.instance,
                      "seed": args.seed, "steps": t + 1, "success": success,
                      "max_progress": round(best, 3),
                      "arm_error_by_oracle_phase": {k: {"steps": len(v),
                                                        "mean": round(float(np.mean(v)), 3)}
                                                    for k, v in per_phase.items()}}))


if __name__ == "__main__":
    main()
