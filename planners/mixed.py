"""Mixed teams: robots of different sweep radii share the work area by regions.

Robots with different sweep widths cannot share one set of contour paths (the
rings of a disc of radius r lie 2r apart in its own free space). So the area is
cut into one region per radius (the robots of one radius form a *class*), each
region is swept by its class at its own radius, and the regions are balanced by
their planned times. Two kinds of regions are tried, and the plan that finishes
first (with the waits that keep the bodies apart) is kept.

The band (two classes): the narrow class drives stretches of its outermost ring,
along the walls, through the corners that only its disc reaches (a wide disc
cannot reach into a room's corner); the wide class sweeps the rest as a work area
of its own, its rings starting r_w off the band. The band's length is balanced by
the planned times (a scan, then finer steps). Along the walls the rings of both
classes lie side by side as in one contour plan, so the band costs little extra
boundary, and the narrow robots sweep the corners on their way instead of driving
out to each:

    _band_marks       the narrow rings, and where on them lie the corners only the narrow disc reaches
    _band_arcs        each ring with marks less its largest gap between marks, lengthened or shortened
    _plan_band        the wide class inside (rings off the band), the narrow class on the band and the rest
    _best_band        the band length that finishes first

Strips across the area (any number of classes):

    classes           robots grouped by radius, largest first
    _layout           which class takes which strip (LAYOUTS: each is tried, the plan that finishes first kept)
    _cut_positions    strips across the area's longer side, with areas in proportion to the shares
    _class_tour       per class: contour rings of (its free space within its strip), then Voronoi
                      lines and spurs on what they leave of its target, links, postman tour, spiral cuts
    split_tour        the class's tour among its robots, by time (planners.split, with speeds)
    iterate           each share times (mean time / class time), keep the plan that finishes first

Every robot drives only inside its own free space ``area.buffer(-r_i)``: the rings
lie in the free space's share of the strip, the spurs and links in the free space.
A strip's own edge is no wall: its rings run along it and sweep r beyond, so the
regions overlap and no ground is lost at a cut. Ground that only a smaller disc
can reach (a corner of a wide robot's strip) is the smallest class's: its target
is everything the team can reach (``coverable_region(area, min r)``) that the
other classes' targets leave. On a map with many convex corners (``office``: 20)
that tour to the corners, not the area, decides the narrow robots' time.

How good is it? On ``kurabayashi1996`` with radii (15, 15, 10) the band plans 1.25x the
capability bound, waits included (the strips 1.86x). The capability bound: a disc of radius r_i at speed v_i sweeps
at most ``2 r_i v_i`` of new ground per second, so the team needs at least
``coverable / sum(2 r_i v_i)`` (``plan.diagnostics["capability_bound"]``; the
plan's ``"time_over_bound"`` says how far it is). The simple alternative, one
tour at the smallest radius cut by time among all robots, ignores the wide
robots' width (see ``benchmarks/teams.py --part mixed``). A second bound limits maps with
many corners: the narrow robots must visit every corner only they reach, so the team needs
at least the shortest tree through those corners in the free space over the narrow robots'
speed (``"corner_bound"``, :func:`_corner_bound`; with radii 15 15 10 on ``cross`` 2.28x the
capability bound, on ``office`` 2.36x: there no plan that keeps each robot in its own free
space comes within 1.3x).

Examples
--------
>>> from shapely.geometry import box
>>> plan = plan_mixed(box(0, 0, 200, 100), [15.0, 10.0], iterations=1)
>>> plan.radii, round(plan.diagnostics["coverage"], 4) >= 0.999
([15.0, 10.0], True)
"""

from __future__ import annotations

import dataclasses
import functools
import time
from dataclasses import dataclass
from typing import NamedTuple

import networkx as nx
import numpy as np
import shapely
import shapely.ops
from shapely.geometry import LineString, Polygon, box

from areas import QUAD_SEGS, free_parts, free_space
from areas.checks import check_fraction, check_int, check_number

from .contours import contour_rings, polygon_rings
from .graph import build_graph
from .inputs import MAX_AREA_RATIO, check_per_robot, check_starts, check_team_speeds, validate_inputs
from .pipeline import (
    AUTO_SPACING,
    PartGraph,
    _cut_tour,
    _difference,
    _LazyRouter,
    _pick_candidate,
    _spend_budget,
    _swept,
    _union,
    generate_paths,
)
from .plan import CostModel, Plan, Tour
from .postman import component_links, postman_length_estimate, shortcut_edges
from .repairs import Repairs, count
from .split import robot_path, speed_models, split_tour
from .starts import check_clearance, enter_free_space

__all__ = ["ALL_LAYOUTS", "LAYOUTS", "MIXED_ITERATIONS", "plan_mixed"]

#: Rounds of re-balancing the regions by their planned times.
MIXED_ITERATIONS = 3


