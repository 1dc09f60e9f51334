"""Exact, grid-free swept geometry of a robot team, tiled so a step costs the same all episode.

Each step each robot sweeps the *capsule* of its achieved motion: the segment from
its position before the step to its position after, buffered by the sweep radius
``r`` with ``quad_segs`` segments per quarter circle. The capsule is built here in
numpy as the Minkowski sum of the segment with a regular ``4*quad_segs``-gon whose
vertices are aligned with the direction of motion (exactly what GEOS's round-capped
segment buffer produces). Consecutive collinear capsules therefore union to the
capsule of the whole drive, whose area is ``2*r*L + A_disc`` with ``A_disc`` the
area of the polygonised disc (:func:`disc_area`).

Coverage is measured on the *coverable* region, the morphological opening
``area.buffer(-r).buffer(r)`` (all that a disc of radius ``r`` inside the area can
touch). The bounding box of the area is cut into square tiles (side about
``5*r``); each tile keeps its own geometry, and a step touches only the tiles its
capsules overlap, so the cost of a step does not grow with the episode. Each tile
keeps ``W``: the union of the tile's *static* part ``tile \\ coverable`` (what
can never be covered) with every capsule that reached the tile, whole (trimmed to
the tile's box whenever it has grown to twice its vertices). The covered coverable
area of the tile is ``area(W & tile) - area(static)``. A capsule's *piece* (the
capsule clipped to the tile) whose area lies wholly in ``W`` adds nothing; the
others are united into ``W``, and the change of ``area(W & tile)`` is the robot's
newly covered area. Within a step robots are processed in index order
(``robot_0`` first): when two robots reach the same fresh ground in one step the
lower index is credited.

A disc does not sweep through a wall: a capsule is credited only the ground its
segment reaches within the area, the components of ``capsule & area`` that meet
the segment (a disc reaching round a door jamb through the doorway reaches the
ground beyond; one reaching over a thin wall does not). Only walls thinner than
``r`` minus the robots' clearance can be reached over, so an exact pre-test,
computed once per map (:class:`_WallReach`), clears nearly every capsule: only
segments closer than the clearance to a wall, or within ``r`` of thin boundary,
have their capsule cut with GEOS. A capsule that is cut is united into the tiles
by GEOS and fills no raster cell; the others take the compiled path.

``W`` is kept as flat arrays of its rings (:class:`sweep_env.rings.RingStore`),
which compiled kernels query: the area of a piece inside ``W``
(Sutherland-Hodgman clipping of every ring against the convex piece), point and
cell membership. A union is done by :func:`sweep_env.clipper.unite_convex`,
which gives up on (near-)degenerate contacts (a vertex within ``1e-9*r`` of the
other boundary, as in straight drives, where consecutive capsules share
vertices) and whose result is checked against the independently measured area
the piece adds; where it gives up, or the check fails, GEOS unites. A shapely
copy of ``W`` is rebuilt from the rings only when GEOS or a caller needs it.

A fine raster of cells (side about ``r/3``, whole cells per tile) speeds the exact
work up without approximating anything. A cell is *marked* only when it lies
wholly inside one swept capsule (its four corners within the capsule's inscribed
radius ``r*cos(pi/(4*quad_segs))`` of the segment; capsule and cell are convex) or
wholly outside the coverable region; a cell is *touched* when some capsule may
meet it (a superset). A capsule all of whose touched cells are marked is covered
already: it adds nothing and needs no polygon work (most steps late in an
episode). A capsule that needed polygon work and added nothing *certifies* the
cells it touched: those wholly inside the tile's geometry (no edge of ``W``
meets the cell and its centre is inside; tested again only after the tile
changed) are marked too. The observation patch reads marked cells as swept and
untouched, wholly coverable cells as unswept; only the remaining points are
tested against the rings. The raster loops are compiled
(:mod:`sweep_env.kernels`).

Each robot's own swept set ``S_i`` (for the overlap and resweep metrics) is the
region its disc passed over, walls ignored, kept on a coarser grid of tiles whose
border tiles reach far out (a robot's disc reaches past the walls). Capsules are recorded in a
fixed buffer and folded into the sets every ``_FOLD_STEPS`` steps: each robot's
run of consecutive capsules is one polyline, swept by one GEOS buffer (round joins,
the same ``quad_segs``) and united into the robot's tiles, one union per (robot,
tile) instead of one per capsule. ``S_i`` is thus another polygonisation of the
same swept region as the team's capsules: it contains every point within
``r*(cos(pi/(4*quad_segs)) - 0.01)`` of the robot's path (GEOS simplifies a
buffer's input line by 1 % of the distance) and nothing farther than ``r``, and
the two areas agree to a few 1e-4. What robot ``i`` reached within the area is
``S_i`` until one of its capsules is cut at a wall; from then on the robot also
keeps the union of the runs of its capsules not cut and the reachable parts of
those cut. The per-robot metrics are computed within this one family, so that one
robot alone has no overlap at all: the resweep from ``S_i`` (walls ignored, as the
ideal ``2*r*L + A_disc`` it is compared with), the swept areas, overlap area and
ratio from the coverable part of what each robot reached. Memory is bounded by the
geometry, the cost of a step stays flat, and :meth:`TiledCoverage.robot_swept_areas`
and :meth:`TiledCoverage.overlap_area` only finish the last batch and the tiles
changed since the previous call.
The per-step *overlap* of robot ``i`` is the coverable area it reached this step,
outside what it reached the step before, that was covered already (by a team
mate, or by itself earlier): sweeping covered ground again. It needs no
per-robot geometry.

A mixed team gives each robot its own sweep radius ``r_i`` (``radius`` a sequence):
robot ``i``'s capsules are buffered by ``r_i``, and the coverable region is the union
over the team's radii of ``coverable_region(area, r_i)`` (:func:`team_coverable_region`),
all that some robot's disc can touch, so that a team sweeping everything it can reaches
coverage 1. (For exact discs that union is the opening by the smallest radius, since a
larger disc is a union of smaller ones; the union of the polygonised openings also keeps
the slivers a larger polygonised disc pokes past the smaller one's polygon.) The
sizes that only tune the cost (tiles, raster cells, tolerances) follow the smallest
radius; the walls pre-test is built for the largest (its safe region is safe for every
smaller disc, see :class:`_WallReach`) and the raster's margin holds the largest disc.
The compiled kernels take one radius per call: a step's capsules go to them in runs of
robots of one radius, in index order, so the crediting order stays that of the robots.

Fallbacks that may change a result (a GEOS overlay retried on repaired input, an
invalid result repaired) are counted in :attr:`TiledCoverage.repairs`.

Examples
--------
>>> import numpy as np
>>> from shapely.geometry import box
>>> from areas import disc_area
>>> area = box(0, 0, 100, 60)
>>> cov = TiledCoverage(area, n_robots=1, radius=10.0)
>>> new, overlap = cov.add(np.array([[20.0, 30.0]]), np.array([[70.0, 30.0]]), np.zeros(1))
>>> bool(np.isclose(new[0], 2 * 10.0 * 50.0 + disc_area(10.0, 8)))
True
>>> cov.covered(np.array([[45.0, 30.0], [45.0, 55.0]])).tolist()
[True, False]
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from areas import coverable_region
from areas.checks import check_number

from .kernels import (
    GAVE_UP,
    LEFT_TO_CALLER,
    NOTHING_TO_ADD,
    UNITED,
    UNITED_OVER_LIMIT,
    capsule_cells,
    capsule_pieces,
    certify_cells,
    sample_values,
    tile_pairs,
    unite_pieces,
)
from .rings import RingStore, points_inside, region_in_box
from .warmup import compile_union_in_background, wait_for_union

__all__ = ["TiledCoverage", "capsules", "team_coverable_region", "per_robot"]


_ARCS: dict = {}


def _arc_offsets(quad_segs: int) -> np.ndarray:
    """Angles of one cap: 2*quad_segs+1 points from -pi/2 to pi/2 (cached)."""
    arc = _ARCS.get(quad_segs)
    if arc is None:
        arc = _ARCS[quad_segs] = np.linspace(-0.5 * math.pi, 0.5 * math.pi, 2 * quad_segs + 1)
    return arc


def per_robot(value, n_robots: int, name: str = "radius") -> np.ndarray:
    """A team's values of one ability (a radius, a speed), shape (n_robots,): a number
    for every robot, or a sequence of one per robot.

    Raises ``ValueError`` (``TypeError`` for something not a number) naming ``name``
    (and the robot's index) when a value is not a finite number > 0 or the sequence
    has the wrong length.

    Examples
    --------
    >>> per_robot(15, 3).tolist(), per_robot([15, 10], 2).tolist()
    ([15.0, 15.0, 15.0], [15.0, 10.0])
    >>> per_robot([15, 10], 3)
    Traceback (most recent call last):
    ...
    ValueError: radius must be a number or a sequence of 3 numbers (one per robot), got 2 values
    >>> per_robot([15, -1], 2, "sweep_radius")
    Traceback (most recent call last):
    ...
    ValueError: sweep_radius[1] must be a finite number > 0, got -1
    """
    if isinstance(value, (str, bytes, dict, set)):
        raise TypeError(f"{name} must be a number or a sequence of {n_robots} numbers (one per robot), "
                        f"got {type(value).__name__}")
    if np.ndim(value) == 0:
        return np.full(int(n_robots), check_number(value, name))
    arr = np.asarray(value, dtype=object)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a number or a flat sequence of {n_robots} numbers (one per robot), "
                         f"got an array of shape {arr.shape}")
    values = list(arr)
    if len(values) != n_robots:
        raise ValueError(f"{name} must be a number or a sequence of {n_robots} numbers (one per robot), "
                         f"got {len(values)} values")
    return np.array([check_number(v, f"{name}[{i}]") for i, v in enumerate(values)], dtype=float)


def team_coverable_region(area: Polygon, radii, *, quad_segs: int | None = None):
    """All that some robot of a team can touch: the union over the team's distinct radii of
    :func:`areas.coverable_region` (exactly ``coverable_region(area, r)`` for a uniform team).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> from areas import coverable_region
    >>> area = box(0, 0, 100, 60)
    >>> team_coverable_region(area, [10.0, 10.0]).equals(coverable_region(area, 10.0))
    True
    >>> bool(team_coverable_region(area, [10.0, 5.0]).area > coverable_region(area, 10.0).area)
    True
    """
    distinct = sorted(set(np.asarray(radii, dtype=float).reshape(-1).tolist()))
    kw = {} if quad_segs is None else {"quad_segs": quad_segs}
    regions = [coverable_region(area, r, **kw) for r in distinct]
    return regions[0] if len(regions) == 1 else shapely.union_all(regions)


def capsules(starts, ends, directions, radius, quad_segs: int = 8) -> np.ndarray:
    """Capsule polygons of the segments ``starts[i] -> ends[i]`` buffered by ``radius``.

    Parameters
    ----------
    starts, ends : array_like, shape (k, 2)
        Segment end points.
    directions : array_like, shape (k,)
        Orientation (radians) of the polygonised disc; it must be the direction of
        the segment when the segment has non-zero length (the caller passes the
        last direction of motion for a robot that stands still, so that its disc
        lies exactly inside its previous capsule).
    radius : float or numpy.ndarray, shape (k,)
        Buffer radius (one per segment for a mixed team).
    quad_segs : int
        Segments per quarter circle.

    Returns
    -------
    numpy.ndarray of shapely Polygons, shape (k,)

    Examples
    --------
    >>> import numpy as np
    >>> from areas import disc_area
    >>> c = capsules([[0, 0]], [[10, 0]], [0.0], 1.0)
    >>> bool(np.isclose(c[0].area, 2 * 10 + disc_area(1.0, 8)))
    True
    """
    p0 = np.asarray(starts, dtype=float).reshape(-1, 2)
    p1 = np.asarray(ends, dtype=float).reshape(-1, 2)
    phi = np.asarray(directions, dtype=float).reshape(-1)
    ang = phi[:, None] + _arc_offsets(quad_segs)[None, :]
    if np.ndim(radius):
        radius = np.asarray(radius, dtype=float).reshape(-1)
        ux = radius[:, None] * np.cos(ang)
        uy = radius[:, None] * np.sin(ang)
    else:
        ux = radius * np.cos(ang)
        uy = radius * np.sin(ang)
    k, m = ang.shape
    # front half around the end point, the opposite half (same angles + pi) around
    # the start point, closed on the first vertex
    ring = np.empty((k, 2 * m + 1, 2))
    ring[:, :m, 0] = p1[:, 0:1] + ux
    ring[:, :m, 1] = p1[:, 1:2] + uy
    ring[:, m:2 * m, 0] = p0[:, 0:1] - ux
    ring[:, m:2 * m, 1] = p0[:, 1:2] - uy
    ring[:, 2 * m] = ring[:, 0]
    # A (near) zero-length segment would repeat vertices, which GEOS's noding
    # rejects in later unions: such a capsule is the plain disc at the end point.
    d = p1 - p0
    still = np.hypot(d[:, 0], d[:, 1]) <= 1e-9 * radius
    if not still.any():
        return shapely.polygons(ring)
    out = np.empty(k, dtype=object)
    if (~still).any():
        out[~still] = shapely.polygons(ring[~still])
    disc = np.concatenate([ring[still, :m], ring[still, m + 1:2 * m - 1], ring[still, :1]], axis=1)
    out[still] = shapely.polygons(disc)
    return out


#: A tile's geometry (whole capsules, reaching past the tile) is trimmed to the
#: tile's box and rid of collinear vertices, with GEOS, whenever its vertex count
#: grows past ``_SIMPLIFY_GROWTH`` times the count after the last trim (and past
#: ``_SIMPLIFY_MIN``): fewer vertices, cheaper unions and queries.
_SIMPLIFY_MIN = 48
_SIMPLIFY_GROWTH = 2.0
#: A piece whose area outside its tile's geometry is at most this fraction of its
#: own area adds nothing to be measured (it is far below the polygonisation's
#: error) and is not united.
_GAIN_TOL = 1e-10
#: Steps of capsules recorded before they are folded into the per-robot sets.
_FOLD_STEPS = 64
#: A recorded capsule was tested for reaching through a wall and not cut, was cut,
#: or was not tested (it added nothing to the team; the fold tests it).
_NOT_CUT, _CUT, _UNTESTED = 0.0, 1.0, 2.0
#: Upper bound on the cells of the acceleration raster, and on the cells per side
#: of a capsule's box that it tests (longer capsules take the exact path only).
_MAX_CELLS = 250_000
_MAX_SPAN = 48


def _clip(geom, rect, repairs: dict):
    """``geom`` clipped to the box ``rect`` (x0, y0, x1, y1), valid.

    GEOS's rectangle clipper (``clip_by_rect``) is not used: on valid input with a
    vertex on the box's corner it can return a valid polygon of the wrong area, or an
    invalid one, and it can raise on vertices a rounding error apart. The general
    overlay does not. A retry on repaired input and a repaired result are counted in
    ``repairs``.
    """
    x0, y0, x1, y1 = (float(v) for v in rect)
    box = shapely.box(x0, y0, x1, y1)
    try:
        out = shapely.intersection(geom, box)
    except shapely.errors.GEOSException:
        _count(repairs, "clip_retried_on_make_valid")
        out = shapely.intersection(shapely.make_valid(geom), box)
    if shapely.is_valid(out):
        return out
    _count(repairs, "clip_result_made_valid")
    return shapely.make_valid(out)


def _count(repairs: dict, name: str) -> None:
    repairs[name] = repairs.get(name, 0) + 1


#: Per-robot tiles are this many team tiles wide.
_ROBOT_TILES = 6

#: Default distance (in units of ``r``) that robot centres keep from every wall: the
#: environment's default robot (``0.6*r``) plus its wall (5 % of that) is ``0.63*r``,
#: less a margin for contact slop. Only a performance setting: segments closer to a
#: wall are tested exactly.
_CLEARANCE = 0.62
#: Sub-cells per raster cell side for the reach test's finer depths.
_FINE = 4
#: The safe region is the union of those for these fractions of the clearance.
_CLEARANCE_LEVELS = (1.0, 0.75, 0.5)
#: Segments per quarter circle of the reach test's buffers (inflated so that the
#: polygons contain, or lie within, the exact round sets).
_REACH_QUAD_SEGS = 32


class _WallReach:
    """Which capsules may reach through a wall, and the part of one that does not.

    A robot sweeps only ground it can reach within the area: of a capsule ``C`` of
    segment ``s``, the components of ``C & area`` that meet ``s``. The others lie
    behind a wall or obstacle thin enough for the disc to reach over it.

    The exact pre-test, computed once per map: let ``d`` be a clearance and
    ``L = r - d``. If a component ``X`` of ``C & area`` misses ``s``, take a point
    ``p`` of ``s`` whose polygonised disc meets ``X`` and the point ``x`` of that part
    of ``X`` nearest to ``p``: the ground between ``x`` and ``p`` next to ``x`` is
    wall, so the area's boundary at ``x`` is an edge whose outward normal points at
    ``p``, or a convex corner with ``p`` in its normal cone, and the ray from ``x``
    towards ``p`` re-enters the area before ``p``. If ``p`` is at least ``d`` from
    every wall, that ray crosses at most ``L`` of wall: ``x`` is on *thin* boundary
    (a boundary point whose outward normal ray re-enters the area within ``L``) and
    ``p`` is within ``r`` of it. So a segment lying wholly in the *safe* region (each
    of its points, for one of a few levels of ``d`` up to the clearance, at least
    ``d`` from every wall and more than ``r`` from all boundary thin for that ``d``)
    sweeps its capsule's ``C & area`` whole. Thick obstacles' corners are not thin (their
    normal rays leave into the obstacle); thin walls, the jambs of thin walls and
    narrow gaps of wall between parts of the area are.

    A region built for ``r`` is safe for every smaller radius ``r' < r`` at the same
    ``d``: boundary thin for ``r' - d`` is thin for ``r - d`` too, and a point more than
    ``r`` from it is more than ``r'`` from it; a mixed team builds it for its largest
    radius.

    Parameters
    ----------
    area : shapely.geometry.Polygon
    radius : float
        Sweep radius ``r`` (a mixed team's largest).
    clearance : float
        ``d``: distance from every wall beyond which a segment counts as clear.
    """

    def __init__(self, area: Polygon, radius: float, clearance: float, coverable):
        self.area = area
        self.radius = radius
        self.clearance = clearance
        slack = 1.0 / math.cos(math.pi / (4 * _REACH_QUAD_SEGS)) * (1.0 + 1e-9)
        # The argument holds point by point along a segment, for any d > 0: the safe
        # region is the union over a few levels of d (robots pushed nearer a thick wall
        # than the clearance stay clear of the exact cut).
        levels = []
        for d in clearance * np.array(_CLEARANCE_LEVELS):
            thin = _thin_boundary(area, (radius - d) * (1.0 + 1e-6))
            # The polygonised erosion reaches past the exact one (its arcs' chords cut
            # inside the circles): erode a little more. The grown thin boundary must
            # contain the exact one: grow a little more.
            clear = shapely.buffer(area, -d * slack, quad_segs=_REACH_QUAD_SEGS)
            if not thin.is_empty:
                clear = shapely.difference(clear, shapely.buffer(thin, radius * slack, quad_segs=_REACH_QUAD_SEGS))
            levels.append(clear)
            if d == clearance:
                self.thin = thin
        clear = shapely.union_all(levels) if clearance > 0 else shapely.Polygon()
        self.safe = clear
        shapely.prepare(self.safe)
        # A segment lies in the safe region when an end point does and it meets no edge
        # of it (prepared point and line queries are indexed; a prepared polygon's
        # covers() of a line is not).
        self._safe_edges = shapely.boundary(clear) if not clear.is_empty else shapely.GeometryCollection()
        shapely.prepare(self._safe_edges)
        self._edge_tree = None  # an index of the safe region's edges, for depths
        if not clear.is_empty:
            rings = shapely.get_parts(shapely.get_parts(self._safe_edges))
            ends, ring = shapely.get_coordinates(rings, return_index=True)
            same = ring[1:] == ring[:-1]
            self._edge_tree = shapely.STRtree(shapely.linestrings(np.stack([ends[:-1][same], ends[1:][same]], axis=1)))
        # Reached ground is connected within the area or the coverable region: the
        # coverable region's polygonised arcs poke past the area's convex wall corners
        # by slivers, and a capsule not cut is credited those too.
        self._ground = shapely.union(area, coverable)
        self._block = 2.0 * radius
        self._origin = area.bounds[:2]
        self._area_blocks: dict = {}
        self._ground_blocks: dict = {}

    def depth(self, xy: np.ndarray, cap: float, where: np.ndarray, *, signed: bool = False) -> np.ndarray:
        """How far points ``xy`` lie inside the safe region, capped at ``cap``, a
        little less than exact; 0 outside it and where ``where`` is False, or with
        ``signed``, minus how far outside (a little less, capped at ``cap``)."""
        out = np.zeros(len(xy))
        idx = np.flatnonzero(where)
        if not idx.size or self._edge_tree is None:
            return out
        inside = shapely.contains_xy(self.safe, xy[idx, 0], xy[idx, 1])
        if not signed:
            idx, inside = idx[inside], inside[inside]
        sign = np.where(inside, 1.0, -1.0)
        out[idx] = sign * cap
        # The nearest edge of the safe region, by the index of its segments.
        (near, _), dist = self._edge_tree.query_nearest(
            shapely.points(xy[idx]), max_distance=cap, return_distance=True, all_matches=False)
        out[idx[near]] = sign[near] * np.maximum(0.0, np.minimum(cap, dist) - 1e-9 * self.radius)
        return out if signed else np.maximum(out, 0.0)

    def unsafe(self, starts: np.ndarray, ends: np.ndarray, known_safe: np.ndarray | None = None) -> np.ndarray:
        """Segments not lying wholly in the safe region (their capsules may reach
        through a wall), bool array. ``known_safe`` marks those already shown safe."""
        out = np.ones(len(starts), dtype=bool)
        if known_safe is not None:
            out &= ~known_safe
        todo = np.flatnonzero(out)
        if todo.size:
            a, b = starts[todo], ends[todo]
            inside = shapely.contains_xy(self.safe, a[:, 0], a[:, 1])
            moving = inside & np.any(a != b, axis=1)
            if moving.any():
                lines = shapely.linestrings(np.stack([a[moving], b[moving]], axis=1))
                inside[moving] = ~shapely.intersects(self._safe_edges, lines)
            out[todo] = ~inside
        return out

    def _local(self, geom, blocks: dict, capsule):
        """``geom`` cut to a block around ``capsule`` (blocks of side ``2r`` grown by
        ``2r``, cut once and kept in ``blocks``), or all of it for a capsule too long
        for that: the capsule's overlay then sees a few edges, not the whole map's."""
        x0, y0, x1, y1 = capsule.bounds
        g = self._block
        i = math.floor((x0 - self._origin[0]) / g)
        j = math.floor((y0 - self._origin[1]) / g)
        lx, ly = self._origin[0] + (i - 1) * g, self._origin[1] + (j - 1) * g
        if x1 >= lx + 4 * g or y1 >= ly + 4 * g:
            return geom
        local = blocks.get((i, j))
        if local is None:
            local = blocks[(i, j)] = shapely.intersection(geom, shapely.box(lx, ly, lx + 4 * g, ly + 4 * g))
        return local

    def _parts(self, capsule, geom, blocks: dict, repairs: dict):
        local = self._local(geom, blocks, capsule)
        try:
            inside = shapely.intersection(capsule, local)
        except shapely.errors.GEOSException:
            _count(repairs, "reach_retried_on_make_valid")
            inside = shapely.intersection(shapely.make_valid(capsule), shapely.make_valid(local))
        parts = shapely.get_parts(inside)
        return parts[shapely.get_type_id(parts) == shapely.GeometryType.POLYGON], shapely.get_num_geometries(inside)

    def reachable(self, capsule, start, end, repairs: dict):
        """The part of ``capsule`` reachable from its segment within the area, or
        ``None`` when that is all of ``capsule & area``.

        Decided on the area (few edges); a capsule that is cut is cut within the area
        united with the coverable region (whose polygonised arcs poke past convex wall
        corners by slivers that a capsule not cut is credited too).
        """
        seg = shapely.LineString([start, end]) if np.any(start != end) else shapely.Point(start)
        local = self._local(self.area, self._area_blocks, capsule)
        try:
            inside = shapely.intersection(capsule, local)
        except shapely.errors.GEOSException:
            inside = None
        if inside is not None and shapely.get_type_id(inside) == shapely.GeometryType.POLYGON \
                and shapely.intersects(inside, seg):
            return None  # one piece, meeting the segment (the common case)
        parts, n = self._parts(capsule, self._ground, self._ground_blocks, repairs)
        keep = shapely.intersects(parts, seg)
        if keep.all() and len(parts) == n:
            return None
        return shapely.MultiPolygon(list(parts[keep]))


def _thin_boundary(area: Polygon, reach: float):
    """The boundary points of ``area`` whose outward normal ray (any ray of the normal
    cone at a convex corner) re-enters the area within ``reach``, as segments of its
    edges and corner points (a superset: each part of an edge's swept strip that the
    area meets is projected back on the edge whole)."""
    parts = []
    if not reach > 0:
        return shapely.GeometryCollection()
    oriented = shapely.geometry.polygon.orient(area, 1.0)  # the area lies left of every ring
    for ring in (oriented.exterior, *oriented.interiors):
        xy = np.asarray(ring.coords)[:-1]
        keep = np.any(xy != np.roll(xy, 1, axis=0), axis=1)
        xy = xy[keep]
        if len(xy) < 3:
            continue
        a = xy
        d = np.roll(xy, -1, axis=0) - a
        length = np.hypot(d[:, 0], d[:, 1])
        t = d / length[:, None]
        n = np.stack([t[:, 1], -t[:, 0]], axis=1)  # right of the edge: out of the area
        # Each edge swept out along its normal by reach: any area inside is a normal
        # ray's re-entry (the positive-area test ignores the shared edge itself).
        b = a + d
        rects = shapely.polygons(np.stack([a, b, b + reach * n, a + reach * n, a], axis=1))
        hit = shapely.intersection(rects, area)
        thin = shapely.area(hit) > 1e-9 * reach * length
        for j in np.flatnonzero(thin).tolist():
            # The normal rays that re-enter: each part of the hit, projected on the edge.
            for part in shapely.get_parts(hit[j]).tolist():
                if not part.area > 0:  # the shared edge itself, or a touch
                    continue
                s = np.clip((shapely.get_coordinates(part) - a[j]) @ t[j], 0.0, length[j])
                lo, hi = float(s.min()), float(s.max())
                parts.append(shapely.LineString([a[j] + lo * t[j], a[j] + hi * t[j]]) if hi > lo
                             else shapely.Point(a[j] + lo * t[j]))
        # Convex corners (left turns): the fan of normals between the two edges'.
        n_in = np.roll(n, 1, axis=0)
        d_in = np.roll(d, 1, axis=0)
        turn = d_in[:, 0] * d[:, 1] - d_in[:, 1] * d[:, 0]
        for j in np.flatnonzero(turn > 0).tolist():
            th0 = math.atan2(n_in[j, 1], n_in[j, 0])
            sweep = (math.atan2(n[j, 1], n[j, 0]) - th0) % (2 * math.pi)
            k = max(1, math.ceil(sweep / (math.pi / 32)))
            ang = th0 + sweep * np.arange(k + 1) / k
            rad = reach / math.cos(0.5 * sweep / k)  # the fan polygon holds the exact sector
            fan = np.concatenate([a[j:j + 1], a[j] + rad * np.stack([np.cos(ang), np.sin(ang)], axis=1),
                                  a[j:j + 1]])
            if shapely.area(shapely.intersection(shapely.Polygon(fan), area)) > 1e-9 * reach * reach:
                parts.append(shapely.Point(a[j]))
    return shapely.union_all(parts) if parts else shapely.GeometryCollection()


class _Grid:
    """Square-ish tiles spanning ``bounds``; border tiles also have a stretched copy
    (``elo``, ``ehi``) reaching far out, so that every piece lands in some tile."""

    def __init__(self, bounds, size: float):
        x0, y0, x1, y1 = bounds
        self.nx = max(1, math.ceil((x1 - x0) / size))
        self.ny = max(1, math.ceil((y1 - y0) / size))
        self.n = self.nx * self.ny
        # Stretch the tiles so the grid exactly spans the bounds.
        self.origin = np.array([x0, y0], dtype=float)
        self.tile = np.array([(x1 - x0) / self.nx, (y1 - y0) / self.ny])
        ix, iy = np.meshgrid(np.arange(self.nx), np.arange(self.ny), indexing="ij")
        ix, iy = ix.ravel(), iy.ravel()
        lo = self.origin + np.stack([ix, iy], axis=1) * self.tile
        hi = lo + self.tile
        # Close the last row/column exactly on the bounds (no float gap at the edge).
        hi[ix == self.nx - 1, 0] = x1
        hi[iy == self.ny - 1, 1] = y1
        self.lo, self.hi = lo, hi
        big = 1e6 * (max(x1 - x0, y1 - y0) + size)
        elo, ehi = lo.copy(), hi.copy()
        elo[ix == 0, 0] = x0 - big
        elo[iy == 0, 1] = y0 - big
        ehi[ix == self.nx - 1, 0] = x1 + big
        ehi[iy == self.ny - 1, 1] = y1 + big
        self.elo, self.ehi = elo, ehi
        self.border = (ix == 0) | (iy == 0) | (ix == self.nx - 1) | (iy == self.ny - 1)

    def tile_of(self, xy: np.ndarray) -> np.ndarray:
        """Tile index of points inside the bounds (clamped to the grid)."""
        ij = np.floor((xy - self.origin) / self.tile).astype(int)
        np.clip(ij, 0, [self.nx - 1, self.ny - 1], out=ij)
        return ij[:, 0] * self.ny + ij[:, 1]

    def pairs(self, lo: np.ndarray, hi: np.ndarray):
        """Every (box, tile) pair of boxes ``lo..hi`` and the tiles they overlap.

        Returns box indices, tile indices (boxes in order, tiles row-major) and
        whether the box lies inside that single tile of the grid (no clipping).
        """
        return tile_pairs(lo, hi, self.origin, self.tile, self.nx, self.ny)


class TiledCoverage:
    """Team and per-robot swept geometry of a sweeping episode, tiled for flat cost.

    Parameters
    ----------
    area : shapely.geometry.Polygon
        The work area (holes are obstacles).
    n_robots : int
        Number of robots.
    radius : float or sequence of float
        Sweep radius ``r``, or one per robot for a mixed team (see the module's
        notes: :attr:`radius` is then the smallest, :attr:`radii` all of them).
    quad_segs : int
        Segments per quarter circle for every buffer (default 8).
    tile_size : float, optional
        Side of the square tiles; default ``5*r`` (the smallest ``r``).
    coverable : shapely geometry, optional
        The coverable region if already computed (default
        :func:`team_coverable_region`, which is :func:`coverable_region` for one radius).
    robot_sets : bool
        Keep each robot's own swept set (default ``True``), which
        :meth:`robot_swept_areas` and :meth:`overlap_area` need. ``False`` tracks the
        team's geometry only: a step then does no per-robot polygon work at all.
    clearance : float, optional
        Distance that robot centres keep from every wall (default ``0.62*r`` of the
        smallest ``r``, just under the environment's default robot plus wall). It changes no result, only
        the cost: a capsule is cut to the ground its segment reaches within the area
        (a disc does not sweep through a wall) after an exact test, and segments
        closer than ``clearance`` to a wall, or within ``r`` of a wall thinner than
        ``r - clearance``, take that test.

    Attributes
    ----------
    radii : numpy.ndarray
        Each robot's sweep radius, shape (n_robots,).
    radius : float
        The smallest sweep radius (the only one of a uniform team).
    reach_tests, reach_cuts : int
        Capsules this episode tested exactly for reaching through a wall, and those
        cut (statistics, not repairs: the cut is the rule, not a fallback).

    Examples
    --------
    >>> import numpy as np
    >>> from shapely.geometry import box
    >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=2, radius=10.0)
    >>> _ = cov.add(np.array([[30.0, 50.0], [70.0, 50.0]]),
    ...             np.array([[70.0, 50.0], [30.0, 50.0]]), np.array([0.0, math.pi]))
    >>> bool(np.isclose(cov.overlap_area(), cov.covered_area))  # both swept the same strip
    True
    """

    def __init__(
        self,
        area: Polygon,
        n_robots: int,
        radius: float,
        *,
        quad_segs: int = 8,
        tile_size: float | None = None,
        coverable=None,
        robot_sets: bool = True,
        clearance: float | None = None,
    ):
        if not isinstance(robot_sets, bool):
            raise TypeError(f"robot_sets must be True or False, got {robot_sets!r}")
        # In a fresh install the compiled union (half of all compilation) compiles in a
        # helper process meanwhile; the first union waits for it (sweep_env.warmup).
        compile_union_in_background()
        self.robot_sets = robot_sets
        if not isinstance(area, Polygon) or area.is_empty:
            raise TypeError("area must be a non-empty shapely Polygon (holes are obstacles)")
        if int(n_robots) != n_robots or n_robots < 1:
            raise ValueError(f"n_robots must be a positive integer, got {n_robots!r}")
        self.radii = per_robot(radius, int(n_robots))
        self.radius = float(self.radii.min())
        self._r_max = float(self.radii.max())
        self._mixed = self._r_max != self.radius
        self.quad_segs = int(quad_segs)
        self.n_robots = int(n_robots)
        self.area = area
        self.coverable = (
            team_coverable_region(area, self.radii) if coverable is None else coverable
        )
        self.coverable_area = float(self.coverable.area)
        if not self.coverable_area > 0:
            raise ValueError(
                f"nothing of the area is coverable with sweep radius {radius}: every passage "
                "is narrower than 2*radius; use a smaller sweep_radius or a larger area"
            )
        size = 5.0 * self.radius if tile_size is None else float(tile_size)
        if not (math.isfinite(size) and size > 0):
            raise ValueError(f"tile_size must be a positive finite number, got {tile_size!r}")
        self.clearance = (_CLEARANCE * self.radius if clearance is None
                          else check_number(clearance, "clearance", minimum=0.0))
        self._reach = _WallReach(area, self._r_max, self.clearance, self.coverable)
        grid = _Grid(area.bounds, size)
        self._grid = grid
        self.nx, self.ny = grid.nx, grid.ny
        self.origin, self.tile = grid.origin, grid.tile
        self._tile_lo, self._tile_hi = grid.lo, grid.hi
        self._bounds_hi = np.array(area.bounds[2:])
        rects = shapely.box(grid.lo[:, 0], grid.lo[:, 1], grid.hi[:, 0], grid.hi[:, 1])
        static = shapely.difference(rects, self.coverable)
        self._tile_static_area = shapely.area(static)
        self._tile_box_area = shapely.area(rects)
        # A tile with no coverable part never changes: skip it in every update.
        self._tile_live = (self._tile_box_area - self._tile_static_area) > 1e-12 * self._tile_box_area
        # Tiles wholly coverable: nothing to clip against the coverable region there.
        self._tile_full = self._tile_static_area <= 1e-12 * self._tile_box_area
        self._tile_static = static
        # The tiles' geometry as flat rings for the compiled queries, from the static parts.
        self._static_rings = RingStore(grid.n)
        self._static_rings.set(np.arange(grid.n), static)
        # Vertices closer than this to the line through their neighbours are dropped
        # (collinear points left on tile borders and along straight drives).
        self._simplify_tol = 1e-9 * self.radius
        # The compiled union gives up on vertices this close to the other boundary.
        self._union_eps = 1e-9 * self.radius
        self._tile_box = np.concatenate([grid.lo, grid.hi], axis=1)
        # Per-robot swept sets live on a coarser grid (they are updated in batches,
        # where fewer, larger tiles mean fewer clipped pieces to unite).
        rgrid = _Grid(area.bounds, _ROBOT_TILES * size)
        self._robot_grid = rgrid
        rrects = shapely.box(rgrid.lo[:, 0], rgrid.lo[:, 1], rgrid.hi[:, 0], rgrid.hi[:, 1])
        rcov = shapely.intersection(rrects, self.coverable)
        full = np.abs(shapely.area(rcov) - shapely.area(rrects)) <= 1e-12 * shapely.area(rrects)
        # Where a robot's set needs no clipping against the coverable region.
        self._robot_tile_plain = full & ~rgrid.border
        self._robot_tile_coverable = rcov
        # Point classification for observation samples: tiles wholly inside the area
        # need no point-in-area test.
        area_p = Polygon(area)  # own copy so preparing it is private
        shapely.prepare(area_p)
        self._area_prepared = area_p
        self._in_area = shapely.covers(area_p, rects)
        self._area_rings = RingStore(1)
        self._area_rings.set(np.zeros(1, dtype=np.int64), np.array([area], dtype=object))
        self._init_cells(grid, rects)
        self.reset()

    def _init_cells(self, grid, rects) -> None:
        """A fine raster of cells that accelerates exact queries without approximating.

        A cell is *marked* only when it lies wholly inside geometry already swept
        (tested against the inscribed capsule of radius ``r*cos(pi/(4*quad_segs))``,
        which the polygonised capsule contains), so a capsule whose cells are all
        marked is exactly covered, and a point in a marked cell is exactly swept.
        """
        x0, y0, x1, y1 = self.area.bounds
        h0 = self.radius / 3.0
        # Keep the raster bounded on large maps with a small sweep radius.
        h0 = max(h0, math.sqrt((x1 - x0) * (y1 - y0) / _MAX_CELLS))
        # Whole cells per tile, so that a cell inside the bounds lies in one tile.
        per = np.maximum(1, np.ceil(grid.tile / h0)).astype(int)
        h = grid.tile / per
        self._cell_size = h
        # A margin of cells around the bounds holds every capsule of a robot inside
        # the area (its disc reaches past the walls by less than r, the largest r).
        pad = np.ceil(self._r_max / h).astype(int) + 4
        self._cell_origin = np.array([x0, y0], dtype=float) - pad * h
        self._cells_x = int(grid.nx * per[0] + 2 * pad[0])
        self._cells_y = int(grid.ny * per[1] + 2 * pad[1])
        n = self._cells_x * self._cells_y
        self._inscribed = math.cos(math.pi / (4 * self.quad_segs)) * (1.0 - 1e-7)
        self._inscribed_radius = self.radius * self._inscribed
        # Every vertex of a capsule is r from its segment, so the capsule is too.
        self._capsule_reach = self.radius * (1.0 + 1e-9)
        # Static cell classes: wholly never coverable, wholly inside / outside the area.
        static = np.zeros(n, dtype=bool)
        in_area = np.zeros(n, dtype=bool)
        out_area = np.zeros(n, dtype=bool)
        cx, cy = np.meshgrid(np.arange(self._cells_x), np.arange(self._cells_y), indexing="ij")
        clo = self._cell_origin + np.stack([cx.ravel(), cy.ravel()], axis=1) * h
        chi = clo + h
        cells = shapely.box(clo[:, 0], clo[:, 1], chi[:, 0], chi[:, 1])
        mid = clo + 0.5 * h
        out = np.any((chi <= [x0, y0]) | (clo >= [x1, y1]), axis=1)
        static[out] = out_area[out] = True
        tile = grid.tile_of(np.clip(mid, [x0, y0], [x1, y1]))
        # Cells within tiles wholly coverable and inside the area need no tests.
        easy = ~out & np.all((clo >= grid.lo[tile]) & (chi <= grid.hi[tile]), axis=1)
        easy &= self._tile_full[tile] & self._in_area[tile]
        in_area[easy] = True
        clean = easy.copy()
        hard = np.flatnonzero(~easy & ~out)
        if hard.size:
            cov = shapely.from_wkb(shapely.to_wkb(self.coverable))  # own copy so preparing it is private
            shapely.prepare(cov)
            static[hard] = shapely.disjoint(cov, cells[hard])
            clean[hard] = shapely.covers(cov, cells[hard])
            in_area[hard] = shapely.covers(self._area_prepared, cells[hard])
            out_area[hard] = shapely.disjoint(self._area_prepared, cells[hard])
        # How far each cell's centre lies inside the region where a segment's capsule
        # cannot reach through a wall (capped at two cells; 0 outside it), squared, as
        # a list: a step tests a handful of segments, in plain Python.
        depth = self._reach.depth(mid, cap=2.0 * float(h.max()), where=in_area)
        self._anchor_cap = 4.0 * float(h.max())
        # Finer depths for cells near the safe region's edge, filled the first time a
        # segment needs them (memory allocated once: the cost stays flat).
        band = np.flatnonzero(in_area & (depth < 2.0 * float(h.max())))
        self._fine_row = np.full(n, -1, dtype=np.int64)
        self._fine_row[band] = np.arange(band.size)
        self._fine_depth = np.full((band.size, _FINE * _FINE), np.nan, dtype=np.float32)
        self._cell_safe_depth2 = (depth * depth).tolist()
        self._cell_static = static
        self._cell_tile = tile  # a cell inside the bounds lies in one tile
        self._cell_clean = clean  # wholly coverable
        self._cell_in_area = in_area
        self._cell_out_area = out_area

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget everything swept (start of an episode)."""
        n = self.nx * self.ny
        k = self.n_robots
        self._repairs: dict[str, int] = {}
        self._swept_tiles = self._tile_static.copy()
        self._tile_area = self._tile_static_area.copy()
        self._rings = RingStore(n)
        self._rings.copy_from(self._static_rings)
        self._geom_stale = np.zeros(n, dtype=bool)  # the shapely copy of a tile lags its rings
        self._untracked = np.zeros(n, dtype=bool)  # a capsule too long for the raster met the tile
        self._tile_version = np.zeros(n, dtype=np.int64)  # bumped whenever a tile's W changes
        self._vertex_limit = np.full(n, _SIMPLIFY_MIN)
        # Last capsule of each robot (start xy, end xy, direction), for the overlap term.
        self._prev_capsule = np.zeros((k, 5))
        self._has_prev = np.zeros(k, dtype=bool)
        # Its reachable part when the capsule was cut at a wall (None: not cut).
        self._prev_reach = np.full(k, None, dtype=object)
        # Per robot, a point and its depth in the reach test's safe region (x, y, depth).
        self._anchor = [(0.0, 0.0, -1.0)] * k
        # Capsules this episode tested exactly for reaching through a wall, and cut.
        self.reach_tests = 0
        self.reach_cuts = 0
        self._cell_done = self._cell_static.copy()
        # Cells some capsule may have met (a superset): the others hold nothing swept.
        self._cell_touched = np.zeros_like(self._cell_static)
        # Version of its tile's W at which a cell was last tested for certification.
        self._cell_ver = np.full(self._cell_static.shape, -1, dtype=np.int64)
        # Capsules not yet folded into the per-robot sets: robot, start xy, end xy,
        # direction, cut at a wall or not or not tested yet. A fixed buffer, folded
        # when full, keeps memory flat.
        self._capsule_log = np.empty((_FOLD_STEPS * k, 7))
        self._n_logged = 0
        self._logged_cuts: dict = {}  # log row -> reachable part of a capsule cut at a wall
        # Per-robot tiled swept sets (empty polygons at first) and cached areas.
        empty = shapely.from_wkt("POLYGON EMPTY")
        m = self._robot_grid.n
        self._robot_swept = np.full((k, m), empty, dtype=object)
        self._robot_swept_area = np.zeros((k, m))
        self._robot_cov = np.full((k, m), empty, dtype=object)
        self._robot_cov_area = np.zeros((k, m))
        self._robot_dirty = np.zeros((k, m), dtype=bool)
        # What a robot reached within the area, for robots that had a capsule cut at a
        # wall (``_robot_reach_split``); the others reached all of their swept set.
        self._robot_reach_split = np.zeros(k, dtype=bool)
        self._robot_reach = np.full((k, m), empty, dtype=object)
        self._multi_area = np.zeros(m)
        self._union_area = np.zeros(m)
        self._multi_dirty = np.zeros(m, dtype=bool)
        self.covered_area = 0.0

    @property
    def repairs(self) -> dict[str, int]:
        """Fallbacks this episode that may have changed a result, by name (only non-zero
        counts; ``{}`` when none happened; cleared by :meth:`reset`).

        ``union_retried_on_make_valid``: a GEOS union raised and was retried on repaired
        input; ``clip_retried_on_make_valid``, ``clip_result_made_valid``: the same for
        clipping to a tile's box, or its result was invalid and repaired;
        ``trim_made_valid``: a trimmed tile was invalid and repaired;
        ``reach_retried_on_make_valid``: cutting a capsule to the ground reachable within
        the area raised and was retried on repaired input; ``rings_made_valid``,
        ``hole_without_shell_dropped``: rebuilding a tile's shapely geometry from its rings
        (:meth:`sweep_env.rings.RingStore.geometry`) mended touching rings or dropped a hole
        that no shell contains. A compiled union that gives up and leaves the piece to GEOS
        is not a repair (GEOS computes the same union).

        Examples
        --------
        >>> import numpy as np
        >>> from shapely.geometry import box
        >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
        >>> _ = cov.add(np.array([[20.0, 50.0]]), np.array([[80.0, 50.0]]), np.zeros(1))
        >>> cov.repairs
        {}
        """
        merged = dict(self._repairs)
        for name, n in self._rings.repairs.items():
            merged[name] = merged.get(name, 0) + n
        return {name: n for name, n in merged.items() if n}

    @property
    def coverage(self) -> float:
        """Covered fraction of the coverable area, in [0, 1]."""
        return self.covered_area / self.coverable_area

    @property
    def n_tiles(self) -> int:
        """Number of tiles of the grid."""
        return self.nx * self.ny

    def _pairs(self, lo: np.ndarray, hi: np.ndarray):
        return self._grid.pairs(lo, hi)

    def add(self, starts, ends, directions, *, with_overlap: bool = True):
        """Sweep one step: robot ``i`` moved from ``starts[i]`` to ``ends[i]``.

        Parameters
        ----------
        starts, ends : numpy.ndarray, shape (n_robots, 2)
            Positions before and after the step.
        directions : numpy.ndarray, shape (n_robots,)
            Disc orientation per robot (see :func:`capsules`).
        with_overlap : bool
            Compute ``new_overlap`` (two more polygon operations per robot);
            ``False`` returns zeros there.

        Returns
        -------
        new_area : numpy.ndarray, shape (n_robots,)
            Coverable area each robot added to the team's coverage (lower index first).
        new_overlap : numpy.ndarray, shape (n_robots,)
            Coverable area each robot swept this step, outside its own previous
            capsule, that was covered already (sweeping covered ground again).

        Examples
        --------
        >>> import numpy as np
        >>> from shapely.geometry import box
        >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
        >>> from areas import disc_area
        >>> new, _ = cov.add(np.array([[50.0, 50.0]]), np.array([[50.0, 50.0]]), np.zeros(1))
        >>> bool(np.isclose(new[0], disc_area(10.0, 8)))
        True
        """
        starts = np.asarray(starts, dtype=float)
        ends = np.asarray(ends, dtype=float)
        directions = np.asarray(directions, dtype=float)
        k = self.n_robots
        new_area = np.zeros(k)
        new_overlap = np.zeros(k)
        # A robot that stands still sweeps its disc, which lies inside its previous
        # capsule (same orientation): nothing changes, so skip it.
        still = (starts[:, 0] == ends[:, 0]) & (starts[:, 1] == ends[:, 1])
        todo = (~(still & self._has_prev)).nonzero()[0]  # np.flatnonzero without its wrappers
        if todo.size == 0:
            return new_area, new_overlap
        if todo.size == k:  # every robot moved (most steps): the arrays as they are
            s, e, d = np.ascontiguousarray(starts), np.ascontiguousarray(ends), np.ascontiguousarray(directions)
        else:
            s, e, d = starts[todo], ends[todo], directions[todo]
        rad = self.radii[todo] if self._mixed else self.radius  # each capsule's radius
        # A disc does not sweep through a wall: capsules that may reach through one are
        # cut to the ground their segment reaches within the area (None: not cut).
        # Capsules on marked cells add nothing whatever they reach: only the others are
        # tested here (the per-robot sets test the rest when they are folded).
        team_done, touched, counts, _ = self._mark_cells(s, e, rad)
        open_ = ~team_done
        reach = self._reachable_parts(todo, s, e, d, open_)
        cut = None if reach is None else np.array([g is not None for g in reach], dtype=bool)
        if cut is not None and cut.any():
            self._unmark_cut(s, e, cut, rad)
        if self.robot_sets:
            self._record(todo, s, e, d, reach, open_)
        go = open_.nonzero()[0]
        # The previous capsules (for the overlap term) are read before they are replaced.
        had = self._has_prev[todo]
        pv = self._prev_capsule[todo[had]] if with_overlap and had.any() else None
        pv_reach = self._prev_reach[todo[had]] if pv is not None else None
        self._prev_capsule[todo] = np.concatenate([s, e, d[:, None]], axis=1)
        self._prev_reach[todo] = reach
        self._has_prev[todo] = True
        if not go.size and not with_overlap:
            # Every capsule lies in marked cells (most steps late in an episode).
            self._commit_marks()
            return new_area, new_overlap
        if with_overlap:
            caps = capsules(s, e, d, rad, self.quad_segs)
            if cut is not None:
                caps[cut] = reach[cut]  # what the disc reached, for a capsule cut at a wall
            # What each capsule adds beyond the robot's previous one (all of it at first).
            fresh = caps.copy()
            if pv is not None:
                prev = capsules(pv[:, 0:2], pv[:, 2:4], pv[:, 4], self.radii[todo[had]] if self._mixed
                                else self.radius, self.quad_segs)
                was_cut = np.array([g is not None for g in pv_reach], dtype=bool)
                prev[was_cut] = pv_reach[was_cut]
                fresh[had] = shapely.difference(caps[had], prev)
        # Robots in index order: a run of capsules not cut (of robots of one radius) is
        # united in one compiled call, a cut capsule's reachable part by GEOS.
        runs = [go]
        if (cut is not None or self._mixed) and go.size:
            brk = np.zeros(len(go) - 1, dtype=bool)
            if cut is not None:
                brk |= cut[go][1:] != cut[go][:-1]
            if self._mixed:
                brk |= rad[go][1:] != rad[go][:-1]
            runs = np.split(go, np.flatnonzero(brk) + 1)
        for run in runs:
            if not run.size:
                continue
            if cut is not None and cut[run[0]]:
                for j in run.tolist():
                    g = self._unite_part(reach[j])
                    new_area[todo[j]] += g
                    self.covered_area += g
                continue
            # The pieces (capsules clipped to their tiles) and how much of each its
            # tile holds already, in one compiled call: only pieces that add ground
            # go to GEOS.
            r_run = float(self.radii[todo[run[0]]])
            whole = run.size == len(s)
            pc, pt, coords, offsets, p_area, held = capsule_pieces(
                s if whole else s[run], e if whole else e[run], d if whole else d[run], r_run,
                _arc_offsets(self.quad_segs), self.origin, self.tile, self.nx, self.ny, self._tile_live,
                self._tile_lo, self._tile_hi, self._rings.arrays(),
            )
            adds = (p_area - held > _GAIN_TOL * p_area).nonzero()[0]
            if adds.size:
                c = run[pc[adds]]
                gain = self._unite(s[c], e[c], d[c], pt[adds], coords, offsets[adds], offsets[adds + 1],
                                   p_area[adds], held[adds], r_run)
                for i, g in zip(todo[c].tolist(), gain.tolist(), strict=True):  # in order, as np.add.at
                    new_area[i] += g
                self.covered_area += float(gain.sum())
        self._commit_marks()
        if go.size:
            # Capsules that needed polygon work but added nothing lie on swept ground:
            # certify the cells they touch, so the next capsules there need none.
            idle = open_ & (new_area[todo] == 0.0)
            if idle.any():
                certify_cells(touched, counts, idle, self._cell_done, self._cell_ver, self._cell_tile,
                              self._tile_version, self._cell_origin, self._cell_size, self._cells_y,
                              self._rings.arrays())
        if with_overlap:
            # Only coverable ground counts: clip where a capsule may reach ground that
            # is not coverable (outside the grid, or a tile not wholly coverable).
            rr = rad[:, None] if self._mixed else rad
            lo = np.minimum(s, e) - rr
            hi = np.maximum(s, e) + rr
            inside = np.all(lo >= self.origin, axis=1) & np.all(hi <= self._bounds_hi, axis=1)
            pc_all, pt_all, _ = self._pairs(lo, hi)
            clean = np.ones(len(todo), dtype=bool)
            np.logical_and.at(clean, pc_all, self._tile_full[pt_all] & self._tile_live[pt_all])
            clean &= inside
            if cut is not None:
                clean &= ~cut
            f_area = shapely.area(fresh)
            if not clean.all():
                f_area[~clean] = shapely.area(shapely.intersection(fresh[~clean], self.coverable))
            new_overlap[todo] = np.maximum(0.0, f_area - new_area[todo])
        return new_area, new_overlap

    def _cell_args(self, radius=None):
        if radius is None or radius == self.radius:
            r, apo, reach = self.radius, self._inscribed_radius, self._capsule_reach
        else:
            r, apo, reach = radius, radius * self._inscribed, radius * (1.0 + 1e-9)
        return (r, self._cell_origin, self._cell_size, self._cells_x, self._cells_y,
                apo * apo, reach * reach, _MAX_SPAN, self._cell_done)

    def _capsule_cells(self, p0, p1, rad):
        """:func:`~sweep_env.kernels.capsule_cells` of capsules of radii ``rad`` (a number,
        or one per capsule: one call per radius, the results in capsule order)."""
        if type(rad) is float or np.ndim(rad) == 0:  # a uniform team's radius, without np.ndim's wrapper
            return capsule_cells(p0, p1, *self._cell_args(rad))
        n = len(p0)
        done = np.zeros(n, dtype=bool)
        fits = np.zeros(n, dtype=bool)
        cells, touched, n_touched = [], [None] * n, np.zeros(n, dtype=np.int64)
        for r in np.unique(rad).tolist():
            ix = np.flatnonzero(rad == r)
            d_g, f_g, c_g, t_g, n_g = capsule_cells(p0[ix], p1[ix], *self._cell_args(r))
            done[ix], fits[ix], n_touched[ix] = d_g, f_g, n_g
            cells.append(c_g)
            for j, part in zip(ix.tolist(), np.split(t_g, np.cumsum(n_g)[:-1]), strict=True):
                touched[j] = part
        return (done, fits, np.concatenate(cells), np.concatenate(touched).astype(cells[0].dtype, copy=False),
                n_touched.astype(n_g.dtype, copy=False))

    def _unmark_cut(self, p0, p1, cut, rad) -> None:
        """A capsule cut at a wall fills no cell (its cells may lie behind the wall):
        the cells to fill are those of the capsules not cut (cells are marked only
        from what is credited)."""
        whole = ~cut
        cells, touched = self._pending_marks
        if whole.any():
            cells = self._capsule_cells(p0[whole], p1[whole], rad[whole] if np.ndim(rad) else rad)[2]
        else:
            cells = cells[:0]
        self._pending_marks = (cells, touched)

    def _mark_cells(self, p0, p1, rad):
        """Which capsules ``p0[j] -> p1[j]`` lie in marked cells (swept or never
        coverable), and the cells each one touches (concatenated, with their counts);
        the cells they fill are kept for :meth:`_commit_marks` (so the tests see the
        marks before this step). Capsules reaching out of the raster, or very long
        ones, take the exact path.
        """
        done, fits, cells, touched, n_touched = self._capsule_cells(p0, p1, rad)
        if not fits.all():
            # The raster does not know which cells these touched: their tiles' cells
            # are no longer known to be untouched.
            r = rad[~fits][:, None] if np.ndim(rad) else rad
            lo = np.minimum(p0[~fits], p1[~fits]) - r
            hi = np.maximum(p0[~fits], p1[~fits]) + r
            self._untracked[self._pairs(lo, hi)[1]] = True
        self._pending_marks = (cells, touched)
        return done, touched, n_touched, fits

    def _unsafe(self, robots, p0, p1) -> np.ndarray | None:
        """Segments whose capsules may reach through a wall (not shown to lie wholly in
        the safe region of :class:`_WallReach`), or None when there are none.

        A segment is clear when it lies within the safe depth of a point: the disc of
        that radius is safe and holds it. The points tried: its start cell's centre
        (depths of the raster), the robot's anchor (a point whose depth was computed
        at an earlier step), its own end point (computed now, and made the anchor);
        the segments left are tested exactly.
        """
        ox, oy = self._cell_origin.tolist()
        hx, hy = self._cell_size.tolist()
        nx, ny, depth2 = self._cells_x, self._cells_y, self._cell_safe_depth2
        anchors = self._anchor
        known = []
        outside = []  # the start point lies outside the safe region: no test clears it
        hopeful = []  # an anchor at the end point may clear the next steps
        for i, (ax, ay), (bx, by) in zip(robots.tolist(), p0.tolist(), p1.tolist(), strict=True):
            u = math.floor((ax - ox) / hx)
            v = math.floor((ay - oy) / hy)
            step = math.hypot(bx - ax, by - ay)
            hopeful.append(True)
            outside.append(False)
            if 0 <= u < nx and 0 <= v < ny:
                cx = ox + (u + 0.5) * hx
                cy = oy + (v + 0.5) * hy
                if depth2[u * ny + v] > max((ax - cx) ** 2 + (ay - cy) ** 2, (bx - cx) ** 2 + (by - cy) ** 2):
                    known.append(True)
                    continue
                # The cell's finer depths (computed the first time they are needed).
                row = self._fine_row[u * ny + v]
                if row >= 0:
                    fine = self._fine_depth[row]
                    if fine[0] != fine[0]:  # NaN: not computed yet
                        fine[:] = self._fine_depths(u, v)
                    fu = min(_FINE - 1, int((ax - ox - u * hx) / hx * _FINE))
                    fv = min(_FINE - 1, int((ay - oy - v * hy) / hy * _FINE))
                    cx = ox + (u + (fu + 0.5) / _FINE) * hx
                    cy = oy + (v + (fv + 0.5) / _FINE) * hy
                    df = float(fine[fu * _FINE + fv])
                    if df > 0 and df * df > max((ax - cx) ** 2 + (ay - cy) ** 2, (bx - cx) ** 2 + (by - cy) ** 2):
                        known.append(True)
                        continue
                    if df < 0 and (ax - cx) ** 2 + (ay - cy) ** 2 < df * df:
                        outside[-1] = True
                        known.append(False)
                        continue
                    # the end point's depth is at most df + its distance from the sub-cell's centre
                    hopeful[-1] = df + math.hypot(bx - cx, by - cy) > 2.0 * step
            qx, qy, dq = anchors[i]
            known.append(dq > math.sqrt(max((ax - qx) ** 2 + (ay - qy) ** 2, (bx - qx) ** 2 + (by - qy) ** 2)))
        if all(known):
            return None
        done = np.array(known, dtype=bool)
        out = np.array(outside, dtype=bool)
        if (done | out).all():
            return out
        left = np.flatnonzero(~done & ~out & np.array(hopeful, dtype=bool))
        if left.size:
            depth = self._reach.depth(p1[left], cap=self._anchor_cap, where=np.ones(len(left), dtype=bool))
            for j, i, dq in zip(left.tolist(), robots[left].tolist(), depth.tolist(), strict=True):
                self._anchor[i] = (float(p1[j, 0]), float(p1[j, 1]), dq)
            done[left] = depth > np.hypot(*(p1[left] - p0[left]).T)
        if done.all():
            return None
        unsafe = self._reach.unsafe(p0, p1, done | out) | out
        return unsafe if unsafe.any() else None

    def _fine_depths(self, u: int, v: int) -> np.ndarray:
        """Signed safe depths at the centres of cell (u, v)'s ``_FINE`` x ``_FINE``
        sub-cells (negative outside the safe region), as float32."""
        f = (np.arange(_FINE) + 0.5) / _FINE
        fu, fv = np.meshgrid(f, f, indexing="ij")
        xy = self._cell_origin + (np.stack([fu.ravel(), fv.ravel()], axis=1) + (u, v)) * self._cell_size
        d = self._reach.depth(xy, cap=2.0 * float(self._cell_size.max()), where=np.ones(len(xy), dtype=bool),
                              signed=True)
        # Rounded towards zero (and to float32) in both signs: still bounds.
        return (np.sign(d) * np.maximum(0.0, np.abs(d) * (1.0 - 1e-6) - 1e-6 * self.radius)).astype(np.float32)

    def _reachable_parts(self, robots, p0, p1, phi, which) -> np.ndarray | None:
        """Per capsule, its part reachable within the area, or None where that is all
        of it or it is not one of ``which`` (object array; None when no capsule is
        cut): the components of ``capsule & area`` that meet the segment, computed only
        for the capsules :meth:`_unsafe` cannot clear."""
        if not which.any():
            return None
        sel = which.nonzero()[0]
        if sel.size == len(which):
            unsafe = self._unsafe(robots, p0, p1)
        else:
            unsafe = self._unsafe(robots[sel], p0[sel], p1[sel])
        if unsafe is None:
            return None
        test = sel[unsafe]
        self.reach_tests += int(test.size)
        out = np.full(len(p0), None, dtype=object)
        caps = capsules(p0[test], p1[test], phi[test], self.radii[robots[test]] if self._mixed else self.radius,
                        self.quad_segs)
        for j, c in zip(test.tolist(), caps, strict=True):
            out[j] = self._reach.reachable(c, p0[j], p1[j], self._repairs)
        n_cut = sum(out[j] is not None for j in test.tolist())
        self.reach_cuts += n_cut
        return out if n_cut else None

    def _unite_part(self, part) -> float:
        """Unite ``part`` (a capsule cut at a wall) into every live tile it reaches, with
        GEOS; returns the coverable area gained."""
        if part.is_empty:
            return 0.0
        b = np.asarray(part.bounds, dtype=float).reshape(1, 4)
        tiles = self._pairs(b[:, 0:2], b[:, 2:4])[1]
        total = 0.0
        for t in tiles[self._tile_live[tiles]].tolist():
            g = self._geos_unite(t, part)
            self._tile_area[t] += g
            self._tile_version[t] += 1
            total += g
        return total

    def _commit_marks(self) -> None:
        if self._pending_marks is not None:
            cells, touched = self._pending_marks
            self._cell_touched[touched] = True
            self._cell_done[cells] = True
            self._pending_marks = None

    #: Unite with the compiled kernel (which gives up to GEOS where it cannot be exact);
    #: ``False`` unites every piece with GEOS (the same geometry to rounding), to measure
    #: what the kernel buys (``benchmarks/env_throughput.py``).
    compiled_union = True

    def _unite(self, s, e, d, tiles, coords, starts, stops, p_area, held, radius) -> np.ndarray:
        """Unite capsule ``j`` (``s[j] -> e[j]``, whole, of ``radius``) into tile ``tiles[j]``,
        in order; return the area each adds inside its tile.

        ``coords[starts[j]:stops[j]]`` is the capsule's piece (clipped to the tile), of
        area ``p_area[j]``, of which ``held[j]`` lay in the tile's region before this
        step. The compiled union (:func:`sweep_env.kernels.unite_pieces`) does them
        all, checked against that, in one call; the pieces it leaves (it gave up, or
        the store was full) are done here one by one, with GEOS where needed, and the
        tiles it grew past their limit are trimmed.
        """
        if not self.compiled_union:  # every piece to GEOS
            status, gain = np.full(len(tiles), GAVE_UP, dtype=np.int8), np.zeros(len(tiles))
        else:
            status, gain, _, _ = self._unite_pieces(s, e, d, tiles, coords, starts, stops, p_area, held,
                                                    self._tile_area, self._tile_version, radius)
        for j in np.flatnonzero((status == GAVE_UP) | (status == LEFT_TO_CALLER)).tolist():
            t = int(tiles[j])
            ok = False
            if status[j] == LEFT_TO_CALLER:
                # Not tried yet on the tile as it is now: the same kernel, for this piece
                # alone (its held area measured there, NaN), with room made in the store
                # when it lacked it. Its own tile bookkeeping is done here, below.
                one = slice(j, j + 1)
                args = (s[one], e[one], d[one], tiles[one], coords, starts[one], stops[one], p_area[one],
                        np.full(1, np.nan))
                st, g1, need_xy, need_rings = self._unite_pieces(*args, self._tile_area.copy(),
                                                                 self._tile_version.copy(), radius)
                if st[0] == LEFT_TO_CALLER:
                    self._rings.make_room(need_xy, need_rings)
                    st, g1, _, _ = self._unite_pieces(*args, self._tile_area.copy(), self._tile_version.copy(),
                                                      radius)
                if st[0] == NOTHING_TO_ADD:
                    continue
                ok = st[0] in (UNITED, UNITED_OVER_LIMIT)
                g = float(g1[0])
                if st[0] == UNITED_OVER_LIMIT:
                    g = self._trim(t) - self._tile_area[t]
            if not ok:
                g = self._geos_unite(t, capsules(s[j:j + 1], e[j:j + 1], d[j:j + 1], radius, self.quad_segs)[0])
            gain[j] = g
            self._tile_area[t] += g
            self._tile_version[t] += 1
        grown = np.flatnonzero(status == UNITED_OVER_LIMIT)
        for t in np.unique(tiles[grown]).tolist():
            # Trimming moves the area in the box by rounding only; credit it to the
            # tile's last piece, so the credited areas still add up to the coverage.
            g = self._trim(t) - self._tile_area[t]
            gain[grown[tiles[grown] == t][-1]] += g
            self._tile_area[t] += g
            self._tile_version[t] += 1
        return gain

    def _unite_pieces(self, s, e, d, tiles, coords, starts, stops, p_area, held, w_area, w_ver, radius):
        """:func:`sweep_env.kernels.unite_pieces` of capsules of ``radius`` on this coverage's
        rings (their counts updated), with the tiles' areas and versions ``w_area``, ``w_ver``
        (updated in place); returns the statuses, gains and the room the last piece left lacked."""
        rings = self._rings
        wait_for_union()  # a helper process compiling the kernel into the cache (the first time only)
        status, gain, rings.n_xy, rings.n_rings, need_xy, need_rings = unite_pieces(
            s, e, d, tiles, coords, starts, stops, p_area, held, radius, _arc_offsets(self.quad_segs),
            self._tile_box, self._vertex_limit, _GAIN_TOL, self._union_eps, *rings.arrays(), rings.n_xy,
            rings.n_rings, w_area, w_ver, self._geom_stale,
        )
        return status, gain, need_xy, need_rings

    def _geometry(self, t: int):
        """Tile ``t``'s region as a shapely geometry (rebuilt from its rings when stale)."""
        if self._geom_stale[t]:
            self._swept_tiles[t] = self._rings.geometry(t)
            self._geom_stale[t] = False
        return self._swept_tiles[t]

    def _geos_unite(self, t: int, capsule) -> float:
        """Unite ``capsule`` into tile ``t`` with GEOS (trimmed by :meth:`_trim` when it
        has grown). Returns the area gained inside the tile."""
        w0 = self._geometry(t)
        try:
            w = shapely.union(w0, capsule)
        except shapely.errors.GEOSException:
            # Near-degenerate noding: repair the input and retry (counted).
            _count(self._repairs, "union_retried_on_make_valid")
            w = shapely.union(shapely.make_valid(w0), shapely.make_valid(capsule))
        self._swept_tiles[t] = w
        self._geom_stale[t] = False
        self._rings.set(np.array([t]), np.array([w], dtype=object))
        if shapely.get_num_coordinates(w) > self._vertex_limit[t]:
            return self._trim(t) - self._tile_area[t]
        return float(region_in_box(t, self._tile_box[t], *self._rings.arrays())) - self._tile_area[t]

    def _trim(self, t: int) -> float:
        """Trim tile ``t``'s geometry to its box and drop collinear vertices (GEOS);
        returns its area in the box."""
        w = _clip(self._geometry(t), self._tile_box[t], self._repairs)
        w = shapely.simplify(w, self._simplify_tol, preserve_topology=False)
        if not shapely.is_valid(w):
            _count(self._repairs, "trim_made_valid")
            w = shapely.make_valid(w)
        self._vertex_limit[t] = max(_SIMPLIFY_MIN, int(_SIMPLIFY_GROWTH * shapely.get_num_coordinates(w)))
        self._swept_tiles[t] = w
        self._geom_stale[t] = False
        self._rings.set(np.array([t]), np.array([w], dtype=object))
        return float(region_in_box(t, self._tile_box[t], *self._rings.arrays()))

    # ------------------------------------------------------ per-robot sets
    def _record(self, robots, starts, ends, directions, reach, tested) -> None:
        m = len(robots)
        if self._n_logged + m > len(self._capsule_log):
            self._fold()
        rows = self._capsule_log[self._n_logged:self._n_logged + m]
        rows[:, 0] = robots
        rows[:, 1:3] = starts
        rows[:, 3:5] = ends
        rows[:, 5] = directions
        rows[:, 6] = np.where(tested, _NOT_CUT, _UNTESTED)
        if reach is not None:
            for j in np.flatnonzero([g is not None for g in reach]).tolist():
                rows[j, 6] = _CUT
                self._logged_cuts[self._n_logged + j] = reach[j]
        self._n_logged += m

    def _fold(self) -> None:
        """Unite the recorded motion into the per-robot tiled sets, empty the record."""
        n_log = self._n_logged
        if not n_log:
            return
        self._n_logged = 0
        cuts, self._logged_cuts = self._logged_cuts, {}
        rows = self._capsule_log[:n_log]
        untested = np.flatnonzero(rows[:, 6] == _UNTESTED)
        if untested.size:
            # Capsules that added nothing to the team were not tested for reaching
            # through a wall: test them now, in one exact query.
            p0, p1 = rows[untested, 1:3], rows[untested, 3:5]
            unsafe = untested[self._reach.unsafe(p0, p1)]
            rows[untested, 6] = _NOT_CUT
            if unsafe.size:
                self.reach_tests += int(unsafe.size)
                rad = self.radii[rows[unsafe, 0].astype(np.int64)] if self._mixed else self.radius
                caps = capsules(rows[unsafe, 1:3], rows[unsafe, 3:5], rows[unsafe, 5], rad, self.quad_segs)
                for j, c in zip(unsafe.tolist(), caps, strict=True):
                    g = self._reach.reachable(c, rows[j, 1:3], rows[j, 3:5], self._repairs)
                    if g is not None:
                        rows[j, 6] = _CUT
                        cuts[j] = g
        self._fold_rows(rows, [cuts[j] for j in sorted(cuts)])

    def _fold_rows(self, rows: np.ndarray, cuts: list) -> None:
        """Fold the capsule records ``rows`` (robot, start xy, end xy, direction, cut),
        ``cuts`` the reachable parts of the rows cut at a wall, in order.

        Each robot's recorded capsules form a run (one polyline; a robot standing
        still records nothing, so the run goes on where it moves again), swept as one
        GEOS buffer (round caps and joins, ``quad_segs`` pinned) and united into each
        per-robot tile it reaches: one buffer per robot and one union per (robot,
        tile) per fold, instead of one union per capsule. That is the robot's swept
        set, walls ignored. A robot that ever had a capsule cut at a wall also keeps
        what it reached within the area: the runs of its capsules not cut, and the
        cut capsules' reachable parts.
        """
        robots = rows[:, 0].astype(np.int64)
        cut = rows[:, 6] == _CUT
        if cut.any():
            # First cut for a robot: what it reached so far is all it swept.
            first = np.unique(robots[cut])
            first = first[~self._robot_reach_split[first]]
            self._robot_reach[first] = self._robot_swept[first]
            self._robot_reach_split[first] = True
        movers, swept = self._swept_runs(rows)
        self._unite_robot_tiles(self._robot_swept, movers, swept)
        split = self._robot_reach_split[robots]
        if not split.any():
            return
        # What the split robots reached: their capsules not cut, swept as runs, and the
        # reachable parts of their cut ones.
        whole = split & ~cut
        reached = {}
        if whole.any():
            for i, g in zip(*self._swept_runs(rows[whole]), strict=True):
                reached[int(i)] = [g]
        for i, g in zip(robots[cut].tolist(), cuts, strict=True):
            reached.setdefault(i, []).append(g)
        owners = np.array(sorted(reached), dtype=np.int64)
        geoms = np.array([shapely.union_all(reached[i]) for i in owners.tolist()], dtype=object)
        self._unite_robot_tiles(self._robot_reach, owners, geoms)

    def _swept_runs(self, rows: np.ndarray):
        """The robots of capsule records ``rows`` and, per robot, the buffer of its runs."""
        robots = rows[:, 0].astype(np.int64)
        order = np.argsort(robots, kind="stable")  # robot by robot, in time order
        rob = robots[order]
        p0 = rows[order, 1:3]
        p1 = rows[order, 3:5]
        brk = np.ones(len(rob), dtype=bool)
        brk[1:] = (rob[1:] != rob[:-1]) | np.any(p0[1:] != p1[:-1], axis=1)
        run = np.cumsum(brk) - 1
        # The points of a run: the start of its first capsule, then every end point;
        # a point equal to the one before (a robot standing still) is dropped.
        first = np.flatnonzero(brk)
        pts = np.insert(p1, first, p0[brk], axis=0)
        pid = np.insert(run, first, run[brk])
        keep = np.ones(len(pts), dtype=bool)
        keep[1:] = (pid[1:] != pid[:-1]) | np.any(pts[1:] != pts[:-1], axis=1)
        pts, pid = pts[keep], pid[keep]
        n_pts = np.bincount(pid, minlength=run[-1] + 1)
        run_robot = rob[brk]
        geoms = np.empty(len(n_pts), dtype=object)
        line = n_pts >= 2
        if line.any():
            on_line = line[pid]
            geoms[line] = shapely.linestrings(pts[on_line], indices=np.cumsum(line)[pid[on_line]] - 1)
        if (~line).any():
            geoms[~line] = shapely.points(pts[~line[pid]])
        # One swept geometry per robot: the buffer of all its runs.
        movers = np.unique(run_robot)
        swept = shapely.buffer(
            shapely.geometrycollections(geoms, indices=np.searchsorted(movers, run_robot)),
            self.radii[movers] if self._mixed else self.radius, quad_segs=self.quad_segs,
        )
        return movers, swept

    def _unite_robot_tiles(self, sets: np.ndarray, owners: np.ndarray, geoms: np.ndarray) -> None:
        """Unite ``geoms[j]``, clipped to the per-robot tiles it reaches, into robot
        ``owners[j]``'s tiles of ``sets`` (shape (n_robots, tiles))."""
        rgrid = self._robot_grid
        b = shapely.bounds(geoms)
        pc, pt, _ = rgrid.pairs(b[:, 0:2], b[:, 2:4])
        elo, ehi = rgrid.elo[pt], rgrid.ehi[pt]
        inside = np.all((b[pc, 0:2] >= elo) & (b[pc, 2:4] <= ehi), axis=1)
        pieces = geoms[pc]
        for j in np.flatnonzero(~inside):
            pieces[j] = _clip(pieces[j], (elo[j, 0], elo[j, 1], ehi[j, 0], ehi[j, 1]), self._repairs)
        ok = ~shapely.is_empty(pieces)
        key = owners[pc[ok]] * rgrid.n + pt[ok]
        flat = sets.reshape(-1)
        flat[key] = shapely.union(flat[key], pieces[ok])
        self._robot_dirty.reshape(-1)[key] = True
        self._multi_dirty[np.unique(key % rgrid.n)] = True

    def _refresh_robot_sets(self) -> None:
        if not self.robot_sets:
            raise ValueError(
                "this coverage keeps no per-robot swept sets: construct it with robot_sets=True "
                "for robot_swept_areas() and overlap_area()"
            )
        self._fold()
        dirty = self._robot_dirty
        if not dirty.any():
            return
        i, t = np.nonzero(dirty)
        g = self._robot_swept[i, t]
        self._robot_swept_area[i, t] = shapely.area(g)
        # The coverable part of what the robot reached within the area.
        split = self._robot_reach_split[i]
        if split.any():
            g = g.copy()
            g[split] = self._robot_reach[i[split], t[split]]
        plain = self._robot_tile_plain[t]
        cov = g.copy()
        if (~plain).any():
            cov[~plain] = shapely.intersection(g[~plain], self._robot_tile_coverable[t[~plain]])
        self._robot_cov[i, t] = cov
        self._robot_cov_area[i, t] = shapely.area(cov)
        dirty[:] = False

    def robot_swept_areas(self) -> np.ndarray:
        """Coverable area swept by each robot (what its disc reached within the area),
        shape (n_robots,)."""
        self._refresh_robot_sets()
        return self._robot_cov_area.sum(axis=1)

    def robot_swept_areas_unclipped(self) -> np.ndarray:
        """Area of each robot's swept set (its capsules' union, walls ignored), shape (n_robots,)."""
        self._refresh_robot_sets()
        return self._robot_swept_area.sum(axis=1)

    def overlap_area(self) -> float:
        """Coverable area swept by two robots or more (from the per-robot sets)."""
        self._refresh_overlap()
        return float(self._multi_area.sum())

    def robot_union_area(self) -> float:
        """Coverable area of the union of the per-robot sets: the team's swept area as
        the per-robot sets see it (trajectory buffers; it agrees with
        :attr:`covered_area`, from the per-step capsules, up to polygonisation)."""
        self._refresh_overlap()
        return float(self._union_area.sum())

    def robot_swept_geometry(self, robot: int, *, coverable_only: bool = True):
        """Robot ``robot``'s own swept set as one geometry: by default its coverable part
        that the robot reached within the area (the part of :meth:`robot_swept_areas`),
        else the whole set, walls ignored (the part of :meth:`robot_swept_areas_unclipped`)."""
        if int(robot) != robot or not 0 <= robot < self.n_robots:
            raise ValueError(f"robot must be an index in [0, {self.n_robots}), got {robot!r}")
        self._refresh_robot_sets()
        parts = self._robot_cov[int(robot)] if coverable_only else self._robot_swept[int(robot)]
        return shapely.union_all(parts)

    def _refresh_overlap(self) -> None:
        self._refresh_robot_sets()
        for t in np.flatnonzero(self._multi_dirty):
            live = self._robot_cov_area[:, t] > 0
            sets = self._robot_cov[live, t]
            multi = union = 0.0
            if len(sets) == 1:
                union = float(self._robot_cov_area[live, t][0])
            elif len(sets) > 1:
                acc = sets[0]
                pairs = []
                for g in sets[1:]:
                    pairs.append(shapely.intersection(g, acc))
                    acc = shapely.union(acc, g)
                multi = float(shapely.union_all(pairs).area)
                union = float(acc.area)
            self._multi_area[t] = multi
            self._union_area[t] = union
        self._multi_dirty[:] = False

    # ---------------------------------------------------------------- queries
    def _tile_of(self, xy: np.ndarray) -> np.ndarray:
        ij = np.floor((xy - self.origin) / self.tile).astype(int)
        inside = (ij[:, 0] >= 0) & (ij[:, 0] < self.nx) & (ij[:, 1] >= 0) & (ij[:, 1] < self.ny)
        return np.where(inside, ij[:, 0] * self.ny + ij[:, 1], -1)

    def _done_in(self, xy: np.ndarray, tt: np.ndarray) -> np.ndarray:
        """``done`` for points ``xy`` known to lie in tiles ``tt`` (all >= 0)."""
        return points_inside(np.ascontiguousarray(xy, dtype=float), np.asarray(tt, dtype=np.int64),
                             *self._rings.arrays())

    def done(self, xy) -> np.ndarray:
        """Points already swept by the team *or* never coverable (``True``), shape (n,).

        Points outside the area's bounding box count as done.

        Examples
        --------
        >>> import numpy as np
        >>> from shapely.geometry import box
        >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
        >>> cov.done(np.array([[50.0, 50.0], [1.0, 1.0], [-5.0, 50.0]])).tolist()
        [False, True, True]
        """
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        t = self._tile_of(xy)
        out = np.ones(len(xy), dtype=bool)
        ok = t >= 0
        if ok.all():
            return self._done_in(xy, t)
        if ok.any():
            out[ok] = self._done_in(xy[ok], t[ok])
        return out

    def sample(self, xy) -> np.ndarray:
        """Coverage samples at points: 0 coverable and not yet swept, 1 swept or never
        coverable, -1 outside the area; float array of shape (n,).

        Examples
        --------
        >>> import numpy as np
        >>> from shapely.geometry import box
        >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
        >>> cov.sample(np.array([[50.0, 50.0], [1.0, 1.0], [-5.0, 50.0]])).tolist()
        [0.0, 1.0, -1.0]
        """
        xy = np.ascontiguousarray(xy, dtype=float).reshape(-1, 2)
        return sample_values(
            xy, self._cell_origin, self._cell_size, self._cells_x, self._cells_y, self._cell_out_area,
            self._cell_in_area, self._cell_done, self._cell_clean, self._cell_touched, self._cell_tile, self._untracked,
            self._area_rings.arrays(), self._rings.arrays(),
        )

    def covered(self, xy) -> np.ndarray:
        """Points of the coverable region swept by the team (``True``), shape (n,).

        Examples
        --------
        >>> import numpy as np
        >>> from shapely.geometry import box
        >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
        >>> cov.covered(np.array([[50.0, 50.0]])).tolist()
        [False]
        """
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        cov = shapely.intersects_xy(self.coverable, xy[:, 0], xy[:, 1])
        return self.done(xy) & cov

    def swept_geometry(self):
        """The team's swept coverable region as one shapely geometry (for plots and checks)."""
        live = np.flatnonzero(self._tile_live)
        w = np.array([self._geometry(t) for t in live.tolist()], dtype=object)
        r = self._tile_box[live]
        w = np.array([_clip(g, b, self._repairs) for g, b in zip(w, r, strict=True)], dtype=object)
        return shapely.union_all(shapely.difference(w, self._tile_static[live]))
