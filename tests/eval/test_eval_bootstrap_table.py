"""dart_drake/eval/bootstrap_table.py and scripts/bootstrap_table.py: results/bootstrap.md's
per-family table is computed from the committed run folders, so its numbers are the
files' numbers."""

import json
import subprocess
import sys
from pathlib import Path

from dart_drake.eval.bootstrap_table import (
    failure_table,
    family_row,
    paired_table,
    render_table,
    replay_table,
    variants_table,
)

ROOT = Path(__file__).resolve().parents[2]
ORACLE = {"faucet": {"seen": {"success_rate": 1.0}, "unseen": {"success_rate": 0.95}}}


def _eval(path: Path, seen: list[float], unseen: list[float], eps: int = 20) -> None:
    splits = {s: {"success_rate": sum(r) / len(r),
                  "per_instance": {f"faucet/{s}/{i:03d}": v for i, v in enumerate(r)}}
              for s, r in (("seen", seen), ("unseen", unseen))}
    path.write_text(json.dumps({"episodes_per_instance": eps, "splits": splits}))


def _run(train: Path) -> Path:
    run = train / "dart_bootstrap_faucet"
    run.mkdir(parents=True)
    _eval(run / "eval.json", [1.0, 0.9], [0.5, 0.6])       # 38/40, 22/40
    _eval(run / "eval_bc.json", [0.5, 0.5], [0.25, 0.25])  # 20/40, 10/40
    manifest = {"successful_episodes": 220}
    (run / "bootstrap.json").write_text(json.dumps(
        {"demo_manifest": manifest, "metrics": {"bootstrap/wall_with_eval_s": 500.0}}))
    (run / "metrics.csv").write_text("env_steps,wall_s,name,value\n0,500,a,1\n"
                                     "20010,400,b,2\n19000,380,c,3\n")
    (run / "demos_manifest.json").write_text(json.dumps({"collect_wall_s": 300.0}))
    (run / "dagger1_manifest.json").write_text(json.dumps({"collect_wall_s": 120.0,
                                                           "episodes": 55}))
    metrics = {"metrics": {"bootstrap/wall_with_eval_s": 480.0}}
    (run / "dagger_bc0_bootstrap.json").write_text(json.dumps(metrics))
    return run


def test_row_reads_the_run_folder(tmp_path):
    _run(tmp_path)
    row = family_row("faucet", tmp_path, ORACLE)
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells == ["faucet", "0.836 / 0.587", "1.000 / 0.950",
                     "0.500 (20/40) / 0.250 (10/40)", "0.950 (38/40) / 0.550 (22/40)",
                     "yes / no", "—", "—", "220 + 55 / 20010", "30 min", "15.432"]


def test_selection_names_the_choice_and_compares_its_evaluation(tmp_path):
    run = _run(tmp_path)
    cands = {"bc_policy": {"successes": 25, "episodes": 33},
             "last": {"successes": 9, "episodes": 33}}
    (run / "selection.json").write_text(json.dumps({"selected": "bc_policy",
                                                    "wall_s": 120.0, "candidates": cands}))
    cells = [c.strip() for c in family_row("faucet", tmp_path, ORACLE).strip("|").split("|")]
    assert cells[6:8] == ["BC alone (25/33 vs 9/33)", "no / no"]  # BC's 0.500 / 0.250
    assert cells[9] == "32 min"  # + the selection's 2 min


def test_families_without_a_run_show_dashes(tmp_path):
    row = family_row("toilet", tmp_path, {})
    assert row.count("—") == 8 and "0.944 / 0.626" in row and "11.883" in row
    assert "not in the paper" in family_row("bucket", tmp_path, {})


def test_table_has_every_family_once(tmp_path):
    _run(tmp_path)
    oracle = tmp_path / "oracle.json"
    oracle.write_text(json.dumps({"summary": ORACLE}))
    lines = render_table(tmp_path, oracle).splitlines()
    fams = [ln.split("|")[1].strip() for ln in lines[2:]]
    assert fams[:6] == ["toilet", "faucet", "laptop", "trashcan", "dispenser", "box"]
    assert len(fams) == len(set(fams)) and {"bucket", "drawer"} <= set(fams)


