"""Evaluation of the scripted oracle: many episodes, per-family/split success rates,
the JSON record and the Markdown report (``results/oracle.md``).

Episode ``k`` of an instance uses seed ``seed + k``: the object pose is
``sample_object_pose(category, default_rng(seed + k))`` (the same in both backends),
and the env is reset with that seed.

Backends: ``env`` steps ``dart_drake.envs.DartEnv`` (full observation pipeline);
``station`` the same env with ``perception=False`` (no point cloud, nothing rendered:
faster, and its episodes are bit-identical to the ``env`` backend's).
"""

from __future__ import annotations

import dataclasses
import statistics
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from dart_drake.models.objects.registry import (
    SPLITS,
    categories,
    list_instances,
    parse_instance_id,
)
from dart_drake.oracle.episode import EpisodeResult, run_env_episode

BACKENDS = ("env", "station")


@dataclass(frozen=True)
class EvalConfig:
    """What to evaluate: families × splits × instances × ``episodes`` seeds, or, when
    ``instance_ids`` is given, exactly those instances (any split or index; families,
    splits and max_instances are then ignored) × ``episodes`` seeds."""

    families: tuple[str, ...] = dataclasses.field(default_factory=categories)
    splits: tuple[str, ...] = ("seen",)
    episodes: int = 20
    seed: int = 0
    backend: str = "env"
    max_instances: int | None = None
    instance_ids: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for iid in self.instance_ids:
            parse_instance_id(iid)  # ValueError naming the bad id
        for f in self.families:
            if f not in categories():
                raise ValueError(f"families: {f!r} is not one of {list(categories())}")
        for s in self.splits:
            if s not in SPLITS:
                raise ValueError(f"splits: {s!r} is not one of {list(SPLITS)}")
        if self.episodes < 1:
            raise ValueError(f"episodes must be >= 1, got {self.episodes}")
        if self.seed < 0:
            raise ValueError(f"seed must be >= 0, got {self.seed}")
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {list(BACKENDS)}, got {self.backend!r}")
        if self.max_instances is not None and self.max_instances < 1:
            raise ValueError(f"max_instances must be >= 1 or None, got {self.max_instances}")

    def instances(self, family: str, split: str) -> list[str]:
        ids = list_instances(family, split)
        return ids if self.max_instances is None else ids[:self.max_instances]

    def jobs(self) -> list[tuple[str, str, str, int]]:
        """(family, split, instance, seed) of every episode, in evaluation order."""
        if self.instance_ids:
            return [(*parse_instance_id(i)[:2], i, self.seed + k) for i in self.instance_ids
                    for k in range(self.episodes)]
        return [(f, s, i, self.seed + k) for f in self.families for s in self.splits
                for i in self.instances(f, s) for k in range(self.episodes)]


def evaluate(config: EvalConfig,
             on_episode: Callable[[str, str, EpisodeResult], None] | None = None
             ) -> list[dict]:
    """Run every episode of ``config``; returns one JSON-ready record per episode
    (``EpisodeResult.to_dict()`` plus ``family`` and ``split``)."""
    records: list[dict] = []
    env, env_key = None, None
    for family, split, instance_id, seed in config.jobs():
        key = family if config.instance_ids else (family, split)
        if env_key != key:
            from dart_drake.envs import make_env

            if env is not None:
                env.close()
            ids = [i for i in config.instance_ids if parse_instance_id(i)[0] == family]
            where = dict(instances=ids) if ids else dict(split=split)
            env = make_env(family, perception=config.backend == "env", **where)
            env_key = key
        result = run_env_episode(env, instance_id, seed)
        records.append({"family": family, "split": split, **result.to_dict()})
        if on_episode is not None:
            on_episode(family, split, result)
    if env is not None:
        env.close()
    return records


def summarize(records: Iterable[dict]) -> dict[str, dict[str, dict]]:
    """``{family: {split: {episodes, successes, success_rate, instances, per_instance,
    mean_success_step, mean_wall_s, failures}}}``."""
    out: dict[str, dict[str, dict]] = {}
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in records:
        groups.setdefault((r["family"], r["split"]), []).append(r)
    for (family, split), rs in groups.items():
        per_instance: dict[str, list[int]] = {}
        for r in rs:
            per_instance.setdefault(r["instance_id"], []).append(int(r["success"]))
        steps = [r["success_step"] for r in rs if r["success"]]
        n_ok = sum(int(r["success"]) for r in rs)
        out.setdefault(family, {})[split] = {
            "episodes": len(rs), "successes": n_ok, "success_rate": round(n_ok / len(rs), 4),
            "instances": len(per_instance),
            "per_instance": {i: round(sum(v) / len(v), 3) for i, v in per_instance.items()},
            "mean_success_step": round(statistics.fmean(steps), 1) if steps else None,
            "mean_wall_s": round(statistics.fmean(r["wall_s"] for r in rs), 3),
            "failures": sum(1 for r in rs if r.get("failure")),
        }
    return out


