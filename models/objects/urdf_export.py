"""Export a procedural instance as a URDF + meshes folder other simulators can load.

``export_urdf(instance_id, out_dir)`` writes::

    out_dir/
      <model>.urdf        links, the functional joint, inertials, visuals, collisions
      meshes/*.obj        one OBJ per distinct capsule (URDF has no capsule primitive)
      dart_drake.json     the asset record (family, functional joint and links, q_start,
                          q_goal, grasp point): ``urdf_io.load_asset`` reads it back

Boxes, cylinders and spheres stay URDF primitives; capsules become closed triangle
meshes (``trimesh.creation.capsule`` with ``count=CAPSULE_COUNT``), used
as visual and collision geometry (a capsule mesh is convex, so Drake's convex-hull
treatment of meshes for point contact is exact up to the tessellation). Inertials are
the procedural model's own (``Link.mass_properties``), so the exported model has the
same masses and inertias whatever geometry a simulator builds. Friction and the
point-contact stiffness are written as Drake's ``<drake:proximity_properties>`` inside
each ``<collision>`` (other URDF readers ignore the element). Joint limits: the URDF
``<limit>`` requires ``effort`` and ``velocity`` (yourdfpy's ``validate`` refuses a
file without them). The procedural joint is passive and has no velocity limit, so
``effort="0"`` (no actuator, as in the SDFormat) and ``velocity`` is
``PASSIVE_VELOCITY_LIMIT`` — a modelling choice, not a measurement: far above any
speed the hand gives a part (``velocity="0"`` would make Drake's velocity limits
zero). It is the one joint property that differs from the SDFormat model in Drake
(there: unlimited).

Link frames: URDF link frames are defined by the joints. The procedural links are never
rotated, so the child's joint origin is its position relative to the parent and the
axis is unchanged. The root link (``base``) is the object frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from dart_drake.models.objects.sdf import Link, ModelSpec, Part
from dart_drake.models.objects.sdf import _e as sdf_sci
from dart_drake.models.objects.sdf import _f as sdf_fixed
from dart_drake.models.objects.urdf_convert import PASSIVE_VELOCITY_LIMIT
from dart_drake.models.objects.urdf_io import ASSET_FILE, NAME_RE, UrdfAsset

#: tessellation of exported capsules (trimesh's ``count``: around the axis, along it).
CAPSULE_COUNT = (32, 16)
INERTIA_ENTRIES = {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1),
                   "iyz": (1, 2), "izz": (2, 2)}


def _f(v: float) -> str:
    """Lengths, angles, masses: the SDFormat writer's 6 decimals (same values in Drake)."""
    return sdf_fixed(v)


def _v(values) -> str:
    return " ".join(_f(x) for x in values)


def capsule_mesh(radius: float, length: float) -> trimesh.Trimesh:
    """A closed capsule mesh along local z, centred, ``length`` between the cap centres."""
    return trimesh.creation.capsule(height=length, radius=radius,
                                    count=list(CAPSULE_COUNT))


def _capsule_file(part: Part, mesh_dir: Path) -> str:
    r, length = part.size
    name = f"capsule_r{r:.6f}_l{length:.6f}.obj"
    path = mesh_dir / name
    if not path.exists():
        mesh_dir.mkdir(parents=True, exist_ok=True)
        text = trimesh.exchange.obj.export_obj(capsule_mesh(r, length), include_normals=True,
                                               include_color=False, include_texture=False)
        path.write_text(text)
    return f"meshes/{name}"


def _geometry(part: Part, mesh_dir: Path) -> str:
    s = part.size
    if part.kind == "box":
        return f'<box size="{_v(s)}"/>'
    if part.kind == "cylinder":
        return f'<cylinder radius="{_f(s[0])}" length="{_f(s[1])}"/>'
    if part.kind == "sphere":
        return f'<sphere radius="{_f(s[0])}"/>'
    return f'<mesh filename="{_capsule_file(part, mesh_dir)}"/>'


