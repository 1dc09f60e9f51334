"""Direction-parallel (boustrophedon) sweeping, the comparison planner of the paper's Fig. 6.

The planner lays parallel sweep lines across the free space, groups them into
boustrophedon cells, drives each cell in a zigzag, adds one pass along every
ring of the C-space boundary (a headland that covers corners and curved walls),
orders the cells and rings into one open tour, and cuts that tour among the
robots with the same min-max split as :func:`planners.plan_sweep`.

Why it covers everything coverable: a point of the coverable area that lies
outside the free space, or within r of its boundary, is swept by the boundary
pass. Any other free point x lies at least r inside the free space's extent
across the sweep direction, and the levels (at most 2r apart, the first and
last at most 2r inside that extent) put one within r of it; the segment from x
straight across to that level either stays in the free space, so x is within r
of a sweep line, or meets the boundary within r of x.

Rings are entered where they cost least, preferably at the end of a sweep
segment that lies on them (the loop then adds no move at all).

Every connecting move (within a cell, between cells, to a ring) is a shortest
path of :class:`planners.visibility.FreeSpaceRouter`, so none crosses an
obstacle.

Examples
--------
>>> from shapely.geometry import box
>>> plan = plan_boustrophedon(box(0, 0, 120, 80), 2, 10.0, angle=0)
>>> len(plan.paths), plan.diagnostics["n_cells"]
(2, 1)
>>> drive = [c - w for c, w in zip(plan.costs, plan.wait_times)]  # the cut; waits keep bodies apart
>>> bool(max(drive) <= plan.tour_length / 2 + 1e-9)
True
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from shapely.ops import substring

from areas import QUAD_SEGS, area_bound, coverable_region, free_parts, validate_area
from areas.checks import check_bool, check_number
from areas.frame import LocalFrame
from planners.conflicts import resolve_conflicts
from planners.frame import enter_in_map_terms, plan_to_map
from planners.inputs import (
    MAX_AREA_RATIO,
    check_per_robot,
    check_robots,
    check_starts,
    check_team_speeds,
    check_work,
    validate_inputs,
)
from planners.plan import PathPiece, Plan, Tour
from planners.repairs import Repairs
from planners.split import robot_path, split_tour
from planners.starts import body_radius, check_clearance
from planners.visibility import FreeSpaceRouter

__all__ = ["plan_boustrophedon", "sweep_segments", "boustrophedon_cells"]

#: Sweep directions tried when none is given (degrees), besides the area's longest edge.
DEFAULT_ANGLES = (0.0, 45.0, 90.0, 135.0)
#: Ring entry points: about one per this many radii of ring length, within bounds.
_RING_STEP_RADII = 6.0
_RING_POINTS = (4, 32)
#: First cells tried by the greedy cell order (all when there are fewer).
_ORDER_STARTS = 64


# ---------------------------------------------------------------------------
# input checks
# ---------------------------------------------------------------------------


def _check_spacing(spacing, r: float) -> float:
    if spacing is None:
        return 2.0 * r
    s = check_number(spacing, "spacing (map units, or None)")
    if s > 2.0 * r * (1 + 1e-12):
        raise ValueError(
            f"spacing must be > 0 and <= 2 * radius = {2 * r:g} (wider lines leave strips "
            f"unswept), got {spacing!r}"
        )
    return min(s, 2.0 * r)


def _check_angle(angle):
    if angle is None:
        return None
    a = check_number(angle, "angle (degrees, or None to try several)", positive=False)
    return [a % 180.0]


def _check_starts(area, r: float, starts, k: int, clearance: float, router: FreeSpaceRouter,
                  frame: LocalFrame | None = None):
    """The starts and their entries into the free space (:mod:`planners.starts`), or (None, None)."""
    st = check_starts(starts, k)
    if st is None:
        return None, None
    return st, enter_in_map_terms(area, r, st, router, frame or LocalFrame(), clearance=clearance)


def _check_connected(free, r: float):
    parts = free_parts(free)
    if len(parts) == 1:
        return parts[0]
    desc = "; ".join(
        f"part {i}: area {p.area:.6g}, e.g. point ({p.representative_point().x:.6g}, "
        f"{p.representative_point().y:.6g})"
        for i, p in enumerate(parts)
    )
    raise ValueError(
        f"the free space splits into {len(parts)} separate parts at radius {r:g} (a passage is "
        f"at most 2r = {2 * r:g} wide): {desc}. plan_boustrophedon sweeps one connected free "
        "space; use planners.plan_sweep, which distributes robots among the parts, or a "
        "smaller radius"
    )


# ---------------------------------------------------------------------------
# sweep lines and cells
# ---------------------------------------------------------------------------


def _rotation(angle_deg: float) -> np.ndarray:
    t = math.radians(angle_deg)
    c, s = math.cos(t), math.sin(t)
    # xy @ R rotates by -angle: the sweep direction becomes the x axis.
    return np.array([[c, -s], [s, c]])


def sweep_segments(free: Polygon, radius: float, spacing: float, angle: float) -> list[np.ndarray]:
    """Sweep segments of the free space along direction ``angle`` (degrees).

    Levels are spaced at most ``spacing`` apart, the first and last ``radius``
    inside the free space's extent across the direction (the boundary pass
    covers the rest).

    Returns
    -------
    list of ndarray
        One array per level, bottom to top across the direction, shape
        (m, 2, 2): its m segments as (start, end) points in world coordinates,
        ordered along the direction, each oriented along it.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> levels = sweep_segments(box(0, 0, 100, 50), 10.0, 20.0, 0.0)  # cover 10..40
    >>> [float(lv[:, :, 1].mean()) for lv in levels]
    [17.5, 32.5]
    """
    rot = _rotation(angle)
    f = shapely.transform(free, lambda xy: xy @ rot)
    minx, miny, maxx, maxy = f.bounds
    h = maxy - miny
    if h <= 2 * radius:
        return []
    n = max(1, math.ceil((h - 2 * radius) / spacing - 1e-9))
    ys = miny + radius + (h - 2 * radius) * (2 * np.arange(n) + 1) / (2 * n)
    pad = 1.0 + 0.01 * (maxx - minx)
    lines = shapely.linestrings(
        np.stack([np.c_[np.full(n, minx - pad), ys], np.c_[np.full(n, maxx + pad), ys]], axis=1)
    )
    cuts = shapely.intersection(lines, f)
    tiny = 1e-9 * max(maxx - minx, h, 1.0)
    back = rot.T  # inverse rotation
    out = []
    for y, g in zip(ys, cuts, strict=True):
        parts = [p for p in shapely.get_parts(g) if p.geom_type == "LineString" and p.length > tiny]
        xs = sorted(
            (min(c[0, 0], c[-1, 0]), max(c[0, 0], c[-1, 0]))
            for c in (np.asarray(p.coords) for p in parts)
        )
        merged: list[list[float]] = []
        for a, b in xs:  # pieces that touch (a level through a vertex) are one segment
            if merged and a <= merged[-1][1] + tiny:
                merged[-1][1] = max(merged[-1][1], b)
            else:
                merged.append([a, b])
        if not merged:
            continue
        seg = np.array([[[a, y], [b, y]] for a, b in merged])
        out.append(seg @ back)
    return out


def boustrophedon_cells(levels: list[np.ndarray], angle: float) -> list[np.ndarray]:
    """Group sweep segments into boustrophedon cells.

    Segments on neighbouring levels belong to one cell when each overlaps the
    other alone along the sweep direction (the cell neither splits nor merges
    there, the slice rule of the boustrophedon decomposition).

    Parameters
    ----------
    levels : list of ndarray (m, 2, 2)
        From :func:`sweep_segments`.
    angle : float
        The sweep direction they were made for (degrees).

    Returns
    -------
    list of ndarray (m, 2, 2)
        The cells' segments, bottom to top.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> u = box(0, 0, 100, 100).difference(box(30, 45, 70, 200))  # a U: two arms
    >>> cells = boustrophedon_cells(sweep_segments(u, 5.0, 10.0, 0.0), 0.0)
    >>> sorted(len(c) for c in cells)  # the base, then each arm
    [4, 5, 5]
    """
    rot = _rotation(angle)
    # Along-direction extents of each segment in the rotated frame.
    ext = [np.sort((lv @ rot)[:, :, 0], axis=1) for lv in levels]
    cell_of = [np.full(len(e), -1) for e in ext]
    cells: list[list[np.ndarray]] = []
    for i, e in enumerate(ext):
        if i > 0:
            p = ext[i - 1]
            lo = np.maximum(p[:, None, 0], e[None, :, 0])
            ov = np.minimum(p[:, None, 1], e[None, :, 1]) - lo > 0
            down = ov.sum(axis=1)
            up = ov.sum(axis=0)
            for a, b in zip(*np.nonzero(ov), strict=True):
                if down[a] == 1 and up[b] == 1:
                    cell_of[i][b] = cell_of[i - 1][a]
        for b in range(len(e)):
            if cell_of[i][b] < 0:
                cell_of[i][b] = len(cells)
                cells.append([])
            cells[cell_of[i][b]].append(levels[i][b])
    return [np.array(c) for c in cells]


# ---------------------------------------------------------------------------
# the tour
# ---------------------------------------------------------------------------


class _Chunks:
    """Accumulates polylines with one sweeping flag and edge id each into a Tour."""

    def __init__(self, tiny: float):
        self.coords: list[np.ndarray] = []
        self.sweep: list[np.ndarray] = []
        self.edges: list[np.ndarray] = []
        self.tiny = tiny
        self.last = None

    def add(self, pts, sweeping: bool, edge: int):
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        if len(pts) == 0:
            return
        if self.last is not None:
            if np.hypot(*(pts[0] - self.last)) <= self.tiny:
                pts = np.vstack([self.last, pts[1:]])
            else:  # a hair's gap (a snapped end point): bridge it as a move
                pts = np.vstack([self.last, pts])
                self.sweep.append(np.array([False]))
                self.edges.append(np.array([-1]))
                self.coords.append(pts[1:2])
                pts = pts[1:]
        seg = len(pts) - 1
        if self.last is None:
            self.coords.append(pts)
        else:
            self.coords.append(pts[1:])
        self.sweep.append(np.full(seg, sweeping))
        self.edges.append(np.full(seg, edge))
        self.last = pts[-1]

    def tour(self) -> Tour:
        c = np.concatenate(self.coords)
        return Tour(c, np.concatenate(self.sweep), np.concatenate(self.edges))


class _Variant(NamedTuple):
    """One way to drive a cell: its entry and exit corners, the length of its inner connections,
    the order of its segments and the side the first one starts at."""

    entry: int
    exit: int
    cost: float
    order: list
    side: int


class _Item(NamedTuple):
    """A piece of the tour: a sweep segment (``data`` its points) or a ring loop (``data`` is
    (ring index, arc length of the entry)), entered at ``entry`` and left at ``exit``."""

    kind: str
    data: object
    entry: np.ndarray
    exit: np.ndarray


def _cell_variants(cell: np.ndarray, conn_len) -> list[_Variant]:
    """The four ways to drive a cell.

    Entry and exit are corner numbers.

    Corners are numbered 0, 1 (first segment's start and finish ends) and 2, 3
    (last segment's). ``conn_len[j][side]`` is the connection length between
    segments j and j+1 at side 0 (their start ends) or side 1 (their finish ends).
    """
    m = len(cell)
    out = []
    for up in (True, False):
        order = list(range(m)) if up else list(range(m - 1, -1, -1))
        for side in (0, 1):
            cost = 0.0
            s = side
            for t in range(m - 1):
                j = min(order[t], order[t + 1])
                s = 1 - s  # a segment driven from side s ends at the other, where the next starts
                cost += conn_len[j][s]
            last_end = 1 - s
            entry = side if up else 2 + side
            exit_ = 2 + last_end if up else last_end
            out.append(_Variant(entry, exit_, cost, order, side))
    return out


def _ring_points(ring: LineString, radius: float) -> np.ndarray:
    lo, hi = _RING_POINTS
    n = int(np.clip(math.ceil(ring.length / (_RING_STEP_RADII * radius)), lo, hi))
    return np.linspace(0.0, ring.length, n, endpoint=False)


def _cell_connections(cells, router: FreeSpaceRouter) -> list[list[tuple]]:
    """Per cell, per pair of neighbouring segments j, j+1: the shortest paths joining their
    start ends (side 0) and their finish ends (side 1)."""
    return [[tuple(router.path(cell[j, s], cell[j + 1, s]) for s in (0, 1)) for j in range(len(cell) - 1)]
            for cell in cells]


def _cells_in_order(cells, conn, variants, order, dist):
    """The sweep segments of the ordered cells with the moves between them.

    Returns ``(items, moves, lengths)``: ``moves[g]`` is the move into ``items[g]`` (None: to be
    routed), ``lengths[g]`` its length.
    """
    items, moves, lengths = [], [], []
    last_exit = None  # corner index where the previous cell was left
    for c, v in order:
        cell, var = cells[c], variants[c][v]
        if last_exit is not None:
            moves.append(None)
            lengths.append(float(dist[last_exit, 4 * c + var.entry]))
        s = var.side
        for t, j in enumerate(var.order):
            seg = cell[j] if s == 0 else cell[j][::-1]
            if t > 0:
                move = conn[c][min(j, var.order[t - 1])][s]  # at the side where both meet
                if var.order[t - 1] > j:  # stored from the lower segment to the upper
                    move = LineString(np.asarray(move.coords)[::-1])
                moves.append(move)
                lengths.append(move.length)
            items.append(_Item("seg", seg, seg[0], seg[-1]))
            s = 1 - s
        last_exit = 4 * c + var.exit
    if items:
        moves.insert(0, None)
        lengths.insert(0, 0.0)
    return items, moves, lengths


def _add_rings(items, moves, lengths, rings, router: FreeSpaceRouter, radius: float):
    """Rings go where they cost least: at a sweep segment's end lying on the ring they cost
    nothing, else at one of a few points spread along it."""
    ends = np.array([p for it in items for p in (it.entry, it.exit)]).reshape(-1, 2)
    tiny = 1e-9 * router.size
    for ri in sorted(range(len(rings)), key=lambda i: -rings[i].length):
        ring = rings[ri]
        at = _ring_points(ring, radius)
        if len(ends):
            on = ends[shapely.distance(ring, shapely.points(ends)) <= 1e3 * tiny]
            at = np.concatenate([at, shapely.line_locate_point(ring, shapely.points(on))])
        xy = shapely.get_coordinates(shapely.line_interpolate_point(ring, at))
        items, moves, lengths = _insert_ring(items, moves, lengths, ri, xy, at, router)
    return items, moves, lengths


def _drive(items, moves, rings, router: FreeSpaceRouter) -> Tour:
    """The items and the moves between them as one tour (moves not yet routed are routed now)."""
    chunks = _Chunks(1e-9 * router.size)
    prev_exit = None
    for edge, (it, move) in enumerate(zip(items, moves, strict=True)):
        if prev_exit is not None:
            if move is None:
                move = router.path(prev_exit, it.entry)
            chunks.add(np.asarray(move.coords), False, -1)
        if it.kind == "seg":
            chunks.add(it.data, True, edge)
            prev_exit = it.exit
        else:
            ri, d0 = it.data
            loop = _ring_from(rings[ri], d0)
            chunks.add(loop, True, edge)
            prev_exit = loop[-1]
    return chunks.tour()


def _build_tour(
    free: Polygon, router: FreeSpaceRouter, radius: float, spacing: float, angle: float
):
    """One open tour for sweep direction ``angle``: cells, rings and connections."""
    levels = sweep_segments(free, radius, spacing, angle)
    cells = boustrophedon_cells(levels, angle)
    conn = _cell_connections(cells, router)
    variants = [
        _cell_variants(cell, [(p0.length, p1.length) for p0, p1 in cp])
        for cell, cp in zip(cells, conn, strict=True)
    ]
    # Cells are ordered on shortest-path distances between their corners.
    n_c = len(cells)
    corner_xy = np.array([c[i, j] for c in cells for i, j in ((0, 0), (0, 1), (-1, 0), (-1, 1))])
    corner_xy = corner_xy.reshape(-1, 2)
    dist = router.distances(corner_xy, corner_xy) if n_c else np.zeros((0, 0))
    order = _order_cells(variants, dist, n_c)
    items, moves, lengths = _cells_in_order(cells, conn, variants, order, dist)
    rings = [free.exterior, *free.interiors]
    items, moves, _ = _add_rings(items, moves, lengths, rings, router, radius)
    info = {
        "n_levels": len(levels),
        "n_segments": int(sum(len(lv) for lv in levels)),
        "n_cells": n_c,
    }
    return _drive(items, moves, rings, router), info


def _ring_from(ring, d0: float) -> np.ndarray:
    """The closed ring as a polyline starting and ending at arc length d0."""
    L = ring.length
    if d0 <= 0 or d0 >= L:
        return np.asarray(ring.coords)
    a = np.asarray(substring(ring, d0, L).coords)
    b = np.asarray(substring(ring, 0.0, d0).coords)
    return np.vstack([a, b[1:]])


def _order_cells(variants, dist: np.ndarray, n_c: int):
    """Greedy nearest-entry order of the cells, best over the first cell and variant tried."""
    if n_c == 0:
        return []
    entry = np.array([[4 * c + variants[c][v].entry for v in range(4)] for c in range(n_c)])  # (C, 4)
    exit_ = np.array([[4 * c + variants[c][v].exit for v in range(4)] for c in range(n_c)])
    inner = np.array([[variants[c][v].cost for v in range(4)] for c in range(n_c)])
    starts = [(c, v) for c in range(n_c) for v in range(4)]
    if len(starts) > _ORDER_STARTS:  # spread the first cells over the whole list
        pick = np.linspace(0, len(starts) - 1, _ORDER_STARTS).round().astype(int)
        starts = [starts[i] for i in pick]
    best = None
    for c0, v0 in starts:
        seq = [(c0, v0)]
        done = np.zeros(n_c, bool)
        done[c0] = True
        total = inner[c0, v0]
        cur = exit_[c0, v0]
        for _ in range(n_c - 1):
            cost = dist[cur][entry] + inner  # (C, 4)
            cost[done] = np.inf
            c, v = np.unravel_index(np.argmin(cost), cost.shape)
            total += cost[c, v]
            seq.append((int(c), int(v)))
            done[c] = True
            cur = exit_[c, v]
            if best is not None and total >= best[0]:
                break
        else:
            if best is None or total < best[0]:
                best = (total, seq)
    return best[1]


def _insert_ring(items, moves, lengths, ri: int, cand: np.ndarray, at: np.ndarray,
                 router: FreeSpaceRouter, *, shortlist=6):
    """Insert ring ``ri`` at its cheapest gap and entry point (the loop returns to it).

    ``cand`` are the entry candidates, at arc lengths ``at`` along the ring.
    Every (gap, entry point) is priced with straight-line distances first, a
    lower bound; the ``shortlist`` cheapest are priced again with shortest
    paths, and the best of those is taken.
    """
    if not items:
        return [_Item("ring", (ri, float(at[0])), cand[0], cand[0])], [None], [0.0]
    exits = np.array([it.exit for it in items])
    entries = np.array([it.entry for it in items])
    n = len(items)

    def euclid(a, b):
        return np.hypot(a[..., 0] - b[..., 0], a[..., 1] - b[..., 1])

    # gap g sits before items[g]; g = n is after the last item
    cost = np.zeros((n + 1, len(cand)))
    cost[0] = euclid(cand, entries[0][None, :])
    cost[n] = euclid(exits[-1][None, :], cand)
    if n > 1:
        cost[1:n] = (
            euclid(exits[:-1, None, :], cand[None, :, :])
            + euclid(cand[None, :, :], entries[1:, None, :])
            - np.asarray(lengths[1:])[:, None]
        )
    flat = np.argsort(cost, axis=None, kind="stable")[:shortlist]
    g_top, p_top = np.unravel_index(flat, cost.shape)
    pts = cand[p_top]
    d_in = np.zeros(len(flat))
    d_out = np.zeros(len(flat))
    has_in = g_top > 0
    has_out = g_top < n
    if has_in.any():
        d_in[has_in] = np.diag(router.distances(exits[g_top[has_in] - 1], pts[has_in]))
    if has_out.any():
        d_out[has_out] = np.diag(router.distances(pts[has_out], entries[g_top[has_out]]))
    old = np.array([lengths[g] if 0 < g < n else 0.0 for g in g_top])
    k = int(np.argmin(d_in + d_out - old))
    g, p = int(g_top[k]), int(p_top[k])
    ring_item = _Item("ring", (ri, float(at[p])), cand[p], cand[p])
    if g == n:
        return [*items, ring_item], [*moves, None], [*lengths, float(d_in[k])]
    first = 0.0 if g == 0 else float(d_in[k])
    return (
        [*items[:g], ring_item, *items[g:]],
        [*moves[:g], None, None, *moves[g + 1 :]],
        [*lengths[:g], first, float(d_out[k]), *lengths[g + 1 :]],
    )


def _candidate_angles(area: Polygon) -> list[float]:
    angles = list(DEFAULT_ANGLES)
    best, best_len = None, 0.0
    for ring in (area.exterior, *area.interiors):
        c = np.asarray(ring.coords)
        d = np.diff(c, axis=0)
        L = np.hypot(d[:, 0], d[:, 1])
        i = int(np.argmax(L))
        if L[i] > best_len:
            best_len = float(L[i])
            best = math.degrees(math.atan2(d[i, 1], d[i, 0])) % 180.0
    if best is not None and all(abs((best - a + 90) % 180 - 90) > 1e-6 for a in angles):
        angles.append(best)
    return angles


def _best_tour(free, router: FreeSpaceRouter, r: float, spacing: float, angles):
    """The shortest tour over the sweep directions ``angles`` (the first of equals wins).

    Returns ``(tour, info, angle, tried)``, ``tried`` mapping each angle to its tour length.
    """
    tried: dict[float, float] = {}
    best = None
    for a in angles:
        tour, info = _build_tour(free, router, r, spacing, a)
        tried[round(a, 9)] = tour.length
        if best is None or tour.length < best[0].length - 1e-9 * max(1.0, tour.length):
            best = (tour, info, a)
    return (*best, tried)


def _split_plan(tour: Tour, k: int, r: float, cm, starts, entries, router: FreeSpaceRouter, area,
                speeds=None, radii=None) -> Plan:
    """The min-max cut of the tour among k robots (by time with ``speeds``), as a Plan (diagnostics still to fill)."""
    approach = None if starts is None else entries.approach(router, np.arange(k))
    pieces = split_tour(tour, k, cost_model=cm, starts=starts, approach=approach, speeds=speeds)
    paths = [LineString()] * k
    on_tour = [None] * k
    L1, L2, th = [0.0] * k, [0.0] * k, [0.0] * k
    for p in pieces:
        paths[p.robot] = robot_path(tour, p)
        on_tour[p.robot] = None if p.idle else PathPiece(0, p.start, p.end)
        L1[p.robot], L2[p.robot], th[p.robot] = p.sweep_length, p.deadhead_length, p.turning
    return Plan(
        paths=paths,
        sweep_lengths=L1,
        deadhead_lengths=L2,
        turning=th,
        radius=r,
        cost_model=cm,
        tours=(tour,),
        starts=None if starts is None else [tuple(map(float, p)) for p in starts],
        pieces=tuple(on_tour),
        area=area,
        router=router,
        speeds=speeds,
        radii=radii,
    )


# ---------------------------------------------------------------------------
# public entry point
# ---------------------------------------------------------------------------


def _check_radii(radii, n_robots, radius):
    """The one radius the direction-parallel plan sweeps with (``radius``, or the value of equal ``radii``),
    and the radii to record."""
    if radii is None:
        return radius, None
    radii = check_per_robot(radii, check_robots(n_robots), "radii")
    if len(set(radii)) > 1:
        raise ValueError(f"plan_boustrophedon sweeps with one radius, got radii {radii}: its sweep lines suit one "
                         f"disc; plan robots of different sweep radii with plan_sweep(area, k, None, radii=...), "
                         f"which gives each radius its own region")
    if radius is not None and check_number(radius, "radius") != radii[0]:
        raise ValueError(f"radius = {radius!r} and radii = {radii}: with radii, give radius=None (or {radii[0]:g})")
    return radii[0], radii


def plan_boustrophedon(
    area,
    n_robots,
    radius,
    *,
    angle=None,
    spacing=None,
    starts=None,
    start_clearance=0.0,
    cost_model=None,
    speed=None,
    turn_rate=None,
    max_area_ratio=MAX_AREA_RATIO,
    avoid_conflicts=True,
    robot_radius=None,
    speeds=None,
    radii=None,
) -> Plan:
    """Plan direction-parallel sweeping for k robots (the paper's Fig. 6 comparison).

    Parameters
    ----------
    area : shapely.geometry.Polygon
        The work area; holes are obstacles.
    n_robots : int
        Number of robots k >= 1.
    radius : float
        Sweep radius r (the robot's disc), in map units.
    angle : float, optional
        Sweep-line direction in degrees, counter-clockwise from the x axis.
        Default: try 0, 45, 90, 135 and the direction of the area's longest
        edge, and keep the shortest tour.
    spacing : float, optional
        Largest distance between neighbouring sweep lines, ``0 < spacing <= 2r``
        (default 2r; the boundary pass covers what the line ends leave).
    starts : array_like, shape (k, 2), optional
        Robot start positions, anywhere inside the area at least
        ``start_clearance`` from every wall (see :mod:`planners.starts`); each
        robot's path then begins with its shortest approach to its piece (first
        into the free space, inside the body's free space).
    start_clearance : float
        The least distance from a start to a wall, in [0, r): the robot body's
        radius (default 0: anywhere strictly inside the area).
    cost_model : CostModel, optional
        How pieces are weighed when the tour is cut (default: length).
    speed, turn_rate : float, optional
        Shorthand for ``cost_model=CostModel.time(speed, turn_rate)``, as in
        :func:`planners.plan_sweep`.
    max_area_ratio : float
        The largest work area / r² (and area / spacing²) planned, as in
        :func:`planners.plan_sweep`.
    avoid_conflicts, robot_radius
        As in :func:`planners.plan_sweep`: waits that keep bodies of ``robot_radius``
        (default ``start_clearance``, else 0.6 r) apart (:func:`planners.conflicts.resolve_conflicts`).
    speeds : sequence of float, optional
        Each robot's speed, as in :func:`planners.plan_sweep`: the one tour is cut so that the
        largest *time* is least, and which robot takes which piece is searched too
        (:func:`planners.split.split_tour`); ``turn_rate`` may be given, ``speed`` not.
        ``plan.times`` gives each robot's planned time.
    radii : sequence of float, optional
        Each robot's sweep radius. Only equal radii are planned (``radius`` None or their
        value): the sweep lines of one spacing suit one disc, so robots of different sweep
        radii are refused with a pointer to ``plan_sweep(radii=...)``, which gives each its
        own region.

    Returns
    -------
    Plan
        ``paths`` (k LineStrings in driving order, empty for an idle robot),
        costs, sweep and deadhead lengths, the tour, and ``diagnostics``:
        ``planner``, ``angle``, ``angles_tried`` (angle -> T), ``spacing``,
        ``n_levels``, ``n_segments``, ``n_cells``, ``n_parts`` (1),
        ``coverable_area``, ``work_area``, ``uncovered_area``, ``coverage``,
        ``area_bound_tour`` ((coverable - pi r^2) / 2r), ``area_bound_makespan``
        ((coverable - k pi r^2) / 2rk), ``tour_over_bound``, ``router_nodes``
        and ``timings`` (seconds per step), the keys of plan_sweep where they
        mean the same.

    Raises
    ------
    TypeError, ValueError
        For bad input (see :func:`planners.inputs.validate_inputs`), a
        spacing above 2r, start positions the body does not fit at or that reach no
        part of the free space (the message names the robots), or a free
        space that falls into separate parts (the message lists them).

    Examples
    --------
    >>> from areas import builtin_map
    >>> plan = plan_boustrophedon(builtin_map("cross"), 3, 15.0)
    >>> bool(plan.diagnostics["coverage"] >= 0.999)
    True
    >>> bool(abs(sum(plan.costs) - sum(plan.wait_times) - sum(p.length for p in plan.paths)) < 1e-6)
    True
    >>> timed = plan_boustrophedon(builtin_map("cross"), 3, 15.0, speeds=[1.0, 1.0, 0.5], avoid_conflicts=False)
    >>> bool(max(timed.times) < max(c / v for c, v in zip(plan.costs, [1.0, 1.0, 0.5])))
    True
    """
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    radius, radii = _check_radii(radii, n_robots, radius)
    # a map far from the origin is planned in its local frame (areas.frame) and the plan shifted back
    given = validate_area(area)
    frame = LocalFrame.of(given)
    poly, k, r, free = validate_inputs(frame.to_local(given), n_robots, radius, max_area_ratio=max_area_ratio,
                                       frame=frame)
    s = _check_spacing(spacing, r)
    check_work(poly, s, "spacing", max_area_ratio)
    angles = _check_angle(angle)
    speeds, cm = check_team_speeds(speeds, k, cost_model, speed, turn_rate)
    clearance = check_clearance(start_clearance, r)
    check_bool(avoid_conflicts, "avoid_conflicts")
    if robot_radius is not None:
        check_number(robot_radius, "robot_radius", minimum=0.0)
    free = _check_connected(free, r)
    timings["validate"] = time.perf_counter() - t0

    t = time.perf_counter()
    router = FreeSpaceRouter(free)
    given_starts = check_starts(starts, k)
    st, entries = _check_starts(poly, r, None if given_starts is None else frame.points_to_local(given_starts), k,
                                clearance, router, frame)
    timings["router"] = time.perf_counter() - t

    t = time.perf_counter()
    tour, info, a_best, tried = _best_tour(free, router, r, s, _candidate_angles(poly) if angles is None else angles)
    timings["tour"] = time.perf_counter() - t

    t = time.perf_counter()
    plan = _split_plan(tour, k, r, cm, st, entries, router, poly, speeds, radii)
    timings["split"] = time.perf_counter() - t

    t = time.perf_counter()
    repairs = Repairs()
    cover = coverable_region(poly, r)
    uncovered = float(shapely.difference(cover, plan.swept_area(quad_segs=QUAD_SEGS, repairs=repairs)).area)
    timings["coverage"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t0
    bound = area_bound(cover.area, r, 1)
    plan.diagnostics.update(
        {
            "planner": "boustrophedon",
            "angle": a_best,
            "angles_tried": tried,
            "spacing": s,
            **info,
            "n_parts": 1,
            "coverable_area": float(cover.area),
            "work_area": float(poly.area),
            "uncovered_area": uncovered,
            "coverage": 1.0 - uncovered / cover.area if cover.area > 0 else 1.0,
            "area_bound_tour": bound,
            "area_bound_makespan": area_bound(cover.area, r, k),
            "tour_over_bound": tour.length / bound if bound > 0 else None,
            "router_nodes": len(router.nodes),
            "start_clearance": clearance,
            "repairs": repairs.as_dict(),
            "timings": timings,
        }
    )
    if avoid_conflicts and k > 1:
        t = time.perf_counter()
        plan = resolve_conflicts(plan, body_radius(robot_radius, clearance, r))
        timings["conflicts"] = time.perf_counter() - t
    return plan_to_map(plan, frame)


#: It refuses different sweep radii (see ``radii``): a mixed team's harness then plans it at the
#: smallest radius (:func:`baselines.planned.team_plan_options`).
plan_boustrophedon.mixed_radii = False
