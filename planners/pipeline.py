"""plan_sweep: the paper's off-line planner as one visible pipeline (Kurabayashi et al., ICRA 1996).

    free space  ->  paths (contours + Voronoi lines, repeated)  ->  graph  ->  links  ->
    Chinese Postman tour (spiral cuts where it leaves a path and comes back)  ->
    min-max cut among k robots  ->  Plan

Each step is a function of its own module and can be called alone; this module
only strings them together, per connected part of the free space, and
distributes the robots among the parts. :func:`plan_sweep` reads as its steps:

    _check_request        every argument, before any work (bounded by max_area_ratio)
    (method="hybrid": headland rings and interior lanes, planners.hybrid, tried beside the rings)
    _robots_for_parts     which robots may serve which part of the free space
    per part (_plan_part):
      _candidates         the path graph for each ring spacing (built side by side in threads)
      _pick_candidate     the shortest estimated tour, the widest spacing on a tie
      _cut_tour           the postman tour with spiral cuts, checked once against the budget
    _split_among_robots   the min-max cut of each part's tour among its robots
    _diagnostics          coverage, bounds, graph size, repairs, timings
    resolve_conflicts     the layout and waits that keep the robots' bodies apart (avoid_conflicts,
                          planners.conflicts)

Fallbacks that change a result are counted into ``plan.diagnostics["repairs"]``
(see :mod:`planners.repairs`).

References
----------
D. Kurabayashi, J. Ota, T. Arai, E. Yoshida, "Cooperative Sweeping by Multiple
Mobile Robots", Proc. IEEE ICRA 1996, pp. 1744-1749.
"""

from __future__ import annotations

import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import NamedTuple

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon

from areas import QUAD_SEGS, area_bound, coverable_region, free_parts, validate_area
from areas.checks import check_bool, check_number
from areas.frame import LocalFrame

from .conflicts import resolve_conflicts
from .contours import contour_rings, ring_levels
from .depot import leave_depot
from .frame import enter_in_map_terms, plan_to_map
from .graph import build_graph
from .hybrid import HYBRID_RINGS, interior_paths
from .inputs import (
    MAX_AREA_RATIO,
    check_per_robot,
    check_robots,
    check_starts,
    check_team_speeds,
    check_work,
    validate_inputs,
)
from .medial import leftover_paths, tolerant_free
from .plan import CostModel, PathPiece, Plan, Tour, path_discs
from .postman import (
    component_links,
    euler_tour,
    eulerian_multigraph,
    postman_length_estimate,
    postman_tour,
    shortcut_edges,
)
from .repairs import Repairs, count
from .spiral import spiral_cuts
from .split import Piece, robot_path, speed_models, split_tour
from .starts import Entries, body_radius, check_clearance
from .visibility import FreeSpaceRouter

__all__ = ["AUTO_SPACING", "METHODS", "SPACING_TIE", "PartGraph", "PartTour", "check_method", "generate_paths",
           "graph_for_part", "plan_sweep", "tour_for_part", "unswept_area"]

#: Ring spacings tried by ``spacing="auto"``, as multiples of r, widest first.
AUTO_SPACING = (2.0, 1.75, 1.6)
#: Relative margin within which ``spacing="auto"`` prefers a wider spacing.
SPACING_TIE = 0.01
#: The path layouts ``plan_sweep(method=...)`` knows: the paper's contour rings, and headland rings
#: with lanes or medial lines in the interior (:mod:`planners.hybrid`) tried beside them.
METHODS = ("kurabayashi1996", "hybrid")


def _grid(*geoms) -> float:
    bb = shapely.total_bounds(list(geoms))
    return 1e-9 * max(bb[2] - bb[0], bb[3] - bb[1], 1.0)


def _difference(a, b, repairs: Repairs | None = None):
    """``a - b``; on a floating-point topology failure (GEOS rarely raises one), on a fine grid
    (counted as ``"difference.grid"``)."""
    try:
        return shapely.difference(a, b)
    except shapely.errors.GEOSException:
        count(repairs, "difference.grid")
        return shapely.difference(a, b, grid_size=_grid(a, b))


def _swept(lines, radius: float, repairs: Repairs | None = None):
    """The ground discs of ``radius`` sweep along ``lines`` (a point for a zero-length line)."""
    if not lines:
        return Polygon()
    arr = np.asarray([ln if ln.length > 0 else shapely.points(ln.coords[0]) for ln in lines], dtype=object)
    geoms = shapely.buffer(arr, radius, quad_segs=QUAD_SEGS)
    ok = shapely.is_valid(geoms)
    # GEOS may return an invalid buffer for a path that runs over itself: buffer it in pieces
    parts = [*geoms[ok], *(g for i in np.flatnonzero(~ok)
                           for g in path_discs(lines[i], radius, QUAD_SEGS, repairs=repairs))]
    return _union(parts, repairs)


