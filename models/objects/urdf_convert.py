"""Geometry of a checked URDF asset (link meshes, forward kinematics, mass properties)
and the writer of its Drake-ready URDF (the rules are in ``urdf_io``'s docstring).
Drake-free: yourdfpy, trimesh, numpy and the standard library's XML writer."""

from __future__ import annotations

import copy
import functools
import hashlib
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import trimesh
import yourdfpy

from dart_drake.models.objects.sdf import rpy_to_matrix

if TYPE_CHECKING:
    from dart_drake.models.objects.urdf_io import CheckedAsset

DRAKE_NS = "http://drake.mit.edu"
#: meshes Drake's URDF parser reads directly (others are converted to OBJ).
DRAKE_MESHES = (".obj",)
DAMPING_TAU, DAMPING_MIN = 0.1, 0.02
#: rad/s (m/s for a prismatic joint): the velocity limit written for a passive joint,
#: whose URDF <limit> needs one (a stand-in far above any speed the hand gives a part).
PASSIVE_VELOCITY_LIMIT = 1000.0


@functools.lru_cache(maxsize=256)
def _load_mesh(path: str, mtime_ns: int) -> trimesh.Trimesh:
    """A mesh file as one Trimesh (cached per file version: checking an asset reads each
    file a few times; callers copy before changing it)."""
    return trimesh.load(path, force="mesh")


def _primitive(geometry: yourdfpy.Geometry, files: dict[str, Path]) -> trimesh.Trimesh | None:
    if geometry.box is not None:
        return trimesh.creation.box(extents=np.asarray(geometry.box.size, float))
    if geometry.cylinder is not None:
        return trimesh.creation.cylinder(radius=geometry.cylinder.radius,
                                         height=geometry.cylinder.length, sections=32)
    if geometry.sphere is not None:
        return trimesh.creation.icosphere(subdivisions=2, radius=geometry.sphere.radius)
    if geometry.mesh is not None:
        path = files[geometry.mesh.filename]
        mesh = _load_mesh(str(path), path.stat().st_mtime_ns).copy()
        scale = geometry.mesh.scale
        if scale is not None:
            mesh.apply_scale(np.broadcast_to(np.asarray(scale, float), 3))
        return mesh
    return None


def link_meshes(checked: CheckedAsset, link: str, collision: bool = True
                ) -> list[trimesh.Trimesh]:
    """The link's collision (or visual) geometry as meshes in the link frame, scaled."""
    out = []
    lk = checked.urdf.link_map[link]
    for item in (lk.collisions if collision else lk.visuals):
        mesh = _primitive(item.geometry, checked.mesh_files)
        if mesh is None:
            continue
        mesh = mesh.copy()
        if item.origin is not None:
            mesh.apply_transform(item.origin)
        mesh.apply_scale(checked.asset.scale)
        out.append(mesh)
    return out


def link_poses(checked: CheckedAsset, q: float) -> dict[str, np.ndarray]:
    """4x4 pose of every link in the URDF root frame (scaled lengths), with the
    functional joint at ``q`` and every other joint at zero."""
    urdf, s = checked.urdf, checked.asset.scale
    q_urdf = q / s if checked.joint_type == "prismatic" else q
    cfg = {name: (q_urdf if name == checked.asset.functional_joint else 0.0)
           for name in urdf.actuated_joint_names}
    urdf_fk = yourdfpy.URDF(robot=urdf.robot, build_scene_graph=True, load_meshes=False)
    urdf_fk.update_cfg(cfg)
    poses = {}
    for link in urdf.link_map:
        T = np.array(urdf_fk.get_transform(link, checked.base_link), float)
        T[:3, 3] *= s
        poses[link] = T
    return poses


def _points(checked: CheckedAsset, links, poses, frame: str) -> np.ndarray:
    T_frame_inv = np.linalg.inv(poses[frame])
    pts = []
    for link in links:
        meshes = link_meshes(checked, link) or link_meshes(checked, link, collision=False)
        for m in meshes:
            pts.append(trimesh.transform_points(m.vertices, T_frame_inv @ poses[link]))
    return np.concatenate(pts) if pts else np.zeros((0, 3))


