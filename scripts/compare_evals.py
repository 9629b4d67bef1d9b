#!/usr/bin/env python
"""Compare two policies on the episodes both ran (the same instance and seed), per split:
each side's successes, the episodes only one side won, the exact two-sided sign test on
those (the paired test) and Fisher's exact test on the two counts (unpaired);
dart_drake/eval/paired.py.

A record is an evaluate.py JSON (both splits) or a select_policy.py JSON (validation
episodes of the seen split) with the candidate's name after a colon, which may be left
out when it has one candidate:

    python scripts/compare_evals.py RUN_A/eval.json RUN_B/eval.json
    python scripts/compare_evals.py RUN_A/selection.json:bc_policy RUN_B/selection.json:last
    python scripts/compare_evals.py A.json B.json --json        # machine-readable
    python scripts/compare_evals.py --test    # smoke: two committed Laptop evaluations
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from dart_drake.eval.paired import compare, render

ROOT = Path(__file__).resolve().parents[1]
TEST_PAIR = ("results/train/dart_bootstrap_laptop/part_feature/eval_bc_policy.json",
             "results/train/dart_bootstrap_laptop/eval.json")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("a", nargs="?", help="record A: an evaluate.py JSON, or a "
                   "select_policy.py JSON as PATH[:CANDIDATE]")
    p.add_argument("b", nargs="?", help="record B, the same kinds as A")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (per split: episodes, wins, rates, only-A, "
                   "only-B, sign_p, fisher_p) instead of a Markdown table")
    p.add_argument("--test", action="store_true",
                   help="smoke mode: compare two committed Laptop evaluations and check the "
                   "paired counts against each record's own success rate")
    args = p.parse_args(argv)
    if args.test:
        args.a, args.b = (str(ROOT / f) for f in TEST_PAIR)
    if args.a is None or args.b is None:
        p.error("give two records, A and B (or --test)")
    try:
        results = compare(args.a, args.b)
    except (FileNotFoundError, ValueError) as err:
        p.error(str(err))
    if args.json:
        print(json.dumps({"a": args.a, "b": args.b,
                          "splits": {r.split: r.as_dict() for r in results}}, indent=1))
    else:
        print(render(results, args.a, args.b))
    if args.test:
        # the counts from the paired episodes must match each record's own summary, and the
        # two records (the same protocol) must pair on every episode
        for spec, side in ((args.a, "a"), (args.b, "b")):
            splits = json.loads(Path(spec).read_text())["splits"]
            for r in results:
                rec = splits[r.split]
                wins = getattr(r, f"wins_{side}")
                if r.episodes != len(rec["episodes"]) or \
                        abs(wins / r.episodes - rec["success_rate"]) > 1e-9:
                    raise RuntimeError(f"--test: {r.split} of {spec}: {wins}/{r.episodes} "
                                       f"paired, the record says {rec['success_rate']} over "
                                       f"{len(rec['episodes'])} episodes")
        print("test ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
