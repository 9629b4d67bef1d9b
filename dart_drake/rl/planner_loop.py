"""The contact planner inside Algorithm 1 (line 15): what the training loop does with it.

:class:`PlannerTracker` holds the per-env bookkeeping of the running episodes of a
vector env with gymnasium's same-step autoreset:

* at each episode's first observation (the reset's, or the autoreset observation of a
  step that ended the previous episode) it computes the planner's object cloud
  (``ContactPlanner.object_cloud_from_observation``, the cloud the workers' MPO hook
  plans from) and notes the instance;
* at every step it adds the step info's ``functional_contact_count`` and
  ``functional_contact_sum_B`` (``DartEnv``: the end-effector's contacts on the
  functional part, robot base frame; ``functional_contact_sum_B0`` with the planner's
  ``dgt_frame="part"``: the contacts moved with the part to its first-frame pose); for
  an env that ended its episode this step they come from ``final_info`` (the ended
  episode's last step), the first observation and instance of the next episode from
  the step itself;
* when an episode ends it calls ``ContactPlanner.record_episode`` with the episode's
  DGT (Σ sum / Σ count, passed as one point: the planner's DGT is the mean of the points
  it gets) and the success, then :meth:`maybe_update` runs ``ContactPlanner.maybe_update``
  and, after an update, ships the new weights to the workers (``push``: the caller's
  ``env.call("set_mpo_provider", provider)``; running episodes keep their MPO).

Metrics ``planner/...``: ``mpo_error`` (mean distance, m, of the current MPO to the DGT
of the episodes recorded since the last :meth:`metrics` call that had contacts),
``episodes``, ``episodes_with_contacts``, ``rolling_success``, ``num_examples``,
``updated``, ``num_updates``, and after an update ``cp_loss``, ``cp_loss_first``,
``example_mpo_error`` (the planner's sr-weighted error over its examples).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from dart_drake.rl.buffer import _info_row, final_infos
from dart_drake.rl.planner import DGT_SUM_KEYS, ContactPlanner, ObjectCloud


class PlannerTracker:
    """Per-env episode records for the contact planner (see the module docstring)."""

    def __init__(self, planner: ContactPlanner, num_envs: int, num_camera_points: int,
                 push: Callable[[object], None] | None = None) -> None:
        if isinstance(num_envs, bool) or int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
        self.planner = planner
        self.num_envs = int(num_envs)
        self.num_camera_points = int(num_camera_points)
        self.push = push
        self._cloud: list[ObjectCloud | None] = [None] * self.num_envs
        self._instance: list[str | None] = [None] * self.num_envs
        self._sum = np.zeros((self.num_envs, 3))
        self._count = np.zeros(self.num_envs, int)
        self._errors: list[float] = []
        self.episodes = 0
        self.episodes_with_contacts = 0

    def provider(self):
        """The workers' MPO hook with the planner's current weights."""
        return self.planner.mpo_provider(self.num_camera_points)

    def attach(self) -> None:
        """Ship the current weights to the workers (``push``)."""
        if self.push is not None:
            self.push(self.provider())

    # ---- episodes --------------------------------------------------------------------
    def start(self, obs: dict, infos: dict, rows=None) -> None:
        """Begin the episodes of ``rows`` (default all) from the batched ``obs``/``infos``
        (a reset, or the autoreset rows of a step)."""
        rows = range(self.num_envs) if rows is None else rows
        for i in rows:
            row = {k: np.asarray(v)[i] for k, v in obs.items()}
            self._cloud[i] = self.planner.object_cloud_from_observation(
                row, self.num_camera_points)
            self._instance[i] = str(_info_row(infos, i).get("instance_id"))
            self._sum[i], self._count[i] = 0.0, 0

    def _add(self, i: int, info: dict | None) -> None:
        if not info:
            return
        n = int(info.get("functional_contact_count", 0))
        if n:
            key = DGT_SUM_KEYS[self.planner.config.dgt_frame]
            self._sum[i] += np.asarray(info[key], float).reshape(3)
            self._count[i] += n

    def observe(self, obs: dict, infos: dict, done: np.ndarray) -> int:
        """Account one vector step; returns the number of episodes recorded."""
        done = np.asarray(done, bool)
        finals = final_infos(infos, done)
        ended = []
        for i in range(self.num_envs):
            if done[i]:
                info = finals[i] or {}
                self._add(i, info)
                self._record(i, bool(info.get("is_success", False)))
                ended.append(i)
            else:
                self._add(i, _info_row(infos, i))
        if ended:
            self.start(obs, infos, ended)
        return len(ended)

    def _record(self, i: int, success: bool) -> None:
        instance = self._instance[i]
        if instance is None:
            raise RuntimeError(f"env {i} ended an episode that start() never began")
        pts = (self._sum[i] / self._count[i]).reshape(1, 3) if self._count[i] else \
            np.zeros((0, 3))
        err = self.planner.record_episode(instance, self._cloud[i], pts, success)
        self.episodes += 1
        self.episodes_with_contacts += int(self._count[i] > 0)
        if err is not None:
            self._errors.append(err)

    # ---- learning --------------------------------------------------------------------
    def maybe_update(self) -> dict[str, float]:
        """``ContactPlanner.maybe_update``; after an update, the new weights are pushed."""
        raw = self.planner.maybe_update()
        out = {k: v for k, v in raw.items() if v is not None}
        if "planner/mpo_error" in out:
            out["planner/example_mpo_error"] = out.pop("planner/mpo_error")
        if raw.get("planner/updated"):
            self.attach()
        return out

    def metrics(self) -> dict[str, float]:
        """The ``planner/...`` row since the last call (see the module docstring)."""
        out = {"planner/episodes": float(self.episodes),
               "planner/episodes_with_contacts": float(self.episodes_with_contacts),
               "planner/rolling_success": self.planner.rolling_success_rate,
               "planner/num_updates": float(self.planner.num_updates)}
        if self._errors:
            out["planner/mpo_error"] = float(np.mean(self._errors))
            self._errors = []
        return out

    # ---- checkpoints -----------------------------------------------------------------
    def state_dict(self) -> dict:
        """The planner's state and the counters (running episodes restart on resume)."""
        return {"planner": self.planner.state_dict(), "episodes": self.episodes,
                "episodes_with_contacts": self.episodes_with_contacts}

    def load_state_dict(self, state: dict) -> None:
        self.planner.load_state_dict(state["planner"])
        self.episodes = int(state["episodes"])
        self.episodes_with_contacts = int(state["episodes_with_contacts"])


__all__ = ["PlannerTracker"]
