"""One environment diagram per object instance: station + command interface +
perception + LTL pipeline + rewards + observation, and a Simulator for it.

Exported ports of the diagram (``EnvDiagram.diagram``):

=======================  ======  ===========================================================
port                     kind    what
=======================  ======  ===========================================================
``actions``              input   26-vector in [−1, 1] (``systems/command.py``)
``mpo``                  input   [x, y, z, valid] max-affordance point in the robot base frame
``observations``         output  dict: point_cloud, proprioception, ltl_tokens, mpo (only
                                 with ``EnvConfig.perception``)
``reward``               output  r_env + TL-MDP bonus (when ``RewardConfig.ltl_reward``)
``r_env``                output  the dense task reward (+ r_MPR)
``reward_terms``         output  dict of every dense term
``stage``                output  DexArt stage 1/2/3
``task_success``         output  1 when the task's success predicate holds
``progress``             output  the task's progress in [0, 1]
``ltl_event``            output  LtlEvent of the last progression
``ltl_done``             output  1 once the formula is TRUE or FALSE
``ltl_formula``          output  the remaining formula
``propositions``         output  L(s) now
``safety_interventions`` output  safety-filter count since reset
``safety_last_step``     output  1 when the last control step was filtered
=======================  ======  ===========================================================

Timing (one control step = ``CONTROL_PERIOD`` = 0.04 s = 8 plant steps of 5 ms): the
command, the reward's step-start memory and the point-cloud seed step all act at
``t_k``; the LTL progression is declared at offset ``T − h/2`` (h the plant time step),
i.e. after the plant's last update of the step, so after ``AdvanceTo(t_{k+1})`` the
formula is φ_{k+1} = prog(L(s_{k+1}), φ_k) — the label of the state the action led to,
as LTL2Action progresses — and the reward's ±r_φ, the ``done`` flag and the task
success all describe the same state s_{k+1}.

``EnvConfig.perception=False`` leaves out the point cloud, the imagined fingers and the
observation (the camera stays in the station but is never rendered): the scripted
oracle's fast backend and other privileged tools step that diagram. Physics, command,
LTL and reward are the same systems, so an episode's trajectory, rewards and outputs
are bit-identical with and without perception.

One episode: :meth:`EnvDiagram.reset_episode` then :meth:`EnvDiagram.step` per control
step; the step index is ``round(t / CONTROL_PERIOD)`` of the context time.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat, SceneGraph
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource

from dart_drake.envs.config import EnvConfig
from dart_drake.envs.privileged import Privileged
from dart_drake.families import get_family
from dart_drake.families.view import HOME_PALM_HEIGHT
from dart_drake.ltl import Vocabulary, parse
from dart_drake.ltl.task_propositions import vocabulary_propositions
from dart_drake.models.robot import PALM_CENTER_P, arm_q_for_palm_height
from dart_drake.systems.command import CONTROL_PERIOD, CommandSystem
from dart_drake.systems.imagined_fingers import ImaginedFingersSystem
from dart_drake.systems.ltl_systems import LtlProgressionSystem, add_ltl_pipeline
from dart_drake.systems.observation import ObservationSystem
from dart_drake.systems.point_cloud import PointCloudConfig, PointCloudSystem
from dart_drake.systems.rewards import TaskRewardSystem
from dart_drake.systems.scenario import Scenario, _transform
from dart_drake.systems.settable_pose import set_object_pose
from dart_drake.systems.station import Station, build_station
from dart_drake.tasks import make_task
from dart_drake.tasks.contacts import FunctionalContacts


@functools.lru_cache(maxsize=1)
def ltl_vocabulary() -> Vocabulary:
    """One vocabulary for every family (token ids comparable across categories): the
    sorted names of the first seven families, then those later families add."""
    core, appended = vocabulary_propositions()
    return Vocabulary(core, appended=appended)


@functools.lru_cache(maxsize=1)
def _finger_meshes():
    from dart_drake.models.shadow_hand import finger_visual_meshes

    return finger_visual_meshes()


@dataclass
class EnvDiagram:
    """A built environment diagram, its simulator and handles."""

    instance_id: str
    diagram: Diagram
    simulator: Simulator
    station: Station
    task: object
    command: CommandSystem
    point_cloud: PointCloudSystem | None
    progression: LtlProgressionSystem
    reward: TaskRewardSystem
    observation: ObservationSystem | None
    build_seconds: float
    stateful: list = field(default_factory=list, repr=False)
    contacts: FunctionalContacts | None = field(default=None, repr=False)
    policy: object | None = field(default=None, repr=False)
    _ports: dict = field(default_factory=dict, repr=False)

    @property
    def plant(self):
        return self.station.plant

    def plant_context(self):
        return self.station.plant.GetMyMutableContextFromRoot(self.simulator.get_mutable_context())

    def reset_context(self) -> None:
        """Time 0 and the default state and parameters of every stateful system except
        SceneGraph (resetting its context clones the render engine: +35 ms and a cold
        +50 ms render; its geometry poses come from the plant at every query)."""
        self.simulator.get_mutable_context().SetTime(0.0)
        for system in self.stateful:
            system.SetDefaultContext(self.sub_context(system))

    def sub_context(self, system):
        return system.GetMyMutableContextFromRoot(self.simulator.get_mutable_context())

    def output(self, name: str):
        """Value of the exported output port ``name`` at the current context."""
        port = self._ports.get(name)
        if port is None:
            port = self._ports[name] = self.diagram.GetOutputPort(name)
        return port.Eval(self.simulator.get_context())

    @property
    def perception(self) -> bool:
        return self.observation is not None

    def steps_done(self) -> int:
        """Control steps since the episode's reset (from the context time)."""
        return int(round(self.simulator.get_context().get_time() / CONTROL_PERIOD))

    def reset_episode(self, X_WO: RigidTransform, instruction: str,
                      episode_seed: int) -> None:
        """Start an episode: default state at t = 0, the object at ``X_WO``, the robot at
        the scenario's start pose, ``instruction`` (formula text) as the LTL task, the
        point cloud's episode seed, a holding action and no MPO."""
        ctx = self.simulator.get_mutable_context()
        self.reset_context()
        plant_ctx = self.plant_context()
        set_object_pose(self.station, plant_ctx, X_WO)
        self.command.reset(self.sub_context(self.command), plant_ctx)
        if self.point_cloud is not None:
            self.point_cloud.set_episode_seed(self.sub_context(self.point_cloud), episode_seed)
        self.progression.set_instruction(ctx, parse(instruction))
        self.reward.reset(self.sub_context(self.reward), plant_ctx)
        if self.policy is None:
            self.diagram.GetInputPort("actions").FixValue(ctx, hold_action(self))
        self.set_mpo(None)
        self.simulator.Initialize()

    def set_mpo(self, xyz) -> None:
        """The max-affordance point (robot base frame) for r_MPR; None = no MPO."""
        value = np.zeros(4) if xyz is None else np.concatenate([np.asarray(xyz, float)
                                                                .reshape(3), [1.0]])
        if not np.all(np.isfinite(value)):
            raise ValueError(f"the MPO must be finite, got {xyz!r}")
        self.diagram.GetInputPort("mpo").FixValue(self.simulator.get_mutable_context(), value)

    def step(self, action: np.ndarray | None) -> str | None:
        """Hold ``action`` (26, already checked and clipped) for one control period, or,
        with ``action=None`` in a diagram built with a policy, let the policy act;
        returns None, or the message of a Drake solver failure (a RuntimeError of
        ``AdvanceTo`` or a non-finite plant state)."""
        k = self.steps_done()
        if (action is None) != (self.policy is not None):
            raise ValueError("EnvDiagram.step: pass an action exactly when the diagram has "
                             f"no policy (policy={type(self.policy).__name__}, "
                             f"action={'None' if action is None else 'given'})")
        if action is not None:
            self.diagram.GetInputPort("actions").FixValue(
                self.simulator.get_mutable_context(), action)
        try:
            self.simulator.AdvanceTo((k + 1) * CONTROL_PERIOD)
        except RuntimeError as e:
            return f"{type(e).__name__}: {e}"
        if not np.all(np.isfinite(self.plant.GetPositionsAndVelocities(self.plant_context()))):
            return "non-finite plant state after AdvanceTo"
        return None

    def privileged(self) -> Privileged:
        """The documented accessor of the episode's simulation state (privileged tools)."""
        st = self.station
        return Privileged(self.instance_id, st.plant, self.plant_context(), st.scene_graph,
                          st.robot, st.obj, self.task, st.scenario, st)

    def functional_contacts(self) -> np.ndarray:
        """(M, 3) positions (robot base frame) where the end-effector (palm and fingers)
        touches the object's functional part now (``dart_drake.tasks.contacts``); the
        contact results are the plant's cached ones (the reward already evaluates them)."""
        if self.contacts is None:
            return np.zeros((0, 3))
        return self.contacts.points(self.plant_context())

    def functional_part_poses(self) -> dict:
        """Pose in world of each functional body now ({} without a functional part)."""
        return {} if self.contacts is None else self.contacts.part_poses(self.plant_context())

    def functional_contacts_now_and_on_part(self, X_WF0: dict
                                            ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`functional_contacts` and the same contacts moved with the part back to
        its poses ``X_WF0`` (:meth:`functional_part_poses` of the first frame), from one
        walk over the cached contact results; both in the robot base frame."""
        if self.contacts is None:
            return np.zeros((0, 3)), np.zeros((0, 3))
        return self.contacts.points_and_points_on_part(self.plant_context(), X_WF0)

    def policy_action(self) -> np.ndarray:
        """The action the in-diagram policy commands at the current control step."""
        if self.policy is None:
            raise RuntimeError("policy_action: this diagram was built without a policy")
        ctx = self.sub_context(self.policy)
        return np.array(self.policy.GetOutputPort("actions").Eval(ctx), float)


def env_scenario(config: EnvConfig, instance_id: str) -> Scenario:
    """The station scenario of the env: the instance on a locked planar base (so a reset
    can move it, ``systems/settable_pose.py``), the family's camera and start pose."""
    scenario = Scenario(object_instance=instance_id, object_base="planar")
    scenario.camera.width = scenario.camera.height = config.camera_size
    view = get_family(config.family).view
    scenario.camera.X_PB = _transform(view.X_WCamera())
    if abs(view.start_palm_height - HOME_PALM_HEIGHT) > 1e-9:
        scenario.arm_q0 = list(arm_q_for_palm_height(view.start_palm_height))
    return scenario


def build_env_diagram(config: EnvConfig, instance_id: str,
                      meshcat: Meshcat | None = None, policy=None) -> EnvDiagram:
    """Build the environment diagram of one instance (see the module docstring);
    ``meshcat`` adds a Meshcat visualizer to the station.

    ``policy``: a LeafSystem with an ``observations`` input (the observation dict), an
    ``actions`` output (the 26 actions the command system latches at the next control
    step), a ``held_action`` output (the action in force over the current step, for the
    reward's action terms) and ``start_episode(context)`` (samples the first action
    after a reset), e.g. ``systems/policy_system.PolicySystem`` (its docstring has the
    timing): it closes the loop inside the diagram (``observations -> policy ->
    actions``; needs ``config.perception``) and the diagram exports no ``actions``
    input."""
    if policy is not None and not config.perception:
        raise ValueError("build_env_diagram: a policy needs EnvConfig.perception=True")
    t0 = time.perf_counter()
    scenario = env_scenario(config, instance_id)
    station = build_station(scenario, meshcat)
    plant, robot = station.plant, station.robot
    period = CONTROL_PERIOD
    X_WBase = scenario.robot_base.GetDeterministicValue()
    task = make_task(plant, station.obj, robot.palm_body, robot.hand.finger_bodies,
                     robot.arm_bodies, PALM_CENTER_P)
    b = DiagramBuilder()
    st = b.AddNamedSystem("station", station.diagram)
    cmd = b.AddNamedSystem("command", CommandSystem(plant, robot, period, config.safety))
    c = b.Connect
    c(cmd.GetOutputPort("arm.desired_state"), st.GetInputPort("arm.desired_state"))
    c(cmd.GetOutputPort("hand.desired_state"), st.GetInputPort("hand.desired_state"))
    c(st.GetOutputPort("plant_state"), cmd.GetInputPort("plant_state"))
    h = plant.time_step()
    labeling, prog, tl = add_ltl_pipeline(
        b, task, parse(config.instruction_texts()[0]), period=period,
        vocabulary=ltl_vocabulary(), max_len=config.ltl_max_len,
        r_phi=config.reward.r_phi if config.reward.ltl_reward else 0.0, prefix="ltl",
        offset=period - 0.5 * min(h, period))
    reward = b.AddNamedSystem("reward", TaskRewardSystem(task, robot, config.horizon,
                                                         config.reward, period, X_WBase))
    for sink in (labeling, reward):
        c(st.GetOutputPort("plant_state"), sink.GetInputPort("plant_state"))
        c(st.GetOutputPort("contact_results"), sink.GetInputPort("contact_results"))
    c(reward.GetOutputPort("r_env"), tl.GetInputPort("r_env"))
    if policy is None:
        b.ExportInput(cmd.GetInputPort("actions"), "actions")
        b.ConnectInput("actions", reward.GetInputPort("actions"))
    b.ExportInput(reward.GetInputPort("mpo"), "mpo")
    pcs = obs = None
    if config.perception:
        pcs, obs = _add_perception(b, config, station, st, prog, X_WBase)
        b.ConnectInput("mpo", obs.GetInputPort("mpo"))
        b.ExportOutput(obs.GetOutputPort("observations"), "observations")
    if policy is not None:
        b.AddNamedSystem("policy", policy)
        c(obs.GetOutputPort("observations"), policy.GetInputPort("observations"))
        c(policy.GetOutputPort("actions"), cmd.GetInputPort("actions"))
        c(policy.GetOutputPort("held_action"), reward.GetInputPort("actions"))
    for system, port, name in (
            (tl, "reward", "reward"),
            (reward, "r_env", "r_env"), (reward, "reward_terms", "reward_terms"),
            (reward, "stage", "stage"), (reward, "task_success", "task_success"),
            (reward, "progress", "progress"), (prog, "event", "ltl_event"),
            (prog, "done", "ltl_done"), (prog, "formula", "ltl_formula"),
            (labeling, "propositions", "propositions"),
            (cmd, "safety_interventions", "safety_interventions"),
            (cmd, "safety_last_step", "safety_last_step")):
        b.ExportOutput(system.GetOutputPort(port), name)
    diagram = b.Build()
    diagram.set_name(f"dart_env[{instance_id}]")
    simulator = Simulator(diagram)
    contacts = (FunctionalContacts(task, X_WBase) if station.obj.functional_bodies
                else None)
    return EnvDiagram(instance_id, diagram, simulator, station, task, cmd, pcs, prog, reward,
                      obs, time.perf_counter() - t0, stateful=_stateful_leaves(diagram),
                      contacts=contacts, policy=policy)


def _add_perception(b: DiagramBuilder, config: EnvConfig, station: Station, st, prog,
                    X_WBase: RigidTransform):
    """Point cloud + imagined fingers + observation, wired to the station and the LTL
    tokens; returns (point cloud system, observation system)."""
    plant, robot, period = station.plant, station.robot, CONTROL_PERIOD
    view = get_family(config.family).view
    pcs = b.AddNamedSystem("point_cloud", PointCloudSystem.from_rgbd_sensor(
        station.sensor, PointCloudConfig(num_points=config.num_points,
                                         crop_lower=list(view.crop_lower),
                                         crop_upper=list(view.crop_upper),
                                         augmentation=config.augmentation), period=period))
    fingers = b.AddNamedSystem("imagined_fingers", ImaginedFingersSystem.from_shadow_hand(
        plant, robot.hand, config.points_per_finger_link, seed=0, meshes=_finger_meshes()))
    base = b.AddNamedSystem("X_WBase", ConstantValueSource(AbstractValue.Make(
        RigidTransform(X_WBase))))
    obs = b.AddNamedSystem("observation", ObservationSystem(
        robot, plant, config.num_points, config.num_imagined_points,
        config.ltl_max_len, config.horizon, period, X_WBase))
    c = b.Connect
    c(st.GetOutputPort("camera.depth_image"), pcs.get_depth_image_input_port())
    c(st.GetOutputPort("camera.label_image"), pcs.get_label_image_input_port())
    c(st.GetOutputPort("X_WCamera"), pcs.get_X_WCamera_input_port())
    c(base.get_output_port(), pcs.get_X_WBase_input_port())
    c(st.GetOutputPort("body_poses"), fingers.get_body_poses_input_port())
    c(base.get_output_port(), fingers.get_X_WBase_input_port())
    c(st.GetOutputPort("plant_state"), obs.GetInputPort("plant_state"))
    c(pcs.get_point_cloud_output_port(), obs.GetInputPort("point_cloud_B"))
    c(fingers.get_imagined_points_output_port(), obs.GetInputPort("imagined_points_B"))
    c(prog.GetOutputPort("tokens"), obs.GetInputPort("ltl_tokens"))
    return pcs, obs


def _stateful_leaves(diagram: Diagram) -> list:
    """Every leaf system with state or parameters, SceneGraph excluded."""
    out, todo = [], [diagram]
    while todo:
        for system in todo.pop().GetSystems():
            if isinstance(system, Diagram):
                todo.append(system)
            elif not isinstance(system, SceneGraph):
                ctx = system.CreateDefaultContext()
                if (ctx.num_continuous_states() or ctx.num_discrete_state_groups()
                        or ctx.num_abstract_states() or ctx.num_numeric_parameter_groups()
                        or ctx.num_abstract_parameters()):
                    out.append(system)
    return out


def hold_action(env_diagram: EnvDiagram) -> np.ndarray:
    """The action that keeps the robot where it is (zero twist, hand at its current
    joint targets)."""
    plant_ctx = env_diagram.plant_context()
    joints = env_diagram.station.robot.hand.actuated_joints
    lo = np.array([j.position_lower_limit() for j in joints])
    hi = np.array([j.position_upper_limit() for j in joints])
    q = np.array([j.get_angle(plant_ctx) for j in joints])
    return np.concatenate([np.zeros(6), np.clip(2.0 * (q - lo) / (hi - lo) - 1.0, -1, 1)])
