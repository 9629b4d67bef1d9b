"""Dense task rewards (DexArt's three-stage rewards, per family) and the optional
max-affordance-point reward, as a pure function and as a LeafSystem.

Stages (DexArt): 1 = the palm is farther than ``stage_distance`` (0.2 m) from the handle
frame; 2 = near, without firm contact; 3 = firm contact. (DexArt's toilet file uses
0.1 m; with our palm-centre reference and the Shadow Hand, a lid grasp that opens the
toilet keeps the palm centre 0.12–0.14 m from the handle frame, so 0.1 m would never
leave stage 1: see docs/tasks.md.) Firm contact per family:

=========  ===========================  =============  ====================  ======
family     firm contact                 penalty c      progress term uses    extra
=========  ===========================  =============  ====================  ======
laptop     ≥ 2 finger groups + palm     0.01           progress ∈ [0, 1]
box        as laptop (transfers from)   0.01           progress
toilet     ≥ 2 finger groups            0.005          progress
trashcan   as toilet                    0.005          progress
faucet     ≥ 2 finger groups + palm     0.01           turned angle (rad)
dispenser  as faucet                    0.01           turned angle (rad)
bucket     ≥ 3 finger groups            0.1            handle progress       lift
=========  ===========================  =============  ====================  ======

Terms (each logged on its own; the reward is their sum), with d the palm-handle
distance, p the progress, t the control step after the action, H the horizon:

* ``reach``: stage 1: −0.1·min(d, 0.5);
* ``negative_progress`` (laptop, box, toilet, trashcan): stages 1–2: 0.5·p_raw if the
  unclipped progress p_raw < 0 (the part pushed the wrong way);
* ``contact``: stages 2–3: +0.2 if firm contact; ``arm_contact``: stages 2–3: −0.1 per
  arm link touching the object (DexArt sums its arm-link contacts; the bucket: −0.1 if
  any arm link does);
* ``progress``: stage 3: +1.0·p;
* ``early_success``: stage 3 and the task's success predicate: +(H − t)·1.2·p, paid
  once per episode (DexArt ends the episode at that step; an episode that goes on, as
  with ``success="ltl"``, does not collect it again); not for the bucket, as DexArt;
* ``action_penalty``: −c·0.01·Σ clip(q̇_robot, ±1)² over all arm and hand joints;
* ``controller_penalty``: −c·1e3·e², e = ‖Δp_palm − v_cmd·T‖ the palm's Cartesian
  tracking error over the step (v_cmd the commanded linear palm velocity);
* bucket only (DexArt's bucket reward): ``palm_down`` stages 2–3: +0.2·(palm normal ·
  −z) (DexArt rewards its palm axis pointing up; our reading: the Shadow palm facing
  down onto the bail); ``base_touch`` stages 2–3: −0.2·(hand parts touching the
  bucket body, whether or not they also touch the handle)/6; ``object_velocity``
  stage 2: −0.01(‖v‖ + ‖ω‖) of the bucket;
  ``handle_progress`` stages 2–3: +0.5·p; ``finger_touch`` stages 2–3:
  +0.2·p·(hand parts on the handle)/6; ``lift_palm`` and ``lift_height`` stage 3 while
  the lift h < 0.3 m: +100·Δz_palm and +10·h/0.3. Bucket stage 3 also needs p ≥ 0.5.
* ``mpr`` (optional, ``RewardConfig.mpr_weight`` > 0 and an MPO set): +w·min(1/‖o_MP −
  palm‖, ``mpr_max``), o_MP in the robot base frame.

"Hand parts" are the five finger groups and the palm (DexArt: four fingers + palm, /5).
"""


from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, Context, LeafSystem, ValueProducer

from dart_drake.models.robot import PALM_CENTER_P, PALM_NORMAL_P, Robot
from dart_drake.systems.command import ACTION_SIZE, CONTROL_PERIOD, MAX_LINEAR


