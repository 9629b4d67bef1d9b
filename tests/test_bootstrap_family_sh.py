"""scripts/bootstrap_family.sh wires the dart_bootstrap steps together (demos, DAgger
rounds, training, curve, evaluations). Each step's Python is tested on its own
(tests/rl/test_bootstrap_cli.py); here a stand-in interpreter records the commands the
script runs, so the wiring is checked without the minutes a real run takes."""

from pathlib import Path


def _run(stub_run, tmp_path: Path, env: dict) -> list[list[str]]:
    calls, _ = stub_run("bootstrap_family.sh", ["faucet", str(tmp_path / "run")], env,
                        str(tmp_path / "demos"))
    assert (tmp_path / "run" / "wall_time.txt").exists()
    return calls


def _script(call: list[str]) -> str:
    return Path(call[0]).name


def test_default_is_demos_train_plot(stub_run, tmp_path):
    calls = _run(stub_run, tmp_path, {})
    assert [_script(c) for c in calls] == ["collect_demos.py", "train.py", "plot_training.py"]
    assert "--dagger" not in calls[1] and "--steps" not in calls[1]
    assert "--policy" not in calls[0]


def test_dagger_rounds_chain_bc_policies_and_feed_training(stub_run, tmp_path):
    calls = _run(stub_run, tmp_path, {"DAGGER": "2", "DAGGER_EPISODES": "7", "DAGGER_SHARE": "0.2",
                            "STEPS": "1234", "EVAL": "1"})
    names = [_script(c) for c in calls]
    assert names == ["collect_demos.py", "train.py", "collect_demos.py", "train.py",
                     "collect_demos.py", "train.py", "plot_training.py", "select_policy.py",
                     "evaluate.py", "evaluate.py"]
    run, demos = str(tmp_path / "run"), str(tmp_path / "demos")
    bc0, round1, bc1, round2, final = calls[1:6]
    # round 1: BC alone on the oracle demos only, then that policy drives
    assert bc0[bc0.index("--out") + 1] == f"{run}/dagger_bc0" and "--dagger" not in bc0
    assert bc0[bc0.index("--steps") + 1] == "0"
    assert round1[round1.index("--policy") + 1] == f"{run}/dagger_bc0/checkpoints/bc_policy.pt"
    assert round1[round1.index("--out") + 1] == f"{demos}_dagger1"
    assert round1[round1.index("--episodes-per-instance") + 1] == "7"
    assert round1[round1.index("--oracle-share") + 1] == "0.2"
    # round 2: BC alone on the demos and round 1, seeds disjoint from round 1's
    assert bc1[bc1.index("--dagger") + 1:bc1.index("--dagger") + 2] == [f"{demos}_dagger1"]
    assert round2[round2.index("--seed") + 1] != round1[round1.index("--seed") + 1]
    assert round2[round2.index("--policy") + 1] == f"{run}/dagger_bc1/checkpoints/bc_policy.pt"
    # training: every round, the step override, into OUT
    i = final.index("--dagger")
    assert final[i + 1:i + 3] == [f"{demos}_dagger1", f"{demos}_dagger2"]
    assert final[final.index("--steps") + 1] == "1234"
    assert final[final.index("--out") + 1] == run
    select = calls[-3]
    assert select[select.index("--run") + 1] == run
    ckpts = [c[c.index("--checkpoint") + 1] for c in calls[-2:]]
    assert ckpts == [f"{run}/checkpoints/last.pt", f"{run}/checkpoints/bc_policy.pt"]


def test_existing_evaluations_are_kept(stub_run, tmp_path):
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "eval_bc.json").write_text("{}")
    (tmp_path / "run" / "selection.json").write_text("{}")
    calls = _run(stub_run, tmp_path, {"EVAL": "1"})
    assert "select_policy.py" not in [_script(c) for c in calls]
    evals = [c[c.index("--checkpoint") + 1] for c in calls if _script(c) == "evaluate.py"]
    assert evals == [f"{tmp_path}/run/checkpoints/last.pt"]
