#!/usr/bin/env python
"""Which of DexArt's reward stages the scripted oracle's episodes pass through.

Runs the oracle on ``<family>/seen/000`` with each seed in the family's env and records
control steps per reward stage (1 far, 2 near, 3 firm contact), the palm-centre
distance to the handle frame (over the episode and while the part moves), the most
finger groups on the part, the steps with the palm on it and the reward-term sums
(dart_drake/eval/reward_stages.py).

    python scripts/oracle_reward_stages.py [--families toilet laptop] [--seeds 0 1]
        [--out results/oracle_reward_stages.json]
    python scripts/oracle_reward_stages.py --test     # smoke: laptop, 20 steps, seconds
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from dart_drake.eval.reward_stages import profile_families
from dart_drake.families import family_names

ROOT = Path(__file__).resolve().parents[1]
TEST_STEPS = 20


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--families", nargs="+", default=list(family_names()), choices=family_names(),
                   help="families whose <family>/seen/000 is run (default: all)")
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1],
                   help="episode seeds: the object pose of each episode (default 0 1)")
    p.add_argument("--out", default=None,
                   help="output JSON (default: results/oracle_reward_stages.json; with "
                   "--test a temporary file)")
    p.add_argument("--test", action="store_true",
                   help=f"smoke mode: laptop, seed 0, a {TEST_STEPS}-step horizon; checks "
                   "the profile adds up; seconds")
    return p


def main(argv: list[str] | None = None) -> int:
    p = _parser()
    args = p.parse_args(argv)
    if any(s < 0 for s in args.seeds):
        p.error(f"--seeds must be non-negative, got {args.seeds}")
    horizon, tmp = 250, None
    if args.test:
        args.families, args.seeds, horizon = ["laptop"], [0], TEST_STEPS
        if args.out is None:
            tmp = tempfile.TemporaryDirectory(prefix="reward_stages_test_")
            args.out = str(Path(tmp.name) / "stages.json")
    if args.out is None:
        args.out = str(ROOT / "results" / "oracle_reward_stages.json")

    def show(r: dict) -> None:
        print(f"{r['family']} seed {r['seed']}: stages {r['steps_per_stage']}, palm distance "
              f"while the part moves {r['palm_distance_while_moving_m']}, success "
              f"{r['success']}", flush=True)

    rows = profile_families(args.families, args.seeds, horizon=horizon, on_row=show)
    with open(args.out, "w") as f:
        json.dump({"command": "python scripts/oracle_reward_stages.py", "episodes": rows}, f,
                  indent=1)
    if args.test:
        (row,) = rows
        if row["steps"] != TEST_STEPS or sum(row["steps_per_stage"].values()) != TEST_STEPS:
            raise RuntimeError(f"--test: expected {TEST_STEPS} steps, got {row}")
        print("test ok")
    if tmp is not None:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
