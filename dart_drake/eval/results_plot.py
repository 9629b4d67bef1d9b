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

from dart_drake.eval.bootstrap_runs import (
    DEMO_SERIES,
    ENSEMBLE_DIR,
    LONG_SERIES,
    SETTING_SERIES,
)
from dart_drake.eval.bootstrap_table import PAPER_DART, run_evaluations
from dart_drake.eval.paired import SPLITS

# Variant folders grouped by what they change, for the colours.
GROUPS = {"family run: BC alone": ("bc",),
          "family run: final (BC, DAgger round, online phase)": ("final",),
          "BC other ways (DAgger, more demos, feedback expert, no clock)":
              ("dagger_chain", "bc_variants", "feedback_chain", "no_time"),
          "part-frame planner target": ("mpo_part",),
          "part feature (+ the planner target)": DEMO_SERIES,
          "part feature, more BC updates": LONG_SERIES,
          "ensemble of part-feature BCs (mean action)": (ENSEMBLE_DIR,),
          "part feature, width / demo noise / EMA / chunks": SETTING_SERIES}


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
        for label, kind, path in run_evaluations(run):
            points += _points(path, family, label, _group(kind))
    return points


def demo_series(train: Path) -> dict[str, list[tuple[float, Point]]]:
    """family -> [(kept oracle demo episodes per seen instance, Point), ...] over the
    ``DEMO_SERIES`` and ``LONG_SERIES`` folders that were evaluated, for both splits."""
    out: dict[str, list[tuple[float, Point]]] = {}
    for run in sorted(train.glob("dart_bootstrap_*")):
        family = run.name.removeprefix("dart_bootstrap_")
        for sub in DEMO_SERIES + LONG_SERIES:
            ev, rec = run / sub / "eval_bc_policy.json", run / sub / "bc_policy_bootstrap.json"
            if not (ev.exists() and rec.exists()):
                continue
            n_seen = len(json.loads(ev.read_text())["splits"]["seen"]["per_instance"])
            demos = json.loads(rec.read_text())["metrics"]["bootstrap/demo_episodes"]
            for p in _points(ev, family, f"{sub}/bc_policy", _group(sub)):
                out.setdefault(family, []).append((demos / n_seen, p))
    return out


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, out: Path) -> Path:
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    _pyplot().close(fig)
    return out


def _errorbar(ax, k: int, pts: list[tuple[float, Point]], **style):
    xs = [x + 0.4 * (k - 1.5) for x, _ in pts]   # families side by side, not on top
    ys = [p.rate for _, p in pts]
    ci = [wilson(p.wins, p.episodes) for _, p in pts]
    return ax.errorbar(xs, ys, yerr=[[y - lo for y, (lo, _) in zip(ys, ci, strict=True)],
                                     [hi - y for y, (_, hi) in zip(ys, ci, strict=True)]],
                       capsize=2, **style)


def plot_demo_series(series: dict[str, list[tuple[float, Point]]], out: Path) -> Path:
    """Success against oracle demos per seen instance, one panel per split: the
    ``DEMO_SERIES`` as lines, the ``LONG_SERIES`` (more BC updates) as open squares."""
    plt = _pyplot()
    if not series:
        raise ValueError("plot_demo_series: no evaluated part-feature BC")
    fig, axes = plt.subplots(1, len(SPLITS), figsize=(10, 4), sharey=True)
    for ax, split in zip(axes, SPLITS, strict=True):
        for k, (family, pts) in enumerate(sorted(series.items())):
            mine = sorted(((x, p) for x, p in pts if p.split == split),
                          key=lambda m: (m[0], m[1].label))
            long = [(x, p) for x, p in mine if p.group == _group(LONG_SERIES[0])]
            line = _errorbar(ax, k, [m for m in mine if m not in long], marker="o", ms=4,
                             lw=1.2, label=family)
            for marker, part in (("s", [m for m in long if "_long2/" not in m[1].label]),
                                 ("D", [m for m in long if "_long2/" in m[1].label])):
                if part:
                    _errorbar(ax, k, part, marker=marker, ms=6, mfc="none", ls="none",
                              color=line[0].get_color())
            if family in PAPER_DART:
                ax.axhline(PAPER_DART[family][SPLITS.index(split)], ls=":", lw=1,
                           color=line[0].get_color())
        ax.set_xlabel("kept oracle demo episodes per seen instance")
        ax.set_title(f"{split} instances")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("success rate (Wilson 95 %)")
    axes[-1].legend(fontsize=8, title="dotted: the paper's DART", title_fontsize=8)
    fig.suptitle("BC alone with the part feature: more oracle demos (20000 BC updates; "
                 "open squares: 40000, open diamonds: 80000)", fontsize=10)
    fig.tight_layout()
    return _save(fig, out)


def plot(points: list[Point], out: Path) -> Path:
    """Draw ``points`` (one panel per split, one column per family) to ``out``."""
    plt = _pyplot()
    if not points:
        raise ValueError("plot: no evaluations to draw")
    families = sorted({p.family for p in points},
                      key=lambda f: (f not in PAPER_DART, list(PAPER_DART).index(f)
                                     if f in PAPER_DART else 0, f))
    colours = dict(zip(GROUPS, ("0.6", "k", "tab:blue", "tab:green", "tab:orange",
                                "tab:purple", "tab:brown", "tab:cyan"),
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
    return _save(fig, out)
