"""Voronoi (medial-axis) lines for what the offsets leave unswept (paper 3.1a, Fig. 7b).

When the inner offsets vanish, a core of the free space is still unswept, and
at convex corners neighbouring rings leave small diamonds. A disc of radius r
centred on the medial axis of such a leftover covers every point of it whose
distance to the axis is at most r, so the axis is the path that sweeps it.
The axis is approximated by the Voronoi edges of the densified leftover boundary
(from its Delaunay triangulation) that lie inside the leftover, pruned of the spikes
towards boundary vertices. Thin leftovers (half-width <= r) are swept by one
straight segment along their long axis.

Examples
--------
>>> from shapely.geometry import box
>>> lines = leftover_paths(box(0, 0, 40, 4), free=box(-5, -5, 45, 9), radius=5.0)
>>> [round(l.length, 6) for l in lines]  # one segment, 5*cos-trimmed at both ends
[30.834849]
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, MultiPolygon, Polygon

from .repairs import count

__all__ = ["leftover_paths", "medial_axis", "thin_axis", "tolerant_free"]


def _parts(geom) -> list[Polygon]:
    if geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    if isinstance(geom, MultiPolygon):
        return list(geom.geoms)
    return [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon) and not g.is_empty]


def thin_axis(piece: Polygon, radius: float) -> LineString | None:
    """A straight segment that sweeps ``piece`` if it is thin enough, else None.

    The segment runs along the long axis of the minimum rotated rectangle of the
    piece, trimmed at both ends by what the end discs still reach. A piece
    small enough for one disc gives a zero-length segment at its centre.
    """
    rect = shapely.oriented_envelope(piece)
    if not isinstance(rect, Polygon):  # degenerate (a line or a point)
        return _visit(np.asarray(rect.centroid.coords[0]), radius)
    xy = np.asarray(rect.exterior.coords)[:4]
    e0, e1 = xy[1] - xy[0], xy[2] - xy[1]
    l0, l1 = float(np.hypot(*e0)), float(np.hypot(*e1))
    if l0 < l1:
        xy = np.roll(xy, -1, axis=0)
        e0, e1, l0, l1 = e1, -e0, l1, l0
    half_w = l1 / 2.0
    if half_w > radius * 0.98:
        return None
    reach = math.sqrt(max(radius * radius - half_w * half_w, 0.0))
    centre = xy.mean(axis=0)
    axis = e0 / l0 if l0 > 0 else np.array([1.0, 0.0])  # unit vector along the long side
    half = l0 / 2.0 - reach
    if half <= VISIT_LENGTH * radius / 2:
        return _visit(centre, radius, axis)
    return LineString([centre - axis * half, centre + axis * half])


#: A leftover one disc covers is visited by a segment this long (times r): it must
#: have length, or no tour step would be marked as sweeping it.
VISIT_LENGTH = 1e-3


def _visit(centre: np.ndarray, radius: float, direction=(1.0, 0.0)) -> LineString:
    h = 0.5 * VISIT_LENGTH * radius * np.asarray(direction, float)
    return LineString([centre - h, centre + h])


def _circumcentres(tri: np.ndarray) -> np.ndarray:
    """Circumcentres of triangles ``tri`` (n, 3, 2), in extended precision rounded once to double: what
    GEOS's double-double ``Triangle::circumcentreDD`` gives (its Voronoi vertices), bit for bit but for
    the rare triangle whose centre extended precision does not round the same way."""
    t = tri.astype(np.longdouble)
    cx, cy = t[:, 2, 0], t[:, 2, 1]
    ax, ay = t[:, 0, 0] - cx, t[:, 0, 1] - cy
    bx, by = t[:, 1, 0] - cx, t[:, 1, 1] - cy
    den = 2 * (ax * by - ay * bx)
    a2, b2 = ax * ax + ay * ay, bx * bx + by * by
    with np.errstate(divide="ignore", invalid="ignore"):  # a flat triangle has no centre (inf or nan)
        return np.column_stack([cx - (ay * b2 - a2 * by) / den, cy + (ax * b2 - a2 * bx) / den]).astype(float)


def _merge_close(pts: np.ndarray, tol: float) -> np.ndarray:
    """Points within ``tol`` of each other (chains of them too) moved onto the first of them: the
    Voronoi vertices of near-cocircular sites, which differ by round-off and would otherwise leave
    edges of length ~1e-12 that split the medial lines (GEOS's overlay snaps them together)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    pairs = cKDTree(pts).query_pairs(tol, output_type="ndarray")
    if len(pairs) == 0:
        return pts
    n = len(pts)
    _, label = connected_components(coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)),
                                    directed=False)
    first = np.full(label.max() + 1, n)
    np.minimum.at(first, label, np.arange(n))
    return pts[first[label]]


