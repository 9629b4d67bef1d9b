"""Checkpoint selection on validation seeds (``scripts/select_policy.py``).

A ``dart_bootstrap`` run ends with two policies: BC alone (``checkpoints/bc_policy.pt``,
before the online phase) and the online phase's last one (``checkpoints/last.pt``). Which
is better is measured on the *training* split (seen instances) with validation episode
seeds from :data:`VALIDATION_SEED` (2·10⁹), disjoint from the training seeds (small
integers) and from the evaluation seeds (10⁹ + …, ``TrainConfig.eval_seed``). The unseen
instances and the evaluation seeds play no part in the choice, so the evaluation table of
the selected policy stays a held-out number. This is model selection, not learning: a
result that reports it says so.
"""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from dart_drake.envs.config import EnvConfig

VALIDATION_SEED = 2_000_000_000
SELECTED = "selected"


def choose(rates: dict[str, tuple[int, int]]) -> str:
    """``rates``: candidate → (successes, episodes), in the caller's order. The highest
    success rate wins; a tie goes to the candidate listed last (by default the online
    phase's policy, the method's own output)."""
    if not rates:
        raise ValueError("choose: no candidates")
    for name, (wins, n) in rates.items():
        if n < 1 or not 0 <= wins <= n:
            raise ValueError(f"candidate {name!r}: {wins} successes of {n} episodes")
    best = None
    for name, (wins, n) in rates.items():
        if best is None or wins / n >= rates[best][0] / rates[best][1]:
            best = name
    return best


def evaluate_checkpoint(checkpoint: str | Path, env_config: EnvConfig, split: str,
                        episodes_per_instance: int, seed: int, workers: int = 1,
                        progress: Callable[[list[dict]], None] | None = None) -> dict:
    """``evaluate_policy``'s dict for ``checkpoint`` on the instances of ``split`` that
    ``env_config.instances`` names (all of the split when it names none), σ = 0, in
    ``workers`` processes when > 1 (the same records either way)."""
    from dart_drake.rl.evaluation import evaluate_policy
    from dart_drake.rl.loop import load_agent, load_planner
    from dart_drake.rl.parallel_eval import evaluate_parallel

    env = replace(env_config, split=split, instances=[])
    ids = [i for i in env_config.instances if f"/{split}/" in i] or env.instance_ids()
    if workers > 1:
        return evaluate_parallel(str(checkpoint), env, {split: ids}, episodes_per_instance,
                                 seed, workers, progress=progress)[split]
    agent, config = load_agent(checkpoint)
    planner = load_planner(checkpoint)
    provider = None if planner is None else planner.mpo_provider(config.env.num_points)
    return evaluate_policy(agent, env, split, episodes_per_instance, seed, instances=ids,
                           mpo_provider=provider,
                           progress=None if progress is None else lambda e: progress([e]))


def select_run(run: str | Path, candidates: list[str], env_config: EnvConfig,
               episodes_per_instance: int, seed: int = VALIDATION_SEED, workers: int = 1,
               progress: Callable[[str, list[dict]], None] | None = None) -> dict:
    """Evaluate ``RUN/checkpoints/<name>.pt`` for each candidate on the seen split with
    validation seeds, copy the winner to ``RUN/checkpoints/selected.pt`` and write
    ``RUN/selection.json`` (every candidate's episodes, rates, the choice); returns it."""
    run = Path(run)
    if seed < VALIDATION_SEED:
        raise ValueError(f"validation seeds start at {VALIDATION_SEED}, got seed {seed}: "
                         "lower seeds are training or evaluation seeds")
    if len(set(candidates)) != len(candidates) or SELECTED in candidates:
        raise ValueError(f"candidates must be distinct names other than {SELECTED!r}, got "
                         f"{candidates}")
    paths = {c: run / "checkpoints" / f"{c}.pt" for c in candidates}
    missing = [str(p) for p in paths.values() if not p.is_file()]
    if missing:
        raise FileNotFoundError(f"no checkpoint {', '.join(missing)}")
    results, rates, t0 = {}, {}, time.perf_counter()
    for name, path in paths.items():
        res = evaluate_checkpoint(path, env_config, "seen", episodes_per_instance, seed,
                                  workers, None if progress is None
                                  else (lambda eps, n=name: progress(n, eps)))
        wins = sum(int(e["success"]) for e in res["episodes"])
        rates[name] = (wins, len(res["episodes"]))
        results[name] = {"checkpoint": str(path), "successes": wins,
                         "episodes": len(res["episodes"]),
                         "success_rate": wins / len(res["episodes"]),
                         "per_instance": res["per_instance"], "records": res["episodes"]}
    chosen = choose(rates)
    shutil.copyfile(paths[chosen], run / "checkpoints" / f"{SELECTED}.pt")
    from dart_drake.rl.loop import git_commit

    report = {"selected": chosen, "commit": git_commit(), "split": "seen", "seed": int(seed),
              "episodes_per_instance": int(episodes_per_instance),
              "rule": "highest seen-split success on validation seeds; ties to the last "
                      "candidate", "wall_s": time.perf_counter() - t0,
              "candidates": results,
              "note": "model selection on validation seeds (training instances, seeds "
                      "disjoint from training and evaluation)"}
    (run / "selection.json").write_text(json.dumps(report, indent=1) + "\n")
    return report
