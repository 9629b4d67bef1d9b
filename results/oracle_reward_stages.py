#!/usr/bin/env python
"""Which of DexArt's reward stages the scripted oracle's successful episodes pass through.

The oracle solves every family (results/oracle.md), so its episodes show what the dense
reward pays for a grasp that works in this simulation: control steps per stage, the
palm-centre distance to the handle frame while the part moves, and the sum of the
``progress`` and ``contact`` terms. The reward stages are 1 = palm farther than the
stage distance, 2 = near without firm contact, and 3 = firm contact (systems/rewards.py).
It also records how the hand holds the part: the most finger groups on it at once and
the steps with the palm on it (what the ``*_grasped`` proposition needs).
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
from dart_drake.oracle_episode import run_env_episode

HERE = Path(__file__).resolve().parent


def stage_profile(env, instance_id: str, seed: int) -> dict:
    """One oracle episode through ``env``: steps per reward stage, the palm distance, and
    how the hand holds the functional part (finger groups, palm)."""
    stages: collections.Counter = collections.Counter()
    sums: collections.Counter = collections.Counter()
    moving_distance, all_distance = [], []
    hold = {"max_finger_groups_on_part": 0, "steps_with_palm_on_part": 0}
    last_progress = [None]

    def on_step(env, oracle, info: dict) -> None:
        task, ctx = env.current.task, env.plant_context
        stages[int(info["stage"])] += 1
        for term in ("contact", "progress", "early_success"):
            sums[term] += info["reward_terms"][term]
        distance = task.palm_distance(ctx)
        all_distance.append(distance)
        if last_progress[0] is not None and info["progress"] > last_progress[0] + 1e-3:
            moving_distance.append(distance)  # the part is moving towards the goal
        last_progress[0] = info["progress"]
        summary = task.contact_summary(ctx)
        hold["max_finger_groups_on_part"] = max(hold["max_finger_groups_on_part"],
                                                summary.num_fingers_on_functional)
        hold["steps_with_palm_on_part"] += int(summary.palm_on_functional)

    result = run_env_episode(env, instance_id, seed, on_step=on_step)
    return {"instance_id": instance_id, "seed": seed, "success": result.success,
            "steps": sum(stages.values()),
            "steps_per_stage": {str(k): stages.get(k, 0) for k in (1, 2, 3)},
            "palm_distance_min_over_episode_m": round(float(np.min(all_distance)), 3),
            "palm_distance_while_moving_m": (
                {"min": round(float(np.min(moving_distance)), 3),
                 "median": round(float(np.median(moving_distance)), 3)}
                if moving_distance else None),
            **hold,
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