def _union(geoms, repairs: Repairs | None = None):
    """Union; on a floating-point topology failure GEOS rarely meets (an exception or an invalid
    result), on a fine grid (``"union.grid"``), with its inputs made valid if even that fails
    (``"union.make_valid_inputs"``), and the result made valid if it still is not (``"union.make_valid"``)."""
    try:
        merged = shapely.union_all(geoms)
        if merged.is_valid:
            return merged
    except shapely.errors.GEOSException:
        pass
    count(repairs, "union.grid")
    try:
        merged = shapely.union_all(geoms, grid_size=_grid(*geoms))
    except shapely.errors.GEOSException:
        count(repairs, "union.make_valid_inputs")
        merged = shapely.union_all([shapely.make_valid(g) for g in geoms], grid_size=_grid(*geoms))
    if merged.is_valid:
        return merged
    count(repairs, "union.make_valid")
    return shapely.make_valid(merged)


def generate_paths(free_part, radius: float, *, spacing: float | None = None, max_rounds: int = 6,
                   coverable=None, uncovered_budget: float = 0.0, rings=None, repairs: Repairs | None = None):
    """Step 1 (paper 3.1a): contour rings, then Voronoi lines on what is left, repeated.

    Parameters
    ----------
    free_part : Polygon
        One connected part of the free space.
    radius : float
    spacing : float, optional
        Ring spacing, at most 2r (default 2r).
    max_rounds : int
        Rounds of leftover paths before giving up on slivers.
    coverable : Polygon, optional
        What these paths must sweep (default: the part grown by r).
    uncovered_budget : float
        Area that may stay unswept: the smallest leftover pieces up to this
        total get no path (each would cost a spur walked twice).
    rings : list of LineString, optional
        ``contour_rings(free_part, spacing)`` if already computed.
    repairs : Repairs, optional
        Counts the overlay fallbacks (see :mod:`planners.repairs`).

    Returns
    -------
    lines : list of LineString
    kinds : list of str
        ``"contour"`` or ``"medial"`` for each line.
    leftover : Polygon or MultiPolygon
        Coverable area the paths do not sweep.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> lines, kinds, leftover = generate_paths(box(10, 10, 90, 50), 10.0)
    >>> kinds[0], round(leftover.area, 6)
    ('contour', 0.0)
    """
    s = 2.0 * radius if spacing is None else float(spacing)
    if not 0 < s <= 2.0 * radius * (1 + 1e-12):
        raise ValueError(f"spacing must be in (0, 2r] = (0, {2 * radius:g}], got {spacing!r}")
    if coverable is None:
        coverable = shapely.buffer(free_part, radius, quad_segs=QUAD_SEGS)
    lines = contour_rings(free_part, s) if rings is None else list(rings)
    kinds = ["contour"] * len(lines)
    if free_part.area <= 0 and not lines:
        # A free space of zero width: its centre line.
        lines = [free_part] if isinstance(free_part, LineString) else []
    swept = _swept(lines, radius, repairs)
    leftover = _difference(coverable, swept, repairs)
    budget = float(uncovered_budget)
    free_tol = None  # made once for all rounds
    for _ in range(max_rounds):
        target, budget = _spend_budget(leftover, budget)
        if target.is_empty:
            break
        if free_tol is None:
            free_tol = tolerant_free(free_part, radius)
        new = leftover_paths(target, free=free_part, radius=radius,
                             attach=shapely.MultiLineString(lines) if lines else None, free_tol=free_tol,
                             repairs=repairs)
        if not new:
            break
        lines += new
        kinds += ["medial"] * len(new)
        # the new discs off what is left (not the coverable area less the ever larger union of all)
        leftover = _difference(leftover, _swept(new, radius, repairs), repairs)
    return lines, kinds, leftover


def unswept_area(tour: Tour, radius: float, coverable, *, repairs: Repairs | None = None) -> float:
    """Area of ``coverable`` that the sweeping segments of ``tour`` leave unswept.

    Examples
    --------
    >>> import numpy as np
    >>> from shapely.geometry import box
    >>> t = Tour(np.array([[0.0, 5.0], [20.0, 5.0], [20.0, 15.0]]), np.array([True, False]), np.array([0, 1]))
    >>> unswept_area(t, 5.0, box(0, 0, 20, 10))  # the drive along y = 5 sweeps the strip
    0.0
    >>> round(unswept_area(t, 5.0, box(0, 0, 20, 15)), 6)  # the move up does not sweep
    100.0
    """
    c = np.asarray(tour.coords)
    flags = np.asarray(tour.sweeping, dtype=int)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], flags, [0]])))
    runs = [LineString(c[a:b + 1]) for a, b in zip(edges[::2], edges[1::2], strict=True)]
    return float(_difference(coverable, _swept(runs, radius, repairs), repairs).area)


def _spend_budget(leftover, budget: float):
    """Drop the smallest leftover pieces while their total area fits the budget."""
    if budget <= 0 or leftover.is_empty:
        return leftover, budget
    pieces = sorted(getattr(leftover, "geoms", [leftover]), key=lambda g: g.area)
    keep = []
    for g in pieces:
        if g.area <= budget:
            budget -= g.area
        else:
            keep.append(g)
    return shapely.union_all(keep) if keep else Polygon(), budget


def _add_time(timings: dict, name: str, seconds: float) -> None:
    timings[name] = timings.get(name, 0.0) + seconds


