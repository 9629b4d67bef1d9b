"""Low-poly camera stand-ins for round primitives.

Drake's VTK render engine tessellates spheres, capsules and ellipsoids finely:
on this machine's software rasteriser one capsule costs ~0.9 ms and one sphere
~0.4 ms per 64x64 frame, against ~0.01 ms for a box or a cylinder (a bucket's
ten handle capsules cost 18 ms a frame). At the camera's ~2.5 cm pixels a coarse
polyhedron is indistinguishable, so ``use_low_poly_perception`` gives every such
geometry a perception-only in-memory mesh twin (same body, pose, colour and
perception properties) and drops the original's perception role. Illustration and
proximity geometry are untouched.

Each perception geometry is one draw of the VTK camera (~32 us a draw, ~0.13 us a
triangle per depth + label frame: ``results/render_cost.json``), so
``merge_perception_per_body`` goes further for the bodies it is given (the station
gives the robot's and the object's): all perception geometries of one body become a
single perception-only mesh (boxes exact, cylinders and round shapes low-poly, meshes
as they are), one draw per link.
"""

from __future__ import annotations

import numpy as np
import trimesh
from pydrake.common import MemoryFile
from pydrake.geometry import (
    Box,
    Capsule,
    Cylinder,
    Ellipsoid,
    InMemoryMesh,
    Mesh,
    Role,
    RoleAssign,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex

#: (segments around the axis, rings per hemisphere) of the stand-ins: at least these;
#: more where the polygon would lie more than ``MAX_CHORD_ERROR`` inside the surface.
AROUND, RINGS = 16, 4
MAX_CHORD_ERROR = 1e-3  # m


def segments(radius: float, minimum: int = AROUND) -> int:
    """Segments of a circle of ``radius`` whose chords stay within ``MAX_CHORD_ERROR``
    (a multiple of 4, at least ``minimum``, at most 64)."""
    if radius <= MAX_CHORD_ERROR:
        return minimum
    n = int(np.ceil(np.pi / np.arccos(1.0 - MAX_CHORD_ERROR / radius)))
    return int(min(64, max(minimum, 4 * int(np.ceil(n / 4)))))


def low_poly_mesh(shape) -> trimesh.Trimesh | None:
    """A coarse polyhedron circumscribing ``shape`` closely, or None if not round."""
    if isinstance(shape, Capsule):
        n = segments(shape.radius())
        return trimesh.creation.capsule(height=shape.length(), radius=shape.radius(),
                                        count=[n, max(RINGS * 2, n // 2)])
    if isinstance(shape, Sphere):
        n = segments(shape.radius())
        return trimesh.creation.uv_sphere(radius=shape.radius(), count=[n, max(RINGS * 2, n // 2)])
    if isinstance(shape, Ellipsoid):
        n = segments(max(shape.a(), shape.b(), shape.c()))
        m = trimesh.creation.uv_sphere(radius=1.0, count=[n, max(RINGS * 2, n // 2)])
        m.apply_scale([shape.a(), shape.b(), shape.c()])
        return m
    return None


def perception_trimesh(shape) -> trimesh.Trimesh | None:
    """A triangle mesh of ``shape`` for the camera (None if not supported)."""
    if isinstance(shape, Box):
        return trimesh.creation.box(extents=[shape.width(), shape.depth(), shape.height()])
    if isinstance(shape, Cylinder):
        return trimesh.creation.cylinder(radius=shape.radius(), height=shape.length(),
                                         sections=segments(shape.radius()))
    if isinstance(shape, Mesh) and shape.source().is_path():
        m = trimesh.load(shape.source().path(), force="mesh")
        m.apply_scale(shape.scale3())
        return m
    return low_poly_mesh(shape)


def merge_perception_per_body(plant: MultibodyPlant, scene_graph: SceneGraph,
                              bodies) -> int:
    """Replace the perception geometries of each of ``bodies`` that has two or more (or
    one cylinder, which VTK tessellates finely) by one perception-only mesh (see the
    module docstring). Call before ``plant.Finalize()``; returns the number of
    geometries replaced. A body with a shape :func:`perception_trimesh` does not
    support is left as it is."""
    if plant.is_finalized():
        raise RuntimeError("merge_perception_per_body must run before plant.Finalize()")
    inspector = scene_graph.model_inspector()
    source = plant.get_source_id()
    merged = []
    for body in bodies:
        gids = [g for g in plant.GetVisualGeometriesForBody(body)
                if inspector.GetPerceptionProperties(g) is not None]
        if len(gids) == 0 or (len(gids) == 1 and not isinstance(
                inspector.GetShape(gids[0]), Cylinder)):
            continue
        parts = []
        for g in gids:
            m = perception_trimesh(inspector.GetShape(g))
            if m is None:
                break
            parts.append(m.apply_transform(inspector.GetPoseInFrame(g).GetAsMatrix4()))
        if len(parts) < len(gids):
            continue
        props = inspector.GetPerceptionProperties(gids[0])
        merged.append((body, trimesh.util.concatenate(parts), type(props)(props), len(gids)))
        for g in gids:
            scene_graph.RemoveRole(source, g, Role.kPerception)
    for body, mesh, props, _ in merged:
        name = f"{body.name()}_merged_perception"
        twin = plant.RegisterVisualGeometry(body, RigidTransform(), _in_memory(mesh, name),
                                            name, np.array([0.8, 0.8, 0.8, 1.0]))
        scene_graph.RemoveRole(source, twin, Role.kIllustration)
        scene_graph.RemoveRole(source, twin, Role.kPerception)
        scene_graph.AssignRole(source, twin, props, RoleAssign.kNew)
    return sum(n for *_, n in merged)


def _in_memory(mesh: trimesh.Trimesh, name: str) -> Mesh:
    text = trimesh.exchange.obj.export_obj(mesh, include_normals=True, include_color=False,
                                           include_texture=False)
    return Mesh(InMemoryMesh(mesh_file=MemoryFile(text.encode(), ".obj", name)))


def use_low_poly_perception(plant: MultibodyPlant, scene_graph: SceneGraph) -> int:
    """Swap the perception role of every round visual for a low-poly twin.

    Call before ``plant.Finalize()``; returns the number of geometries swapped.
    """
    if plant.is_finalized():
        raise RuntimeError("use_low_poly_perception must run before plant.Finalize()")
    inspector = scene_graph.model_inspector()
    source = plant.get_source_id()
    # First collect and strip the originals: registering new visuals reallocates the
    # plant's per-body geometry lists that GetVisualGeometriesForBody refers to.
    twins = []
    for i in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(i))
        for gid in plant.GetVisualGeometriesForBody(body):
            props = inspector.GetPerceptionProperties(gid)
            if props is None:
                continue
            mesh = low_poly_mesh(inspector.GetShape(gid))
            if mesh is None:
                continue
            name = inspector.GetName(gid).split("::")[-1] + "_perception"
            twins.append((body, inspector.GetPoseInFrame(gid), mesh, name, type(props)(props)))
            scene_graph.RemoveRole(source, gid, Role.kPerception)
    for body, X_BG, mesh, name, props in twins:
        rgba = props.GetPropertyOrDefault("phong", "diffuse", None)
        color = [0.8, 0.8, 0.8, 1.0] if rgba is None else rgba.rgba
        twin = plant.RegisterVisualGeometry(body, X_BG, _in_memory(mesh, name), name, color)
        scene_graph.RemoveRole(source, twin, Role.kIllustration)
        scene_graph.RemoveRole(source, twin, Role.kPerception)
        scene_graph.AssignRole(source, twin, props, RoleAssign.kNew)
    return len(twins)
