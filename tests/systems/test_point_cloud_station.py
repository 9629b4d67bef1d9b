"""PointCloudSystem on the station's own camera: every class's points lie on the
perception geometry that carries its label (the scene helpers are test_point_cloud's)."""

import io

import numpy as np
import pydrake.geometry as geom
import pytest
import trimesh
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource
from test_point_cloud import ALL, TOL, cloud, shape_distance, wire

from dart_drake.systems import labels
from dart_drake.systems.point_cloud import PointCloudSystem


def _perception_distance(p_W, inspector, query_object, geometry_ids):
    """Distance of each point to the union of the given perception geometries."""
    best = np.full(len(p_W), np.inf)
    for gid in geometry_ids:
        shape, X_WG = inspector.GetShape(gid), query_object.GetPoseInWorld(gid)
        if isinstance(shape, geom.Mesh):
            source = shape.source()
            if source.is_path():
                mesh = trimesh.load(source.path(), force="mesh", process=False)
            else:  # the station's in-memory camera stand-ins (systems/perception_proxies)
                f = source.in_memory().mesh_file
                mesh = trimesh.load(io.BytesIO(bytes(f.contents(), "latin1") if isinstance(
                    f.contents(), str) else f.contents()), file_type=f.extension().lstrip("."),
                    force="mesh", process=False)
            mesh.apply_scale(shape.scale3()).apply_transform(X_WG.GetAsMatrix4())
            d = trimesh.proximity.closest_point(mesh, p_W)[1]
        else:
            d = shape_distance(p_W, shape, X_WG)
        best = np.minimum(best, d)
    return best


def test_station_classes_lie_on_their_labeled_geometry():
    """The station's own camera: hand, arm, object and functional-part points are on the
    perception geometry that carries their label (hand meshes posed by SceneGraph)."""
    station_mod = pytest.importorskip("dart_drake.systems.station")
    scenario_mod = pytest.importorskip("dart_drake.systems.scenario")
    scenario = scenario_mod.Scenario()
    station = station_mod.build_station(scenario)
    builder = DiagramBuilder()
    st = builder.AddSystem(station.diagram)
    X_WBase = scenario.robot_base.GetDeterministicValue()
    base = builder.AddSystem(ConstantValueSource(AbstractValue.Make(X_WBase)))
    pcs = wire(builder, builder.AddSystem(PointCloudSystem.from_rgbd_sensor(station.sensor, ALL)),
               *(st.GetOutputPort(n) for n in ("camera.depth_image", "camera.label_image",
                                                "X_WCamera")), base.get_output_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    pts, _, n = cloud(pcs, context)
    pts, p_W = pts[:n], X_WBase.multiply(pts[:n, :3].astype(float).T).T
    query_object = station.scene_graph.get_query_output_port().Eval(
        station.scene_graph.GetMyContextFromRoot(context))
    inspector = query_object.inspector()
    by_class = {c: [] for c in range(4)}
    for gid in inspector.GetAllGeometryIds(geom.Role.kPerception):
        label = int(inspector.GetPerceptionProperties(gid).GetProperty("label", "id"))
        if label in labels.CLASS_OF_LABEL:
            by_class[labels.CLASS_OF_LABEL[label]].append(gid)
    for c in range(4):
        mine = pts[:, 3] == c
        assert mine.sum() >= 10, (c, mine.sum())
        d_own = _perception_distance(p_W[mine], inspector, query_object, by_class[c])
        assert np.all(d_own < TOL), (c, d_own.max())
