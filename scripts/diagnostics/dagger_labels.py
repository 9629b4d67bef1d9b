"""How far are the oracle's labels from the actions that were executed? For each demo or
DAgger directory (``scripts/collect_demos.py`` output), the mean |executed − label| of
the 6 arm entries per episode, over the first, middle and last third of its steps,
averaged over the successful and over the failed episodes.

In the oracle's own demos the gap is the injected noise (E|N(0, 0.1²)| ≈ 0.08 before
clipping). In a DAgger round it is how much the oracle's label disagrees with the policy
that drove, on the states that policy reached. The oracle is a phase machine
(``dart_drake/oracle/controller.py``): its label depends on its phase and on the steps
spent in it, not on the state alone, so an episode the policy solved its own way can
still carry labels of another trajectory.

  python scripts/diagnostics/dagger_labels.py runs/demos/dispenser \\
      runs/dagger_chain_dispenser/dagger2 [--out labels.json]

Reads only the stored shards (numpy), no simulation.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

ARM = slice(0, 6)


def label_gaps(directory: str | Path) -> dict:
    """``{"successful": {...}, "failed": {...}}`` with each group's episode count, mean
    length and mean arm |executed − label| per third of the episode."""
    shards = sorted(Path(directory).glob("shards/*.npz"))
    if not shards:
        raise FileNotFoundError(f"{directory}: no shards/*.npz (a collect_demos.py output?)")
    groups: dict[bool, list[list[float]]] = {True: [], False: []}
    for path in shards:
        z = np.load(path)
        gap = np.abs(z["actions"][:, ARM] - z["labels"][:, ARM]).mean(axis=1)
        for e, success in enumerate(z["ep.success"]):
            g = gap[z["episode"] == e]
            thirds = np.array_split(g, 3)
            groups[bool(success)].append([len(g), *(float(t.mean()) for t in thirds)])
    out = {}
    for success, rows in groups.items():
        if rows:
            r = np.asarray(rows)
            out["successful" if success else "failed"] = {
                "episodes": len(r), "mean_length": float(r[:, 0].mean()),
                "arm_gap_by_third": [round(float(v), 4) for v in r[:, 1:].mean(axis=0)]}
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+", help="collect_demos.py output directories (demos or "
                   "DAgger rounds)")
    p.add_argument("--out", type=Path, help="also write the results as JSON here")
    args = p.parse_args(argv)
    results = {}
    for d in args.dirs:
        if not Path(d).is_dir():
            p.error(f"{d!r} is not a directory")
        results[d] = label_gaps(d)
        for group, r in results[d].items():
            print(f"{d}: {group} {r['episodes']} episodes, mean length "
                  f"{r['mean_length']:.0f}, arm |executed - label| by thirds "
                  f"{r['arm_gap_by_third']}")
    if args.out:
        args.out.write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
