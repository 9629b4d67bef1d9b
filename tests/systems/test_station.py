"""The station: ports, a simulated scripted motion, images, PD tracking, the Scenario."""

import dataclasses

import numpy as np
import pytest
from pydrake.common.yaml import yaml_dump_typed
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource

from dart_drake.systems import labels
from dart_drake.systems.scenario import Scenario, load_scenario
from dart_drake.systems.scripted_motion import make_scripted_motion
from dart_drake.systems.station import MakeStation, build_station

PORTS_IN = {"arm.desired_state", "hand.desired_state"}
PORTS_OUT = {"plant_state", "body_poses", "contact_results", "camera.depth_image",
             "camera.label_image", "X_WCamera"}


@pytest.fixture(scope="module")
def station():
    return build_station(Scenario())


def test_ports_and_name():
    diagram = MakeStation(Scenario())
    assert diagram.get_name() == "station"
    ins = {diagram.get_input_port(i).get_name() for i in range(diagram.num_input_ports())}
    outs = {diagram.get_output_port(i).get_name() for i in range(diagram.num_output_ports())}
    assert ins == PORTS_IN
    assert PORTS_OUT <= outs
    assert diagram.GetInputPort("arm.desired_state").size() == 12
    assert diagram.GetInputPort("hand.desired_state").size() == 40


def _deepest_penetration(plant, contacts, instance_a, instance_b) -> float:
    deepest = 0.0
    for i in range(contacts.num_point_pair_contacts()):
        info = contacts.point_pair_contact_info(i)
        pair = {plant.get_body(info.bodyA_index()).model_instance(),
                plant.get_body(info.bodyB_index()).model_instance()}
        if pair == {instance_a, instance_b} or (instance_a == instance_b and
                                                 pair == {instance_a}):
            deepest = max(deepest, info.point_pair().depth)
    return deepest


def test_scripted_motion_is_finite_and_shallow(station):
    motion = make_scripted_motion(station, descend=0.11)  # press onto the lid
    builder = DiagramBuilder()
    st = builder.AddSystem(station.diagram)
    arm = builder.AddSystem(TrajectorySource(motion.arm, 1, True))
    hand = builder.AddSystem(TrajectorySource(motion.hand, 1, True))
    builder.Connect(arm.get_output_port(), st.GetInputPort("arm.desired_state"))
    builder.Connect(hand.get_output_port(), st.GetInputPort("hand.desired_state"))
    sim = Simulator(builder.Build())
    sim.Initialize()
    plant = station.plant
    ctx = plant.GetMyContextFromRoot(sim.get_context())
    world = plant.world_body().model_instance()
    hand_i, obj_i = station.robot.hand_instance, station.obj.model_instance
    deepest_obj = deepest_floor = 0.0
    touched = False
    for t in np.arange(0.05, 2.0 + 1e-9, 0.05):
        sim.AdvanceTo(t)
        contacts = plant.get_contact_results_output_port().Eval(ctx)
        d = _deepest_penetration(plant, contacts, hand_i, obj_i)
        touched |= d > 0
        deepest_obj = max(deepest_obj, d)
        deepest_floor = max(deepest_floor, _deepest_penetration(plant, contacts, hand_i, world))
        assert np.all(np.isfinite(plant.GetPositionsAndVelocities(ctx))), t
    assert touched, "the scripted motion never brought the hand onto the object"
    assert deepest_obj < 0.005
    assert deepest_floor < 0.005
    # The palm ends up above the lid, where the motion sent it.
    palm = plant.EvalBodyPoseInWorld(ctx, station.robot.palm_body).translation()
    lid = plant.EvalBodyPoseInWorld(ctx, station.obj.functional_bodies[0]).translation()
    assert np.linalg.norm(palm[:2] - lid[:2]) < 0.1
    assert 0.0 < palm[2] - lid[2] < 0.1


def test_images_show_every_class(station):
    ctx = station.diagram.CreateDefaultContext()
    depth = station.diagram.GetOutputPort("camera.depth_image").Eval(ctx).data[..., 0]
    label = station.diagram.GetOutputPort("camera.label_image").Eval(ctx).data[..., 0]
    assert depth.shape == (64, 64)
    for k in (labels.FUNCTIONAL, labels.OBJECT, labels.HAND, labels.ARM):
        assert np.count_nonzero(label == k) > 0, f"label {k} not in view"
    on_object = (label == labels.FUNCTIONAL) | (label == labels.OBJECT)
    assert np.all(np.isfinite(depth[on_object]))
    # The camera is ~1.2 m from the box: object depths are plausible.
    assert 0.6 < np.median(depth[on_object]) < 2.0


