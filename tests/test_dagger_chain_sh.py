"""scripts/dagger_chain.sh chains DAgger rounds for BC alone (demos, then per round: the
latest BC drives, BC on the union), then evaluates the last BC. A stand-in interpreter
records the commands the script runs (tests/conftest.py's stub_run), so the wiring
is checked without the minutes a real round takes."""

from pathlib import Path


def _run(stub_run, tmp_path: Path, env: dict,
         expect_rc: int = 0) -> tuple[list[list[str]], str]:
    return stub_run("dagger_chain.sh", ["faucet", str(tmp_path / "chain")], env,
                    str(tmp_path / "demos"), expect_rc)


def _arg(call: list[str], flag: str) -> str:
    return call[call.index(flag) + 1]


def _dagger(call: list[str]) -> list[str]:
    return call[call.index("--dagger") + 1:] if "--dagger" in call else []


def test_default_trains_bc0_then_two_rounds_and_evaluates(stub_run, tmp_path):
    calls, _ = _run(stub_run, tmp_path, {})
    names = [Path(c[0]).name for c in calls]
    assert names == ["collect_demos.py", "train.py", "collect_demos.py", "train.py",
                     "collect_demos.py", "train.py", "evaluate.py"]
    out = str(tmp_path / "chain")
    _, bc0, r1, bc1, r2, bc2, ev = calls
    assert _arg(bc0, "--steps") == "0" and _dagger(bc0) == []
    assert _arg(r1, "--policy") == f"{out}/bc0/checkpoints/bc_policy.pt"
    assert (_arg(r1, "--seed"), _arg(r2, "--seed")) == ("100", "200")
    assert _arg(r1, "--oracle-share") == "0" and _arg(r1, "--episodes-per-instance") == "10"
    assert _dagger(bc1) == [f"{out}/dagger1"]
    assert _arg(r2, "--policy") == f"{out}/bc1/checkpoints/bc_policy.pt"
    assert _dagger(bc2) == [f"{out}/dagger1", f"{out}/dagger2"]
    assert _arg(ev, "--checkpoint") == f"{out}/bc2/checkpoints/bc_policy.pt"
    assert _arg(ev, "--episodes-per-instance") == "20" and _arg(ev, "--split") == "both"
    assert (tmp_path / "chain" / "final_bc.txt").read_text().strip() == \
        f"{out}/bc2/checkpoints/bc_policy.pt"


def test_start_first_keep_and_no_evaluation(stub_run, tmp_path):
    start = tmp_path / "start.pt"
    start.write_text("")
    keep = tmp_path / "old_round"
    keep.mkdir()
    (keep / "manifest.json").write_text("{}")
    calls, _ = _run(stub_run, tmp_path, {"START": str(start), "FIRST": "3", "ROUNDS": "1",
                               "EPISODES": "4", "SHARE": "0.2", "KEEP": str(keep),
                               "EVAL_EPISODES": "0"})
    assert [Path(c[0]).name for c in calls] == ["collect_demos.py", "collect_demos.py",
                                                "train.py"]
    out = str(tmp_path / "chain")
    _, r3, bc3 = calls
    assert _arg(r3, "--policy") == str(start) and _arg(r3, "--seed") == "300"
    assert _arg(r3, "--oracle-share") == "0.2" and _arg(r3, "--episodes-per-instance") == "4"
    assert _dagger(bc3) == [str(keep), f"{out}/dagger3"]
    assert _arg(bc3, "--out") == f"{out}/bc3"


def test_finished_rounds_and_evaluation_are_kept(stub_run, tmp_path):
    out = tmp_path / "chain"
    for r in ("bc0", "bc1"):
        (out / r / "checkpoints").mkdir(parents=True)
        (out / r / "checkpoints" / "bc_policy.pt").write_text("")
    (out / "eval_bc.json").write_text("{}")
    calls, _ = _run(stub_run, tmp_path, {"ROUNDS": "1"})
    assert [Path(c[0]).name for c in calls] == ["collect_demos.py", "collect_demos.py"]


def test_bad_inputs_name_the_bad_value(stub_run, tmp_path):
    _, err = _run(stub_run, tmp_path, {"START": str(tmp_path / "missing.pt")}, expect_rc=2)
    assert "missing.pt" in err
    _, err = _run(stub_run, tmp_path, {"KEEP": str(tmp_path / "nowhere")}, expect_rc=2)
    assert "nowhere" in err
    _, err = _run(stub_run, tmp_path, {"ROUNDS": "0"}, expect_rc=2)
    assert "ROUNDS" in err and "0" in err
