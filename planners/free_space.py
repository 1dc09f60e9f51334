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
5913.655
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
    "area_bound",
    "check_cost_model",
    "check_radius",
    "check_robots",
    "check_starts",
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


def check_starts(starts, k: int):
    """Validate robot start positions: None, or a finite (k, 2) array."""
    if starts is None:
        return None
    try:
        arr = np.asarray(starts, dtype=float)
    except (TypeError, ValueError):
        raise TypeError("starts must be a sequence of (x, y) start positions, one per robot") from None
    if arr.shape != (k, 2):
        raise ValueError(f"starts must have shape ({k}, 2), one (x, y) per robot, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError("starts contains NaN or infinite coordinates; give finite start positions")
    return arr


def check_cost_model(cost_model, speed=None, turn_rate=None):
    """The cost model from ``cost_model`` or the ``speed``/``turn_rate`` shorthand (default: length)."""
    from .plan import CostModel

    if speed is None and turn_rate is not None:
        raise ValueError("turn_rate needs speed: give speed (map units per second) too")
    if cost_model is None:
        return CostModel.time(speed, turn_rate) if speed is not None else CostModel()
    if speed is not None or turn_rate is not None:
        raise ValueError("give either cost_model or speed/turn_rate, not both")
    if not isinstance(cost_model, CostModel):
        raise TypeError(f"cost_model must be a planners.CostModel, got {type(cost_model).__name__}")
    return cost_model


def area_bound(coverable_area_value: float, radius: float, n_robots: int = 1) -> float:
    """Lower bound on the longest path: a disc sweeps at most 2r of new area per unit length.

    ``(coverable - k*pi*r^2) / (2 r k)``; for ``k = 1`` a bound on the tour length.

    Examples
    --------
    >>> round(area_bound(1000.0, 5.0, 1), 3)
    92.146
    """
    return max(coverable_area_value - n_robots * math.pi * radius * radius, 0.0) / (2.0 * radius * n_robots)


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