def _voronoi_edges(coords: np.ndarray, step: float, repairs) -> np.ndarray:
    """The finite edges of the Voronoi diagram of ``coords`` (distinct sites): one LineString between the
    circumcentres of every two Delaunay triangles that share a side.

    These are the edges of ``shapely.voronoi_polygons(only_edges=True)`` that can lie inside the sampled
    polygon (the others run out to its clip envelope, beyond the sites' hull); GEOS builds the cells'
    polygons and clips them all in one overlay, ten times the time of the triangulation, and nodes the
    edges of near-cocircular sites with snapping (coordinates moved by ~1e-12). Zero-length edges (of
    cocircular sites) are left out. Sites qhull cannot triangulate fall back to GEOS's diagram (counted).
    """
    from scipy.spatial import Delaunay, QhullError  # (imported on first use: not every plan needs it)

    try:
        tri = Delaunay(coords)
    except QhullError:
        count(repairs, "medial.voronoi_geos")
        sites = shapely.multipoints(coords)
        try:
            edges = shapely.voronoi_polygons(sites, only_edges=True)
        except shapely.errors.GEOSException:
            count(repairs, "medial.voronoi_snap")
            edges = shapely.voronoi_polygons(sites, tolerance=1e-3 * step, only_edges=True)
        return shapely.get_parts(edges)
    cc = _circumcentres(coords[tri.simplices])
    # qhull's triangulated output may hold flat triangles along collinear sites of the hull: their edges
    # are rays to infinity, beyond the hull like the others GEOS clips off
    ok = np.isfinite(cc).all(axis=1)
    cc[ok] = _merge_close(cc[ok], 1e-9 * step)
    i = np.repeat(np.arange(len(cc)), 3)
    j = tri.neighbors.ravel()  # -1 beyond the hull
    once = (j > i) & ok[i] & ok[np.maximum(j, 0)]  # each shared side once
    segs = np.stack([cc[i[once]], cc[j[once]]], axis=1)
    segs = segs[(segs[:, 0] != segs[:, 1]).any(axis=1)]
    return shapely.linestrings(segs) if len(segs) else np.zeros(0, dtype=object)


def medial_axis(piece: Polygon, *, step: float, prune: float = 0.35, repairs=None) -> list[LineString]:
    """Approximate medial axis of a polygon from its boundary's Voronoi diagram.

    Parameters
    ----------
    piece : Polygon
    step : float
        Boundary sampling distance (smaller is finer and slower).
    prune : float
        Keep Voronoi edges whose ends are at least ``prune * R`` from the
        boundary, R the largest inscribed radius: this drops the spikes into
        corners, which the discs of the trunk cover anyway.
    repairs : planners.repairs.Repairs, optional
        Counts ``"medial.voronoi_geos"``: sites qhull cannot triangulate, whose
        diagram GEOS builds (and ``"medial.voronoi_snap"`` if GEOS cannot either:
        built again with the sites snapped together within ``1e-3 * step``).
    """
    boundary = shapely.segmentize(piece.boundary, step)
    coords = np.unique(shapely.get_coordinates(boundary), axis=0)
    if len(coords) < 3:
        return []
    segs = _voronoi_edges(coords, step, repairs)
    inside = shapely.contains_properly(piece, segs) if len(segs) else np.zeros(0, bool)
    segs = segs[inside]
    if len(segs) == 0:
        return []
    ends = shapely.get_coordinates(shapely.boundary(segs)).reshape(-1, 2, 2)
    d = shapely.distance(piece.boundary, shapely.points(ends.reshape(-1, 2))).reshape(-1, 2)
    keep = d.min(axis=1) >= prune * d.max()
    merged = shapely.line_merge(shapely.union_all(segs[keep]))
    if merged.is_empty:
        return []
    lines = list(merged.geoms) if isinstance(merged, MultiLineString) else [merged]
    return [ln for ln in lines if isinstance(ln, LineString) and not ln.is_empty]


class _Attach:
    """The paths so far, for the nearest of them to a spur's target: an STRtree over the lines it
    starts with, and the few spurs added since (a union per spur would grow with all the paths)."""

    #: Vertices per piece the tree holds: a whole ring's box covers most of the map.
    PIECE = 16

    def __init__(self, attach):
        pieces = []
        for line in shapely.get_parts(attach):
            c = shapely.get_coordinates(line)
            # pieces in the line's order, each a run of its segments: the same distances, segment for segment
            pieces += [c[i:i + self.PIECE + 1] for i in range(0, max(len(c) - 1, 1), self.PIECE)]
        idx = np.repeat(np.arange(len(pieces)), [len(pc) for pc in pieces])
        self.lines = shapely.linestrings(np.vstack(pieces), indices=idx) if pieces else np.zeros(0, dtype=object)
        self.tree = shapely.STRtree(self.lines)
        self.spurs: list[LineString] = []
        self.spur_boxes = np.zeros((0, 4))

    def add(self, line: LineString) -> None:
        self.spurs.append(line)
        self.spur_boxes = np.vstack([self.spur_boxes, shapely.bounds(line)])

    def nearest(self, target):
        """The line nearest to ``target``; on a tie the first in the paths' order, as GEOS's
        distance to their union picks it (the union keeps its inputs' order)."""
        idx = np.sort(self.tree.query_nearest(target, all_matches=True))
        lines = self.lines[idx]
        d_lines = shapely.distance(lines, target)
        # only the spurs whose boxes are as near as the nearest line can be as near themselves
        x0, y0, x1, y1 = shapely.bounds(target)
        sb = self.spur_boxes
        gap = np.hypot(np.maximum(np.maximum(sb[:, 0] - x1, x0 - sb[:, 2]), 0.0),
                       np.maximum(np.maximum(sb[:, 1] - y1, y0 - sb[:, 3]), 0.0))
        near = np.flatnonzero(gap <= d_lines.min() * (1 + 1e-9) + 1e-12) if len(lines) else np.arange(len(sb))
        cand = np.asarray([*lines, *(self.spurs[i] for i in near)], dtype=object)
        d = np.concatenate([d_lines, shapely.distance(cand[len(lines):], target)])
        return cand[int(np.argmin(d))]