@dataclass
class PartGraph:
    """Steps 1-2 for one part of the free space: its path graph before the tour."""

    graph: nx.MultiGraph
    shortcuts: list
    leftover: object
    n_links: int
    estimate: float  # tour length with a greedy matching (an upper bound)


def graph_for_part(free_part, radius: float, *, spacing=None, router=None, timings=None,
                   shortcut_reach: float = 3.0, uncovered_budget: float = 0.0, rings=None,
                   repairs: Repairs | None = None) -> PartGraph:
    """Paths (3.1a), their graph (3.1b) and the links joining its components (3.1c).

    ``rings``: the contour rings for ``spacing`` if already computed (see :func:`generate_paths`).
    """
    timings = {} if timings is None else timings
    t0 = time.perf_counter()
    lines, kinds, leftover = generate_paths(free_part, radius, spacing=spacing,
                                            uncovered_budget=uncovered_budget, rings=rings, repairs=repairs)
    t1 = time.perf_counter()
    g = build_graph(lines, kinds)
    links = component_links(g, free_part, router=router)
    if links:
        g = build_graph([*lines, *links], [*kinds, *["link"] * len(links)])
    shortcuts = shortcut_edges(g, free_part, reach=shortcut_reach * radius)
    estimate = postman_length_estimate(g, shortcuts=shortcuts)
    t2 = time.perf_counter()
    _add_time(timings, "paths", t1 - t0)
    _add_time(timings, "graph", t2 - t1)
    return PartGraph(g, shortcuts, leftover, len(links), estimate)


class PartTour(NamedTuple):
    """What :func:`tour_for_part` returns."""

    tour: Tour
    graph: nx.MultiGraph
    leftover: object  # the coverable area the paths leave unswept
    n_links: int


def tour_for_part(free_part, radius: float, *, timings=None, **options) -> PartTour:
    """Steps 1-3 for one connected part of the free space: paths, graph, links, postman tour (no cuts).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> part = tour_for_part(box(10, 10, 190, 90), 10.0)  # a free space 180 x 80, rings 2r apart
    >>> round(part.leftover.area, 6), part.n_links  # Voronoi lines sweep the rest; two links join them
    (0.0, 2)
    """
    timings = {} if timings is None else timings
    pg = graph_for_part(free_part, radius, timings=timings, **options)
    t = time.perf_counter()
    tour = postman_tour(pg.graph, shortcuts=pg.shortcuts)
    _add_time(timings, "tour", time.perf_counter() - t)
    return PartTour(tour, pg.graph, pg.leftover, pg.n_links)


class _LazyRouter:
    """Builds the free-space router on first use: only start positions and links
    around obstacles need it, and on maps with many curved obstacles it costs."""

    def __init__(self, free, timings: dict):
        self._free, self._timings, self._router = free, timings, None
        self._lock = threading.Lock()  # spacing candidates are built in threads

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        with self._lock:
            if self._router is None:
                t = time.perf_counter()
                self._router = FreeSpaceRouter(self._free)
                self._timings["router"] = time.perf_counter() - t
        return getattr(self._router, name)


# ---------------------------------------------------------------------------
# the steps of plan_sweep
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Request:
    """What plan_sweep was asked, checked."""

    area: Polygon
    k: int
    r: float
    free: object  # the free space, Polygon or MultiPolygon
    cost_model: CostModel
    starts: np.ndarray | None
    start_clearance: float
    factors: tuple  # ring spacings to try, as multiples of r
    coverage: float
    frame: LocalFrame = LocalFrame()  # area, free and starts are in this local frame (see areas.frame)
    speeds: list | None = None  # each robot's speed (None: one speed for all)
    method: str = "kurabayashi1996"


@dataclass
class _PartPlan:
    """The tour of one connected part of the free space."""

    index: int
    part: Polygon
    coverable: Polygon
    tour: Tour
    graph: nx.MultiGraph
    leftover: object
    n_links: int
    lost: float = 0.0
    n_cuts: int = 0


class _Assignment(NamedTuple):
    """One robot's piece of one part's tour."""

    robot: int
    part: int
    piece: Piece


def check_method(method) -> str:
    """``method`` checked: one of :data:`METHODS`.

    Examples
    --------
    >>> check_method("hybrid")
    'hybrid'
    >>> check_method("rings")
    Traceback (most recent call last):
    ...
    ValueError: method must be one of 'kurabayashi1996', 'hybrid', got 'rings'
    """
    if not isinstance(method, str):
        raise TypeError(f"method must be a string, one of {', '.join(map(repr, METHODS))}, got {method!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r}")
    return method


