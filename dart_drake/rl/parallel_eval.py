"""Evaluation over worker processes: the instances of each split are spread over ``N``
processes (spawned; each loads the checkpoint once), every instance's episodes run in one
process with the seeds of :mod:`dart_drake.rl.evaluation`, so the records are the same as
a serial :func:`~dart_drake.rl.evaluation.evaluate_policy` and only their wall time
differs. Results come back in the split's order.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from dart_drake.envs.config import EnvConfig

_WORKER: dict = {}


def _init(checkpoint: str | tuple[str, ...], device: str, threads: int,
          sigma: float | None, action_exec: int | None = None,
          decay: float | None = None) -> None:
    import torch

    from dart_drake.rl.ensemble import load_policy
    from dart_drake.rl.evaluation import set_eval_exec, set_eval_sigma
    from dart_drake.rl.loop import load_planner

    torch.set_num_threads(threads)
    agent, config = load_policy(checkpoint, device)
    set_eval_sigma(agent, sigma)
    set_eval_exec(agent, action_exec, decay)
    planner = load_planner(checkpoint if isinstance(checkpoint, str) else checkpoint[0])
    _WORKER.update(agent=agent, provider=None if planner is None
                   else planner.mpo_provider(config.env.num_points))


def _run(task: tuple) -> tuple[int, dict]:
    from dart_drake.rl.evaluation import evaluate_policy

    order, env_config, split, iid, episodes, seed, in_diagram, record_actions = task
    res = evaluate_policy(_WORKER["agent"], env_config, split, episodes, seed,
                          instances=[iid], mpo_provider=_WORKER["provider"],
                          in_diagram=in_diagram, record_actions=record_actions)
    return order, res


def evaluate_parallel(checkpoint: str | Sequence[str], env_config: EnvConfig,
                      splits: dict[str, list[str]],
                      episodes_per_instance: int, seed: int, workers: int,
                      device: str = "cpu", in_diagram: bool = False,
                      record_actions: int = 0,
                      progress: Callable[[list[dict]], None] | None = None,
                      sigma: float | None = None,
                      action_exec: int | None = None,
                      temporal_decay: float | None = None) -> dict[str, dict]:
    """``splits``: split → instance ids. Returns split → the dict
    :func:`~dart_drake.rl.evaluation.evaluate_policy` returns. ``checkpoint``: one path,
    or several for their ensemble (:func:`dart_drake.rl.ensemble.load_policy`).
    ``progress(episodes)`` is called with each finished instance's episodes; ``sigma``,
    ``action_exec``, ``temporal_decay``: as
    :func:`~dart_drake.rl.evaluation.set_eval_sigma` and
    :func:`~dart_drake.rl.evaluation.set_eval_exec`."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be a positive int, got {workers!r}")
    tasks = [(n, replace(env_config, split=split), split, iid, episodes_per_instance, seed,
              in_diagram, record_actions)
             for n, (split, iid) in enumerate((s, i) for s, ids in splits.items()
                                              for i in ids)]
    out: dict[int, dict] = {}
    threads = max(1, (os.cpu_count() or 1) // workers)
    ckpt = (str(checkpoint) if isinstance(checkpoint, (str, os.PathLike))
            else tuple(map(str, checkpoint)))
    ctx = mp.get_context("spawn")
    with ctx.Pool(min(workers, max(len(tasks), 1)), initializer=_init,
                  initargs=(ckpt, device, threads, sigma, action_exec,
                                    temporal_decay)) as pool:
        for order, res in pool.imap_unordered(_run, tasks):
            out[order] = res
            if progress is not None:
                progress(res["episodes"])
    results = {}
    for split in splits:
        parts = [out[n] for n, t in enumerate(tasks) if t[2] == split]
        episodes = [e for r in parts for e in r["episodes"]]
        per = {iid: rate for r in parts for iid, rate in r["per_instance"].items()}
        results[split] = {"split": split, "success_rate": float(np.mean(
            [e["success"] for e in episodes])) if episodes else 0.0,
            "per_instance": per, "episodes": episodes}
    return results
