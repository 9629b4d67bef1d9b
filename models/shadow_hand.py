"""Shadow Hand (gymnasium-robotics MJCF) converted to SDFormat for Drake, and its plant API.

Source: ``gymnasium_robotics/envs/assets/hand/reach.xml`` — the smallest shipped top-level
MJCF holding the hand; it sets ``<compiler angle="radian" meshdir=...>`` and includes, unchanged,
``shared.xml`` (defaults, contact pairs, tendons, actuators), ``shared_asset.xml`` (meshes) and
``robot.xml`` (the kinematic tree). ``robot.xml`` alone is a fragment MuJoCo cannot load. Only
the subtree of ``robot0:forearm`` is converted: the "hand mount" body is dropped, so the forearm
is the root body, welded by ``add_shadow_hand`` to any parent frame. Licence of the assets:
``SHADOW_HAND_LICENSE.md`` beside this file.

Root (base) frame F = body ``forearm`` (MJCF ``robot0:forearm``), the frame ``X_PH`` places.
Its origin is on the forearm axis 0.04 m below the forearm's visual mesh (which spans
z_F in [0.040, 0.268] m, x_F in ±0.068 m, y_F in [-0.058, 0.078] m). At q = 0 the hand is
straight: +z_F runs along the forearm through the wrist joints (WRJ1 at z = 0.256 m, WRJ0 and
the palm frame at z = 0.290 m) to the fingertips (S_mftip at (0.011, 0, 0.485) m); the palm
normal (the inside of the hand, where the fingers curl to) is -y_F; +x_F points to the first
finger (FF) and thumb side, -x_F to the little finger (LF). WRJ1 turns about +y_F (radial/ulnar
deviation), WRJ0 about +x_F (flexion: positive tilts the fingers toward -y_F).

Actuation (``add_shadow_hand``): 20 Drake joint actuators in ``HAND_ACTUATED_JOINT_NAMES``
order (= the MJCF actuator order = the order of ``get_desired_state_input_port(instance)``,
which takes [q_desired (20), v_desired (20)]). Each has a PD controller ``HAND_PD_GAINS`` (Drake
``PdControllerGains``, evaluated implicitly by SAP) clamped at the MJCF ``forcerange``; MJCF
joint damping and armature (as rotor inertia) are kept. The distal joint J0 of FF/MF/RF/LF
has no actuator: a coupler constraint q_J0 = q_J1 ties it to J1 (on the real hand one tendon
drives J1 + J0; the MJCF approximates it with a fixed tendon J0 ≈ 1.14 J1 ± 0.14 rad, here
1:1). Coupler constraints need a discrete plant using the SAP solver (contact approximation
kSap, kLagged or kSimilar). Self-collision follows the MJCF: only its explicit contact pairs.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import DiscreteContactSolver, MultibodyPlant
from pydrake.multibody.tree import Body, Frame, Joint, JointActuatorIndex, ModelInstanceIndex

from dart_drake.models.mjcf_convert import MjcfModel, load_mjcf, quat_to_matrix
from dart_drake.models.mjcf_to_sdf import geom_role, write_sdf

CONVERTER_VERSION = "7"
PERCEPTION_MIN_FACES = 60
PERCEPTION_FACE_RATIO = 16
SOURCE_ENTRY = "hand/reach.xml"
ROOT_BODY = "robot0:forearm"
NAME_PREFIX = "robot0:"
CACHE_ENV = "DART_DRAKE_CACHE_DIR"
SDF_NAME = "shadow_hand.sdf"

HAND_JOINT_NAMES: tuple[str, ...] = (  # MuJoCo qpos order of the source MJCF
    "WRJ1", "WRJ0", "FFJ3", "FFJ2", "FFJ1", "FFJ0", "MFJ3", "MFJ2", "MFJ1", "MFJ0",
    "RFJ3", "RFJ2", "RFJ1", "RFJ0", "LFJ4", "LFJ3", "LFJ2", "LFJ1", "LFJ0",
    "THJ4", "THJ3", "THJ2", "THJ1", "THJ0")
HAND_ACTUATED_JOINT_NAMES: tuple[str, ...] = (  # MJCF actuator order = desired-state order
    "WRJ1", "WRJ0", "FFJ3", "FFJ2", "FFJ1", "MFJ3", "MFJ2", "MFJ1", "RFJ3", "RFJ2", "RFJ1",
    "LFJ4", "LFJ3", "LFJ2", "LFJ1", "THJ4", "THJ3", "THJ2", "THJ1", "THJ0")
HAND_COUPLED_JOINT_NAMES: tuple[tuple[str, str], ...] = (  # (J1 driver, J0 follower)
    ("FFJ1", "FFJ0"), ("MFJ1", "MFJ0"), ("RFJ1", "RFJ0"), ("LFJ1", "LFJ0"))
FINGERS: tuple[str, ...] = ("ff", "mf", "rf", "lf", "th")
FINGER_BODY_NAMES: dict[str, tuple[str, str, str]] = {  # proximal -> distal
    f: (f"{f}proximal", f"{f}middle", f"{f}distal") for f in FINGERS}
FINGERTIP_FRAME_NAMES: dict[str, str] = {f: f"S_{f}tip" for f in FINGERS}


WRIST_PD_GAINS = (20.0, 1.0)
FINGER_PD_GAINS = (10.0, 0.1)
#: (p [N·m/rad], d [N·m·s/rad]) per actuated joint: Drake PdControllerGains, u = p (q_d - q) +
#: d (v_d - v), clamped at the MJCF forcerange (wrist 4.785/2.175 N·m, fingers 0.7245-0.9 N·m,
#: thumb 0.81-2.37 N·m). The MJCF joint damping (wrist 0.5, others 0.1 N·m·s/rad) and armature
#: (0.005 / 0.001 kg·m²) act on top. Tuned (time step 4 ms, gravity off; same at 2, 5 and 10 ms
#: and for sap/lagged/similar) so a step of every target settles within 2 % in < 0.4 s with
#: < 2 % overshoot; the MJCF's own kp (5 wrist, 1 fingers, no kd) is 2x-10x softer. A finger's
#: stiffness of 10 N·m/rad resists 1 N at a 10 cm lever with a 0.01 rad deflection.
HAND_PD_GAINS: dict[str, tuple[float, float]] = {
    n: WRIST_PD_GAINS if n.startswith("WR") else FINGER_PD_GAINS
    for n in HAND_ACTUATED_JOINT_NAMES}


def source_assets_dir() -> Path:
    """gymnasium_robotics/envs/assets, located without importing gymnasium_robotics."""
    spec = importlib.util.find_spec("gymnasium_robotics")
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError("gymnasium-robotics (source of the Shadow Hand) is not installed")
    return Path(next(iter(spec.submodule_search_locations))) / "envs" / "assets"


def load_source_mjcf() -> MjcfModel:
    """The source MJCF (forearm subtree, names without ``robot0:``)."""
    return load_mjcf(source_assets_dir() / SOURCE_ENTRY, ROOT_BODY, NAME_PREFIX)


def default_cache_dir() -> Path:
    """``$DART_DRAKE_CACHE_DIR`` if set, else platformdirs ``user_cache_dir("dart_drake")``."""
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env)
    from platformdirs import user_cache_dir

    return Path(user_cache_dir("dart_drake"))


def _cache_key(model: MjcfModel) -> str:
    h = hashlib.sha256()
    h.update(json.dumps({"converter": CONVERTER_VERSION, "trimesh": trimesh.__version__,
                         "gains": HAND_PD_GAINS}, sort_keys=True).encode())
    root = source_assets_dir()
    for f in model.source_files:
        h.update(str(f.relative_to(root)).encode() + b"\0")
        h.update(f.read_bytes())
    return h.hexdigest()[:20]


def perception_mesh(tm: trimesh.Trimesh) -> trimesh.Trimesh:
    """A decimated copy of a visual mesh for the camera (perception role only).

    The camera renders 64x64 images in which a pixel spans ~2.5 cm at the object, so the
    full meshes (≈ 34k triangles for the hand, 19k of them the forearm) cost render time
    and buy nothing. Quadric decimation to max(``PERCEPTION_MIN_FACES``, faces /
    ``PERCEPTION_FACE_RATIO``) (60, /16; the minimum was 200: the small finger and
    knuckle meshes drop from 200 to 60 triangles, the forearm and palm keep theirs,
    whose further decimation moved the cloud) keeps the labeled cloud
    (tests/systems/test_perception_meshes.py). A mesh whose open
    boundaries stop the decimation far above the target (the forearm shell) is replaced
    by its decimated convex hull, which is what a camera sees of it from outside.
    """
    target = max(PERCEPTION_MIN_FACES, len(tm.faces) // PERCEPTION_FACE_RATIO)
    if len(tm.faces) <= target:
        return tm
    merged = tm.copy()
    merged.merge_vertices()
    out = merged.simplify_quadric_decimation(face_count=target)
    if len(out.faces) > 2 * target:
        hull = merged.convex_hull
        out = hull.simplify_quadric_decimation(face_count=target) if len(
            hull.faces) > target else hull
    return out


def _write_obj(tm: trimesh.Trimesh, path: Path) -> None:
    path.write_text(trimesh.exchange.obj.export_obj(
        tm, include_normals=True, include_color=False, include_texture=False, digits=12))


def _convert(model: MjcfModel, out_dir: Path) -> None:
    """STL -> OBJ (scale baked in, metres) for every used mesh, plus a decimated copy for
    the camera, then the SDFormat file."""
    uris, lod_uris = {}, {}
    for name, mesh in model.meshes.items():
        tm = trimesh.load(mesh.file, force="mesh")
        tm.apply_scale(mesh.scale)
        _write_obj(tm, out_dir / f"{name}.obj")
        _write_obj(perception_mesh(tm), out_dir / f"{name}_perception.obj")
        uris[name] = f"{name}.obj"
        lod_uris[name] = f"{name}_perception.obj"
    write_sdf(model, out_dir / SDF_NAME, uris, "shadow_hand", HAND_PD_GAINS, lod_uris)
    (out_dir / "source.json").write_text(json.dumps(
        {"converter": CONVERTER_VERSION, "files": [str(f) for f in model.source_files]}, indent=1))


def shadow_hand_model_path(cache_dir: Path | None = None) -> Path:
    """Path of the converted SDFormat model (converted on first use, then reused).

    Cached in ``<cache_dir>/shadow_hand/<key>/`` where key hashes the source MJCF/STL files,
    the converter version and the PD gains; built in a temporary folder and renamed into place
    (atomic), so concurrent processes never see a half-written model.
    """
    model = load_source_mjcf()
    base = Path(cache_dir or default_cache_dir()) / "shadow_hand"
    final = base / _cache_key(model)
    if (final / SDF_NAME).is_file():
        return final / SDF_NAME
    if final.exists():  # an incomplete folder: only possible if someone removed files from it
        shutil.rmtree(final, ignore_errors=True)
    base.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".tmp-", dir=base))
    os.chmod(tmp, 0o755)  # mkdtemp makes it private; the cache is plain data
    try:
        _convert(model, tmp)
        try:
            os.rename(tmp, final)
        except OSError:  # another process finished first; its copy is identical
            if not (final / SDF_NAME).is_file():
                raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return final / SDF_NAME


@dataclass(frozen=True)
class ShadowHand:
    """Handles of one Shadow Hand in a MultibodyPlant (see the module docstring for frames)."""

    instance: ModelInstanceIndex
    base_body: Body  # forearm (root frame F)
    palm_body: Body
    finger_bodies: dict[str, list[Body]]  # "ff","mf","rf","lf","th": proximal, middle, distal
    actuated_joints: list[Joint]  # 20, desired-state order
    coupled_pairs: list[tuple[Joint, Joint]]  # (J1, J0)
    fingertip_frames: dict[str, Frame]  # the MJCF S_*tip sites
    joints: list[Joint]  # 24, HAND_JOINT_NAMES order


def add_shadow_hand(plant: MultibodyPlant, parent_frame: Frame, X_PH: RigidTransform,
                    name: str = "shadow_hand", *, disable_gravity: bool = True) -> ShadowHand:
    """Parse the hand into ``plant`` and weld its root frame F (forearm) at ``X_PH`` in
    ``parent_frame``. Adds the four J1-J0 coupler constraints, hence requires a discrete plant
    with the SAP solver (``DiscreteContactApproximation`` kSap, kLagged or kSimilar), not yet
    finalized. ``disable_gravity`` switches gravity off for this model instance (the
    equivalent of DexArt's passive-force compensation)."""
    if plant.is_finalized():
        raise ValueError("add_shadow_hand: plant is already finalized")
    if plant.time_step() <= 0 or plant.get_discrete_contact_solver() != DiscreteContactSolver.kSap:
        raise ValueError("add_shadow_hand: needs a discrete plant with the SAP solver (contact "
                         "approximation kSap, kLagged or kSimilar) for the coupler constraints")
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (instance,) = parser.AddModels(str(shadow_hand_model_path()))
    plant.RenameModelInstance(instance, name)
    base = plant.GetBodyByName("forearm", instance)
    plant.WeldFrames(parent_frame, base.body_frame(), X_PH)
    joint = {n: plant.GetJointByName(n, instance) for n in HAND_JOINT_NAMES}
    pairs = [(joint[a], joint[b]) for a, b in HAND_COUPLED_JOINT_NAMES]
    for j1, j0 in pairs:
        plant.AddCouplerConstraint(joint0=j1, joint1=j0, gear_ratio=1.0, offset=0.0)
    if disable_gravity:
        plant.set_gravity_enabled(instance, False)
    actuators = [plant.get_joint_actuator(JointActuatorIndex(k))  # pre-finalize safe
                 for k in range(plant.num_actuators())]
    actuated = [a.joint() for a in actuators if a.model_instance() == instance]
    if [j.name() for j in actuated] != list(HAND_ACTUATED_JOINT_NAMES):
        raise RuntimeError(f"unexpected actuator order {[j.name() for j in actuated]}")
    return ShadowHand(
        instance=instance, base_body=base, palm_body=plant.GetBodyByName("palm", instance),
        finger_bodies={f: [plant.GetBodyByName(b, instance) for b in FINGER_BODY_NAMES[f]]
                       for f in FINGERS},
        actuated_joints=actuated, coupled_pairs=pairs,
        fingertip_frames={f: plant.GetFrameByName(FINGERTIP_FRAME_NAMES[f], instance)
                          for f in FINGERS},
        joints=[joint[n] for n in HAND_JOINT_NAMES])


def hand_actuated_limits(plant: MultibodyPlant, hand: ShadowHand) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) position limits [rad] of the 20 actuated joints, desired-state order."""
    lower = np.array([j.position_lower_limits()[0] for j in hand.actuated_joints])
    upper = np.array([j.position_upper_limits()[0] for j in hand.actuated_joints])
    return lower, upper


def finger_visual_meshes(bodies: list[str] | None = None,
                         cache_dir: Path | None = None) -> dict[str, trimesh.Trimesh]:
    """Visual mesh of each link, in metres, expressed in that link's Drake body frame B.

    B is the frame returned by ``plant.EvalBodyPoseInWorld(context, body)`` (= the MJCF body
    frame: origin on the link's joint axis, +z along the straight finger), so world points are
    ``X_WB @ p_B``. Default links: the 15 finger links of ``FINGER_BODY_NAMES``; any link with a
    visual mesh (e.g. "palm") can be named. Several visual meshes on a link are concatenated.
    """
    names = bodies or [b for f in FINGERS for b in FINGER_BODY_NAMES[f]]
    model = load_source_mjcf()
    obj_dir = shadow_hand_model_path(cache_dir).parent
    out = {}
    for name in names:
        parts = []
        for g in model.body(name).geoms:
            if geom_role(g) == "visual" and g.type == "mesh":
                tm = trimesh.load(obj_dir / f"{g.mesh}.obj", force="mesh", process=False)
                T = np.eye(4)
                T[:3, :3], T[:3, 3] = quat_to_matrix(g.quat), g.pos
                tm.apply_transform(T)
                parts.append(tm)
        if not parts:
            raise KeyError(f"link {name!r} has no visual mesh")
        out[name] = parts[0] if len(parts) == 1 else trimesh.util.concatenate(parts)
    return out