@dataclass
class _Class:
    """The robots of one sweep radius."""

    radius: float
    members: list[int]
    speeds: list[float]
    free: object  # its free space, one part
    coverable: object
    router: object
    starts: object = None  # its robots' start positions, (n, 2), or None
    approach: object = None  # their travel into and through its free space (planners.starts)


@dataclass
class _ClassPlan:
    tour: Tour
    pieces: list
    time: float
    target_area: float


class _Candidate(NamedTuple):
    """One layout's best plan of the classes, before it is assembled into a Plan (:func:`_assemble`)."""

    time: float  # its makespan without waits
    shares: list  # each class's share of the ground (the band: of the target area)
    cuts: list  # the strips' cut positions (none for the band)
    plans: list  # per class, its _ClassPlan
    layout: object  # which class sweeps each strip (list of class indices), or "band"
    repairs: Repairs
    name: str  # the layout's name: one of ALL_LAYOUTS
    band_length: float | None = None


class _NothingToSweep(ValueError):
    """A layout leaves a class nothing to sweep (the corners layout on a map without corners): it is skipped."""


def _classes(area, radii, speeds, timings) -> tuple[list[_Class], int]:
    """The classes, largest radius first, and how many parts of wider classes' free spaces were left over.

    A wider class whose free space falls apart (a passage only a narrower disc passes) sweeps its
    largest part; the others are left to the narrowest class (its target is everything the team
    reaches that the other classes' targets leave), counted as the repair ``"mixed.free_part_left"``.
    The narrowest class must have one connected free space.
    """
    out, left = [], 0
    r_min = min(radii)
    for r in sorted(set(radii), reverse=True):
        members = [i for i, ri in enumerate(radii) if ri == r]
        free = free_space(area, r)
        parts = free_parts(free)
        if not parts or (len(parts) > 1 and r == r_min):
            raise ValueError(
                f"for radius {r:g} the free space is {'empty' if not parts else f'{len(parts)} parts'}; "
                f"mixed radii are planned on one connected free space for the smallest radius (a wider radius "
                f"may have several: its largest part is its robots', the rest the smallest radius's): use a "
                f"smallest radius whose disc passes every passage (at most half the narrowest passage)"
            )
        if len(parts) > 1:
            left += len(parts) - 1
            parts = [max(parts, key=lambda g: g.area)]
        out.append(_Class(r, members, [speeds[i] for i in members], parts[0],
                          shapely.buffer(parts[0], r, quad_segs=QUAD_SEGS), _LazyRouter(parts[0], timings)))
    return out, left


def _cut_positions(area, shares, axis: int) -> list[float]:
    """Where to cut the area across ``axis`` so that the strips' areas follow ``shares``."""
    minx, miny, maxx, maxy = area.bounds
    lo0, hi0 = (minx, maxx) if axis == 0 else (miny, maxy)
    total = area.area

    def below(x):
        b = (minx - 1, miny - 1, x, maxy + 1) if axis == 0 else (minx - 1, miny - 1, maxx + 1, x)
        return shapely.clip_by_rect(area, *b).area

    cuts = []
    for target in np.cumsum(shares)[:-1] * total:
        lo, hi = lo0, hi0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if below(mid) < target else (lo, mid)
        cuts.append(0.5 * (lo + hi))
    return cuts


def _strip(area, a: float, b: float, axis: int):
    minx, miny, maxx, maxy = area.bounds
    pad = max(maxx - minx, maxy - miny)
    return box(a, miny - pad, b, maxy + pad) if axis == 0 else box(minx - pad, a, maxx + pad, b)


def _wall_paths(leftover, free, r: float, budget: float, repairs: Repairs):
    """Paths for leftover pieces that no Voronoi line or spur in the free space reaches.

    A corner of a wider robot's strip (ground only a smaller disc touches) lies
    against the walls, where the only covering disc centres are on the free
    space's boundary: the stretches of that boundary within r of the piece
    sweep all of it that the disc can touch. Returns ``(lines, leftover)``.
    """
    target, _ = _spend_budget(leftover, budget)
    pieces = [g for g in getattr(target, "geoms", [target]) if g.area > 1e-4 * r * r]
    if not pieces:
        return [], leftover
    near = shapely.intersection(shapely.boundary(free), shapely.buffer(shapely.union_all(pieces), r * (1 + 1e-6)))
    merged = shapely.line_merge(near) if not near.is_empty else near
    lines = [g for g in getattr(merged, "geoms", [merged]) if isinstance(g, LineString) and g.length > 0]
    if not lines:
        return [], leftover
    return lines, _difference(leftover, _swept(lines, r, repairs), repairs)


