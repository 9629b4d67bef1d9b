"""dart_drake/eval/results_plot.py and scripts/plot_results.py: the figure of every
evaluated dart_bootstrap policy against the paper."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from dart_drake.eval.results_plot import collect, plot, wilson

ROOT = Path(__file__).resolve().parents[2]


def _wilson_by_hand(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@pytest.mark.parametrize("k,n", [(77, 220), (0, 33), (33, 33), (5, 17)])
def test_wilson_matches_the_formula(k, n):
    lo, hi = wilson(k, n)
    assert (lo, hi) == pytest.approx(_wilson_by_hand(k, n), abs=1e-9)
    assert lo <= k / n <= hi


def test_wilson_refuses_impossible_counts():
    with pytest.raises(ValueError, match="12 successes of 10"):
        wilson(12, 10)


def _run(tmp: Path, family: str, sub: str, name: str, seen: list[bool]) -> None:
    d = tmp / f"dart_bootstrap_{family}" / sub
    d.mkdir(parents=True, exist_ok=True)
    eps = [{"instance": f"{family}/seen/000", "seed": i, "success": s}
           for i, s in enumerate(seen)]
    (d / name).write_text(json.dumps({"splits": {"seen": {"episodes": eps}}}))


def test_collect_groups_and_counts(tmp_path):
    _run(tmp_path, "box", "", "eval.json", [True, False, False])
    _run(tmp_path, "box", "part_more", "eval_bc_policy.json", [True, True, False, False])
    _run(tmp_path, "box", "not_a_variant", "eval_x.json", [True])      # ignored
    pts = {(p.label, p.group): (p.wins, p.episodes) for p in collect(tmp_path)}
    assert pts == {("final", "family run: final (BC, DAgger round, online phase)"): (1, 3),
                   ("part_more/bc_policy", "part feature (+ the planner target)"): (2, 4)}
    out = plot(collect(tmp_path), tmp_path / "fig" / "b.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="no evaluations"):
        plot([], tmp_path / "c.png")


def test_committed_records_include_the_cited_policies():
    pts = {(p.family, p.label, p.split): (p.wins, p.episodes)
           for p in collect(ROOT / "results" / "train")}
    assert pts[("laptop", "part_feature/bc_policy", "seen")] == (77, 220)
    assert pts[("box", "part_more/bc_policy", "unseen")] == (40, 120)


def test_script_smoke(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "plot_results.py"), "--test",
                          "--out", str(tmp_path / "b.png"), "--demos-out",
                          str(tmp_path / "d.png")], capture_output=True, text=True,
                         check=True).stdout
    assert "test ok" in out and (tmp_path / "b.png").stat().st_size > 10_000


def test_demo_series_of_the_committed_box_runs_grows_with_the_demos(tmp_path):
    from dart_drake.eval.results_plot import LONG_SERIES, demo_series, plot_demo_series

    series = demo_series(ROOT / "results" / "train")
    box = sorted((x, p.wins) for x, p in series["box"]
                 if p.split == "seen" and not p.label.startswith(LONG_SERIES))
    # 20, 40, 60, 80 and 100 oracle demos per seen instance, a few failed ones dropped
    assert [round(x) for x, _ in box] == [20, 40, 59, 79, 99]
    assert box[-1][1] > box[0][1]
    # twice the BC updates on the 100-per-instance demos: a point of its own, at 99
    long = [(x, p) for x, p in series["box"] if p.label.startswith("part_more4_long/")]
    assert sorted(p.split for _, p in long) == ["seen", "unseen"]
    assert {round(x) for x, _ in long} == {99}
    out = plot_demo_series(series, tmp_path / "d.png")
    assert out.read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(ValueError, match="no evaluated"):
        plot_demo_series({}, tmp_path / "e.png")
