"""A PartNet-Mobility-layout asset written by the tests: ``mobility.urdf`` + meshes in
``textured_objs/`` (OBJ by trimesh, one STL), Y-up meshes under a root ``base`` turned
z-up by the fixed joint PartNet uses (rpy = (pi/2, 0, -pi/2)), no inertials, limits
without effort/velocity, and a second movable joint (a prismatic button)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from dart_drake.models.objects.sdf import rpy_to_matrix

#: the z-up object the file describes (object frame: box centred on the origin, so
#: ``place_on_floor`` has to lift it by half its height).
BODY = (0.30, 0.25, 0.20)          # depth x, width y, height z (m)
LID = (0.30, 0.25, 0.02)
HINGE_O = np.array([0.15, 0.0, 0.10])   # back top edge, axis +y (positive opens)
UPPER = 2.0
R_UP = rpy_to_matrix((np.pi / 2.0, 0.0, -np.pi / 2.0))   # mesh (Y-up) -> object (z-up)


def _mesh_frame(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    T = np.eye(4)
    T[:3, :3] = R_UP.T
    return mesh.copy().apply_transform(T)


def _box(extents, centre) -> trimesh.Trimesh:
    m = trimesh.creation.box(extents=extents)
    m.apply_translation(centre)
    return m


def _fmt(v) -> str:
    return " ".join(f"{float(x):.9g}" for x in v)


def write_partnet_box(folder: Path) -> Path:
    """Write the asset; returns the URDF path."""
    objs = folder / "textured_objs"
    objs.mkdir(parents=True, exist_ok=True)
    body = _box(BODY, (0.0, 0.0, 0.0))
    lid = _box(LID, (0.0, 0.0, BODY[2] / 2 + LID[2] / 2))
    handle = _box((0.03, 0.08, 0.02), (-0.165, 0.0, BODY[2] / 2 + LID[2] / 2))
    button = _box((0.02, 0.04, 0.04), (0.0, BODY[1] / 2 + 0.01, 0.0))
    for name, mesh, ext in (("original-1", body, "obj"), ("original-2", lid, "obj"),
                            ("original-3", handle, "stl"), ("original-4", button, "obj")):
        m = _mesh_frame(mesh)
        if ext == "obj":
            (objs / f"{name}.obj").write_text(trimesh.exchange.obj.export_obj(m))
        else:
            m.export(objs / f"{name}.stl")
    hinge_m = R_UP.T @ HINGE_O
    axis_m = R_UP.T @ np.array([0.0, 1.0, 0.0])
    button_axis_m = R_UP.T @ np.array([0.0, -1.0, 0.0])

    def geom(tag, mesh, origin=(0.0, 0.0, 0.0)):
        return (f'<{tag}><origin xyz="{_fmt(origin)}"/><geometry>'
                f'<mesh filename="textured_objs/{mesh}"/></geometry></{tag}>')

    def link(name, mesh):
        return f'<link name="{name}">{geom("visual", mesh)}{geom("collision", mesh)}</link>'

    text = f"""<?xml version="1.0"?>
<robot name="partnet_box">
  <link name="base"/>
  {link("link_0", "original-1.obj")}
  <link name="link_1">
    {geom("visual", "original-2.obj", -hinge_m)}
    {geom("collision", "original-2.obj", -hinge_m)}
    {geom("visual", "original-3.stl", -hinge_m)}
  </link>
  {link("link_2", "original-4.obj")}
  <joint name="joint_0" type="revolute">
    <origin xyz="{_fmt(hinge_m)}" rpy="0 0 0"/><axis xyz="{_fmt(axis_m)}"/>
    <parent link="link_0"/><child link="link_1"/><limit lower="0" upper="{UPPER}"/>
  </joint>
  <joint name="joint_1" type="fixed">
    <origin xyz="0 0 0" rpy="1.570796326794897 0 -1.570796326794897"/>
    <parent link="base"/><child link="link_0"/>
  </joint>
  <joint name="joint_2" type="prismatic">
    <origin xyz="0 0 0"/><axis xyz="{_fmt(button_axis_m)}"/>
    <parent link="link_0"/><child link="link_2"/><limit lower="0" upper="0.01"/>
  </joint>
</robot>
"""
    path = folder / "mobility.urdf"
    path.write_text(text)
    return path