def _check_request(area, n_robots, radius, *, starts, start_clearance, cost_model, spacing, coverage, speed,
                   turn_rate, max_area_ratio, speeds=None, method="kurabayashi1996") -> _Request:
    """Step 0: every argument, before any work; the map moved into its local frame."""
    given = validate_area(area)
    frame = LocalFrame.of(given)
    poly, k, r, free = validate_inputs(frame.to_local(given), n_robots, radius,
                                       max_area_ratio=max_area_ratio, frame=frame)
    speeds, cost_model = check_team_speeds(speeds, k, cost_model, speed, turn_rate)
    start_arr = check_starts(starts, k)
    if start_arr is not None:
        start_arr = frame.points_to_local(start_arr)
    clearance = check_clearance(start_clearance, r)
    if isinstance(coverage, bool) or not isinstance(coverage, (int, float)) or not 0 < coverage <= 1:
        raise ValueError(f"coverage must be a fraction in (0, 1], got {coverage!r}")
    # Ring spacing: 2r leaves corner diamonds that cost spurs; a slightly tighter
    # spacing can be shorter overall, so by default the shortest tour of a few wins.
    if spacing is None or (isinstance(spacing, str) and spacing == "auto"):
        factors = AUTO_SPACING
    elif isinstance(spacing, bool) or not isinstance(spacing, (int, float)) or not 0 < spacing <= 2 * r:
        raise ValueError(f"spacing must be 'auto' or a ring spacing in (0, 2r] = (0, {2 * r:g}], got {spacing!r}")
    else:
        check_work(poly, float(spacing), "spacing", max_area_ratio)
        factors = (float(spacing) / r,)
    return _Request(poly, k, r, free, cost_model, start_arr, clearance, factors, float(coverage), frame, speeds,
                    method)


def _listing(parts, indices, frame: LocalFrame) -> str:
    reps = {i: frame.to_map(parts[i].representative_point()) for i in indices}
    # coordinates to a hundredth of a unit whatever their size (a map in UTM coordinates)
    return "; ".join(f"part {i}: area {parts[i].area:.4g}, at ({reps[i].x:.2f}, {reps[i].y:.2f})" for i in indices)


def _robots_for_parts(req: _Request, parts, router) -> tuple[np.ndarray | None, Entries | None]:
    """Step 1: which robots may serve which part of the free space (the part each enters, or None),
    and the entries of starts outside it (:mod:`planners.starts`)."""
    k, r = req.k, req.r
    part_of = entries = None
    if req.starts is not None:
        entries = enter_in_map_terms(req.area, r, req.starts, router, req.frame, clearance=req.start_clearance)
        part_of = entries.part_of
    if len(parts) <= 1:
        return part_of, entries
    if part_of is None and k < len(parts):
        raise ValueError(
            f"for radius {r:g} the free space splits into {len(parts)} parts (a passage is at most "
            f"2r = {2 * r:g} wide) and {k} robots can sweep at most {k} of them; unreached: "
            f"{_listing(parts, range(k, len(parts)), req.frame)}. Use n_robots >= {len(parts)} or a smaller radius"
        )
    if part_of is not None:
        missing = sorted(set(range(len(parts))) - set(part_of.tolist()))
        if missing:
            raise ValueError(
                f"for radius {r:g} the free space splits into {len(parts)} parts and no robot starts in "
                f"{len(missing)} of them ({_listing(parts, missing, req.frame)}); {len(parts)} robots are needed, one "
                f"starting in each part"
            )
    return part_of, entries


def _layouts(part, req: _Request, repairs: Repairs):
    """The path layouts tried for one part: ``(spacing factor, lines)``, the rings for each spacing,
    and for ``method="hybrid"`` also each number of headland rings with the interior's lanes
    (:func:`planners.hybrid.hybrid_paths`; its medial axes' fallbacks counted in ``repairs``)."""
    r = req.r
    levels = {}
    for f in req.factors:
        # the offsets once: the rings of each level, and the regions inside the hybrid's headland rings
        levels[f] = ring_levels(part, f * r)
        yield f, [ring for _, rings in levels[f] for ring in rings]
    if req.method == "hybrid":
        for f in req.factors:
            for n in HYBRID_RINGS:
                # one headland ring is the same at every spacing; with no interior left the layout is the rings'
                if n > len(levels[f]) or (n == 1 and f != req.factors[0]):
                    continue
                region = levels[f][n - 1][0]  # interior(part, r, n, f * r)'s region
                ground = shapely.buffer(region, -r, quad_segs=QUAD_SEGS)
                if not ground.is_empty:
                    headland = [ring for _, rings in levels[f][:n] for ring in rings]
                    yield f, headland + interior_paths(region, ground, r, repairs=repairs)


def _candidates(part, req: _Request, router, budget: float, timings: dict, repairs: Repairs) -> list[PartGraph]:
    """Step 2: the path graph for each ring spacing (one per spacing, in the order tried)."""
    r = req.r
    keys, todo = [], {}
    t = time.perf_counter()
    for f, rings in _layouts(part, req, repairs):
        # everything after the rings depends on the rings alone: spacings that give the same
        # rings (the offsets vanish after the same ring) give the same graph
        key = tuple(shapely.to_wkb(np.asarray(rings, dtype=object)).tolist()) if rings else ()
        keys.append(key)
        todo.setdefault(key, (f, rings))
    _add_time(timings, "paths", time.perf_counter() - t)

    def build(item):
        f, rings = item
        own: dict[str, float] = {}
        pg = graph_for_part(part, r, spacing=f * r, router=router, timings=own, uncovered_budget=budget,
                            rings=rings, repairs=repairs)
        return pg, own

    # The candidates are independent and GEOS releases the GIL: build them side by side.
    workers = min(len(todo), os.cpu_count() or 1)
    if workers > 1:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            built = list(pool.map(build, todo.values()))
    else:
        built = [build(item) for item in todo.values()]
    for _, own in built:
        for name, v in own.items():
            _add_time(timings, name, v)
    by_rings = {key: pg for key, (pg, _) in zip(todo, built, strict=True)}
    return [by_rings[key] for key in keys]


