"""Dense rewards: known answers of DexArt's three-stage formulas, and the LeafSystem on a
real station against kinematics computed independently."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from dart_drake.families import family_names, get_family
from dart_drake.models.objects.poses import nominal_pose
from dart_drake.models.robot import PALM_CENTER_P
from dart_drake.systems.command import MAX_LINEAR
from dart_drake.systems.rewards import (
    TERM_NAMES,
    RewardConfig,
    RewardInputs,
    TaskRewardSystem,
    dense_reward_terms,
    stage,
)
from dart_drake.systems.scenario import Scenario
from dart_drake.systems.settable_pose import set_object_pose
from dart_drake.systems.station import build_station
from dart_drake.tasks import make_task
from dart_drake.tasks.base import ContactSummary


def _x(**kw) -> RewardInputs:
    base = dict(palm_distance=0.35, progress=0.0, progress_raw=0.0, success=False,
                fingers_on_functional=0, palm_on_functional=False,
                hand_parts_on_rest=0, robot_qvel=np.zeros(30), cartesian_error=0.0,
                step=10, horizon=250)
    base.update(kw)
    return RewardInputs(**base)


def _nonzero(terms: dict) -> dict:
    return {k: v for k, v in terms.items() if v != 0.0}


def test_every_family_has_a_reward_and_all_terms_are_reported():
    assert set(family_names()) == {"toilet", "laptop", "faucet", "bucket", "trashcan", "box",
                                   "dispenser", "drawer"}
    terms = dense_reward_terms(get_family("laptop").reward, _x())
    assert tuple(terms) == TERM_NAMES


def test_stage1_reach_and_penalties_laptop():
    qvel = np.zeros(30)
    qvel[:3] = [2.0, -0.5, 0.3]  # clip(2) = 1
    t = dense_reward_terms(get_family("laptop").reward, _x(palm_distance=0.35, robot_qvel=qvel,
                                                        cartesian_error=0.01))
    assert t["reach"] == pytest.approx(-0.035)
    assert t["action_penalty"] == pytest.approx(-0.01 * 0.01 * (1 + 0.25 + 0.09))
    assert t["controller_penalty"] == pytest.approx(-0.01 * 1e3 * 1e-4)
    assert set(_nonzero(t)) == {"reach", "action_penalty", "controller_penalty"}
    # the reach term saturates at 0.5 m
    far = dense_reward_terms(get_family("laptop").reward, _x(palm_distance=3.0))
    assert far["reach"] == pytest.approx(-0.05)


def test_firm_contact_rules_per_family():
    two_no_palm = _x(palm_distance=0.1, fingers_on_functional=2, palm_on_functional=False)
    assert stage(get_family("laptop").reward, two_no_palm) == 2  # laptop needs the palm
    assert stage(get_family("box").reward, two_no_palm) == 2
    assert stage(get_family("faucet").reward, two_no_palm) == 2
    assert stage(get_family("toilet").reward, two_no_palm) == 3  # toilet: two fingers suffice
    assert stage(get_family("trashcan").reward, two_no_palm) == 3
    with_palm = _x(palm_distance=0.1, fingers_on_functional=2, palm_on_functional=True)
    assert stage(get_family("laptop").reward, with_palm) == 3
    bucket = get_family("bucket").reward
    assert stage(bucket, _x(palm_distance=0.1, fingers_on_functional=2, progress=0.8)) == 2
    assert stage(bucket, _x(palm_distance=0.1, fingers_on_functional=3, progress=0.4)) == 2
    assert stage(bucket, _x(palm_distance=0.1, fingers_on_functional=3, progress=0.6)) == 3
    assert stage(get_family("laptop").reward, _x(palm_distance=0.21, fingers_on_functional=5,
                                              palm_on_functional=True)) == 1


def test_stage3_progress_early_success_and_arm_contact_laptop():
    x = _x(palm_distance=0.05, fingers_on_functional=3, palm_on_functional=True,
           progress=0.97, progress_raw=0.97, success=True,
           arm_links_on_object=1, step=100)
    t = _nonzero(dense_reward_terms(get_family("laptop").reward, x))
    assert t == pytest.approx({"contact": 0.2, "arm_contact": -0.1, "progress": 0.97,
                               "early_success": 150 * 1.2 * 0.97})
    # paid once: a later step of the same episode does not collect it again
    later = _nonzero(dense_reward_terms(get_family("laptop").reward, _x(
        **{**x.__dict__, "step": 101, "early_success_paid": True})))
    assert "early_success" not in later and later["progress"] == pytest.approx(0.97)


def test_arm_contact_counts_links_except_for_the_bucket():
    # DexArt: −0.1 per arm link touching the object; its bucket: −0.1 if any does
    x = _x(palm_distance=0.05, arm_links_on_object=3)
    for family in ("laptop", "faucet", "toilet", "box", "trashcan", "dispenser"):
        assert dense_reward_terms(get_family(family).reward, x)["arm_contact"] == pytest.approx(
            -0.3), family
    bucket = _x(palm_distance=0.05, arm_links_on_object=3)
    assert dense_reward_terms(get_family("bucket").reward, bucket)["arm_contact"] == pytest.approx(
        -0.1)


def test_stage_distance_is_0_2_m_for_every_family():
    # DexArt's laptop/faucet/bucket value; its toilet's 0.1 m is not used (docs/tasks.md)
    for family, spec in ((f, get_family(f).reward) for f in family_names()):
        assert stage(spec, _x(palm_distance=0.19)) == 2, family
        assert stage(spec, _x(palm_distance=0.21)) == 1, family


def test_stage2_contact_and_negative_progress_toilet():
    x = _x(palm_distance=0.1, fingers_on_functional=1, progress_raw=-0.2,
           arm_links_on_object=1)
    t = _nonzero(dense_reward_terms(get_family("toilet").reward, x))
    assert t == pytest.approx({"arm_contact": -0.1, "negative_progress": -0.1})
    # faucets have no negative-progress term
    assert "negative_progress" not in _nonzero(dense_reward_terms(get_family("faucet").reward, x))


def test_penalty_scales_per_family():
    qvel = np.full(30, 0.5)
    expected = {"laptop": 0.01, "box": 0.01, "faucet": 0.01, "dispenser": 0.01,
                "toilet": 0.005, "trashcan": 0.005, "bucket": 0.1}
    for family, c in expected.items():
        t = dense_reward_terms(get_family(family).reward, _x(robot_qvel=qvel, cartesian_error=0.02))
        assert t["action_penalty"] == pytest.approx(-c * 0.01 * 30 * 0.25), family
        assert t["controller_penalty"] == pytest.approx(-c * 1e3 * 0.02**2), family


def test_faucet_progress_is_the_turned_angle():
    x = _x(palm_distance=0.1, fingers_on_functional=2, palm_on_functional=True, progress=1.6,
           success=True, step=200)
    t = dense_reward_terms(get_family("faucet").reward, x)
    assert t["progress"] == pytest.approx(1.6)
    assert t["early_success"] == pytest.approx(50 * 1.2 * 1.6)


def test_bucket_terms_by_stage():
    spec = get_family("bucket").reward
    s1 = _nonzero(dense_reward_terms(spec, _x(palm_distance=0.4, palm_normal_z=-1.0,
                                               hand_parts_on_rest=3)))
    assert s1 == pytest.approx({"reach": -0.04})  # DexArt overwrites with the reach term
    s2 = _nonzero(dense_reward_terms(spec, _x(
        palm_distance=0.1, fingers_on_functional=2, palm_on_functional=True, progress=0.4,
        palm_normal_z=-0.5, hand_parts_on_rest=1, object_speed=2.0)))
    assert s2 == pytest.approx({"palm_down": 0.1, "base_touch": -0.2 / 6,
                                "handle_progress": 0.2, "finger_touch": 0.2 * 0.4 * 3 / 6,
                                "object_velocity": -0.02})
    s3 = _nonzero(dense_reward_terms(spec, _x(
        palm_distance=0.1, fingers_on_functional=4, progress=0.9, palm_normal_z=-1.0,
        palm_dz=0.004, lift=0.15, success=True, step=100)))
    assert s3 == pytest.approx({"palm_down": 0.2, "contact": 0.2, "handle_progress": 0.45,
                                "finger_touch": 0.2 * 0.9 * 4 / 6, "lift_palm": 0.4,
                                "lift_height": 5.0})  # and no early-success bonus
    high = _nonzero(dense_reward_terms(spec, _x(palm_distance=0.1, fingers_on_functional=4,
                                                progress=0.9, palm_dz=0.01, lift=0.35)))
    assert "lift_palm" not in high and "lift_height" not in high


def test_mpr_term_is_clipped_and_off_by_default():
    x = _x(mpo_distance=0.05)
    assert dense_reward_terms(get_family("laptop").reward, x)["mpr"] == 0.0
    on = RewardConfig(mpr_weight=0.5, mpr_max=10.0)
    assert dense_reward_terms(get_family("laptop").reward, x, on)["mpr"] == pytest.approx(5.0)
    x = _x(mpo_distance=0.4)
    assert dense_reward_terms(get_family("laptop").reward, x, on)["mpr"] == pytest.approx(1.25)
    assert dense_reward_terms(get_family("laptop").reward, _x(), on)["mpr"] == 0.0  # no MPO


@pytest.mark.parametrize("field,value", [("mpr_weight", -1.0), ("mpr_max", 0.0),
                                         ("r_phi", np.inf)])
def test_reward_config_validation(field, value):
    with pytest.raises(ValueError, match=field):
        RewardConfig(**{field: value})


class _FirmSuccessTask:
    """The real task, except that the handle is where the palm is, the hand always has
    firm contact and the task is solved: every step is stage 3 with success true."""

    def __init__(self, task):
        self._task = task

    def __getattr__(self, name):
        return getattr(self._task, name)

    def contact_summary(self, plant_context, contacts=None):
        return ContactSummary(frozenset({"ff", "mf", "th"}), True, frozenset({"ff", "mf", "th"}),
                              True, False, False)

    def is_success(self, plant_context):
        return True

    def handle_position(self, plant_context):
        return self._task.palm_position(plant_context)


def _reward_diagram(task_wrapper=None, config=None, joint_fraction=0.0, X_WBase=None):
    """The laptop station + TaskRewardSystem with the arm and hand held where they are,
    the screen ``joint_fraction`` of the way from closed to open."""
    station = build_station(Scenario(object_instance="laptop/seen/000", object_base="planar"))
    plant, robot = station.plant, station.robot
    task = make_task(plant, station.obj, robot.palm_body, robot.hand.finger_bodies,
                     robot.arm_bodies, PALM_CENTER_P)
    if task_wrapper is not None:
        task = task_wrapper(task)
    builder = DiagramBuilder()
    st = builder.AddSystem(station.diagram)
    rs = builder.AddSystem(TaskRewardSystem(task, robot, horizon=250, config=config,
                                            X_WBase=X_WBase))
    builder.Connect(st.GetOutputPort("plant_state"), rs.GetInputPort("plant_state"))
    builder.Connect(st.GetOutputPort("contact_results"), rs.GetInputPort("contact_results"))
    builder.ExportInput(rs.GetInputPort("actions"), "actions")
    builder.ExportInput(rs.GetInputPort("mpo"), "mpo")
    builder.ExportInput(st.GetInputPort("arm.desired_state"), "arm")
    builder.ExportInput(st.GetInputPort("hand.desired_state"), "hand")
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    set_object_pose(station, pc, nominal_pose("laptop"))
    obj = station.obj
    obj.joint.set_angle(pc, obj.q_start + joint_fraction * (obj.q_goal - obj.q_start))
    diagram.GetInputPort("arm").FixValue(ctx, plant.GetPositionsAndVelocities(pc, robot.arm))
    hq = np.array([j.get_angle(pc) for j in robot.hand.actuated_joints])
    diagram.GetInputPort("hand").FixValue(ctx, np.concatenate([hq, np.zeros(20)]))
    diagram.GetInputPort("actions").FixValue(ctx, np.zeros(26))
    diagram.GetInputPort("mpo").FixValue(ctx, np.zeros(4))
    return sim, rs, pc, station


def test_reward_system_pays_the_early_success_bonus_once_per_episode():
    sim, rs, pc, _ = _reward_diagram(_FirmSuccessTask, joint_fraction=0.97)
    ctx = sim.get_mutable_context()
    rctx = rs.GetMyMutableContextFromRoot(ctx)
    rs.reset(rctx, pc)
    sim.Initialize()
    paid = []
    for k in range(1, 4):
        sim.AdvanceTo(0.04 * k)
        terms = rs.GetOutputPort("reward_terms").Eval(rctx)
        assert rs.GetOutputPort("stage").Eval(rctx)[0] == 3.0
        paid.append(terms["early_success"])
    progress = rs.GetOutputPort("reward_terms").Eval(rctx)["progress"]
    assert paid[0] == pytest.approx((250 - 1) * 1.2 * progress) and paid[0] != 0.0
    assert paid[1:] == [0.0, 0.0]
    ctx.SetTime(0.0)  # a new episode (as the env's reset: time 0) pays again
    rs.reset(rctx, pc)
    sim.Initialize()
    sim.AdvanceTo(0.04)
    assert rs.GetOutputPort("reward_terms").Eval(rctx)["early_success"] != 0.0


def test_reward_system_on_the_station_matches_independent_kinematics():
    sim, rs, pc, station = _reward_diagram(config=RewardConfig(mpr_weight=1.0))
    diagram, ctx = sim.get_system(), sim.get_mutable_context()
    plant, robot = station.plant, station.robot
    action = np.zeros(26)
    action[2] = 0.5  # commands 0.25 m/s up, which the held arm does not follow
    diagram.GetInputPort("actions").FixValue(ctx, action)
    mpo = np.array([0.8, 0.0, 0.3])
    diagram.GetInputPort("mpo").FixValue(ctx, np.concatenate([mpo, [1.0]]))
    rs.reset(rs.GetMyMutableContextFromRoot(ctx), pc)
    sim.Initialize()
    p0 = plant.CalcPointsPositions(pc, robot.palm_body.body_frame(), PALM_CENTER_P.reshape(3, 1),
                                   plant.world_frame()).ravel()
    sim.AdvanceTo(0.04)
    rctx = rs.GetMyContextFromRoot(ctx)
    terms = rs.GetOutputPort("reward_terms").Eval(rctx)
    p1 = plant.CalcPointsPositions(pc, robot.palm_body.body_frame(), PALM_CENTER_P.reshape(3, 1),
                                   plant.world_frame()).ravel()
    handle = station.obj.grasp_frame.CalcPoseInWorld(pc).translation()
    d = np.linalg.norm(p1 - handle)
    assert d > 0.2  # the home pose is stage 1
    assert terms["reach"] == pytest.approx(-0.1 * min(d, 0.5), rel=1e-9)
    err = np.linalg.norm(p1 - p0 - np.array([0, 0, 0.5 * MAX_LINEAR * 0.04]))
    assert terms["controller_penalty"] == pytest.approx(-0.01 * 1e3 * err**2, rel=1e-6)
    assert terms["mpr"] == pytest.approx(min(1.0 / np.linalg.norm(p1 - mpo), 10.0), rel=1e-9)
    assert rs.GetOutputPort("r_env").Eval(rctx)[0] == pytest.approx(sum(terms.values()))
    assert rs.GetOutputPort("stage").Eval(rctx)[0] == 1.0


def test_mpr_reads_the_mpo_in_the_robot_base_frame():
    # The same world point given in a base frame shifted by +1 m in x and turned by 90°
    # about z must give the same r_MPR as in an identity base frame.
    from pydrake.math import RigidTransform, RotationMatrix

    point_W = np.array([0.8, 0.05, 0.3])
    X_WB = RigidTransform(RotationMatrix.MakeZRotation(np.pi / 2), [1.0, 0.0, 0.0])
    values = []
    for X, mpo in ((None, point_W), (X_WB, X_WB.inverse().multiply(point_W))):
        sim, rs, pc, _ = _reward_diagram(config=RewardConfig(mpr_weight=1.0), X_WBase=X)
        ctx = sim.get_mutable_context()
        sim.get_system().GetInputPort("mpo").FixValue(ctx, np.concatenate([mpo, [1.0]]))
        rs.reset(rs.GetMyMutableContextFromRoot(ctx), pc)
        sim.Initialize()
        sim.AdvanceTo(0.04)
        values.append(rs.GetOutputPort("reward_terms").Eval(rs.GetMyContextFromRoot(ctx))["mpr"])
    assert values[0] > 0.0 and values[1] == pytest.approx(values[0], rel=1e-12)
