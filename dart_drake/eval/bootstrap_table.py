"""The per-family table of results/bootstrap.md (oracle-bootstrapped DART, issue 14).

Each family's committed run folder ``<train>/dart_bootstrap_<family>/`` holds
``eval.json`` (the final policy) and ``eval_bc.json`` (BC alone, before the online phase),
both from ``scripts/evaluate.py`` (σ = 0, 20 episodes per instance, seen and unseen),
``bootstrap.json`` (the demo set's manifest), ``metrics.csv``, the demo and DAgger
manifests and each DAgger round's BC record (``dagger_bc<r>_bootstrap.json``), and
``selection.json`` when the run chose between the two on validation seeds
(``scripts/select_policy.py``), ``replays/filmstrip.json`` (``scripts/filmstrip.py``) and
``dagger_chain/``, ``bc_variants/``, ``feedback_chain/`` and ``no_time/`` when BC alone
was also trained otherwise (``scripts/dagger_chain.sh``, ``scripts/bc_variants.sh``,
``scripts/dagger_chain.sh`` with the state-feedback expert, the clock input zeroed).
:func:`render_table` puts them beside the paper's DART row and the oracle's own rates
(``results/oracle.json``); families without a run show "—".

CLI: ``scripts/bootstrap_table.py``.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from dart_drake.eval.bootstrap_runs import VARIANT_DIRS
from dart_drake.eval.paired import SPLITS, fisher_p, pair_episodes, paired_split
from dart_drake.families import family_names

# The paper's DART row: success rates (seen, unseen) and total training hours (RTX 3090).
PAPER_DART = {"toilet": (0.944, 0.626), "faucet": (0.836, 0.587), "laptop": (0.952, 0.872),
              "trashcan": (0.733, 0.633), "dispenser": (0.880, 0.420), "box": (0.861, 0.710)}
PAPER_HOURS = {"toilet": 11.883, "faucet": 15.432, "laptop": 23.020, "trashcan": 11.574,
               "dispenser": 14.172, "box": 22.281}


def _rates(path: Path) -> dict[str, tuple[float, int, int]] | None:
    """split -> (success rate, successes, episodes) of an evaluate.py JSON, or None."""
    if not path.exists():
        return None
    data = json.loads(path.read_text())
    out = {}
    for split, rec in data["splits"].items():
        n = len(rec["per_instance"]) * int(data["episodes_per_instance"])
        rate = float(rec["success_rate"])
        out[split] = (rate, round(rate * n), n)
    return out


def _cell(rates: dict | None) -> str:
    if rates is None:
        return "—"
    return " / ".join(f"{rates[s][0]:.3f} ({rates[s][1]}/{rates[s][2]})" if s in rates
                      else "—" for s in SPLITS)


def _online_max(run: Path, column: str) -> float:
    """The largest ``column`` over metrics.csv's online rows (env_steps > 0; the bootstrap
    phases log at env step 0, and the online phase's wall clock starts after them)."""
    with open(run / "metrics.csv") as f:
        return max((float(r[column]) for r in csv.DictReader(f) if float(r["env_steps"]) > 0),
                   default=0.0)


def _wall(run: Path) -> str:
    """Minutes of every step, summed from their own records: the oracle demos and each
    DAgger round's collection (``*manifest.json``: ``collect_wall_s``, the sum of its
    shards' times, so with 2 workers about twice the collection's wall time), the
    bootstrap phases of each round's BC and of the run (``*bootstrap.json``), the online
    phase (``metrics.csv``) and the validation choice (``selection.json``). Summed because
    steps of different families may share the cores concurrently."""
    manifests = sorted(run.glob("*manifest.json"))
    if not manifests or not (run / "metrics.csv").exists():
        return "—"
    wall = sum(float(json.loads(m.read_text())["collect_wall_s"]) for m in manifests)
    wall += sum(float(json.loads(b.read_text())["metrics"]["bootstrap/wall_with_eval_s"])
                for b in run.glob("*bootstrap.json"))
    wall += _online_max(run, "wall_s")
    if (run / "selection.json").exists():
        wall += float(json.loads((run / "selection.json").read_text()).get("wall_s", 0.0))
    return f"{wall / 60:.0f} min"


