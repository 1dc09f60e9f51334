"""Free space of the sweeping disc and the area it can cover (paper 2.1, 3.1a).

A disc of radius r whose centre stays in ``area.buffer(-r)`` (the configuration
space, C-space) never leaves the work area. What the disc can touch at all is the
morphological opening ``area.buffer(-r).buffer(r)``: the corners of the area and
passages narrower than 2r are never coverable. When a passage is narrower than 2r
the free space falls apart into parts that no tour can join.

Examples
--------
>>> from shapely.geometry import box
>>> fs = free_space(box(0, 0, 100, 60), 10.0)
>>> fs.bounds
(10.0, 10.0, 90.0, 50.0)
>>> round(coverable_area(box(0, 0, 100, 60), 10.0).area, 3)  # the four corners are lost
5914.169
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from sweep_env.maps import validate_area

__all__ = [
    "QUAD_SEGS",
    "check_radius",
    "coverable_area",
    "free_parts",
    "free_space",
    "validate_inputs",
]

#: Segments per quarter circle in every buffer the planner makes (shapely's two
#: buffer entry points have different defaults, so it is always passed).
QUAD_SEGS = 16


def check_radius(radius) -> float:
    """Validate a sweep radius and return it as float."""
    if isinstance(radius, bool) or not isinstance(radius, Real):
        raise TypeError(f"radius must be a number (the sweep radius in map units), got {type(radius).__name__}")
    r = float(radius)
    if not math.isfinite(r) or r <= 0:
        raise ValueError(f"radius must be a finite number > 0 (the sweep radius in map units), got {radius!r}")
    return r


def check_robots(n_robots) -> int:
    """Validate the number of robots and return it as int."""
    if isinstance(n_robots, bool) or not isinstance(n_robots, (int, np.integer)):
        raise TypeError(f"n_robots must be an int >= 1, got {type(n_robots).__name__}")
    if n_robots < 1:
        raise ValueError(f"n_robots must be >= 1, got {n_robots}")
    return int(n_robots)


def free_space(area: Polygon, radius: float, *, quad_segs: int = QUAD_SEGS):
    """C-space of the sweeping disc: where its centre may go. Polygon or MultiPolygon, maybe empty."""
    fs = shapely.buffer(area, -radius, quad_segs=quad_segs)
    return shapely.normalize(fs)


def coverable_area(area: Polygon, radius: float, *, quad_segs: int = QUAD_SEGS):
    """All a disc of radius r inside ``area`` can touch: the opening of the area by the disc."""
    return shapely.buffer(free_space(area, radius, quad_segs=quad_segs), radius, quad_segs=quad_segs)


def free_parts(free) -> list[Polygon]:
    """The connected parts of the free space, largest first."""
    if free.is_empty:
        return []
    parts = list(free.geoms) if isinstance(free, MultiPolygon) else [free]
    return sorted(parts, key=lambda p: -p.area)


def validate_inputs(area, n_robots, radius):
    """Check planner input before any work; return ``(area, k, r, free)``.

    Raises
    ------
    TypeError, ValueError
        For a non-polygon, an invalid or empty polygon, non-finite coordinates,
        a bad radius or robot count, and a radius so large that the disc fits
        nowhere in the area.
    """
    poly = validate_area(area)
    r = check_radius(radius)
    k = check_robots(n_robots)
    free = free_space(poly, r)
    if free.is_empty or free.area <= 0 and free.length <= 0:
        minx, miny, maxx, maxy = poly.bounds
        raise ValueError(
            f"a disc of radius {r:g} fits nowhere in the work area (bounds {minx:g},{miny:g} – "
            f"{maxx:g},{maxy:g}); nothing is coverable: use a smaller radius"
        )
    return poly, k, r, free
