"""The environment station: same ports as build_station, a settable locked object base,
crop boxes that contain the objects."""

import dataclasses

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator

from dart_drake.families import family_names, get_family
from dart_drake.models.objects.poses import nominal_pose, pose_noise, sample_object_pose
from dart_drake.models.objects.registry import instance_model, joint_targets, list_instances
from dart_drake.systems.scenario import Scenario
from dart_drake.systems.settable_pose import object_pose, set_object_pose
from dart_drake.systems.station import build_station


def _ports(diagram) -> list[str]:
    return sorted([diagram.get_input_port(i).get_name() for i in range(diagram.num_input_ports())]
                  + [diagram.get_output_port(i).get_name()
                     for i in range(diagram.num_output_ports())])


def build_env_station(scenario: Scenario):
    """The env's station: the scenario with the object on a locked planar base."""
    return build_station(dataclasses.replace(scenario, object_base="planar"))


def test_same_ports_as_the_station():
    scenario = Scenario(object_instance="laptop/seen/000")
    assert _ports(build_env_station(scenario).diagram) == _ports(build_station(scenario).diagram)


def test_no_collision_geometry_left_on_the_world_tree():
    """Drake #24773: locked joints + contact with World geometry segfault; the floor
    lives on a locked body and anchored robot geometry is filtered."""
    station = build_env_station(Scenario(object_instance="laptop/seen/000"))
    plant = station.plant
    assert plant.GetCollisionGeometriesForBody(plant.world_body()) == []
    inspector = station.scene_graph.model_inspector()
    floor = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("floor"))
    fingers = plant.GetCollisionGeometriesForBody(station.robot.hand.finger_bodies["ff"][2])
    base = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("ur10e_base"))
    assert not inspector.CollisionFiltered(floor[0], fingers[0])  # fingers touch the floor
    assert inspector.CollisionFiltered(floor[0], plant.GetCollisionGeometriesForBody(
        station.obj.base_body)[0])
    assert all(inspector.CollisionFiltered(base[0], g) for g in floor + fingers)


_SWEEP = """
import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from dart_drake.systems.settable_pose import set_object_pose
from dart_drake.systems.scenario import Scenario
from dart_drake.systems.station import build_station
st = build_station(Scenario(object_instance="laptop/seen/000", object_base="planar"))
sim = Simulator(st.diagram); ctx = sim.get_mutable_context()
pc = st.plant.GetMyMutableContextFromRoot(ctx)
set_object_pose(st, pc, RigidTransform([0.8, 0, 0]))
st.diagram.GetInputPort("arm.desired_state").FixValue(
    ctx, st.plant.GetPositionsAndVelocities(pc, st.robot.arm))
hq = [j.get_angle(pc) for j in st.robot.hand.actuated_joints]
st.diagram.GetInputPort("hand.desired_state").FixValue(ctx, np.r_[hq, np.zeros(20)])
st.plant.SetVelocities(pc, st.robot.arm, np.full(6, 50.0))  # the arm sweeps into the floor
sim.AdvanceTo(0.04)
print("survived")
"""


def test_arm_sweeping_into_the_floor_does_not_crash_the_process():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _SWEEP], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0 and "survived" in out.stdout, (out.returncode, out.stderr[-2000:])


def _pushed_object(locked: bool) -> tuple[np.ndarray, np.ndarray]:
    station = build_env_station(Scenario(object_instance="toilet/seen/000"))
    plant = station.plant
    sim = Simulator(station.diagram)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    X = RigidTransform(RollPitchYaw(0, 0, 0.3), [0.9, 0.1, 0.0])
    set_object_pose(station, pc, X)
    if not locked:
        station.base_joint.Unlock(pc)
    np.testing.assert_allclose(object_pose(station, pc).GetAsMatrix34(), X.GetAsMatrix34(),
                               atol=1e-12)
    station.diagram.GetInputPort("arm.desired_state").FixValue(
        ctx, plant.GetPositionsAndVelocities(pc, station.robot.arm))
    hq = [j.get_angle(pc) for j in station.robot.hand.actuated_joints]
    station.diagram.GetInputPort("hand.desired_state").FixValue(ctx, np.r_[hq, np.zeros(20)])
    push = ExternallyAppliedSpatialForce()
    push.body_index = station.obj.base_body.index()
    push.F_Bq_W = SpatialForce([0, 0, 30.0], [200.0, 0, 0])  # 200 N along +x, 30 N·m yaw
    plant.get_applied_spatial_force_input_port().FixValue(pc, [push])
    sim.AdvanceTo(0.5)
    return X.translation(), object_pose(station, pc).translation()


