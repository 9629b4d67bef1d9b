"""DAgger round (the prototype): the policy drives, a shadow oracle labels (with prob beta
the oracle's action is executed instead). Saves compact obs + labels for BC.

The prototype that produced the DAgger rows of
results/train/dart_bootstrap_laptop_pilot/diagnostics/README.md (argparse here in place
of its positional sys.argv, and ``RecordingEnv``'s DAgger hook in place of its own
subclass: the same rows, byte for byte, checked on laptop/seen/003 seed 100). The
package's version is ``scripts/collect_demos.py --policy CKPT --oracle-share S``. Needs a
trained policy, so it has no ``--test``.

  python scripts/diagnostics/dagger_prototype.py POLICY.pt OUT.npz 0.3 100,101,102
"""
import argparse
from dataclasses import replace

import numpy as np
import torch

from dart_drake.envs.dart_env import DartEnv
from dart_drake.oracle import run_env_episode
from dart_drake.rl.demos import RecordingEnv
from dart_drake.rl.evaluation import action_seed
from dart_drake.rl.loop import load_agent, load_planner

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("policy", help="the driving policy (.pt, with its planner)")
p.add_argument("out", help="output .npz (obs.<key>, labels, episode, success)")
p.add_argument("beta", type=float, help="probability per step of executing the oracle")
p.add_argument("seeds", help="comma-separated episode seeds, per instance")
p.add_argument("instances", nargs="?", default=None,
               help="comma-separated instance ids (default: the seen split)")
a = p.parse_args()
torch.set_num_threads(1)
ck, out, beta = a.policy, a.out, a.beta
seeds = [int(s) for s in a.seeds.split(",")]
ids = a.instances.split(",") if a.instances else None
agent, config = load_agent(ck)
planner = load_planner(ck)




def drive(obs, step, seed):
    """The policy at σ = 0, seeded per episode and step (as evaluation samples)."""
    return agent.select_action(obs, deterministic=True, seed=action_seed(seed, step))


ids = ids or replace(config.env, split="seen", instances=[]).instance_ids()
rows = {"labels": [], "episode": []}
obs_parts, succ, e = {}, [], 0
for iid in ids:
    cfg = replace(config.env, instances=[iid])
    cfg.__post_init__()
    # RecordingEnv's DAgger hook: the oracle's own action with probability beta per step
    env = RecordingEnv(DartEnv(config=cfg, mpo_provider=planner.mpo_provider(cfg.num_points)),
                       0.0, drive, beta)
    for seed in seeds:
        res = run_env_episode(env, iid, seed)
        T = len(env.labels)
        st = agent.encoder.compact({k: np.stack([np.asarray(o[k]) for o in env.obs[:T]])
                                    for k in env.obs[0]})
        for k, v in st.items():
            obs_parts.setdefault(k, []).append(v)
        rows["labels"].append(np.stack(env.labels))
        rows["episode"].append(np.full(T, e))
        succ.append(bool(res.extra.get("env_is_success", False)))
        e += 1
        print(iid, seed, "steps", T, "success", succ[-1], flush=True)
    env.close()
np.savez_compressed(out, **{f"obs.{k}": np.concatenate(v) for k, v in obs_parts.items()},
                    labels=np.concatenate(rows["labels"]), episode=np.concatenate(rows["episode"]),
                    success=np.array(succ))
print("saved", out, "episodes", e, "successes", sum(succ))