def test_script_smoke_and_bad_path():
    script = ROOT / "scripts" / "bootstrap_table.py"
    res = subprocess.run([sys.executable, str(script), "--test"], capture_output=True,
                         text=True, timeout=300, cwd=ROOT)
    assert res.returncode == 0 and "test ok" in res.stdout, res.stderr
    res = subprocess.run([sys.executable, str(script), "--train", "/no/such/dir"],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert res.returncode == 2 and "/no/such/dir" in res.stderr


def test_failure_table_counts_modes(tmp_path):
    run = _run(tmp_path)
    eps = [{"success": True, "max_stage": 2, "max_progress": 1.0, "ltl_violated": False},
           {"success": False, "max_stage": 1, "max_progress": 0.0, "ltl_violated": False},
           {"success": False, "max_stage": 2, "max_progress": 0.05, "ltl_violated": False},
           {"success": False, "max_stage": 3, "max_progress": 0.4, "ltl_violated": False},
           {"success": False, "max_stage": 2, "max_progress": 0.7, "ltl_violated": False},
           {"success": False, "max_stage": 2, "max_progress": 0.9, "ltl_violated": True}]
    data = json.loads((run / "eval.json").read_text())
    data["splits"]["seen"]["episodes"] = eps
    data["splits"]["unseen"]["episodes"] = [{"success": False}]   # an old record: skipped
    (run / "eval.json").write_text(json.dumps(data))
    lines = failure_table(tmp_path).splitlines()
    assert lines[2:] == ["| faucet | final | seen | 5/6 | 1 | 1 | 1 | 2 |"]
    # a variant folder's BC gets its own rows, after the run's policies
    (run / "part_more").mkdir()
    data["splits"]["seen"]["episodes"] = eps[:3]
    (run / "part_more" / "eval_bc_policy.json").write_text(json.dumps(data))
    (run / "not_a_variant").mkdir()
    (run / "not_a_variant" / "eval_x.json").write_text(json.dumps(data))
    lines = failure_table(tmp_path).splitlines()
    assert lines[2:] == ["| faucet | final | seen | 5/6 | 1 | 1 | 1 | 2 |",
                         "| faucet | part_more/bc_policy | seen | 2/3 | 0 | 1 | 1 | 0 |"]


def test_paired_table_compares_only_the_shared_episodes(tmp_path):
    run = _run(tmp_path)

    def ep(seed, success, progress):
        return {"instance": "faucet/seen/000", "seed": seed, "success": success,
                "max_stage": 2, "max_progress": progress, "ltl_violated": False}

    for name, eps in (("eval.json", [ep(0, True, 1.0), ep(1, False, 0.2), ep(2, True, 1.0)]),
                      ("eval_bc.json", [ep(0, False, 0.99), ep(1, False, 0.1)])):
        data = json.loads((run / name).read_text())
        data["splits"]["seen"]["episodes"] = eps
        (run / name).write_text(json.dumps(data))
    # seed 2 is the final policy's alone; faucet's success threshold is 0.95 (base task)
    lines = paired_table(tmp_path).splitlines()
    assert lines[2:] == ["| faucet | seen | 2 | 1 / 0 | 1.00 | 1 / 1 | 0.600 / 0.545 |"]


def test_replay_table_reads_the_filmstrip_summaries(tmp_path):
    run = tmp_path / "dart_bootstrap_faucet"
    (run / "replays").mkdir(parents=True)
    (run / "replays" / "filmstrip.json").write_text(json.dumps({
        "checkpoint": "results/train/dart_bootstrap_faucet/policy.pt",
        "failed_episodes": {"failed": 4, "got_near": 3, "touched_the_part": 2,
                            "moved_the_part": 1, "left_after_getting_near": 2},
        "episodes": [{"replay_mismatch": {}}] * 4 + [{"replay_mismatch": {"steps": [9, 8]}}]}))
    (tmp_path / "dart_bootstrap_box").mkdir()  # no replays: no row
    lines = replay_table(tmp_path).splitlines()
    assert len(lines) == 3
    assert lines[2] == "| faucet | `policy.pt` | 4 | 3 | 2 | 1 | 2 | 1 of 5 |"
    (tmp_path / "dart_bootstrap_box" / "replays").mkdir()
    (tmp_path / "dart_bootstrap_box" / "replays" / "filmstrip.json").write_text(json.dumps({
        "checkpoint": "bc_policy.pt", "episodes": [{"replay_mismatch": {}}] * 2,
        "failed_episodes": {"failed": 2, "got_near": 1, "touched_the_part": 0,
                            "moved_the_part": 0, "left_after_getting_near": 1}}))
    lines = replay_table(tmp_path).splitlines()  # two families: a row of their sums
    assert lines[2:] == ["| box | `bc_policy.pt` | 2 | 1 | 0 | 0 | 1 | 0 of 2 |",
                         "| faucet | `policy.pt` | 4 | 3 | 2 | 1 | 2 | 1 of 5 |",
                         "| **all** |  | 6 | 4 | 2 | 1 | 3 | 1 of 7 |"]



def test_variants_table_compares_each_variant_with_the_runs_bc(tmp_path):
    run = _run(tmp_path)
    (tmp_path / "dart_bootstrap_box").mkdir()  # no variants: no row
    chain = run / "bc_variants"
    chain.mkdir()
    _eval(chain / "eval_bc_more.json", [0.9, 0.8], [0.75, 0.5])    # 34/40, 25/40
    (chain / "bc_more_bootstrap.json").write_text(json.dumps({"metrics": {
        "bootstrap/demo_episodes": 440.0, "bootstrap/demo_transitions": 35000.0,
        "eval/bc_seen_success_rate": 10 / 11, "eval/bc_unseen_success_rate": 5 / 7}}))
    _eval(chain / "eval_bc_demos.json", [0.1, 0.1], [0.0, 0.0])     # no record beside it
    (chain / "bc_x_bootstrap.json").write_text((chain / "bc_more_bootstrap.json").read_text())
    cands = {"bc_demos": {"successes": 20, "episodes": 33},
             "bc_more": {"successes": 30, "episodes": 33}}
    (chain / "selection.json").write_text(json.dumps({"selected": "bc_more",
                                                      "candidates": cands}))
    for d in ("bootstrap/demo_episodes", "bootstrap/demo_transitions"):
        rec = json.loads((run / "bootstrap.json").read_text())
        rec["metrics"][d] = 275.0
        (run / "bootstrap.json").write_text(json.dumps(rec))

    def ep(seed, success):
        return {"instance": "faucet/seen/000", "seed": seed, "success": success}

    for path, seen in ((chain / "eval_bc_more.json", [True, True, False]),
                       (run / "eval_bc.json", [False, True])):
        data = json.loads(path.read_text())
        data["splits"]["seen"]["episodes"] = [ep(k, w) for k, w in enumerate(seen)]
        path.write_text(json.dumps(data))
    lines = variants_table(tmp_path).splitlines()
    rows = [[c.strip() for c in ln.strip("|").split("|")] for ln in lines[2:]]
    assert [r[:2] for r in rows] == [["faucet", "the run's"], ["faucet", "`bc_variants/bc_demos`"],
                                     ["faucet", "`bc_variants/bc_more`"],
                                     ["faucet", "`bc_variants/bc_x`"]]
    assert rows[3][2:] == ["440 (35000)", "0.909 / 0.714", "—", "—", "—", "—"]  # not evaluated
    assert rows[0][2:] == ["275 (275)", "— / —", "0.500 (20/40) / 0.250 (10/40)", "—",
                           "no / no", "—"]
    assert rows[1][2:4] == ["—", "—"] and rows[1][6:] == ["no / no", "20/33"]
    assert rows[2][2:] == ["440 (35000)", "0.909 / 0.714", "0.850 (34/40) / 0.625 (25/40)",
                           "2/2 vs 1/2 (1.00); —", "yes / yes", "30/33 (chosen)"]


def _run_with_demo_counts(tmp_path):
    """``_run`` with the demo counts the variants table reads in its record."""
    run = _run(tmp_path)
    rec = json.loads((run / "bootstrap.json").read_text())
    rec["metrics"].update({"bootstrap/demo_episodes": 275.0,
                           "bootstrap/demo_transitions": 9000.0})
    (run / "bootstrap.json").write_text(json.dumps(rec))
    return run


def _val(path, successes: list[bool]) -> None:
    """An evaluate.py record on validation seeds with these episode outcomes."""
    _eval(path, [1.0], [0.0])
    val = json.loads(path.read_text())
    val["splits"]["seen"]["episodes"] = [{"instance": "faucet/seen/000", "seed": k,
                                          "success": ok} for k, ok in enumerate(successes)]
    path.write_text(json.dumps(val))


def _variant_rows(tmp_path) -> list[list[str]]:
    return [[c.strip() for c in ln.strip("|").split("|")]
            for ln in variants_table(tmp_path).splitlines()[2:]]


def test_variants_table_reads_an_ensembles_validation_record(tmp_path):
    """An ensemble folder has no selection.json: its validation successes come from the
    val_<name>.json that evaluate.py wrote on validation seeds."""
    ens = _run_with_demo_counts(tmp_path) / "ensemble"
    ens.mkdir()
    _eval(ens / "eval_three.json", [0.9, 0.8], [0.75, 0.5])
    _val(ens / "val_three.json", [True, False, True])
    (row,) = [r for r in _variant_rows(tmp_path) if r[1] == "`ensemble/three`"]  # one row
    assert row[2] == "—" and row[4] == "0.850 (34/40) / 0.625 (25/40)" and row[7] == "2/3"


def test_variants_table_lists_a_candidate_that_was_only_validated(tmp_path):
    """A val_<name>.json without eval_<name>.json (a candidate that lost on validation)
    still gets its row: no evaluation, its validation successes."""
    sub = _run_with_demo_counts(tmp_path) / "part_more4_long_chunk8"
    sub.mkdir()
    _val(sub / "val_bc_policy_m8.json", [True, True, False, False, False, False])
    rows = _variant_rows(tmp_path)
    (row,) = [r for r in rows if r[1] == "`part_more4_long_chunk8/bc_policy_m8`"]
    assert row[4] == "—" and row[7] == "2/6"
