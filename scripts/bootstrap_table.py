#!/usr/bin/env python
"""Print the per-family Markdown table of results/bootstrap.md from the committed
dart_bootstrap runs (results/train/dart_bootstrap_<family>/: eval.json, eval_bc.json,
bootstrap.json, metrics.csv, the demo and DAgger manifests, replays/filmstrip.json,
dagger_chain/, bc_variants/) beside the paper's DART row and the oracle's rates
(results/oracle.json); dart_drake/eval/bootstrap_table.py.

    python scripts/bootstrap_table.py [--train results/train] [--oracle results/oracle.json]
    python scripts/bootstrap_table.py --test     # smoke: the committed files, checked
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dart_drake.eval.bootstrap_table import (
    PAPER_DART,
    failure_table,
    paired_table,
    render_table,
    replay_table,
    variants_table,
)

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--train", type=Path, default=ROOT / "results" / "train",
                   help="folder holding the dart_bootstrap_<family>/ run folders "
                   "(default: results/train)")
    p.add_argument("--oracle", type=Path, default=ROOT / "results" / "oracle.json",
                   help="the oracle evaluation whose summary gives its rates "
                   "(default: results/oracle.json)")
    p.add_argument("--test", action="store_true",
                   help="smoke mode: render the committed files and check that every paper "
                   "family has a row")
    args = p.parse_args(argv)
    if not args.train.is_dir():
        p.error(f"--train: {str(args.train)!r} is not a directory")
    if not args.oracle.is_file():
        p.error(f"--oracle: {str(args.oracle)!r} is not a file")
    text = render_table(args.train, args.oracle)
    print(text)
    print("\nFailure modes of the failed evaluation episodes (highest reward stage reached):\n")
    print(failure_table(args.train))
    print("\nBC alone against the final policy on the same instances and seeds:\n")
    print(paired_table(args.train))
    print("\nFailure replays (scripts/filmstrip.py; each folder's replays/):\n")
    print(replay_table(args.train))
    print("\nBC alone trained otherwise (scripts/dagger_chain.sh, scripts/bc_variants.sh; "
          "each folder's dagger_chain/ and bc_variants/):\n")
    print(variants_table(args.train))
    if args.test:
        missing = [f for f in PAPER_DART if f"| {f} |" not in text]
        if missing:
            raise RuntimeError(f"--test: families {missing} have no row")
        print("test ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
