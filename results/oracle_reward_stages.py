#!/usr/bin/env python
"""Which of DexArt's reward stages the scripted oracle's successful episodes pass through.

The oracle solves every family (results/oracle.md), so its episodes show what the dense
reward pays for a grasp that works in this simulation: control steps per stage, the
palm-centre distance to the handle frame while the part moves, and the sum of the
``progress`` and ``contact`` terms. The reward stages are 1 = palm farther than the
stage distance, 2 = near without firm contact, and 3 = firm contact (systems/rewards.py).
Each family runs ``<family>/seen/000`` with seeds 0 and 1 in the env.

    python results/oracle_reward_stages.py [--families toilet laptop] [--seeds 0 1]
        [--out results/oracle_reward_stages.json]
"""

from __future__ import annotations

import argparse
import collections
import json
from pathlib import Path

import numpy as np

from dart_drake.models.objects.registry import CATEGORIES
from dart_drake.oracle_episode import episode_pose

HERE = Path(__file__).resolve().parent


def stage_profile(env, instance_id: str, seed: int) -> dict:
    """One oracle episode through ``env``: steps per reward stage and the palm distance."""
    from dart_drake.oracle import Oracle

    env.reset(seed=seed, options={"instance_id": instance_id,
                                  "object_pose": episode_pose(instance_id, seed)})
    station = env.current.station
    oracle = Oracle(station.plant, station.robot, station.obj)
    oracle.reset(env.plant_context)
    task = env.current.task
    stages: collections.Counter = collections.Counter()
    sums = collections.Counter()
    moving_distance, all_distance = [], []
    info: dict = {}
    for _ in range(env.config.horizon):
        before = task.progress(env.plant_context)
        _, _, terminated, truncated, info = env.step(oracle.act(env.plant_context))
        stages[int(info["stage"])] += 1
        for term in ("contact", "progress", "early_success"):
            sums[term] += info["reward_terms"][term]
        all_distance.append(task.palm_distance(env.plant_context))
        if info["progress"] > before + 1e-3:  # the part is moving towards the goal
            moving_distance.append(task.palm_distance(env.plant_context))
        if terminated or truncated:
            break
    return {"instance_id": instance_id, "seed": seed, "success": bool(info["task_success"]),
            "steps": sum(stages.values()),
            "steps_per_stage": {str(k): stages.get(k, 0) for k in (1, 2, 3)},
            "palm_distance_min_over_episode_m": round(float(np.min(all_distance)), 3),
            "palm_distance_while_moving_m": (
                {"min": round(float(np.min(moving_distance)), 3),
                 "median": round(float(np.median(moving_distance)), 3)}
                if moving_distance else None),
            "term_sums": {k: round(float(v), 3) for k, v in sums.items()}}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--families", nargs="+", default=list(CATEGORIES),
                   help="families (default: all seven)")
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1], help="episode seeds")
    p.add_argument("--out", default=str(HERE / "oracle_reward_stages.json"), help="JSON out")
    args = p.parse_args()
    for f in args.families:
        if f not in CATEGORIES:
            p.error(f"--families: {f!r} is not one of {list(CATEGORIES)}")
    from dart_drake.envs import make_env

    rows = []
    for family in args.families:
        env = make_env(family)
        for seed in args.seeds:
            rows.append({"family": family, **stage_profile(env, f"{family}/seen/000", seed)})
            r = rows[-1]
            print(f"{family} seed {seed}: stages {r['steps_per_stage']}, palm distance while "
                  f"the part moves {r['palm_distance_while_moving_m']}, success {r['success']}",
                  flush=True)
        env.close()
    with open(args.out, "w") as f:
        json.dump({"command": "python results/oracle_reward_stages.py", "episodes": rows}, f,
                  indent=1)


if __name__ == "__main__":
    main()
