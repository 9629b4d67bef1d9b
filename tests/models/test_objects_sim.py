"""Every committed instance simulates in a discrete SAP plant (4 ms): at rest it does
not drift, a lid left at an intermediate angle stays there, a lid released while
moving stops within a few degrees, and a PD drive on the functional joint moves it
from start to goal."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Box
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import PdControllerGains, PrismaticJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from dart_drake.models.objects.registry import add_object, all_instances, joint_targets

ALL = all_instances()
X_WO = RigidTransform(RollPitchYaw(0.0, 0.0, 0.3), [0.8, 0.1, 0.0])


def _scene(instance_id: str, drive_to: float | None = None):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=0.004, discrete_contact_approximation="sap"), builder)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, -0.05]),
                                    Box(4.0, 4.0, 0.1), "floor", CoulombFriction(1.0, 1.0))
    handle = add_object(plant, instance_id, X_WO)
    if drive_to is not None:
        actuator = plant.AddJointActuator("drive", handle.joint, 50.0)
        # a drawer's slide has a damping of m / 0.1 s (5-15 N·s/m): a stiffer drive
        gains = (PdControllerGains(p=500.0, d=5.0) if isinstance(handle.joint, PrismaticJoint)
                 else PdControllerGains(p=5.0, d=0.2))
        actuator.set_controller_gains(gains)
    plant.Finalize()
    if drive_to is not None:
        builder.ExportInput(plant.get_desired_state_input_port(handle.model_instance), "xd")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ctx = simulator.get_mutable_context()
    if drive_to is not None:
        diagram.get_input_port(0).FixValue(ctx, np.array([drive_to, 0.0]))
    return simulator, plant, handle, plant.GetMyMutableContextFromRoot(ctx)


def test_instances_load_with_unique_names_in_one_plant():
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.004), DiagramBuilder())
    ids = ["toilet/seen/000", "toilet/seen/000", "laptop/unseen/003"]
    handles = [add_object(plant, i, RigidTransform([2.0 * k, 0, 0])) for k, i in enumerate(ids)]
    plant.Finalize()
    names = {plant.GetModelInstanceName(h.model_instance) for h in handles}
    assert len(names) == 3
    with pytest.raises(ValueError, match="name"):
        add_object(plant, "box/seen/000", RigidTransform(), name=names.pop())


@pytest.mark.parametrize("instance_id", ALL)
def test_at_rest_no_drift(instance_id):
    simulator, plant, h, ctx = _scene(instance_id)
    X0 = h.base_body.EvalPoseInWorld(ctx)
    assert h.joint_position(ctx) == pytest.approx(h.q_start)
    simulator.AdvanceTo(1.0)
    assert abs(h.joint_position(ctx) - h.q_start) < 0.01
    X1 = h.base_body.EvalPoseInWorld(ctx)
    assert np.linalg.norm(X1.translation() - X0.translation()) < 2e-3
    assert X1.rotation().multiply(X0.rotation().inverse()).ToAngleAxis().angle() < 0.01
    assert np.all(np.isfinite(plant.GetPositions(ctx)))


@pytest.mark.parametrize("instance_id", ALL)
def test_left_at_intermediate_angle_stays(instance_id):
    simulator, plant, h, ctx = _scene(instance_id)
    q_mid = 0.5 * (h.q_start + h.q_goal)
    h.set_joint_position(ctx, q_mid)
    simulator.AdvanceTo(1.0)
    # < 2° (a drawer: < 2 mm)
    assert abs(h.joint_position(ctx) - q_mid) < (
        0.002 if isinstance(h.joint, PrismaticJoint) else np.deg2rad(2.0))


@pytest.mark.parametrize("instance_id", ALL)
def test_released_while_moving_stops(instance_id):
    """Damping: a part let go at 1 rad/s mid-range coasts < 0.2 rad and comes to rest (a
    drawer let go at 0.3 m/s coasts < 0.05 m)."""
    simulator, plant, h, ctx = _scene(instance_id)
    q_mid = 0.5 * (h.q_start + h.q_goal)
    speed, coast = (0.3, 0.05) if isinstance(h.joint, PrismaticJoint) else (1.0, 0.2)
    h.set_joint_position(ctx, q_mid, speed if h.q_goal > h.q_start else -speed)
    simulator.AdvanceTo(1.0)
    assert abs(h.joint_position(ctx) - q_mid) < coast
    assert abs(h.joint.GetOneVelocity(ctx)) < 1e-2


@pytest.mark.parametrize("instance_id", ALL)
def test_pd_drive_moves_joint_from_start_to_goal(instance_id):
    _, q_goal = joint_targets(instance_id)
    simulator, plant, h, ctx = _scene(instance_id, drive_to=q_goal)
    simulator.AdvanceTo(2.0)
    q = h.joint_position(ctx)
    span = abs(h.q_goal - h.q_start)
    assert 1.0 - abs(q - h.q_goal) / span > 0.97, (q, h.q_start, h.q_goal)


def test_locked_base_can_be_moved_per_context_and_stays():
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=0.004, discrete_contact_approximation="sap"), builder)
    h = add_object(plant, "toilet/seen/004", X_WO, base="planar")
    with pytest.raises(ValueError, match="base"):
        add_object(plant, "toilet/seen/004", X_WO, base="glued")
    plant.Finalize()
    simulator = Simulator(builder.Build())
    ctx = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    assert h.base_body.EvalPoseInWorld(ctx).IsNearlyEqualTo(X_WO, 1e-12)
    X_new = RigidTransform(RollPitchYaw(0.0, 0.0, -0.5), [0.9, -0.2, 0.0])
    h.set_pose(ctx, X_new)
    h.lock_base(ctx)
    h.joint.set_angle(ctx, 0.7)
    simulator.AdvanceTo(1.0)  # no floor: only the lock holds the toilet up
    assert h.base_body.EvalPoseInWorld(ctx).IsNearlyEqualTo(X_new, 1e-9)
    assert h.joint_position(ctx) == pytest.approx(0.7, abs=1e-6)
    with pytest.raises(ValueError, match="planar"):  # tilted: not an (x, y, yaw) pose
        h.set_pose(ctx, RigidTransform(RollPitchYaw(0.2, 0.0, 0.0), [0.9, -0.2, 0.0]))
    welded = _scene("toilet/seen/004")[2]
    with pytest.raises(ValueError, match="set_pose"):
        welded.set_pose(ctx, X_new)
