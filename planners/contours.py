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

import numpy as np
import shapely
from shapely.geometry import LinearRing, LineString, MultiPolygon, Polygon

from areas import QUAD_SEGS

__all__ = ["COLLAPSE_WIDTH", "STRIP_LENGTH", "collapsed_line", "contour_rings", "polygon_rings", "ring_levels"]

#: A ring's polygon at most this wide (times the ring spacing) and straight is a line: it is driven
#: once along its centre line, not out along one side and back along the other.
COLLAPSE_WIDTH = 5e-3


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


def collapsed_line(poly, spacing: float) -> LineString | None:
    """The centre line of a straight strip at most ``COLLAPSE_WIDTH * spacing`` wide, else None.

    Such a polygon is an offset that (nearly) vanished to a line, as the free space of a corridor
    barely wider than 2r is: its ring is two passes a hair apart. Its centre line is the long axis
    of its minimum rotated rectangle; a disc on it reaches within half the strip's width of where
    the ring's discs reach, and that sliver is left to the leftover paths and the coverage count.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> collapsed_line(box(1, 0.999, 199, 1.001), 2.0)
    <LINESTRING (1 1, 199 1)>
    >>> collapsed_line(box(1, 0.9, 199, 1.1), 2.0) is None  # 0.2 wide: a ring
    True
    """
    if not isinstance(poly, Polygon) or poly.is_empty or len(poly.interiors):
        return None
    rect = shapely.oriented_envelope(poly)
    if not isinstance(rect, Polygon):  # already a line or a point
        return None
    xy = shapely.get_coordinates(rect)[:4]
    e0, e1 = xy[1] - xy[0], xy[2] - xy[1]
    l0, l1 = float(np.hypot(*e0)), float(np.hypot(*e1))
    if l0 < l1:
        xy = np.roll(xy, -1, axis=0)
        l0, l1 = l1, l0
    if l1 > COLLAPSE_WIDTH * spacing or l0 <= l1:
        return None
    # The midpoints of the envelope's short sides lie off a tapered strip (by up to half its width, and
    # so outside the free space when the strip is part of it): the line runs instead through the middle
    # of the strip's cross-section at each of its vertices, which is the strip's exact centre line between
    # them (both sides are straight there), and ends at the strip's own extreme points.
    o, u = xy[0], (xy[1] - xy[0]) / l0
    nrm = np.array([-u[1], u[0]])
    verts = shapely.get_coordinates(poly.exterior)[:-1] - o
    ts = np.unique(verts @ u)
    ts = ts[np.concatenate(([True], np.diff(ts) > 1e-9 * l0))]
    reach = 2.0 * l1 + 1e-6 * l0
    base = o + ts[:, None] * u
    cuts = shapely.linestrings(np.stack([base - reach * nrm, base + reach * nrm], axis=1))
    mids = np.empty((len(ts), 2))
    for i, piece in enumerate(shapely.intersection(cuts, poly)):
        pts = shapely.get_coordinates(piece)
        if len(pts) == 0:  # an end's cut that missed its vertex in floating point: the vertices there
            pts = verts[np.abs(verts @ u - ts[i]) <= 1e-9 * l0 + 1e-12] + o
        s = (pts - o) @ nrm
        mids[i] = o + ts[i] * u + 0.5 * (s.min() + s.max()) * nrm
    return LineString(mids)


#: A thin stretch of a wider offset is driven once only if it is at least this long (times the spacing):
#: the opening that finds such stretches also trims every convex corner by a sliver, which stays in the ring.
STRIP_LENGTH = 0.5


def _poly_paths(poly, spacing: float) -> list[LineString]:
    """The paths of one offset polygon: its centre line if it is a straight strip; else its rings, with
    the straight thin stretches (a corridor barely wider than 2r off a room) cut off and driven once,
    each along its centre line from the nearest point of the rest's ring."""
    line = collapsed_line(poly, spacing)
    if line is not None:
        return [line]
    if not isinstance(poly, Polygon) or poly.is_empty:
        return polygon_rings(poly)
    rho = 0.5 * COLLAPSE_WIDTH * spacing  # an opening by rho removes what is at most COLLAPSE_WIDTH * spacing wide
    # mitred: the opening then keeps every corner wider than the mitre limit exactly (cheap and few slivers)
    core = shapely.buffer(poly, -rho, join_style="mitre")
    opened = shapely.buffer(core, rho, join_style="mitre")
    if poly.area - opened.area <= 1e-9 * spacing * spacing:
        return polygon_rings(poly)  # nothing thin (the overlay below costs far more than this test)
    thin = shapely.difference(poly, opened)
    strips = []
    for piece in getattr(thin, "geoms", [thin]):
        if isinstance(piece, Polygon) and not piece.is_empty:
            axis = collapsed_line(piece, spacing)
            if axis is not None and axis.length >= STRIP_LENGTH * spacing:
                strips.append((piece, axis))
    if not strips:
        return polygon_rings(poly)
    rest = shapely.difference(poly, shapely.union_all([pc for pc, _ in strips]))
    rest = max(getattr(rest, "geoms", [rest]), key=lambda g: g.area)  # the wide part (slivers at the mouths dropped)
    if not isinstance(rest, Polygon) or rest.is_empty:
        return polygon_rings(poly)
    out = polygon_rings(rest)
    edge = rest.boundary
    for _, axis in strips:
        line = np.asarray(axis.coords)
        if edge.distance(shapely.points(line[0])) > edge.distance(shapely.points(line[-1])):
            line = line[::-1]  # line[0]: the mouth's end
        mouth = np.asarray(shapely.line_interpolate_point(edge, edge.project(shapely.points(line[0]))).coords[0])
        out.append(LineString([mouth, *line]))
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
        Closed rings, outermost first; an offset that collapsed to a straight strip
        (see :func:`collapsed_line`) gives its centre line instead of a ring, and a straight
        thin stretch at least ``STRIP_LENGTH`` spacings long of a wider offset is cut off
        and given as its centre line from the nearest point of the rest's ring.
    """
    return [ring for _, rings in ring_levels(free, spacing, quad_segs=quad_segs, max_rings=max_rings)
            for ring in rings]


def ring_levels(free, spacing: float, *, quad_segs: int = QUAD_SEGS, max_rings: int = 10_000):
    """The successive inner offsets of the free space with their rings: :func:`contour_rings` level by level.

    Returns
    -------
    list of (Polygon or MultiPolygon, list of LineString)
        Level j: the free space shrunk by ``j * spacing`` (non-empty) and its paths as
        :func:`contour_rings` gives them; the rings of the first n levels are
        ``contour_rings(free, spacing, max_rings=n)``, and level ``n - 1``'s polygon is the
        region :func:`planners.hybrid.interior` gives for n rings (the same offsets).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> levels = ring_levels(box(0, 0, 100, 100), 20.0)
    >>> [(poly.bounds, [round(r.length, 6) for r in rings]) for poly, rings in levels]
    [((0.0, 0.0, 100.0, 100.0), [400.0]), ((20.0, 20.0, 80.0, 80.0), [240.0]), ((40.0, 40.0, 60.0, 60.0), [80.0])]
    """
    if not spacing > 0:
        raise ValueError(f"spacing must be > 0, got {spacing}")
    levels = []
    current = free
    for _ in range(max_rings):
        if current.is_empty:
            break
        rings: list[LineString] = []
        for poly in getattr(current, "geoms", [current]):
            rings.extend(_poly_paths(poly, spacing))
        levels.append((current, rings))
        current = shapely.buffer(current, -spacing, quad_segs=quad_segs)
    return levels
