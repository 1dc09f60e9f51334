"""replan: after robots fail, re-split the work that is left among the robots that can still work.

The work that is left is the unswept rest of the plan's tours, not the leftover
area as a polygon: each robot's stretch of its tour from where it got to on (the
failed robots' unfinished stretches and everyone else's), trimmed to its
sweeping segments. Deadhead parts of the old paths (approaches, links, repeated
passes at the ends of a piece) are not work. Per connected part of the free
space, two ways to share it are cut, and the one with the smaller makespan is
kept:

- *keep*: each survivor carries on with its own stretch, and the failed robots'
  stretches, in tour order joined by shortest links inside the free space, are
  cut among the survivors, each one's piece priced after its own stretch (its
  cost so far, then the way from its stretch's end) or before it (the way from
  where it stands to the piece and back to its own stretch: the survivor next
  behind a failed robot's stretch on the tour sweeps its tail first and then its
  own, without a drive round its own stretch), whichever reaches farther;
- *fresh*: all the stretches, in tour order joined the same way, form one
  leftover tour cut afresh among the survivors from where they stand.

Each is an exact min-max cut into contiguous pieces (:func:`_intervals`, up to
the cut's sampling and the approach prices): any survivor may take any piece,
and drives it from whichever of its two ends it reaches sooner, forwards or
backwards, so that a piece is swept from the survivor's side and the survivors
nearest to the work left take it. The costs of the paths it returns are exact.

Positions may be anywhere a robot's body fits (:mod:`planners.starts`): a
survivor off the free space first drives into it. The result is a
:class:`planners.Plan` like any other, with one tour per working robot (its new
path with the sweeping flags), so that a re-plan can itself be re-planned; an
empty path for each robot that no longer works (or gets nothing), and
``diagnostics["replan"]``: ``alive``, ``left_work`` (sweeping length left),
``unreached_work`` (sweeping length in parts of the free space no survivor can
reach: it stays unswept), ``blocked_work`` (sweeping length given up where it runs
through ``obstacles``, e.g. failed robots' bodies) and ``seconds``.

A team of different speeds (``plan.speeds``, from ``plan_sweep(..., speeds=)``) keeps them: each
survivor's pieces are priced at its own speed (:func:`planners.split.speed_models`), so that the cut
balances the survivors' times. A team of different sweep radii (``plan.radii``) is re-planned by
:func:`planners.replan_mixed.replan_mixed`: its robots' work lies in different free spaces, so the
ground the failed robots left is planned afresh at the survivors' radii.

A plan whose robots were kept apart (``diagnostics["conflicts"]``, see
:mod:`planners.conflicts`) gets a re-plan whose survivors are kept apart too, at the same body radius;
when the waits found leave as many conflicts as there were without them (a survivor's path ends on
another's: no wait frees that), the re-plan goes without them (``diagnostics["conflicts"]["dropped_wait_time"]``).

Examples
--------
>>> from shapely.geometry import box
>>> from planners import plan_sweep
>>> plan = plan_sweep(box(0, 0, 200, 100), 3, 10.0)
>>> half = [p.length / 2 for p in plan.paths]
>>> at = [p.interpolate(d).coords[0] for p, d in zip(plan.paths, half)]
>>> new = replan(plan, half, [0, 2], at)  # robot 1 failed half way
>>> new.paths[1].is_empty, new.diagnostics["replan"]["alive"]
(True, [0, 2])
>>> bool(new.makespan < plan.makespan)  # half the work is left, for two robots instead of three
True
"""

from __future__ import annotations

import dataclasses
import time
from bisect import bisect_right
from numbers import Integral
from typing import NamedTuple

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from areas import free_space
from areas.frame import LocalFrame

from .conflicts import resolve_conflicts
from .frame import enter_in_map_terms, plan_to_local, plan_to_map
from .inputs import check_late, check_points
from .plan import CostModel, PathPiece, Plan, Tour, turning_angles
from .split import speed_models
from .visibility import FreeSpaceRouter

__all__ = ["APPROACH_POINTS", "left_stretches", "leftover_tour", "replan"]

#: The cut prices a survivor's way to a point of the work left from exact distances to about
#: ``APPROACH_POINTS`` points evenly spaced along it, ``h = length / APPROACH_POINTS`` apart
#: (see _Prices: a price is then within h of the exact length). Each way to share the work is cut
#: twice, with these prices and with half as many samples (each price from the nearest one alone), and
#: the cut of the smaller exact makespan is kept: the cut is optimal for its prices, not for the exact
#: lengths, and neither sampling wins everywhere (on kurabayashi1996 and office, 1 or 2 failures at 25 or
#: 50 %, each was better in some of the 60 cases, by up to 17 %).
APPROACH_POINTS = 120
#: The interval cut (:func:`_intervals`) places its cuts at the chain's vertices and about this many
#: evenly spaced points of it.
INTERVAL_SAMPLES = 1000
_BISECTIONS = 40
_NEAREST_BLOCK = 128  # points per block of _Prices.nearest's dense comparison
_QUAD_SEGS = 16  # an obstacle's disc as a polygon in the free space
_BISECT_REL = 1e-4  # the cuts' balance, relative to the makespan (finer than the approach prices)


def _check_plan(plan) -> None:
    if not isinstance(plan, Plan):
        raise TypeError(f"plan must be a planners.Plan, got {type(plan).__name__}")
    if plan.radii is not None and len(set(plan.radii)) > 1:
        raise ValueError(
            f"replan cannot re-plan a team of different sweep radii (plan.radii = {plan.radii}): each robot's work "
            "lies in its own free space, and the leftover tour of one radius does not fit the others; plan the "
            "survivors again with plan_sweep(area, k, radii=[...]) (their radii), or give the team one radius"
        )
    if not plan.pieces or not isinstance(plan.area, Polygon):
        raise ValueError(
            "replan needs a plan that says where its paths lie on its tours and for which area (Plan.pieces, "
            "Plan.tours, Plan.area): use a plan from plan_sweep, plan_boustrophedon or replan"
        )


