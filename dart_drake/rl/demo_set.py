"""The oracle's demonstrations in the learner's arrays: :class:`DemoSet` (a
:class:`~dart_drake.rl.buffer.ReplayBuffer` of the demo transitions with each one's
episode and discounted return, and per episode its instance, object cloud and DGT) and
:func:`load_demos`, which reads ``scripts/collect_demos.py`` directories (the oracle's
demos, then DAgger rounds) and checks that their stored form fits the run.
``rl/bootstrap.py`` trains on them.
"""

from __future__ import annotations

import numpy as np

from dart_drake.rl.buffer import ReplayBuffer
from dart_drake.rl.planner import ObjectCloud


class DemoSet:
    """The demonstrations as a :class:`ReplayBuffer` (``buffer``) plus, per transition,
    its episode and discounted return, and per episode its instance, object cloud and
    DGT. Build with :meth:`from_arrays` or :func:`load_demos`."""

    def __init__(self, buffer: ReplayBuffer, episode: np.ndarray, returns: np.ndarray,
                 episodes: list[dict]) -> None:
        self.buffer, self.episode, self.returns, self.episodes = (buffer, episode, returns,
                                                                  episodes)
        ok = np.array([ep.get("success", True) for ep in episodes], bool)
        # rows of successful episodes: their G_t is exact (they terminate); a failed
        # DAgger episode's return is cut at the horizon, so it only feeds BC and TD
        self.mc_rows = np.flatnonzero(ok[np.asarray(episode[: len(buffer)], int)]) \
            if len(ok) else np.zeros(0, int)
        #: per row, the row index of its episode's last transition (chunk_labels)
        self.episode_last = episode_last_rows(np.asarray(episode[: len(buffer)]))

    def __len__(self) -> int:
        return len(self.buffer)

    @property
    def env_steps(self) -> int:
        """Env steps of the kept episodes (the failed ones' are in the manifest)."""
        return len(self.buffer)

    @classmethod
    def from_arrays(cls, specs: dict, act_dim: int, obs: dict, next_obs: dict,
                    actions: np.ndarray, rewards: np.ndarray, terminated: np.ndarray,
                    episode: np.ndarray, gamma: float, episodes: list[dict],
                    labels: np.ndarray | None = None) -> DemoSet:
        """Transitions in episode order (``episode`` (T,) non-decreasing ids 0..E−1);
        ``episodes[e]``: {"instance", "cloud" (ObjectCloud | None), "dgt" (3,) | None}.
        ``actions`` are the executed ones (the critic's); ``labels`` the oracle's (the
        denoiser's targets, the buffer's ``policy_actions``), default the same."""
        n = len(actions)
        if n == 0:
            raise ValueError("no demonstration transitions (every oracle episode failed?)")
        if np.abs(actions).max() > 1.0 + 1e-6:
            raise ValueError("demo actions must lie in [-1, 1]")
        buf = ReplayBuffer(n, specs, act_dim, max_gib=64.0)
        buf.add(obs, actions, rewards, next_obs, terminated)
        if labels is not None:
            if np.abs(labels).max() > 1.0 + 1e-6:
                raise ValueError("demo labels must lie in [-1, 1]")
            buf.policy_actions[:n] = labels
        return cls(buf, np.asarray(episode), discounted_returns(rewards, episode, gamma),
                   episodes)

    def sample(self, n: int, rng: np.random.Generator) -> dict:
        return self.buffer.sample(n, rng)

    def chunk_labels(self, index: np.ndarray, horizon: int) -> np.ndarray:
        """The denoiser's labels of action chunks (``DartConfig.action_horizon``): for
        each row of ``index``, the labels (``policy_actions``) of it and the next
        ``horizon`` − 1 rows of its episode, the episode's last label repeated past its
        end; (len(index), horizon · act_dim)."""
        index = np.asarray(index, int)
        rows = np.minimum(index[:, None] + np.arange(int(horizon)),
                          self.episode_last[index][:, None])
        return self.buffer.policy_actions[rows].reshape(len(index), -1)


def episode_last_rows(episode: np.ndarray) -> np.ndarray:
    """Per row of an episode-ordered id array, the index of its episode's last row."""
    episode = np.asarray(episode)
    if not len(episode):
        return np.zeros(0, int)
    starts = np.r_[True, episode[1:] != episode[:-1]]
    last = np.r_[np.flatnonzero(starts)[1:] - 1, len(episode) - 1]
    return last[np.cumsum(starts) - 1]


def discounted_returns(rewards: np.ndarray, episode: np.ndarray, gamma: float) -> np.ndarray:
    """G_t = r_t + γ G_{t+1} within each episode (the last transition: G = r)."""
    rewards, episode = np.asarray(rewards, np.float64), np.asarray(episode)
    out = np.zeros(len(rewards))
    g = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        if t == len(rewards) - 1 or episode[t + 1] != episode[t]:
            g = 0.0
        g = rewards[t] + gamma * g
        out[t] = g
    return out.astype(np.float32)