SELECTED_EVAL = {"bc_policy": ("eval_bc.json", "BC alone"), "last": ("eval.json", "final")}


def _selection(run: Path) -> tuple[str, dict | None]:
    """The selection cell (which policy, each candidate's validation successes) and the
    selected policy's evaluation rates; ("—", None) without ``selection.json``."""
    if not (run / "selection.json").exists():
        return "—", None
    sel = json.loads((run / "selection.json").read_text())
    name, label = SELECTED_EVAL[sel["selected"]]
    votes = " vs ".join(f"{c['successes']}/{c['episodes']}"
                        for c in sel["candidates"].values())
    return f"{label} ({votes})", _rates(run / name)


def _beats(rates: dict | None, paper: tuple[float, float] | None) -> str:
    if rates is None or paper is None:
        return "—"
    return " / ".join("yes" if rates[s][0] >= p else "no"
                      for s, p in zip(SPLITS, paper, strict=True))


def _budget(run: Path) -> str:
    """Oracle demo episodes kept (+ each DAgger round's episodes, ``dagger<r>_manifest.json``)
    and the online env steps."""
    manifest = json.loads((run / "bootstrap.json").read_text())["demo_manifest"]
    eps = f"{manifest['successful_episodes']}"
    for d in sorted(run.glob("dagger*_manifest.json")):
        eps += f" + {json.loads(d.read_text())['episodes']}"
    return f"{eps} / {int(_online_max(run, 'env_steps'))}"


def family_row(family: str, train: Path, oracle: dict) -> str:
    """One Markdown table row: paper, oracle, BC alone, final policy, the validation
    choice, budget, wall time."""
    paper = PAPER_DART.get(family)
    paper_cell = f"{paper[0]:.3f} / {paper[1]:.3f}" if paper else "— (not in the paper's row)"
    orc = oracle.get(family, {})
    oracle_cell = " / ".join(f"{orc[s]['success_rate']:.3f}" if s in orc else "—"
                             for s in SPLITS) if orc else "—"
    run = train / f"dart_bootstrap_{family}"
    final, bc = _rates(run / "eval.json"), _rates(run / "eval_bc.json")
    chosen, selected = _selection(run)
    budget = _budget(run) if (run / "bootstrap.json").exists() else "—"
    wall = _wall(run) if run.is_dir() else "—"
    hours = f"{PAPER_HOURS[family]:.3f}" if family in PAPER_HOURS else "—"
    return (f"| {family} | {paper_cell} | {oracle_cell} | {_cell(bc)} | {_cell(final)} | "
            f"{_beats(final, paper)} | {chosen} | {_beats(selected, paper)} | {budget} | "
            f"{wall} | {hours} |")


