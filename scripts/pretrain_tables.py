#!/usr/bin/env python
"""Print the Markdown tables of results/pretrain.md from a pretraining results folder:
the data statistics (capture_stats.json) and one section per method
(<method>/metrics.json: segmentation, reconstruction, simsiam), whichever exist
(dart_drake/eval/pretrain_tables.py).

    python scripts/pretrain_tables.py [--results results/pretrain]
    python scripts/pretrain_tables.py --test     # smoke: the committed files, checked
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dart_drake.eval.pretrain_tables import METHODS, render_tables

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--results", type=Path, default=ROOT / "results" / "pretrain",
                   help="folder with capture_stats.json and <method>/metrics.json "
                   "(default: results/pretrain)")
    p.add_argument("--test", action="store_true",
                   help="smoke mode: render the committed results/pretrain files and "
                   "check that the data section and every method's section are there")
    args = p.parse_args(argv)
    if not args.results.is_dir():
        p.error(f"--results: {str(args.results)!r} is not a directory")
    text = render_tables(args.results)
    print(text)
    if args.test:
        missing = [h for h in ("## Data", *(f"## {m} " for m in METHODS)) if h not in text]
        if missing:
            raise RuntimeError(f"--test: sections {missing} missing from {args.results}")
        print("test ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
