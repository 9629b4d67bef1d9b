"""The exploration workload of ``benchmarks/env.py``: what RL training pays for.

Defined only through the public gym API (``DartEnv(family=..., instances=[...],
horizon=...)``, ``reset(seed=...)``, ``step(action)``), so that the very same file
measures another commit's library (``benchmarks/env.py --against COMMIT`` runs it in a
subprocess whose ``PYTHONPATH`` puts that commit's ``dart_drake`` first).

Per family (instance ``<family>/seen/000``, one env) and workload, ``--steps`` control
steps after a first (building) reset with seed 0; an episode that ends (horizon,
success, LTL done or a solver failure) is reset right away and the reset is timed too:

* ``uniform_0.3`` / ``uniform_1.0``: seeded uniform actions in [−a, a]^26;
* ``ou``: a seeded Ornstein–Uhlenbeck process per action entry,
  x ← (1 − θ) x + σ ε with θ = 0.15, σ = 0.2 (stationary std ≈ 0.38), clipped to [−1, 1];
* ``scripted`` (not an exploration workload): ``gallery.approach_action``.

  python benchmarks/env_workload.py --families laptop --steps 100 --json OUT
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

EXPLORATION = ("uniform_0.3", "uniform_1.0", "ou")
WORKLOAD_SEEDS = {"uniform_0.3": 1, "uniform_1.0": 2, "ou": 3, "scripted": 0}
OU_THETA, OU_SIGMA = 0.15, 0.2
ACTION_SIZE = 26


def workload_actions(workload: str, steps: int) -> np.ndarray | None:
    """(steps, 26) seeded actions of ``workload`` (None for ``scripted``)."""
    if workload == "scripted":
        return None
    rng = np.random.default_rng(WORKLOAD_SEEDS[workload])
    if workload.startswith("uniform_"):
        a = float(workload.split("_", 1)[1])
        return rng.uniform(-a, a, (steps, ACTION_SIZE))
    if workload == "ou":
        out, x = np.empty((steps, ACTION_SIZE)), np.zeros(ACTION_SIZE)
        for k in range(steps):
            x = (1.0 - OU_THETA) * x + OU_SIGMA * rng.standard_normal(ACTION_SIZE)
            out[k] = np.clip(x, -1.0, 1.0)
        return out
    raise ValueError(f"unknown workload {workload!r}; choose from "
                     f"{list(EXPLORATION) + ['scripted']}")


def make_env(family: str, horizon: int):
    from dart_drake.envs import DartEnv

    return DartEnv(family=family, instances=[f"{family}/seen/000"], horizon=horizon)


def run_workload(env, workload: str, steps: int, on_step=None) -> dict:
    """Step ``env`` through ``workload`` from ``reset(seed=0)``; per-step and per-reset
    wall times (s). ``on_step(env)`` is called after every step, untimed."""
    actions = workload_actions(workload, steps)
    if workload == "scripted":
        from dart_drake.envs.gallery import approach_action
    env.reset(seed=0)
    step_s, reset_s, episodes, failures = [], [], 1, 0
    for k in range(steps):
        a = approach_action(env) if actions is None else actions[k]
        t = time.perf_counter()
        _, _, terminated, truncated, info = env.step(a)
        step_s.append(time.perf_counter() - t)
        if on_step is not None:
            on_step(env)
        if terminated or truncated:
            failures += int("failure" in info)
            t = time.perf_counter()
            env.reset(seed=episodes)
            reset_s.append(time.perf_counter() - t)
            episodes += 1
    return {"step_s": step_s, "reset_s": reset_s, "episodes": episodes, "failures": failures}


def summary(run: dict) -> dict:
    steps, resets = run["step_s"], run["reset_s"]
    total = sum(steps) + sum(resets)
    return {"step_median_ms": round(1e3 * statistics.median(steps), 3),
            "step_mean_ms": round(1e3 * statistics.fmean(steps), 3),
            "reset_median_ms": round(1e3 * statistics.median(resets), 3) if resets else None,
            "steps_per_s_incl_resets": round(len(steps) / total, 2),
            "episodes": run["episodes"], "failures": run["failures"]}


def measure(families: list[str], workloads: list[str], steps: int, horizon: int) -> dict:
    """Per family: each workload's summary and the pooled exploration step median."""
    import dart_drake

    out = {"dart_drake_file": dart_drake.__file__, "families": {}, "unknown_families": []}
    for family in families:
        try:
            env = make_env(family, horizon)
        except ValueError as e:  # a family this library (e.g. an older commit) lacks
            if repr(family) not in str(e):
                raise
            out["unknown_families"].append(family)
            continue
        t = time.perf_counter()
        env.reset(seed=0)
        build_s = time.perf_counter() - t
        runs = {w: run_workload(env, w, steps) for w in workloads}
        pooled = [s for w in workloads if w in EXPLORATION for s in runs[w]["step_s"]]
        out["families"][family] = {
            "build_s": round(build_s, 3),
            "exploration_step_median_ms": (round(1e3 * statistics.median(pooled), 3)
                                           if pooled else None),
            "workloads": {w: summary(r) for w, r in runs.items()}}
        env.close()
    return out


def main() -> None:
    try:  # the family registry (after 6bbb7b6) or the old table (a reference checkout)
        from dart_drake.families import family_names
        CATEGORIES = family_names()
    except ImportError:
        from dart_drake.models.objects.registry import CATEGORIES

    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--families", nargs="+", default=list(CATEGORIES))
    p.add_argument("--workloads", nargs="+", default=list(EXPLORATION))
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--horizon", type=int, default=50)
    p.add_argument("--json", required=True, help="write the result here")
    args = p.parse_args()
    result = measure(args.families, args.workloads, args.steps, args.horizon)
    with open(args.json, "w") as f:
        json.dump(result, f)


if __name__ == "__main__":
    main()
