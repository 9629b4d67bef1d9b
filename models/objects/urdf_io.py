"""User URDF assets (the PartNet-Mobility ``mobility.urdf`` layout DexArt and SAPIEN use)
as instances of an object family: the asset record, reading and checking with
``yourdfpy``, and the conversion to a URDF Drake's parser takes. No Drake import here
(``urdf_object.py`` adds a converted asset to a plant).

An asset names its family, its URDF, the **functional joint** (the one the family's task
drives: revolute, continuous or prismatic) and the **functional links** (render label 1,
the part the hand must work; default: the joint's child link and every link fixed to
it). ``q_start``/``q_goal`` default to the joint's lower/upper limit; the grasp point
(the frame the approach distance is measured to) defaults to the centre of the bounding
box of the functional links' collision geometry at ``q_start``.

The conversion (``convert_for_drake``) writes ``<out_dir>/<family>_urdf_<name>.urdf``:

* every movable joint except the functional one becomes ``fixed`` at zero (a family's
  task drives one joint; a DexArt asset's other doors and buttons stay put);
* mesh paths (relative, ``package://``, ``file://``) are resolved and written as
  absolute ``file://`` URIs; meshes Drake cannot read (anything but ``.obj``: STL, DAE,
  PLY, ...) are converted to OBJ with trimesh into ``<out_dir>/meshes``;
* Drake treats a collision mesh as its convex hull for point contact (the station's
  contact model), so an OBJ part's collision is its convex hull: concave parts (a
  bucket's inside, a drawer's box) collide as solids — split them into convex OBJ pieces
  in the URDF if that matters;
* links without an ``<inertial>`` (PartNet-Mobility has none) get the mass and inertia of
  their collision geometry's convex hulls at ``density`` kg/m³;
* ``scale`` multiplies every length (mesh scales, primitive sizes, origins); inertias
  are recomputed for scaled links;
* the functional joint gets damping ``I_axis / 0.1 s`` (min 0.02) unless the URDF or
  the asset sets one, like the procedural joints (``sdf.joint_damping``);
* a root link ``object_frame`` is added: the object frame of the family's conventions
  (origin on the floor, front towards −x). The URDF root sits in it at (``xyz``,
  ``rpy``); ``place_on_floor`` then shifts it so the model's lowest point at ``q_start``
  is at z = 0 and its bounding box is centred on the z axis.
* every collision gets ``<drake:proximity_properties>`` with friction ``mu``.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import numpy as np
import yourdfpy

from dart_drake.models.objects.urdf_convert import functional_centre, write_drake_urdf

MOVABLE = ("revolute", "continuous", "prismatic")
NAME_RE = re.compile(r"^[A-Za-z0-9_.-]+$")
ASSET_FILE = "dart_drake.json"
ASSET_FORMAT = "dart_drake.urdf_asset"
ASSET_VERSION = 1
ROOT_LINK = "object_frame"


def _vec3(name: str, value) -> tuple[float, float, float]:
    v = tuple(float(x) for x in value)
    if len(v) != 3 or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    return v  # type: ignore[return-value]


@dataclass
class UrdfAsset:
    """A user URDF as an instance of ``family`` (instance id ``<family>/urdf/<index>``,
    ``urdf_instances.register_urdf_instance``; ``name`` names the Drake model and files).

    ``urdf``: path of the URDF (relative paths are relative to the asset JSON when read
    with :func:`load_asset`). ``package_dirs``: ``package://NAME`` -> folder, for meshes
    given as package URIs (default: a folder NAME above the URDF, else the URDF's own
    folder). Lengths are metres after ``scale``; angles radians.
    """

    family: str
    urdf: str
    name: str
    functional_joint: str
    functional_links: tuple[str, ...] = ()
    q_start: float | None = None
    q_goal: float | None = None
    grasp_link: str = ""
    grasp_xyz: tuple[float, float, float] | None = None
    scale: float = 1.0
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    place_on_floor: bool = False
    density: float = 500.0
    mu: float = 0.9
    damping: float | None = None
    package_dirs: dict[str, str] = field(default_factory=dict)
    #: the id's index (``<family>/urdf/<index:03d>``); None: the next free one.
    index: int | None = None
    #: the procedural instance an exported asset came from ("" for user assets).
    source_instance: str = ""

    def __post_init__(self) -> None:
        if not self.family or not self.family.isalpha() or not self.family.islower():
            raise ValueError(f"family must be a lower-case family name, got {self.family!r}")
        if not NAME_RE.match(self.name):
            raise ValueError(f"name must match {NAME_RE.pattern}, got {self.name!r}")
        if not self.functional_joint:
            raise ValueError("functional_joint must name a joint of the URDF, got ''")
        self.functional_links = tuple(self.functional_links)
        for key in ("q_start", "q_goal", "damping"):
            v = getattr(self, key)
            if v is not None and not np.isfinite(float(v)):
                raise ValueError(f"{key} must be finite, got {v!r}")
        if self.q_start is not None and self.q_goal is not None and self.q_start == self.q_goal:
            raise ValueError(f"q_start and q_goal must differ, got {self.q_start!r} for both")
        if self.grasp_xyz is not None:
            self.grasp_xyz = _vec3("grasp_xyz", self.grasp_xyz)
        self.xyz, self.rpy = _vec3("xyz", self.xyz), _vec3("rpy", self.rpy)
        for key in ("scale", "density", "mu"):
            v = float(getattr(self, key))
            if not np.isfinite(v) or v <= 0.0:
                raise ValueError(f"{key} must be a positive number, got {getattr(self, key)!r}")
        if self.index is not None and (isinstance(self.index, bool) or int(self.index) !=
                                       self.index or self.index < 0):
            raise ValueError(f"index must be a non-negative integer, got {self.index!r}")
        if self.damping is not None and self.damping < 0.0:
            raise ValueError(f"damping must be >= 0, got {self.damping!r}")

    def to_json(self) -> str:
        data = {"format": ASSET_FORMAT, "version": ASSET_VERSION, **asdict(self)}
        data["functional_links"] = list(self.functional_links)
        return json.dumps(data, indent=1, sort_keys=True) + "\n"


def load_asset(path: str | Path) -> UrdfAsset:
    """An asset from its JSON record (a file, or a folder holding ``dart_drake.json``);
    a relative ``urdf`` is resolved against the record's folder."""
    path = Path(path)
    if path.is_dir():
        path = path / ASSET_FILE
    data = json.loads(path.read_text())
    if data.pop("format", None) != ASSET_FORMAT:
        raise ValueError(f"{path}: not a {ASSET_FORMAT} record (field 'format')")
    version = data.pop("version", None)
    if version != ASSET_VERSION:
        raise ValueError(f"{path}: version must be {ASSET_VERSION}, got {version!r}")
    known = {f.name for f in fields(UrdfAsset)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(f"{path}: unknown fields {unknown}")
    asset = UrdfAsset(**data)
    if not Path(asset.urdf).is_absolute():
        asset = replace(asset, urdf=str((path.parent / asset.urdf).resolve()))
    return asset


@dataclass(frozen=True)
class CheckedAsset:
    """An asset after reading and checking its URDF: every default filled in."""

    asset: UrdfAsset
    urdf: yourdfpy.URDF
    joint_type: str
    axis: np.ndarray
    lower: float
    upper: float
    q_start: float
    q_goal: float
    base_link: str
    functional_links: tuple[str, ...]
    grasp_link: str
    grasp_xyz: tuple[float, float, float]
    mesh_files: dict[str, Path]


def resolve_mesh(filename: str, urdf_dir: Path, package_dirs: dict[str, str]) -> Path:
    """The file a URDF mesh name points to (relative, ``package://``, ``file://``)."""
    if filename.startswith("file://"):
        return Path(filename[len("file://"):])
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://"):].partition("/")
        if package in package_dirs:
            return Path(package_dirs[package]) / rest
        for parent in (urdf_dir, *urdf_dir.parents):
            if parent.name == package:
                return parent / rest
        return urdf_dir / rest
    path = Path(filename)
    return path if path.is_absolute() else urdf_dir / path


def _fixed_descendants(urdf: yourdfpy.URDF, link: str) -> list[str]:
    out = [link]
    for j in urdf.robot.joints:
        if j.parent == link and (j.type == "fixed"):
            out += _fixed_descendants(urdf, j.child)
    return out


def check_asset(asset: UrdfAsset) -> CheckedAsset:
    """Read ``asset.urdf`` with yourdfpy and check it; ValueError naming the bad value."""
    path = Path(asset.urdf)
    if not path.is_file():
        raise ValueError(f"urdf: no such file {str(path)!r}")
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=False,
                              build_collision_scene_graph=False)
    urdf.validate()
    # PartNet-Mobility writes <limit lower upper> without effort/velocity: tolerated.
    errors = [str(e) for e in urdf.errors if not re.search(
        r"<limit> of joint is missing attribute '(effort|velocity)'", str(e))]
    if errors:
        raise ValueError(f"urdf {str(path)!r} is invalid: {errors}")
    meshes = {}
    for link in urdf.robot.links:
        for g in [*link.visuals, *link.collisions]:
            if g.geometry is not None and g.geometry.mesh is not None:
                f = resolve_mesh(g.geometry.mesh.filename, path.parent, asset.package_dirs)
                if not f.is_file():
                    raise ValueError(f"link {link.name!r}: mesh {g.geometry.mesh.filename!r} "
                                     f"not found (looked for {str(f)!r})")
                meshes[g.geometry.mesh.filename] = f
    if asset.functional_joint not in urdf.joint_map:
        raise ValueError(f"functional_joint {asset.functional_joint!r} is not a joint of "
                         f"{str(path)!r} (joints: {sorted(urdf.joint_map)})")
    joint = urdf.joint_map[asset.functional_joint]
    if joint.type not in MOVABLE:
        raise ValueError(f"functional_joint {joint.name!r} must be one of {list(MOVABLE)}, "
                         f"got type {joint.type!r}")
    axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), float)
    if not np.all(np.isfinite(axis)) or np.linalg.norm(axis) < 1e-9:
        raise ValueError(f"joint {joint.name!r}: axis must be a non-zero vector, got {axis}")
    if joint.type == "continuous":
        lower, upper = -np.inf, np.inf
        if asset.q_start is None or asset.q_goal is None:
            raise ValueError(f"joint {joint.name!r} is continuous: the asset must give "
                             "q_start and q_goal")
    else:
        if joint.limit is None or joint.limit.lower is None or joint.limit.upper is None:
            raise ValueError(f"joint {joint.name!r}: needs <limit lower upper>")
        lower, upper = float(joint.limit.lower), float(joint.limit.upper)
        if not lower < upper:
            raise ValueError(f"joint {joint.name!r}: limits must have lower < upper, got "
                             f"[{lower}, {upper}]")
    if joint.type == "prismatic":
        lower, upper = lower * asset.scale, upper * asset.scale
    q_start = lower if asset.q_start is None else float(asset.q_start)
    q_goal = upper if asset.q_goal is None else float(asset.q_goal)
    for key, q in (("q_start", q_start), ("q_goal", q_goal)):
        if not lower - 1e-9 <= q <= upper + 1e-9:
            raise ValueError(f"{key} must be within joint {joint.name!r}'s limits "
                             f"[{lower}, {upper}], got {q}")
    children = {j.child for j in urdf.robot.joints}
    roots = [lk.name for lk in urdf.robot.links if lk.name not in children]
    if len(roots) != 1:
        raise ValueError(f"urdf {str(path)!r} must be one tree with one root link, got roots "
                         f"{roots}")
    base_link = roots[0]
    if ROOT_LINK in urdf.link_map:
        raise ValueError(f"urdf {str(path)!r}: the link name {ROOT_LINK!r} is reserved")
    functional = asset.functional_links or tuple(_fixed_descendants(urdf, joint.child))
    for name in functional:
        if name not in urdf.link_map:
            raise ValueError(f"functional_links: {name!r} is not a link of {str(path)!r}")
        if name == base_link:
            raise ValueError(f"functional_links: {name!r} is the root link")
    grasp_link = asset.grasp_link or functional[0]
    if grasp_link not in urdf.link_map:
        raise ValueError(f"grasp_link {grasp_link!r} is not a link of {str(path)!r}")
    checked = CheckedAsset(asset, urdf, joint.type, axis / np.linalg.norm(axis), lower, upper,
                           q_start, q_goal, base_link, tuple(functional), grasp_link,
                           (0.0, 0.0, 0.0), meshes)
    grasp = asset.grasp_xyz
    if grasp is None:
        grasp = functional_centre(checked)
    return replace(checked, grasp_xyz=tuple(float(x) for x in grasp))


def convert_for_drake(checked: CheckedAsset, out_dir: str | Path) -> Path:
    """Write the Drake-ready URDF of a checked asset (see the module docstring)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return write_drake_urdf(checked, out_dir, ROOT_LINK)


def asset_digest(asset: UrdfAsset) -> str:
    """SHA-256 over the asset record and the bytes of its URDF (a cache key)."""
    h = hashlib.sha256(asset.to_json().encode())
    h.update(Path(asset.urdf).read_bytes())
    return h.hexdigest()[:16]