def _largest_component(g: nx.MultiGraph):
    """The component of the path graph with the most length, and what the others would have swept.

    The router refuses a link to a path that touches the free space's boundary only within
    rounding (a spur's tip at a wall); such a path is dropped (counted as ``"mixed.unlinked_path"``)
    and its ground left unswept rather than failing the plan (the plan's coverage is measured on
    the paths it keeps).
    """
    comps = list(nx.connected_components(g))
    weight = [sum(d["weight"] for _, _, d in g.subgraph(c).edges(data=True)) for c in comps]
    keep = comps[int(np.argmax(weight))]
    dropped = sum(g.subgraph(c).number_of_edges() for c in comps if c is not keep)
    return g.subgraph(keep).copy(), dropped


def _strip_rings(cl: _Class, strip):
    """The rings of a class's free space inside ``strip``, for each spacing factor.

    ``strip`` is the class's strip already narrowed by r at its cuts (:func:`_plan_classes`'
    ``inner``): the rings along a cut then sweep up to the cut and not r beyond it, into the
    neighbour's strip (the small diamonds left where a cut meets a wall get spurs like any
    other leftover).
    """
    own = shapely.intersection(cl.free, strip)
    return lambda f: [] if own.is_empty else contour_rings(own, f * cl.radius)


def _class_tour(cl: _Class, rings_of, target, coverage: float, factors, timings: dict, repairs: Repairs):
    """One class's tour: its rings (``rings_of(spacing factor)``), then what they leave of ``target``."""
    r = cl.radius
    budget = (1.0 - coverage) * target.area
    cands = []
    for f in factors:
        rings = rings_of(f)
        t = time.perf_counter()
        lines, kinds, leftover = generate_paths(cl.free, r, spacing=f * r, coverable=target, uncovered_budget=budget,
                                                rings=rings, repairs=repairs)
        walls, leftover = _wall_paths(leftover, cl.free, r, budget, repairs)
        lines, kinds = [*lines, *walls], [*kinds, *["medial"] * len(walls)]
        if not lines:
            raise _NothingToSweep(f"the region of the robots of radius {r:g} holds nothing they can sweep")
        g = build_graph(lines, kinds)
        links = component_links(g, cl.free, router=cl.router)
        if links:
            g = build_graph([*lines, *links], [*kinds, *["link"] * len(links)])
        if nx.number_connected_components(g) > 1:
            g, dropped = _largest_component(g)
            count(repairs, "mixed.unlinked_path", dropped)
        shortcuts = shortcut_edges(g, cl.free, reach=3.0 * r)
        cands.append(PartGraph(g, shortcuts, leftover, len(links), postman_length_estimate(g, shortcuts=shortcuts)))
        timings["paths"] = timings.get("paths", 0.0) + time.perf_counter() - t
    best = _pick_candidate(cands)
    tour, lost, _ = _cut_tour(best, cl.free, r, budget, target, timings, repairs)
    return tour, best.leftover.area + lost


#: The strip layouts tried (see :func:`_layout`).
LAYOUTS = ("ends", "end", "corners")
#: Every layout: the band (:func:`_plan_band`) and the strips.
ALL_LAYOUTS = ("band", *LAYOUTS)


def _layout(n_classes: int, kind: str) -> list[int]:
    """Which class sweeps each strip, in order across the area (classes largest radius first).

    ``"end"``: one strip per class, the smallest radius last; ``"ends"``: the smallest radius at
    both ends (it then holds the area's far corners, which only its disc reaches, instead of
    driving out to them); ``"corners"``: no strip for the smallest radius, which sweeps only what
    the wider discs cannot reach (the corners), the others sharing the whole area.
    """
    last = n_classes - 1
    if n_classes == 1:
        return [0]
    if kind == "ends":
        return [last, *range(last), last]
    if kind == "corners":
        return list(range(last))
    return list(range(n_classes))


def _plan_classes(area, classes, shares, layout, axis, cov_min, cost_model, coverage, factors, timings, repairs):
    last = len(classes) - 1
    strip_shares = np.array([shares[c] / layout.count(c) for c in layout])
    strip_shares = strip_shares / strip_shares.sum()
    cuts = _cut_positions(area, strip_shares, axis)
    edges = [-1e300, *cuts, 1e300]
    strips = [_strip(area, edges[i], edges[i + 1], axis) for i in range(len(layout))]
    # the rings stay r inside a cut: they then sweep up to it, not r beyond into the neighbour's strip
    inner = [_strip(area, edges[i] + (classes[c].radius if i > 0 else 0.0),
                    edges[i + 1] - (classes[c].radius if i < len(layout) - 1 else 0.0), axis)
             for i, c in enumerate(layout)]
    own = {c: shapely.union_all([inner[i] for i, ci in enumerate(layout) if ci == c]) for c in range(len(classes))}
    targets = {c: shapely.intersection(classes[c].coverable,
                                       shapely.union_all([strips[i] for i, ci in enumerate(layout) if ci == c]))
               for c in range(last)}
    # the smallest disc's class takes all the rest it can reach
    targets[last] = (_difference(cov_min, _union(list(targets.values()), repairs), repairs) if last
                     else cov_min)
    plans = []
    for c, cl in enumerate(classes):
        tour, _ = _class_tour(cl, _strip_rings(cl, own[c]), targets[c], coverage, factors, timings, repairs)
        plans.append(_class_plan(cl, tour, targets[c], cost_model))
    return cuts, plans


