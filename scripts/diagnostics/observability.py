"""Does the policy's first-frame observation determine the object's pose and the oracle's
first arm command? Ridge regression (5-fold cross-validated R²) from the stored
observation of every demo episode's first frame to the object pose (x, y, yaw) and to
the oracle's 6 arm entries.

  python scripts/diagnostics/observability.py \
      --demos runs/demos/laptop --planner runs/bc_diag/checkpoints/bc_policy.pt

Outputs: results/train/dart_bootstrap_laptop_pilot/diagnostics/. Needs a demo set and a
trained checkpoint, so it has no ``--test``; tests/test_diagnostics_scripts.py runs
``--help``.
"""

from __future__ import annotations

import argparse

import numpy as np
from pydrake.math import RollPitchYaw

from dart_drake.oracle.episode import episode_pose
from dart_drake.rl.bootstrap import replan_demo_mpo
from dart_drake.rl.config import load_train_config
from dart_drake.rl.demo_set import load_demos
from dart_drake.rl.loop import build_agent, load_planner


def cv_r2(X: np.ndarray, T: np.ndarray, lam: float = 1e-2, k: int = 5) -> np.ndarray:
    """Cross-validated R² per target column of a ridge fit on standardised X."""
    idx = np.random.default_rng(0).permutation(len(X))
    pred = np.zeros_like(T)
    for fold in np.array_split(idx, k):
        tr = np.setdiff1d(idx, fold)
        mu, sd = X[tr].mean(0), X[tr].std(0) + 1e-6
        A = np.c_[(X[tr] - mu) / sd, np.ones(len(tr))]
        W = np.linalg.solve(A.T @ A + lam * len(tr) * np.eye(A.shape[1]), A.T @ T[tr])
        pred[fold] = np.c_[(X[fold] - mu) / sd, np.ones(len(fold))] @ W
    return 1 - ((pred - T) ** 2).sum(0) / ((T - T.mean(0)) ** 2).sum(0)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", default="configs/dart_bootstrap/laptop.yaml")
    p.add_argument("--demos", default="runs/demos/laptop", help="collect_demos.py output")
    p.add_argument("--planner", required=True,
                   help="a checkpoint whose pretrained planner re-plans the demos' MPO")
    args = p.parse_args()
    config = load_train_config(filename=args.config)
    env = config.env
    specs = build_agent(config).encoder.stored_specs(
        env.ltl_max_len, env.num_points + 15 * env.points_per_finger_link)
    demos, _ = load_demos(args.demos, specs, 26, config.dart.gamma)
    replan_demo_mpo(load_planner(args.planner), demos)
    ep = demos.episode[: len(demos)]
    rows = np.where(np.r_[True, ep[1:] != ep[:-1]])[0]
    pose = []
    for e in demos.episodes:
        X = episode_pose(e["instance"], e["seed"])
        pose.append([*X.translation()[:2], RollPitchYaw(X.rotation()).yaw_angle()])
    pose = np.array(pose)
    arm = demos.buffer.policy_actions[rows][:, :6].astype(np.float64)
    print(f"{len(rows)} first frames; pose std (x, y, yaw) {pose.std(0).round(3)}; "
          f"first arm command std {arm.std(0).round(3)}")
    for name, keys in (("pn_feat", ["pn_feat"]), ("mpo", ["mpo"]),
                       ("pn_feat+mpo", ["pn_feat", "mpo"])):
        X = np.concatenate([demos.buffer.obs[k][rows].reshape(len(rows), -1)
                            for k in keys], 1).astype(np.float64)
        print(f"{name:12s} dim {X.shape[1]:4d}  R² pose (x, y, yaw) {cv_r2(X, pose).round(2)}"
              f"  R² first arm command {cv_r2(X, arm).round(2)}")


if __name__ == "__main__":
    main()
