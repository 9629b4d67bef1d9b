"""Cost of the LTL part of one control step: labeling L(s) + progression prog(σ, φ).

Per control step the env evaluates ``LabelingSystem.propositions`` on a new plant
state and ``LtlProgressionSystem`` applies ``progress``. Timed here (µs per step,
median over ``--repeats`` runs of ``--steps`` steps):

  progress_cached   : ``progress(φ, σ)`` through the (φ, σ) memo, on an episode-like
                      label stream (each proposition true with p = --p-true, formula
                      reset to the instruction when it becomes TRUE/FALSE); every σ
                      is a fresh frozenset object, as the labeling system produces
  progress_uncached : same stream with ``progress_uncached`` (no (φ, σ) memo; the
                      normalization/implication helper caches stay warm)
  progress_cold     : every LTL cache cleared before each call
  labeling_<plant>  : ``FixValue(plant_state)`` with one of --states pre-drawn states
                      (so the scratch-context cache entry is recomputed every step)
                      + ``Eval(propositions)``; ``fixvalue_<plant>`` is the FixValue
                      alone (harness cost included in labeling_<plant>)
  step_<plant>_{cached,uncached} : labeling_<plant> + progress_{cached,uncached}

The garbage collector is disabled inside each timed run (as ``timeit`` does).
``*_min`` entries use the fastest of the ``--repeats`` runs instead of the median
(the machine is shared; the minimum is the least load-disturbed estimate).

Plants: ``ball`` (the test task: a free sphere above a welded box, 3 propositions)
and ``toilet`` (the station: UR10e + Shadow Hand + toilet/seen/000 with
``dart_drake.tasks.ToiletTask``; skipped with a reason if it cannot be built).

  python benchmarks/ltl.py [--steps 20000] [--repeats 5] [--out results/ltl_benchmark.json]
  python benchmarks/ltl.py --test      # smoke run, a few steps
"""

from __future__ import annotations

import argparse
import gc
import statistics
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, ContactResults, CoulombFriction
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder

from dart_drake.bench import emit, machine_info
from dart_drake.ltl import (
    FALSE,
    TRUE,
    clear_caches,
    parse,
    progress,
    progress_uncached,
    propositions,
)
from dart_drake.systems.ltl_systems import LabelingSystem

INSTRUCTION = "F (toilet_approached & F (lid_grasped & F lid_opened))"


def _per_step_us(fn, steps: int, repeats: int) -> float:
    """Median over ``repeats`` runs of the mean µs per step (also kept in _MINIMA)."""
    samples = []
    for _ in range(repeats):
        gc.collect()
        gc.disable()  # as timeit does: no collector pauses inside the timed loop
        try:
            t0 = time.perf_counter_ns()
            fn()
            samples.append((time.perf_counter_ns() - t0) / 1e3 / steps)
        finally:
            gc.enable()
    _MINIMA.append(round(min(samples), 3))
    return round(statistics.median(samples), 3)


_MINIMA: list[float] = []  # fastest run of each timing, in call order (less load noise)


def label_stream(formula, steps: int, p_true: float, seed: int) -> list[frozenset[str]]:
    rng = np.random.default_rng(seed)
    props = sorted(propositions(formula))
    draws = rng.random((steps, len(props))) < p_true
    return [frozenset(p for p, on in zip(props, row, strict=True) if on) for row in draws]


