"""Headlands and swaths: a few contour rings along the walls, parallel lanes in the open interior.

Agricultural coverage planners drive a field as *headlands* (passes along its
border, where the machine turns) and *swaths* (parallel lanes across the rest).
Here the headlands are the first ``n_rings`` contour rings of
:func:`planners.contours.contour_rings` (ring 0, the C-space edge, sweeps the
ground along every wall and obstacle), and the interior they leave is swept by
lanes at most 2r apart, one direction per connected piece of it.

Why the lanes sweep the interior: let ``P`` be the polygon whose boundary is the
last ring (the free space shrunk by ``(n_rings - 1) * spacing``); that ring sweeps
the ground up to r inside it, so what is left is ``G = P.buffer(-r)``. A point
``p`` of ``G`` lies within ``d / 2 <= r`` of a lane's line (the lanes are ``d``
apart across ``G``'s extent); its foot on that line lies in the disc of radius r
about ``p``, which ``P`` contains, so it lies on a piece of the line clipped to
``P``, within the stretch of that piece whose strip holds ground of ``G``: the
lane keeps that stretch. Where neighbouring rows hold one lane each, a straight
turn inside ``P`` joins them at alternate ends (a serpentine); a piece that is
nearly 2r wide may instead take its medial axis, one pass, when that is cheaper.
The lines are handed to :func:`planners.pipeline.generate_paths` as the rings
are, so the graph, its links (which join the serpentines to the rings), the
Chinese Postman tour, the spiral cuts and the min-max cut of
:func:`planners.plan_sweep` work on them unchanged, and what they leave (corner
diamonds, what a medial axis misses) gets Voronoi lines and spurs as for the
rings alone.

Examples
--------
>>> from shapely.geometry import box
>>> lines = hybrid_paths(box(10, 10, 190, 90), 10.0, n_rings=1)  # a free space 180 x 80, r = 10
>>> len(lines), round(lines[0].length, 6)  # the C-space edge, then one serpentine of lanes
(2, 520.0)
>>> lines[1].coords[:]  # lanes at y = 30, 50, 70 across the ground 20..180 the ring leaves
[(180.0, 30.0), (20.0, 30.0), (20.0, 50.0), (180.0, 50.0), (180.0, 70.0), (20.0, 70.0)]
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, Polygon

from areas import QUAD_SEGS
from areas.checks import check_int, check_number

from .contours import contour_rings
from .medial import medial_axis

__all__ = ["HYBRID_RINGS", "LANE_DIRECTIONS", "candidate_angles", "hybrid_paths", "interior", "interior_paths",
           "lane_cost", "lanes"]

#: Headland ring counts tried by ``plan_sweep(method="hybrid")``.
HYBRID_RINGS = (1, 2, 3)
#: The core of a piece is where a disc of radius (1 + THIN_MARGIN) r fits in it.
THIN_MARGIN = 1e-6
#: A piece whose core (what a disc of radius r inside it can reach) is at most this share of it is
#: also tried with its medial axis.
MEDIAL_CORE = 0.1
#: At most this many of an interior piece's longest edge directions are tried for its lanes.
LANE_DIRECTIONS = 4


def _polygons(geom) -> list[Polygon]:
    return [g for g in shapely.get_parts(geom) if isinstance(g, Polygon) and not g.is_empty]


def interior(free_part, radius: float, n_rings: int, spacing: float):
    """``(P, G)``: the polygon inside the last of ``n_rings`` rings, and the ground it leaves, ``P.buffer(-r)``.

    ``P`` is made by the same successive offsets as :func:`planners.contours.contour_rings`.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> p, g = interior(box(0, 0, 100, 80), 10.0, 2, 20.0)
    >>> p.bounds, g.bounds
    ((20.0, 20.0, 80.0, 60.0), (30.0, 30.0, 70.0, 50.0))
    """
    p = free_part
    for _ in range(n_rings - 1):
        p = shapely.buffer(p, -spacing, quad_segs=QUAD_SEGS)
    g = shapely.buffer(p, -radius, quad_segs=QUAD_SEGS)
    return p, g


def _rotate(geom, c: float, s: float):
    """``geom`` turned by the angle whose cosine and sine are ``c``, ``s`` about the origin."""
    return shapely.transform(geom, lambda xy: xy @ np.array([[c, s], [-s, c]]))


def _rows(region, ground, radius: float, angle: float):
    """The lanes in the frame turned by ``-angle`` (lanes along x): the rows' y, one list of ``(x0, x1)``
    per row, each lane trimmed to where its strip holds ``ground``, the turn ``(cos, sin)`` and ``region``
    in that frame."""
    c, s = math.cos(angle), math.sin(angle)
    reg, gr = _rotate(region, c, -s), _rotate(ground, c, -s)
    _, y0, _, y1 = gr.bounds
    rx0, _, rx1, _ = reg.bounds
    width = y1 - y0
    n = max(1, math.ceil(width / (2 * radius) - 1e-9))
    d = width / n
    ys = y0 + d * (0.5 + np.arange(n))
    rows = shapely.linestrings([[[rx0 - 1, y], [rx1 + 1, y]] for y in ys])
    out = []
    for row in shapely.intersection(rows, reg):
        spans = []
        for piece in shapely.get_parts(row):
            if not isinstance(piece, LineString) or piece.length <= 0:
                continue
            # the strip of ground this piece alone can sweep (its feet on the piece)
            held = shapely.intersection(shapely.buffer(piece, radius, cap_style="flat"), gr)
            if held.area <= 1e-6 * radius * radius:
                continue
            px0, px1 = sorted(shapely.get_coordinates(piece)[[0, -1], 0])
            hx0, _, hx1, _ = held.bounds
            spans.append((max(px0, hx0), min(px1, hx1)))
        out.append(sorted(spans))
    return ys, out, (c, s), reg


def lanes(region, ground, radius: float, angle: float) -> list[LineString]:
    """Lanes in direction ``angle`` (radians) that sweep ``ground``, inside ``region``, joined into serpentines.

    The lanes are ``d <= 2r`` apart, ``d / 2`` inside ``ground``'s extent across
    them, so every point of ``ground`` is within r of one (see the module note).
    Each lane is trimmed to the stretch whose strip (r either side) holds ground.
    Where two neighbouring rows hold one lane each, a straight turn inside
    ``region`` joins them at alternate ends, as a boustrophedon drives them.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> [list(ln.coords) for ln in lanes(box(0, 0, 100, 60), box(10, 10, 90, 50), 10.0, 0.0)]
    [[(90.0, 20.0), (10.0, 20.0), (10.0, 40.0), (90.0, 40.0)]]
    """
    if ground.is_empty:
        return []
    ys, rows, (c, s), reg = _rows(region, ground, radius, angle)
    shapely.prepare(reg)
    out: list[list] = []
    chain: list | None = None
    prev_single = False
    for y, spans in zip(ys, rows, strict=True):
        single = len(spans) == 1
        for x0, x1 in spans:
            if single and prev_single and chain is not None:
                # continue the serpentine from the end where the previous lane stopped
                tail = chain[-1]
                here = (x1, y) if abs(tail[0] - x1) <= abs(tail[0] - x0) else (x0, y)
                other = (x0, y) if here[0] == x1 else (x1, y)
                if reg.covers(LineString([tail, here])):
                    chain += [here, other]
                    continue
            chain = [(x1, y), (x0, y)]
            out.append(chain)
        prev_single = single
        if not single:
            chain = None
    lines = [LineString(ch) for ch in out if LineString(ch).length > 0]
    if not lines:
        return []
    return list(shapely.get_parts(_rotate(MultiLineString(lines), c, s)))


def candidate_angles(ground, n: int = LANE_DIRECTIONS) -> list[float]:
    """Directions to try for the lanes of ``ground``: the sides of its minimum rotated rectangle
    (one is its minimum width's normal) and its ``n`` longest edge directions, in [0, pi).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> [round(a, 6) for a in candidate_angles(box(0, 0, 100, 60))]
    [0.0, 1.570796]
    """
    angles: list[float] = []

    def add(dx, dy):
        a = math.atan2(dy, dx) % math.pi
        a = 0.0 if abs(a - math.pi) < 1e-9 else a
        if all(min(abs(a - b), math.pi - abs(a - b)) > 1e-3 for b in angles):
            angles.append(a)

    rect = shapely.oriented_envelope(ground)
    if isinstance(rect, Polygon):
        xy = shapely.get_coordinates(rect.exterior)
        for i in range(2):
            add(*(xy[i + 1] - xy[i]))
    edges = []
    for ring in shapely.get_parts(shapely.boundary(ground)):
        xy = shapely.get_coordinates(ring)
        edges.append(xy[1:] - xy[:-1])
    if edges:
        e = np.vstack(edges)
        for i in np.argsort(-np.hypot(e[:, 0], e[:, 1]), kind="stable")[: 4 * n]:
            if len(angles) >= n + 2:
                break
            add(*e[i])
    return sorted(angles) if angles else [0.0]


def lane_cost(lines, radius: float) -> float:
    """What a set of lanes costs in the tour, roughly: their length plus a turn of 2r per lane.

    Examples
    --------
    >>> lane_cost([LineString([(0, 0), (100, 0)]), LineString([(0, 20), (100, 20)])], 10.0)
    240.0
    """
    return float(sum(ln.length for ln in lines)) + 2.0 * radius * len(lines)


def hybrid_paths(free_part, radius: float, *, n_rings: int = 1, spacing: float | None = None,
                 angle: float | None = None, repairs=None) -> list[LineString]:
    """The headland rings and the interior's lanes of one connected part of the free space.

    Parameters
    ----------
    free_part : Polygon
        One connected part of the free space (see :func:`areas.free_parts`).
    radius : float
        The sweep radius r.
    n_rings : int
        Headland rings (>= 1; ring 0 is the C-space edge).
    spacing : float, optional
        Ring spacing, at most 2r (default 2r).
    angle : float, optional
        The lanes' direction in radians; by default each connected piece of the
        interior takes the one of :func:`candidate_angles` with the least :func:`lane_cost`.
    repairs : planners.repairs.Repairs, optional
        Counts the fallbacks of the medial axes tried (``"medial.voronoi_snap"``,
        :func:`planners.medial.medial_axis`).

    Returns
    -------
    list of LineString
        The rings (outermost first, as :func:`planners.contours.contour_rings`), then the lanes.

    Raises
    ------
    TypeError, ValueError
        For a radius that is not a number > 0, ``n_rings`` not an integer >= 1, a spacing
        outside (0, 2r], or an angle that is not a finite number.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> [round(ln.length, 6) for ln in hybrid_paths(box(10, 10, 90, 70), 10.0, n_rings=1, angle=0.0)]
    [280.0, 140.0]
    >>> hybrid_paths(box(10, 10, 90, 70), 10.0, n_rings=0)
    Traceback (most recent call last):
    ...
    ValueError: n_rings must be >= 1, got 0
    """
    check_number(radius, "radius", positive=True)
    check_int(n_rings, "n_rings", minimum=1)
    s = 2.0 * radius if spacing is None else check_number(spacing, "spacing", positive=True)
    if s > 2.0 * radius * (1 + 1e-12):
        raise ValueError(f"spacing must be in (0, 2r] = (0, {2 * radius:g}], got {spacing!r}")
    if angle is not None:
        angle = check_number(angle, "angle", positive=False)
    rings = contour_rings(free_part, s, max_rings=n_rings)
    region, ground = interior(free_part, radius, n_rings, s)
    return list(rings) + interior_paths(region, ground, radius, angle=angle, repairs=repairs)


def interior_paths(region, ground, radius: float, *, angle: float | None = None, repairs=None) -> list[LineString]:
    """The paths that sweep the interior ``ground`` inside ``region`` (:func:`interior`): for each of its
    pieces the lanes of least :func:`lane_cost` (or in direction ``angle``), or its medial axis where that
    costs less on a (nearly) thin piece.

    :func:`hybrid_paths` without the headland rings and the checks, for a caller that has the
    interior already (``plan_sweep`` builds the rings and the interior from one set of offsets).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> region, ground = interior(box(10, 10, 90, 70), 10.0, 1, 20.0)
    >>> [round(ln.length, 6) for ln in interior_paths(region, ground, 10.0, angle=0.0)]
    [140.0]
    """
    out = []
    for piece in _polygons(ground):
        if angle is not None:
            out += lanes(region, piece, radius, angle)
            continue
        options = [(lane_cost(ls, radius), ls) for ls in (lanes(region, piece, radius, a)
                                                          for a in candidate_angles(piece))]
        core = shapely.buffer(piece, -radius * (1 + THIN_MARGIN), quad_segs=QUAD_SEGS)
        if core.area <= MEDIAL_CORE * piece.area:
            # (nearly) thin: its medial axis sweeps it in one pass; what it leaves costs spurs, about
            # its area / r (there and back), which the leftover paths of generate_paths then drive
            axis = medial_axis(piece, step=radius / 4.0, repairs=repairs)
            if axis:
                swept = shapely.union_all(shapely.buffer(np.asarray(axis, dtype=object), radius,
                                                         quad_segs=QUAD_SEGS))
                left = shapely.difference(piece, swept).area
                options.append((lane_cost(axis, radius) + left / radius, axis))
        out += min(options, key=lambda o: o[0])[1]
    return out