@dataclass(frozen=True)
class FamilyReward:
    """DexArt's per-family reward structure (one in each family spec,
    ``FamilySpec.reward``).

    ``min_fingers`` finger groups (and the palm if ``require_palm``) on the functional
    part are firm contact; ``penalty_scale`` is the penalty coefficient c;
    ``negative_progress`` adds the wrong-way term; ``lift_terms`` replaces the progress
    and early-success terms by DexArt's bucket terms (lift, palm down, base touch) and
    needs progress ≥ ``lift_min_progress`` for stage 3. The progress term reads the
    task's ``reward_progress`` (a turn task: the turned angle).
    """

    min_fingers: int
    require_palm: bool
    penalty_scale: float
    negative_progress: bool = False
    lift_terms: bool = False
    stage_distance: float = 0.2
    #: −0.1 per arm link on the object (True) or −0.1 if any (False: DexArt's bucket).
    arm_contact_count: bool = True
    lift_min_progress: float = 0.5

    def __post_init__(self) -> None:
        if not 1 <= self.min_fingers <= 5:
            raise ValueError(f"min_fingers must be in [1, 5], got {self.min_fingers!r}")
        if not (np.isfinite(self.penalty_scale) and self.penalty_scale >= 0):
            raise ValueError(f"penalty_scale must be finite and >= 0, got {self.penalty_scale!r}")
        if not (np.isfinite(self.stage_distance) and self.stage_distance > 0):
            raise ValueError(f"stage_distance must be > 0, got {self.stage_distance!r}")
        if not 0.0 <= self.lift_min_progress <= 1.0:
            raise ValueError(f"lift_min_progress must be in [0, 1], got "
                             f"{self.lift_min_progress!r}")

TERM_NAMES: tuple[str, ...] = (
    "reach", "negative_progress", "contact", "arm_contact", "progress", "early_success",
    "action_penalty", "controller_penalty", "palm_down", "base_touch", "object_velocity",
    "handle_progress", "finger_touch", "lift_palm", "lift_height", "mpr")


@dataclass
class RewardConfig:
    """Switches and coefficients of the reward beyond DexArt's dense terms.

    ``mpr_weight``: weight of r_MPR (0 = off); ``mpr_max``: its clip (1/m);
    ``ltl_reward``: add the TL-MDP bonus ±``r_phi`` (Eq. 4) when the instruction is
    satisfied/violated (wired by the environment through ``TlMdpReward``).
    """

    mpr_weight: float = 0.0
    mpr_max: float = 10.0
    ltl_reward: bool = False
    r_phi: float = 10.0

    def __post_init__(self) -> None:
        for name in ("mpr_weight", "mpr_max", "r_phi"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"RewardConfig.{name} must be finite and >= 0, got {value!r}")
        if not self.mpr_max > 0:
            raise ValueError(f"RewardConfig.mpr_max must be > 0, got {self.mpr_max!r}")


@dataclass(frozen=True)
class RewardInputs:
    """Everything the dense reward reads, measured at the end of one control step."""

    palm_distance: float
    progress: float  # clipped to [0, 1], or the turned angle (rad) for turn tasks
    progress_raw: float  # unclipped normalised progress
    success: bool
    fingers_on_functional: int
    palm_on_functional: bool
    hand_parts_on_rest: int  # finger groups + palm touching a non-functional object body
    robot_qvel: np.ndarray
    cartesian_error: float
    step: int
    horizon: int
    palm_normal_z: float = 0.0
    palm_dz: float = 0.0
    lift: float = 0.0
    object_speed: float = 0.0  # ‖v‖ + ‖ω‖ of the object base
    mpo_distance: float | None = None
    arm_links_on_object: int = 0  # arm links touching the object
    early_success_paid: bool = False  # an earlier step of the episode collected it


