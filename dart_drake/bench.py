"""Shared plumbing of the ``benchmarks/`` scripts: the machine description every
report carries, printing/writing the JSON report, a camera frame timer and a temporary
checkout of another commit's library (``reference_checkout``)."""

from __future__ import annotations

import contextlib
import json
import os
import platform
import shutil
import statistics
import subprocess
import tempfile
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if "model name" in line)
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def _version(package: str) -> str:
    try:
        return version(package)
    except PackageNotFoundError:
        return "not installed"


def machine_info() -> dict:
    """CPU model, cores, load, Python and drake versions, renderer threading."""
    return {"cpu": _cpu_model(), "cores": os.cpu_count(),
            "python": platform.python_version(), "drake": _version("drake"),
            "load_average_1min": round(os.getloadavg()[0], 2),
            "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS", "unset (station sets 0)"),
            "note": "shared machine: other processes' load changes the timings"}


def emit(report: dict, out: str | None, indent: int = 2) -> None:
    """Print the JSON report and, with ``out``, also write it there."""
    text = json.dumps(report, indent=indent)
    print(text)
    if out:
        with open(out, "w") as f:
            f.write(text + "\n")


def station_frame_ms(station, context, frames: int, warmup: int = 5) -> float:
    """Median ms of one depth + label frame of ``station``'s camera, ``context`` being the
    station diagram's root context. The plant positions move by 1e-6 per frame so that
    the images are recomputed, and are restored afterwards."""
    plant, sensor = station.plant, station.sensor
    plant_context = plant.GetMyMutableContextFromRoot(context)
    sensor_context = sensor.GetMyContextFromRoot(context)
    q0, samples = plant.GetPositions(plant_context).copy(), []
    for k in range(frames + warmup):
        plant.SetPositions(plant_context, q0 + 1e-6 * k)  # invalidates the cached images
        t = time.perf_counter()
        sensor.depth_image_32F_output_port().Eval(sensor_context)
        sensor.label_image_output_port().Eval(sensor_context)
        if k >= warmup:
            samples.append(time.perf_counter() - t)
    plant.SetPositions(plant_context, q0)
    return 1e3 * statistics.median(samples)


@contextlib.contextmanager
def reference_checkout(commit: str, repo: str | Path = "."):
    """Check ``commit`` out into a temporary ``git worktree`` and yield a folder to put on
    ``PYTHONPATH`` so that ``import dart_drake`` imports that commit's library.

    The repository maps ``models/`` and ``systems/`` into the package
    (``[tool.setuptools.package-dir]``), so the folder holds a ``dart_drake/`` of
    symlinks: every entry of the worktree's ``dart_drake/`` plus ``models`` and
    ``systems``. (``PYTHONPATH`` entries are searched before the editable install's
    finder, which setuptools appends to ``sys.meta_path``.) Both are removed on exit."""
    repo = Path(repo).resolve()
    tmp = Path(tempfile.mkdtemp(prefix="dart_drake_ref_"))
    tree, root = tmp / "tree", tmp / "path"
    subprocess.run(["git", "-C", str(repo), "worktree", "add", "--detach", "-q", str(tree),
                    commit], check=True)
    try:
        package = root / "dart_drake"
        package.mkdir(parents=True)
        for entry in (tree / "dart_drake").iterdir():
            (package / entry.name).symlink_to(entry)
        for name in ("models", "systems"):
            (package / name).symlink_to(tree / name)
        yield root
    finally:
        subprocess.run(["git", "-C", str(repo), "worktree", "remove", "--force", str(tree)],
                       check=False)
        shutil.rmtree(tmp, ignore_errors=True)
        subprocess.run(["git", "-C", str(repo), "worktree", "prune"], check=False)
