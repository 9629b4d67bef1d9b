"""Collect PRIVILEGED oracle demonstrations for oracle-bootstrapped DART (dart_bootstrap).

The scripted oracle (it reads the simulator's state) drives DartEnv; the successful
episodes are stored in the learner's format (the encoder's stored form of every
observation, the oracle's 26-D actions, rewards, flags, LTL tokens, the MPO, each
episode's first-frame object cloud and DGT contact point); failed episodes are counted.
One shard per instance under OUT/shards (a rerun skips finished shards), and
OUT/manifest.json (commit, seeds, instances, success rate, counts). See
dart_drake/rl/demos.py.

Examples:
  python scripts/collect_demos.py --family laptop --split seen --episodes-per-instance 10 \\
      --seed 0 --out runs/demos/laptop --workers 2
  python scripts/collect_demos.py --config configs/dart_bootstrap/laptop.yaml --workers 2
      # (episodes, noise and OUT from the config's bootstrap section)
  python scripts/collect_demos.py --config configs/dart_bootstrap/laptop.yaml --seed 100 \
      --episodes-per-instance 5 --policy RUN/checkpoints/bc_policy.pt --oracle-share 0.3 \
      --action-noise 0 --out runs/demos/laptop_dagger1 --workers 2
      # a DAgger round: the policy drives, the oracle labels, every episode is kept
  python scripts/collect_demos.py --test    # 1 instance, 1 episode, into a temp dir
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from dart_drake.rl.config import TrainConfig, load_train_config
from dart_drake.rl.demos import EXPERTS, collect_instance, done_record, write_manifest

BOOTSTRAP_CONFIGS = Path(__file__).resolve().parents[1] / "configs" / "dart_bootstrap"


def resolve_config(args) -> TrainConfig:
    """--config, else configs/dart_bootstrap/<family>.yaml when it exists, else the
    TrainConfig defaults with the family; --family/--split override the env's."""
    path = args.config
    if path is None and args.family and (BOOTSTRAP_CONFIGS / f"{args.family}.yaml").exists():
        path = str(BOOTSTRAP_CONFIGS / f"{args.family}.yaml")
    config = load_train_config(filename=path) if path else TrainConfig()
    if args.family:
        config.env.family = args.family
    config.env.split = args.split
    config.env.instances = []
    config.env.__post_init__()
    return config


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--family", default=None,
                   help="object family (default: the --config's env.family)")
    p.add_argument("--split", choices=("seen", "unseen"), default="seen",
                   help="instances to collect on (default seen: the training split)")
    p.add_argument("--episodes-per-instance", type=int, default=None,
                   help="oracle episodes per instance, seeds SEED..SEED+N-1 (default: the "
                        "config's bootstrap.demo_episodes_per_instance, 10 without one)")
    p.add_argument("--seed", type=int, default=0,
                   help="first episode seed (default 0; training uses its own seeds)")
    p.add_argument("--out", default=None, help="output directory (manifest.json, shards/; "
                   "default: the config's bootstrap.demos)")
    p.add_argument("--workers", type=int, default=1,
                   help="parallel worker processes, one instance at a time each (default 1)")
    p.add_argument("--config", default=None,
                   help="TrainConfig YAML whose env/encoder/planner the demos are stored "
                        "with (default configs/dart_bootstrap/<family>.yaml)")
    p.add_argument("--action-noise", type=float, default=None,
                   help="std of Gaussian noise added to the EXECUTED actions (DART-style "
                        "disturbance injection; the oracle's clean actions are the labels; "
                        "default: the config's bootstrap.demo_action_noise, 0 without one)")
    p.add_argument("--policy", default=None, metavar="CKPT",
                   help="DAgger: this policy (a checkpoint or export with its planner) "
                        "drives at σ = 0 while the oracle labels the states it reaches; "
                        "every episode is kept (needs --out)")
    p.add_argument("--oracle-share", type=float, default=0.0,
                   help="with --policy: probability per step that the oracle's own action "
                        "is executed instead (default 0)")
    p.add_argument("--expert", choices=EXPERTS, default=None,
                   help="who acts and labels (default: the config's bootstrap.demo_expert, "
                        "oracle without one): oracle (the phase-machine oracle) or "
                        "feedback (the state-feedback expert, dart_drake/oracle/feedback.py: "
                        "its labels depend on the state alone, what DAgger needs; single-"
                        "stroke families only)")
    p.add_argument("--max-instances", type=int, default=0,
                   help="only the split's first N instances (0 = all)")
    p.add_argument("--no-progress", action="store_true", help="no tqdm bar (for logs)")
    p.add_argument("--test", action="store_true",
                   help="smoke run: laptop, 1 instance, 1 episode, into a temp dir")
    args = p.parse_args(argv)
    if args.test:
        args.family = args.family or "laptop"
        args.episodes_per_instance, args.max_instances = 1, 1
        args.out = args.out or tempfile.mkdtemp(prefix="dart_demos_")
    if args.family is None and args.config is None:
        p.error("--family or --config is required")
    config = resolve_config(args)
    if args.episodes_per_instance is None:
        args.episodes_per_instance = config.bootstrap.demo_episodes_per_instance
    if args.action_noise is None:
        args.action_noise = config.bootstrap.demo_action_noise
    if args.expert is None:
        args.expert = config.bootstrap.demo_expert
    if args.policy is not None:
        if args.out is None:
            p.error("--policy needs --out (a directory of its own, not the oracle demos')")
        if not Path(args.policy).is_file():
            p.error(f"--policy {args.policy}: no such checkpoint")
    if not 0.0 <= args.oracle_share <= 1.0:
        p.error(f"--oracle-share must be in [0, 1], got {args.oracle_share}")
    if args.out is None:
        args.out = config.bootstrap.demos or None
    if args.out is None:
        p.error("--out is required (or --test, or a config with bootstrap.demos)")
    if args.episodes_per_instance < 1 or args.workers < 1 or args.seed < 0 \
            or not args.action_noise >= 0:
        p.error("--episodes-per-instance and --workers must be >= 1, --seed and "
                "--action-noise >= 0")
    ids = config.env.instance_ids()
    if args.max_instances:
        ids = ids[:args.max_instances]
    seeds = list(range(args.seed, args.seed + args.episodes_per_instance))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    records = {i: done_record(out, i) for i in ids}
    records = {i: r for i, r in records.items() if r is not None and r["seeds"] == seeds
               and r.get("action_noise", 0.0) == args.action_noise
               and r.get("policy") == args.policy
               and r.get("oracle_share", 0.0) == args.oracle_share
               and r.get("expert", "oracle") == args.expert}
    todo = [i for i in ids if i not in records]
    print(f"{config.env.family}/{config.env.split}: {len(ids)} instances x {len(seeds)} "
          f"episodes; {len(records)} shards done, {len(todo)} to collect "
          f"(privileged oracle demonstrations)", flush=True)
    bar = None
    if not args.no_progress:
        from tqdm import tqdm

        bar = tqdm(total=len(ids), initial=len(records), unit="instance")
    if args.workers == 1:
        for iid in todo:
            records[iid] = collect_instance(config, iid, seeds, out, args.action_noise,
                                            args.policy, args.oracle_share, args.expert)
            if bar is not None:
                bar.update(1)
                bar.set_postfix(last=f"{records[iid]['successes']}/{len(seeds)}")
    else:
        with ProcessPoolExecutor(args.workers,
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(collect_instance, config, iid, seeds, out,
                                   args.action_noise, args.policy, args.oracle_share,
                                   args.expert): iid
                       for iid in todo}
            for fut in as_completed(futures):
                records[futures[fut]] = fut.result()
                if bar is not None:
                    bar.update(1)
    if bar is not None:
        bar.close()
    from dart_drake.rl.loop import git_commit

    command = " ".join(["python", "scripts/collect_demos.py", *(argv or sys.argv[1:])])
    manifest = write_manifest(out, config, [records[i] for i in ids], args.seed,
                              args.episodes_per_instance, git_commit(), command)
    print(json.dumps({"out": str(out), **{k: manifest[k] for k in (
        "episodes", "successful_episodes", "success_rate", "transitions",
        "oracle_env_steps", "clipped_action_entries", "collect_wall_s")}}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
