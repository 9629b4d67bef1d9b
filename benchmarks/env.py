"""Environment throughput: control steps/s with the full observation, physics alone,
their ratio, where the time goes, and 1- vs 2-worker throughput (local and Ray).

Per family (instance ``<family>/seen/000``, reset seed 0, pose randomised):

* ``build_s``: the first reset (building the instance's diagram) and a cached reset.
* ``full``: ``env.step`` of a scripted approach-and-close policy (``gallery.
  approach_action``: palm towards the handle frame, fingers close within 8 cm), ``--steps`` control
  steps after ``--warmup``; split into ``advance`` (``Simulator.AdvanceTo``: plant, command
  QP, LTL labeling, reward memory), ``render`` (depth + label images), ``observation``
  (point cloud, imagined fingers, proprioception on the rendered images) and ``info``
  (reward terms, success, LTL outputs), timed in a replica of ``DartEnv.step``.
* ``physics``: the bare station diagram of the same instance and pose, fed the PD targets
  the command system produced in the full run, one ``AdvanceTo`` per control step.
* ``overhead_ratio`` = full step time / physics step time (target ≤ 1.3); steps/s per
  core = 1 / full step time (the process is single-threaded; target ≥ 500).

Scaling: ``make_rollout_workers(n, backend)`` for n = 1, 2 and both backends, the same
seeded random actions, ``--vector-steps`` batched steps: env-steps/s and efficiency =
throughput(2) / (2 · throughput(1)) (target ≥ 0.85).

  python benchmarks/env.py [--families laptop toilet] [--steps 100] [--out FILE] [--quick]
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from dart_drake.bench import emit, machine_info, station_frame_ms
from dart_drake.envs import DartEnv, env_id
from dart_drake.envs.gallery import approach_action
from dart_drake.families import family_names
from dart_drake.systems.command import CONTROL_PERIOD
from dart_drake.systems.settable_pose import object_pose, set_object_pose
from dart_drake.systems.station import build_station


def _ms(samples: list[float]) -> dict:
    return {"median_ms": round(1e3 * statistics.median(samples), 3),
            "mean_ms": round(1e3 * statistics.fmean(samples), 3)}


def decomposed_step(env: DartEnv, action: np.ndarray, times: dict) -> None:
    """``env.step`` with its parts timed (same calls, same order)."""
    ed = env.current
    ctx = ed.simulator.get_mutable_context()
    ed.diagram.GetInputPort("actions").FixValue(ctx, np.clip(action, -1, 1))
    station = ed.diagram.GetSubsystemByName("station")
    st_ctx = station.GetMyContextFromRoot(ctx)
    t0 = time.perf_counter()
    ed.simulator.AdvanceTo((env._step_count + 1) * CONTROL_PERIOD)
    t1 = time.perf_counter()
    station.GetOutputPort("camera.depth_image").Eval(st_ctx)
    station.GetOutputPort("camera.label_image").Eval(st_ctx)
    t2 = time.perf_counter()
    env._observation()
    t3 = time.perf_counter()
    env._step_info()
    t4 = time.perf_counter()
    env._step_count += 1
    for key, dt in (("advance", t1 - t0), ("render", t2 - t1), ("observation", t3 - t2),
                    ("info", t4 - t3), ("total", t4 - t0)):
        times[key].append(dt)


def bench_family(family: str, steps: int, warmup: int, profile: bool) -> dict:
    iid = f"{family}/seen/000"
    env = DartEnv(family=family, instances=[iid], horizon=10**6)
    t0 = time.perf_counter()
    env.reset(seed=0)
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    env.reset(seed=0)
    cached = time.perf_counter() - t0
    X_WO = object_pose(env.current.station, env.plant_context)
    # full env.step
    full, targets = [], []
    arm_port = env.current.command.GetOutputPort("arm.desired_state")
    hand_port = env.current.command.GetOutputPort("hand.desired_state")
    cmd_ctx = env.current.sub_context(env.current.command)
    for i in range(warmup + steps):
        a = approach_action(env)
        t = time.perf_counter()
        env.step(a)
        if i >= warmup:
            full.append(time.perf_counter() - t)
        # the PD targets applied during the step just taken (held since its start)
        targets.append((arm_port.Eval(cmd_ctx).copy(), hand_port.Eval(cmd_ctx).copy()))
    contacts = env.current.task.contact_summary(env.plant_context)
    # parts, in a replica of step()
    env.reset(seed=0)
    parts = {k: [] for k in ("advance", "render", "observation", "info", "total")}
    for i in range(warmup + steps):
        sample = parts if i >= warmup else {k: [] for k in parts}
        decomposed_step(env, approach_action(env), sample)
    prof = None
    if profile:
        env.reset(seed=0)
        pr = cProfile.Profile()
        pr.enable()
        for _ in range(steps):
            env.step(approach_action(env))
        pr.disable()
        stats = pstats.Stats(pr).sort_stats("tottime")
        prof = [{"function": f"{k[0].split('/')[-1]}:{k[1]}({k[2]})",
                 "tottime_ms_per_step": round(1e3 * v[2] / steps, 3)}
                for k, v in list(sorted(stats.stats.items(), key=lambda kv: -kv[1][2]))[:12]]
    physics = bench_physics(env, X_WO, targets, warmup)
    full_ms = statistics.median(full)
    return {"family": family, "instance": iid,
            "build_s": {"first_reset": round(build, 3), "cached_reset": round(cached, 4)},
            "full_step": _ms(full), "steps_per_s_per_core": round(1.0 / full_ms, 1),
            "parts": {k: _ms(v) for k, v in parts.items()},
            "physics_step": _ms(physics),
            "physics_steps_per_s": round(1.0 / statistics.median(physics), 1),
            "overhead_ratio": round(full_ms / statistics.median(physics), 3),
            "hand_parts_on_object_at_end": len(contacts.fingers_on_object)
            + int(contacts.palm_on_object),
            "profile_top_tottime": prof}


def bench_physics(env: DartEnv, X_WO, targets, warmup: int) -> list[float]:
    station = build_station(env.current.station.scenario)
    sim = Simulator(station.diagram)
    ctx = sim.get_mutable_context()
    pc = station.plant.GetMyMutableContextFromRoot(ctx)
    set_object_pose(station, pc, X_WO)
    arm_in = station.diagram.GetInputPort("arm.desired_state")
    hand_in = station.diagram.GetInputPort("hand.desired_state")
    arm_in.FixValue(ctx, targets[0][0])
    hand_in.FixValue(ctx, targets[0][1])
    sim.Initialize()
    out = []
    for k, (arm, hand) in enumerate(targets):
        arm_in.FixValue(ctx, arm)
        hand_in.FixValue(ctx, hand)
        t = time.perf_counter()
        sim.AdvanceTo((k + 1) * CONTROL_PERIOD)
        if k >= warmup:
            out.append(time.perf_counter() - t)
    return out


def bench_vector(backend: str, n: int, steps: int, warmup: int, family: str) -> dict:
    from dart_drake.envs.rollout import make_rollout_workers

    kwargs = {"instances": [f"{family}/seen/000"], "horizon": 10**6}
    workers = make_rollout_workers(n, backend, env_id(family), kwargs)
    try:
        workers.reset(seed=0)
        rng = np.random.default_rng(0)
        actions = 0.3 * rng.uniform(-1, 1, (warmup + steps, 26)).astype(np.float32)
        for i in range(warmup):
            workers.step(np.repeat(actions[i][None], n, 0))
        t = time.perf_counter()
        for i in range(warmup, warmup + steps):
            workers.step(np.repeat(actions[i][None], n, 0))
        dt = time.perf_counter() - t
    finally:
        workers.close()
    return {"backend": backend, "workers": n, "batched_steps": steps,
            "env_steps_per_s": round(n * steps / dt, 2)}


def render_what_if(frames: int = 30) -> dict:
    """Depth + label render ms of each family's station (seen/000, nominal pose) and, for
    the bucket, with its handle's capsules out of the perception role (where the bucket's
    render time goes; not a configuration the env uses)."""
    from pydrake.geometry import Capsule, Role

    from dart_drake.envs.config import EnvConfig
    from dart_drake.envs.diagram import env_scenario
    from dart_drake.models.objects.poses import nominal_pose

    def render_ms(family: str, drop_capsules: bool) -> float:
        st = build_station(env_scenario(EnvConfig(family=family), f"{family}/seen/000"))
        plant, inspector = st.plant, st.scene_graph.model_inspector()
        if drop_capsules:
            for b in plant.GetBodyIndices(st.obj.model_instance):
                for g in plant.GetVisualGeometriesForBody(plant.get_body(b)):
                    if (isinstance(inspector.GetShape(g), Capsule)
                            and inspector.GetPerceptionProperties(g) is not None):
                        st.scene_graph.RemoveRole(plant.get_source_id(), g, Role.kPerception)
        ctx = st.diagram.CreateDefaultContext()
        set_object_pose(st, plant.GetMyMutableContextFromRoot(ctx), nominal_pose(family))
        return round(station_frame_ms(st, ctx, frames), 3)

    result = {f"{f}_render_median_ms": render_ms(f, False) for f in family_names()}
    result["bucket_without_handle_capsules_render_median_ms"] = render_ms("bucket", True)
    return result


def _plant_config() -> dict:
    from dart_drake.systems.scenario import default_plant_config

    c = default_plant_config()
    return {"time_step_s": c.time_step, "contact_model": c.contact_model,
            "discrete_contact_approximation": c.discrete_contact_approximation}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--families", nargs="+", default=list(family_names()),
                        help="families to measure (default: all seven)")
    parser.add_argument("--steps", type=int, default=100, help="measured control steps")
    parser.add_argument("--warmup", type=int, default=10, help="unmeasured steps first")
    parser.add_argument("--vector-steps", type=int, default=60,
                        help="measured batched steps per scaling configuration")
    parser.add_argument("--vector-family", default="laptop", help="family of the scaling runs")
    parser.add_argument("--no-ray", action="store_true", help="skip the Ray backend")
    parser.add_argument("--no-profile", action="store_true", help="skip the cProfile run")
    parser.add_argument("--out", default=None, help="also write the JSON to this file")
    parser.add_argument("--quick", "--test", action="store_true",
                        help="smoke run: one family, 5 steps, 5 vector steps, no Ray")
    args = parser.parse_args()
    if args.quick:
        args.families, args.steps, args.warmup = args.families[:1], 5, 2
        args.vector_steps, args.no_ray = 5, True
    start = machine_info()
    families = [bench_family(f, args.steps, args.warmup, not args.no_profile)
                for f in args.families]
    what_if = render_what_if(5 if args.quick else 30)
    scaling = []
    for backend in ("local",) + (() if args.no_ray else ("ray",)):
        runs = [bench_vector(backend, n, args.vector_steps, args.warmup, args.vector_family)
                for n in (1, 2)]
        eff = runs[1]["env_steps_per_s"] / (2 * runs[0]["env_steps_per_s"])
        scaling.append({"backend": backend, "runs": runs, "efficiency_2": round(eff, 3)})
    result = {"benchmark": "env",
              "config": {"steps": args.steps, "warmup": args.warmup,
                         "vector_steps": args.vector_steps,
                         "vector_family": args.vector_family, "control_period_s": 0.04,
                         "plant": _plant_config(), "camera": "64x64 depth+label, VTK EGL",
                         "num_points": 512, "imagined_points": 120,
                         "policy": "scripted approach-and-close (full/physics); seeded "
                                   "random actions, amplitude 0.3 (scaling)",
                         "targets": {"steps_per_s_per_core": 500, "overhead_ratio": 1.3,
                                     "efficiency_2": 0.85}},
              "machine": start, "load_average_1min_at_end": round(os.getloadavg()[0], 2),
              "families": families, "render_what_if": what_if, "scaling": scaling}
    emit(result, args.out)


if __name__ == "__main__":
    main()