def spur(piece: Polygon, radius: float, attach, free_tol) -> LineString | None:
    """A straight spur from the existing paths to where one disc covers ``piece``, or None.

    The disc centres that cover the whole piece form the intersection of the
    discs around its hull vertices; the spur runs from the nearest point of
    ``attach`` to the nearest such centre. It touches the paths it starts from,
    so it needs no link of its own: driving it out and back costs twice its
    length, which for the small pieces rings leave at convex corners is far
    less than a link plus a separate visit.
    """
    if attach is None or (not isinstance(attach, _Attach) and attach.is_empty):
        return None
    hull = piece.convex_hull
    ring = hull.exterior if isinstance(hull, Polygon) else hull
    pts = shapely.points(np.unique(shapely.get_coordinates(ring), axis=0))
    # 0.98 r: the polygonised disc of the sweep (16 segments a quarter) still reaches every vertex
    centres = shapely.intersection_all(shapely.buffer(pts, 0.98 * radius, quad_segs=16))
    if centres.is_empty:
        return None
    if not free_tol.covers(centres):  # (free_tol is prepared: far cheaper than an overlay with it)
        centres = centres.intersection(free_tol)
    if centres.is_empty or centres.area <= 0:
        return None
    near = attach.nearest(centres) if isinstance(attach, _Attach) else attach
    p, q = np.asarray(shapely.shortest_line(near, centres).coords)
    if np.hypot(*(q - p)) < VISIT_LENGTH * radius:
        return None
    line = LineString([p, q])
    return line if free_tol.covers(line) else None


def tolerant_free(free, radius: float):
    """The free space grown by a round-off margin (1e-9 max(r, 1)), prepared: what a path on the
    leftovers must stay in.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> tolerant_free(box(0, 0, 10, 10), 1.0).covers(box(0, 0, 10, 10))
    True
    """
    free_tol = shapely.buffer(free, 1e-9 * max(radius, 1.0), quad_segs=2)
    shapely.prepare(free_tol)
    return free_tol


def leftover_paths(
    leftover, *, free, radius: float, min_area: float | None = None, attach=None, free_tol=None,
    repairs=None,
) -> list[LineString]:
    """Paths that sweep the unswept leftover, one group per connected piece.

    Parameters
    ----------
    leftover : Polygon or MultiPolygon
        What is coverable but not yet swept.
    free : Polygon or MultiPolygon
        The disc centre's free space: every returned path lies in it.
    radius : float
        The sweep radius r.
    min_area : float, optional
        Pieces smaller than this are ignored (default ``1e-4 r^2``): they are
        polygonisation noise between neighbouring discs.
    attach : geometry, optional
        The paths so far: a piece one disc can cover is reached by a
        :func:`spur` from them where possible.
    free_tol : Polygon, optional
        :func:`tolerant_free` of ``free`` and ``radius``, if already made (the
        rounds of :func:`planners.pipeline.generate_paths` share one).
    repairs : planners.repairs.Repairs, optional
        Counts the fallbacks of :func:`medial_axis`.

    Returns
    -------
    list of LineString
        Very short segments (``VISIT_LENGTH * r``) visit pieces that one disc covers.
    """
    if min_area is None:
        min_area = 1e-4 * radius * radius
    if free_tol is None:
        free_tol = tolerant_free(free, radius)
    out: list[LineString] = []
    if attach is not None and not attach.is_empty:
        attach = _Attach(attach)
    for piece in _parts(leftover):
        if piece.area < min_area:
            continue
        sp = spur(piece, radius, attach, free_tol)
        if sp is not None:
            out.append(sp)
            attach.add(sp)
            continue
        axis = thin_axis(piece, radius)
        if axis is not None and free_tol.covers(axis):
            out.append(axis)
            continue
        # Thick piece: its medial axis, clipped to the free space.
        before = len(out)
        step = max(radius / 4.0, math.sqrt(piece.area) / 200.0)
        for line in medial_axis(piece, step=step, repairs=repairs):
            clipped = line if free_tol.covers(line) else line.intersection(free)
            for part in getattr(clipped, "geoms", [clipped]):
                if isinstance(part, LineString) and not part.is_empty:
                    out.append(part)
        if len(out) == before:
            c = piece.representative_point()
            if free_tol.covers(c):
                out.append(_visit(np.asarray(c.coords[0]), radius))
    return out