def _class_plan(cl: _Class, tour: Tour, target, cost_model) -> _ClassPlan:
    """The class's tour cut among its robots by time."""
    pieces = split_tour(tour, len(cl.members), cost_model=cost_model, speeds=cl.speeds, starts=cl.starts,
                        approach=cl.approach)
    models = speed_models(cost_model, cl.speeds)
    return _ClassPlan(tour, pieces, max(p.cost(models[p.robot]) for p in pieces), float(target.area))


#: The band layout's arc lengths tried first, as multiples of the narrow class's share of the coverable
#: area over its sweep width; then :data:`BAND_REFINE` rounds halve the step around the best.
BAND_LENGTHS = (0.7, 0.8, 0.9, 1.0, 1.1, 1.25)
BAND_REFINE = 2
#: The band layout is tried leaving out 1, 2, ... this many gaps between marks (one stretch of ring more each).
BAND_DROPS = 4


def _ring_arc(ring: LineString, a: float, b: float) -> LineString:
    """The stretch of a closed ring from arc length ``a`` to ``b`` (``0 < b - a < length``), across its seam."""
    c = ring.length
    a0 = a % c
    b0 = a0 + (b - a)
    if b0 <= c:
        return shapely.ops.substring(ring, a0, b0)
    head, tail = shapely.ops.substring(ring, a0, c), shapely.ops.substring(ring, 0.0, b0 - c)
    return LineString([*head.coords, *tail.coords[1:]])


#: A corner only the narrow disc reaches is marked if larger than this times r_n^2 (a right-angled
#: corner of a disc of 15 against 10 is 0.27 r_n^2; the rounded arcs of the two buffers leave slivers).
CORNER_AREA = 1e-2


def _band_marks(narrow: _Class, wide: _Class, cov_min) -> tuple[list[LineString], dict[int, np.ndarray]]:
    """The narrow free space's boundary rings, and where on them lie the corners only the narrow disc reaches.

    A corner a wide disc cannot reach (``coverable(min r)`` less the wide class's coverable region)
    is marked at the point of the nearest ring closest to it; the narrow class's band runs through
    the marks so that it sweeps those corners on its way instead of driving out to each.
    """
    r = narrow.radius
    rings = polygon_rings(narrow.free)
    corners = shapely.difference(cov_min, wide.coverable)
    marks: dict[int, list[float]] = {}
    for g in getattr(corners, "geoms", [corners]):
        if g.is_empty or g.area <= CORNER_AREA * r * r:  # rounding slivers between the two buffers
            continue
        c = g.centroid
        i = int(np.argmin([ring.distance(c) for ring in rings]))
        marks.setdefault(i, []).append(float(rings[i].project(c)))
    return rings, {i: np.sort(m) for i, m in marks.items()}


def _band_arcs(rings, marks, length: float, drops: int = 1) -> list[LineString]:
    """Stretches of the rings, about ``length`` long in all, that run through every mark they can.

    The base arcs are the rings with marks less their ``drops`` largest gaps between marks (at
    least each ring's largest: a ring is driven as stretches, the link across a gap left out is
    shorter than the gap where the ring goes round an arm or a wall); they are lengthened (or
    shortened) at both ends, in proportion to their lengths, to make up ``length``, and never
    into each other. Without marks the band starts at the outer ring's start.
    """
    gaps, per_ring = [], {}
    for i, m in sorted(marks.items()):
        g = np.diff(np.r_[m, m[0] + rings[i].length])
        per_ring[i] = (m, g)
        order = np.argsort(-g, kind="stable")
        gaps += [(True, 0.0, i, int(order[0]))] + [(False, -float(g[j]), i, int(j)) for j in order[1:]]
    forced = [x for x in gaps if x[0]]
    dropped = forced + sorted(x for x in gaps if not x[0])[:max(drops - len(forced), 0)]
    base = []  # (ring, start, base length, the most it may grow)
    for i, (m, g) in per_ring.items():
        n, js = len(m), sorted(j for _, _, ri, j in dropped if ri == i)
        for a, b in zip(js, [*js[1:], js[0] + n], strict=True):
            # from the mark after gap a to the mark before gap b: the gaps a+1 .. b-1 between
            grow = min(g[a], g[b % n])
            base.append((rings[i], float(m[(a + 1) % n]), float(sum(g[t % n] for t in range(a + 1, b))), grow))
    if not base:
        base = [(rings[0], 0.0, 0.0, rings[0].length)]
    weights = np.array([b for _, _, b, _ in base])
    weights = weights + 0.1 * weights.mean() + 1e-12  # an arc of one mark grows too
    total = sum(b for _, _, b, _ in base)
    arcs = []
    for (ring, a, b, grow), w in zip(base, weights / weights.sum(), strict=True):
        n = min(b + (length - total) * w, b + grow)
        if n >= ring.length * (1 - 1e-9):
            arcs.append(ring)
        elif n > 1e-6 * ring.length:
            arcs.append(_ring_arc(ring, a - 0.5 * (n - b), a + b + 0.5 * (n - b)))
    return arcs


