"""How well the contact planner's MPO fits the demos' DGT, on held-out demo episodes.

The bootstrap pretrains the affordance planner with ``bootstrap.planner_rounds`` ×
``contact_planner.steps`` Adam steps on the demos (DGT: the mean contact position of the
end-effector on the functional part; sr = 1) and the policy sees its MPO as o_MP. This
trains a fresh planner of ``--config`` on 75 % of each instance's demo episodes and
prints JSON lines: the mean distance (m) of the top-K MPO to the DGT on the training and
the held-out episodes after each of ``--report`` rounds, and the wall time; every line
also gives the median distance of the DGT to its first-frame object cloud, the error of
the best top-K mean of cloud points (the floor for any affordance map), and the DGT's
spread within an instance in the object's frame (what the object's geometry cannot
predict).

  python scripts/diagnostics/planner_fit.py --config configs/dart_bootstrap/box.yaml \
      --demos runs/demos/box --report 10 25 50 100

Needs a demo set, so it has no ``--test``; tests/test_diagnostics_scripts.py runs
``--help``.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, fields, replace

import numpy as np
import torch

from dart_drake.oracle.episode import episode_pose
from dart_drake.rl.bootstrap import episode_dgt
from dart_drake.rl.config import load_train_config
from dart_drake.rl.demo_set import load_demos
from dart_drake.rl.loop import build_agent
from dart_drake.rl.planner import ContactPlanner
from dart_drake.rl.planner_config import CANDIDATES, DGT_FRAMES


def split_episodes(episodes: list[dict], frame: str, held_share: float = 0.25
                   ) -> tuple[list[dict], list[dict]]:
    """Per instance, the last ``held_share`` of its episodes (with a cloud and a DGT in
    ``frame``, kept as ``ep["target"]``) are held out."""
    by_inst: dict[str, list[dict]] = {}
    for ep in episodes:
        dgt = episode_dgt(ep, frame)
        if ep.get("success", True) and ep["cloud"] is not None and dgt is not None:
            by_inst.setdefault(ep["instance"], []).append({**ep, "target": np.asarray(dgt)})
    train, held = [], []
    for eps in by_inst.values():
        k = max(1, int(round(held_share * len(eps))))
        train += eps[:-k]
        held += eps[-k:]
    return train, held


def off_cloud(episodes: list[dict]) -> float:
    """Median distance (m) of the DGT to the nearest point of its first-frame cloud."""
    return float(np.median([np.linalg.norm(ep["cloud"].points - ep["target"], axis=1).min()
                            for ep in episodes]))


def best_top_k(episodes: list[dict], k: int) -> float:
    """Mean distance (m) of the DGT to the mean of its ``k`` nearest cloud points: the
    error of the best top-K MPO any score could give."""
    err = []
    for ep in episodes:
        pts = ep["cloud"].points
        near = pts[np.argsort(np.linalg.norm(pts - ep["target"], axis=1))[:k]]
        err.append(np.linalg.norm(near.mean(0) - ep["target"]))
    return float(np.mean(err))


def object_frame_spread(episodes: list[dict]) -> float:
    """Mean over instances of the mean distance (m) of an episode's DGT, in the object's
    frame (its pose drawn from the episode seed), to the instance's mean: how well the
    object's geometry alone could predict the DGT. The robot base is the world frame."""
    by_inst: dict[str, list[np.ndarray]] = {}
    for ep in episodes:
        X_WO = episode_pose(ep["instance"], ep["seed"])
        by_inst.setdefault(ep["instance"], []).append(X_WO.inverse().multiply(ep["target"]))
    return float(np.mean([np.linalg.norm(np.array(v) - np.mean(v, axis=0), axis=1).mean()
                          for v in by_inst.values()]))


def mean_error(planner: ContactPlanner, episodes: list[dict]) -> float:
    return float(np.mean([np.linalg.norm(planner.mpo_of(ep["cloud"]) - ep["target"])
                          for ep in episodes]))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", default="configs/dart_bootstrap/box.yaml",
                   help="the TrainConfig whose contact_planner settings are trained")
    p.add_argument("--demos", default="runs/demos/box", help="collect_demos.py output")
    p.add_argument("--report", type=int, nargs="*", default=[10, 25, 50, 100],
                   help="planner rounds (ContactPlanner.update calls) after which to "
                        "report; the bootstrap's default is 10 (none: the untrained row "
                        "alone)")
    p.add_argument("--candidates", choices=CANDIDATES, default=None,
                   help="override contact_planner.candidates (where the top-K MPO may "
                        "come from; the demos' stored clouds are re-marked to match)")
    p.add_argument("--dgt-frame", choices=DGT_FRAMES, default=None,
                   help="override contact_planner.dgt_frame (world: the contacts where "
                        "they were; part: moved with the part to its first-frame pose)")
    p.add_argument("--max-examples", type=int, default=None,
                   help="override contact_planner.max_examples (examples kept per "
                        "instance; default: the config's)")
    p.add_argument("--set", nargs="*", default=[], metavar="FIELD=VALUE",
                   help="override other PlannerConfig fields, e.g. cp_loss=expected "
                        "lr=0.003 (the value is parsed as the field's type)")
    args = p.parse_args()
    if sorted(args.report) != args.report or any(r < 1 for r in args.report):
        p.error(f"--report must be increasing positive round counts, got {args.report}")
    torch.set_num_threads(1)
    config = load_train_config(filename=args.config)
    env = config.env
    specs = build_agent(config).encoder.stored_specs(
        env.ltl_max_len, env.num_points + 15 * env.points_per_finger_link)
    demos, _ = load_demos(args.demos, specs, 26, config.dart.gamma)
    pc = config.contact_planner
    if args.dgt_frame is not None:
        pc = replace(pc, dgt_frame=args.dgt_frame)
    train, held = split_episodes(demos.episodes, pc.dgt_frame)
    if args.max_examples is not None:
        pc = replace(pc, max_examples=args.max_examples)
    if args.candidates is not None:
        pc = replace(pc, candidates=args.candidates)
    for item in args.set:
        name, _, value = item.partition("=")
        if name not in {f.name for f in fields(pc)}:
            p.error(f"--set {item!r}: PlannerConfig has no field {name!r}")
        kind = type(getattr(pc, name))
        pc = replace(pc, **{name: value.lower() == "true" if kind is bool else kind(value)})
    planner = ContactPlanner(pc)
    for ep in train + held:
        ep["cloud"] = planner.remark(ep["cloud"])
    for ep in train:
        planner.record_episode(ep["instance"], ep["cloud"], ep["target"][None], True)
    start, done = time.time(), 0
    row = {"config": args.config, "demos": args.demos, "train_episodes": len(train),
           "heldout_episodes": len(held), "steps_per_round": pc.steps,
           "max_examples": pc.max_examples, "candidates": pc.candidates,
           "dgt_frame": pc.dgt_frame, "dgt_to_cloud_median": off_cloud(train + held),
           "best_top_k_error": best_top_k(train + held, pc.top_k),
           "object_frame_spread": object_frame_spread(train + held), "planner": asdict(pc)}
    print(json.dumps({**row, "rounds": 0, "train_error": mean_error(planner, train),
                      "heldout_error": mean_error(planner, held), "wall_s": 0.0}), flush=True)
    for r in args.report:
        for _ in range(r - done):
            planner.update()
        done = r
        print(json.dumps({**row, "rounds": r, "train_error": mean_error(planner, train),
                          "heldout_error": mean_error(planner, held),
                          "wall_s": round(time.time() - start, 1)}), flush=True)


if __name__ == "__main__":
    main()
