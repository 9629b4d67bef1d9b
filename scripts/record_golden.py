"""Record the golden episodes (one per family) that tests/envs/test_golden_episodes.py
replays bit for bit. Re-record only for a documented, intended change of the env."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from dart_drake.eval.golden import GOLDEN_STEPS, record_golden
from dart_drake.families import family_names

DEFAULT_DIR = Path(__file__).resolve().parents[1] / "tests" / "data" / "golden"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--family", nargs="+", default=list(family_names()),
                   help="families to record (default: all)")
    p.add_argument("--out", type=Path, default=DEFAULT_DIR,
                   help="folder for <family>.npz (default: tests/data/golden)")
    p.add_argument("--steps", type=int, default=GOLDEN_STEPS,
                   help=f"control steps per episode (default {GOLDEN_STEPS})")
    p.add_argument("--test", action="store_true", help="smoke mode: 3 steps of laptop into --out")
    a = p.parse_args(argv)
    if a.test:
        a.family, a.steps = ["laptop"], 3
    unknown = [f for f in a.family if f not in family_names()]
    if unknown:
        p.error(f"--family: unknown {unknown}; known: {list(family_names())}")
    a.out.mkdir(parents=True, exist_ok=True)
    for family in a.family:
        rec = record_golden(family, steps=a.steps)
        np.savez_compressed(a.out / f"{family}.npz", **rec)
        print(f"{family}: {a.steps} steps, return {rec['reward'].sum():.4f} -> "
              f"{a.out / (family + '.npz')}")


if __name__ == "__main__":
    main()
