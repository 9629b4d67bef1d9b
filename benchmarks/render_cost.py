"""Cost model of the CPU camera: what one depth + label frame costs per drawn geometry and
per triangle.

A minimal scene (one body, the station's camera intrinsics: 64x64, 69.4° vertical field
of view, VTK with the EGL backend, single-threaded llvmpipe as the station sets it)
renders

  draws     : N separate boxes on one body vs the same N boxes merged into one mesh;
  triangles : 23 meshes (the Shadow Hand's body count) decimated to F faces each;
  station   : each family's env station (``<family>/seen/000`` at its nominal pose, the
              robot at its start pose) with everything, and without the perception
              geometry of the hand, of the arm, or of the object.

Each configuration is timed over ``--frames`` frames (after 10 unmeasured), moving the
body by 1 µm per frame so that the images are recomputed. The report fits
``frame ≈ a + b · draws`` and ``frame ≈ c + d · triangles`` from the two sweeps:
what a new object family's geometry costs per step.

  python benchmarks/render_cost.py [--frames 70] [--families toilet laptop] [--out FILE]
                                   [--quick]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

import numpy as np
import trimesh
from pydrake.geometry import (
    Box,
    ClippingRange,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    Mesh,
    RenderCameraCore,
    RenderEngineVtkParams,
)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from dart_drake.bench import emit, machine_info, station_frame_ms
from dart_drake.families import family_names

SIZE, FOVY_DEG = 64, 69.4
GREY = [0.5, 0.5, 0.5, 1.0]


def _write_obj(mesh: trimesh.Trimesh, tmpdir: str, name: str) -> str:
    path = os.path.join(tmpdir, f"{name}.obj")
    mesh.export(path, include_normals=True)
    return path


def frame_ms(shapes: list[tuple[RigidTransform, object]], frames: int) -> dict:
    """Median ms of one depth + label frame of ``shapes`` (pose, Drake shape) on a body
    1 m under the camera; also the number of pixels that see geometry."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.001)
    scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams(backend="EGL")))
    body = plant.AddRigidBody("b", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    for i, (X, shape) in enumerate(shapes):
        plant.RegisterVisualGeometry(body, X, shape, f"g{i}", GREY)
    plant.Finalize()
    core = RenderCameraCore("vtk", CameraInfo(SIZE, SIZE, np.deg2rad(FOVY_DEG)),
                            ClippingRange(0.05, 5.0), RigidTransform())
    X_WC = RigidTransform(RollPitchYaw(np.pi, 0.0, 0.0), [0.0, 0.0, 1.0])
    camera = builder.AddSystem(RgbdSensor(scene_graph.world_frame_id(), X_WC,
                                          DepthRenderCamera(core, DepthRange(0.1, 4.5))))
    builder.Connect(scene_graph.get_query_output_port(), camera.query_object_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    camera_context = camera.GetMyContextFromRoot(context)
    plant_context = plant.GetMyMutableContextFromRoot(context)
    q0, samples = plant.GetPositions(plant_context).copy(), []
    for k in range(frames + 10):
        q = q0.copy()
        q[4] += 1e-6 * k  # move the body: invalidates the cached images
        plant.SetPositions(plant_context, q)
        t = time.perf_counter()
        camera.depth_image_32F_output_port().Eval(camera_context)
        camera.label_image_output_port().Eval(camera_context)
        if k >= 10:
            samples.append(time.perf_counter() - t)
    depth = camera.depth_image_32F_output_port().Eval(camera_context).data
    return {"median_ms": round(1e3 * statistics.median(samples), 4),
            "pixels_hit": int(np.isfinite(depth).sum())}


def _fit(x: list[float], y: list[float]) -> tuple[float, float]:
    slope, intercept = np.polyfit(np.asarray(x, float), np.asarray(y, float), 1)
    return float(intercept), float(slope)


def draw_sweep(counts: list[int], frames: int, tmpdir: str) -> list[dict]:
    rng = np.random.default_rng(0)
    rows = []
    for n in counts:
        poses = [RigidTransform(rng.uniform(-0.2, 0.2, 3)) for _ in range(n)]
        separate = [(X, Box(0.05, 0.05, 0.05)) for X in poses]
        merged = trimesh.util.concatenate([
            trimesh.creation.box((0.05, 0.05, 0.05), transform=X.GetAsMatrix4()) for X in poses])
        path = _write_obj(merged, tmpdir, f"merged_{n}")
        rows.append({"boxes": n, "separate": frame_ms(separate, frames),
                     "merged_one_mesh": frame_ms([(RigidTransform(), Mesh(path))], frames)})
    return rows


def triangle_sweep(faces: list[int], frames: int, tmpdir: str, meshes: int = 23) -> list[dict]:
    rng = np.random.default_rng(1)
    poses = [RigidTransform(rng.uniform(-0.2, 0.2, 3)) for _ in range(meshes)]
    base = trimesh.creation.capsule(height=0.04, radius=0.01, count=[32, 32])
    rows = []
    for f in faces:
        mesh = base.simplify_quadric_decimation(face_count=f) if f < len(base.faces) else base
        path = _write_obj(mesh, tmpdir, f"capsule_{f}")
        rows.append({"meshes": meshes, "faces_per_mesh": len(mesh.faces),
                     "triangles": meshes * len(mesh.faces),
                     **frame_ms([(X, Mesh(path)) for X in poses], frames)})
    return rows


def station_sweep(families: list[str], frames: int) -> dict:
    """Frame ms of each family's env station with all perception geometry and without
    the hand's, the arm's or the object's (roles removed; not a configuration in use)."""
    from pydrake.geometry import Role

    from dart_drake.envs.config import EnvConfig
    from dart_drake.envs.diagram import env_scenario
    from dart_drake.models.objects.poses import nominal_pose
    from dart_drake.systems.settable_pose import set_object_pose
    from dart_drake.systems.station import build_station

    def one(family: str, drop: str | None) -> dict:
        st = build_station(env_scenario(EnvConfig(family=family), f"{family}/seen/000"))
        plant, inspector = st.plant, st.scene_graph.model_inspector()
        owner = {"hand": st.robot.hand_instance, "arm": st.robot.arm,
                 "object": st.obj.model_instance}
        removed = 0
        for g in inspector.GetAllGeometryIds(Role.kPerception):
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(g))
            if drop is not None and body is not None and body.model_instance() == owner[drop]:
                st.scene_graph.RemoveRole(plant.get_source_id(), g, Role.kPerception)
                removed += 1
        context = st.diagram.CreateDefaultContext()
        set_object_pose(st, plant.GetMyMutableContextFromRoot(context), nominal_pose(family))
        return {"median_ms": round(station_frame_ms(st, context, frames), 4),
                "geometries_removed": removed}

    return {f: {("all" if d is None else f"without_{d}"): one(f, d)
                for d in (None, "hand", "arm", "object")} for f in families}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=70, help="measured frames per config")
    parser.add_argument("--families", nargs="+", default=None,
                        help="families of the station sweep (default: all seven)")
    parser.add_argument("--out", default=None, help="also write the JSON report here")
    parser.add_argument("--quick", "--test", action="store_true",
                        help="smoke run: 2 configurations per sweep, 5 frames")
    args = parser.parse_args()
    if args.frames < 1:
        parser.error(f"--frames must be >= 1, got {args.frames}")
    os.environ.setdefault("LP_NUM_THREADS", "0")  # as the station sets it
    counts, faces = ([1, 50], [60, 400]) if args.quick else ([1, 14, 30, 50, 80],
                                                            [60, 120, 200, 400, 800])
    frames = 5 if args.quick else args.frames
    with tempfile.TemporaryDirectory() as tmpdir:
        draws = draw_sweep(counts, frames, tmpdir)
        tris = triangle_sweep(faces, frames, tmpdir)
    families = (["laptop"] if args.quick else list(family_names())) if args.families is None \
        else args.families
    for f in families:
        if f not in family_names():
            parser.error(f"--families: {f!r} is not one of {list(family_names())}")
    station = station_sweep(families, frames)
    a, b = _fit([r["boxes"] for r in draws], [r["separate"]["median_ms"] for r in draws])
    c, d = _fit([r["triangles"] for r in tris], [r["median_ms"] for r in tris])
    emit({"benchmark": "render_cost",
          "config": {"image": f"{SIZE}x{SIZE}", "fovy_deg": FOVY_DEG, "frames": frames,
                     "renderer": "VTK, EGL backend", "passes": "depth + label",
                     "LP_NUM_THREADS": os.environ["LP_NUM_THREADS"],
                     "box_counts": counts, "faces_per_mesh": faces},
          "machine": machine_info(),
          "draws": draws, "triangles": tris, "station": station,
          "fit": {"frame_ms_at_zero_draws": round(a, 4), "ms_per_draw": round(b, 5),
                  "frame_ms_at_zero_triangles_23_meshes": round(c, 4),
                  "us_per_triangle": round(1e3 * d, 4)}}, args.out)


if __name__ == "__main__":
    main()
