"""scripts/train.py on SIGTERM: stops, writes the checkpoint atomically, exits 0."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).resolve().parents[2]
CONFIG = """
env: {family: laptop, horizon: 6}
dart: {action_steps: 2, hidden: 64, layers: 2}
env_steps: 1000000
workers: 1
warmup_steps: 8
batch_size: 8
buffer_capacity: 1000
eval_every: 0
checkpoint_every: 1000000
log_every: 4
"""


@pytest.mark.parametrize("group", [False, True], ids=["main-process", "process-group"])
def test_sigterm_checkpoints_and_exits_cleanly(tmp_path, group):
    """``group``: the signal goes to the whole process group, workers included, as
    ``timeout -s TERM`` and a shell's Ctrl-C send it."""
    (tmp_path / "c.yaml").write_text(CONFIG)
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, str(ROOT / "scripts" / "train.py"), "--config",
                             str(tmp_path / "c.yaml"), "--out", str(out), "--no-progress"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=ROOT, start_new_session=group)
    try:
        deadline = time.time() + 300
        while time.time() < deadline:  # wait until updates have been logged
            csv = out / "metrics.csv"
            if csv.exists() and "train/critic_loss" in csv.read_text():
                break
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.5)
        if group:
            os.killpg(proc.pid, signal.SIGTERM)
        else:
            proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    summary = json.loads(stdout[stdout.index("{"):])
    assert summary["stopped_by_signal"] == signal.SIGTERM
    ckpt = torch.load(out / "checkpoints" / "last.pt", weights_only=False)
    assert ckpt["env_steps"] == summary["env_steps"] > 8
    assert not (out / "checkpoints" / "last.pt.tmp").exists()