def _corner_bound(classes, cov_min, cm, v) -> float:
    """A lower bound on the team's time from the corners only the narrowest class reaches.

    Its disc sweeps a corner's tip t only with its centre in ``D_t``, the free space within r_n of
    t, so its robots' paths together pass through every ``D_t``: they are at least the shortest
    forest of ``n_narrow`` trees joining them, driven at the fastest narrow robot's speed. Between
    ``D_s`` and ``D_t`` a path in the free space is at least the shortest path from ``p_s`` to
    ``p_t`` (the free space's points nearest the tips) less ``rho_s + rho_t``, each ``D``'s farthest
    point from its ``p`` along the free space (0 at a right-angled corner, where ``D`` is one point):
    the minimum spanning tree of those lengths less its ``n_narrow - 1`` longest edges. It holds
    for plans that sweep every such corner (these do).
    """
    narrow = classes[-1]
    if len(classes) < 2:
        return 0.0
    r = narrow.radius
    wider = shapely.union_all([cl.coverable for cl in classes[:-1]])
    corners = shapely.difference(cov_min, wider)
    tips = []  # any point of a corner will do; the one deepest in it, farthest from the wider discs, bounds best
    for g in getattr(corners, "geoms", [corners]):
        if isinstance(g, Polygon) and g.area > CORNER_AREA * r * r:
            xy = shapely.get_coordinates(g.exterior)
            tips.append(xy[int(np.argmax(shapely.distance(shapely.points(xy), wider)))])
    if len(tips) < 2:
        return 0.0
    near = np.array([shapely.get_coordinates(shapely.ops.nearest_points(narrow.free, shapely.Point(t))[0])[0]
                     for t in tips])
    rho = np.zeros(len(tips))
    for i, t in enumerate(tips):
        reach = shapely.intersection(narrow.free, shapely.buffer(shapely.Point(t), r * (1 + 1e-9)))
        xy = shapely.get_coordinates(reach)
        if len(xy):
            # a shortest path's farthest point in a polygon from a point lies at one of its vertices
            rho[i] = float(np.max(narrow.router.distances(near[i:i + 1], xy)[0]))
    d = narrow.router.distances(near, near)
    d = np.maximum(d - rho[:, None] - rho[None, :], 0.0)
    tree = nx.minimum_spanning_tree(nx.from_numpy_array(np.where(np.isfinite(d), d, 0.0)))
    edges = sorted((w for _, _, w in tree.edges(data="weight")), reverse=True)
    length = float(sum(edges[len(narrow.members) - 1:]))
    return length * min(cm.alpha, cm.beta) / max(v[i] for i in narrow.members)


def _plan_band(classes, cov_min, rings, marks, length: float, drops: int, cm, coverage, factors, timings, repairs):
    """The band layout for two classes: the narrow one along the walls, the wide one inside.

    The narrow class drives stretches of its ring along the walls (:func:`_band_arcs`), sweeping a
    band of width 2 r_n that holds the corners only it reaches (``rings`` and ``marks`` from
    :func:`_band_marks`, ``drops`` gaps left out). The wide class plans the rest as a
    work area of its own: its rings lie in its free space r_w off that band (so they sweep up to
    the band, not into it), and it sweeps what they can reach of its coverable region less the band.
    What the wide rings' discs cannot reach (the wedges where the band turns a corner) is left with
    the rest to the narrow class, whose spurs from its ring are short there.
    Returns ``(plans, arcs)`` with the wide class's plan first, or None when the band leaves the
    wide class nothing.
    """
    wide, narrow = classes
    arcs = _band_arcs(rings, marks, length, drops)
    band = shapely.buffer(shapely.union_all(arcs), narrow.radius, quad_segs=QUAD_SEGS) if arcs else Polygon()
    rw = wide.radius
    own = _difference(wide.free, shapely.buffer(band, rw, quad_segs=QUAD_SEGS), repairs)
    if own.is_empty:
        return None
    reach = shapely.buffer(own, rw * (1 + 1e-9), quad_segs=QUAD_SEGS)
    target_w = shapely.intersection(_difference(wide.coverable, band, repairs), reach)
    target_n = _difference(cov_min, target_w, repairs)
    tour_w, _ = _class_tour(wide, lambda f: contour_rings(own, f * rw), target_w, coverage, factors, timings,
                            repairs)
    tour_n, _ = _class_tour(narrow, lambda f: list(arcs), target_n, coverage, factors[:1], timings, repairs)
    return [_class_plan(wide, tour_w, target_w, cm), _class_plan(narrow, tour_n, target_n, cm)], arcs


