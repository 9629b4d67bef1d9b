"""The action interface and its safety filter, in closed loop with the station."""

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from dart_drake.models.robot import PALM_CENTER_P
from dart_drake.systems.command import (
    DLS_DAMPING,
    FEASIBILITY_TOL,
    MAX_ANGULAR,
    MAX_LINEAR,
    CommandSystem,
    DlsSafetyQp,
    SafetyConfig,
    qp_violation,
)
from dart_drake.systems.scenario import Scenario
from dart_drake.systems.station import build_station


def _far_object() -> Scenario:
    s = Scenario()
    s.object_pose.translation = [3.0, 3.0, 0.0]
    return s


@pytest.fixture
def station():
    # A diagram can be built into one parent only: a fresh station per test.
    return build_station(_far_object())


def _loop(station, action, safety=None):
    builder = DiagramBuilder()
    st = builder.AddSystem(station.diagram)
    cmd = builder.AddSystem(CommandSystem(station.plant, station.robot, safety=safety))
    src = builder.AddSystem(ConstantVectorSource(np.asarray(action, float)))
    builder.Connect(src.get_output_port(), cmd.GetInputPort("actions"))
    builder.Connect(st.GetOutputPort("plant_state"), cmd.GetInputPort("plant_state"))
    builder.Connect(cmd.GetOutputPort("arm.desired_state"),
                    st.GetInputPort("arm.desired_state"))
    builder.Connect(cmd.GetOutputPort("hand.desired_state"),
                    st.GetInputPort("hand.desired_state"))
    sim = Simulator(builder.Build())
    sim.Initialize()
    return sim, cmd


def _palm(station, sim):
    ctx = station.plant.GetMyContextFromRoot(sim.get_context())
    return station.plant.CalcPointsPositions(ctx, station.robot.palm_body.body_frame(),
                                             PALM_CENTER_P.reshape(3, 1),
                                             station.plant.world_frame()).ravel()


def _count(cmd, sim) -> float:
    return cmd.GetOutputPort("safety_interventions").Eval(
        cmd.GetMyContextFromRoot(sim.get_context()))[0]


def test_linear_command_moves_palm_at_commanded_velocity(station):
    a = np.zeros(26)
    a[6:] = _hold_hand(station)
    a[1] = 0.4  # +y at 0.2 m/s
    sim, cmd = _loop(station, a)
    p0 = _palm(station, sim)
    sim.AdvanceTo(0.5)
    d = _palm(station, sim) - p0
    expected = np.array([0.0, 0.4 * MAX_LINEAR * 0.5, 0.0])
    # PD lag costs about one control period of motion.
    assert np.linalg.norm(d - expected) < 0.3 * np.linalg.norm(expected), d
    assert _count(cmd, sim) == 0


def _hold_hand(station) -> np.ndarray:
    """Hand actions that keep every hand joint (the wrist among them) where it starts."""
    joints = station.robot.hand.actuated_joints
    lo = np.array([j.position_lower_limit() for j in joints])
    hi = np.array([j.position_upper_limit() for j in joints])
    q = np.array([j.get_default_angle() for j in joints])
    return 2.0 * (q - lo) / (hi - lo) - 1.0


def test_zero_twist_holds_the_palm(station):
    a = np.zeros(26)
    a[6:] = _hold_hand(station)
    sim, cmd = _loop(station, a)
    p0 = _palm(station, sim)
    sim.AdvanceTo(1.0)
    assert np.linalg.norm(_palm(station, sim) - p0) < 2e-3


def test_table_clearance_is_enforced_and_counted(station):
    a = np.zeros(26)
    a[6:] = _hold_hand(station)
    a[2] = -1.0  # straight down at 0.5 m/s for 2 s: would pass 0.4 m below the table
    safety = SafetyConfig(table_clearance=0.25)
    sim, cmd = _loop(station, a, safety)
    lowest = np.inf
    for t in np.arange(0.1, 2.0 + 1e-9, 0.1):
        sim.AdvanceTo(t)
        lowest = min(lowest, _palm(station, sim)[2])
    assert lowest > 0.25 - 0.01, lowest
    assert lowest < 0.25 + 0.03, "the palm never reached the clearance plane"
    assert _count(cmd, sim) > 10


def test_unconstrained_solution_is_damped_least_squares(station):
    cmd = CommandSystem(station.plant, station.robot)
    q = station.plant.GetPositions(station.plant.CreateDefaultContext(), station.robot.arm)
    V = np.array([0.05, -0.02, 0.03, 0.1, 0.0, -0.1])
    v, intervened = cmd.filter_twist(q, V)
    assert not intervened
    # Independent reference: a finite-difference Jacobian of the palm pose.
    plant = station.plant
    ctx = plant.CreateDefaultContext()
    frame = station.robot.palm_body.body_frame()

    def pose(qa):
        plant.SetPositions(ctx, station.robot.arm, qa)
        X = plant.CalcRelativeTransform(ctx, plant.world_frame(), frame)
        return X.rotation().matrix(), X @ PALM_CENTER_P

    R0, p0 = pose(q)
    J = np.zeros((6, 6))
    h = 1e-6
    for i in range(6):
        dq = q.copy()
        dq[i] += h
        R1, p1 = pose(dq)
        W = (R1 @ R0.T - np.eye(3)) / h
        J[:3, i] = (p1 - p0) / h
        J[3:, i] = [W[2, 1], W[0, 2], W[1, 0]]
    v_ref = np.linalg.solve(J.T @ J + DLS_DAMPING**2 * np.eye(6), J.T @ V)
    np.testing.assert_allclose(v, v_ref, atol=1e-4)


