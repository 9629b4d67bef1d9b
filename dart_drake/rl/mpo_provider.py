"""``PlannerMpoProvider``: the contact planner as the env's MPO hook
(``DartEnv.set_mpo_provider``), computed once per episode at its first frame.

Use in a training loop (vectorised workers, ``make_rollout_workers``)::

    planner = ContactPlanner(PlannerConfig())
    envs.call("set_mpo_provider", planner.mpo_provider(env_config.num_points))
    # per env: at its episode's first observation (reset, or the autoreset obs)
    cloud = planner.object_cloud_from_observation(first_obs, env_config.num_points)
    # per step: contacts += [FunctionalContacts(task, X_WBase).points(plant_context)]
    # (dart_drake.tasks.contacts; from the env's info once it exposes them)
    # at the episode's end (same-step autoreset: final_info):
    err = planner.record_episode(instance_id, cloud, np.concatenate(contacts), success)
    metrics = planner.maybe_update()
    if metrics["planner/updated"]:   # ship the new weights; running episodes keep their MPO
        envs.call("set_mpo_provider", planner.mpo_provider(env_config.num_points))
"""

from __future__ import annotations

import numpy as np

from dart_drake.rl.planner import ContactPlanner
from dart_drake.rl.planner_config import PlannerConfig


class PlannerMpoProvider:
    """``provider(obs, info) -> MPO | None`` for ``DartEnv.set_mpo_provider``.

    The env calls it after the reset (``info`` without ``"step"``) and after every step;
    it runs the planner on the first frame of each episode and returns that MPO for the
    rest of the episode (it also replans when ``info``'s instance/episode seed change
    without a reset call reaching it). Attached in the middle of an episode (new weights
    pushed to the workers after a planner update), it keeps that episode's MPO, which
    the env passes in ``obs["mpo"]`` (zeros = none), and plans from the next reset on.
    Pickling keeps only the config and the weights: each worker process builds its own
    planner on first use.
    """

    def __init__(self, config: PlannerConfig, net_state: dict,
                 num_camera_points: int = 512) -> None:
        if isinstance(num_camera_points, bool) or int(num_camera_points) < 1:
            raise ValueError(f"num_camera_points must be a positive int, "
                             f"got {num_camera_points!r}")
        self.config = config
        self.net_state = {k: v.detach().cpu().clone() for k, v in net_state.items()}
        self.num_camera_points = int(num_camera_points)
        self._planner: ContactPlanner | None = None
        self._key: tuple | None = None
        self._mpo: np.ndarray | None = None
        self.num_plans = 0

    def __getstate__(self) -> dict:
        return {"config": self.config, "net_state": self.net_state,
                "num_camera_points": self.num_camera_points}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["config"], state["net_state"], state["num_camera_points"])

    def __call__(self, obs: dict, info: dict) -> np.ndarray | None:
        key = (info.get("instance_id"), info.get("episode_seed"))
        first = "step" not in info or int(info["step"]) == 0
        if not first and self._key is None:  # attached mid-episode: keep the episode's MPO
            held = np.asarray(obs.get("mpo", np.zeros(3)), float).reshape(3)
            self._mpo, self._key = (held.copy() if np.any(held != 0) else None), key
        elif first or key != self._key:
            if self._planner is None:
                self._planner = ContactPlanner(self.config)
                self._planner.net.load_state_dict(self.net_state)
            cloud = self._planner.object_cloud_from_observation(obs, self.num_camera_points)
            self._mpo = None if cloud is None else self._planner.mpo_of(cloud)
            self._key = key
            self.num_plans += 1
        return None if self._mpo is None else self._mpo.copy()


__all__ = ["PlannerMpoProvider"]
