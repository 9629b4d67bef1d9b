"""Shared pieces of the object families: parameter validation, seeded sampling,
the ``Family`` descriptor and a few reusable primitive assemblies."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dart_drake.models.objects.sdf import ModelSpec, Part

# Colours (RGBA). Functional parts are orange in every family so a person sees them.
FUNCTIONAL_COLOR = (0.95, 0.55, 0.15, 1.0)
WHITE = (0.92, 0.92, 0.90, 1.0)
GREY = (0.55, 0.57, 0.60, 1.0)
DARK = (0.18, 0.19, 0.21, 1.0)
STEEL = (0.72, 0.74, 0.78, 1.0)
BLUE = (0.30, 0.45, 0.70, 1.0)
GREEN = (0.35, 0.55, 0.40, 1.0)
BROWN = (0.60, 0.45, 0.30, 1.0)


def check_range(name: str, value: float, lo: float, hi: float) -> None:
    """ValueError naming ``name`` unless lo <= value <= hi (and finite)."""
    if not np.isfinite(value) or value < lo or value > hi:
        raise ValueError(f"{name} must be in [{lo}, {hi}], got {value!r}")


def check_choice(name: str, value: str, choices: Sequence[str]) -> None:
    if value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")


def validate_ranges(obj: Any, ranges: dict[str, tuple[float, float]],
                    choices: dict[str, Sequence[str]] | None = None) -> None:
    """Validate every field of a params dataclass against its range table."""
    for name, (lo, hi) in ranges.items():
        check_range(name, getattr(obj, name), lo, hi)
    for name, options in (choices or {}).items():
        check_choice(name, getattr(obj, name), options)


def in_ranges(obj: Any, ranges: dict[str, tuple[float, float]]) -> bool:
    return all(lo <= getattr(obj, k) <= hi for k, (lo, hi) in ranges.items())


def draw(rng: np.random.Generator, lo: float, hi: float, decimals: int = 4) -> float:
    """Uniform draw rounded to ``decimals`` (0.1 mm for lengths): stable model text."""
    return round(float(rng.uniform(lo, hi)), decimals)


def draw_ranges(rng: np.random.Generator, ranges: dict[str, tuple[float, float]]
                ) -> dict[str, float]:
    """One draw per entry, in sorted key order (so adding a key elsewhere is explicit)."""
    return {k: draw(rng, *ranges[k]) for k in sorted(ranges)}


def draw_outside(rng: np.random.Generator, inner: tuple[float, float],
                 outer: tuple[float, float], margin: float) -> float:
    """A draw in ``outer`` but at least ``margin`` outside ``inner`` (either side)."""
    below = (outer[0], inner[0] - margin)
    above = (inner[1] + margin, outer[1])
    sides = [s for s in (below, above) if s[1] > s[0]]
    lo, hi = sides[int(rng.integers(len(sides)))]
    return draw(rng, lo, hi)


@dataclass(frozen=True)
class Family:
    """Everything the registry needs to know about one object family.

    ``sample(split, index, rng)`` draws the parameters of instance ``index`` of a split;
    ``in_seen_region(params)`` is True exactly for parameters the seen sampler can give;
    ``joint_targets(params)`` returns ``(q_start, q_goal)``. ``ranges`` is the validated
    range of every numeric parameter, ``seen_ranges`` the seen split's sub-ranges (the
    unseen split holds out parameter ranges and ``unseen_features`` outside them).
    """

    name: str
    params_cls: type
    build_model: Callable[[Any, str], ModelSpec]
    sample: Callable[[str, int, np.random.Generator], Any]
    in_seen_region: Callable[[Any], bool]
    joint_targets: Callable[[Any], tuple[float, float]]
    functional_links: tuple[str, ...]
    joint_name: str
    floating: bool = False
    base_link: str = "base"
    grasp_frame: str = "grasp_point"
    unseen_features: tuple[str, ...] = ()
    ranges: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    seen_ranges: Mapping[str, tuple[float, float]] = field(default_factory=dict)


def ring_walls(radius_bottom: float, radius_top: float, z0: float, z1: float,
               thickness: float, sides: int, color, square: bool = False,
               overlap: float = 1.04) -> list[Part]:
    """Walls of an open container (frustum) as ``sides`` tilted boxes, or 4 walls if
    ``square``. ``radius_*`` are inner apothems at the bottom and top."""
    height = z1 - z0
    n = 4 if square else sides
    alpha = float(np.arctan2(radius_top - radius_bottom, height))
    slant = height / np.cos(alpha)
    r_mid = 0.5 * (radius_bottom + radius_top) + 0.5 * thickness
    # square: walls as wide as the frustum at mid height (tilted boxes cannot taper);
    # polygons: wide enough to close the ring at the wider end.
    r_out = (r_mid + 0.5 * thickness if square
             else max(radius_bottom, radius_top) + thickness)
    width = 2.0 * r_out * np.tan(np.pi / n) * overlap
    parts = []
    for i in range(n):
        phi = 2.0 * np.pi * i / n
        parts.append(Part("box", (thickness, width, slant),
                          (r_mid * np.cos(phi), r_mid * np.sin(phi), z0 + height / 2.0),
                          (0.0, alpha, phi), color))
    return parts


def stadium_parts(length: float, width: float, thickness: float, x_center: float,
                  z_center: float, color, front_round: bool = True, **kw) -> list[Part]:
    """A slab whose front (−x) end is a half disc (rounded) or square: a box plus a
    cylinder of diameter ``width``. ``length`` is along x, centred at ``x_center``."""
    if not front_round or length <= width / 2.0:
        return [Part("box", (length, width, thickness), (x_center, 0.0, z_center),
                     color=color, **kw)]
    r = width / 2.0
    x_front = x_center - length / 2.0
    box_len = length - r
    return [Part("box", (box_len, width, thickness), (x_front + r + box_len / 2.0, 0.0, z_center),
                 color=color, **kw),
            Part("cylinder", (r, thickness), (x_front + r, 0.0, z_center), color=color, **kw)]


def box_walls(depth: float, width: float, z0: float, z1: float, thickness: float,
              color) -> list[Part]:
    """Four vertical walls of a rectangular open container, outer size depth × width
    (x × y), centred on the z axis, from z0 to z1."""
    h, t = z1 - z0, thickness
    zc = z0 + h / 2.0
    return [Part("box", (t, width, h), (-(depth - t) / 2.0, 0.0, zc), color=color),
            Part("box", (t, width, h), ((depth - t) / 2.0, 0.0, zc), color=color),
            Part("box", (depth - 2 * t, t, h), (0.0, -(width - t) / 2.0, zc), color=color),
            Part("box", (depth - 2 * t, t, h), (0.0, (width - t) / 2.0, zc), color=color)]


def bar_handle(x: float, z_top: float, length: float, radius: float, standoff: float,
               color) -> tuple[list[Part], tuple[float, float, float]]:
    """A bar along y standing ``standoff`` above a surface at height ``z_top`` on two
    posts, centred at x; returns the parts and the bar's centre (grasp point)."""
    zb = z_top + standoff
    parts = [Part("capsule", (radius, length), (x, 0.0, zb), (np.pi / 2.0, 0.0, 0.0), color)]
    for y in (-length / 2.0, length / 2.0):
        parts.append(Part("cylinder", (0.6 * radius, standoff + radius),
                          (x, y, z_top + (standoff + radius) / 2.0), color=color))
    return parts, (x, 0.0, zb)