def _check_alive(alive, k: int) -> list[int]:
    try:
        items = list(alive)
    except TypeError:
        raise TypeError(f"alive must be a sequence of robot indices, got {type(alive).__name__}") from None
    for a in items:
        if isinstance(a, (bool, np.bool_)) or not isinstance(a, (Integral, np.integer)):
            raise TypeError(f"alive must hold robot indices (ints), got {a!r}")
    bad = sorted({int(a) for a in items if not 0 <= int(a) < k})
    if bad:
        raise ValueError(f"alive names unknown robots {bad}: the plan has robots 0 .. {k - 1}")
    out = sorted({int(a) for a in items})
    if len(out) != len(items):
        raise ValueError(f"alive names a robot more than once: {items}")
    if not out:
        raise ValueError("alive is empty: no robot survives to do the work that is left")
    return out


def _check_progress(progress, plan: Plan) -> np.ndarray:
    k = plan.n_robots
    try:
        arr = np.asarray(progress, dtype=float)
    except (TypeError, ValueError):
        raise TypeError("progress must be a sequence of numbers (arc lengths), one per robot") from None
    if arr.shape != (k,):
        raise ValueError(f"progress must hold one arc length per robot of the plan ({k}), got shape {arr.shape}")
    lengths = np.asarray(plan.lengths)
    tol = 1e-9 * np.maximum(lengths, 1.0)
    bad = np.flatnonzero(~np.isfinite(arr) | (arr < 0) | (arr > lengths + tol))
    if len(bad):
        shown = ", ".join(f"robot {i}: {arr[i]:g} (path length {lengths[i]:g})" for i in bad[:5])
        raise ValueError(f"progress out of range, each must be in [0, length of the robot's path]: {shown}")
    return np.minimum(arr, lengths)


def _check_obstacles(obstacles) -> np.ndarray:
    if obstacles is None:
        return np.zeros((0, 3))
    try:
        arr = np.asarray(obstacles, dtype=float)
    except (TypeError, ValueError):
        raise TypeError("obstacles must be a sequence of discs (x, y, radius)") from None
    if arr.size == 0:
        return np.zeros((0, 3))
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"obstacles must have shape (n, 3), one disc (x, y, radius) per row, got {arr.shape}")
    if not (np.isfinite(arr).all() and (arr[:, 2] > 0).all()):
        raise ValueError("obstacles must be finite discs (x, y, radius) with radius > 0")
    return arr


def _n_parts(geom) -> int:
    return 0 if geom.is_empty else len(getattr(geom, "geoms", [geom]))


def _passable(free, discs: np.ndarray) -> tuple[np.ndarray, int]:
    """The discs that do not split a part of the free space (a disc in a doorway would wall off the work
    behind it from the disc's side, where the robots' bodies may still get by), and how many were left
    out."""
    n = _n_parts(free)
    holes = [shapely.Point(x, y).buffer(rad, quad_segs=_QUAD_SEGS) for x, y, rad in discs]
    keep = [_n_parts(shapely.difference(free, h)) <= n for h in holes]
    if any(keep) and _n_parts(shapely.difference(free, shapely.union_all([h for h, k in zip(holes, keep,
                                                                                         strict=True) if k]))) > n:
        keep = [False] * len(keep)  # together they do: none
    return discs[np.array(keep, bool)], int(len(keep) - sum(keep))


def left_stretches(plan: Plan, progress) -> list[list[tuple[float, float, int]]]:
    """The stretches ``(from, to, robot)`` (arc lengths) of each of ``plan.tours`` not driven yet.

    Robot i with ``plan.pieces[i] = (j, start, end)`` and approach length
    ``a = path.length - (end - start)`` has reached arc length
    ``start + progress[i] - a`` of tour j (clamped to its piece): the rest of
    its piece is left (for a piece driven backwards, ``reverse``, it has reached
    ``end - (progress[i] - a)`` and the piece's beginning is left). Returned per tour, in tour order.

    Examples
    --------
    >>> import numpy as np
    >>> from shapely.geometry import LineString
    >>> t = Tour(np.array([[0.0, 0.0], [10.0, 0.0]]), np.array([True]), np.array([0]))
    >>> plan = Plan([LineString([(0, 0), (5, 0)]), LineString([(5, 0), (10, 0)])], [5.0, 5.0], [0.0, 0.0],
    ...             [0.0, 0.0], 1.0, tours=(t,), pieces=((0, 0.0, 5.0), (0, 5.0, 10.0)))
    >>> left_stretches(plan, [2.0, 5.0])
    [[(2.0, 5.0, 0)]]
    """
    out: list[list[tuple[float, float, int]]] = [[] for _ in plan.tours]
    for i, piece in enumerate(plan.pieces):
        if piece is None:
            continue
        span = piece.end - piece.start
        approach = max(plan.paths[i].length - span, 0.0)
        done = min(max(float(progress[i]) - approach, 0.0), span)
        if done >= span:
            continue
        # a reversed piece (planners.conflicts) is driven from its end: what is left is its beginning
        out[piece.tour].append((piece.start, piece.end - done, i) if piece.reverse else
                               (piece.start + done, piece.end, i))
    return [sorted(s) for s in out]


class _Line(NamedTuple):
    """A polyline with one sweeping flag and one path-graph edge id per segment."""

    coords: np.ndarray
    flags: np.ndarray
    ids: np.ndarray

    @classmethod
    def move(cls, coords) -> _Line:
        """A line that does not sweep (repeated points dropped)."""
        c = np.asarray(coords, dtype=float).reshape(-1, 2)
        if len(c) > 1:
            c = c[np.concatenate([[True], (np.diff(c, axis=0) != 0).any(axis=1)])]
        n = max(len(c) - 1, 0)
        return cls(c, np.zeros(n, bool), np.full(n, -1, np.int64))

    def then(self, other: _Line) -> _Line:
        """This line, then ``other`` (which starts where this one ends, up to rounding: its first point
        is dropped)."""
        if len(other.coords) < 2:
            return self
        if len(self.coords) < 2:
            return other
        return _Line(np.vstack([self.coords, other.coords[1:]]), np.concatenate([self.flags, other.flags]),
                     np.concatenate([self.ids, other.ids]))

    def lengths(self):
        """(sweeping length, moving length, turning) of the line."""
        d = np.diff(self.coords, axis=0)
        seg = np.hypot(d[:, 0], d[:, 1])
        turn = float(turning_angles(self.coords).sum()) if len(self.coords) >= 3 else 0.0
        return float(seg[self.flags].sum()), float(seg[~self.flags].sum()), turn


