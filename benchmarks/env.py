"""Environment throughput under exploration: control steps/s, physics alone, their
ratio, where the time goes, a same-run comparison against another commit, and 1- vs
2-worker throughput (local and Ray).

Workloads (``benchmarks/env_workload.py``): seeded uniform random actions of amplitude
0.3 and 1.0 and a seeded Ornstein–Uhlenbeck process (the exploration workloads, the
headline), and the scripted approach-and-close policy beside them; one env per family
on ``<family>/seen/000``, ``--horizon`` control steps per episode, resets included.

Per family:

* ``exploration``: every workload's step median, resets and steps/s including resets;
  ``full_step_median_ms`` pools the three exploration workloads.
* ``parts`` (uniform 0.3): ``env.step`` replicated with its parts timed: ``advance``
  (``Simulator.AdvanceTo``), ``render`` (depth + label images), ``observation`` (point
  cloud, imagined fingers, proprioception) and ``info`` (reward terms, success, LTL).
* ``advance_split``: the same steps' ``AdvanceTo`` under cProfile. Drake calls each
  Python system's callback (event handler, output or cache calc) from inside
  ``AdvanceTo``; a callback's cumulative time from that call site (its ``callers``
  entry in pstats) is that system's share, keyed ``file:function``. ``plant_ms`` is
  ``AdvanceTo`` minus them all (the plant, SceneGraph and the framework, C++).
  Profiler overhead inflates the Python shares somewhat; the split is for ranking.
* ``physics``: the bare station of the same instance and pose, fed the PD targets the
  command system produced during the first uniform-0.3 episode, one ``AdvanceTo`` per
  control step; ``overhead_ratio`` = full step median / physics step median.

``--against COMMIT`` checks COMMIT out into a temporary git worktree
(``dart_drake.bench.reference_checkout``) and runs ``env_workload.py`` (the exploration
workloads) once on this tree's library and once on COMMIT's, in subprocesses, for
``--rounds`` alternating rounds; per family ``speed_up`` = median over rounds of the
reference's pooled step median / the same of the current code, and
``speed_up_of_fastest_rounds`` the same with each side's fastest round (on a shared
machine other jobs' load only slows a round down).

  python benchmarks/env.py [--families laptop toilet] [--steps 100] [--against 6bbb7b6]
                           [--out FILE] [--quick]
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from dart_drake.bench import emit, machine_info, reference_checkout
from dart_drake.envs import env_id
from dart_drake.families import family_names
from dart_drake.systems.command import CONTROL_PERIOD
from dart_drake.systems.settable_pose import set_object_pose
from dart_drake.systems.station import build_station

sys.path.insert(0, str(Path(__file__).resolve().parent))
from env_workload import (  # noqa: E402  (the workload file beside this one)
    EXPLORATION,
    make_env,
    run_workload,
    summary,
    workload_actions,
)

WORKLOAD_SCRIPT = Path(__file__).resolve().parent / "env_workload.py"
REPO = Path(__file__).resolve().parents[1]


def _ms(samples: list[float]) -> dict:
    return {"median_ms": round(1e3 * statistics.median(samples), 3),
            "mean_ms": round(1e3 * statistics.fmean(samples), 3)}


def _advance(env) -> None:
    ed = env.current
    ed.simulator.AdvanceTo((ed.steps_done() + 1) * CONTROL_PERIOD)


def decomposed_run(env, actions: np.ndarray) -> tuple[dict, list, dict]:
    """``env.step`` replicated with its parts timed (same calls, same order), from
    ``reset(seed=0)``, resetting at the horizon. Returns the parts' samples, the PD
    targets of the first episode and the advance split (a second, profiled pass)."""
    parts = {k: [] for k in ("advance", "render", "observation", "info", "total")}
    targets = []
    for profiled in (False, True):
        env.reset(seed=0)
        prof, first_episode = cProfile.Profile(), True
        for a in actions:
            ed = env.current
            ctx = ed.simulator.get_mutable_context()
            ed.diagram.GetInputPort("actions").FixValue(ctx, np.clip(a, -1, 1))
            station = ed.diagram.GetSubsystemByName("station")
            st_ctx = station.GetMyContextFromRoot(ctx)
            t0 = time.perf_counter()
            if profiled:
                prof.runcall(_advance, env)
            else:
                _advance(env)
            t1 = time.perf_counter()
            station.GetOutputPort("camera.depth_image").Eval(st_ctx)
            station.GetOutputPort("camera.label_image").Eval(st_ctx)
            t2 = time.perf_counter()
            env._observation()
            t3 = time.perf_counter()
            info = env._step_info(ed.steps_done())
            t4 = time.perf_counter()
            if not profiled:
                for key, dt in (("advance", t1 - t0), ("render", t2 - t1),
                                ("observation", t3 - t2), ("info", t4 - t3),
                                ("total", t4 - t0)):
                    parts[key].append(dt)
                if first_episode:
                    cmd, cctx = ed.command, ed.sub_context(ed.command)
                    targets.append((cmd.GetOutputPort("arm.desired_state").Eval(cctx).copy(),
                                    cmd.GetOutputPort("hand.desired_state").Eval(cctx).copy()))
            if (ed.steps_done() >= env.config.horizon or info["is_success"]
                    or info["ltl_done"]):
                env.reset(seed=ed.steps_done())
                first_episode = False
    return parts, targets, advance_split(prof, len(actions))


def advance_split(prof: cProfile.Profile, steps: int) -> dict:
    stats = pstats.Stats(prof).stats
    adv = [k for k in stats if "AdvanceTo" in k[2]]
    if not adv:
        return {}
    total = sum(stats[k][3] for k in adv)
    systems: dict[str, float] = {}
    for key, (_, _, _, _, callers) in stats.items():
        for caller in adv:
            if caller in callers:
                name = f"{Path(key[0]).stem}:{key[2]}"
                systems[name] = systems.get(name, 0.0) + callers[caller][3]
    python = sum(systems.values())
    return {"advance_profiled_ms": round(1e3 * total / steps, 3),
            "plant_ms": round(1e3 * (total - python) / steps, 3),
            "python_systems_ms": {k: round(1e3 * v / steps, 3) for k, v in
                                  sorted(systems.items(), key=lambda kv: -kv[1])}}


def replay_physics(station, X_WO, targets: list, skip: int, render: bool = False
                   ) -> list[float]:
    """Seconds per ``AdvanceTo`` of the bare ``station`` fed ``targets`` (one control step
    each, the first ``skip`` unrecorded); ``render``: a depth + label frame after each
    step, outside the timed region."""
    sim = Simulator(station.diagram)
    ctx = sim.get_mutable_context()
    set_object_pose(station, station.plant.GetMyMutableContextFromRoot(ctx), X_WO)
    arm_in = station.diagram.GetInputPort("arm.desired_state")
    hand_in = station.diagram.GetInputPort("hand.desired_state")
    frames = [station.diagram.GetOutputPort(f"camera.{n}_image") for n in ("depth", "label")]
    arm_in.FixValue(ctx, targets[0][0])
    hand_in.FixValue(ctx, targets[0][1])
    sim.Initialize()
    out = []
    for k, (arm, hand) in enumerate(targets):
        arm_in.FixValue(ctx, arm)
        hand_in.FixValue(ctx, hand)
        t = time.perf_counter()
        sim.AdvanceTo((k + 1) * CONTROL_PERIOD)
        if k >= skip:
            out.append(time.perf_counter() - t)
        if render:
            for port in frames:
                port.Eval(ctx)
    return out


def bench_physics(env, X_WO, targets, warmup: int) -> list[float]:
    return replay_physics(build_station(env.privileged().scenario), X_WO, targets, warmup)


def profile_top(env, actions: np.ndarray, n: int = 12) -> list[dict]:
    env.reset(seed=0)
    pr = cProfile.Profile()
    for a in actions:
        pr.runcall(env.step, a)
        if env.current.steps_done() >= env.config.horizon:
            env.reset(seed=0)
    stats = pstats.Stats(pr).stats
    top = sorted(stats.items(), key=lambda kv: -kv[1][2])[:n]
    return [{"function": f"{Path(k[0]).name}:{k[1]}({k[2]})",
             "tottime_ms_per_step": round(1e3 * v[2] / len(actions), 3)} for k, v in top]


def bench_family(family: str, steps: int, horizon: int, warmup: int, profile: bool) -> dict:
    env = make_env(family, horizon)
    t0 = time.perf_counter()
    env.reset(seed=0)
    build = time.perf_counter() - t0
    X_WO = env.privileged().object_pose()
    runs = {w: run_workload(env, w, steps) for w in (*EXPLORATION, "scripted")}
    pooled = [s for w in EXPLORATION for s in runs[w]["step_s"]]
    parts, targets, split = decomposed_run(env, workload_actions("uniform_0.3", steps))
    physics = bench_physics(env, X_WO, targets, min(warmup, len(targets) // 2))
    full = statistics.median(pooled)
    phys = statistics.median(physics)
    env.reset(seed=0)
    return {"family": family, "instance": f"{family}/seen/000", "build_s": round(build, 3),
            "full_step_median_ms": round(1e3 * full, 3),
            "steps_per_s_per_core": round(1.0 / full, 1),
            "exploration": {w: summary(r) for w, r in runs.items()},
            "parts": {k: _ms(v) for k, v in parts.items()}, "advance_split": split,
            "physics_step": _ms(physics), "physics_steps_per_s": round(1.0 / phys, 1),
            "overhead_ratio": round(full / phys, 3),
            "profile_top_tottime": (profile_top(env, workload_actions("uniform_0.3", steps))
                                    if profile else None)}


def _rss_mb(pid: int) -> float | None:
    try:
        with open(f"/proc/{pid}/status") as f:
            kb = next(int(line.split()[1]) for line in f if line.startswith("VmRSS"))
        return round(kb / 1024, 1)
    except (OSError, StopIteration):
        return None


def _worker_rss(workers, backend: str) -> list:
    if backend == "local":
        return [_rss_mb(p.pid) for p in workers.processes]
    pids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as f:
                    if f.read().startswith(b"ray::_EnvWorker"):
                        pids.append(int(entry))
            except OSError:
                pass
    return [_rss_mb(p) for p in pids]


def bench_vector(backend: str, n: int, steps: int, warmup: int, family: str,
                 horizon: int) -> dict:
    from dart_drake.envs.rollout import make_rollout_workers

    kwargs = {"instances": [f"{family}/seen/000"], "horizon": horizon}
    workers = make_rollout_workers(n, backend, env_id(family), kwargs)
    try:
        workers.reset(seed=0)
        actions = workload_actions("uniform_0.3", warmup + steps).astype(np.float32)
        for i in range(warmup):
            workers.step(np.repeat(actions[i][None], n, 0))
        t = time.perf_counter()
        for i in range(warmup, warmup + steps):
            workers.step(np.repeat(actions[i][None], n, 0))
        dt = time.perf_counter() - t
        rss = _worker_rss(workers, backend)
    finally:
        workers.close()
    return {"backend": backend, "workers": n, "batched_steps": steps,
            "env_steps_per_s": round(n * steps / dt, 2), "worker_rss_mb": rss,
            "load_average_1min": round(os.getloadavg()[0], 2)}


def _workload_subprocess(pythonpath: str | None, args) -> dict:
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath + os.pathsep + env.get("PYTHONPATH", "")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "w.json"
        subprocess.run([sys.executable, str(WORKLOAD_SCRIPT), "--families", *args.families,
                        "--steps", str(args.steps), "--horizon", str(args.horizon),
                        "--json", str(out)], check=True, env=env, cwd=tmp, timeout=3600)
        return json.loads(out.read_text())


def against(commit: str, args) -> dict:
    """The interleaved same-run comparison (see the module docstring)."""
    rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", commit], capture_output=True,
                         text=True, check=True).stdout.strip()
    rounds: dict[str, list] = {"current": [], "reference": []}
    with reference_checkout(rev, REPO) as ref_path:
        for r in range(args.rounds):
            order = ("current", "reference") if r % 2 == 0 else ("reference", "current")
            for side in order:
                rounds[side].append(_workload_subprocess(
                    str(ref_path) if side == "reference" else None, args))
    per_family, speed_ups = {}, []
    # families both libraries have (a reference commit may predate a family)
    common = [f for f in args.families
              if all(f in run["families"] for side in rounds for run in rounds[side])]
    for family in common:
        ms = {side: [run["families"][family]["exploration_step_median_ms"]
                     for run in rounds[side]] for side in rounds}
        med = {side: statistics.median(ms[side]) for side in rounds}
        speed_ups.append(med["reference"] / med["current"])
        per_family[family] = {
            "current_step_median_ms": round(med["current"], 3),
            "reference_step_median_ms": round(med["reference"], 3),
            "speed_up": round(speed_ups[-1], 3),
            # the least disturbed round of each side (load from other jobs only adds)
            "speed_up_of_fastest_rounds": round(min(ms["reference"]) / min(ms["current"]), 3),
            "rounds_ms": {side: [run["families"][family]["exploration_step_median_ms"]
                                 for run in rounds[side]] for side in rounds},
            "steps_per_s_incl_resets": {side: [
                {w: s["steps_per_s_incl_resets"] for w, s in
                 run["families"][family]["workloads"].items()} for run in rounds[side]]
                for side in rounds}}
    return {"reference_commit": rev, "rounds": args.rounds,
            "imported_from": {side: rounds[side][0]["dart_drake_file"] for side in rounds},
            "families": per_family,
            "not_compared": [f for f in args.families if f not in common],
            "speed_up_median_over_families": round(statistics.median(speed_ups), 3),
            "speed_up_min": round(min(speed_ups), 3)}


def _plant_config() -> dict:
    from dart_drake.systems.scenario import default_plant_config

    c = default_plant_config()
    return {"time_step_s": c.time_step, "contact_model": c.contact_model,
            "discrete_contact_approximation": c.discrete_contact_approximation}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--families", nargs="+", default=list(family_names()))
    p.add_argument("--steps", type=int, default=100, help="control steps per workload")
    p.add_argument("--horizon", type=int, default=50, help="episode length (resets included)")
    p.add_argument("--warmup", type=int, default=5, help="unmeasured physics steps")
    p.add_argument("--against", default=None, help="reference commit for the speed-up")
    p.add_argument("--rounds", type=int, default=3, help="alternating rounds of --against")
    p.add_argument("--vector-steps", type=int, default=60)
    p.add_argument("--vector-family", default="laptop")
    p.add_argument("--no-ray", action="store_true", help="skip the Ray backend")
    p.add_argument("--no-profile", action="store_true", help="skip the cProfile top list")
    p.add_argument("--out", default=None, help="also write the JSON to this file")
    p.add_argument("--quick", "--test", action="store_true",
                   help="smoke run: one family, 6 steps, horizon 4, 4 vector steps, no Ray")
    args = p.parse_args()
    if args.quick:
        args.families, args.steps, args.horizon, args.warmup = args.families[:1], 6, 4, 1
        args.vector_steps, args.no_ray, args.rounds = 4, True, 1
    start = machine_info()
    families = [bench_family(f, args.steps, args.horizon, args.warmup, not args.no_profile)
                for f in args.families]
    comparison = against(args.against, args) if args.against else None
    scaling = []
    for backend in ("local",) + (() if args.no_ray else ("ray",)):
        runs = [bench_vector(backend, n, args.vector_steps, args.warmup, args.vector_family,
                             args.horizon) for n in (1, 2)]
        eff = runs[1]["env_steps_per_s"] / (2 * runs[0]["env_steps_per_s"])
        scaling.append({"backend": backend, "runs": runs, "efficiency_2": round(eff, 3)})
    result = {"benchmark": "env",
              "config": {"steps": args.steps, "horizon": args.horizon,
                         "warmup": args.warmup, "workloads": [*EXPLORATION, "scripted"],
                         "vector_steps": args.vector_steps,
                         "vector_family": args.vector_family, "control_period_s": 0.04,
                         "plant": _plant_config(), "camera": "64x64 depth+label, VTK EGL",
                         "targets": {"speed_up_median": 3.0, "speed_up_min": 2.0,
                                     "overhead_ratio": 1.5, "efficiency_2_local": 0.85,
                                     "efficiency_2_ray": 0.8}},
              "machine": start, "load_average_1min_at_end": round(os.getloadavg()[0], 2),
              "families": families, "against": comparison, "scaling": scaling}
    emit(result, args.out)


if __name__ == "__main__":
    main()