def bench_progress(formula, stream: list[frozenset[str]], repeats: int) -> dict:
    def run(step) -> None:
        phi = formula
        for sigma in stream:
            phi = step(phi, sigma)
            if phi == TRUE or phi == FALSE:
                phi = formula

    def cold(phi, sigma):
        clear_caches()
        return progress(phi, sigma)

    n = len(stream)
    cold_stream = stream[: max(1, n // 20)]
    out = {
        "progress_cached": _per_step_us(lambda: run(progress), n, repeats),
        "progress_uncached": _per_step_us(lambda: run(progress_uncached), n, repeats),
    }
    out["progress_cached_min"], out["progress_uncached_min"] = _MINIMA[-2:]
    t0 = time.perf_counter_ns()
    phi = formula
    for sigma in cold_stream:
        phi = cold(phi, sigma)
        if phi == TRUE or phi == FALSE:
            phi = formula
    out["progress_cold"] = round((time.perf_counter_ns() - t0) / 1e3 / len(cold_stream), 3)
    clear_caches()
    return out


def bench_labeling(system: LabelingSystem, states: list[np.ndarray], contacts,
                   steps: int, repeats: int) -> dict:
    ctx = system.CreateDefaultContext()
    system.GetInputPort("contact_results").FixValue(ctx, contacts)
    port = system.GetInputPort("plant_state")
    out_port = system.GetOutputPort("propositions")
    k = len(states)

    def label() -> None:
        for i in range(steps):
            port.FixValue(ctx, states[i % k])
            out_port.Eval(ctx)

    def fix_only() -> None:
        for i in range(steps):
            port.FixValue(ctx, states[i % k])

    label()  # warm-up
    out = {"labeling": _per_step_us(label, steps, repeats)}
    out["labeling_min"] = _MINIMA[-1]
    out["fixvalue"] = _per_step_us(fix_only, steps, repeats)
    return out


class BallTableTask:
    """The test-style task of tests/systems/test_ltl_systems.py: ball high / left / touching."""

    def __init__(self, plant, ball, table) -> None:
        self.plant = plant
        self.propositions = frozenset({"ball_high", "ball_left", "ball_touching"})
        self._ball, self._pair = ball, {ball.index(), table.index()}

    def true_propositions(self, plant_context, contact_results) -> frozenset[str]:
        p = self.plant.EvalBodyPoseInWorld(plant_context, self._ball).translation()
        out = set()
        if p[2] > 0.5:
            out.add("ball_high")
        if p[0] < 0.0:
            out.add("ball_left")
        for i in range(contact_results.num_point_pair_contacts()):
            info = contact_results.point_pair_contact_info(i)
            if {info.bodyA_index(), info.bodyB_index()} == self._pair:
                out.add("ball_touching")
        return frozenset(out)


def ball_setup(num_states: int, seed: int):
    plant, _ = AddMultibodyPlantSceneGraph(DiagramBuilder(), 0.002)
    ball = plant.AddRigidBody(
        "ball", SpatialInertia(0.1, np.zeros(3), UnitInertia.SolidSphere(0.05)))
    plant.RegisterCollisionGeometry(ball, RigidTransform(), Sphere(0.05), "ball",
                                    CoulombFriction(0.5, 0.5))
    table = plant.AddRigidBody(
        "table", SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidBox(1, 1, 0.1)))
    plant.WeldFrames(plant.world_frame(), table.body_frame(), RigidTransform([0, 0, -0.05]))
    plant.RegisterCollisionGeometry(table, RigidTransform(), Box(1, 1, 0.1), "table",
                                    CoulombFriction(0.5, 0.5))
    plant.Finalize()
    rng = np.random.default_rng(seed)
    states = []
    for _ in range(num_states):
        x = np.zeros(plant.num_multibody_states())
        x[:4] = [1, 0, 0, 0]
        x[4:7] = rng.uniform([-0.5, -0.5, 0.0], [0.5, 0.5, 1.0])
        states.append(x)
    return LabelingSystem(BallTableTask(plant, ball, table)), states, ContactResults()


def toilet_setup(num_states: int, seed: int):
    from dart_drake.models.objects.registry import list_instances
    from dart_drake.systems.scenario import Scenario
    from dart_drake.systems.station import build_station
    from dart_drake.tasks.toilet import ToiletTask

    scenario = Scenario(object_instance=list_instances("toilet", "seen")[0])
    station = build_station(scenario)
    plant, robot = station.plant, station.robot
    task = ToiletTask(plant, station.obj, robot.palm_body, robot.hand.finger_bodies,
                      robot.arm_bodies)
    ctx = station.diagram.CreateDefaultContext()
    plant_ctx = plant.GetMyContextFromRoot(ctx)
    contacts = plant.get_contact_results_output_port().Eval(plant_ctx)
    x0 = plant.GetPositionsAndVelocities(plant_ctx)
    nq = plant.num_positions()
    rng = np.random.default_rng(seed)
    states = []
    for _ in range(num_states):
        x = x0.copy()
        x[:nq] += rng.normal(0.0, 0.01, nq)   # small joint perturbations
        states.append(x)
    return LabelingSystem(task), states, contacts


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20_000,
                    help="control steps per timed run (default 20000)")
    ap.add_argument("--repeats", type=int, default=5,
                    help="timed runs; the median per-step time is reported (default 5)")
    ap.add_argument("--states", type=int, default=16,
                    help="distinct plant states cycled through by the labeling timing")
    ap.add_argument("--p-true", type=float, default=0.1,
                    help="probability that each proposition is true at a step (default 0.1)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the label stream and states")
    ap.add_argument("--formula", default=INSTRUCTION, help="instruction to progress")
    ap.add_argument("--no-toilet", action="store_true", help="skip the station/toilet plant")
    ap.add_argument("--out", type=Path, default=None, help="also write the JSON to this file")
    ap.add_argument("--test", action="store_true", help="smoke mode: 200 steps, 1 repeat")
    args = ap.parse_args(argv)
    if args.test:
        args.steps, args.repeats = 200, 1

    formula = parse(args.formula)
    stream = label_stream(formula, args.steps, args.p_true, args.seed)
    results: dict = {"unit": "microseconds per control step"}
    results.update(bench_progress(formula, stream, args.repeats))
    plants: dict = {}
    setups = [("ball", ball_setup)] + ([] if args.no_toilet else [("toilet", toilet_setup)])
    for name, setup in setups:
        try:
            system, states, contacts = setup(args.states, args.seed)
        except Exception as exc:  # noqa: BLE001 - report why the plant is unavailable
            plants[name] = {"skipped": f"{type(exc).__name__}: {exc}"}
            continue
        lab = bench_labeling(system, states, contacts, args.steps, args.repeats)
        plants[name] = {
            "num_multibody_states": len(states[0]),
            "labeling": lab["labeling"],
            "fixvalue": lab["fixvalue"],
            "step_cached": round(lab["labeling"] + results["progress_cached"], 3),
            "step_uncached": round(lab["labeling"] + results["progress_uncached"], 3),
            "step_cached_min": round(lab["labeling_min"] + results["progress_cached_min"], 3),
            "step_uncached_min": round(
                lab["labeling_min"] + results["progress_uncached_min"], 3),
        }
    results["plants"] = plants
    report = {
        "benchmark": "ltl",
        "config": {
            "formula": str(formula), "steps": args.steps, "repeats": args.repeats,
            "states": args.states, "p_true": args.p_true, "seed": args.seed,
            "target_step_us_cached": 20.0,
        },
        "machine": machine_info(),
        "results": results,
    }
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
    emit(report, None if args.out is None else str(args.out), indent=1)
    return report


if __name__ == "__main__":
    main()