def _stretch(tour: Tour, a: float, b: float, arcs=None) -> _Line | None:
    """``tour`` between arc lengths a < b, trimmed to its sweeping segments (None when it sweeps nothing).
    ``arcs``: the tour's ``(segment_lengths, arc length at each vertex)`` if known (a tour cut many times)."""
    c = tour.coords
    if arcs is None:
        seg = tour.segment_lengths
        S = np.concatenate([[0.0], np.cumsum(seg)])
    else:
        seg, S = arcs
    lo, hi = int(np.searchsorted(S, a, side="right")), int(np.searchsorted(S, b, side="left"))
    inner = np.arange(lo, max(hi, lo))  # the vertices strictly between a and b (S is non-decreasing)
    arcs = np.concatenate([[a], S[inner], [b]])

    def at(s):
        j = min(max(int(np.searchsorted(S, s, side="right")) - 1, 0), len(seg) - 1)
        t = 0.0 if seg[j] <= 0 else min(max((s - S[j]) / seg[j], 0.0), 1.0)
        return c[j] * (1 - t) + c[j + 1] * t

    pts = np.vstack([at(a), c[inner], at(b)])
    mids = 0.5 * (arcs[:-1] + arcs[1:])
    j = np.minimum(np.maximum(np.searchsorted(S, mids, side="right") - 1, 0), len(seg) - 1)
    flags, ids = tour.sweeping[j], tour.edge_ids[j]
    work = np.flatnonzero(flags & (np.diff(arcs) > 0))
    if not len(work):
        return None
    f, lst = int(work[0]), int(work[-1])
    return _Line(pts[f:lst + 2], flags[f:lst + 1], ids[f:lst + 1])


def _joined(lines, router) -> _Line | None:
    """The lines in order, each joined to the next by the shortest link inside the free space."""
    lines = list(lines)
    if not lines:
        return None
    links = router.paths(np.array([ln.coords[-1] for ln in lines[:-1]]).reshape(-1, 2),
                         np.array([ln.coords[0] for ln in lines[1:]]).reshape(-1, 2))
    out = lines[0]
    for line, link in zip(lines[1:], links, strict=True):
        out = out.then(_Line.move(link.coords)).then(line)
    return out


def leftover_tour(tour: Tour, stretches, router) -> Tour | None:
    """The stretches ``(from, to, ...)`` of ``tour`` (in order), trimmed to their sweeping segments and
    joined by the shortest links inside the free space of ``router``: one tour (None when nothing sweeps).

    Examples
    --------
    >>> import numpy as np
    >>> from shapely.geometry import box
    >>> t = Tour(np.array([[0.0, 5.0], [50.0, 5.0], [50.0, 15.0], [0.0, 15.0]]), np.array([True, False, True]),
    ...          np.array([0, 1, 2]))
    >>> left = leftover_tour(t, [(10.0, 20.0), (70.0, 90.0)], FreeSpaceRouter(box(0, 0, 50, 20)))
    >>> left.coords.tolist(), left.sweeping.tolist()  # the move up was done; a link joins the two stretches
    ([[10.0, 5.0], [20.0, 5.0], [40.0, 15.0], [20.0, 15.0]], [True, False, True])
    """
    line = _joined([p for a, b, *_ in stretches if (p := _stretch(tour, a, b)) is not None], router)
    return None if line is None else Tour(line.coords, line.flags, line.ids)


class _Prices:
    """Travel lengths from a few sources to points of the work left, for the cut.

    The cut asks for many points, always on sweeping segments; the router's exact
    distances are taken once, to points about ``h = length / points`` apart
    along the stretches of work (each stretch's ends included; ``points``: ``APPROACH_POINTS``
    unless given, at least 1), and a point asked for is priced from its nearest sample q as
    ``d(q) + |p - q|``: within ``h`` of the exact length (distances are 1-Lipschitz). The paths,
    and so the re-plan's costs, are exact.
    """

    def __init__(self, router, lines: list[_Line], sources: np.ndarray, points: int | None = None,
                 neighbours: bool = True):
        if points is None:
            points = APPROACH_POINTS
        if isinstance(points, bool) or not isinstance(points, Integral) or points < 1:
            raise ValueError(f"points (samples along the work left) must be an int >= 1, got {points!r}")
        total = sum(float(LineString(ln.coords).length) for ln in lines)
        h = total / points if total > 0 else 1.0
        self.neighbours = neighbours
        pts = []
        for ln in lines:
            geom = LineString(ln.coords)
            n = max(int(np.ceil(geom.length / h)), 1)
            pts.append(shapely.get_coordinates(shapely.line_interpolate_point(geom, np.linspace(0, geom.length,
                                                                                                 n + 1))))
        self.samples = np.vstack(pts)
        self.dist = router.distances(sources, self.samples)

    def nearest(self, points: np.ndarray) -> np.ndarray:
        """The index of each point's nearest sample (the first of the nearest: ``argmin`` of the squared
        distances), in blocks of ``_NEAREST_BLOCK`` points that stay in the cache, squared in place."""
        sx, sy = self.samples[:, 0].copy(), self.samples[:, 1].copy()
        out = np.empty(len(points), np.int64)
        for i in range(0, len(points), _NEAREST_BLOCK):
            p = points[i:i + _NEAREST_BLOCK]
            dx = np.subtract.outer(p[:, 0], sx)
            np.square(dx, out=dx)
            dy = np.subtract.outer(p[:, 1], sy)
            np.square(dy, out=dy)
            dx += dy
            out[i:i + _NEAREST_BLOCK] = dx.argmin(axis=1)
        return out

    def lengths(self, rows, points: np.ndarray, near: np.ndarray | None = None) -> np.ndarray:
        """The prices from the sources ``rows`` to ``points`` (``near``: their :meth:`nearest`, if known)."""
        q = self.nearest(points) if near is None else near
        out = None
        # the nearest sample and its neighbours along the work (each d(q') + |p - q'| bounds the length from
        # above: the least of them is the tightest, about twice as close as the nearest's alone between two)
        for n in (q - 1, q, q + 1) if self.neighbours else (q,):
            n = np.clip(n, 0, len(self.samples) - 1)
            gap = np.hypot(*(points - self.samples[n]).T)
            price = self.dist[np.ix_(rows, n)] + gap[None, :]
            out = price if out is None else np.minimum(out, price)
        return out


