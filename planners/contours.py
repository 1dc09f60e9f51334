"""Contour-parallel paths: the C-space edge and its inner offsets (paper 3.1a, Fig. 7a).

Ring 0 is the boundary of the free space ``area.buffer(-r)``: the locus of the
disc centre touching walls and obstacles. Ring j is the boundary of the free
space shrunk by ``j * spacing``. With ``spacing <= 2r`` the discs of two
neighbouring rings meet along straight stretches, so no strip is left between
them; the small diamonds that convex corners leave, and the core that remains
when an offset vanishes, are picked up by :mod:`planners.medial`.

Examples
--------
>>> from shapely.geometry import box
>>> rings = contour_rings(box(0, 0, 100, 100).buffer(-10, quad_segs=16, join_style="mitre"), 20.0)
>>> [round(r.length, 6) for r in rings]
[320.0, 160.0]
"""

from __future__ import annotations

import shapely
from shapely.geometry import LinearRing, LineString, MultiPolygon, Polygon

from areas import QUAD_SEGS

__all__ = ["contour_rings", "polygon_rings"]


def polygon_rings(geom) -> list[LineString]:
    """Every boundary ring of a (Multi)Polygon as a closed LineString."""
    if geom.is_empty:
        return []
    polys = geom.geoms if isinstance(geom, MultiPolygon) else [geom]
    out = []
    for p in polys:
        if not isinstance(p, Polygon) or p.is_empty:
            continue
        for ring in (p.exterior, *p.interiors):
            if isinstance(ring, LinearRing) and ring.length > 0:
                out.append(LineString(ring.coords))
    return out


def contour_rings(free, spacing: float, *, quad_segs: int = QUAD_SEGS, max_rings: int = 10_000):
    """Boundaries of the free space and of its successive inner offsets.

    Parameters
    ----------
    free : Polygon or MultiPolygon
        The free space of the disc centre (see :func:`areas.free_space`).
    spacing : float
        Distance between neighbouring rings, at most ``2 r``.
    quad_segs : int
        Segments per quarter circle of the rounded offsets.

    Returns
    -------
    list of LineString
        Closed rings, outermost first.
    """
    if not spacing > 0:
        raise ValueError(f"spacing must be > 0, got {spacing}")
    rings: list[LineString] = []
    current = free
    for _ in range(max_rings):
        if current.is_empty:
            break
        rings.extend(polygon_rings(current))
        current = shapely.buffer(current, -spacing, quad_segs=quad_segs)
    return rings
