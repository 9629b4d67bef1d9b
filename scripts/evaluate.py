"""Evaluate a trained DART checkpoint on DartEnv (σ = 0, fixed seeds), per instance
and per split; the JSON lists every episode (instance, seed, success, steps).

Examples:
  python scripts/evaluate.py --checkpoint runs/laptop/checkpoints/last.pt --split both \\
      --episodes-per-instance 20 --out results/train/dart_laptop/eval.json
  python scripts/evaluate.py --checkpoint C --instances laptop/seen/000 --seed 7
  python scripts/evaluate.py --checkpoint C --split seen --in-diagram   # PolicySystem
  python scripts/evaluate.py --checkpoint C --instances laptop/unseen/000 \
      --episodes-per-instance 1 --record out/dart_laptop.html            # Meshcat replay
  python scripts/evaluate.py --checkpoint C --workers 2   # instances over 2 processes
  python scripts/evaluate.py --checkpoint C --sigma 1     # the exploration chain (σ = 1)
  python scripts/evaluate.py --checkpoint A.pt B.pt C.pt  # an ensemble: the mean action
  python scripts/evaluate.py --test      # an untrained agent, 1 instance, 1 short episode
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

from tqdm import tqdm

from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
from dart_drake.rl.ensemble import load_policy
from dart_drake.rl.evaluation import (
    action_exec,
    evaluate_policy,
    set_eval_exec,
    set_eval_sigma,
    success_table,
    temporal_decay,
)
from dart_drake.rl.loop import load_planner, save_untrained
from dart_drake.rl.parallel_eval import evaluate_parallel
from dart_drake.rl.replay import record_replay


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--checkpoint", nargs="+", default=None,
                   help="a checkpoint or exported policy (.pt) written by train.py; "
                        "several: evaluate their ensemble, the mean of the members' "
                        "actions (dart_drake/rl/ensemble.py; same family and planner)")
    p.add_argument("--family", default=None, help="default: the checkpoint's family")
    p.add_argument("--split", choices=("seen", "unseen", "both"), default="both",
                   help="instance split(s) to evaluate (default both)")
    p.add_argument("--instances", nargs="*", default=None,
                   help="evaluate exactly these instance ids instead of the split(s)")
    p.add_argument("--episodes-per-instance", type=int, default=None,
                   help="episodes per instance (default 20, the paper's protocol; 1 with "
                        "--test)")
    p.add_argument("--seed", type=int, default=None, help="default: the config's eval_seed")
    p.add_argument("--out", default=None,
                   help="evaluation JSON listing every episode (instance, seed, success, steps)")
    p.add_argument("--device", choices=("cpu", "cuda"), default="cpu", help="torch device")
    p.add_argument("--in-diagram", action="store_true",
                   help="run the policy inside the env diagram (systems/policy_system.py)")
    p.add_argument("--record", default=None, metavar="OUT.html",
                   help="also write a Meshcat replay of the first evaluated episode")
    p.add_argument("--record-actions", type=int, default=0, metavar="N",
                   help="list each episode's first N actions in the JSON")
    p.add_argument("--workers", type=int, default=1,
                   help="evaluate the instances in N processes (same seeds, same records; "
                        "default 1: in this process)")
    p.add_argument("--sigma", type=float, default=None,
                   help="σ of the actor's reverse chain (default: the checkpoint's "
                        "deploy_sigma, the paper's 0; 1 = the exploration noise); "
                        "seeded either way")
    p.add_argument("--action-exec", type=int, default=None, metavar="N",
                   help="a policy with action chunks (dart.action_horizon > 1): execute N "
                        "actions of each chunk before sampling the next (1..horizon; "
                        "default: the checkpoint's dart.action_exec)")
    p.add_argument("--temporal-decay", type=float, default=None, metavar="K",
                   help="a policy with action chunks: temporal ensembling (sample a chunk "
                        "every step, execute the mean of the last horizon chunks' actions "
                        "for the step, weight exp(-K·i), i = 0 for the oldest; ACT uses "
                        "0.01). Default: the checkpoint's dart.temporal_decay (none)")
    p.add_argument("--no-progress", action="store_true",
                   help="no tqdm bar; print one line per episode instead (for logs)")
    p.add_argument("--test", action="store_true",
                   help="smoke run: an untrained agent, one instance, one short episode")
    args = p.parse_args(argv)
    if args.episodes_per_instance is None:
        args.episodes_per_instance = 1 if args.test else 20
    if args.episodes_per_instance < 1:
        p.error(f"--episodes-per-instance must be >= 1, got {args.episodes_per_instance}")
    if args.workers < 1:
        p.error(f"--workers must be >= 1, got {args.workers}")
    if args.sigma is not None and not args.sigma >= 0:
        p.error(f"--sigma must be >= 0, got {args.sigma}")
    if args.test:
        config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
        config.env.horizon = 5
        tmp = Path(tempfile.mkdtemp(prefix="dart_eval_"))
        args.out = args.out or str(tmp / "eval.json")
        args.checkpoint = [str(save_untrained(config, tmp / "untrained.pt"))]
        args.instances = args.instances or [
            replace(config.env, split=s, instances=[]).instance_ids()[0]
            for s in ("seen", "unseen")]
    elif args.checkpoint is None:
        p.error("--checkpoint is required (or --test)")
    try:
        agent, config_ck = load_policy(args.checkpoint, args.device)
    except (ValueError, OSError) as e:
        p.error(str(e))
    set_eval_sigma(agent, args.sigma)
    try:
        set_eval_exec(agent, args.action_exec, args.temporal_decay)
    except ValueError as e:
        p.error(f"{'--action-exec' if args.temporal_decay is None else '--temporal-decay'}"
                f": {e}")
    config = config if args.test else config_ck
    planner = load_planner(args.checkpoint[0])
    checkpoint = args.checkpoint[0] if len(args.checkpoint) == 1 else args.checkpoint
    if args.family and args.family != config.env.family:
        config.env.family = args.family
        config.env.__post_init__()
    seed = config.eval_seed if args.seed is None else args.seed
    splits = ("seen", "unseen") if args.split == "both" else (args.split,)
    report = {"checkpoint": checkpoint, "family": config.env.family, "seed": seed,
              "episodes_per_instance": args.episodes_per_instance,
              "sigma": agent.config.deploy_sigma,
              "action_horizon": int(getattr(agent.config, "action_horizon", 1)),
              "action_exec": action_exec(agent), "temporal_decay": temporal_decay(agent),
              "in_diagram": bool(args.in_diagram), "planner": planner is not None,
              "command": " ".join(["python", "scripts/evaluate.py", *(argv or sys.argv[1:])]),
              "splits": {}}
    provider = None if planner is None else planner.mpo_provider(config.env.num_points)
    chosen = {}
    for split in splits:
        ids = [i for i in (args.instances or []) if f"/{split}/" in i]
        if args.instances and not ids:
            continue
        chosen[split] = ids or replace(config.env, split=split, instances=[]).instance_ids()
    total = args.episodes_per_instance * sum(len(v) for v in chosen.values())
    bar = None if args.no_progress else tqdm(total=total, unit="episode")
    wins = [0]

    def progress(episodes: list[dict]) -> None:
        for e in episodes:
            wins[0] += e["success"]
            line = (f"{e['instance']} seed {e['seed']}: "
                    f"{'success' if e['success'] else 'fail'} ({e['steps']} steps)")
            if bar is None:
                print(line, flush=True)
            else:
                bar.update(1)
                bar.set_postfix(success=f"{wins[0]}/{bar.n}")
    if args.workers > 1:
        results = evaluate_parallel(checkpoint, config.env, chosen,
                                    args.episodes_per_instance, seed, args.workers,
                                    args.device, args.in_diagram, args.record_actions,
                                    progress, args.sigma, args.action_exec,
                                    args.temporal_decay)
    else:
        results = {split: evaluate_policy(
            agent, config.env, split, args.episodes_per_instance, seed, instances=ids,
            mpo_provider=provider, in_diagram=args.in_diagram,
            record_actions=args.record_actions, progress=lambda e: progress([e]))
            for split, ids in chosen.items()}
    if bar is not None:
        bar.close()
    report["splits"] = results
    print(success_table(results))
    if args.record:
        first = next(e for r in report["splits"].values() for e in r["episodes"])
        report["replay"] = {"html": args.record, **record_replay(
            agent, config.env, first, args.record, provider, args.in_diagram)}
        print(f"wrote the Meshcat replay of {first['instance']} seed {first['seed']} "
              f"to {args.record}")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