def _step_tracking_errors(station, step: float = 0.2) -> tuple[np.ndarray, np.ndarray]:
    plant = station.plant
    ctx0 = plant.CreateDefaultContext()
    arm_q0 = plant.GetPositions(ctx0, station.robot.arm)
    joints = station.robot.hand.actuated_joints
    hand_q0 = np.array([j.get_default_angle() for j in joints])
    lo = np.array([j.position_lower_limit() for j in joints])
    hi = np.array([j.position_upper_limit() for j in joints])
    # Step towards the larger side of each joint's range, staying inside it.
    direction = np.where(hi - hand_q0 >= hand_q0 - lo, 1.0, -1.0)
    hand_target = np.clip(hand_q0 + direction * step, lo, hi)
    arm_target = arm_q0 + step
    builder = DiagramBuilder()
    st = builder.AddSystem(station.diagram)
    a = builder.AddSystem(ConstantVectorSource(np.concatenate([arm_target, np.zeros(6)])))
    h = builder.AddSystem(ConstantVectorSource(np.concatenate([hand_target, np.zeros(20)])))
    builder.Connect(a.get_output_port(), st.GetInputPort("arm.desired_state"))
    builder.Connect(h.get_output_port(), st.GetInputPort("hand.desired_state"))
    sim = Simulator(builder.Build())
    sim.AdvanceTo(1.0)
    ctx = plant.GetMyContextFromRoot(sim.get_context())
    arm_err = np.abs(plant.GetPositions(ctx, station.robot.arm) - arm_target)
    hand_q = np.array([j.get_angle(ctx) for j in joints])
    hand_err = np.abs(hand_q - hand_target)
    return arm_err / np.abs(arm_target - arm_q0), hand_err / np.abs(hand_target - hand_q0)


def test_pd_step_tracking_within_two_percent():
    # Raise the hand clear of everything so the step is free motion.
    station = build_station(Scenario(object_pose=_far_away()))
    arm_rel, hand_rel = _step_tracking_errors(station)
    assert np.all(arm_rel < 0.02), arm_rel
    assert np.all(hand_rel < 0.02), hand_rel


def _far_away():
    s = Scenario()
    pose = s.object_pose
    pose.translation = [3.0, 3.0, 0.0]
    return pose


def test_scenario_yaml_round_trip(tmp_path):
    s = Scenario(object_instance="laptop/unseen/050", object_q0=0.25)
    s.camera.width = 128
    f = tmp_path / "scenarios.yaml"
    f.write_text("mine:\n" + "\n".join("  " + line for line in
                                       yaml_dump_typed(s).splitlines()) + "\n")
    loaded = load_scenario(str(f), "mine")
    assert loaded.object_instance == "laptop/unseen/050"  # any index is an instance
    assert loaded.object_q0 == 0.25 and loaded.camera.width == 128
    assert yaml_dump_typed(loaded) == yaml_dump_typed(s)


@pytest.mark.parametrize("instance_id, match", [
    ("sofa/seen/003", "category"),  # unknown family
    ("laptop/seen/7", "look like"),  # index of fewer than 3 digits
    ("laptop/train/000", "split .train. is not one of"),  # not a split
    ("Laptop/seen/000", "look like"),
    ("laptop/seen/000 ", "look like"),
])
def test_load_scenario_rejects_a_bad_object_instance(tmp_path, instance_id, match):
    """A bad object_instance fails when the scenario loads, naming the field and value
    (not later, when the station is built)."""
    f = tmp_path / "bad.yaml"
    f.write_text(f"bad:\n  object_instance: {instance_id!r}\n")
    for make in (lambda: load_scenario(str(f), "bad"),
                 lambda: Scenario(object_instance=instance_id)):
        with pytest.raises(ValueError, match=match) as err:
            make()
        assert "object_instance" in str(err.value) and repr(instance_id) in str(err.value)


def test_scenario_has_no_seed(tmp_path):
    """The station is a function of the Scenario; the episode seed is the env's
    reset(seed), so a YAML ``random_seed`` is an unknown key."""
    assert "random_seed" not in {f.name for f in dataclasses.fields(Scenario)}
    f = tmp_path / "seeded.yaml"
    f.write_text("seeded:\n  random_seed: 7\n")
    with pytest.raises(RuntimeError, match="random_seed"):
        load_scenario(str(f), "seeded")


@pytest.mark.parametrize("kwargs, match", [
    ({"object_base": "glued"}, "object_base"),
    ({"object_base": "planar"}, "object_instance"),
    ({"arm_q0": [0.0] * 5}, "arm_q0"),
    ({"hand_q0": [0.0] * 3}, "hand_q0"),
    ({"object_instance": "sofa/seen/003"}, "object_instance 'sofa/seen/003'"),
])
def test_scenario_rejects_bad_values(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Scenario(**kwargs)


def test_scenario_rejects_non_sap_solver():
    s = Scenario()
    s.plant_config.discrete_contact_approximation = "tamsi"
    with pytest.raises(ValueError, match="tamsi"):
        s.__post_init__()