def _pick_candidate(cands: list[PartGraph]) -> PartGraph:
    """Step 3: the spiral cuts shorten the links and spurs of a wide spacing most: among tours
    within SPACING_TIE of the shortest, the widest spacing (listed first) wins."""
    shortest = min(c.estimate for c in cands)
    return next(c for c in cands if c.estimate <= shortest * (1 + SPACING_TIE))


def _cut_tour(best: PartGraph, part, r: float, budget: float, coverable, timings: dict, repairs: Repairs):
    """Step 4: the postman tour, shortened by spiral cuts within what the budget leaves.

    Returns ``(tour, lost, n_cuts)``.
    """
    t = time.perf_counter()
    h, ends = eulerian_multigraph(best.graph, shortcuts=best.shortcuts)
    t1 = time.perf_counter()
    # What the budget leaves after the unswept slivers pays for spiral cuts.
    h_cut, lost, n_cuts = spiral_cuts(h, part, r, budget=max(budget - best.leftover.area, 0.0), ends=ends,
                                      coverable=coverable, repairs=repairs)
    t2 = time.perf_counter()
    tour = euler_tour(h_cut, ends)
    if n_cuts:
        # Each cut's loss is measured in a window around it; the whole cut tour is checked once,
        # on what its sweeping segments alone sweep, and the uncut tour kept if it falls short
        # (the designed check, not a repair).
        missing = unswept_area(tour, r, coverable, repairs=repairs)
        if missing > budget * (1 + 1e-9):
            lost, n_cuts = 0.0, 0
            tour = euler_tour(h, ends)
        else:
            lost = missing - best.leftover.area
    _add_time(timings, "tour", (t1 - t) + (time.perf_counter() - t2))
    _add_time(timings, "spiral", t2 - t1)
    return tour, lost, n_cuts


def _plan_part(index: int, part, req: _Request, router, timings: dict, repairs: Repairs) -> _PartPlan:
    """Steps 2-4 for one connected part of the free space."""
    coverable = shapely.buffer(part, req.r, quad_segs=QUAD_SEGS)
    budget = (1.0 - req.coverage) * coverable.area
    cands = _candidates(part, req, router, budget, timings, repairs)
    if req.method == "hybrid":
        # the spiral cuts shorten the layouts by very different amounts (a medial line linked to the
        # rings loses its link walked twice): the paper's pick and the best hybrid layout are both cut
        nf = len(req.factors)
        best, (tour, lost, n_cuts) = _shortest_cut(_finalists(cands[:nf], cands[nf:]), part, req.r, budget,
                                                   coverable, timings, repairs)
    else:
        best = _pick_candidate(cands)
        tour, lost, n_cuts = _cut_tour(best, part, req.r, budget, coverable, timings, repairs)
    return _PartPlan(index, part, coverable, tour, best.graph, best.leftover, best.n_links, lost, n_cuts)


def _finalists(rings: list[PartGraph], hybrids: list[PartGraph]) -> list[PartGraph]:
    """The paper's pick among the ring layouts, then the hybrid layout of least estimate (if any)."""
    return [_pick_candidate(rings), *([min(hybrids, key=lambda c: c.estimate)] if hybrids else [])]


def _shortest_cut(cands: list[PartGraph], part, r: float, budget: float, coverable, timings: dict,
                  repairs: Repairs):
    """The candidate whose cut tour is shortest (the first listed on a tie), with that cut tour."""
    best = None
    seen: set[int] = set()
    for pg in cands:
        if id(pg) in seen:  # spacings that gave the same rings share one candidate
            continue
        seen.add(id(pg))
        cut = _cut_tour(pg, part, r, budget, coverable, timings, repairs)
        if best is None or cut[0].length < best[1][0].length * (1 - 1e-12):
            best = (pg, cut)
    return best


def _allocate(makespan_of, n_parts: int, k: int) -> list[int]:
    """Robots per part minimising the largest part makespan (greedy is optimal: each
    part's makespan is non-increasing in its robot count)."""
    counts = [1] * n_parts
    spans = [makespan_of(i, 1) for i in range(n_parts)]
    for _ in range(k - n_parts):
        i = int(np.argmax(spans))
        trial = makespan_of(i, counts[i] + 1)
        if trial >= spans[i] - 1e-12:
            # one more robot does not help the worst part: nothing else can
            break
        counts[i] += 1
        spans[i] = trial
    return counts


