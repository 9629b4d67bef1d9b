"""How well behaviour cloning fits the oracle's arm commands, on held-out demo episodes.

Trains a fresh agent's encoder + actor (configs/dart_bootstrap/laptop.yaml) on the Laptop
demos (90 % of the episodes; 10 % held out, by episode) with the denoising loss of
``--prediction epsilon`` (the paper's ε) or ``sample`` (the clean action), or ``mlp``: a
deterministic tanh-MLP regression on the same encoder, for reference. Prints JSON lines:
mean |a − label| over the 6 arm dims (the oracle's 20 hand dims are constant) of the
σ = 0 action on training rows, held-out rows and the episodes' first frames.

  python scripts/diagnostics/bc_fit.py \
      --prediction epsilon --updates 20000 --demos runs/demos/laptop \
      --planner runs/bc_diag/checkpoints/bc_policy.pt

Outputs: results/train/dart_bootstrap_laptop_pilot/diagnostics/. Needs a demo set and a
trained checkpoint, so it has no ``--test``; tests/test_diagnostics_scripts.py runs
``--help``.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

import numpy as np
import torch

from dart_drake.rl.bootstrap import replan_demo_mpo
from dart_drake.rl.config import load_train_config
from dart_drake.rl.demo_set import load_demos
from dart_drake.rl.encoder import to_tensors
from dart_drake.rl.loop import build_agent, load_planner

REPORT_AT = (1000, 2500, 5000, 10000, 20000, 40000)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--prediction", choices=("epsilon", "sample", "mlp"), required=True,
                   help="the actor's denoising target, or mlp: plain regression")
    p.add_argument("--updates", type=int, default=20000, help="BC updates (batch 256)")
    p.add_argument("--lr", type=float, default=3e-4, help="Adam learning rate")
    p.add_argument("--config", default="configs/dart_bootstrap/laptop.yaml")
    p.add_argument("--demos", default="runs/demos/laptop", help="collect_demos.py output")
    p.add_argument("--planner", required=True,
                   help="a checkpoint whose pretrained planner re-plans the demos' MPO")
    args = p.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(0)
    config = load_train_config(filename=args.config)
    if args.prediction != "mlp":
        config.dart = replace(config.dart, prediction=args.prediction)
    agent = build_agent(config)
    env = config.env
    specs = agent.encoder.stored_specs(env.ltl_max_len,
                                       env.num_points + 15 * env.points_per_finger_link)
    demos, _ = load_demos(args.demos, specs, 26, config.dart.gamma)
    replan_demo_mpo(load_planner(args.planner), demos)
    n = len(demos)
    episode = demos.episode[:n]
    rng = np.random.default_rng(0)
    held = np.isin(episode, rng.choice(episode.max() + 1, size=(episode.max() + 1) // 10,
                                       replace=False))
    first = np.r_[True, episode[1:] != episode[:-1]]
    obs = {k: v[:n] for k, v in demos.buffer.obs.items()}
    labels = demos.buffer.policy_actions[:n]
    train_rows = np.where(~held)[0]
    sets = {"train": train_rows[:3000], "heldout": np.where(held)[0],
            "first_train": np.where(first & ~held)[0],
            "first_heldout": np.where(first & held)[0]}
    o_dim = agent.actor.config.obs_dim
    head = torch.nn.Sequential(torch.nn.Linear(o_dim, 256), torch.nn.Mish(),
                               torch.nn.Linear(256, 256), torch.nn.Mish(),
                               torch.nn.Linear(256, 256), torch.nn.Mish(),
                               torch.nn.Linear(256, 26))
    params = list(agent.encoder.trainable_parameters())
    params += list(head.parameters() if args.prediction == "mlp" else
                   agent.actor.parameters())
    opt = torch.optim.Adam(params, lr=args.lr)
    g = torch.Generator().manual_seed(0)

    def encode(idx):
        return agent.encoder(to_tensors({k: v[idx] for k, v in obs.items()}, "cpu"))

    def act(idx):
        with torch.no_grad():
            o = encode(idx)
            if args.prediction == "mlp":
                return torch.tanh(head(o)).numpy()
            return agent.actor.sample(o, 0.0, torch.Generator().manual_seed(1)).numpy()

    t0 = time.perf_counter()
    for k in range(1, args.updates + 1):
        idx = train_rows[rng.integers(0, len(train_rows), 256)]
        a = torch.as_tensor(labels[idx])
        o = encode(idx)
        loss = (((torch.tanh(head(o)) - a) ** 2).mean() if args.prediction == "mlp"
                else agent.actor.loss(a, o, g))
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, 2.0)
        opt.step()
        if k in REPORT_AT or k == args.updates:
            row = {"prediction": args.prediction, "lr": args.lr, "updates": k,
                   "wall_s": round(time.perf_counter() - t0, 1)}
            for name, rows in sets.items():
                row[name] = round(float(np.abs(act(rows)[:, :6] - labels[rows, :6]).mean()), 4)
            print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
