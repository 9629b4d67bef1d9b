"""Collection (Algorithm 1, lines 4-11) over any vector env with gymnasium's same-step
autoreset: act with σ = 1 from the stored form, step, put the true o' back
(``final_obs``), store, and count finished episodes. The DartEnv workers of
``make_rollout_workers`` and the toy task of ``rl/toy.py`` both run through it."""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from dart_drake.rl.buffer import ReplayBuffer, final_infos, next_observations


@dataclass
class EpisodeStats:
    """Rolling statistics of finished training episodes (window of ``window``)."""

    window: int = 100
    successes: deque = field(default_factory=deque)
    returns: deque = field(default_factory=deque)
    lengths: deque = field(default_factory=deque)
    episodes: int = 0

    def add(self, success: bool, ret: float, length: int) -> None:
        for q, v in ((self.successes, float(success)), (self.returns, ret),
                     (self.lengths, length)):
            q.append(v)
            while len(q) > self.window:
                q.popleft()
        self.episodes += 1

    def metrics(self) -> dict[str, float]:
        if not self.successes:
            return {}
        out = {"rollout/success_rate": float(np.mean(self.successes)),
               "rollout/ep_return": float(np.mean(self.returns)),
               "rollout/ep_length": float(np.mean(self.lengths)),
               "rollout/episodes": float(self.episodes)}
        won = [n for n, ok in zip(self.lengths, self.successes, strict=True) if ok]
        if won:
            out["rollout/success_steps"] = float(np.mean(won))
        return out


class Collector:
    """Steps ``env`` with ``agent`` and fills ``buffer`` (see module docstring)."""

    def __init__(self, env, agent, buffer: ReplayBuffer, seed: int,
                 stats: EpisodeStats | None = None) -> None:
        self.env, self.agent, self.buffer = env, agent, buffer
        self.stats = stats or EpisodeStats()
        obs, infos = env.reset(seed=seed)
        self.reset_obs, self.reset_infos = obs, infos  # the first episodes' first frame
        self.stored = agent.encoder.compact(obs)
        n = env.num_envs
        self.ep_return = np.zeros(n)
        self.ep_length = np.zeros(n, int)
        self.env_steps = 0
        self.env_time = 0.0

    def step(self, random_actions: np.random.Generator | None = None) -> dict:
        """One vector step; ``random_actions`` = uniform actions (warm-up)."""
        return self.finish(self.begin(random_actions))

    def begin(self, random_actions: np.random.Generator | None = None) -> np.ndarray:
        """Choose the actions and, when the env can (AsyncVectorEnv), start stepping:
        the caller may update the learner before :meth:`finish`."""
        if random_actions is not None:
            actions = random_actions.uniform(-1.0, 1.0, (self.env.num_envs,
                                                         self.buffer.act_dim))
        else:
            actions = self.agent.act_stored(self.stored)
        actions = actions.astype(np.float32)
        self._t0 = time.perf_counter()
        if hasattr(self.env, "step_async"):
            self.env.step_async(actions)
        return actions

    def finish(self, actions: np.ndarray) -> dict:
        """Wait for the step started by :meth:`begin` and store its transitions; returns
        {"finished": [per ended episode], "obs", "infos", "done"} (the raw batch)."""
        if hasattr(self.env, "step_wait"):
            obs, rewards, term, trunc, infos = self.env.step_wait()
        else:
            obs, rewards, term, trunc, infos = self.env.step(actions)
        self.env_time += time.perf_counter() - self._t0
        done = np.asarray(term, bool) | np.asarray(trunc, bool)
        enc = self.agent.encoder
        stored_next = enc.compact(obs)
        if done.any():
            true_next = next_observations(obs, infos, done)
            fixed = enc.compact({k: v[done] for k, v in true_next.items()})
            target = {k: v.copy() for k, v in stored_next.items()}
            for k in target:
                target[k][done] = fixed[k]
        else:
            target = stored_next
        self.buffer.add(self.stored, actions, rewards, target, term)
        self.ep_return += rewards
        self.ep_length += 1
        finished = []
        for i, info in enumerate(final_infos(infos, done)):
            if not done[i]:
                continue
            ok = bool(info.get("is_success", False)) if info else False
            self.stats.add(ok, float(self.ep_return[i]), int(self.ep_length[i]))
            finished.append({"env": i, "success": ok, "return": float(self.ep_return[i]),
                             "length": int(self.ep_length[i]), "info": info})
            self.ep_return[i], self.ep_length[i] = 0.0, 0
        self.stored = stored_next
        self.env_steps += self.env.num_envs
        return {"finished": finished, "obs": obs, "infos": infos, "done": done}
