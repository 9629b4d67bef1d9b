#!/usr/bin/env python
"""Draw every evaluated dart_bootstrap policy beside the paper's DART, per family and
split, with Wilson 95 % intervals (results/bootstrap.png, shown in results/bootstrap.md),
and the part-feature BCs' success against the number of oracle demos
(results/bootstrap_demos.png);
dart_drake/eval/results_plot.py. It reads the committed evaluate.py records under
results/train/dart_bootstrap_<family>/ (eval_bc.json, eval.json and each variant
folder's eval_*.json).

    python scripts/plot_results.py [--train results/train] [--out results/bootstrap.png]
        [--demos-out results/bootstrap_demos.png]
    python scripts/plot_results.py --test --out /tmp/b.png --demos-out /tmp/d.png  # smoke
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dart_drake.eval.bootstrap_table import PAPER_DART
from dart_drake.eval.results_plot import collect, demo_series, plot, plot_demo_series

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--train", type=Path, default=ROOT / "results" / "train",
                   help="folder holding the dart_bootstrap_<family>/ run folders "
                   "(default: results/train)")
    p.add_argument("--out", type=Path, default=ROOT / "results" / "bootstrap.png",
                   help="the PNG to write (default: results/bootstrap.png)")
    p.add_argument("--demos-out", type=Path, default=ROOT / "results" / "bootstrap_demos.png",
                   help="the PNG of success against oracle demos per instance for the "
                   "part-feature BCs (default: results/bootstrap_demos.png)")
    p.add_argument("--test", action="store_true",
                   help="smoke mode: check that every paper family has a point on both "
                   "splits")
    args = p.parse_args(argv)
    if not args.train.is_dir():
        p.error(f"--train: {str(args.train)!r} is not a directory")
    points = collect(args.train)
    if not points:
        p.error(f"--train: no evaluate.py records under {str(args.train)!r}/dart_bootstrap_*/")
    plot(points, args.out)
    print(f"{len(points)} evaluations ({len({(q.family, q.label) for q in points})} "
          f"policies) -> {args.out}")
    series = demo_series(args.train)
    if series:
        plot_demo_series(series, args.demos_out)
        print(f"demo series of {sorted(series)} -> {args.demos_out}")
    if args.test:
        have = {(q.family, q.split) for q in points}
        missing = [f for f in PAPER_DART if not {(f, "seen"), (f, "unseen")} <= have]
        if missing:
            raise RuntimeError(f"--test: families {missing} lack an evaluation on a split")
        print("test ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
