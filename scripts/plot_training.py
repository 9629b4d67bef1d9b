"""Training curve of a run: rolling success rate and mean steps of successful episodes
vs env steps (the paper's training-curve figure), from RUN/metrics.csv.

  python scripts/plot_training.py --run runs/laptop --out runs/laptop/curve.png
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import defaultdict
from pathlib import Path


def read_series(metrics_csv: Path) -> dict[str, list[tuple[int, float]]]:
    series: dict[str, list[tuple[int, float]]] = defaultdict(list)
    with open(metrics_csv, newline="") as f:
        for row in csv.DictReader(f):
            series[row["name"]].append((int(row["env_steps"]), float(row["value"])))
    return series


def main(argv: list[str] | None = None) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--run", required=True, help="run directory holding metrics.csv")
    p.add_argument("--out", default=None, help="default RUN/curve.png")
    args = p.parse_args(argv)
    run = Path(args.run)
    series = read_series(run / "metrics.csv")
    if "rollout/success_rate" not in series:
        p.error(f"{run / 'metrics.csv'} has no rollout/success_rate rows yet")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.5))
    for name, label in (("rollout/success_rate", "training episodes (rolling 100)"),
                        ("eval/seen_success_rate", "eval seen (σ = 0)"),
                        ("eval/unseen_success_rate", "eval unseen (σ = 0)")):
        if name in series:
            x, y = zip(*series[name], strict=True)
            ax1.plot(x, y, marker="o" if name.startswith("eval") else None, label=label)
    ax1.set(xlabel="env steps", ylabel="success rate", ylim=(0, 1.02))
    ax1.legend(fontsize=8)
    if "rollout/success_steps" in series:
        x, y = zip(*series["rollout/success_steps"], strict=True)
        ax2.plot(x, y)
    ax2.set(xlabel="env steps", ylabel="steps of successful episodes")
    fig.suptitle(run.name)
    fig.tight_layout()
    out = Path(args.out or run / "curve.png")
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