def test_locked_planar_base_holds_the_object_against_a_push():
    before, after = _pushed_object(locked=True)
    np.testing.assert_allclose(after, before, atol=1e-9)
    before, after = _pushed_object(locked=False)  # control: the lock is what holds it
    assert np.linalg.norm(after - before) > 0.05


def test_pose_is_state_and_unreachable_poses_are_refused():
    station = build_env_station(Scenario(object_instance="faucet/seen/000"))
    ctx = station.plant.CreateDefaultContext()
    rng = np.random.default_rng(0)
    for _ in range(5):
        X = sample_object_pose("faucet", rng)
        set_object_pose(station, ctx, X)
        assert station.base_joint.is_locked(ctx)
        np.testing.assert_allclose(object_pose(station, ctx).GetAsMatrix34(),
                                   X.GetAsMatrix34(), atol=1e-12)
        # the pose travels in the state vector
        other = station.plant.CreateDefaultContext()
        station.plant.SetPositionsAndVelocities(
            other, station.plant.GetPositionsAndVelocities(ctx))
        np.testing.assert_allclose(object_pose(station, other).GetAsMatrix34(),
                                   X.GetAsMatrix34(), atol=1e-12)
    with pytest.raises(ValueError, match="planar"):
        set_object_pose(station, ctx, RigidTransform([0.8, 0, 0.1]))
    with pytest.raises(ValueError, match="planar"):
        set_object_pose(station, ctx, RigidTransform(RollPitchYaw(0.2, 0, 0), [0.8, 0, 0]))


def test_floating_bucket_pose_is_its_free_pose():
    station = build_env_station(Scenario(object_instance="bucket/seen/000"))
    assert station.base_joint is None
    ctx = station.plant.CreateDefaultContext()
    X = sample_object_pose("bucket", np.random.default_rng(1))
    set_object_pose(station, ctx, X)
    np.testing.assert_allclose(object_pose(station, ctx).GetAsMatrix34(), X.GetAsMatrix34(),
                               atol=1e-12)


def test_the_free_bucket_stands_on_the_locked_floor_as_on_the_station_floor():
    rest = {}
    for name, builder in (("env", build_env_station), ("station", build_station)):
        station = builder(Scenario(object_instance="bucket/seen/000"))
        plant = station.plant
        sim = Simulator(station.diagram)
        ctx = sim.get_mutable_context()
        pc = plant.GetMyMutableContextFromRoot(ctx)
        if name == "env":
            set_object_pose(station, pc, station.scenario.object_pose.GetDeterministicValue())
        station.diagram.GetInputPort("arm.desired_state").FixValue(
            ctx, plant.GetPositionsAndVelocities(pc, station.robot.arm))
        hq = [j.get_angle(pc) for j in station.robot.hand.actuated_joints]
        station.diagram.GetInputPort("hand.desired_state").FixValue(ctx, np.r_[hq, np.zeros(20)])
        sim.AdvanceTo(1.0)
        rest[name] = station.obj.base_body.EvalPoseInWorld(pc).translation()
    assert abs(rest["env"][2]) < 1e-3  # it did not fall through the floor
    np.testing.assert_allclose(rest["env"], rest["station"], atol=1e-5)


def _corners(lo, hi) -> np.ndarray:
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                     for z in (lo[2], hi[2])])


@pytest.mark.parametrize("family", sorted(family_names()))
def test_crop_box_contains_the_object_under_the_pose_noise(family):
    view = get_family(family).view
    boxes = []
    for iid in list_instances(family, "seen") + list_instances(family, "unseen"):
        q0, q1 = joint_targets(iid)
        boxes.append(instance_model(iid).bounding_box((q0, 0.5 * (q0 + q1), q1)))
    corners = np.concatenate([_corners(lo, hi) for lo, hi in boxes])
    noise = pose_noise(family)
    nominal = nominal_pose(family).translation()
    extremes = [RigidTransform(RollPitchYaw(0, 0, yaw), nominal + [dx, dy, 0])
                for dx in (noise.xy_low, noise.xy_high) for dy in (noise.xy_low, noise.xy_high)
                for yaw in np.linspace(-noise.yaw, noise.yaw, 9)]
    for X in extremes:
        p = X.multiply(corners.T).T
        p[:, 2] = np.maximum(p[:, 2], view.crop_lower[2])  # points on the floor are dropped
        assert np.all(p >= np.array(view.crop_lower) - 1e-9), (family, X.translation())
        assert np.all(p <= np.array(view.crop_upper) + 1e-9), (family, X.translation())
    # the camera looks at the box's interior
    assert np.all(np.array(view.target) > view.crop_lower)
    assert np.all(np.array(view.target) < view.crop_upper)