def stage(spec: FamilyReward, x: RewardInputs) -> int:
    """1 reach, 2 near without firm contact, 3 firm contact."""
    if x.palm_distance > spec.stage_distance:
        return 1
    firm = x.fingers_on_functional >= spec.min_fingers and (x.palm_on_functional
                                                            or not spec.require_palm)
    if not firm or (spec.lift_terms and x.progress < spec.lift_min_progress):
        return 2
    return 3


def firm_contact(spec: FamilyReward, x: RewardInputs) -> bool:
    return x.fingers_on_functional >= spec.min_fingers and (x.palm_on_functional
                                                            or not spec.require_palm)


def dense_reward_terms(spec: FamilyReward, x: RewardInputs,
                       config: RewardConfig | None = None) -> dict[str, float]:
    """Every term of :data:`TERM_NAMES` (0 where it does not apply)."""
    config = RewardConfig() if config is None else config
    r = dict.fromkeys(TERM_NAMES, 0.0)
    s = stage(spec, x)
    contact = float(firm_contact(spec, x))
    arm = float(x.arm_links_on_object if spec.arm_contact_count
                else min(x.arm_links_on_object, 1))
    if s == 1:
        r["reach"] = -0.1 * min(x.palm_distance, 0.5)
    else:
        r["contact"] = 0.2 * contact
        r["arm_contact"] = -0.1 * arm
    if spec.negative_progress and s < 3 and x.progress_raw < 0:
        r["negative_progress"] = 0.5 * x.progress_raw
    if spec.lift_terms:
        _bucket_terms(r, s, x)
    elif s == 3:
        r["progress"] = 1.0 * x.progress
        if x.success and not x.early_success_paid:
            r["early_success"] = (x.horizon - x.step) * 1.2 * x.progress
    qv = np.clip(np.asarray(x.robot_qvel, float), -1.0, 1.0)
    r["action_penalty"] = -spec.penalty_scale * 0.01 * float(np.sum(qv**2))
    r["controller_penalty"] = -spec.penalty_scale * 1e3 * x.cartesian_error**2
    if config.mpr_weight > 0 and x.mpo_distance is not None:
        r["mpr"] = config.mpr_weight * min(1.0 / max(x.mpo_distance, 1e-12), config.mpr_max)
    return r


def _bucket_terms(r: dict[str, float], s: int, x: RewardInputs) -> None:
    if s == 1:  # DexArt assigns the reach term, dropping the palm/base terms
        return
    r["palm_down"] = 0.2 * -x.palm_normal_z
    r["base_touch"] = -0.2 * x.hand_parts_on_rest / 6.0
    touched = (x.fingers_on_functional + int(x.palm_on_functional)) / 6.0
    r["handle_progress"] = 0.5 * x.progress
    r["finger_touch"] = 0.2 * x.progress * touched
    if s == 2:
        r["object_velocity"] = -0.01 * x.object_speed
    elif x.lift < 0.3:
        r["lift_palm"] = 100.0 * x.palm_dz
        r["lift_height"] = max(x.lift, 0.0) / 0.3 * 10.0