def markdown_table(summary: dict[str, dict[str, dict]]) -> str:
    """The per-family/split success table of ``summary`` (Markdown)."""
    lines = ["| family | split | instances | episodes | success rate | worst instance | "
             "mean steps to success | mean episode wall time (s) | solver failures |",
             "|---|---|---|---|---|---|---|---|---|"]
    for family in sorted(summary):
        for split in SPLITS:
            s = summary[family].get(split)
            if s is None:
                continue
            worst = min(s["per_instance"].items(), key=lambda kv: (kv[1], kv[0]))
            lines.append(f"| {family} | {split} | {s['instances']} | {s['episodes']} | "
                         f"**{s['success_rate']:.3f}** ({s['successes']}/{s['episodes']}) | "
                         f"{worst[0]} ({worst[1]:.2f}) | {s['mean_success_step']} | "
                         f"{s['mean_wall_s']:.2f} | {s['failures']} |")
    return "\n".join(lines)


_DETERMINISTIC_FIELDS = ("success", "steps", "success_step", "final_progress", "failure")
_SHARD_META_FIELDS = ("episodes_per_instance", "seeds", "horizon_control_steps", "backend")


def merge_shards(shards: list[dict], names: list[str] | None = None) -> tuple[list[dict], dict]:
    """Merge evaluation JSONs (``{"meta", "episodes"}``, e.g. runs of disjoint families in
    parallel processes, or a stopped run plus its continuation) into one record list.

    An episode is keyed by ``(instance_id, seed)``. The env is deterministic, so an episode
    present in two shards must agree on :data:`_DETERMINISTIC_FIELDS`; a disagreement
    raises ``ValueError`` naming the episode and both shards. Shards must share
    :data:`_SHARD_META_FIELDS`. Returns the records (first occurrence kept, in shard order)
    and a meta dict listing every shard's command and commit plus the duplicate count.
    """
    if not shards:
        raise ValueError("merge_shards: no shards given")
    names = names or [f"shard {i}" for i in range(len(shards))]
    ref = shards[0]["meta"]
    for name, shard in zip(names, shards, strict=True):
        for field in _SHARD_META_FIELDS:
            if shard["meta"].get(field) != ref.get(field):
                raise ValueError(f"merge: {name} has {field}={shard['meta'].get(field)!r}, "
                                 f"{names[0]} has {ref.get(field)!r}")
    seen: dict[tuple[str, int], tuple[str, dict]] = {}
    records: list[dict] = []
    duplicates = 0
    for name, shard in zip(names, shards, strict=True):
        for r in shard["episodes"]:
            key = (r["instance_id"], int(r["seed"]))
            if key in seen:
                first_name, first = seen[key]
                diff = [f for f in _DETERMINISTIC_FIELDS if first.get(f) != r.get(f)]
                if diff:
                    raise ValueError(
                        f"merge: episode {key[0]} seed {key[1]} differs between {first_name} "
                        f"and {name} in {diff}: "
                        f"{[first.get(f) for f in diff]} vs {[r.get(f) for f in diff]}")
                duplicates += 1
                continue
            seen[key] = (name, r)
            records.append(r)
    meta = {field: ref.get(field) for field in _SHARD_META_FIELDS}
    meta["shards"] = [{"file": name, "command": s["meta"].get("command"),
                       "git_commit": s["meta"].get("git_commit"), "date": s["meta"].get("date"),
                       "episodes": len(s["episodes"])}
                      for name, s in zip(names, shards, strict=True)]
    meta["duplicate_episodes_checked_identical"] = duplicates
    return records, meta


def missing_episodes(records: Iterable[dict], families: Iterable[str], splits: Iterable[str],
                     episodes: int, seed: int = 0) -> list[tuple[str, int]]:
    """The ``(instance_id, seed)`` pairs of the full evaluation that ``records`` lacks."""
    have = {(r["instance_id"], int(r["seed"])) for r in records}
    config = EvalConfig(families=tuple(families), splits=tuple(splits), episodes=episodes,
                        seed=seed)
    return [(i, s) for _, _, i, s in config.jobs() if (i, s) not in have]
