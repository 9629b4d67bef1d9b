"""Evaluate a trained DART checkpoint on DartEnv (σ = 0, fixed seeds), per instance
and per split; the JSON lists every episode (instance, seed, success, steps).

Examples:
  python scripts/evaluate.py --checkpoint runs/laptop/checkpoints/last.pt --split both \\
      --episodes-per-instance 20 --out results/train/dart_laptop/eval.json
  python scripts/evaluate.py --checkpoint C --instances laptop/seen/000 --seed 7
  python scripts/evaluate.py --test      # an untrained agent, 1 instance, 1 short episode
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
from dart_drake.rl.evaluation import evaluate_policy
from dart_drake.rl.loop import build_agent, load_agent


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--checkpoint", default=None)
    p.add_argument("--family", default=None, help="default: the checkpoint's family")
    p.add_argument("--split", choices=("seen", "unseen", "both"), default="both")
    p.add_argument("--instances", nargs="*", default=None)
    p.add_argument("--episodes-per-instance", type=int, default=20)
    p.add_argument("--seed", type=int, default=None, help="default: the config's eval_seed")
    p.add_argument("--out", default=None)
    p.add_argument("--device", choices=("cpu", "cuda"), default="cpu")
    p.add_argument("--test", action="store_true")
    args = p.parse_args(argv)
    if args.test:
        config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
        config.env.horizon = 5
        agent = build_agent(config)
        args.episodes_per_instance, max_instances = 1, 1
        args.out = args.out or str(Path(tempfile.mkdtemp(prefix="dart_eval_")) / "eval.json")
    elif args.checkpoint is None:
        p.error("--checkpoint is required (or --test)")
    else:
        agent, config = load_agent(args.checkpoint, args.device)
        max_instances = 0
    if args.family and args.family != config.env.family:
        config.env.family = args.family
        config.env.__post_init__()
    seed = config.eval_seed if args.seed is None else args.seed
    splits = ("seen", "unseen") if args.split == "both" else (args.split,)
    report = {"checkpoint": args.checkpoint, "family": config.env.family, "seed": seed,
              "episodes_per_instance": args.episodes_per_instance, "sigma": 0.0,
              "command": " ".join(["python", "scripts/evaluate.py", *(argv or sys.argv[1:])]),
              "splits": {}}
    for split in splits:
        ids = [i for i in (args.instances or []) if f"/{split}/" in i] or None
        if args.instances and ids is None:
            continue
        res = evaluate_policy(agent, config.env, split, args.episodes_per_instance, seed,
                              instances=ids, max_instances=max_instances,
                              progress=lambda e: print(
                                  f"{e['instance']} seed {e['seed']}: "
                                  f"{'success' if e['success'] else 'fail'} "
                                  f"({e['steps']} steps)", flush=True))
        report["splits"][split] = res
        for iid, rate in res["per_instance"].items():
            print(f"  {iid}: {rate:.2f}")
        print(f"{split}: success {res['success_rate']:.3f} over {len(res['episodes'])} "
              "episodes")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