def measure(task, robot: Robot, plant_context: Context, contacts: ContactResults,
            action: np.ndarray, prev_palm_W: np.ndarray, step: int, horizon: int,
            period: float = CONTROL_PERIOD, mpo_W: np.ndarray | None = None,
            early_success_paid: bool = False) -> RewardInputs:
    """:class:`RewardInputs` of the state in ``plant_context`` after one control step
    from a state whose palm centre was at ``prev_palm_W`` under ``action``."""
    plant = task.plant
    summary = task.contact_summary(plant_context, contacts)
    X_WP = task.palm_body.EvalPoseInWorld(plant_context)
    palm = X_WP.multiply(PALM_CENTER_P)
    handle = task.handle_position(plant_context)
    q, q0, q1 = task.joint_position(plant_context), task.q_start, task.q_goal
    raw = 1.0 - abs(q - q1) / abs(q0 - q1)
    progress = task.reward_progress(plant_context, raw)
    qvel = np.concatenate([plant.GetVelocities(plant_context, robot.arm),
                           plant.GetVelocities(plant_context, robot.hand_instance)])
    v_cmd = np.clip(np.asarray(action, float)[0:3], -1.0, 1.0) * MAX_LINEAR
    err = float(np.linalg.norm(palm - np.asarray(prev_palm_W) - v_cmd * period))
    on_rest = len(summary.fingers_on_rest) + int(summary.palm_on_rest)
    extra = task.reward_extras(plant_context)
    return RewardInputs(
        palm_distance=float(np.linalg.norm(palm - handle)), progress=progress,
        progress_raw=float(raw), success=bool(task.is_success(plant_context)),
        fingers_on_functional=summary.num_fingers_on_functional,
        palm_on_functional=summary.palm_on_functional,
        hand_parts_on_rest=on_rest, robot_qvel=qvel, cartesian_error=err, step=step,
        horizon=horizon, palm_normal_z=float(X_WP.rotation().multiply(PALM_NORMAL_P)[2]),
        palm_dz=float(palm[2] - prev_palm_W[2]),
        mpo_distance=None if mpo_W is None else float(np.linalg.norm(palm - mpo_W)),
        arm_links_on_object=summary.num_arm_links_on_object,
        early_success_paid=early_success_paid, **extra)


