"""Does a camera frame between control steps slow the plant? The bare station of
``<family>/seen/000`` is fed the PD targets of a uniform-0.3 exploration episode (the
command system's, as in ``benchmarks/env.py``'s ``physics``), one ``AdvanceTo`` per
control step, timed alone; in alternating rounds, either nothing or a depth + label
render (what the env does after every step) happens between the steps, outside the
timed region. A ratio above 1 is the render's cost to the *next* plant step (CPU cache
and allocator effects of the renderer), which ``benchmarks/env.py`` books as plant time
inside ``AdvanceTo``.

  python benchmarks/physics_render.py [--families laptop toilet] [--steps 40]
                                      [--rounds 4] [--out FILE]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

from dart_drake.bench import emit, machine_info
from dart_drake.systems.station import build_station

sys.path.insert(0, str(Path(__file__).resolve().parent))
from env import decomposed_run, replay_physics  # noqa: E402  (the benchmark beside this one)
from env_workload import make_env, workload_actions  # noqa: E402


def bench_family(family: str, steps: int, rounds: int) -> dict:
    env = make_env(family, steps)
    env.reset(seed=0)
    X_WO = env.privileged().object_pose()
    _, targets, _ = decomposed_run(env, workload_actions("uniform_0.3", steps))
    station = build_station(env.privileged().scenario)
    env.close()
    samples: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(rounds):
        for render in (False, True):
            samples[render] += replay_physics(station, X_WO, targets, 3, render)
    bare, rendered = (statistics.median(samples[r]) for r in (False, True))
    return {"family": family, "steps_per_round": len(targets), "rounds": rounds,
            "plant_step_median_ms": round(1e3 * bare, 3),
            "plant_step_after_render_median_ms": round(1e3 * rendered, 3),
            "ratio": round(rendered / bare, 3)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--families", nargs="+", default=["laptop", "toilet"],
                   help="families to measure (instance <family>/seen/000)")
    p.add_argument("--steps", type=int, default=40, help="control steps per replay")
    p.add_argument("--rounds", type=int, default=4,
                   help="alternating rounds (without, with render)")
    p.add_argument("--out", default=None, help="also write the JSON report here")
    args = p.parse_args()
    if args.steps < 5 or args.rounds < 1:
        p.error(f"--steps must be >= 5 and --rounds >= 1, got {args.steps}, {args.rounds}")
    report = {"benchmark": "physics_render", "config": vars(args), "machine": machine_info(),
              "families": [bench_family(f, args.steps, args.rounds) for f in args.families]}
    report["load_average_1min_at_end"] = machine_info()["load_average_1min"]
    emit(report, args.out)


if __name__ == "__main__":
    main()
