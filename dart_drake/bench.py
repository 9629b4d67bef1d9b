"""Shared plumbing of the ``benchmarks/`` scripts: the machine description every
report carries, printing/writing the JSON report, and a camera frame timer."""

from __future__ import annotations

import json
import os
import platform
import statistics
import time
from importlib.metadata import PackageNotFoundError, version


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