class _Stretch(NamedTuple):
    """A stretch of work left: on ``plan.tours[tour]`` from arc length ``start``, the piece of ``robot``."""

    tour: int
    start: float
    robot: int
    line: _Line


def _clip(line: _Line, discs: np.ndarray) -> list[tuple[float, _Line]]:
    """The runs of ``line`` outside the discs ``(x, y, radius)``, each trimmed to its sweeping segments,
    with the arc length along ``line`` where each begins."""
    c = line.coords
    p0, d = c[:-1], np.diff(c, axis=0)
    a = (d * d).sum(axis=1)
    cuts = [[] for _ in range(len(d))]  # per segment, the parameter intervals inside a disc
    for x, y, rad in discs:
        f = p0 - (x, y)
        b = 2.0 * (f * d).sum(axis=1)
        disc = b * b - 4.0 * a * ((f * f).sum(axis=1) - rad * rad)
        for j in np.flatnonzero((disc > 0) & (a > 0)):
            sq = np.sqrt(disc[j])
            t1, t2 = max((-b[j] - sq) / (2 * a[j]), 0.0), min((-b[j] + sq) / (2 * a[j]), 1.0)
            if t1 < t2:
                cuts[j].append((t1, t2))
    if not any(cuts):
        return [(0.0, line)]
    seg = np.sqrt(a)
    S = np.concatenate([[0.0], np.cumsum(seg)])
    runs, cur = [], None  # cur: [start arc, points, flags, ids]
    for j in range(len(d)):
        kept, t = [], 0.0
        for t1, t2 in sorted(cuts[j]):
            if t1 > t:
                kept.append((t, t1))
            t = max(t, t2)
        if t < 1.0:
            kept.append((t, 1.0))
        for t1, t2 in kept:
            q1, q2 = p0[j] + t1 * d[j], p0[j] + t2 * d[j]
            if cur is None or t1 > 0.0:  # a new run begins inside this segment (or after a gap)
                if cur is not None:
                    runs.append(cur)
                cur = [S[j] + t1 * seg[j], [q1], [], []]
            cur[1].append(q2)
            cur[2].append(line.flags[j])
            cur[3].append(line.ids[j])
        if not kept or kept[-1][1] < 1.0:  # the segment ends inside a disc
            if cur is not None:
                runs.append(cur)
            cur = None
    if cur is not None:
        runs.append(cur)
    out = []
    for start, pts, flags, ids in runs:
        run = _Line(np.array(pts), np.array(flags, bool), np.array(ids, np.int64))
        work = np.flatnonzero(run.flags & (np.hypot(*np.diff(run.coords, axis=0).T) > 0))
        if len(work):
            f, lst = int(work[0]), int(work[-1])
            head = float(np.hypot(*np.diff(run.coords[:f + 1], axis=0).T).sum())
            out.append((start + head, _Line(run.coords[f:lst + 2], run.flags[f:lst + 1], run.ids[f:lst + 1])))
    return out


def _work_by_part(plan: Plan, progress, router, discs) -> dict[int, list[_Stretch]]:
    """The stretches of work left outside the discs (which the robots' centres keep out of), per part
    of the free space, in tour order."""
    whole = [(j, a, owner, line)
             for j, (tour, stretches) in enumerate(zip(plan.tours, left_stretches(plan, progress), strict=True))
             for a, b, owner in stretches if (line := _stretch(tour, a, b)) is not None]
    work, dropped, cut = [], 0.0, 0
    for j, a, owner, line in whole:
        pieces = _clip(line, discs) if len(discs) else [(0.0, line)]
        work += [_Stretch(j, a + at, owner, piece) for at, piece in pieces]
        lost = line.lengths()[0] - sum(piece.lengths()[0] for _, piece in pieces)
        if lost > 1e-9 * max(line.lengths()[0], 1.0):
            dropped += lost
            cut += 1
    part_of = router.part_of(np.array([w.line.coords[0] for w in work])) if work else np.zeros(0, int)
    out: dict[int, list[_Stretch]] = {}
    for w, part in zip(work, part_of.tolist(), strict=True):
        out.setdefault(int(part), []).append(w)
    return {p: sorted(ws, key=lambda w: (w.tour, w.start)) for p, ws in sorted(out.items())}, dropped, cut


def _makespan(lines: dict, models, late) -> float:
    """The largest cost of the lines (keyed by survivor) counted from now: each survivor's path at its own
    cost model ``models[survivor]`` (its speed) after its ``late[survivor]``."""
    return max((late[n] + models[n].path_cost(*line.lengths()) for n, line in lines.items()), default=0.0)


def _reversed(line: _Line) -> _Line:
    """The line driven the other way."""
    return _Line(line.coords[::-1].copy(), line.flags[::-1].copy(), line.ids[::-1].copy())


