"""Shared test helpers. ``stub_run`` runs one of the shell pipelines in scripts/ with a
stand-in Python interpreter that records the commands it is given, so a script's wiring
is checked without the minutes each real step takes."""

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
STUB = """#!{exe}
import json, os, sys
args = sys.argv[1:]
if args[0] == "-c":            # the scripts read their config with `python -c`
    print({answer!r})
    sys.exit(0)
with open({log!r}, "a") as f:
    f.write(json.dumps(args) + "\\n")
for flag in ("--out", "--run"):
    if flag in args:
        os.makedirs(args[args.index(flag) + 1], exist_ok=True)
if "--out" in args and args[0].endswith("train.py"):
    ckpt = os.path.join(args[args.index("--out") + 1], "checkpoints")
    os.makedirs(ckpt, exist_ok=True)
    open(os.path.join(ckpt, "bc_policy.pt"), "w").close()
"""


@pytest.fixture
def stub_run(tmp_path):
    """``stub_run(script, args, env, answer, expect_rc=0) -> (calls, stderr)``: runs
    ``scripts/<script>`` with ``args`` under the stand-in interpreter (``answer``: what
    its ``-c`` prints), checks the exit code, and returns each recorded command's argv."""
    log = tmp_path / "calls.jsonl"

    def run(script: str, args: list[str], env: dict, answer: str,
            expect_rc: int = 0) -> tuple[list[list[str]], str]:
        stub = tmp_path / "python"
        stub.write_text(STUB.format(exe=sys.executable, answer=answer, log=str(log)))
        stub.chmod(stub.stat().st_mode | stat.S_IEXEC)
        res = subprocess.run(["bash", str(ROOT / "scripts" / script), *args],
                             capture_output=True, text=True, timeout=120,
                             env={**os.environ, "PYTHON": str(stub), **env})
        assert res.returncode == expect_rc, res.stderr
        calls = [json.loads(x) for x in log.read_text().splitlines()] if log.exists() else []
        return calls, res.stderr

    return run
