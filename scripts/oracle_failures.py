#!/usr/bin/env python
"""Replay every failed episode of an oracle evaluation and say why it failed.

Each failure in the evaluation JSON (``--records``, written by scripts/oracle.py) is
re-run on the station backend with a contact probe on every control step and given one
cause: arm blocks the object / lost contact near the goal / off the part while
actuating / on the part, no progress / other (checked in that order; the rules are in
dart_drake/eval/oracle_failures.py). A replay that succeeds is a ``replay mismatch``.
The replay horizon is the records' ``meta.horizon_control_steps`` (default 250).

Writes JSON (``--out``) and prints a Markdown table of causes per family.

    python scripts/oracle_failures.py [--records results/oracle.json] [--family toilet]
        [--arm-force 50] [--out results/oracle_failures.json]
    python scripts/oracle_failures.py --test      # smoke: one failure, 30 steps, seconds
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from dart_drake.eval.oracle_failures import CAUSES, REPLAY_MISMATCH, cause_table, replay_failures
from dart_drake.families import family_names

ROOT = Path(__file__).resolve().parents[1]
TEST_HORIZON = 30


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--records", default=str(ROOT / "results" / "oracle.json"),
                   help="evaluation JSON of scripts/oracle.py whose failed episodes are "
                   "replayed (default: results/oracle.json)")
    p.add_argument("--family", nargs="+", default=None, choices=family_names(),
                   help="replay only the failures of these families (default: all)")
    p.add_argument("--arm-force", type=float, default=50.0,
                   help="arm–object contact force in N above which a failure counts as "
                   "'arm blocks the object' (default 50)")
    p.add_argument("--out", default=None,
                   help="output JSON: one row per failure (default: "
                   "results/oracle_failures.json; with --test a temporary file)")
    p.add_argument("--test", action="store_true",
                   help=f"smoke mode: replay only the first failure of --records for "
                   f"{TEST_HORIZON} control steps and check the row; seconds")
    return p


def main(argv: list[str] | None = None) -> int:
    p = _parser()
    args = p.parse_args(argv)
    if not args.arm_force > 0:
        p.error(f"--arm-force must be > 0, got {args.arm_force}")
    with open(args.records) as f:
        data = json.load(f)
    records = data["episodes"]
    horizon = int(data.get("meta", {}).get("horizon_control_steps", 250))
    tmp = None
    if args.test:
        records = [r for r in records if not r["success"]][:1]
        if not records:
            p.error(f"--test: {args.records} has no failed episode to replay")
        horizon = TEST_HORIZON
        if args.out is None:
            tmp = tempfile.TemporaryDirectory(prefix="oracle_failures_test_")
            args.out = str(Path(tmp.name) / "failures.json")
    if args.out is None:
        args.out = str(ROOT / "results" / "oracle_failures.json")

    def show(n: int, total: int, row: dict) -> None:
        print(f"[{n + 1}/{total}] {row['instance_id']} seed {row['seed']}: {row['cause']}",
              flush=True)

    rows = replay_failures(records, args.arm_force, families=args.family, horizon=horizon,
                           on_row=show)
    with open(args.out, "w") as f:
        json.dump({"records": args.records, "arm_force_n": args.arm_force,
                   "horizon_control_steps": horizon, "failures": rows}, f, indent=1)
    print("\n" + cause_table(rows))
    if args.test:
        if len(rows) != 1 or rows[0]["cause"] not in (*CAUSES, REPLAY_MISMATCH):
            raise RuntimeError(f"--test: unexpected rows {rows}")
        if json.loads(Path(args.out).read_text())["failures"] != rows:
            raise RuntimeError(f"--test: {args.out} does not hold the replayed rows")
        print("test ok")
    if tmp is not None:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