def load_demos(path: str | list[str], specs: dict, act_dim: int, gamma: float,
               expect: dict | None = None) -> tuple[DemoSet, dict]:
    """The :class:`DemoSet` and manifest of a ``scripts/collect_demos.py`` directory, or
    of several (a list: the oracle demos, then DAgger rounds; the manifest returned is
    the first one's, with ``"dagger"``: the others'). ``expect``
    (``demos.demo_settings`` of the run) must match every manifest's stored-form
    settings (family, encoder): features of another PointNet would be meaningless. The
    first directory's expert must be ``expect["expert"]``; the others' that or
    ``expect["dagger_expert"]`` when given (``bootstrap.dagger_expert``)."""
    from dart_drake.rl.demos import load_shards

    paths = [path] if isinstance(path, str) else list(path)
    if not paths:
        raise ValueError("load_demos needs at least one demo directory")
    loaded = [load_shards(p) for p in paths]
    for i, (p, (manifest, _)) in enumerate(zip(paths, loaded, strict=True)):
        _check_manifest(p, manifest, expect, dagger=i > 0)
    shards = [sh for _, part in loaded for sh in part]
    manifest = {**loaded[0][0], "dagger": [m for m, _ in loaded[1:]]}
    if not shards:
        raise ValueError(f"demos {paths[0]}: no stored episode")
    return _demo_set(paths[0], shards, specs, act_dim, gamma), manifest


def _check_manifest(path: str, manifest: dict, expect: dict | None, dagger: bool = False
                    ) -> None:
    if expect is not None:
        got = manifest["settings"]
        for key in ("family", "encoder"):
            if got[key] != expect[key]:
                raise ValueError(f"demos {path}: {key} {got[key]!r} differs from the run's "
                                 f"{expect[key]!r}; collect them with this config")
        # demos and DAgger labels of the other expert would mix two control laws
        # unless the run names a second expert for its DAgger rounds
        got_expert = manifest.get("expert", got.get("expert", "oracle"))
        allowed = [expect.get("expert", "oracle")]
        if dagger and expect.get("dagger_expert"):
            allowed.append(expect["dagger_expert"])
        if got_expert not in allowed:
            raise ValueError(f"demos {path}: labelled by the {got_expert!r} expert, the run's "
                             f"bootstrap.demo_expert is {allowed[0]!r}"
                             + (f" (its dagger_expert {allowed[1]!r})" if len(allowed) > 1
                                else " (bootstrap.dagger_expert admits another for the "
                                     "DAgger rounds)"))
        # the stored rewards feed the critic's warm start: they must be the run's
        if got["env"].get("reward") != expect["env"]["reward"]:
            raise ValueError(f"demos {path}: reward {got['env'].get('reward')!r} differs from "
                             f"the run's {expect['env']['reward']!r}; collect them with "
                             "this config")


def _demo_set(path: str, shards: list[dict], specs: dict, act_dim: int, gamma: float
              ) -> DemoSet:
    parts: dict[str, list] = {}
    episodes, offset = [], 0
    for sh in shards:
        for key in [f"obs.{k}" for k in specs] + [f"next_obs.{k}" for k in specs]:
            if key not in sh:
                raise ValueError(f"demos {path}: shard {sh['instance']} has no {key!r} "
                                 f"(stored with another encoder?)")
        for key in (*[f"obs.{k}" for k in specs], *[f"next_obs.{k}" for k in specs],
                    "actions", "rewards", "terminated"):
            parts.setdefault(key, []).append(sh[key])
        parts.setdefault("labels", []).append(sh.get("labels", sh["actions"]))
        parts.setdefault("episode", []).append(sh["episode"] + offset)
        for e in range(len(sh["ep.seed"])):
            cloud = (ObjectCloud(sh["ep.points"][e], sh["ep.part"][e], sh["ep.candidates"][e])
                     if sh["ep.has_cloud"][e] else None)
            success = bool(sh["ep.success"][e]) if "ep.success" in sh else True
            touched = bool(sh["ep.contacts"][e])
            episodes.append({"instance": sh["instance"], "seed": int(sh["ep.seed"][e]),
                             "cloud": cloud, "success": success,
                             "dgt": sh["ep.dgt"][e] if touched else None,
                             "dgt_part": sh["ep.dgt_part"][e] if touched and
                             "ep.dgt_part" in sh else None,
                             "has_dgt_part": "ep.dgt_part" in sh})
        offset += len(sh["ep.seed"])
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    demos = DemoSet.from_arrays(
        specs, act_dim, {k: cat[f"obs.{k}"] for k in specs},
        {k: cat[f"next_obs.{k}"] for k in specs}, cat["actions"], cat["rewards"],
        cat["terminated"], cat["episode"], gamma, episodes, cat["labels"])
    return demos


__all__ = ["DemoSet", "discounted_returns", "load_demos"]
