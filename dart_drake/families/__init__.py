"""The family registry: family name -> :class:`FamilySpec` (``dart_drake/families/spec.py``).

Each family is one module ``dart_drake/families/<name>.py`` defining ``SPEC``; the
registration line is its name in :data:`FAMILY_MODULES`. The modules are imported on the
first lookup (not at ``import dart_drake.families``), so the Drake model layer
(``models/objects``), the tasks and the systems can read the registry at call time
without an import cycle (the family modules import all of them). ``register_family``
adds a spec at run time (tests, plug-ins).
"""

from __future__ import annotations

import importlib

from dart_drake.families.spec import FamilySpec

#: The built-in families, in registry order (the one registration line per family).
FAMILY_MODULES: tuple[str, ...] = (
    "toilet", "laptop", "faucet", "bucket", "trashcan", "box", "dispenser", "drawer")

_REGISTRY: dict[str, FamilySpec] = {}
_state = "idle"  # -> "loading" -> "done"


def _load() -> None:
    global _state
    if _state == "done":
        return
    if _state == "loading":
        raise RuntimeError("the family registry was read while the family modules were being "
                           "imported: a module they import reads it at import time (move that "
                           "read into a function)")
    _state = "loading"
    try:
        for module in FAMILY_MODULES:
            spec = importlib.import_module(f"dart_drake.families.{module}").SPEC
            if spec.name != module:
                raise ValueError(f"dart_drake.families.{module}.SPEC is named {spec.name!r}")
            _REGISTRY.setdefault(spec.name, spec)
    except BaseException:
        _state = "idle"
        raise
    _state = "done"


def register_family(spec: FamilySpec, replace: bool = False) -> None:
    """Add ``spec`` to the registry (ValueError if its name is taken, unless ``replace``)."""
    if not isinstance(spec, FamilySpec):
        raise ValueError(f"register_family needs a FamilySpec, got {type(spec).__name__}")
    _load()
    if spec.name in _REGISTRY and not replace:
        raise ValueError(f"family {spec.name!r} is already registered")
    _REGISTRY[spec.name] = spec


def unregister_family(name: str) -> None:
    """Remove a family added with :func:`register_family` (tests)."""
    _load()
    if name in FAMILY_MODULES:
        raise ValueError(f"family {name!r} is built in (FAMILY_MODULES); cannot remove it")
    get_family(name)
    del _REGISTRY[name]


def family_names() -> tuple[str, ...]:
    """Every registered family name, in registry order."""
    _load()
    return tuple(_REGISTRY)


def all_families() -> tuple[FamilySpec, ...]:
    _load()
    return tuple(_REGISTRY.values())


def get_family(name: str) -> FamilySpec:
    """The spec of ``name``; ValueError naming the known families otherwise."""
    _load()
    spec = _REGISTRY.get(name)
    if spec is None:
        raise ValueError(f"family: unknown family {name!r}; known: {list(_REGISTRY)}")
    return spec


__all__ = ["FAMILY_MODULES", "FamilySpec", "all_families", "family_names", "get_family",
           "register_family", "unregister_family"]
