"""Every evaluated ``dart_bootstrap`` policy beside the paper's DART, as one figure
(``scripts/plot_results.py``; ``results/bootstrap.png``).

Each point is one ``evaluate.py`` record under ``results/train/dart_bootstrap_<family>/``
(the family run's BC alone and final policy, and every BC of its variant folders), with
its exact 95 % (Wilson score) interval, so that a reader sees at a glance which gaps the
episode counts resolve. No policy is singled out: choosing the best point of the figure
would be choosing on the evaluation seeds.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from dart_drake.eval.bootstrap_table import PAPER_DART, VARIANT_DIRS
from dart_drake.eval.paired import SPLITS

# Variant folders grouped by what they change, for the colours.
GROUPS = {"family run: BC alone": ("bc",),
          "family run: final (BC, DAgger round, online phase)": ("final",),
          "BC other ways (DAgger, more demos, feedback expert, no clock)":
              ("dagger_chain", "bc_variants", "feedback_chain", "no_time"),
          "part-frame planner target": ("mpo_part",),
          "part feature (+ the planner target)": ("part_feature", "part_more",
                                                  "part_more2")}


@dataclass(frozen=True)
class Point:
    family: str
    label: str       # e.g. "final", "BC alone", "part_more/bc_policy"
    group: str
    split: str
    wins: int
    episodes: int

    @property
    def rate(self) -> float:
        return self.wins / self.episodes


def wilson(wins: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of ``wins`` successes in ``n`` episodes."""
    from scipy.stats import binomtest

    if n < 1 or not 0 <= wins <= n:
        raise ValueError(f"wilson: {wins} successes of {n} episodes")
    ci = binomtest(wins, n).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def _group(sub: str) -> str:
    for name, subs in GROUPS.items():
        if sub in subs:
            return name
    raise ValueError(f"variant folder {sub!r} is in no group of GROUPS")


def _points(path: Path, family: str, label: str, group: str) -> list[Point]:
    splits = json.loads(path.read_text())["splits"]
    out = []
    for split in SPLITS:
        eps = splits.get(split, {}).get("episodes", [])
        if eps:
            out.append(Point(family, label, group, split, sum(bool(e["success"]) for e in eps),
                             len(eps)))
    return out


def collect(train: Path) -> list[Point]:
    """Every evaluation under ``train/dart_bootstrap_*/`` (and its variant folders)."""
    points: list[Point] = []
    for run in sorted(train.glob("dart_bootstrap_*")):
        family = run.name.removeprefix("dart_bootstrap_")
        for name, label, key in (("eval_bc.json", "BC alone", "bc"),
                                 ("eval.json", "final", "final")):
            if (run / name).exists():
                points += _points(run / name, family, label, _group(key))
        for sub in VARIANT_DIRS:
            for ev in sorted((run / sub).glob("eval_*.json")):
                points += _points(ev, family, f"{sub}/{ev.stem.removeprefix('eval_')}",
                                  _group(sub))
    return points


def plot(points: list[Point], out: Path) -> Path:
    """Draw ``points`` (one panel per split, one column per family) to ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not points:
        raise ValueError("plot: no evaluations to draw")
    families = sorted({p.family for p in points},
                      key=lambda f: (f not in PAPER_DART, list(PAPER_DART).index(f)
                                     if f in PAPER_DART else 0, f))
    colours = dict(zip(GROUPS, ("0.6", "k", "tab:blue", "tab:green", "tab:orange"),
                       strict=True))
    fig, axes = plt.subplots(len(SPLITS), 1, figsize=(11, 8), sharex=True)
    for ax, split in zip(axes, SPLITS, strict=True):
        for i, family in enumerate(families):
            mine = [p for p in points if p.family == family and p.split == split]
            for j, p in enumerate(mine):
                x = i - 0.35 + 0.7 * (j + 0.5) / len(mine)
                lo, hi = wilson(p.wins, p.episodes)
                ax.errorbar(x, p.rate, yerr=[[p.rate - lo], [hi - p.rate]], fmt="o", ms=4,
                            color=colours[p.group], capsize=2, lw=1)
            if family in PAPER_DART:
                y = PAPER_DART[family][SPLITS.index(split)]
                ax.hlines(y, i - 0.42, i + 0.42, color="tab:red", lw=2)
        ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel(f"{split} success rate")
        ax.grid(axis="y", alpha=0.3)
    axes[-1].set_xticks(range(len(families)), families)
    present = {p.group for p in points}
    handles = [plt.Line2D([], [], color=c, marker="o", ls="", label=g)
               for g, c in colours.items() if g in present]
    handles.append(plt.Line2D([], [], color="tab:red", lw=2, label="the paper's DART"))
    fig.legend(handles=handles, fontsize=8, loc="lower center", ncol=3)
    axes[0].set_title("dart_bootstrap (privileged oracle demos), every evaluated policy, "
                      "Wilson 95 % intervals")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
