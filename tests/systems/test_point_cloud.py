"""PointCloudSystem against rendered scenes of known geometry (VTK, EGL backend).

Independent references: analytic distances to the boxes / sphere / cylinder the scenes are
made of, Drake's own DepthImageToPointCloud, and the statistics the augmentation promises.
"""


import numpy as np
import pydrake.geometry as geom
import pytest
from pydrake.common.value import AbstractValue
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia
from pydrake.perception import DepthImageToPointCloud
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource
from pydrake.systems.sensors import CameraInfo, RgbdSensor
from scipy.spatial import cKDTree

from dart_drake.systems import labels
from dart_drake.systems.point_cloud import (
    AugmentationConfig,
    PointCloudConfig,
    PointCloudSystem,
    camera_perturbation,
)

TOL = 2e-3
BOX_SIZE = np.array([0.20, 0.30, 0.15])
X_WBOX = RigidTransform(RollPitchYaw(0.0, 0.0, np.deg2rad(20.0)), [0.6, 0.0, 0.075])
X_WBASE = RigidTransform(RollPitchYaw(0.0, 0.0, 0.3), [0.1, -0.2, 0.05])
EYE_1, EYE_2, TARGET = (0.05, -0.45, 0.65), (1.15, 0.5, 0.6), (0.6, 0.0, 0.05)
# (label scene) name: (shape, pose, render label)
EXTRA = {
    "object": (geom.Box(0.10, 0.10, 0.25), RigidTransform([0.60, 0.32, 0.125]), labels.OBJECT),
    "hand": (geom.Sphere(0.06), RigidTransform([0.42, -0.22, 0.10]), labels.HAND),
    "arm": (geom.Cylinder(0.04, 0.30), RigidTransform(RollPitchYaw(np.pi / 2, 0, 0),
                                                  [0.30, 0.12, 0.20]), labels.ARM),
}


def look_at(eye, target) -> RigidTransform:
    z = (np.asarray(target, float) - eye) / np.linalg.norm(np.asarray(target, float) - eye)
    x = np.cross(z, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(z, [0.0, 0.0, 1.0]))
    return RigidTransform(RotationMatrix(np.column_stack([x, np.cross(z, x), z])), eye)


def box_distance(p_W, X_WG, size):
    q = np.abs(X_WG.inverse().multiply(p_W.T).T) - np.asarray(size) / 2
    return np.abs(np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0))


def shape_distance(p_W, shape, X_WG):
    if isinstance(shape, geom.Box):
        return box_distance(p_W, X_WG, [shape.width(), shape.depth(), shape.height()])
    p = X_WG.inverse().multiply(p_W.T).T
    if isinstance(shape, geom.Sphere):
        return np.abs(np.linalg.norm(p, axis=1) - shape.radius())
    d = np.stack([np.linalg.norm(p[:, :2], axis=1) - shape.radius(),
                  np.abs(p[:, 2]) - shape.length() / 2], axis=1)
    return np.abs(np.linalg.norm(np.maximum(d, 0), axis=1) + np.minimum(d.max(axis=1), 0))


def wire(builder, pcs, depth, label, X_WB, X_WBase):
    for port, source in zip((pcs.get_depth_image_input_port(), pcs.get_label_image_input_port(),
                             pcs.get_X_WCamera_input_port(), pcs.get_X_WBase_input_port()),
                            (depth, label, X_WB, X_WBase), strict=True):
        builder.Connect(source, port)
    return pcs


