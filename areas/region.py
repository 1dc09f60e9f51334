"""Where a disc fits and what it can touch: free space, coverable region and the area bound.

A disc of radius r whose centre stays in ``area.buffer(-r)`` (its free space, the
configuration space of the paper) never leaves the work area. What the disc can
touch at all is the morphological opening ``area.buffer(-r).buffer(r)``, the
*coverable region*: the corners of the area and passages at most 2r wide are never
coverable, and where such a passage joins two rooms the free space falls apart into
parts that no tour can join.

A passage *exactly* 2r wide counts as closed, deliberately: the disc would touch both
walls along its whole length, the free space there has no width (GEOS returns
nothing for it), and real robots need clearance. Messages say "at most 2r wide".

This module is the one definition of these regions for the whole toolkit: the
planners and the environment call the same functions with the same circle
resolution (:data:`QUAD_SEGS`), so a plan's coverable area and an episode's agree
exactly.

Examples
--------
>>> from shapely.geometry import box
>>> free_space(box(0, 0, 100, 60), 10.0).bounds
(10.0, 10.0, 90.0, 50.0)
>>> free_space(box(0, 0, 100, 20), 10.0).is_empty  # a passage exactly 2r wide is closed
True
>>> round(coverable_region(box(0, 0, 100, 60), 10.0).area, 3)  # the four corners are lost
5913.655
>>> round(area_bound(1000.0, 5.0, 1), 3)
92.146
"""

from __future__ import annotations

import math

import shapely
from shapely.geometry import MultiPolygon, Polygon

__all__ = ["QUAD_SEGS", "area_bound", "coverable_region", "disc_area", "free_parts", "free_space"]

#: Segments per quarter circle in every buffer that defines a region (shapely's two
#: buffer entry points have different defaults, so it is always passed).
QUAD_SEGS = 16


def free_space(area: Polygon, radius: float, *, quad_segs: int = QUAD_SEGS):
    """Where the centre of a disc of ``radius`` inside ``area`` may go: ``area.buffer(-radius)``.

    The planners ask it for the sweeping disc (radius r), the environment for a
    robot's body (its collision radius plus the walls' thickness). A Polygon or
    MultiPolygon, maybe empty; a passage at most ``2 * radius`` wide is closed.
    """
    fs = shapely.buffer(area, -radius, quad_segs=quad_segs)
    return shapely.normalize(fs) if not fs.is_empty else fs


def coverable_region(area: Polygon, radius: float, *, quad_segs: int = QUAD_SEGS):
    """All a disc of ``radius`` inside ``area`` can touch: the opening ``area.buffer(-r).buffer(r)``."""
    return shapely.buffer(free_space(area, radius, quad_segs=quad_segs), radius, quad_segs=quad_segs)


def free_parts(free) -> list[Polygon]:
    """The connected parts of a free space, largest first."""
    if free.is_empty:
        return []
    parts = list(free.geoms) if isinstance(free, MultiPolygon) else [free]
    return sorted(parts, key=lambda p: -p.area)


def area_bound(coverable_area: float, radius: float, n_robots: int = 1) -> float:
    """Lower bound on the longest path: a disc sweeps at most 2r of new area per unit length.

    ``(coverable - k*pi*r^2) / (2 r k)``; for ``k = 1`` a bound on the tour length.
    """
    return max(coverable_area - n_robots * math.pi * radius * radius, 0.0) / (2.0 * radius * n_robots)


def disc_area(radius: float, quad_segs: int = QUAD_SEGS) -> float:
    """Area of the disc of ``radius`` polygonised with ``quad_segs`` segments per quarter.

    Examples
    --------
    >>> round(disc_area(1.0, quad_segs=8), 6)  # a regular 32-gon
    3.121445
    """
    n = 4 * quad_segs
    return 0.5 * n * radius * radius * math.sin(2.0 * math.pi / n)
