"""Registered URDF instances: ``register_urdf_instance(asset)`` checks and converts a
:class:`UrdfAsset` once and registers its id ``<family>/urdf/<index:03d>`` with the object
registry (``registry.register_instance`` with the ``InstanceSource`` of
``urdf_object.urdf_source``), so it works wherever instance ids do (``add_object``,
``EnvConfig.instances``, ``Scenario.object_instance``, ``list_instances(family, "urdf")``).

Registration is per process. Worker processes started with ``spawn`` (Ray,
SubprocVecEnv) do not inherit it: list the asset records in ``$DART_DRAKE_URDF_ASSETS``
(``os.pathsep``-separated JSON files or folders holding ``dart_drake.json``, each with
an explicit ``index``) and every process registers them on first lookup.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, replace
from pathlib import Path

from dart_drake.models.objects.urdf_io import (
    CheckedAsset,
    UrdfAsset,
    asset_digest,
    check_asset,
    convert_for_drake,
    load_asset,
)

URDF_SPLIT = "urdf"
URDF_ID_RE = re.compile(r"^([a-z]+)/urdf/(\d{3,})$")
ASSETS_ENV = "DART_DRAKE_URDF_ASSETS"
CACHE_ENV = "DART_DRAKE_URDF_CACHE"


@dataclass(frozen=True)
class RegisteredAsset:
    instance_id: str
    checked: CheckedAsset
    drake_urdf: Path

    @property
    def asset(self) -> UrdfAsset:
        return self.checked.asset


_REGISTERED: dict[str, RegisteredAsset] = {}


def cache_dir() -> Path:
    """Converted URDFs go here: ``$DART_DRAKE_URDF_CACHE`` or ``~/.cache/dart_drake/urdf``."""
    return Path(os.environ.get(CACHE_ENV) or Path.home() / ".cache" / "dart_drake" / "urdf")


def family_joint_kind(family: str) -> str:
    """``"revolute"`` or ``"prismatic"``: the kind of joint the family's task drives (that
    of its procedural model)."""
    from dart_drake.models.objects.registry import instance_model
    from dart_drake.models.objects.urdf_export import joint_type

    return joint_type(instance_model(f"{family}/seen/000"))


def _index_for(asset: UrdfAsset) -> int:
    """The asset's own index; else the id it already has (same family and name); else the
    next free index of its family."""
    if asset.index is not None:
        return int(asset.index)
    taken = []
    for iid, reg in _REGISTERED.items():
        if reg.asset.family == asset.family:
            if reg.asset.name == asset.name:
                return int(iid.rsplit("/", 1)[1])
            taken.append(int(iid.rsplit("/", 1)[1]))
    return max(taken, default=-1) + 1


def register_urdf_instance(asset: UrdfAsset | str | Path, out_dir: str | Path | None = None,
                           categories: tuple[str, ...] | None = None) -> str:
    """Check and convert an asset (an :class:`UrdfAsset` or the path of its JSON record);
    returns its id. Registering an id again replaces it (same family and name with no
    ``index``: the same id). ``out_dir``: the converted files' folder (default
    ``cache_dir()/<family>_<name>-<digest>``); ``categories``: the known families
    (default: the object registry's)."""
    if not isinstance(asset, UrdfAsset):
        asset = load_asset(asset)
    from dart_drake.models.objects.registry import register_instance
    from dart_drake.models.objects.urdf_object import urdf_source

    if categories is None:
        from dart_drake.models.objects.registry import categories as known

        categories = known()
    if asset.family not in categories:
        raise ValueError(f"family must be one of {list(categories)}, got {asset.family!r}")
    asset = replace(asset, index=_index_for(asset))
    instance_id = f"{asset.family}/{URDF_SPLIT}/{asset.index:03d}"
    checked = check_asset(asset)
    kind = "prismatic" if checked.joint_type == "prismatic" else "revolute"
    family_kind = family_joint_kind(asset.family)
    if kind != family_kind:
        raise ValueError(f"functional_joint {asset.functional_joint!r} is {checked.joint_type}; "
                         f"the {asset.family} task drives a {family_kind} joint")
    out = Path(out_dir) if out_dir is not None else (
        cache_dir() / f"{asset.family}_{asset.name}-{asset_digest(asset)}")
    reg = RegisteredAsset(instance_id, checked, convert_for_drake(checked, out))
    register_instance(instance_id, urdf_source(reg), replace=True)
    _REGISTERED[instance_id] = reg
    return instance_id


def register_listed_assets() -> None:
    """Register the records listed in ``$DART_DRAKE_URDF_ASSETS`` not registered yet."""
    for entry in filter(None, os.environ.get(ASSETS_ENV, "").split(os.pathsep)):
        asset = load_asset(entry)
        if asset.index is None:
            raise ValueError(f"${ASSETS_ENV}: the record {entry!r} needs an explicit 'index' "
                             "(ids must be the same in every process)")
        if f"{asset.family}/{URDF_SPLIT}/{asset.index:03d}" not in _REGISTERED:
            register_urdf_instance(asset)


def is_urdf_instance_id(instance_id: str) -> bool:
    """True for ids of the ``<family>/urdf/<index>`` form (registered or not)."""
    return isinstance(instance_id, str) and URDF_ID_RE.match(instance_id) is not None


def registered_asset(instance_id: str) -> RegisteredAsset:
    """The registered asset of a URDF id; ValueError naming the id if unknown."""
    if not is_urdf_instance_id(instance_id):
        raise ValueError(f"a URDF instance id looks like 'laptop/urdf/000', got "
                         f"{instance_id!r}")
    if instance_id not in _REGISTERED:
        register_listed_assets()
    if instance_id not in _REGISTERED:
        raise ValueError(f"URDF instance {instance_id!r} is not registered (call "
                         f"register_urdf_instance or list its record in ${ASSETS_ENV}); "
                         f"registered: {sorted(_REGISTERED)}")
    return _REGISTERED[instance_id]


def registered_urdf_instances(family: str | None = None) -> list[str]:
    """The registered URDF ids (of one family, or all), including ``$DART_DRAKE_URDF_ASSETS``."""
    register_listed_assets()
    return sorted(i for i in _REGISTERED if family is None or i.split("/")[0] == family)