def _best_band(classes, cov_min, cap, cm, coverage, factors, timings, rounds):
    """The band layouts that finish first: for each number of gaps left out (:data:`BAND_DROPS`) a
    scan of arc lengths, then finer steps around the best of all; the best of each number of gaps."""
    r_n = classes[-1].radius
    guess = float(cap[-1] / cap.sum()) * cov_min.area / (2.0 * r_n)
    rings, marks = _band_marks(classes[-1], classes[0], cov_min)
    n_gaps = sum(len(m) for m in marks.values())
    tried: dict[tuple, tuple] = {}

    def run(m: float, drops: int):
        key = (round(m, 6), drops)
        if key in tried or m <= 0:
            return
        own_repairs = Repairs()
        try:
            out = _plan_band(classes, cov_min, rings, marks, m * guess, drops, cm, coverage, factors, timings,
                             own_repairs)
        except _NothingToSweep:
            out = None
        if out is None:
            return
        plans, arcs = out
        times = [p.time for p in plans]
        length = float(sum(a.length for a in arcs))
        rounds.append({"layout": "band", "band_length": length, "gaps_left_out": drops, "class_times": times})
        areas_ = np.array([p.target_area for p in plans])
        tried[key] = _Candidate(float(max(times)), (areas_ / areas_.sum()).tolist(), [], plans, "band", own_repairs,
                                "band", length)

    # each ring with marks leaves out at least one gap: fewer drops than rings would repeat that plan
    for i, drops in enumerate(sorted({min(max(d, len(marks)), max(n_gaps, 1)) for d in range(1, BAND_DROPS + 1)})):
        for m in BAND_LENGTHS if i == 0 else BAND_LENGTHS[1::2]:  # more gaps: a coarser scan
            run(m, drops)
    step = float(np.min(np.diff(BAND_LENGTHS)))
    for _ in range(BAND_REFINE):
        if not tried:
            break
        step *= 0.5
        m0, d0 = min(tried, key=lambda key: tried[key].time)
        run(m0 - step, d0)
        run(m0 + step, d0)
    # the best of each number of gaps: the waits differ much between them (they are added later)
    best = {}
    for (_, drops), b in tried.items():
        if drops not in best or b.time < best[drops].time:
            best[drops] = b
    return [best[d] for d in sorted(best)]


