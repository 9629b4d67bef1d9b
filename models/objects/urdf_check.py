"""Round-trip check of an exported instance: the URDF read by yourdfpy and by Drake
against the procedural SDFormat model in Drake (joint type, axis, limits, damping,
masses, and every link's pose at several joint positions)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yourdfpy
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from dart_drake.models.objects.registry import add_object, instance_model, joint_targets
from dart_drake.models.objects.urdf_export import joint_type

#: joint positions checked, as fractions of the way from q_start to q_goal.
FRACTIONS = (0.0, 0.3, 0.7, 1.0)


@dataclass(frozen=True)
class RoundTrip:
    """What the three readings of one exported instance gave (errors are maxima)."""

    instance_id: str
    yourdfpy_valid: bool
    joint_types: tuple[str, str, str]      # spec, yourdfpy, Drake (URDF)
    axis_error: float                      # |axis| differences, yourdfpy and Drake vs SDF
    limit_error: float                     # position limits, rad (m)
    damping_error: float
    mass_error: float                      # kg, per body
    pose_error_drake: float                # m (+ rad): link poses, URDF vs SDF in Drake
    pose_error_yourdfpy: float             # m (+ rad): yourdfpy FK vs SDF in Drake
    positions: tuple[float, ...]

    def ok(self, tol: float = 1e-6) -> bool:
        kinds = {"revolute": "revolute", "prismatic": "prismatic"}
        types = (kinds[self.joint_types[0]], self.joint_types[1], self.joint_types[2])
        return (self.yourdfpy_valid and len(set(types)) == 1
                and max(self.axis_error, self.limit_error, self.damping_error,
                        self.mass_error, self.pose_error_drake,
                        self.pose_error_yourdfpy) <= tol)


def _pose_error(X_a, X_b) -> float:
    dp = np.linalg.norm(X_a.translation() - X_b.translation())
    dR = np.linalg.norm(X_a.rotation().matrix() - X_b.rotation().matrix())
    return float(dp + dR)


def _set_position(plant: MultibodyPlant, context, joint, q: float) -> None:
    """Set a one-dof joint's coordinate (revolute or prismatic)."""
    positions = plant.GetPositions(context)
    positions[joint.position_start()] = q
    plant.SetPositions(context, positions)


def roundtrip(instance_id: str, urdf_path: str | Path,
              fractions: tuple[float, ...] = FRACTIONS) -> RoundTrip:
    """Compare ``urdf_path`` (``export_urdf(instance_id, ...)``) to the procedural model."""
    spec = instance_model(instance_id)
    js = spec.joint
    u = yourdfpy.URDF.load(str(urdf_path), load_meshes=False, build_scene_graph=True)
    valid = bool(u.validate())
    uj = u.joint_map[js.name]

    sdf, urdf = MultibodyPlant(0.0), MultibodyPlant(0.0)
    handle = add_object(sdf, instance_id)
    (inst,) = Parser(urdf).AddModels(str(urdf_path))
    root = urdf.GetBodyByName(spec.links[0].name, inst)
    urdf.WeldFrames(urdf.world_frame(), root.body_frame())
    sdf.Finalize()
    urdf.Finalize()
    ja, jb = handle.joint, urdf.GetJointByName(js.name, inst)
    axis = np.asarray(js.axis, float)

    def drake_axis(j):
        return np.asarray(j.revolute_axis() if j.type_name() == "revolute"
                          else j.translation_axis(), float)

    axis_err = max(np.abs(np.asarray(uj.axis, float) - axis).max(),
                   np.abs(drake_axis(jb) - drake_axis(ja)).max())
    limits_a = np.r_[ja.position_lower_limits(), ja.position_upper_limits()]
    limits_b = np.r_[jb.position_lower_limits(), jb.position_upper_limits()]
    limits_u = np.r_[uj.limit.lower, uj.limit.upper]
    limit_err = max(np.abs(limits_b - limits_a).max(), np.abs(limits_u - limits_a).max())
    damping_err = float(np.abs(jb.default_damping_vector() - ja.default_damping_vector()).max())
    mass_err = 0.0
    for link in spec.links:
        ba, bb = sdf.GetBodyByName(link.name), urdf.GetBodyByName(link.name, inst)
        mass_err = max(mass_err, abs(ba.default_mass() - bb.default_mass()))

    q_start, q_goal = joint_targets(instance_id)
    positions = tuple(q_start + f * (q_goal - q_start) for f in fractions)
    ca, cb = sdf.CreateDefaultContext(), urdf.CreateDefaultContext()
    err_drake = err_yourdfpy = 0.0
    for q in positions:
        _set_position(sdf, ca, ja, q)
        _set_position(urdf, cb, jb, q)
        u.update_cfg({js.name: q})
        for link in spec.links:
            X_a = sdf.GetBodyByName(link.name).EvalPoseInWorld(ca)
            X_b = urdf.GetBodyByName(link.name, inst).EvalPoseInWorld(cb)
            err_drake = max(err_drake, _pose_error(X_a, X_b))
            T = np.asarray(u.get_transform(link.name, spec.links[0].name), float)
            err_yourdfpy = max(err_yourdfpy, float(
                np.linalg.norm(T[:3, 3] - X_a.translation())
                + np.linalg.norm(T[:3, :3] - X_a.rotation().matrix())))
    return RoundTrip(instance_id, valid, (joint_type(spec), uj.type, jb.type_name()),
                     float(axis_err), float(limit_err), damping_err, float(mass_err),
                     err_drake, err_yourdfpy, positions)
