"""How fast DART's online updates move a behaviour-cloned actor away from the oracle.

Loads a run checkpoint taken right after the bootstrap phases (e.g.
``RUN/dagger_bc0/checkpoints/last.pt`` of ``scripts/bootstrap_family.sh``: BC, critic warm
start, no online update), then runs ``Dart.update`` as the online phase does
(``rl/bootstrap.mixed_train_step``): a batch of ``--demo-share`` oracle demo rows (kept as
stored) and online-like rows (demo states whose actions are the actor's own σ = 1 samples,
improved and written back). No simulation: the held-out score is the σ = 0 action's mean
|a − label| on the rows of a DAgger round (``collect_demos.py --policy``: states the BC
policy reached, labelled by the oracle), which the checkpoint never trained on. Prints one
JSON line per report point for the ``--variant``:

* ``as_is``: the config's update;
* ``critic_detached``: the critic's TD loss does not train the shared encoder
  (``dart.critic_encoder_grad: false``);
* ``encoder_frozen``: no encoder update at all;
* ``no_improve``: action improvement off (the denoiser fits the stored actions);
* ``sigma0_rows``: the online-like rows hold the actor's σ = 0 actions, not σ = 1 samples;
* ``fresh_actor_opt``: a new Adam for the actor (BC's second moments are small: its loss
  had converged, so the first online gradients take outsized steps);
* ``demos_only``: every row a demo row (``--demo-share 1``).

  python scripts/diagnostics/online_drift.py --variant as_is \\
      --checkpoint runs/dart_bootstrap_faucet/dagger_bc0/checkpoints/last.pt \\
      --demos runs/demos/faucet --heldout runs/demos/faucet_dagger1

Needs a demo set and a trained checkpoint, so it has no ``--test``;
tests/test_diagnostics_scripts.py runs ``--help``.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

import numpy as np
import torch

from dart_drake.rl.demo_set import load_demos
from dart_drake.rl.encoder import to_tensors
from dart_drake.rl.loop import load_agent

VARIANTS = ("as_is", "critic_detached", "encoder_frozen", "no_improve", "sigma0_rows",
            "fresh_actor_opt", "demos_only")
REPORT_AT = (0, 25, 50, 100, 200, 400, 800)


def heldout_error(agent, obs: dict, labels: np.ndarray) -> dict[str, float]:
    """Mean |a − label| of the σ = 0 action, all 26 entries and the 6 arm entries."""
    agent.nets.eval()
    with torch.no_grad():
        o = agent.encoder(to_tensors(obs, agent.device_))
        g = torch.Generator().manual_seed(0)
        a = agent.actor.sample(o, 0.0, g).cpu().numpy()
    agent.nets.train()
    err = np.abs(a - labels)
    return {"all": float(err.mean()), "arm": float(err[:, :6].mean())}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variant", choices=VARIANTS, required=True, help="the update variant")
    p.add_argument("--checkpoint", required=True, help="a run checkpoint after bootstrap")
    p.add_argument("--demos", required=True, help="the oracle demos it was trained on")
    p.add_argument("--heldout", required=True, help="a DAgger round it did not train on")
    p.add_argument("--updates", type=int, default=max(REPORT_AT), help="online updates")
    p.add_argument("--demo-share", type=float, default=None,
                   help="demo rows per batch (default: the checkpoint's bootstrap.demo_share)")
    p.add_argument("--heldout-rows", type=int, default=2000, help="held-out rows scored")
    p.add_argument("--action-lr", type=float, default=None,
                   help="β of action improvement (default: the checkpoint's dart.action_lr)")
    args = p.parse_args()
    torch.set_num_threads(1)
    agent, config = load_agent(args.checkpoint)
    if args.action_lr is not None:
        agent.config = replace(agent.config, action_lr=args.action_lr)
    if args.variant == "critic_detached":
        agent.config = replace(agent.config, critic_encoder_grad=False)
    elif args.variant == "encoder_frozen":
        agent.encoder_opt = None
    elif args.variant == "no_improve":
        agent.config = replace(agent.config, action_steps=0)
    elif args.variant == "fresh_actor_opt":
        agent.actor_opt = torch.optim.Adam(agent.actor.parameters(), lr=config.dart.actor_lr,
                                           eps=1e-5)
    env = config.env
    specs = agent.encoder.stored_specs(env.ltl_max_len,
                                       env.num_points + 15 * env.points_per_finger_link)
    demos, _ = load_demos(args.demos, specs, 26, config.dart.gamma)
    held, _ = load_demos(args.heldout, specs, 26, config.dart.gamma)
    rng = np.random.default_rng(0)
    rows = rng.choice(len(held), size=min(args.heldout_rows, len(held)), replace=False)
    h_obs = {k: v[rows] for k, v in held.buffer.obs.items()}
    h_lab = held.buffer.policy_actions[rows]
    share = config.bootstrap.demo_share if args.demo_share is None else args.demo_share
    share = 1.0 if args.variant == "demos_only" else share
    sigma = 0.0 if args.variant == "sigma0_rows" else config.dart.explore_sigma
    batch_size = config.batch_size
    n_demo = int(round(share * batch_size))
    gen = torch.Generator().manual_seed(1)
    start = time.time()
    for k in range(args.updates + 1):
        if k in REPORT_AT or k == args.updates:
            print(json.dumps({"variant": args.variant, "updates": k, "demo_share": share,
                              "action_lr": agent.config.action_lr,
                              **heldout_error(agent, h_obs, h_lab),
                              "wall_s": round(time.time() - start, 1)}), flush=True)
        if k == args.updates:
            break
        batch = demos.sample(batch_size, rng)
        batch["keep_actions"] = np.arange(batch_size) < n_demo
        if n_demo == batch_size:
            agent.update(batch)
            continue
        with torch.no_grad():   # online-like rows: the actor's own exploration samples
            o = agent.encoder(to_tensors({key: v[n_demo:] for key, v in batch["obs"].items()},
                                         agent.device_))
            own = agent.actor.sample(o, sigma, gen).cpu().numpy()
        batch["actions"] = batch["actions"].copy()
        batch["policy_actions"] = batch["policy_actions"].copy()
        batch["actions"][n_demo:] = own
        batch["policy_actions"][n_demo:] = own
        agent.update(batch)


if __name__ == "__main__":
    main()