def _split_among_robots(part_plans: list[_PartPlan], req: _Request, part_of, entries: Entries | None,
                        router) -> list[_Assignment]:
    """Step 5: the min-max cut of each part's tour among its robots (paper 3.2)."""
    cm = req.cost_model
    if req.starts is not None:
        assignment = []
        for i, pp in enumerate(part_plans):
            members = np.flatnonzero(part_of == i)
            speeds = None if req.speeds is None else [req.speeds[m] for m in members]
            pieces = split_tour(pp.tour, len(members), cost_model=cm, starts=req.starts[members],
                                approach=entries.approach(router, members), speeds=speeds)
            assignment += [_Assignment(int(members[p.robot]), i, p) for p in pieces]
        return assignment
    if req.speeds is not None:
        return _split_by_speed(part_plans, req)
    cache: dict[tuple[int, int], list[Piece]] = {}

    def pieces_of(part: int, n: int) -> list[Piece]:
        if (part, n) not in cache:
            cache[(part, n)] = split_tour(part_plans[part].tour, n, cost_model=cm)
        return cache[(part, n)]

    def makespan_of(part: int, n: int) -> float:
        return max(p.cost(cm) for p in pieces_of(part, n))

    # one part takes every robot (its makespan does not grow with more of them)
    counts = [req.k] if len(part_plans) == 1 else _allocate(makespan_of, len(part_plans), req.k)
    parts = [i for i, n in enumerate(counts) for _ in range(n)]
    pieces = [p for i, n in enumerate(counts) for p in pieces_of(i, n)]
    return [_Assignment(robot, i, p) for robot, (i, p) in enumerate(zip(parts, pieces, strict=True))]


def _split_by_speed(part_plans: list[_PartPlan], req: _Request) -> list[_Assignment]:
    """Step 5 for robots of different speeds and no starts: one part takes every robot (the
    exact time-balanced cut and order); several parts get robots fastest first, each to the
    part that would finish last (a heuristic), and each part's robots share its tour by time."""
    cm, k, speeds = req.cost_model, req.k, np.asarray(req.speeds)
    if len(part_plans) == 1:
        return [_Assignment(p.robot, 0, p) for p in split_tour(part_plans[0].tour, k, cost_model=cm,
                                                              speeds=req.speeds)]
    models = speed_models(cm, req.speeds)
    fastest = [int(i) for i in np.argsort(-speeds, kind="stable")]
    members: list[list[int]] = [[] for _ in part_plans]
    by_size = sorted(range(len(part_plans)), key=lambda i: -part_plans[i].tour.length)
    for i, robot in zip(by_size, fastest, strict=False):
        members[i].append(robot)

    def pieces_of(i):
        return split_tour(part_plans[i].tour, len(members[i]), cost_model=cm, speeds=speeds[members[i]].tolist())

    def time_of(i, pieces):
        return max(p.cost(models[members[i][p.robot]]) for p in pieces)

    pieces = {i: pieces_of(i) for i in range(len(part_plans))}
    for robot in fastest[len(part_plans):]:
        worst = max(range(len(part_plans)), key=lambda i: time_of(i, pieces[i]))
        members[worst].append(robot)
        pieces[worst] = pieces_of(worst)
    return [_Assignment(members[i][p.robot], i, p) for i in range(len(part_plans)) for p in pieces[i]]


def _diagnostics(req: _Request, part_plans: list[_PartPlan], assignment: list[_Assignment], coverable,
                 timings: dict, repairs: Repairs) -> dict:
    """Step 6: what the plan reports beside its paths."""
    r, k = req.r, req.k
    cov_a = float(coverable.area)
    leftover_area = float(sum(pp.leftover.area + pp.lost for pp in part_plans))
    return {
        "n_parts": len(part_plans),
        "robots_per_part": [sum(1 for a in assignment if a.part == j) for j in range(len(part_plans))],
        "part_tour_lengths": [pp.tour.length for pp in part_plans],
        "coverable_area": cov_a,
        "work_area": float(req.area.area),
        "uncovered_area": leftover_area,
        "coverage": 1.0 - leftover_area / cov_a if cov_a > 0 else 1.0,
        "area_bound_tour": area_bound(cov_a, r, 1),
        "area_bound_makespan": area_bound(cov_a, r, k),
        # Ground within reach of a wall is swept only from the C-space edge itself, so a
        # near-complete sweep drives (almost) all of it: a second lower bound on T.
        "boundary_bound_tour": float(req.free.boundary.length),
        "graph_nodes": sum(pp.graph.number_of_nodes() for pp in part_plans),
        "graph_edges": sum(pp.graph.number_of_edges() for pp in part_plans),
        "links": sum(pp.n_links for pp in part_plans),
        "spiral_cuts": sum(pp.n_cuts for pp in part_plans),
        "start_clearance": req.start_clearance,
        "repairs": repairs.as_dict(),
        "timings": timings,
        "method": req.method,
    }


