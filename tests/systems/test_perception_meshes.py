"""The camera's cheap geometry (decimated hand meshes, one merged mesh per arm and
object link: ``merge_perception_per_body``) gives the same labeled cloud as the full meshes:
>= 95 % of the cloud's points within 3 mm of the full-mesh cloud (both ways) and >= 97 %
class agreement with the nearest full-mesh point. Measured (3 hand poses): toilet
0.977-0.981, box 0.951-0.957, trashcan 0.969-0.977, laptop >= 0.996; the bucket, whose
view has the hand largest, 0.933-0.948 (the previous camera geometry: 0.940-0.958), so
its bound is 0.93. The points off by more than 3 mm are all hand points, mostly at
silhouettes (3.6-16.6 mm off: the ray hits a neighbouring surface). On the robot's own
points alone >= 0.88 are within 3 mm; every point keeps its class (1.000)."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.geometry import Role
from pydrake.math import RigidTransform
from scipy.spatial import cKDTree

from dart_drake.envs.config import EnvConfig
from dart_drake.envs.diagram import env_scenario
from dart_drake.families import get_family
from dart_drake.models.objects.poses import nominal_pose
from dart_drake.systems import labels
from dart_drake.systems.point_cloud import PointCloudConfig, PointCloudSystem
from dart_drake.systems.settable_pose import set_object_pose
from dart_drake.systems.station import build_station

ROBOT_CLASSES = (2.0, 3.0)  # hand, arm


def _robot_bodies(station, with_object: bool = False):
    plant = station.plant
    instances = [station.robot.arm, station.robot.hand_instance]
    instances += [station.obj.model_instance] if with_object else []
    return [plant.get_body(b) for m in instances for b in plant.GetBodyIndices(m)]


def _use_full_meshes(station) -> int:
    """Give the robot's and the object's illustration geometry (the full meshes, the
    original primitives) the perception role instead of the camera stand-ins; returns
    the swapped count."""
    plant, sg = station.plant, station.scene_graph
    inspector, source = sg.model_inspector(), plant.get_source_id()
    n = 0
    for body in _robot_bodies(station, with_object=True):
        gids = plant.GetVisualGeometriesForBody(body)
        perception = [g for g in gids if inspector.GetPerceptionProperties(g) is not None]
        if not perception:
            continue
        props = type(inspector.GetPerceptionProperties(perception[0]))(
            inspector.GetPerceptionProperties(perception[0]))
        for g in perception:
            sg.RemoveRole(source, g, Role.kPerception)
        for g in gids:
            if g not in perception and inspector.GetIllustrationProperties(g) is not None:
                sg.AssignRole(source, g, props)
                n += 1
    return n


def _clouds(family: str, full: bool, poses: list[np.ndarray]) -> list[np.ndarray]:
    station = build_station(env_scenario(EnvConfig(family=family), f"{family}/seen/000"))
    if full:
        assert _use_full_meshes(station) > 20
    view = get_family(family).view
    pcs = PointCloudSystem.from_rgbd_sensor(station.sensor, PointCloudConfig(
        num_points=64 * 64, crop_lower=list(view.crop_lower), crop_upper=list(view.crop_upper)))
    pcs_ctx = pcs.CreateDefaultContext()
    ctx = station.diagram.CreateDefaultContext()
    plant_ctx = station.plant.GetMyMutableContextFromRoot(ctx)
    set_object_pose(station, plant_ctx, nominal_pose(family))
    sensor_ctx = station.sensor.GetMyContextFromRoot(ctx)
    out = []
    for q in poses:
        station.plant.SetPositions(plant_ctx, station.robot.hand_instance, q)
        pcs.get_depth_image_input_port().FixValue(
            pcs_ctx, station.sensor.depth_image_32F_output_port().Eval(sensor_ctx))
        pcs.get_label_image_input_port().FixValue(
            pcs_ctx, station.sensor.label_image_output_port().Eval(sensor_ctx))
        pcs.get_X_WCamera_input_port().FixValue(pcs_ctx, AbstractValue.Make(
            station.sensor.body_pose_in_world_output_port().Eval(sensor_ctx)))
        pcs.get_X_WBase_input_port().FixValue(pcs_ctx, AbstractValue.Make(RigidTransform()))
        n = int(pcs.GetOutputPort("num_valid_points").Eval(pcs_ctx)[0])
        out.append(pcs.get_point_cloud_output_port().Eval(pcs_ctx)[:n].copy())
    return out


def _agreement(a: np.ndarray, b: np.ndarray, robot_only: bool) -> tuple[float, float, int]:
    """Of a's points (or its robot points): the fraction within 3 mm of b, the fraction
    whose nearest b point has the same class, and their number."""
    keep = np.isin(a[:, 3], ROBOT_CLASSES) if robot_only else np.ones(len(a), bool)
    d, i = cKDTree(b[:, :3]).query(a[keep, :3])
    return float(np.mean(d <= 3e-3)), float(np.mean(b[i, 3] == a[keep, 3])), int(keep.sum())


@pytest.mark.parametrize("family, near_bound", [("toilet", 0.95), ("box", 0.95),
                                                ("bucket", 0.93), ("laptop", 0.95)])
def test_cheap_robot_geometry_keeps_the_labeled_cloud(family, near_bound):
    rng = np.random.default_rng(0)
    station = build_station(env_scenario(EnvConfig(family=family), f"{family}/seen/000"))
    q0 = station.plant.GetPositions(station.plant.CreateDefaultContext(),
                                    station.robot.hand_instance)
    lo = np.array([j.position_lower_limit() for j in station.robot.hand.joints])
    hi = np.array([j.position_upper_limit() for j in station.robot.hand.joints])
    assert q0.shape == lo.shape  # the hand's positions are its 24 joints, in order
    poses = [q0] + [rng.uniform(lo, hi) for _ in range(2)]
    cheap, full = _clouds(family, False, poses), _clouds(family, True, poses)
    for c, f in zip(cheap, full, strict=True):
        for robot_only, near_min in ((False, near_bound), (True, 0.88)):
            near_cf, same_cf, n_c = _agreement(c, f, robot_only)
            near_fc, same_fc, n_f = _agreement(f, c, robot_only)
            assert min(n_c, n_f) > 20, "the robot is hardly in view"
            assert min(near_cf, near_fc) >= near_min, (robot_only, near_cf, near_fc)
            assert min(same_cf, same_fc) >= 0.97, (robot_only, same_cf, same_fc)


def test_one_perception_draw_per_robot_link():
    station = build_station(env_scenario(EnvConfig(family="laptop"), "laptop/seen/000"))
    inspector = station.scene_graph.model_inspector()
    for body in _robot_bodies(station):
        gids = [g for g in station.plant.GetVisualGeometriesForBody(body)
                if inspector.GetPerceptionProperties(g) is not None]
        assert len(gids) <= 1, body.name()
        for g in gids:
            label = inspector.GetPerceptionProperties(g).GetProperty("label", "id")
            assert int(label) in (labels.HAND, labels.ARM)
