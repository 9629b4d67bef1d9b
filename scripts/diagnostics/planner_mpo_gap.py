#!/usr/bin/env python
"""How far apart two checkpoints' contact planners put the MPO on the same first frames.

``dart_drake.rl.ensemble.load_policy`` refuses to ensemble checkpoints whose planners
differ, because the env's MPO (an observation input) comes from the first one's. This
measures what a mixed ensemble would have fed the others: for the first episode frame of
``--episodes`` seeds on each of the first ``--instances`` instances of a split (episode
seeds as in the evaluation, from ``--seed``), both planners' MPO and the distance
between them. Prints JSON (per frame and the median/max distance in metres).

    python scripts/diagnostics/planner_mpo_gap.py --a A.pt --b B.pt --instances 6
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace

import numpy as np

from dart_drake.envs.dart_env import DartEnv
from dart_drake.rl.evaluation import episode_seed
from dart_drake.rl.loop import load_agent, load_planner


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--a", required=True, help="first checkpoint (.pt); its env config is used")
    p.add_argument("--b", required=True, help="second checkpoint (.pt)")
    p.add_argument("--split", choices=("seen", "unseen"), default="seen",
                   help="instance split (default seen)")
    p.add_argument("--instances", type=int, default=6,
                   help="the split's first N instances (default 6)")
    p.add_argument("--episodes", type=int, default=1,
                   help="first frames per instance (default 1)")
    p.add_argument("--seed", type=int, default=2_000_000_000,
                   help="first episode seed (default 2e9, the validation seeds)")
    args = p.parse_args(argv)
    if args.instances < 1 or args.episodes < 1:
        p.error(f"--instances and --episodes must be >= 1, got {args.instances} and "
                f"{args.episodes}")
    planners = [load_planner(c) for c in (args.a, args.b)]
    missing = [c for c, pl in zip((args.a, args.b), planners, strict=True) if pl is None]
    if missing:
        p.error(f"no contact planner in {', '.join(missing)}")
    _, config = load_agent(args.a)
    env_cfg = replace(config.env, split=args.split, instances=[])
    frames = []
    for i, iid in enumerate(env_cfg.instance_ids()[:args.instances]):
        env = DartEnv(config=replace(env_cfg, instances=[iid]))
        try:
            for k in range(args.episodes):
                s = episode_seed(args.seed, i, k)
                obs, _ = env.reset(seed=s, options={"instance_id": iid})
                mpos = []
                for pl in planners:
                    cloud = pl.object_cloud_from_observation(obs, config.env.num_points)
                    mpos.append(None if cloud is None else pl.mpo_of(cloud))
                gap = (None if any(m is None for m in mpos)
                       else float(np.linalg.norm(mpos[0] - mpos[1])))
                frames.append({"instance": iid, "seed": s, "gap_m": gap,
                               "mpo_a": None if mpos[0] is None else mpos[0].tolist(),
                               "mpo_b": None if mpos[1] is None else mpos[1].tolist()})
        finally:
            env.close()
    gaps = [f["gap_m"] for f in frames if f["gap_m"] is not None]
    print(json.dumps({"a": args.a, "b": args.b, "split": args.split, "frames": frames,
                      "median_gap_m": float(np.median(gaps)) if gaps else None,
                      "max_gap_m": float(np.max(gaps)) if gaps else None}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