def render_table(train: Path, oracle_json: Path) -> str:
    """The Markdown table: the paper's families in its order, then the other registered
    ones."""
    oracle = json.loads(oracle_json.read_text())["summary"]
    rows = ["| family | paper DART seen / unseen | oracle seen / unseen | BC alone seen / "
            "unseen | dart_bootstrap (final) seen / unseen | final ≥ paper | selected on "
            "validation (BC vs final successes) | selected ≥ paper | demo episodes "
            "(oracle + DAgger) / online env steps | time (demos and DAgger summed over "
            "shards, training, selection) | paper h |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    order = [*PAPER_DART, *(f for f in family_names() if f not in PAPER_DART)]
    rows += [family_row(f, train, oracle) for f in order]
    return "\n".join(rows)


FAILURE_MODES = ("instruction violated", "never near (stage 1)", "near, part not moved",
                 "part moved, unfinished")
#: progress below this never moved the part (faucet, laptop, ... reach ~1 on success)
MOVED_PROGRESS = 0.1


def failure_mode(episode: dict) -> str | None:
    """A failed episode's mode from its evaluation record (``run_episode``: ``max_stage``,
    the reward's stage 1 = the palm > 0.2 m from the part; ``max_progress``;
    ``ltl_violated``), None for a success or a record without those fields. Faucet
    succeeds without firm contact (stage 2), so the modes use progress, not stage 3."""
    if episode["success"] or "max_stage" not in episode:
        return None
    if episode["ltl_violated"]:
        return FAILURE_MODES[0]
    if int(episode["max_stage"]) <= 1:
        return FAILURE_MODES[1]
    return FAILURE_MODES[2 if float(episode["max_progress"]) < MOVED_PROGRESS else 3]


def run_evaluations(run: Path) -> list[tuple[str, str, Path]]:
    """Every ``evaluate.py`` record of a ``dart_bootstrap_<family>/`` folder as (label,
    kind, path): the run's BC alone (``eval_bc.json``; kind ``bc``) and final policy
    (``eval.json``; ``final``), then each ``VARIANT_DIRS`` folder's ``eval_<name>.json``
    (label ``<folder>/<name>``, kind the folder)."""
    out = [(label, kind, run / name) for name, label, kind in
           (("eval_bc.json", "BC alone", "bc"), ("eval.json", "final", "final"))
           if (run / name).exists()]
    for sub in VARIANT_DIRS:
        out += [(f"{sub}/{ev.stem.removeprefix('eval_')}", sub, ev)
                for ev in sorted((run / sub).glob("eval_*.json"))]
    return out


def failure_table(train: Path) -> str:
    """Failed episodes per mode, per family, policy (BC alone, final, the variant folders'
    BCs) and split, of every committed evaluation whose records carry the stage fields."""
    rows = ["| family | policy | split | failed | " + " | ".join(FAILURE_MODES) + " |",
            "|---|---|---|---|" + "---|" * len(FAILURE_MODES)]
    for run in sorted(train.glob("dart_bootstrap_*")):
        for label, _, path in run_evaluations(run):
            for split, rec in json.loads(path.read_text())["splits"].items():
                episodes = rec.get("episodes", [])
                if not episodes or "max_stage" not in episodes[0]:
                    continue
                modes = [failure_mode(e) for e in episodes]
                counts = [modes.count(m) for m in FAILURE_MODES]
                rows.append(f"| {run.name.removeprefix('dart_bootstrap_')} | {label} | {split} "
                            f"| {sum(counts)}/{len(modes)} | "
                            + " | ".join(map(str, counts)) + " |")
    return "\n".join(rows)


def paired_table(train: Path) -> str:
    """BC alone against the final policy on the episodes both evaluations ran (the same
    instance and seed; BC alone may have run fewer per instance), per family and split:
    successes (with the two-sided Fisher exact p of the 2×2 table of successes and
    failures), episodes whose highest progress passed the task's success threshold
    (``task_cls.success_progress``: e.g. the bail raised on Bucket, whose success also
    needs a lift) and the median highest progress."""
    from statistics import median

    from dart_drake.families import get_family

    rows = ["| family | split | shared episodes | successes final / BC alone | two-sided "
            "Fisher p of the successes | progress past the success threshold final / BC "
            "alone | median highest progress final / BC alone |",
            "|---|---|---|---|---|---|---|"]
    for run in sorted(train.glob("dart_bootstrap_*")):
        if not ((run / "eval.json").exists() and (run / "eval_bc.json").exists()):
            continue
        family = run.name.removeprefix("dart_bootstrap_")
        threshold = get_family(family).task_cls.success_progress
        final, bc = (json.loads((run / n).read_text())["splits"]
                     for n in ("eval.json", "eval_bc.json"))
        for split in SPLITS:
            pairs = pair_episodes(final, bc, split)
            if not pairs or "max_progress" not in pairs[0][0]:
                continue
            sides = [[e[i] for e in pairs] for i in (0, 1)]   # final, BC alone
            won = [sum(bool(e["success"]) for e in side) for side in sides]
            past = " / ".join(str(sum(float(e["max_progress"]) > threshold for e in s))
                              for s in sides)
            med = " / ".join(f"{median(float(e['max_progress']) for e in s):.3f}"
                             for s in sides)
            rows.append(f"| {family} | {split} | {len(pairs)} | {won[0]} / {won[1]} | "
                        f"{fisher_p((won[0], won[1]), len(pairs)):.2f} | {past} | {med} |")
    return "\n".join(rows)


def _in_loop(record: dict) -> str:
    m = record["metrics"]
    return " / ".join(f"{m[f'eval/bc_{s}_success_rate']:.3f}"
                      if f"eval/bc_{s}_success_rate" in m else "—" for s in SPLITS)


def _validation(selection: Path, name: str) -> str:
    """``name``'s validation successes in a ``select_policy.py`` record, marked when it was
    chosen among several; else in ``val_<name>.json`` beside it (an ``evaluate.py``
    record on validation seeds, as the ensembles have); "—" without either."""
    val = selection.parent / f"val_{name}.json"
    if not selection.exists() and val.exists():
        eps = json.loads(val.read_text())["splits"]["seen"]["episodes"]
        return f"{sum(bool(e['success']) for e in eps)}/{len(eps)}"
    if not selection.exists():
        return "—"
    sel = json.loads(selection.read_text())
    c = sel["candidates"].get(name)
    if c is None:
        return "—"
    chosen = sel["selected"] == name and len(sel["candidates"]) > 1  # not a choice of one
    return f"{c['successes']}/{c['episodes']}" + (" (chosen)" if chosen else "")


def variants_table(train: Path) -> str:
    """BC alone trained otherwise than in the run (``VARIANT_DIRS``:
    ``scripts/dagger_chain.sh`` writes ``dagger_chain/`` and, with
    ``configs/dart_bootstrap_feedback/``, ``feedback_chain/``; ``scripts/bc_variants.sh``
    ``bc_variants/``; ``no_time/`` is BC with t/H zeroed; ``mpo_part/`` BC with the
    part-frame planner, ``part_feature/`` with the part feature too, ``part_more/`` the
    same on 20 more oracle demos per instance, ``part_more2/``, ``part_more3/`` and
    ``part_more4/`` on 40, 60 and 80 more; ``part_more_long/`` and ``part_more4_long/``
    train ``part_more/``'s and ``part_more4/``'s data with twice the BC updates,
    ``*_long2/`` with four times, ``*_long_seed1/`` (``*_long_seed2/``) with twice and
    training seed 1 (2);
    ``ensemble/`` the mean action of several of those BCs; ``bootstrap_runs.SETTING_SERIES``
    one other setting each):
    for each BC there (its record ``<name>_bootstrap.json`` and, if it was evaluated,
    ``eval_<name>.json``; in a folder without ``selection.json`` also each
    ``val_<name>.json``, a candidate validated only), the training data (episodes and
    transitions of the demos and DAgger rounds), the BC run's in-loop check (1 episode per
    instance), the evaluation, the same-seed successes against the run's own BC alone with
    their Fisher p, and whether it reaches the paper's DART, and the validation successes of
    the folder's ``selection.json`` (the same validation episodes as the run's own choice
    between BC alone and the final policy, whose BC alone's count is on the first row,
    unmarked).
    Each family's first row is the run's own BC alone (``bootstrap.json``, ``eval_bc.json``)."""
    rows = ["| family | BC alone | demo episodes (transitions) | in-loop check seen / "
            "unseen | evaluation seen / unseen | same seeds as the run's BC alone: "
            "successes (two-sided Fisher p) seen; unseen | ≥ paper DART | validation "
            "successes |", "|---|---|---|---|---|---|---|---|"]
    for run in sorted(train.glob("dart_bootstrap_*")):
        evals = []
        for sub in VARIANT_DIRS:
            names = {p.stem.removeprefix("eval_") for p in (run / sub).glob("eval_*.json")}
            names |= {p.name.removesuffix("_bootstrap.json")
                      for p in (run / sub).glob("*_bootstrap.json")}
            if not (run / sub / "selection.json").exists():  # validated, not evaluated
                names |= {p.stem.removeprefix("val_") for p in (run / sub).glob("val_*.json")}
            evals += [(f"`{sub}/{n}`", run / sub / f"eval_{n}.json",
                       run / sub / f"{n}_bootstrap.json") for n in sorted(names)]
        if not evals:
            continue
        family = run.name.removeprefix("dart_bootstrap_")
        paper = PAPER_DART.get(family)
        base = run / "eval_bc.json"
        base_splits = json.loads(base.read_text())["splits"] if base.exists() else None
        own = _validation(run / "selection.json", "bc_policy").removesuffix(" (chosen)")
        rows_in = [("the run's", base, run / "bootstrap.json", own)]
        rows_in += [(label, ev, rec, _validation(ev.parent / "selection.json",
                                                 rec.name.removesuffix("_bootstrap.json")))
                    for label, ev, rec in evals]
        for label, ev, rec_path, val in rows_in:
            rec = json.loads(rec_path.read_text()) if rec_path.exists() else None
            data = (f"{rec['metrics']['bootstrap/demo_episodes']:.0f} "
                    f"({rec['metrics']['bootstrap/demo_transitions']:.0f})" if rec else "—")
            rates = _rates(ev)
            same = "—"
            if base_splits is not None and ev != base and ev.exists():
                splits = json.loads(ev.read_text())["splits"]
                cells = []
                for split in SPLITS:
                    r = paired_split(splits, base_splits, split)
                    cells.append(f"{r.wins_a}/{r.episodes} vs {r.wins_b}/{r.episodes} "
                                 f"({r.fisher_p:.2f})" if r else "—")
                same = "; ".join(cells)
            rows.append(f"| {family} | {label} | {data} | {_in_loop(rec) if rec else '—'} | "
                        f"{_cell(rates)} | {same} | {_beats(rates, paper)} | {val} |")
    return "\n".join(rows)


REPLAY_COLUMNS = ("got_near", "touched_the_part", "moved_the_part", "left_after_getting_near")


def replay_table(train: Path) -> str:
    """The failure replays of each run folder (``replays/filmstrip.json``, written by
    ``scripts/filmstrip.py``): per family, the policy replayed, how many failed episodes
    were replayed and the counts of scripts/filmstrip.py's ``tally`` — the palm came
    within the reward's stage distance of the handle point, a functional contact,
    progress past 0.05, and the palm ended farther than that distance again after
    getting within it — and how many replays differed from the evaluation's record;
    with two or more families, a row of their sums."""
    rows = ["| family | policy replayed | failed episodes replayed | got near the handle | "
            "touched the part | moved it (progress > 0.05) | went away again | replays "
            "that differ from the evaluation |", "|---|---|---|---|---|---|---|---|"]
    total = dict.fromkeys(("failed", *REPLAY_COLUMNS, "mismatched", "episodes"), 0)
    for run in sorted(train.glob("dart_bootstrap_*")):
        path = run / "replays" / "filmstrip.json"
        if not path.exists():
            continue
        summary = json.loads(path.read_text())
        counts = {**summary["failed_episodes"], "episodes": len(summary["episodes"]),
                  "mismatched": sum(bool(e["replay_mismatch"]) for e in summary["episodes"])}
        for k in total:
            total[k] += counts[k]
        policy = Path(summary["checkpoint"]).name
        rows.append(_replay_row(run.name.removeprefix("dart_bootstrap_"), f"`{policy}`",
                                counts))
    if len(rows) > 3:
        rows.append(_replay_row("**all**", "", total))
    return "\n".join(rows)


def _replay_row(family: str, policy: str, counts: dict) -> str:
    return (f"| {family} | {policy} | {counts['failed']} | "
            + " | ".join(str(counts[c]) for c in REPLAY_COLUMNS)
            + f" | {counts['mismatched']} of {counts['episodes']} |")
