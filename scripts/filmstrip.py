"""Contact sheets of a policy's episodes: colour frames at evenly spaced control steps
above each episode's progress, reward stage and functional contacts
(dart_drake/eval/filmstrip.py). One PNG per episode, and filmstrip.json with each
episode's record and per-step trace.

Examples:
  python scripts/filmstrip.py --checkpoint results/train/dart_bootstrap_laptop/policy.pt \\
      --eval results/train/dart_bootstrap_laptop/eval.json --failed 3 --out out/laptop
  python scripts/filmstrip.py --checkpoint C --instance laptop/seen/000 --seed 1000000000
  python scripts/filmstrip.py --test      # an untrained agent, one short episode

With --eval the episodes (each instance's first failure, then each one's second, …) are
re-run with the evaluation's seeds and σ; each replay is checked against the JSON's
record (success, steps, highest progress) and a mismatch is reported (printed and in
filmstrip.json), never hidden. The last line counts what the failed replays did (got
near the handle, touched the part, moved it, went away again).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

from dart_drake.eval.filmstrip import (
    VIEWS,
    contact_sheet,
    frame_steps,
    outline,
    render_frames,
    trace_episode,
)
from dart_drake.families import get_family
from dart_drake.rl.config import DEFAULT_TRAIN_CONFIG, load_train_config
from dart_drake.rl.evaluation import set_eval_sigma
from dart_drake.rl.loop import load_agent, load_planner, save_untrained

CHECKED = ("success", "steps", "max_progress")


def spread(episodes: list[dict], n: int) -> list[dict]:
    """``n`` of ``episodes`` spread over their instances: each instance's first (in the
    list's order), then each one's second, and so on."""
    per: dict[str, list[dict]] = {}
    for e in episodes:
        per.setdefault(e["instance"], []).append(e)
    rounds = max((len(v) for v in per.values()), default=0)
    return [v[k] for k in range(rounds) for v in per.values() if k < len(v)][:n]


def pick_episodes(report: dict, failed: int, succeeded: int, split: str) -> list[dict]:
    """``failed`` failed and ``succeeded`` successful episodes of an evaluation JSON
    (scripts/evaluate.py) from ``split`` (or both), spread over the instances
    (:func:`spread`)."""
    episodes = [e for name, r in report.get("splits", {}).items()
                if split in ("both", name) for e in r.get("episodes", [])]
    if not episodes:
        raise ValueError(f"the evaluation JSON lists no episodes of split {split!r}")
    return (spread([e for e in episodes if not e["success"]], failed)
            + spread([e for e in episodes if e["success"]], succeeded))


def replay_mismatch(record: dict, replay: dict) -> dict:
    """{field: [evaluation's, replay's]} where the replay differs from the record."""
    out = {}
    for k in CHECKED:
        if k not in record:
            continue
        a, b = record[k], replay[k]
        same = abs(float(a) - float(b)) < 1e-6 if k == "max_progress" else a == b
        if not same:
            out[k] = [a, b]
    return out


def tally(episodes: list[dict]) -> dict:
    """Counts over the replayed failed episodes (their records and :func:`outline`s)."""
    failed = [e for e in episodes if not e["success"]]
    return {"failed": len(failed),
            "got_near": sum(e["outline"]["got_near"] for e in failed),
            "touched_the_part": sum(e["outline"]["first_contact_step"] is not None
                                    for e in failed),
            "moved_the_part": sum(e["max_progress"] > 0.05 for e in failed),
            "left_after_getting_near": sum(e["outline"]["left"] for e in failed)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--checkpoint", default=None,
                   help="a checkpoint or exported policy (.pt) written by train.py")
    p.add_argument("--instance", default=None,
                   help="one episode of this instance id (with --seed)")
    p.add_argument("--seed", type=int, default=None,
                   help="its episode seed (evaluation seeds are 10^9 + 1000*i + k)")
    p.add_argument("--eval", default=None, metavar="EVAL.json",
                   help="take the episodes from this evaluation JSON (scripts/evaluate.py)")
    p.add_argument("--failed", type=int, default=3,
                   help="with --eval: N failed episodes, spread over the instances (default 3)")
    p.add_argument("--succeeded", type=int, default=0,
                   help="with --eval: also N successful episodes, spread likewise (default 0)")
    p.add_argument("--split", choices=("seen", "unseen", "both"), default="both",
                   help="with --eval: which split's episodes (default both)")
    p.add_argument("--frames", type=int, default=8,
                   help="frames per episode, evenly spaced from the reset to the end "
                        "(default 8)")
    p.add_argument("--view", choices=VIEWS, default="object",
                   help="object: close on the object (default); scene: the robot's base, "
                        "palm and the object, as the Meshcat replay frames them")
    p.add_argument("--width", type=int, default=320, help="frame width in pixels")
    p.add_argument("--height", type=int, default=240, help="frame height in pixels")
    p.add_argument("--sigma", type=float, default=None,
                   help="σ of the reverse chain (default: the checkpoint's deploy_sigma; "
                        "with --eval: the JSON's sigma)")
    p.add_argument("--out", default="out/filmstrip",
                   help="directory for the PNGs and filmstrip.json (default out/filmstrip)")
    p.add_argument("--test", action="store_true",
                   help="smoke run: an untrained agent, one instance, a 5-step episode")
    args = p.parse_args(argv)
    for name in ("failed", "succeeded"):
        if getattr(args, name) < 0:
            p.error(f"--{name} must be >= 0, got {getattr(args, name)}")
    if args.frames < 2:
        p.error(f"--frames must be >= 2, got {args.frames}")
    if args.width <= 0 or args.height <= 0:
        p.error(f"--width and --height must be positive, got {args.width}x{args.height}")
    config = None
    if args.test:
        config = load_train_config(filename=str(DEFAULT_TRAIN_CONFIG))
        config.env.horizon = 5
        tmp = Path(tempfile.mkdtemp(prefix="dart_filmstrip_"))
        args.checkpoint = str(save_untrained(config, tmp / "untrained.pt"))
        args.instance = args.instance or replace(config.env, split="seen",
                                                 instances=[]).instance_ids()[0]
        args.seed = 0 if args.seed is None else args.seed
        args.frames = min(args.frames, 3)
    if args.checkpoint is None:
        p.error("--checkpoint is required (or --test)")
    if (args.eval is None) == (args.instance is None):
        p.error("give either --eval EVAL.json or --instance ID --seed S")
    if args.instance is not None and args.seed is None:
        p.error("--instance needs --seed")
    agent, config_ck = load_agent(args.checkpoint)
    config = config or config_ck
    planner = load_planner(args.checkpoint)
    provider = None if planner is None else planner.mpo_provider(config.env.num_points)
    if args.eval:
        report = json.loads(Path(args.eval).read_text())
        episodes = pick_episodes(report, args.failed, args.succeeded, args.split)
        sigma = report.get("sigma") if args.sigma is None else args.sigma
    else:
        episodes = [{"instance": args.instance, "seed": args.seed}]
        sigma = args.sigma
    set_eval_sigma(agent, sigma)
    near = get_family(config.env.family).reward.stage_distance
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary = {"checkpoint": args.checkpoint, "eval": args.eval,
               "sigma": agent.config.deploy_sigma,
               "command": " ".join(["python", "scripts/filmstrip.py",
                                    *(argv if argv is not None else sys.argv[1:])]),
               "episodes": []}
    for e in episodes:
        trace = trace_episode(agent, config.env, e["instance"], int(e["seed"]), provider,
                              args.view)
        steps = frame_steps(len(trace.positions) - 1, args.frames)
        frames = render_frames(trace.scenario, [trace.positions[t] for t in steps],
                               trace.eye, trace.target, args.width, args.height)
        r = trace.record
        title = (f"{r['instance']} seed {r['seed']}: "
                 f"{'success' if r['success'] else 'fail'} in {r['steps']} steps, "
                 f"highest progress {r['max_progress']:.2f}, stage {r['max_stage']} "
                 f"({r['instruction']})")
        png = contact_sheet(trace, steps, frames, title,
                            out / f"{r['instance'].replace('/', '_')}_{r['seed']}.png")
        mismatch = replay_mismatch(e, r)
        summary["episodes"].append({"png": png.name, "frame_steps": steps,
                                    "replay_mismatch": mismatch,
                                    "outline": outline(trace, near), **trace.summary()})
        print(f"{title} -> {png}")
        if mismatch:
            print(f"  WARNING: the replay differs from the evaluation's record: {mismatch}")
    summary["failed_episodes"] = tally(summary["episodes"])
    print("failed episodes replayed:", json.dumps(summary["failed_episodes"]))
    (out / "filmstrip.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(f"wrote {out / 'filmstrip.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
