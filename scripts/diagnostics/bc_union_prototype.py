"""BC (the bootstrap's loss and optimisers) on the demos + DAgger rows; saves a policy.

The prototype that produced the DAgger policies of
results/train/dart_bootstrap_laptop_pilot/diagnostics/README.md (argparse here in place
of its positional sys.argv). The package's version is ``scripts/train.py --steps 0
--dagger DIR...``. Needs demos and a planner checkpoint, so it has no ``--test``.

  python scripts/diagnostics/bc_union_prototype.py PLANNER.pt OUT.pt 20000 DAGGER1.npz
"""
import argparse

import numpy as np
import torch

from dart_drake.rl.bootstrap import replan_demo_mpo
from dart_drake.rl.config import load_train_config
from dart_drake.rl.dart import _clip_step
from dart_drake.rl.demo_set import load_demos
from dart_drake.rl.encoder import to_tensors
from dart_drake.rl.loop import build_agent, load_planner, save_policy

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("planner", help="a checkpoint whose planner re-plans the demos' MPO")
p.add_argument("out", help="the BC policy to write (.pt)")
p.add_argument("updates", type=int, help="BC updates (batch 256)")
p.add_argument("dagger", nargs="*", help="DAgger .npz files (dagger_prototype.py)")
a = p.parse_args()
torch.set_num_threads(1)
ck, out, updates = a.planner, a.out, a.updates
extra = a.dagger
config = load_train_config(filename="configs/dart_bootstrap/laptop.yaml")
agent = build_agent(config)
env = config.env
specs = agent.encoder.stored_specs(env.ltl_max_len,
                                   env.num_points + 15 * env.points_per_finger_link)
demos, _ = load_demos(config.bootstrap.demos, specs, 26, config.dart.gamma)
planner = load_planner(ck)
replan_demo_mpo(planner, demos)
n = len(demos)
obs = {k: [v[:n]] for k, v in demos.buffer.obs.items()}
labels = [demos.buffer.policy_actions[:n]]
for path in extra:
    z = np.load(path)
    for k in obs:
        obs[k].append(z[f"obs.{k}"].astype(obs[k][0].dtype))
    labels.append(z["labels"])
obs = {k: np.concatenate(v) for k, v in obs.items()}
labels = np.concatenate(labels)
print("rows", len(labels), "demo rows", n, flush=True)
rng = np.random.default_rng(0)
agent.nets.train()
for k in range(1, updates + 1):
    idx = rng.integers(0, len(labels), 256)
    o = agent.encoder(to_tensors({kk: v[idx] for kk, v in obs.items()}, "cpu"))
    loss = agent.actor.loss(torch.as_tensor(labels[idx]), o, agent.generator)
    agent.actor_opt.zero_grad(set_to_none=True)
    if agent.encoder_opt is not None:
        agent.encoder_opt.zero_grad(set_to_none=True)
    loss.backward()
    _clip_step(agent.actor_opt, list(agent.actor.parameters()), agent.config.grad_clip)
    _clip_step(agent.encoder_opt, agent.encoder.trainable_parameters(), agent.config.grad_clip)
    if k % 2000 == 0:
        print(k, float(loss), flush=True)
agent.nets.eval()
save_policy(agent, config, out, planner)
print("saved", out)
