"""Episodes of the scripted oracle: station + CommandSystem closed by a policy object.

``EpisodeLoop`` wires ``build_station(scenario)`` and a ``CommandSystem`` into one
diagram whose only free input is the CommandSystem's ``actions`` port (exported as
``actions``); each control step the caller fixes that port to the policy's action
and the simulator advances one control period (ZOH actions, 0.04 s). This is the
same station + command interface the Gymnasium env steps; the camera output is
never evaluated, so nothing is rendered.

``run_episode(instance_id, seed)`` builds one episode — the object at
``sample_object_pose(category, default_rng(seed))``, the oracle of its family — and
returns an ``EpisodeResult``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np
from pydrake.common.schema import Rotation, Transform
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from dart_drake.families import get_family
from dart_drake.families.view import HOME_PALM_HEIGHT
from dart_drake.models.objects.poses import sample_object_pose
from dart_drake.models.objects.registry import parse_instance_id
from dart_drake.models.robot import PALM_CENTER_P, arm_q_for_palm_height
from dart_drake.systems.command import CONTROL_PERIOD, CommandSystem
from dart_drake.systems.scenario import Scenario
from dart_drake.systems.station import Station, build_station
from dart_drake.tasks import make_task

HORIZON = 250


def episode_pose(instance_id: str, seed: int) -> RigidTransform:
    """The object pose of episode ``seed``: ``sample_object_pose(category, default_rng(seed))``."""
    category, _, _ = parse_instance_id(instance_id)
    return sample_object_pose(category, np.random.default_rng(seed))


def episode_scenario(instance_id: str, seed: int) -> Scenario:
    """The Scenario of one episode: the instance at its seeded random pose, the robot
    at the environment's start pose for the family (``FamilyView.start_palm_height``:
    the home pose, raised for the tall toilet and trashcan)."""
    category, _, _ = parse_instance_id(instance_id)
    X_WO = episode_pose(instance_id, seed)
    pose = Transform()
    pose.translation = X_WO.translation()
    pose.rotation = Rotation(X_WO.rotation())
    scenario = Scenario(object_instance=instance_id, object_pose=pose, random_seed=int(seed))
    height = get_family(category).view.start_palm_height
    if abs(height - HOME_PALM_HEIGHT) > 1e-9:
        scenario.arm_q0 = list(arm_q_for_palm_height(height))
    return scenario


class EpisodeLoop:
    """Station + CommandSystem with the ``actions`` input exported and held per step.

    Attributes: ``station``, ``task`` (``make_task`` with the palm centre as the palm
    point), ``command``, ``diagram``, ``simulator``, ``plant_context`` (the plant's
    context in the simulator's root context).
    """

    def __init__(self, scenario: Scenario, meshcat: Meshcat | None = None) -> None:
        self.station: Station = build_station(scenario, meshcat)
        st = self.station
        builder = DiagramBuilder()
        station_sys = builder.AddNamedSystem("station", st.diagram)
        self.command = builder.AddNamedSystem("command", CommandSystem(st.plant, st.robot))
        builder.Connect(station_sys.GetOutputPort("plant_state"),
                        self.command.GetInputPort("plant_state"))
        for name in ("arm.desired_state", "hand.desired_state"):
            builder.Connect(self.command.GetOutputPort(name), station_sys.GetInputPort(name))
        builder.ExportInput(self.command.GetInputPort("actions"), "actions")
        self.diagram = builder.Build()
        self.simulator = Simulator(self.diagram)
        self._actions = self.diagram.GetInputPort("actions")
        root = self.simulator.get_mutable_context()
        self._actions.FixValue(root, np.zeros(26))
        self.plant_context = st.plant.GetMyContextFromRoot(root)
        self.task = make_task(st.plant, st.obj, st.robot.palm_body, st.robot.hand.finger_bodies,
                              st.robot.arm_bodies, PALM_CENTER_P)
        self.simulator.Initialize()
        self.steps = 0

    @property
    def time(self) -> float:
        return self.simulator.get_context().get_time()

    def step(self, action: np.ndarray) -> None:
        """Hold ``action`` for one control period."""
        self._actions.FixValue(self.simulator.get_mutable_context(), np.asarray(action, float))
        self.steps += 1
        self.simulator.AdvanceTo(self.steps * CONTROL_PERIOD)

    def interventions(self) -> int:
        ctx = self.command.GetMyContextFromRoot(self.simulator.get_context())
        return int(self.command.GetOutputPort("safety_interventions").Eval(ctx)[0])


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
                stop_on_success: bool = True, meshcat: Meshcat | None = None,
                oracle_factory: Callable | None = None,
                on_step: Callable[[EpisodeLoop, object], None] | None = None) -> EpisodeResult:
    """One oracle episode on ``instance_id`` with the pose seeded by ``seed``.

    ``oracle_factory(loop) -> policy`` (default: ``make_oracle``) gives the policy,
    an object with ``reset(plant_context)``, ``act(plant_context) -> (26,)`` and a
    ``phase`` string. ``on_step(loop, policy)`` is called after every control step
    (recording, debugging). A Drake or solver exception ends the episode with
    ``failure`` set rather than propagating.
    """
    from dart_drake.oracle import make_oracle

    wall = time.perf_counter()
    loop = EpisodeLoop(episode_scenario(instance_id, seed), meshcat)
    oracle = (oracle_factory or make_oracle)(loop)
    oracle.reset(loop.plant_context)
    task, ctx = loop.task, loop.plant_context
    phases: list[tuple[int, str]] = []
    success_step, best, failure = None, 0.0, None
    if task.is_success(ctx):
        raise RuntimeError(f"{instance_id} seed {seed}: task is already solved at reset")
    if meshcat is not None and loop.station.visualizer is not None:
        loop.station.visualizer.StartRecording()
    for k in range(horizon):
        try:
            action = oracle.act(ctx)
            if not phases or phases[-1][1] != oracle.phase:
                phases.append((k, oracle.phase))
            loop.step(action)
        except (RuntimeError, ValueError) as err:
            failure = f"{type(err).__name__}: {err}"
            break
        if on_step is not None:
            on_step(loop, oracle)
        best = max(best, task.progress(ctx))
        if success_step is None and task.is_success(ctx):
            success_step = k + 1
            if stop_on_success:
                break
    if meshcat is not None and loop.station.visualizer is not None:
        loop.station.visualizer.StopRecording()
        loop.station.visualizer.PublishRecording()
    return EpisodeResult(
        instance_id=instance_id, seed=int(seed), success=success_step is not None,
        steps=loop.steps, success_step=success_step, final_progress=float(task.progress(ctx)),
        max_progress=float(best), interventions=loop.interventions(),
        wall_s=round(time.perf_counter() - wall, 3), phases=phases, failure=failure,
        extra=getattr(oracle, "episode_info", lambda: {})())


def run_env_episode(env, instance_id: str, seed: int,
                    on_step: Callable[[object, object, dict], None] | None = None
                    ) -> EpisodeResult:
    """One oracle episode through the Gymnasium env (``dart_drake.envs.DartEnv`` of the
    instance's family): ``env.reset(seed=seed)`` with the instance and the same seeded
    pose as :func:`run_episode`, then ``env.step(oracle.act(...))`` until the env ends
    the episode (success or LTL termination, a solver failure, or the horizon).

    ``on_step(env, oracle, info)`` is called after every step with the step's ``info``.
    ``extra`` holds the episode's env return and the env's own success flag."""
    from dart_drake.oracle import oracle_for

    wall = time.perf_counter()
    _, info = env.reset(seed=int(seed), options={"instance_id": instance_id,
                                                 "object_pose": episode_pose(instance_id, seed)})
    station = env.current.station
    oracle = oracle_for(station.plant, station.robot, station.obj)
    ctx = env.plant_context
    oracle.reset(ctx)
    task = env.current.task
    phases: list[tuple[int, str]] = []
    success_step, best, ret, steps = None, 0.0, 0.0, 0
    info = {}
    for k in range(env.config.horizon):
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
        extra={**oracle.episode_info(), "env_return": round(float(ret), 4),
               "env_is_success": bool(info.get("is_success", False))})