def _plan_part(stretches: list[_Stretch], local, members, entries, models, router, late):
    """The survivors ``local`` (indices into ``members``) in one part: their lines, the best of the ways
    to share the work (each keeps to the stretch it stands in and the others' stretches are cut among
    them, each piece taken after or before its own stretch; the same with the stretches of the survivors
    who are ``late`` shared too; or the whole leftover tour is cut afresh from where they stand); on a tie,
    the first."""
    own: dict[int, _Line] = {}
    shared = []
    in_part = {int(members[n]): n for n in local}
    for w in stretches:
        if w.robot in in_part and w.robot not in own:
            own[w.robot] = w.line
        else:
            shared.append(w.line)
    keep = {n: _head(n, own.get(int(members[n])), entries, router) for n in local}
    fresh = {n: _head(n, None, entries, router) for n in local}
    if not shared and (not own or len(local) == 1) and not late[local].any():
        return keep  # nothing to share
    m = len(local)
    ends = [keep[n].coords[-1] for n in local] + [fresh[n].coords[-1] for n in local]
    lines = [w.line for w in stretches]
    samplings = (_Prices(router, lines, np.array(ends)),
                 _Prices(router, lines, np.array(ends), max(APPROACH_POINTS // 2, 1), neighbours=False))
    rows = np.arange(m)
    # (heads, the work they share, their rows in the prices[, each survivor's piece before its own stretch])
    ways = [(keep, shared, rows, ([fresh[n] for n in local], [own.get(int(members[n])) for n in local], rows + m))]
    slow = {int(members[n]) for n in local if late[n] > 0} & set(own)
    if slow:  # the late survivors' own stretches shared too (each may still take the start of its own)
        ways.append(({n: fresh[n] if int(members[n]) in slow else keep[n] for n in local},
                     [w.line for w in stretches if w.line is not own.get(w.robot) or w.robot in slow],
                     np.where([int(members[n]) in slow for n in local], rows + m, rows)))
    if own:  # fresh: all the work left, from where they stand
        ways.append((fresh, [w.line for w in stretches], rows + m))
    candidates = [] if shared else [keep]
    for heads, work, rws, *first in ways:
        if not work:
            continue
        chain = _joined(work, router)
        for prices in samplings:
            cut = _intervals(chain, [heads[n] for n in local], [models[n] for n in local], router, prices, rws,
                             late[local], first[0] if first else None)
            candidates.append({**heads, **{int(local[i]): line for i, line in cut.items()}})
    spans = np.array([_makespan(c, models, late) for c in candidates])
    return candidates[int(np.flatnonzero(spans <= spans.min() * (1 + 1e-9))[0])]  # ties: the first


def _head(n: int, own: _Line | None, entries, router) -> _Line:
    """What survivor n (local index) does first: its entry into the free space, then (if it has one)
    the way to its own stretch and that stretch."""
    entry = entries.paths[n]
    line = _Line.move(entries.starts[n:n + 1] if entry is None else entry.coords)
    if own is None:
        return line
    route = _Line.move(router.path(entries.points[n], own.coords[0]).coords)
    return line.then(route).then(own)


class _Chain:
    """The leftover chain sampled for :func:`_intervals`: arc lengths (the chain's vertices and about
    ``INTERVAL_SAMPLES`` evenly spaced points), the cost so far at each, and for each sample the next
    and the previous sample that ends a sweeping interval (where a trimmed piece may start or end)."""

    def __init__(self, line: _Line, cm: CostModel):
        c = line.coords
        seg = np.hypot(*np.diff(c, axis=0).T)
        S = np.concatenate([[0.0], np.cumsum(seg)])
        arcs = np.unique(np.concatenate([S, np.linspace(0.0, S[-1], INTERVAL_SAMPLES + 1)]))
        j = np.clip(np.searchsorted(S, 0.5 * (arcs[:-1] + arcs[1:]), side="right") - 1, 0, len(seg) - 1)
        dl = np.diff(arcs)
        sweep = line.flags[j] & (dl > 0)
        cost = np.concatenate([[0.0], np.cumsum(np.where(sweep, cm.alpha, cm.beta) * dl)])
        if cm.turn_cost > 0 and len(c) >= 3:  # turning at the chain's inner vertices, from there on
            at = np.searchsorted(arcs, S[1:-1])
            cost += np.cumsum(np.bincount(at, cm.turn_cost * turning_angles(c), minlength=len(arcs)))
        ends = np.zeros(len(arcs), bool)
        ends[:-1] |= sweep
        ends[1:] |= sweep
        idx = np.flatnonzero(ends)
        n = len(arcs)
        self.nxt = np.full(n, n, np.int64)  # n: no sweeping point from here on
        self.prv = np.full(n, -1, np.int64)  # -1: none so far
        if len(idx):
            self.nxt = np.where(np.arange(n) <= idx[-1], idx[np.minimum(np.searchsorted(idx, np.arange(n)),
                                                                         len(idx) - 1)], n)
            k = np.searchsorted(idx, np.arange(n), side="right") - 1
            self.prv = np.where(k >= 0, idx[np.maximum(k, 0)], -1)
        self.arcs, self.cost, self.sweep_points = arcs, cost, idx
        self.seg, self.S = seg, S
        t = np.clip((arcs - S[j1 := np.minimum(np.searchsorted(S, arcs, side="right") - 1, len(seg) - 1)])
                    / np.where(seg[j1] > 0, seg[j1], 1.0), 0.0, 1.0)[:, None]
        self.points = c[j1] * (1 - t) + c[j1 + 1] * t
        self.last_work = int(idx[-1]) if len(idx) else -1
        # cost from the chain's start to the last sweeping point at or before each sample (-inf: none)
        self.cost_prv = np.where(self.prv >= 0, cost[np.maximum(self.prv, 0)], -np.inf)


def _intervals(chain: _Line, heads: list[_Line], models: list[CostModel], router, prices: _Prices, rows, late,
               take_first=None):
    """The contiguous pieces of the chain for the survivors who first do their ``heads``: each piece
    driven from whichever of its ends is nearer (forward or backward), any survivor for any piece,
    each survivor's costs by its own model (``models``: a team of different speeds).

    For a makespan M, a survivor's farthest reach from a cut is monotone in the cut (a later cut
    costs less: the way to it grows by at most what the piece loses), so the best order is found by
    a dynamic programme over the subsets of survivors (each subset's farthest reach), and M by
    bisection: the optimum of this family up to the chain's sampling and the approach prices; the
    lines built from it have exact costs.

    ``take_first = (entries, owns, rows)``: a survivor with its own stretch (``owns[j]``, else None) may
    instead take its piece before it: its entry (``entries[j]``), the way from where it stands (priced
    from ``rows[j]``) to the piece, the piece, and back to its own stretch (priced from the same row:
    a survivor stands at the start of its stretch). The farthest reach so is monotone too (the way
    back grows by at most what the piece loses), and each survivor takes whichever of the two goes
    farther.
    """
    by_model: dict[CostModel, _Chain] = {}  # one per speed of the team
    chains = [by_model[cm] if cm in by_model else by_model.setdefault(cm, _Chain(chain, cm)) for cm in models]
    ch = chains[0]  # the samples, and which of them sweep, are the same for every model
    m = len(heads)
    offsets = np.asarray(late, dtype=float) + np.array([cm.path_cost(*h.lengths()) for cm, h in zip(models, heads,
                                                                                                   strict=True)])
    d = np.full((m, len(ch.arcs)), np.inf)  # cost of the way from each survivor to each sweeping point
    at_work = ch.points[ch.sweep_points]
    near = prices.nearest(at_work)
    if len(ch.sweep_points):
        d[:, ch.sweep_points] = (np.array([cm.beta for cm in models])[:, None]
                                 * prices.lengths(rows, at_work, near))
    # cost to the end of a piece ending at sample b, plus the way there: non-decreasing in b up to the
    # prices' rounding, made so (a cut may then be a hair earlier than it could be)
    cost_prv = np.array([c.cost_prv for c in chains])
    with np.errstate(invalid="ignore"):  # -inf + inf before any sweeping point: replaced by -inf
        reach_back = np.maximum.accumulate(np.where(ch.prv[None, :] >= 0,
                                                    cost_prv + d[:, np.maximum(ch.prv, 0)], -np.inf),
                                           axis=1)
    n = len(ch.arcs)
    # a piece before the own stretch: the way there and back from where the survivor stands
    before = [j for j in range(m) if take_first is not None and take_first[1][j] is not None]
    if before:
        d_at = np.full((m, len(ch.arcs)), np.inf)
        if len(ch.sweep_points):
            d_at[:, ch.sweep_points] = (np.array([cm.beta for cm in models])[:, None]
                                        * prices.lengths(take_first[2], at_work, near))
        off_first = np.asarray(late, dtype=float) + np.array(
            [cm.path_cost(*e.lengths()) + (cm.path_cost(*o.lengths()) if o is not None else 0.0)
             for cm, e, o in zip(models, take_first[0], take_first[1], strict=True)])
        with np.errstate(invalid="ignore"):
            back_at = np.maximum.accumulate(np.where(ch.prv[None, :] >= 0,
                                                     cost_prv + d_at[:, np.maximum(ch.prv, 0)], -np.inf), axis=1)
        at_lists, back_at_lists, off_first_l = d_at.tolist(), back_at.tolist(), off_first.tolist()
    is_before = [j in before for j in range(m)]
    # the dynamic programme below runs some 60 times per re-plan: plain lists and bisect (the same
    # comparisons as numpy's searchsorted(side="right"), in a fraction of its per-call time)
    nxt, last_work = ch.nxt.tolist(), ch.last_work
    cost_lists = [c.cost.tolist() for c in chains]
    d_lists = d.tolist()
    prv_lists = [c.cost_prv.tolist() for c in chains]
    back_lists = reach_back.tolist()
    off = offsets.tolist()
    bits = [1 << j for j in range(m)]

    def solve(M):
        """The farthest reach of each subset of survivors and who went last, and a subset that reaches
        the last sweeping point (None when M is too small)."""
        reach = [-1] * (1 << m)
        choice = [-1] * (1 << m)
        reach[0] = 0
        budgets = [M - o for o in off]
        firsts = [M - o for o in off_first_l] if before else None
        for mask in range(1 << m):  # a subset comes after all of its own subsets
            a = reach[mask]
            if a < 0:
                continue
            if a >= last_work:
                return reach, choice, mask  # the others stay idle
            s = nxt[a]
            for j in range(m):
                bit = bits[j]
                if mask & bit:
                    continue
                # survivor j's farthest reach from a for makespan M
                if s >= n:
                    b = n - 1  # nothing left to sweep from a on
                elif budgets[j] < 0:
                    b = a
                else:
                    cs = cost_lists[j][s]
                    b = max(a, bisect_right(prv_lists[j], budgets[j] + cs - d_lists[j][s]) - 1,
                            bisect_right(back_lists[j], budgets[j] + cs) - 1)
                if is_before[j] and s < n and firsts[j] >= 0:  # the piece first, then back to its own stretch
                    b = max(b, bisect_right(back_at_lists[j], firsts[j] + cost_lists[j][s] - at_lists[j][s]) - 1)
                if b > reach[mask | bit]:
                    reach[mask | bit], choice[mask | bit] = b, j
        return None

    # every survivor's cost is at least its head's, and all of them together at least the sweeping
    # (the sweeping at the cheapest survivor's rate)
    lo = max(float(offsets.max()),
             (float(offsets.sum()) + min(cm.alpha for cm in models) * float(chain.lengths()[0])) / m)
    hi = lo
    if len(ch.sweep_points):  # one survivor doing it all from the first sweeping point is feasible
        first = ch.sweep_points[0]
        hi = float(min(offsets[j] + chains[j].cost_prv[-1] - chains[j].cost[first] + d[j, first]
                       for j in range(m)))
    best = solve(hi * (1 + 1e-9))
    for _ in range(_BISECTIONS):
        if hi - lo <= _BISECT_REL * hi:
            break
        mid = 0.5 * (lo + hi)
        got = solve(mid)
        if got is None:
            lo = mid
        else:
            hi, best = mid, got
    reach, choice, mask = best
    pieces = []  # (survivor, from sample, to sample)
    while mask:
        j = int(choice[mask])
        prev = mask & ~(1 << j)
        pieces.append((j, int(reach[prev]), int(reach[mask])))
        mask = prev
    out = {}
    tour = Tour(chain.coords, chain.flags, chain.ids)
    lines = [(j, piece) for j, a, b in pieces
             if (piece := _stretch(tour, float(ch.arcs[a]), float(ch.arcs[b]), (ch.seg, ch.S))) is not None]
    if not lines:
        return out
    ends = np.array([[piece.coords[0], piece.coords[-1]] for _, piece in lines]).reshape(-1, 2)
    near = prices.nearest(ends)
    priced = prices.lengths(rows, ends, near)  # every survivor to both ends of every piece, in one query
    priced_at = prices.lengths(take_first[2], ends, near) if before else None
    plans = []  # (survivor, piece as driven, whether before its own stretch)
    for n, (j, piece) in enumerate(lines):
        cm = models[j]
        if is_before[j]:  # the piece before the own stretch when that costs less (by the prices)
            after = offsets[j] + cm.beta * min(priced[j, 2 * n], priced[j, 2 * n + 1])
            ahead = off_first[j] + cm.beta * (priced_at[j, 2 * n] + priced_at[j, 2 * n + 1])
            if ahead < after:
                if priced_at[j, 2 * n + 1] < priced_at[j, 2 * n]:
                    piece = _reversed(piece)
                plans.append((j, piece, True))
                continue
        if priced[j, 2 * n + 1] < priced[j, 2 * n]:  # the far end is nearer: driven backwards
            piece = _reversed(piece)
        plans.append((j, piece, False))
    # the ways there (and back), all in one query of the router
    a, b = [], []
    for j, piece, first in plans:
        if first:
            a += [take_first[0][j].coords[-1], piece.coords[-1]]
            b += [piece.coords[0], take_first[1][j].coords[0]]
        else:
            a.append(heads[j].coords[-1])
            b.append(piece.coords[0])
    ways = iter(router.paths(np.array(a), np.array(b)))
    for j, piece, first in plans:
        way = _Line.move(next(ways).coords)
        if first:
            back = _Line.move(next(ways).coords)
            out[j] = take_first[0][j].then(way).then(piece).then(back).then(take_first[1][j])
        else:
            out[j] = heads[j].then(way).then(piece)
    return out


def replan(plan: Plan, progress, alive, positions, *, cost_model: CostModel | None = None, late=None,
           obstacles=None) -> Plan:
    """Re-split the work left in ``plan`` among the robots ``alive``, from where they stand.

    Parameters
    ----------
    plan : Plan
        A plan from :func:`planners.plan_sweep`, :func:`planners.plan_boustrophedon` or :func:`replan`.
    progress : array_like, shape (k,)
        How far each robot of the plan got along its own path ``plan.paths[i]``
        (arc length, in [0, its length]).
    alive : sequence of int
        The robots that can still work (at least one).
    positions : array_like, shape (k, 2)
        Where each robot stands now. A survivor may stand anywhere its body fits
        (inside the area, at least the plan's ``start_clearance`` from the walls); its
        new path begins with its way into the free space, then to its new piece.
    cost_model : CostModel, optional
        How to weigh the new pieces (default: the plan's).
    late : array_like, shape (k,), optional
        How much later than the others each robot is expected to start on its new path
        (in the cost model's units, >= 0; default 0): a robot held up, whose delay is
        expected to last, gets less of the work. The makespan the cut balances counts it;
        the returned paths and costs do not. The waits that keep the robots apart are found
        on that timeline (:func:`planners.conflicts.resolve_conflicts` with ``late``): the
        others pass a late robot instead of waiting for it.
    obstacles : array_like, shape (n, 3), optional
        Discs ``(x, y, radius)`` the robots' centres must keep out of now, e.g. a failed
        robot's body: its centre, and its radius plus a working robot's plus a margin (the
        sweep disc, a tool, may reach over it). The free space loses the discs and the
        router goes round them. The work left that runs through a disc is given up:
        ``diagnostics["replan"]["blocked_work"]`` (sweeping length) and
        ``diagnostics["repairs"]["obstacle_cut"]`` (stretches cut); the way round still
        sweeps most of the ground next to it. A disc that would split a part of the free
        space (in a doorway) is left out: ``repairs["obstacle_ignored"]``. The returned
        plan's router knows the discs; its ``area`` does not.

    Returns
    -------
    Plan
        A path for every robot of the original plan (empty for a robot not alive
        or left without work), ``tours``: the leftover tour of each part of the
        free space with work left, ``starts``: ``positions``, and diagnostics:
        ``"replan"`` (``alive``, ``left_work``, ``unreached_work``, ``blocked_work``,
        ``seconds``), ``"repairs"`` (``obstacle_cut`` when work is given up at obstacles,
        ``obstacle_ignored``, else ``{}``), ``n_parts``, ``robots_per_part``, ``start_clearance``, ``timings``.

    Raises
    ------
    TypeError, ValueError
        For a plan without pieces or area, no survivor, an unknown robot index,
        progress of the wrong length, negative or beyond a path's length, ``late`` of
        the wrong length, negative or not finite,
        positions of the wrong shape or not finite, and survivors standing
        outside the area, in an obstacle, closer than the clearance to a wall,
        or walled off from the free space (see :mod:`planners.starts`).

    Examples
    --------
    >>> from areas import builtin_map
    >>> from planners import plan_sweep
    >>> plan = plan_sweep(builtin_map("kurabayashi1996"), 5, 15.0)
    >>> new = replan(plan, [0.0] * 5, range(5), [p.coords[0] for p in plan.paths])
    >>> round(sum(new.sweep_lengths), 6) == round(sum(plan.sweep_lengths), 6)  # nothing done yet: all the work
    True
    """
    t0 = time.perf_counter()
    from .replan_mixed import _is_mixed, replan_mixed  # a team of different radii: its own module

    if _is_mixed(plan):
        return replan_mixed(plan, progress, alive, positions, cost_model=cost_model, late=late, obstacles=obstacles)
    _check_plan(plan)
    progress, survivors, positions, cm, late, obstacles = _check_args(
        plan, progress, alive, positions, cost_model, late, obstacles)
    # a map far from the origin is re-planned in its local frame (areas.frame), as it was planned
    frame = LocalFrame.of(plan.area)
    if not frame.is_identity:
        if len(obstacles):
            obstacles = np.column_stack([frame.points_to_local(obstacles[:, :2]), obstacles[:, 2]])
        local = _replan(plan_to_local(plan, frame), progress, survivors, frame.points_to_local(positions), cm, t0,
                        late, obstacles, frame)
        return plan_to_map(local, frame)
    return _replan(plan, progress, survivors, positions, cm, t0, late, obstacles)


def _check_args(plan: Plan, progress, alive, positions, cost_model, late, obstacles) -> tuple:
    """``replan``'s arguments after the plan, checked (shared with :func:`planners.replan_mixed.replan_mixed`).

    Returns ``(progress, survivors, positions, cost model, late, obstacles)`` as arrays and lists.
    """
    k = plan.n_robots
    progress = _check_progress(progress, plan)
    survivors = _check_alive(alive, k)
    positions = check_points(positions, k, "positions")
    cm = plan.cost_model if cost_model is None else cost_model
    if not isinstance(cm, CostModel):
        raise TypeError(f"cost_model must be a planners.CostModel, got {type(cm).__name__}")
    return progress, survivors, positions, cm, check_late(late, k, "costs"), _check_obstacles(obstacles)


def _replan(plan: Plan, progress: np.ndarray, survivors: list, positions: np.ndarray, cm: CostModel,
            t0: float, late: np.ndarray, obstacles: np.ndarray, frame: LocalFrame | None = None) -> Plan:
    """:func:`replan` on checked arguments, all in ``frame`` (messages in map coordinates)."""
    k = plan.n_robots
    r = float(plan.radius)
    clearance = float(plan.diagnostics.get("start_clearance", 0.0))
    timings: dict[str, float] = {}

    t = time.perf_counter()
    if len(obstacles):  # the free space without the obstacles' discs
        free = free_space(plan.area, r)
        # each hole a polygon round its circle (its edges touch it), the work left cut at the polygon's
        # corners (so that what is kept lies outside it)
        discs = obstacles * np.array([1.0, 1.0, 1.0 / np.cos(np.pi / (4 * _QUAD_SEGS))])
        discs, ignored = _passable(free, discs)
        holes = shapely.union_all([shapely.Point(x, y).buffer(rad, quad_segs=_QUAD_SEGS) for x, y, rad in discs])
        router = FreeSpaceRouter(shapely.difference(free, holes))
    else:
        router = plan.router if plan.router is not None else FreeSpaceRouter(free_space(plan.area, r))
        discs, ignored = np.zeros((0, 3)), 0
    members = np.asarray(survivors)
    held, late = late, late[members]
    # a team of different speeds: each survivor's costs at its own speed (as plan_sweep(speeds=) cut them)
    models = ([cm] * len(members) if plan.speeds is None
              else speed_models(cm, [plan.speeds[i] for i in members]))
    entries = enter_in_map_terms(plan.area, r, positions[members], router, frame or LocalFrame(), clearance=clearance,
                                 robots=members)
    timings["router"] = time.perf_counter() - t

    t = time.perf_counter()
    parts, dropped, cut = _work_by_part(plan, progress, router, discs)
    timings["leftover"] = time.perf_counter() - t

    t = time.perf_counter()
    lines: dict[int, _Line] = {}
    unreached = 0.0
    for part, stretches in parts.items():
        local = np.flatnonzero(entries.part_of == part)
        if not len(local):  # no survivor can reach this part of the free space: its work stays undone
            unreached += sum(w.line.lengths()[0] for w in stretches)
            continue
        lines.update(_plan_part(stretches, local, members, entries, models, router, late))
    timings["split"] = time.perf_counter() - t

    paths, l1, l2, turn = [LineString()] * k, [0.0] * k, [0.0] * k, [0.0] * k
    tours: list[Tour] = []
    on_tour: list[PathPiece | None] = [None] * k
    for n, line in lines.items():
        if len(line.coords) < 2 or not line.flags.any():
            continue  # nothing to sweep: the robot stays where it is
        robot = int(members[n])
        tours.append(Tour(line.coords, line.flags, line.ids))
        paths[robot] = LineString(line.coords)
        l1[robot], l2[robot], turn[robot] = line.lengths()
        on_tour[robot] = PathPiece(len(tours) - 1, 0.0, tours[-1].length)
    seconds = time.perf_counter() - t0
    timings["total"] = seconds
    diagnostics = {
        "replan": {
            "alive": survivors,
            "left_work": float(sum(w.line.lengths()[0] for ws in parts.values() for w in ws)),
            "unreached_work": float(unreached),
            "blocked_work": float(dropped),
            "seconds": seconds,
        },
        "n_parts": len(parts),
        "robots_per_part": [int((entries.part_of == p).sum()) for p in sorted(parts)],
        "start_clearance": clearance,
        # giving up the work through obstacles changes the result: counted (else no fallback is used)
        "repairs": {name: n for name, n in (("obstacle_cut", cut), ("obstacle_ignored", ignored)) if n},
        "timings": timings,
    }
    new = Plan(
        paths=paths,
        sweep_lengths=l1,
        deadhead_lengths=l2,
        turning=turn,
        radius=r,
        cost_model=cm,
        tours=tuple(tours),
        starts=[tuple(map(float, p)) for p in positions],
        diagnostics=diagnostics,
        pieces=tuple(on_tour),
        area=plan.area,
        router=router,
        speeds=plan.speeds,
    )
    # a plan whose robots were kept apart keeps them apart after the re-plan too (the survivors only), on the
    # real timeline: a late robot starts ``late`` later, and the others pass it rather than wait for it
    body = (plan.diagnostics.get("conflicts") or {}).get("robot_radius")
    if body is None or len(survivors) < 2:
        return new
    safe = resolve_conflicts(new, body, robots=survivors, late=held)
    info = safe.diagnostics["conflicts"]
    if safe.waits and info["left"] >= info["before"]:
        # the waits leave as many conflicts as there were (a robot parked at its path's end on another's
        # path, which no wait frees): by resolve_conflicts' own criterion (fewest conflicts left, then the
        # smallest makespan) the plan without them is the better one; the executor's give-way (a robot done
        # makes room) handles that meeting. Said in the diagnostics: ``dropped_wait_time``
        info = {**info, "left": info["before"], "waits": 0, "wait_time": 0.0, "dropped_wait_time": info["wait_time"]}
        safe = dataclasses.replace(safe, waits=(), diagnostics={**safe.diagnostics, "conflicts": info})
    return safe