def functional_centre(checked: CheckedAsset) -> np.ndarray:
    """Centre of the functional links' bounding box at q_start, in the grasp link frame."""
    poses = link_poses(checked, checked.q_start)
    pts = _points(checked, checked.functional_links, poses, checked.grasp_link)
    if len(pts) == 0:
        raise ValueError(f"functional_links {list(checked.functional_links)} have no geometry: "
                         "give the asset a grasp_xyz")
    return 0.5 * (pts.min(axis=0) + pts.max(axis=0))


def root_pose(checked: CheckedAsset) -> np.ndarray:
    """4x4 pose of the URDF root in the object frame (xyz, rpy, place_on_floor)."""
    a = checked.asset
    T = np.eye(4)
    T[:3, :3] = rpy_to_matrix(a.rpy)
    T[:3, 3] = a.xyz
    if a.place_on_floor:
        poses = link_poses(checked, checked.q_start)
        pts = _points(checked, list(checked.urdf.link_map), poses, checked.base_link)
        if len(pts) == 0:
            raise ValueError(f"{a.urdf!r} has no geometry to place on the floor")
        p = trimesh.transform_points(pts, T)
        lo, hi = p.min(axis=0), p.max(axis=0)
        T[:3, 3] -= np.array([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), lo[2]])
    return T


def hull_inertial(meshes: list[trimesh.Trimesh], density: float) -> yourdfpy.Inertial | None:
    """Mass properties of the union of the meshes' convex hulls at ``density``."""
    parts = []
    for m in meshes:
        hull = m.convex_hull
        if hull.volume <= 0.0:
            continue
        hull.density = density
        parts.append((hull.mass, np.asarray(hull.center_mass), np.asarray(hull.moment_inertia)))
    if not parts:
        return None
    mass = sum(p[0] for p in parts)
    com = sum(p[0] * p[1] for p in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = c - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))
    origin = np.eye(4)
    origin[:3, 3] = com
    return yourdfpy.Inertial(origin=origin, mass=float(mass), inertia=inertia)


def _scaled_inertial(inertial: yourdfpy.Inertial, s: float) -> yourdfpy.Inertial:
    origin = np.array(inertial.origin if inertial.origin is not None else np.eye(4), float)
    origin[:3, 3] *= s
    return yourdfpy.Inertial(origin=origin, mass=inertial.mass,
                             inertia=np.asarray(inertial.inertia, float) * s * s)


def _axis_inertia(inertial: yourdfpy.Inertial | None, axis: np.ndarray) -> float:
    if inertial is None:
        return 0.0
    origin = np.array(inertial.origin if inertial.origin is not None else np.eye(4), float)
    R, c = origin[:3, :3], origin[:3, 3]
    i_com = R @ np.asarray(inertial.inertia, float) @ R.T
    i_o = i_com + inertial.mass * (c @ c * np.eye(3) - np.outer(c, c))
    return float(axis @ i_o @ axis)


def _obj_has_normals(path: Path) -> bool:
    with open(path, errors="replace") as f:
        return any(line.startswith("vn ") for line in f)


def _drake_mesh(path: Path, out_dir: Path) -> Path:
    """``path`` itself for an OBJ with normals; otherwise an OBJ copy with normals (the
    VTK renderer refuses OBJ files without normals; Drake reads no STL/DAE/PLY)."""
    if path.suffix.lower() in DRAKE_MESHES and _obj_has_normals(path):
        return path.resolve()
    digest = hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:8]
    target = out_dir / "meshes" / f"{path.stem}-{digest}.obj"
    target.parent.mkdir(parents=True, exist_ok=True)
    mesh = trimesh.load(str(path), force="mesh")
    target.write_text(trimesh.exchange.obj.export_obj(mesh, include_normals=True,
                                                      include_texture=False))
    return target.resolve()


def _scale_geometry(item, s: float, files: dict[str, Path], out_dir: Path) -> None:
    if item.origin is not None:
        item.origin = np.array(item.origin, float)
        item.origin[:3, 3] *= s
    g = item.geometry
    if g.box is not None:
        g.box.size = np.asarray(g.box.size, float) * s
    elif g.cylinder is not None:
        g.cylinder.radius *= s
        g.cylinder.length *= s
    elif g.sphere is not None:
        g.sphere.radius *= s
    elif g.mesh is not None:
        scale = 1.0 if g.mesh.scale is None else np.asarray(g.mesh.scale, float)
        g.mesh.scale = np.broadcast_to(scale * s, 3).copy()
        g.mesh.filename = str(_drake_mesh(files[g.mesh.filename], out_dir))


