"""Episodes of the scripted oracle, through the env's one episode path.

Every oracle episode steps a :class:`dart_drake.envs.DartEnv` (``build_env_diagram``):
``run_env_episode(env, instance_id, seed)`` resets the env with the instance at the
seeded pose ``episode_pose(instance_id, seed)`` and steps ``oracle.act`` until the env
ends the episode. ``run_episode(instance_id, seed)`` is the fast backend: the same env
with ``perception=False`` (no point cloud, no observation, nothing rendered), so its
episodes are bit-identical to the full env's. The oracle reads the simulation through
``env.privileged()`` (``dart_drake.envs.privileged``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform

from dart_drake.models.objects.poses import sample_object_pose
from dart_drake.models.objects.registry import parse_instance_id

HORIZON = 250


def episode_pose(instance_id: str, seed: int) -> RigidTransform:
    """The object pose of episode ``seed``: ``sample_object_pose(category, default_rng(seed))``."""
    category, _, _ = parse_instance_id(instance_id)
    return sample_object_pose(category, np.random.default_rng(seed))


def make_episode_env(instance_id: str, perception: bool = False, horizon: int = HORIZON,
                     meshcat: Meshcat | None = None):
    """A ``DartEnv`` of the instance's family holding only that instance."""
    from dart_drake.envs import make_env

    family, _, _ = parse_instance_id(instance_id)
    return make_env(family, instances=[instance_id], perception=perception, horizon=horizon,
                    meshcat=meshcat)


@dataclass
class EpisodeResult:
    """Outcome of one oracle episode (JSON-ready through ``asdict``)."""

    instance_id: str
    seed: int
    success: bool
    steps: int
    success_step: int | None
    final_progress: float
    max_progress: float
    interventions: int
    wall_s: float
    phases: list[tuple[int, str]] = field(default_factory=list)
    failure: str | None = None
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)


def run_episode(instance_id: str, seed: int, horizon: int = HORIZON,
                meshcat: Meshcat | None = None, oracle_factory: Callable | None = None,
                on_step: Callable[[object, object, dict], None] | None = None
                ) -> EpisodeResult:
    """One oracle episode on the fast backend (the env without perception; see the module
    docstring). ``meshcat`` records the episode there (``PublishRecording`` at the end);
    ``oracle_factory`` and ``on_step`` as in :func:`run_env_episode`."""
    env = make_episode_env(instance_id, perception=False, horizon=horizon, meshcat=meshcat)
    try:
        visualizer = None
        if meshcat is not None:
            env.reset(seed=int(seed), options={"instance_id": instance_id})
            visualizer = env.current.station.visualizer
            visualizer.StartRecording()
        result = run_env_episode(env, instance_id, seed, on_step, oracle_factory)
        if visualizer is not None:
            visualizer.StopRecording()
            visualizer.PublishRecording()
        return result
    finally:
        env.close()


def run_env_episode(env, instance_id: str, seed: int,
                    on_step: Callable[[object, object, dict], None] | None = None,
                    oracle_factory: Callable | None = None) -> EpisodeResult:
    """One oracle episode through the Gymnasium env (``dart_drake.envs.DartEnv`` of the
    instance's family): ``env.reset(seed=seed)`` with the instance and the seeded pose
    :func:`episode_pose`, then ``env.step(oracle.act(...))`` until the env ends the
    episode (success or LTL termination, a solver failure, or the horizon).

    ``oracle_factory(privileged) -> policy`` (default :func:`make_oracle`) gives the
    policy (``reset(plant_context)``, ``act(plant_context) -> (26,)``, ``phase``,
    ``episode_info()``); ``on_step(env, oracle, info)`` is called after every step with
    the step's ``info``. ``extra`` holds the episode's env return and the env's own
    success flag."""
    from dart_drake.oracle.controller import make_oracle

    wall = time.perf_counter()
    _, info = env.reset(seed=int(seed), options={"instance_id": instance_id,
                                                 "object_pose": episode_pose(instance_id, seed)})
    view = env.unwrapped.privileged()
    oracle = (oracle_factory or make_oracle)(view)
    ctx, task = view.plant_context, view.task
    oracle.reset(ctx)
    phases: list[tuple[int, str]] = []
    success_step, best, ret, steps = None, 0.0, 0.0, 0
    info = {}
    for k in range(env.unwrapped.config.horizon):
        action = oracle.act(ctx)
        if not phases or phases[-1][1] != oracle.phase:
            phases.append((k, oracle.phase))
        _, reward, terminated, truncated, info = env.step(action)
        steps, ret = k + 1, ret + reward
        if on_step is not None:
            on_step(env, oracle, info)
        if "failure" in info:
            break
        best = max(best, float(info["progress"]))
        if success_step is None and info["task_success"]:
            success_step = k + 1
        if terminated or truncated:
            break
    return EpisodeResult(
        instance_id=instance_id, seed=int(seed), success=success_step is not None,
        steps=steps, success_step=success_step, final_progress=float(task.progress(ctx)),
        max_progress=best, interventions=int(info.get("safety_interventions", 0)),
        wall_s=round(time.perf_counter() - wall, 3), phases=phases,
        failure=info.get("failure"),
        extra={**getattr(oracle, "episode_info", lambda: {})(),
               "env_return": round(float(ret), 4),
               "env_is_success": bool(info.get("is_success", False))})
