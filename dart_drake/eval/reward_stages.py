"""Which of DexArt's reward stages the scripted oracle's episodes pass through.

The oracle solves every family (results/oracle.md), so its episodes show what the dense
reward pays for a grasp that works in this simulation: control steps per stage, the
palm-centre distance to the handle frame while the part moves, and the sums of the
``contact``, ``progress`` and ``early_success`` reward terms. The reward stages are
1 = palm farther than the stage distance, 2 = near without firm contact, 3 = firm
contact (systems/rewards.py). :func:`stage_profile` also records how the hand holds
the part: the most finger groups on it at once and the steps with the palm on it (what
the ``*_grasped`` proposition needs).

CLI: ``scripts/oracle_reward_stages.py`` (writes results/oracle_reward_stages.json).
"""

from __future__ import annotations

import collections
from collections.abc import Callable, Iterable

import numpy as np

from dart_drake.envs import make_env
from dart_drake.oracle import run_env_episode


def stage_profile(env, instance_id: str, seed: int) -> dict:
    """One oracle episode of ``instance_id`` (pose seeded by ``seed``) through ``env``
    (a ``DartEnv`` of its family): steps per reward stage, the palm distance, how the
    hand holds the functional part and the reward-term sums."""
    stages: collections.Counter = collections.Counter()
    sums: collections.Counter = collections.Counter()
    moving_distance, all_distance = [], []
    hold = {"max_finger_groups_on_part": 0, "steps_with_palm_on_part": 0}
    last_progress = [None]

    def on_step(env, oracle, info: dict) -> None:
        view = env.unwrapped.privileged()
        task, ctx = view.task, view.plant_context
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


def profile_families(families: Iterable[str], seeds: Iterable[int], horizon: int = 250,
                     on_row: Callable[[dict], None] | None = None) -> list[dict]:
    """:func:`stage_profile` of ``<family>/seen/000`` for every family and seed, each
    family in one env with ``horizon`` control steps; ``on_row(row)`` after each."""
    seeds = list(seeds)
    rows = []
    for family in families:
        env = make_env(family, horizon=horizon)
        try:
            for seed in seeds:
                rows.append({"family": family,
                             **stage_profile(env, f"{family}/seen/000", seed)})
                if on_row is not None:
                    on_row(rows[-1])
        finally:
            env.close()
    return rows