def plan_sweep(
    area,
    n_robots: int,
    radius: float,
    *,
    starts=None,
    start_clearance: float = 0.0,
    cost_model: CostModel | None = None,
    spacing: float | str = "auto",
    coverage: float = 0.9995,
    speed: float | None = None,
    turn_rate: float | None = None,
    max_area_ratio: float = MAX_AREA_RATIO,
    speeds=None,
    radii=None,
    avoid_conflicts: bool = True,
    robot_radius: float | None = None,
    method: str = "kurabayashi1996",
    body_free_space=None,
) -> Plan:
    """Plan a cooperative sweep of ``area`` by ``n_robots`` discs of radius ``radius``.

    Parameters
    ----------
    area : shapely.geometry.Polygon
        The work area; its holes are obstacles.
    n_robots : int
        Number of robots k >= 1.
    radius : float
        Radius r of the sweeping disc, in map units.
    starts : array_like of shape (k, 2), optional
        Robot start positions: anywhere inside the area at least
        ``start_clearance`` from every wall (see :mod:`planners.starts`). Each
        robot's cost then includes its travel to the start of its piece: from a
        start closer than r to a wall, first the shortest way into the free
        space (inside the body's free space), then inside the free space.
    start_clearance : float
        The least distance from a start to a wall, in [0, r): the robot body's
        radius (default 0: anywhere strictly inside the area).
    cost_model : CostModel, optional
        How to weigh sweeping, moving and turning (default: the paper's length).
    spacing : float or "auto"
        Distance between contour rings, at most 2r. ``"auto"`` (default) tries
        :data:`AUTO_SPACING` and keeps the shortest tour (the widest spacing within :data:`SPACING_TIE`).
    coverage : float
        Fraction of the coverable area the paths must sweep, in (0, 1]. Below 1
        the smallest leftover slivers, each of which would cost a spur walked
        twice, are left; the default keeps a margin above 99.9 %.
    speed, turn_rate : float, optional
        Shorthand for ``cost_model=CostModel.time(speed, turn_rate)``: balance
        completion time (length/speed + turning/turn_rate) instead of length.
    max_area_ratio : float
        The largest work area / r² (and area / spacing²) planned: the work grows
        faster than that ratio (:data:`planners.inputs.MAX_AREA_RATIO`, the
        default, takes about a minute). Raise it to plan larger problems.
    speeds : sequence of float, optional
        Each robot's speed (map units per second), for a mixed team: one tour at
        ``radius``, cut so that the largest *time* is least, and which robot takes
        which piece searched too (:func:`planners.split.split_tour`; exact for a
        team of up to 6 robots without starts). Robot i's time is the cost model's
        lengths at its speed plus its turning: ``turn_rate`` may be given (not
        ``speed``). ``plan.times`` gives each robot's planned time.
    radii : sequence of float, optional
        Each robot's sweep radius. When they differ the area is split into one
        region per radius, each swept at its own radius (:func:`planners.mixed.plan_mixed`);
        ``radius`` must then be None or ``min(radii)``.
    avoid_conflicts : bool
        Write waits into the plan so that no two robots' bodies come closer than
        ``2 * robot_radius`` at the same time (default; :func:`planners.conflicts.resolve_conflicts`).
        ``plan.makespan`` then includes the waits, and ``diagnostics["conflicts"]`` says what they cost.
        First the cut points, the pieces' directions and (with ``starts``) which robot drives which
        piece are searched for the layout whose makespan *with* its waits is smallest
        (``resolve_conflicts(layout=True)``): a piece may then be driven backwards
        (``plan.pieces[i].reverse``) and a cut lie off the min-max optimum, whose makespan stays in
        ``diagnostics["conflicts"]["makespan_before"]``.
    robot_radius : float, optional
        The body radius kept apart (default ``start_clearance`` if it is > 0, else
        0.6 r, the environment's default body).
    method : {"kurabayashi1996", "hybrid"}
        The path layout. ``"kurabayashi1996"`` (default): the paper's contour
        rings at each spacing tried, the shortest estimated tour kept.
        ``"hybrid"``: also headlands and swaths (:mod:`planners.hybrid`: 1-3
        rings along the walls, the interior swept by lanes or its medial axis);
        the paper's pick and the hybrid layout of least estimate are both cut
        (spiral cuts) and the shorter tour is kept, so it is never longer than
        the paper's; planning takes 2-5 times longer.
        Not with differing ``radii``.

    body_free_space : Polygon or MultiPolygon, optional
        With starts and ``avoid_conflicts``: where the robots' centres may drive when they
        leave a depot packed together (:func:`planners.depot.leave_depot`: the order they
        leave in, their ways out round the robots still standing, ``diagnostics["depot"]``;
        a changed way out is the repair ``depot_way_out``). Default: the free space of a
        disc of radius ``start_clearance`` (the area for 0).

    Returns
    -------
    Plan
        ``plan.paths`` (k LineStrings in driving order), ``plan.costs``,
        ``plan.sweep_lengths``, ``plan.deadhead_lengths``, ``plan.tour_length``,
        ``plan.makespan`` and ``plan.diagnostics`` (``"repairs"``: the
        result-changing geometry fallbacks that happened, see :mod:`planners.repairs`).

    Raises
    ------
    TypeError, ValueError
        For bad input (see :func:`planners.inputs.validate_inputs`), a problem
        larger than ``max_area_ratio``, starts the body does not fit at or that
        reach no part of the free space (the message names the robots), and when
        the free space splits into more parts than there are robots (or than
        there are robots starting in them).

    Examples
    --------
    >>> from areas import builtin_map
    >>> plan = plan_sweep(builtin_map("kurabayashi1996"), 5, 15.0)
    >>> len(plan.paths), plan.makespan <= plan.tour_length / 5 + 1e-9
    (5, True)
    >>> plan.diagnostics["repairs"]
    {}
    """
    t_start = time.perf_counter()
    check_method(method)
    check_bool(avoid_conflicts, "avoid_conflicts")
    if body_free_space is not None and not isinstance(body_free_space, (Polygon, MultiPolygon)):
        raise TypeError(f"body_free_space must be a shapely Polygon or MultiPolygon (where the robots' centres may "
                        f"be), got {type(body_free_space).__name__}")
    if robot_radius is not None:
        check_number(robot_radius, "robot_radius", minimum=0.0)
    if radii is not None:
        k = check_robots(n_robots)
        radii = check_per_robot(radii, k, "radii")
        if radius is not None and check_number(radius, "radius") != min(radii):
            raise ValueError(f"radius = {radius!r} and radii = {radii}: with radii, give radius=None (or "
                             f"min(radii) = {min(radii):g})")
        if len(set(radii)) > 1:
            from .mixed import plan_mixed

            if method != "kurabayashi1996":
                raise ValueError(f"method={method!r} is not available with differing radii (the mixed planner "
                                 f"lays its own rings per strip): use method='kurabayashi1996'")

            # a map far from the origin: planned in its local frame (areas.frame), as below
            frame = LocalFrame.of(validate_area(area))
            if not frame.is_identity:
                area = frame.to_local(validate_area(area))
                starts = None if starts is None else frame.points_to_local(check_starts(starts, k))
            body = body_radius(robot_radius, check_clearance(start_clearance, min(radii)), min(radii))
            mixed = plan_to_map(plan_mixed(area, radii, speeds=speeds, starts=starts, start_clearance=start_clearance,
                                          cost_model=cost_model, spacing=spacing, coverage=coverage, speed=speed,
                                          turn_rate=turn_rate, max_area_ratio=max_area_ratio,
                                          robot_radius=float(body) if avoid_conflicts and k > 1 else None), frame)
            return mixed
        radius = radii[0]
    req = _check_request(area, n_robots, radius, starts=starts, start_clearance=start_clearance,
                         cost_model=cost_model, spacing=spacing, coverage=coverage, speed=speed,
                         turn_rate=turn_rate, max_area_ratio=max_area_ratio, speeds=speeds, method=method)
    body = body_radius(robot_radius, req.start_clearance, req.r)
    timings: dict[str, float] = {}
    repairs = Repairs()
    router = _LazyRouter(req.free, timings)
    parts = free_parts(req.free)
    part_of, entries = _robots_for_parts(req, parts, router)
    part_plans = [_plan_part(i, part, req, router, timings, repairs) for i, part in enumerate(parts)]

    t = time.perf_counter()
    assignment = _split_among_robots(part_plans, req, part_of, entries, router)
    paths, l1, l2, turn = [LineString()] * req.k, [0.0] * req.k, [0.0] * req.k, [0.0] * req.k
    on_tour: list[PathPiece | None] = [None] * req.k
    for a in assignment:
        paths[a.robot] = robot_path(part_plans[a.part].tour, a.piece)
        if not a.piece.idle:
            on_tour[a.robot] = PathPiece(a.part, a.piece.start, a.piece.end)
        l1[a.robot] = float(a.piece.sweep_length)
        l2[a.robot] = float(a.piece.deadhead_length)
        turn[a.robot] = float(a.piece.turning)
    timings["split"] = time.perf_counter() - t

    # one part: its coverable area is the map's (the same buffer of the same free space)
    coverable = part_plans[0].coverable if len(parts) == 1 else coverable_region(req.area, req.r)
    timings["total"] = time.perf_counter() - t_start
    diagnostics = _diagnostics(req, part_plans, assignment, coverable, timings, repairs)
    plan = Plan(
        paths=paths,
        sweep_lengths=l1,
        deadhead_lengths=l2,
        turning=turn,
        radius=req.r,
        cost_model=req.cost_model,
        tours=tuple(pp.tour for pp in part_plans),
        starts=None if req.starts is None else [tuple(map(float, s)) for s in req.starts],
        diagnostics=diagnostics,
        graph=part_plans[0].graph if len(part_plans) == 1 else [pp.graph for pp in part_plans],
        pieces=tuple(on_tour),
        area=req.area,
        router=router,
        speeds=req.speeds,
        radii=radii,
    )
    bound = diagnostics["area_bound_tour"]
    plan.diagnostics["tour_over_bound"] = plan.tour_length / bound if bound else None
    if avoid_conflicts and req.k > 1:
        t = time.perf_counter()
        # the cut points, directions and (with starts) assignment first, waits for what is left
        approach = None if entries is None else entries.approach(router, np.arange(req.k))
        plan = resolve_conflicts(plan, body, layout=True, approach=approach)
        timings["conflicts"] = time.perf_counter() - t
        # robots packed at a depot: the order they leave in, their ways out clear of those still there
        return leave_depot(plan_to_map(plan, req.frame), body, body_free_space)
    return plan_to_map(plan, req.frame)