def test_hand_action_spans_the_joint_ranges(station):
    cmd = CommandSystem(station.plant, station.robot)
    lo = np.array([j.position_lower_limit() for j in station.robot.hand.actuated_joints])
    hi = np.array([j.position_upper_limit() for j in station.robot.hand.actuated_joints])
    np.testing.assert_allclose(cmd.hand_targets(-np.ones(20)), lo)
    np.testing.assert_allclose(cmd.hand_targets(np.ones(20)), hi)
    np.testing.assert_allclose(cmd.hand_targets(np.zeros(20)), (lo + hi) / 2)


def test_non_finite_action_is_rejected(station):
    a = np.zeros(26)
    a[3] = np.nan
    sim, _ = _loop(station, a)
    with pytest.raises(ValueError, match="non-finite"):
        sim.AdvanceTo(0.1)


def test_safety_config_validation():
    with pytest.raises(ValueError, match="workspace_lo"):
        SafetyConfig(workspace_lo=[1.0, 0.0, 0.0], workspace_hi=[0.5, 1.0, 1.0])
    with pytest.raises(ValueError, match="table_clearance"):
        SafetyConfig(table_clearance=-0.1)


def _random_qp(rng):
    J = rng.normal(size=(6, 6))
    return dict(J=J, V=rng.normal(size=6), v_lo=-rng.uniform(0, 1, 6), v_hi=rng.uniform(0, 1, 6),
                Jp_dt=J[3:] * 0.12, a_lo=-rng.uniform(0, 0.05, 3), a_hi=rng.uniform(0, 0.05, 3))


def test_qp_answers_satisfy_every_bound():
    # casadi's qrqp alone returned infeasible "successes" on about a third of these
    # random QPs; the filter must never hand back a velocity outside its bounds.
    qp, rng = DlsSafetyQp(), np.random.default_rng(1)
    for _ in range(300):
        p = _random_qp(rng)
        v, ok = qp.solve(**p)
        assert ok
        assert qp_violation(v, p["v_lo"], p["v_hi"], p["Jp_dt"], p["a_lo"],
                            p["a_hi"]) <= FEASIBILITY_TOL


def test_qp_rejects_an_infeasible_answer_and_falls_back():
    class _Liar:
        """A solver that reports success at an infeasible point (as qrqp did)."""

        def __call__(self, **kw):
            return {"x": np.full(6, 10.0)}

        def stats(self):
            return {"success": True}

    qp = DlsSafetyQp()
    qp._solver = _Liar()
    p = _random_qp(np.random.default_rng(2))
    v, ok = qp.solve(**p)
    assert ok and not np.allclose(v, 10.0)  # the fallback's answer, not the liar's
    assert qp_violation(v, p["v_lo"], p["v_hi"], p["Jp_dt"], p["a_lo"],
                        p["a_hi"]) <= FEASIBILITY_TOL
    qp._fallback = _Liar()  # both fail: v = 0, which every bound admits
    v, ok = qp.solve(**p)
    assert not ok and np.array_equal(v, np.zeros(6))


def test_table_floor_holds_where_qrqp_broke_it(station):
    # The case found in review: qrqp reported success with the palm predicted 1.8 cm
    # below the 3 cm floor after the look-ahead.
    cmd = CommandSystem(station.plant, station.robot)
    q = np.array([2.8785329305317426, -1.6563916889138421, 2.4087873938623545,
                  -2.7675874123402324, -1.2533208530702324, 3.743823975179383])
    a = np.array([1.0, 1.0, -1.0, -1.0, -1.0, 1.0])
    V = np.concatenate([a[:3] * MAX_LINEAR, a[3:] * MAX_ANGULAR])
    v, intervened = cmd.filter_twist(q, V)
    plant, ctx = station.plant, station.plant.CreateDefaultContext()
    plant.SetPositions(ctx, station.robot.arm, q)
    J = plant.CalcJacobianTranslationalVelocity(
        ctx, JacobianWrtVariable.kV, station.robot.palm_body.body_frame(), PALM_CENTER_P,
        plant.world_frame(), plant.world_frame())[:, cmd._arm_v_idx]
    p = plant.CalcPointsPositions(ctx, station.robot.palm_body.body_frame(),
                                  PALM_CENTER_P.reshape(3, 1), plant.world_frame()).ravel()
    T = 0.04 * SafetyConfig().barrier_steps
    assert intervened and p[2] > 0.03
    assert (p + J @ v * T)[2] >= 0.03 - 1e-6