def _inertials(checked: CheckedAsset, robot) -> None:
    a = checked.asset
    for link in robot.links:
        if link.inertial is None or link.inertial.mass is None:
            link.inertial = hull_inertial(link_meshes(checked, link.name), a.density)
        elif a.scale != 1.0:
            link.inertial = _scaled_inertial(link.inertial, a.scale)


def _build_robot(checked: CheckedAsset, out_dir: Path, root: str):
    a, s = checked.asset, checked.asset.scale
    robot = copy.deepcopy(checked.urdf.robot)
    _inertials(checked, robot)
    for link in robot.links:
        for item in [*link.visuals, *link.collisions]:
            _scale_geometry(item, s, checked.mesh_files, out_dir)
    by_name = {lk.name: lk for lk in robot.links}
    for j in robot.joints:
        j.origin = np.array(j.origin if j.origin is not None else np.eye(4), float)
        j.origin[:3, 3] *= s
        if j.name != a.functional_joint:
            if j.type in ("revolute", "continuous", "prismatic", "floating", "planar"):
                j.type, j.limit, j.dynamics, j.mimic = "fixed", None, None, None
            continue
        if j.type == "prismatic":
            j.limit.lower, j.limit.upper = checked.lower, checked.upper
        if j.type == "continuous":
            j.limit = None  # URDF: no limits (Drake would read lower/upper if present)
        if j.limit is not None and j.limit.velocity is None:
            j.limit.velocity = PASSIVE_VELOCITY_LIMIT
        if j.limit is not None and j.limit.effort is None:
            j.limit.effort = 0.0
        damping = a.damping
        if damping is None and (j.dynamics is None or not float(j.dynamics.damping or 0.0)):
            moved = [by_name[n] for n in _moving_links(robot, j.child)]
            if all(lk.inertial is None for lk in moved):
                raise ValueError(f"joint {j.name!r}: its child link {j.child!r} has no mass "
                                 "(no inertial and no collision geometry)")
            damping = (sum(_axis_inertia(lk.inertial, checked.axis) for lk in moved)
                       if checked.joint_type != "prismatic"
                       else sum(lk.inertial.mass for lk in moved if lk.inertial))
            damping = round(max(damping / DAMPING_TAU, DAMPING_MIN), 4)
        if damping is not None:
            j.dynamics = yourdfpy.Dynamics(damping=float(damping), friction=0.0)
    robot.links.insert(0, yourdfpy.Link(name=root))
    robot.joints.insert(0, yourdfpy.Joint(name=f"{root}_to_{checked.base_link}", type="fixed",
                                          parent=root, child=checked.base_link,
                                          origin=root_pose(checked)))
    return robot


def _moving_links(robot, child: str) -> list[str]:
    """``child`` and the links fixed to it (their inertia about the joint is approximate:
    each link's inertia about its own origin)."""
    out = [child]
    for j in robot.joints:
        if j.parent == child and j.type == "fixed":
            out += _moving_links(robot, j.child)
    return out


def write_drake_urdf(checked: CheckedAsset, out_dir: Path, root: str) -> Path:
    robot = _build_robot(checked, out_dir, root)
    text = yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False
                         ).write_xml_string()
    ET.register_namespace("drake", DRAKE_NS)
    tree = ET.fromstring(text)
    tree.set("name", f"{checked.asset.family}_urdf_{checked.asset.name}")
    mu = f"{checked.asset.mu:.9g}"
    for mesh in tree.iter("mesh"):  # absolute file URIs: Drake parses the text as a string
        mesh.set("filename", Path(mesh.get("filename")).resolve().as_uri())
    for col in tree.iter("collision"):
        props = ET.SubElement(col, f"{{{DRAKE_NS}}}proximity_properties")
        for tag in ("mu_dynamic", "mu_static"):
            ET.SubElement(props, f"{{{DRAKE_NS}}}{tag}", value=mu)
    path = out_dir / f"{checked.asset.family}_urdf_{checked.asset.name}.urdf"
    ET.ElementTree(tree).write(path, encoding="utf-8", xml_declaration=True)
    return path
