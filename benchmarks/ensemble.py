"""Cost of one ensemble control step with and without sharing the encoder pass.

``PolicyEnsemble.select_action`` runs ``encoder.compact`` (the frozen PointNet and the
segmentation head) once per group of members with the same frozen encoder
(``dart_drake/rl/ensemble.py``). This times one σ = 0 step on one env observation, in
one process: ``shared`` as the ensemble groups its members, ``unshared`` with every
member its own group (the cost before sharing), interleaved run by run so that load
changes hit both; medians over ``--steps`` steps, and whether the two give the same
actions.

  python benchmarks/ensemble.py [--checkpoint A.pt B.pt ...] [--steps 200] [--out FILE]
  python benchmarks/ensemble.py --test      # smoke run, a few steps
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from dart_drake.bench import emit, machine_info

ROOT = Path(__file__).resolve().parents[1]
LAPTOP = ROOT / "results" / "train" / "dart_bootstrap_laptop"
DEFAULT_CHECKPOINTS = [str(LAPTOP / "part_more_long" / "bc_policy.pt"),
                       str(LAPTOP / "part_more_long2" / "bc_policy.pt")]


def _step_ms(ensemble, obs: dict, leaders: list, seed: int) -> tuple[float, np.ndarray]:
    ensemble.compact_leader = leaders
    start = time.perf_counter()
    action = ensemble.select_action(obs, deterministic=True, seed=seed)
    return (time.perf_counter() - start) * 1e3, action


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", nargs="+", default=DEFAULT_CHECKPOINTS,
                   help="two or more checkpoints of one family (default: the committed "
                        "seed-0 Laptop BCs at 40000 and 80000 updates)")
    p.add_argument("--steps", type=int, default=200, help="timed steps per variant")
    p.add_argument("--instance", default=None,
                   help="instance whose first observation is timed (default: the "
                        "family's first seen instance)")
    p.add_argument("--out", default=None, help="also write the JSON report here")
    p.add_argument("--test", action="store_true", help="smoke run: 3 steps")
    args = p.parse_args(argv)
    if args.test:
        args.steps = 3
    if args.steps < 1:
        p.error(f"--steps must be >= 1, got {args.steps}")

    import torch

    from dart_drake.envs.dart_env import DartEnv
    from dart_drake.rl.ensemble import PolicyEnsemble, load_policy

    torch.set_num_threads(1)
    try:
        ensemble, config = load_policy(args.checkpoint)
    except (ValueError, OSError) as e:
        p.error(str(e))
    if not isinstance(ensemble, PolicyEnsemble):
        p.error("--checkpoint needs at least two checkpoints")
    instance = args.instance or replace(config.env, instances=[]).instance_ids()[0]
    env = DartEnv(config=replace(config.env, instances=[instance]))
    try:
        obs, _ = env.reset(seed=0, options={"instance_id": instance})
    finally:
        env.close()
    shared = list(ensemble.compact_leader)
    unshared = [None if lead is None else i for i, lead in enumerate(shared)]
    for leaders in (shared, unshared):  # warm up
        _step_ms(ensemble, obs, leaders, 0)
    times: dict[str, list[float]] = {"shared": [], "unshared": []}
    max_diff = 0.0
    for step in range(args.steps):
        ms_s, a_s = _step_ms(ensemble, obs, shared, step)
        ms_u, a_u = _step_ms(ensemble, obs, unshared, step)
        times["shared"].append(ms_s)
        times["unshared"].append(ms_u)
        max_diff = max(max_diff, float(np.abs(a_s - a_u).max()))
    ensemble.compact_leader = shared
    med = {k: statistics.median(v) for k, v in times.items()}
    report = {"benchmark": "ensemble_step",
              "config": {"checkpoints": args.checkpoint, "instance": instance,
                         "steps": args.steps, "torch_threads": 1, "sigma": 0.0},
              "compact_leader": shared,
              "shared_step_ms": round(med["shared"], 3),
              "unshared_step_ms": round(med["unshared"], 3),
              "unshared_over_shared": round(med["unshared"] / med["shared"], 3),
              "max_action_difference": max_diff,
              "machine": machine_info()}
    emit(report, args.out)
    return report


if __name__ == "__main__":
    main()