def _link_urdf(link: Link, mesh_dir: Path) -> list[str]:
    com, inertia = link.mass_properties()
    out = [f'  <link name="{link.name}">',
           "    <inertial>",
           f'      <origin xyz="{_v(com)}" rpy="0 0 0"/>',
           f'      <mass value="{_f(link.mass)}"/>',
           "      <inertia " + " ".join(
               f'{k}="{sdf_sci(inertia[i, j])}"' for k, (i, j) in INERTIA_ENTRIES.items())
           + "/>",
           "    </inertial>"]
    for i, p in enumerate(link.parts):
        origin = f'<origin xyz="{_v(p.xyz)}" rpy="{_v(p.rpy)}"/>'
        geom = f"<geometry>{_geometry(p, mesh_dir)}</geometry>"
        if p.visual:
            out.append(f'    <visual name="v{i}">{origin}{geom}'
                       f'<material name="{link.name}_v{i}"><color rgba="{_v(p.color)}"/>'
                       "</material></visual>")
        if p.collide:
            stiffness = ("" if p.stiffness is None else
                         f'<drake:point_contact_stiffness value="{_f(p.stiffness)}"/>')
            out.append(f'    <collision name="c{i}">{origin}{geom}'
                       "<drake:proximity_properties>"
                       f'<drake:mu_dynamic value="{_f(link.mu)}"/>'
                       f'<drake:mu_static value="{_f(link.mu)}"/>{stiffness}'
                       "</drake:proximity_properties></collision>")
    out.append("  </link>")
    return out


def joint_type(model: ModelSpec) -> str:
    """``"revolute"`` or ``"prismatic"`` for the model's functional joint spec."""
    return getattr(model.joint, "kind", None) or (
        "prismatic" if "prismatic" in type(model.joint).__name__.lower() else "revolute")


def model_to_urdf(model: ModelSpec, out_dir: Path) -> str:
    """URDF text of ``model``; capsule meshes are written under ``out_dir/meshes``."""
    mesh_dir = Path(out_dir) / "meshes"
    root = model.links[0]
    if any(abs(c) > 0.0 for c in root.xyz):
        raise ValueError(f"the root link {root.name!r} must sit at the model origin, "
                         f"got xyz={root.xyz}")
    j = model.joint
    parent, child = model.link(j.parent), model.link(j.child)
    offset = np.asarray(child.xyz, float) - np.asarray(parent.xyz, float)
    lines = ['<?xml version="1.0"?>',
             f"<!-- {model.name}: exported by dart_drake.models.objects.urdf_export; "
             f"functional joint {j.name!r}, functional link {j.child!r} (see {ASSET_FILE}) -->",
             f'<robot name="{model.name}" xmlns:drake="http://drake.mit.edu">']
    for link in model.links:
        lines += _link_urdf(link, mesh_dir)
    lines += [f'  <joint name="{j.name}" type="{joint_type(model)}">',
              f'    <parent link="{j.parent}"/>',
              f'    <child link="{j.child}"/>',
              f'    <origin xyz="{_v(offset)}" rpy="0 0 0"/>',
              f'    <axis xyz="{_v(j.axis)}"/>',
              f'    <limit lower="{_f(j.lower)}" upper="{_f(j.upper)}" effort="0" '
              f'velocity="{_f(PASSIVE_VELOCITY_LIMIT)}"/>',
              f'    <dynamics damping="{_f(j.damping)}" friction="0"/>',
              "  </joint>",
              "</robot>", ""]
    return "\n".join(lines)


def export_urdf(instance_id: str, out_dir: str | Path, name: str | None = None) -> Path:
    """Write ``instance_id`` as ``out_dir/<name>.urdf`` + ``meshes/`` + ``dart_drake.json``
    (the asset record ``urdf_instances.register_urdf_instance`` reads back; ``name``, the
    model and file name, defaults to the id with '_'). Returns the URDF path."""
    from dart_drake.models.objects.registry import (
        family_model,
        instance_model,
        instance_params,
        model_name,
        parse_instance_id,
    )

    category, _, _ = parse_instance_id(instance_id)
    name = name or model_name(instance_id)
    if not NAME_RE.match(name):
        raise ValueError(f"name must match {NAME_RE.pattern}, got {name!r}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    family = family_model(category)
    model = instance_model(instance_id, name)
    urdf_path = out_dir / f"{name}.urdf"
    urdf_path.write_text(model_to_urdf(model, out_dir))
    q_start, q_goal = family.joint_targets(instance_params(instance_id))
    grasp = next(fr for fr in model.frames if fr.name == family.grasp_frame)
    asset = UrdfAsset(family=category, urdf=urdf_path.name, name=name,
                      functional_joint=family.joint_name,
                      functional_links=tuple(family.functional_links),
                      q_start=q_start, q_goal=q_goal, grasp_link=grasp.attached_to,
                      grasp_xyz=grasp.xyz, source_instance=instance_id)
    (out_dir / ASSET_FILE).write_text(asset.to_json())
    return urdf_path