def plan_mixed(
    area,
    radii,
    *,
    speeds=None,
    starts=None,
    start_clearance: float = 0.0,
    cost_model: CostModel | None = None,
    spacing: float | str = "auto",
    coverage: float = 0.9995,
    speed: float | None = None,
    turn_rate: float | None = None,
    max_area_ratio: float = MAX_AREA_RATIO,
    iterations: int = MIXED_ITERATIONS,
    robot_radius: float | None = None,
    layouts=None,
) -> Plan:
    """Plan a sweep by robots of different sweep radii (and speeds): one region per radius.

    Parameters
    ----------
    area : Polygon
        The work area; holes are obstacles.
    radii : sequence of float
        Each robot's sweep radius (k = len(radii)).
    speeds : sequence of float, optional
        Each robot's speed (default: 1 for all, times are then lengths).
    starts, start_clearance
        As in :func:`planners.plan_sweep`: each robot's path then begins with its way into its
        own disc's free space (through the body's, ``start_clearance`` from the walls) and on
        to its piece; ``start_clearance`` must be below the smallest radius.
    cost_model, speed, turn_rate, coverage, max_area_ratio
        As in :func:`planners.plan_sweep`; ``coverage`` is each class's share of its target.
    spacing : float or "auto"
        Ring spacing as in :func:`planners.plan_sweep`; a number is the spacing at the
        largest radius, the other classes use the same multiple of their radius.
    iterations : int
        Rounds of re-balancing the regions (default :data:`MIXED_ITERATIONS`).
    robot_radius : float, optional
        With it, each layout's plan gets the waits that keep bodies of this radius apart
        (:func:`planners.conflicts.resolve_conflicts`) and the layout that finishes first
        with its waits is kept: the waits differ much between layouts (on ``office`` at
        radii 15 15 10: 3099 with the corners layout against 9294 with the one that is
        fastest before waits).
    layouts : sequence of str, optional
        The layouts tried (default all of :data:`ALL_LAYOUTS`): ``"band"`` (two classes only; skipped
        for more) and the strips :data:`LAYOUTS`.

    Returns
    -------
    Plan
        With ``radii`` and ``speeds`` set; ``plan.times`` are the robots' planned
        times; ``plan.tours`` one tour per class (largest radius first);
        ``plan.diagnostics``: ``"coverage"`` of ``coverable_region(area, min(radii))``,
        ``"capability_bound"``, ``"time_over_bound"`` (with ``robot_radius``: waits included,
        the cut's alone in ``"time_over_bound_without_waits"``, and ``"conflicts"``),
        ``"corner_bound"``, the layout kept (``"layout_name"``, one of :data:`ALL_LAYOUTS`; the
        layouts asked for that left a class nothing to sweep, or the band for other than two
        classes, in ``"layouts_skipped"``;
        ``"layout"``, which class sweeps each strip, or ``"band"``; ``"band_length"`` for
        the band), the classes' ``"shares"``, ``"class_times"``, ``"cuts"`` (none for the
        band) and ``"rounds"`` (each layout round tried: the strips' shares, cuts and
        times, the band's length, gaps left out and times).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> plan = plan_mixed(box(0, 0, 240, 120), [15.0, 15.0, 10.0], speeds=[1.0, 1.0, 0.5], iterations=2)
    >>> [round(t) for t in plan.times], round(plan.diagnostics["time_over_bound"], 2)
    ([515, 515, 861], 2.1)
    """
    t_start = time.perf_counter()
    radii = check_per_robot(radii, len(radii) if hasattr(radii, "__len__") else -1, "radii")
    k = len(radii)
    if k == 0:
        raise ValueError("radii is empty; give one sweep radius per robot")
    poly, _, r_min, free_min = validate_inputs(area, k, min(radii), max_area_ratio=max_area_ratio)
    st = check_starts(starts, k)
    clearance = check_clearance(start_clearance, r_min)
    speeds, cm = check_team_speeds(speeds, k, cost_model, speed, turn_rate)
    coverage = check_fraction(coverage, "coverage")
    iterations = check_int(iterations, "iterations", minimum=1)
    if robot_radius is not None:
        robot_radius = check_number(robot_radius, "robot_radius", minimum=0.0)
    if layouts is None:
        layouts = ALL_LAYOUTS
    if isinstance(layouts, str) or not hasattr(layouts, "__iter__") or not layouts or \
            not set(layouts) <= set(ALL_LAYOUTS):
        raise ValueError(f"layouts must be a non-empty sequence of {', '.join(map(repr, ALL_LAYOUTS))}, "
                         f"got {layouts!r}")
    r_max = max(radii)
    if spacing is None or spacing == "auto":
        factors = AUTO_SPACING
    elif isinstance(spacing, bool) or not isinstance(spacing, (int, float)) or not 0 < spacing <= 2 * r_max:
        raise ValueError(f"spacing must be 'auto' or a ring spacing in (0, 2r] = (0, {2 * r_max:g}], got {spacing!r}")
    else:
        factors = (float(spacing) / r_max,)
    timings: dict[str, float] = {}
    v = [1.0] * k if speeds is None else speeds
    classes, parts_left = _classes(poly, radii, v, timings)
    if st is not None:
        for cl in classes:
            # each robot enters its own disc's free space, as in plan_sweep (planners.starts)
            cl.starts = st[cl.members]
            entries = enter_free_space(poly, cl.radius, cl.starts, cl.router, clearance=clearance)
            cl.approach = entries.approach(cl.router, np.arange(len(cl.members)))
    cov_min = shapely.buffer(free_min, r_min, quad_segs=QUAD_SEGS)
    minx, miny, maxx, maxy = poly.bounds
    axis = 0 if maxx - minx >= maxy - miny else 1
    cap = np.array([sum(2.0 * cl.radius * s for s in cl.speeds) for cl in classes])
    rounds, bests, skipped, names_skipped = [], [], None, []
    strips = [kind for kind in LAYOUTS if kind in layouts] if len(classes) > 1 else ["end"]
    if len(classes) > 1 and not strips and (len(classes) != 2 or "band" not in layouts):
        raise ValueError(f"layouts {list(layouts)} leave nothing to plan for {len(classes)} radius classes: "
                         f"the band takes two classes only; add one of {', '.join(map(repr, LAYOUTS))}")
    for kind in strips:
        layout = _layout(len(classes), kind)
        best = None
        shares = cap / cap.sum()  # the first guess: ground in proportion to capability
        for _ in range(iterations):
            own_repairs = Repairs()  # only the chosen regions' repairs are the plan's
            try:
                cuts, plans = _plan_classes(poly, classes, shares, layout, axis, cov_min, cm, coverage, factors,
                                            timings, own_repairs)
            except _NothingToSweep as exc:
                skipped = exc
                break
            times = np.array([p.time for p in plans])
            rounds.append({"layout": layout, "shares": shares.tolist(), "cuts": cuts,
                           "class_times": times.tolist()})
            if best is None or times.max() < best.time:
                best = _Candidate(float(times.max()), shares, cuts, plans, layout, own_repairs, kind)
            held = sorted(set(layout))  # the classes with strips: only their shares move
            if len(layout) == 1 or times[held].max() <= times[held].min() * (1 + 1e-3):
                break
            # time grows about in proportion to a class's share: move towards equal times, half way
            # (in ratio), since a region's time jumps where a cut crosses an obstacle or a ring
            shares = shares.copy()
            shares[held] = shares[held] * np.sqrt(times[held].mean() / times[held])
            shares = shares / shares.sum()
        if best is not None:
            bests.append(best)
        else:
            names_skipped.append(kind)
    if "band" in layouts:
        band = _best_band(classes, cov_min, cap, cm, coverage, factors, timings, rounds) if len(classes) == 2 \
            else []
        bests += band
        if not band:
            names_skipped.append("band")
    if not bests:
        raise ValueError(f"no layout of {list(layouts)} leaves every radius something to sweep ({skipped}); "
                         f"try more layouts")
    # the corner bound depends on the classes only, not on the layout: once for every plan assembled
    assemble = functools.partial(_assemble, parts_left=parts_left, classes=classes, k=k, r_min=r_min, cm=cm,
                                 poly=poly, speeds=speeds, radii=radii, st=st, cov_min=cov_min, v=v,
                                 clearance=clearance, axis=axis, rounds=rounds, timings=timings, t_start=t_start,
                                 corner_bound=_corner_bound(classes, cov_min, cm, v), skipped=names_skipped)
    if robot_radius is None:
        return assemble(min(bests, key=lambda b: b.time))
    from .conflicts import resolve_conflicts

    resolved = [_with_waits(resolve_conflicts(assemble(b), robot_radius)) for b in bests]
    return min(resolved, key=lambda p: (p.diagnostics["conflicts"]["left"], max(p.times)))