def build_scene(systems, eye=EYE_1, floor_label=labels.OBJECT, extra=False, size=64,
                X_BS=None):
    """Box (functional part) on a floor seen by one RgbdSensor. ``systems``: name ->
    (PointCloudConfig, use_X_BD); use_X_BD False gives the system an identity X_BD."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    egl = geom.RenderEngineVtkParams(backend="EGL")
    scene_graph.AddRenderer("vtk", geom.MakeRenderEngineVtk(egl))
    geoms = {"box": (geom.Box(*BOX_SIZE), X_WBOX, labels.FUNCTIONAL),
             "floor": (geom.Box(2.0, 2.0, 0.02), RigidTransform([0.5, 0.0, -0.01]), floor_label)}
    if extra:
        geoms.update(EXTRA)
    for name, (shape, X_WG, label) in geoms.items():
        body = plant.AddRigidBody(name, SpatialInertia.SolidSphereWithMass(1.0, 0.1))
        plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WG)
        plant.RegisterVisualGeometry(body, RigidTransform(), shape, name, [0.5, 0.5, 0.5, 1])
        labels.label_bodies(scene_graph, plant, [body], label)
    plant.Finalize()
    X_BS = RigidTransform() if X_BS is None else X_BS
    core = geom.RenderCameraCore("vtk", CameraInfo(size, size, np.deg2rad(69.4)),
                                 geom.ClippingRange(0.01, 10.0), X_BS)
    depth_camera = geom.DepthRenderCamera(core, geom.DepthRange(0.05, 4.0))
    X_WB = look_at(eye, TARGET).multiply(X_BS.inverse())
    sensor = builder.AddSystem(RgbdSensor(scene_graph.world_frame_id(), X_WB,
                                          geom.ColorRenderCamera(core), depth_camera))
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    base = builder.AddSystem(ConstantValueSource(AbstractValue.Make(X_WBASE)))
    out = {}
    for name, (config, use_X_BD) in systems.items():
        pcs = (PointCloudSystem.from_rgbd_sensor(sensor, config) if use_X_BD else
               PointCloudSystem(core.intrinsics(), config, depth_range=(0.05, 4.0)))
        out[name] = wire(builder, builder.AddNamedSystem(name, pcs),
                         sensor.depth_image_32F_output_port(), sensor.label_image_output_port(),
                         sensor.body_pose_in_world_output_port(), base.get_output_port())
    diagram = builder.Build()
    return diagram, sensor, out, geoms, diagram.CreateDefaultContext()


def cloud(system, root_context, seed=None):
    ctx = system.GetMyContextFromRoot(root_context)
    if seed is not None:
        system.set_episode_seed(ctx, seed)
    return (np.array(system.get_point_cloud_output_port().Eval(ctx)),
            system.get_padded_output_port().Eval(ctx)[0],
            int(system.GetOutputPort("num_valid_points").Eval(ctx)[0]))


def to_world(pts):
    return X_WBASE.multiply(pts[:, :3].astype(float).T).T


ALL = PointCloudConfig(num_points=16384)  # more rows than pixels: every valid point, padded


@pytest.fixture(scope="module")
def box_scene():
    return build_scene({"default": (PointCloudConfig(), True), "all": (ALL, True)})


def test_points_lie_on_box_or_floor(box_scene):
    diagram, sensor, pcs, geoms, context = box_scene
    pts, padded, n_valid = cloud(pcs["default"], context, seed=3)
    assert pts.shape == (512, 4) and pts.dtype == np.float32 and padded == 0.0
    p_W = to_world(pts)
    d_box = box_distance(p_W, X_WBOX, BOX_SIZE)
    d_floor = np.abs(p_W[:, 2])
    assert np.all(np.minimum(d_box, d_floor) < TOL), np.minimum(d_box, d_floor).max()
    on_box = pts[:, 3] == 0
    assert np.all(d_box[on_box] < TOL) and np.all(d_floor[~on_box] < TOL)
    assert on_box.sum() > 20 and (~on_box).sum() > 20
    assert set(np.unique(pts[:, 3])) == {0.0, 1.0}


def test_matches_drake_depth_image_to_point_cloud(box_scene):
    """Augmentation off: exactly the back-projection Drake computes, every valid pixel."""
    diagram, sensor, pcs, geoms, context = box_scene
    pcs_all = pcs["all"]
    pts, padded, n_valid = cloud(pcs_all, context, seed=0)
    assert padded == 1.0 and 100 < n_valid < 64 * 64
    ctx = pcs_all.GetMyContextFromRoot(context)
    K = sensor.default_depth_render_camera().core().intrinsics()
    # the renderer's pixel centres are half a pixel off CameraInfo's (see the docstring)
    converter = DepthImageToPointCloud(CameraInfo(K.width(), K.height(), K.focal_x(),
                                                  K.focal_y(), K.center_x() - 0.5,
                                                  K.center_y() - 0.5))
    c_ctx = converter.CreateDefaultContext()
    converter.GetInputPort("depth_image").FixValue(
        c_ctx, sensor.depth_image_32F_output_port().Eval(sensor.GetMyContextFromRoot(context)))
    converter.GetInputPort("camera_pose").FixValue(c_ctx, pcs_all.X_BaseD(ctx))
    xyz = converter.get_output_port().Eval(c_ctx).xyzs().T
    xyz = xyz[np.all(np.isfinite(xyz), axis=1)]
    assert xyz.shape[0] == n_valid  # the floor fills every pixel with finite depth
    dist, _ = cKDTree(xyz).query(pts[:n_valid, :3].astype(float))
    assert dist.max() < 1e-5
    assert len(np.unique(pts[:n_valid, :3], axis=0)) == n_valid
    # padding repeats the valid points in pixel order, whatever the seed
    np.testing.assert_array_equal(pts[n_valid:2 * n_valid], pts[:n_valid])
    np.testing.assert_array_equal(cloud(pcs_all, context, seed=99)[0], pts)


def test_pixel_rays_match_the_renderer(box_scene):
    """Rendered floor depth equals the analytic ray/plane intersection of each pixel ray."""
    diagram, sensor, pcs, geoms, context = box_scene
    s_ctx = sensor.GetMyContextFromRoot(context)
    depth = sensor.depth_image_32F_output_port().Eval(s_ctx).data.ravel().astype(float)
    label = sensor.label_image_output_port().Eval(s_ctx).data.ravel()
    X_WD = sensor.body_pose_in_world_output_port().Eval(s_ctx)
    rays_W = pcs["default"].pixel_rays @ X_WD.rotation().matrix().T
    expected = -X_WD.translation()[2] / rays_W[:, 2]  # z = 0 plane, ray has z_D = 1
    floor = (label == labels.OBJECT) & np.isfinite(depth)
    assert floor.sum() > 1000
    assert np.abs(depth[floor] - expected[floor]).max() < 1e-5


def test_zero_valid_points_and_crop_box():
    empty = PointCloudConfig(num_points=64, crop_lower=[5, 5, 5], crop_upper=[6, 6, 6])
    # crop in the BASE frame: base-frame x beyond the box centre, z above the floor
    c_B = X_WBASE.inverse().multiply(X_WBOX.translation())
    lower, upper = [c_B[0], -2.0, c_B[2] - 0.070], [2.0, 2.0, 2.0]
    half = PointCloudConfig(num_points=32, crop_lower=lower, crop_upper=upper)
    diagram, sensor, pcs, geoms, context = build_scene(
        {"empty": (empty, True), "half": (half, True), "all": (ALL, True)})
    pts, padded, n_valid = cloud(pcs["empty"], context)
    assert n_valid == 0 and padded == 1.0
    np.testing.assert_array_equal(pts, np.tile([0, 0, 0, -1], (64, 1)).astype(np.float32))
    pts, padded, n_valid = cloud(pcs["half"], context)
    full, _, n_full = cloud(pcs["all"], context)
    assert padded == 0.0 and n_valid > 32
    assert np.all((pts[:, :3] >= np.float32(lower)) & (pts[:, :3] <= np.float32(upper)))
    inside = np.all((full[:n_full, :3] >= lower) & (full[:n_full, :3] <= upper), axis=1)
    assert inside.sum() == n_valid  # exactly the uncropped points inside the box
    on_box = full[:n_full, 3] == 0
    assert np.sum(on_box & ~inside) > 20  # the other half of the box was cut away
    assert np.all(box_distance(to_world(pts), X_WBOX, BOX_SIZE) < TOL)


def _faces(p_W):
    """Face id (axis, sign) of box-surface points; -1 for points within 3 mm of an edge."""
    p = X_WBOX.inverse().multiply(p_W.T).T
    gap = BOX_SIZE / 2 - np.abs(p)
    order = np.argsort(gap, axis=1)
    axis = order[:, 0]
    near_edge = np.take_along_axis(gap, order[:, 1:2], axis=1)[:, 0] < 3e-3
    face = 2 * axis + (p[np.arange(len(p)), axis] > 0)
    return np.where(near_edge, -1, face), p


def _front_facing(eye):
    p = X_WBOX.inverse().multiply(np.asarray(eye, float))
    return {2 * a + s for a in range(3) for s in (0, 1) if (2 * s - 1) * p[a] > BOX_SIZE[a] / 2}


def test_two_camera_poses_see_the_same_box():
    local = []
    covered = set()
    for eye in (EYE_1, EYE_2):
        diagram, sensor, pcs, geoms, context = build_scene(
            {"all": (ALL, True)}, eye=eye, floor_label=labels.BACKGROUND, size=128)
        pts, padded, n_valid = cloud(pcs["all"], context)
        p_W = to_world(pts[:n_valid])
        assert n_valid > 500 and np.all(box_distance(p_W, X_WBOX, BOX_SIZE) < TOL)
        faces, p_box = _faces(p_W)
        seen = set(np.unique(faces[faces >= 0]).tolist())
        assert seen == _front_facing(eye), (seen, _front_facing(eye))
        covered |= seen
        local.append(p_box)
    assert covered == {0, 1, 2, 3, 5}  # every face but the bottom one
    union = np.concatenate(local)
    footprint = 1.0 * np.tan(np.deg2rad(69.4 / 2)) * 2 / 128  # one pixel at ~1 m
    np.testing.assert_allclose(union.max(axis=0), BOX_SIZE / 2, atol=1.5 * footprint)
    np.testing.assert_allclose(union.min(axis=0)[:2], -BOX_SIZE[:2] / 2, atol=1.5 * footprint)


def test_depth_sensor_pose_in_camera_body_is_used():
    X_BS = RigidTransform(RollPitchYaw(0.1, -0.2, 0.15), [0.05, -0.03, 0.02])
    diagram, sensor, pcs, geoms, context = build_scene(
        {"right": (ALL, True), "body_frame": (ALL, False)}, X_BS=X_BS,
        floor_label=labels.BACKGROUND)
    assert pcs["right"].X_BD.IsExactlyEqualTo(X_BS)
    pts, _, n = cloud(pcs["right"], context)
    assert n > 100 and np.all(box_distance(to_world(pts[:n]), X_WBOX, BOX_SIZE) < TOL)
    wrong, _, n = cloud(pcs["body_frame"], context)
    assert np.median(box_distance(to_world(wrong[:n]), X_WBOX, BOX_SIZE)) > 0.01
    # label (color camera) and depth pixels must correspond: a mismatch is refused
    info, clip = CameraInfo(64, 64, 1.0), geom.ClippingRange(0.01, 10)
    color = geom.ColorRenderCamera(geom.RenderCameraCore("vtk", info, clip, X_BS))
    depth = geom.DepthRenderCamera(geom.RenderCameraCore("vtk", info, clip, RigidTransform()),
                                   geom.DepthRange(0.05, 4))
    with pytest.raises(ValueError, match="X_BS or intrinsics"):
        PointCloudSystem.from_rgbd_sensor(
            RgbdSensor(geom.FrameId.get_new_id(), RigidTransform(), color, depth))


def test_labels_of_several_classes_lie_on_their_geometry():
    diagram, sensor, pcs, geoms, context = build_scene(
        {"all": (ALL, True)}, extra=True, floor_label=labels.BACKGROUND, size=96)
    pts, _, n = cloud(pcs["all"], context)
    pts, p_W, names = pts[:n], to_world(pts[:n]), list(geoms)
    dist = np.stack([shape_distance(p_W, geoms[k][0], geoms[k][1]) for k in names], axis=1)
    nearest = np.array([labels.CLASS_OF_LABEL.get(geoms[k][2], -1) for k in names])
    assert np.all(dist.min(axis=1) < TOL)
    np.testing.assert_array_equal(pts[:, 3], nearest[dist.argmin(axis=1)])
    counts = np.bincount(pts[:, 3].astype(int), minlength=4)
    assert np.all(counts >= 10), counts


def test_seeded_sampling_is_a_pure_function_of_the_context(box_scene):
    diagram, sensor, pcs, geoms, context = box_scene
    system = pcs["default"]
    a, other = cloud(system, context, seed=7)[0], diagram.CreateDefaultContext()
    np.testing.assert_array_equal(cloud(system, other, seed=7)[0], a)
    assert not np.array_equal(cloud(system, context, seed=8)[0], a)
    # the sample changes with the control step index, not with time inside a step
    other.SetTime(0.04)
    d = cloud(system, other)[0]
    assert not np.array_equal(a, d)
    other.SetTime(0.041)
    np.testing.assert_array_equal(cloud(system, other)[0], d)
    # computed twice on the same context (caching off, so Calc runs each time): same output
    other.DisableCaching()
    port, ctx = system.get_point_cloud_output_port(), system.GetMyContextFromRoot(other)
    first, second = np.array(port.Eval(ctx)), np.array(port.Eval(ctx))
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(first, d)


def test_augmentation_off_exact_on_bounded():
    aug = AugmentationConfig(enabled=True)
    noise_only = AugmentationConfig(enabled=True, camera_position_std=0.0,
                                    camera_rotation_std=0.0)
    mk = lambda a: PointCloudConfig(num_points=16384, augmentation=a)  # noqa: E731
    diagram, sensor, pcs, geoms, context = build_scene(
        {"off": (ALL, True), "on": (mk(aug), True), "noise": (mk(noise_only), True)})
    (off, _, n), (on, _, n_on), (noisy, _, n_noise) = (
        cloud(pcs[k], context, seed=5) for k in ("off", "on", "noise"))
    assert n == n_on == n_noise  # the crop box is wide: the same pixels, in pixel order
    off, on, noisy = off[:n], on[:n], noisy[:n]
    np.testing.assert_array_equal(off[:, 3], on[:, 3])
    # depth noise alone: the points slide along their rays by a factor 1 + N(0, 0.005²)
    X_DBase = pcs["off"].X_BaseD(pcs["off"].GetMyContextFromRoot(context)).inverse()
    q_off = X_DBase.multiply(off[:, :3].astype(float).T).T
    q_noise = X_DBase.multiply(noisy[:, :3].astype(float).T).T
    ratio = q_noise[:, 2] / q_off[:, 2]
    np.testing.assert_allclose(np.cross(q_off, q_noise) / q_off[:, 2:] ** 2, 0, atol=1e-4)
    assert abs(np.std(ratio - 1) - 0.005) < 0.0007 and abs(np.mean(ratio - 1)) < 0.0005
    # with the camera perturbation: bounded by the perturbation's size
    X = camera_perturbation(5, aug)
    angle = np.arccos(np.clip((np.trace(X.rotation().matrix()) - 1) / 2, -1, 1))
    dev = np.linalg.norm(on[:, :3] - off[:, :3], axis=1)
    r = np.linalg.norm(q_off, axis=1)
    bound = np.linalg.norm(X.translation()) + (angle + 5 * 0.005) * r + 1e-5
    assert np.all(dev <= bound) and np.median(dev) > 1e-3
    # per-episode pose, per-step noise
    context.SetTime(0.04)
    assert not np.array_equal(cloud(pcs["noise"], context)[0][:n], noisy)


def test_camera_perturbation_statistics():
    aug = AugmentationConfig(enabled=True)
    Xs = [camera_perturbation(s, aug) for s in range(2000)]
    p = np.array([X.translation() for X in Xs])
    r = np.array([RollPitchYaw(X.rotation()).vector() for X in Xs])
    np.testing.assert_allclose(p.std(axis=0), 0.015, rtol=0.1)
    np.testing.assert_allclose(r.std(axis=0), 0.05, rtol=0.1)
    assert camera_perturbation(3, aug).IsExactlyEqualTo(camera_perturbation(3, aug))
    assert camera_perturbation(3, AugmentationConfig()).IsExactlyEqualTo(RigidTransform())


@pytest.mark.parametrize("kwargs", [dict(num_points=0), dict(crop_lower=[0, 0]),
                                    dict(crop_lower=[1, 0, 0], crop_upper=[0, 1, 1])])
def test_config_validation_and_yaml(kwargs):
    with pytest.raises(ValueError, match="PointCloudConfig"):
        PointCloudConfig(**kwargs)
    with pytest.raises(ValueError, match="depth_noise_std"):
        AugmentationConfig(depth_noise_std=-1.0)
    config = yaml_load_typed(schema=PointCloudConfig, data="num_points: 256\ncrop_lower: "
                             "[0, -0.5, 0.01]\naugmentation: {enabled: true}\n")
    assert config.num_points == 256 and config.crop_lower == [0.0, -0.5, 0.01]
    assert config.augmentation == AugmentationConfig(enabled=True)