class TaskRewardSystem(LeafSystem):
    """The dense task reward (+ optional r_MPR) of one control step.

    ``params``: the family's reward parameters (default: its spec's ``reward``).

    Input ports:
      - ``plant_state`` (vector): the station plant's [q; v].
      - ``contact_results`` (abstract ContactResults).
      - ``actions`` (vector, 26): the action applied during the step (the env's input).
      - ``mpo`` (vector, 4): [x, y, z] of the max-affordance point in the robot base
        frame and a validity flag (r_MPR only when the flag is 1).
    Output ports:
      - ``reward_terms`` (abstract dict[str, float]): every term of :data:`TERM_NAMES`.
      - ``r_env`` (vector, 1): their sum.
      - ``stage`` (vector, 1): 1, 2 or 3.
      - ``task_success`` (vector, 1): 1 when the task's success predicate holds.
      - ``progress`` (vector, 1): the task's progress in [0, 1] (``task.progress``).
    State (discrete, updated every ``period`` at offset 0, i.e. at the start of each
    control step): the palm centre in the world at the step's start (for the tracking
    error and the palm's rise), and whether an earlier step paid ``early_success``.
    The step index is ``round(t / period)``. Read the outputs
    at the end of a step (after ``AdvanceTo(t_k + period)``).
    """

    def __init__(self, task, robot: Robot, horizon: int, config: RewardConfig | None = None,
                 period: float = CONTROL_PERIOD, X_WBase: RigidTransform | None = None,
                 params: FamilyReward | None = None) -> None:
        super().__init__()
        if params is None:
            from dart_drake.families import get_family

            params = get_family(task.obj.category).reward
        if int(horizon) != horizon or horizon < 1:
            raise ValueError(f"horizon must be a positive integer, got {horizon!r}")
        self._task, self._robot = task, robot
        self._plant = task.plant
        self._spec = params
        self._config = RewardConfig() if config is None else config
        self._horizon, self._period = int(horizon), float(period)
        self._X_WBase = RigidTransform() if X_WBase is None else RigidTransform(X_WBase)
        n = self._plant.num_multibody_states()
        self._state_port = self.DeclareVectorInputPort("plant_state", n)
        self._contact_port = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._action_port = self.DeclareVectorInputPort("actions", ACTION_SIZE)
        self._mpo_port = self.DeclareVectorInputPort("mpo", 4)
        self._palm_state = self.DeclareDiscreteState(3)
        self._paid_state = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        self._scratch = self.DeclareCacheEntry(
            "scratch plant context",
            ValueProducer(allocate=lambda: AbstractValue.Make(self._plant.CreateDefaultContext()),
                          calc=self._calc_scratch),
            prerequisites_of_calc={self.input_port_ticket(self._state_port.get_index())})
        self._terms = self.DeclareCacheEntry(
            "terms", ValueProducer(allocate=lambda: AbstractValue.Make((dict(), 1, False, 0.0)),
                                   calc=self._calc_terms),
            prerequisites_of_calc={self.all_input_ports_ticket(), self.time_ticket(),
                                   self.discrete_state_ticket(self._palm_state),
                                   self.discrete_state_ticket(self._paid_state)})
        ticket = {self._terms.ticket()}
        self.DeclareAbstractOutputPort("reward_terms", lambda: AbstractValue.Make(dict()),
                                       self._calc_terms_out, prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("r_env", 1, self._calc_r_env, prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("stage", 1, self._calc_stage, prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("task_success", 1, self._calc_success,
                                     prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("progress", 1, self._calc_progress,
                                     prerequisites_of_calc=ticket)

    @property
    def spec(self) -> FamilyReward:
        return self._spec

    def _calc_scratch(self, context: Context, value: AbstractValue) -> None:
        self._plant.SetPositionsAndVelocities(value.get_mutable_value(),
                                              self._state_port.Eval(context))

    def palm_position(self, plant_context: Context) -> np.ndarray:
        return self._robot.palm_body.EvalPoseInWorld(plant_context).multiply(PALM_CENTER_P)

    def _update(self, context: Context, discrete_state) -> None:
        # The context still holds the end of the previous step, so a bonus paid there is
        # remembered here. The terms are evaluated only when the task is solved (the
        # bonus needs success; the new step's action has invalidated their cache). At
        # t = 0 there is no previous step (the reset state is not a step's outcome).
        scratch = self._scratch.Eval(context)
        if (not self._spec.lift_terms and round(context.get_time() / self._period) >= 1
                and self._task.is_success(scratch)
                and self._terms.Eval(context)[0]["early_success"] != 0.0):
            discrete_state.get_mutable_vector(self._paid_state).SetAtIndex(0, 1.0)
        discrete_state.get_mutable_vector(self._palm_state).SetFromVector(
            self.palm_position(scratch))

    def reset(self, context: Context, plant_context: Context) -> None:
        """Start an episode at the state of ``plant_context`` (this system's context)."""
        context.get_mutable_discrete_state(self._palm_state).SetFromVector(
            self.palm_position(plant_context))
        context.get_mutable_discrete_state(self._paid_state).SetFromVector([0.0])

    def _calc_terms(self, context: Context, value: AbstractValue) -> None:
        mpo = np.asarray(self._mpo_port.Eval(context), float)
        mpo_W = self._X_WBase.multiply(mpo[:3]) if mpo[3] > 0.5 else None
        scratch = self._scratch.Eval(context)
        x = measure(self._task, self._robot, scratch,
                    self._contact_port.Eval(context), self._action_port.Eval(context),
                    context.get_discrete_state(self._palm_state).get_value(),
                    int(round(context.get_time() / self._period)), self._horizon,
                    self._period, mpo_W,
                    context.get_discrete_state(self._paid_state).get_value()[0] > 0.5)
        value.set_value((dense_reward_terms(self._spec, x, self._config), stage(self._spec, x),
                         x.success, self._task.progress(scratch)))

    def _calc_terms_out(self, context: Context, output: AbstractValue) -> None:
        output.set_value(dict(self._terms.Eval(context)[0]))

    def _calc_r_env(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(sum(self._terms.Eval(context)[0].values())))

    def _calc_stage(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(self._terms.Eval(context)[1]))

    def _calc_success(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(self._terms.Eval(context)[2]))

    def _calc_progress(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, float(self._terms.Eval(context)[3]))
