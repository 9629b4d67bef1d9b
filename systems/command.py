"""The action interface: palm twist + hand joint targets -> PD desired states.

An action ``a`` in [-1, 1]^26 is

* ``a[0:3]`` palm linear velocity in the world frame, ``MAX_LINEAR`` m/s at ±1;
* ``a[3:6]`` palm angular velocity in the world frame, ``MAX_ANGULAR`` rad/s at ±1;
* ``a[6:26]`` the Shadow Hand's 20 actuated joint targets, mapped linearly onto each
  joint's range (−1 = lower limit, +1 = upper limit).

The palm twist V becomes arm joint velocities by damped least squares (DexArt's
damping λ = 0.05), solved as a small casadi QP (``daqp``, every answer checked against
the bounds; see :class:`DlsSafetyQp`) that is also the safety filter::

    min_v ‖J v − V‖² + λ² ‖v‖²
    s.t.  |v| ≤ v_max (UR10e datasheet speeds)
          q_lo ≤ q + v·T ≤ q_hi (UR10e position limits)
          box_lo ≤ p + J_p v·T ≤ box_hi (palm workspace box, its floor = table
                                          clearance)

with the look-ahead T = ``barrier_steps`` control periods: a discrete control-barrier
form (the allowed speed towards a bound shrinks in proportion to the distance left),
so the arm brakes before a bound instead of overshooting it by its tracking lag.

When the palm is already outside the box the bound on that side becomes "no further
out". The filter *intervened* in a control step when the filtered velocity differs
from the unconstrained DLS solution by more than ``INTERVENTION_TOL`` (rad/s, ∞-norm);
interventions are counted in the Context (the unfiltered policy's "safety
violations" of the paper). The arm's PD target is ``[q + v·dt; v]``.

Non-finite actions raise ``ValueError`` (they are bugs upstream, not commands to
filter); actions outside [-1, 1] are clipped, which is not counted as an intervention.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from dart_drake.models.robot import PALM_CENTER_P, Robot
from dart_drake.models.ur10e import (
    UR10E_POSITION_LOWER,
    UR10E_POSITION_UPPER,
    UR10E_VELOCITY_LIMITS,
)

MAX_LINEAR = 0.5
MAX_ANGULAR = 1.0
DLS_DAMPING = 0.05
INTERVENTION_TOL = 1e-3
ACTION_SIZE = 26
CONTROL_PERIOD = 0.04


@dataclass
class SafetyConfig:
    """The safety filter's limits (world frame, metres)."""

    workspace_lo: list[float] = field(default_factory=lambda: [0.15, -0.8, 0.0])
    workspace_hi: list[float] = field(default_factory=lambda: [1.4, 0.8, 1.3])
    table_clearance: float = 0.03
    position_margin: float = 0.05  # rad kept from the UR10e's position limits
    barrier_steps: float = 3.0  # look-ahead of the limit constraints, in control periods

    def __post_init__(self) -> None:
        lo, hi = np.asarray(self.workspace_lo, float), np.asarray(self.workspace_hi, float)
        if lo.shape != (3,) or hi.shape != (3,):
            raise ValueError(f"workspace_lo/hi must have 3 entries, got {self.workspace_lo}, "
                             f"{self.workspace_hi}")
        if not np.all(lo < hi):
            raise ValueError(f"workspace_lo {self.workspace_lo} must be < workspace_hi "
                             f"{self.workspace_hi} in every axis")
        if not self.barrier_steps >= 1.0:
            raise ValueError(f"barrier_steps must be >= 1, got {self.barrier_steps}")
        if self.table_clearance < 0:
            raise ValueError(f"table_clearance must be >= 0, got {self.table_clearance}")

    def box(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.asarray(self.workspace_lo, float).copy()
        lo[2] = max(lo[2], self.table_clearance)
        return lo, np.asarray(self.workspace_hi, float)


#: A QP answer may break a bound by at most this much (rad/s for joint speeds, m over
#: the look-ahead for the palm box) before it is rejected as infeasible.
FEASIBILITY_TOL = 1e-7


def qp_violation(v: np.ndarray, v_lo: np.ndarray, v_hi: np.ndarray, Jp_dt: np.ndarray,
                 a_lo: np.ndarray, a_hi: np.ndarray) -> float:
    """How far ``v`` lies outside the QP's bounds (0 when feasible; inf when not finite)."""
    if not np.all(np.isfinite(v)):
        return float("inf")
    Av = Jp_dt @ v
    return float(max(0.0, np.max(v_lo - v), np.max(v - v_hi), np.max(a_lo - Av),
                     np.max(Av - a_hi)))


class DlsSafetyQp:
    """The damped-least-squares QP with the safety constraints (6 joint velocities).

    casadi's ``daqp`` (a dual active-set solver) solves it, and every answer is checked
    against the bounds. A failed or infeasible answer is solved again with casadi's
    ``qrqp``, and checked again. If that fails too, v = 0, which is always feasible
    (every bound admits 0 by construction), and ``ok`` is False. (``qrqp`` was the
    first choice until it was found to report success at infeasible points, casadi
    #3141: one reproduced case predicted the palm 1.8 cm below the table floor.)
    """

    def __init__(self, damping: float = DLS_DAMPING) -> None:
        self.damping = damping
        H = ca.DM.ones(6, 6).sparsity()
        A = ca.DM.ones(3, 6).sparsity()
        self._solver = ca.conic("dls", "daqp", {"h": H, "a": A}, {"error_on_fail": False})
        self._fallback = ca.conic("dls_fallback", "qrqp", {"h": H, "a": A},
                                  {"print_iter": False, "print_header": False,
                                   "print_info": False, "error_on_fail": False})

    def solve(self, J: np.ndarray, V: np.ndarray, v_lo: np.ndarray, v_hi: np.ndarray,
              Jp_dt: np.ndarray, a_lo: np.ndarray, a_hi: np.ndarray) -> tuple[np.ndarray, bool]:
        """Returns (v, ok). ``ok`` is False when no solver found a feasible v (then v = 0)."""
        H = 2.0 * (J.T @ J + self.damping**2 * np.eye(6))
        g = -2.0 * J.T @ V
        bounds = (v_lo, v_hi, Jp_dt, a_lo, a_hi)
        for solver in (self._solver, self._fallback):
            sol = solver(h=H, g=g, a=Jp_dt, lbx=v_lo, ubx=v_hi, lba=a_lo, uba=a_hi)
            v = np.asarray(sol["x"]).ravel()
            if solver.stats()["success"] and qp_violation(v, *bounds) <= FEASIBILITY_TOL:
                return v, True
        return np.zeros(6), False

    def unconstrained(self, J: np.ndarray, V: np.ndarray) -> np.ndarray:
        return np.linalg.solve(J.T @ J + self.damping**2 * np.eye(6), J.T @ V)


class CommandSystem(LeafSystem):
    """Actions -> arm and hand PD desired states, with the safety filter.

    Input ports:
      actions: 26-vector in [-1, 1] (see the module docstring).
      plant_state: the station plant's [q; v].
    Output ports:
      arm.desired_state: 12-vector [q_target(6); v_target(6)], held between updates.
      hand.desired_state: 40-vector [q_target(20); 0(20)].
      safety_interventions: 1-vector, the filter's intervention count since reset.
      safety_last_step: 1-vector, 1 when the last control step was filtered.
    State (discrete, updated every ``period`` s): arm target (12), hand target (40),
    intervention count, last-step flag.
    """

    def __init__(self, plant: MultibodyPlant, robot: Robot, period: float = CONTROL_PERIOD,
                 safety: SafetyConfig | None = None) -> None:
        super().__init__()
        if not period > 0:
            raise ValueError(f"period must be > 0, got {period}")
        self._plant = plant
        self._robot = robot
        self._period = period
        self._safety = SafetyConfig() if safety is None else safety
        self._box_lo, self._box_hi = self._safety.box()
        self._qp = DlsSafetyQp()
        self._arm_q_idx = np.array([plant.get_joint(j).position_start()
                                    for j in plant.GetJointIndices(robot.arm)
                                    if plant.get_joint(j).num_positions() == 1])
        self._arm_v_idx = np.array([plant.get_joint(j).velocity_start()
                                    for j in plant.GetJointIndices(robot.arm)
                                    if plant.get_joint(j).num_velocities() == 1])
        joints = robot.hand.actuated_joints
        self._hand_lo = np.array([j.position_lower_limit() for j in joints])
        self._hand_hi = np.array([j.position_upper_limit() for j in joints])
        margin = self._safety.position_margin
        self._q_lo = np.asarray(UR10E_POSITION_LOWER) + margin
        self._q_hi = np.asarray(UR10E_POSITION_UPPER) - margin
        self._v_max = np.asarray(UR10E_VELOCITY_LIMITS)

        nx = plant.num_multibody_states()
        self._actions = self.DeclareVectorInputPort("actions", ACTION_SIZE)
        self._state_in = self.DeclareVectorInputPort("plant_state", nx)
        # The arm's kinematics for the Jacobian: a plant context (default values except
        # the arm's positions, taken from plant_state) kept in this system's Context.
        self._arm_kinematics = self.DeclareCacheEntry(
            "arm kinematics", ValueProducer(
                allocate=lambda: AbstractValue.Make(plant.CreateDefaultContext()),
                calc=self._calc_arm_kinematics),
            prerequisites_of_calc={self.input_port_ticket(self._state_in.get_index())})
        ctx = plant.CreateDefaultContext()
        arm0 = np.concatenate([plant.GetPositions(ctx, robot.arm), np.zeros(6)])
        hand0 = np.concatenate([[j.get_default_angle() for j in joints], np.zeros(20)])
        self._arm_state = self.DeclareDiscreteState(arm0)
        self._hand_state = self.DeclareDiscreteState(hand0)
        self._count_state = self.DeclareDiscreteState(np.zeros(2))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("arm.desired_state", self._arm_state)
        self.DeclareStateOutputPort("hand.desired_state", self._hand_state)
        self.DeclareVectorOutputPort("safety_interventions", 1, self._calc_count,
                                     {self.discrete_state_ticket(self._count_state)})
        self.DeclareVectorOutputPort("safety_last_step", 1, self._calc_last,
                                     {self.discrete_state_ticket(self._count_state)})

    # -- the control law -------------------------------------------------------------
    def hand_targets(self, a_hand: np.ndarray) -> np.ndarray:
        """Map 20 normalised hand actions onto the actuated joint ranges."""
        u = 0.5 * (np.clip(a_hand, -1, 1) + 1.0)
        return self._hand_lo + u * (self._hand_hi - self._hand_lo)

    def _calc_arm_kinematics(self, context, value: AbstractValue) -> None:
        self._plant.SetPositions(value.get_mutable_value(), self._robot.arm,
                                 self._state_in.Eval(context)[self._arm_q_idx])

    def filter_twist(self, q_arm: np.ndarray, V: np.ndarray,
                     arm_context=None) -> tuple[np.ndarray, bool]:
        """Joint velocities for palm twist V (world frame); returns (v, intervened).

        ``arm_context``: a plant context whose arm positions are ``q_arm`` and every
        other value the plant's default (the system passes its cached one); a fresh
        one is made when None."""
        plant, ctx = self._plant, arm_context
        if ctx is None:
            ctx = plant.CreateDefaultContext()
            plant.SetPositions(ctx, self._robot.arm, q_arm)
        palm = self._robot.palm_body.body_frame()
        J_full = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, palm,
                                                   PALM_CENTER_P, plant.world_frame(),
                                                   plant.world_frame())
        J = J_full[:, self._arm_v_idx]  # rows: [ω; v]
        V_wv = np.concatenate([V[3:6], V[0:3]])
        p = plant.CalcPointsPositions(ctx, palm, PALM_CENTER_P.reshape(3, 1),
                                      plant.world_frame()).ravel()
        dt = self._period * self._safety.barrier_steps
        v_lo = np.maximum(-self._v_max, (self._q_lo - q_arm) / dt)
        v_hi = np.minimum(self._v_max, (self._q_hi - q_arm) / dt)
        v_lo, v_hi = np.minimum(v_lo, 0.0), np.maximum(v_hi, 0.0)  # outside: no further out
        a_lo = np.minimum(self._box_lo - p, 0.0)
        a_hi = np.maximum(self._box_hi - p, 0.0)
        v, ok = self._qp.solve(J, V_wv, v_lo, v_hi, J[3:6] * dt, a_lo, a_hi)
        v_free = self._qp.unconstrained(J, V_wv)
        intervened = (not ok) or float(np.max(np.abs(v - v_free))) > INTERVENTION_TOL
        return v, intervened

    def _update(self, context, discrete_state) -> None:
        a = np.asarray(self._actions.Eval(context), float)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"non-finite action {a.tolist()}")
        a = np.clip(a, -1.0, 1.0)
        x = self._state_in.Eval(context)
        q_arm = x[self._arm_q_idx]
        V = np.concatenate([a[0:3] * MAX_LINEAR, a[3:6] * MAX_ANGULAR])
        v, intervened = self.filter_twist(q_arm, V, self._arm_kinematics.Eval(context))
        discrete_state.get_mutable_vector(self._arm_state).SetFromVector(
            np.concatenate([q_arm + v * self._period, v]))
        discrete_state.get_mutable_vector(self._hand_state).SetFromVector(
            np.concatenate([self.hand_targets(a[6:]), np.zeros(20)]))
        counts = context.get_discrete_state(self._count_state).get_value().copy()
        counts[0] += float(intervened)
        counts[1] = float(intervened)
        discrete_state.get_mutable_vector(self._count_state).SetFromVector(counts)

    def _calc_count(self, context, output: BasicVector) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._count_state).get_value()[0])

    def _calc_last(self, context, output: BasicVector) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._count_state).get_value()[1])

    def reset(self, context, plant_context) -> None:
        """Hold the plant's current configuration and zero the counters."""
        q_arm = self._plant.GetPositions(plant_context, self._robot.arm)
        hand_q = np.array([j.get_angle(plant_context) for j in self._robot.hand.actuated_joints])
        context.get_mutable_discrete_state(self._arm_state).SetFromVector(
            np.concatenate([q_arm, np.zeros(6)]))
        context.get_mutable_discrete_state(self._hand_state).SetFromVector(
            np.concatenate([hand_q, np.zeros(20)]))
        context.get_mutable_discrete_state(self._count_state).SetFromVector(np.zeros(2))
