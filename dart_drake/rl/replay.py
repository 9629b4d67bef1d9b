"""A Meshcat replay (static HTML) of one evaluated policy episode, framed on the robot and
the object (``scripts/evaluate.py --record``)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from dart_drake.envs.config import EnvConfig
from dart_drake.envs.dart_env import DartEnv
from dart_drake.envs.meshcat_view import frame_robot_and_object
from dart_drake.rl.evaluation import policy_factory, run_episode, seeded_actor


def record_replay(agent, env_config: EnvConfig, episode: dict, out: str | Path,
                  mpo_provider=None, in_diagram: bool = False) -> dict:
    """Re-run ``episode`` (a record of ``evaluate_policy``: its split, instance and seed)
    with Meshcat recording, frame the camera on the robot and the object, and write
    ``meshcat.StaticHtml()`` to ``out``. Returns the replayed episode's record (same
    seeds and σ = 0: the same episode as the evaluation's) and the camera framing."""
    from pydrake.geometry import Meshcat

    meshcat = Meshcat()
    split = episode.get("split") or episode["instance"].split("/")[1]
    cfg = replace(env_config, split=split, instances=[episode["instance"]])
    env = DartEnv(config=cfg, meshcat=meshcat, mpo_provider=mpo_provider,
                  policy_factory=policy_factory(agent) if in_diagram else None)
    seed = int(episode["seed"])
    try:
        env.reset(seed=seed, options={"instance_id": episode["instance"]})  # builds it
        position, target = frame_robot_and_object(meshcat, env.privileged())
        visualizer = env.current.station.visualizer
        visualizer.StartRecording()
        record = run_episode(env, None if in_diagram else seeded_actor(agent, seed),
                             episode["instance"], seed)
        visualizer.StopRecording()
        visualizer.PublishRecording()
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(meshcat.StaticHtml())
    finally:
        env.close()
    return {"episode": record, "camera_position": [float(x) for x in position],
            "camera_target": [float(x) for x in target]}


__all__ = ["record_replay"]
