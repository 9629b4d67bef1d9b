"""scripts/bc_variants.sh trains BC alone on the oracle's demos only (as collected, and
with more per instance), chooses among them and given policies on validation seeds, then
evaluates them. A stand-in interpreter records the commands the script runs (as in
test_dagger_chain_sh.py), so the wiring is checked without the minutes a real run takes."""

from pathlib import Path


def _run(stub_run, tmp_path: Path, env: dict,
         expect_rc: int = 0) -> tuple[list[list[str]], str]:
    return stub_run("bc_variants.sh", ["faucet", str(tmp_path / "variants")], env,
                    f"{tmp_path / 'demos'} 20", expect_rc)


def _arg(call: list[str], flag: str) -> str:
    return call[call.index(flag) + 1]


def test_two_variants_a_choice_with_the_given_policy_then_evaluations(stub_run, tmp_path):
    given = tmp_path / "run_bc.pt"
    given.write_text("")
    calls, _ = _run(stub_run, tmp_path, {"COMPARE": f"bc1={given}"})
    assert [Path(c[0]).name for c in calls] == [
        "collect_demos.py", "collect_demos.py", "train.py", "train.py", "select_policy.py",
        "evaluate.py", "evaluate.py"]
    out = tmp_path / "variants"
    demos, extra, bc_demos, bc_more, select, ev1, ev2 = calls
    assert _arg(demos, "--seed") == "0" and _arg(demos, "--out") == str(tmp_path / "demos")
    # the extra demos continue the config's seeds (0..19) and are oracle demos, no policy
    assert _arg(extra, "--seed") == "20" and "--policy" not in extra
    assert _arg(extra, "--out") == f"{out}/demos_extra"
    assert _arg(bc_demos, "--steps") == "0" and "--dagger" not in bc_demos
    assert bc_more[bc_more.index("--dagger") + 1:] == [f"{out}/demos_extra"]
    i = select.index("--candidates")
    assert select[i + 1:i + 4] == ["bc1", "bc_demos", "bc_more"]
    assert (out / "checkpoints" / "bc1.pt").exists()
    assert [_arg(e, "--checkpoint") for e in (ev1, ev2)] == [
        f"{out}/checkpoints/bc_demos.pt", f"{out}/checkpoints/bc_more.pt"]
    assert _arg(ev1, "--episodes-per-instance") == "20" and _arg(ev1, "--split") == "both"


def test_no_extra_no_evaluation_and_kept_outputs(stub_run, tmp_path):
    calls, _ = _run(stub_run, tmp_path, {"EXTRA": "0", "EVAL_EPISODES": "0"})
    # one variant and nothing to compare it with: no choice
    assert [Path(c[0]).name for c in calls] == ["collect_demos.py", "train.py"]
    (tmp_path / "calls.jsonl").unlink()
    calls, _ = _run(stub_run, tmp_path, {"EXTRA": "0"})   # the BC exists: only the evaluation
    assert [Path(c[0]).name for c in calls] == ["collect_demos.py", "evaluate.py"]


def test_bad_inputs_name_the_bad_value(stub_run, tmp_path):
    _, err = _run(stub_run, tmp_path, {"COMPARE": f"bc1={tmp_path}/missing.pt"}, expect_rc=2)
    assert "missing.pt" in err
    _, err = _run(stub_run, tmp_path, {"COMPARE": "no_equals_sign"}, expect_rc=2)
    assert "no_equals_sign" in err
    _, err = _run(stub_run, tmp_path, {"EXTRA": "-1"}, expect_rc=2)
    assert "EXTRA" in err and "-1" in err