def _with_waits(plan: Plan) -> Plan:
    """``time_over_bound`` with the plan's waits (its planned time); the cut's alone kept beside it."""
    d = dict(plan.diagnostics)
    d["time_over_bound_without_waits"] = d["time_over_bound"]
    bound = d["capability_bound"]
    d["time_over_bound"] = max(plan.times) / bound if bound > 0 else None
    return dataclasses.replace(plan, diagnostics=d)


def _assemble(best: _Candidate, *, parts_left, classes, k, r_min, cm, poly, speeds, radii, st, cov_min, v,
              clearance, axis, rounds, timings, t_start, corner_bound: float, skipped: list) -> Plan:
    """The plan of one layout's best round (its paths, coverage and diagnostics)."""
    shares, cuts, plans, repairs = best.shares, best.cuts, best.plans, best.repairs
    count(repairs, "mixed.free_part_left", parts_left)
    paths, l1, l2, turn = [LineString()] * k, [0.0] * k, [0.0] * k, [0.0] * k
    for cl, cp in zip(classes, plans, strict=True):
        for p in cp.pieces:
            robot = cl.members[p.robot]
            paths[robot] = robot_path(cp.tour, p)
            l1[robot], l2[robot], turn[robot] = p.sweep_length, p.deadhead_length, p.turning
    plan = Plan(paths=paths, sweep_lengths=l1, deadhead_lengths=l2, turning=turn, radius=r_min, cost_model=cm,
                tours=tuple(cp.tour for cp in plans), diagnostics={}, area=poly, speeds=speeds, radii=radii,
                starts=None if st is None else [tuple(map(float, p)) for p in st])
    cov_a = float(cov_min.area)
    uncovered = float(shapely.difference(cov_min, plan.swept_area(quad_segs=QUAD_SEGS, repairs=repairs)).area)
    # the capability bound in the plan's time unit: robot i sweeps 2 r_i of new ground per 1/alpha of time
    bound = cov_a * cm.alpha / float(sum(2.0 * r * s for r, s in zip(radii, v, strict=True)))
    timings["total"] = time.perf_counter() - t_start
    plan.diagnostics.update({
        "coverable_area": cov_a,
        "work_area": float(poly.area),
        "uncovered_area": uncovered,
        "coverage": 1.0 - uncovered / cov_a if cov_a > 0 else 1.0,
        "capability_bound": bound,
        "time_over_bound": max(plan.times) / bound if bound > 0 else None,
        "corner_bound": corner_bound,
        "classes": [{"radius": cl.radius, "robots": cl.members} for cl in classes],
        "start_clearance": clearance,
        "shares": list(map(float, shares)),
        "cuts": list(map(float, cuts)),
        "cut_axis": "xy"[axis],
        "layout": best.layout,
        "layout_name": best.name,
        "layouts_skipped": list(skipped),
        "band_length": best.band_length,
        "class_times": [cp.time for cp in plans],
        "rounds": rounds,
        "repairs": repairs.as_dict(),
        "timings": dict(timings),
    })
    return plan
