"""Mixed teams: robots of different sweep radii share the work area by regions.

Robots with different sweep widths cannot share one set of contour paths (the
rings of a disc of radius r lie 2r apart in its own free space). So the area is
cut into one region per radius (the robots of one radius form a *class*), each
region is swept by its class at its own radius, and the regions are balanced by
their planned times:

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

How good is it? The capability bound: a disc of radius r_i at speed v_i sweeps
at most ``2 r_i v_i`` of new ground per second, so the team needs at least
``coverable / sum(2 r_i v_i)`` (``plan.diagnostics["capability_bound"]``; the
plan's ``"time_over_bound"`` says how far it is). The simple alternative, one
tour at the smallest radius cut by time among all robots, ignores the wide
robots' width (see ``benchmarks/teams.py --part mixed``).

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

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString, box

from areas import QUAD_SEGS, free_parts, free_space

from .contours import contour_rings
from .graph import build_graph
from .inputs import MAX_AREA_RATIO, check_cost_model, check_per_robot, check_starts, validate_inputs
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

__all__ = ["MIXED_ITERATIONS", "plan_mixed"]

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


def _classes(area, radii, speeds, timings) -> list[_Class]:
    out = []
    for r in sorted(set(radii), reverse=True):
        members = [i for i, ri in enumerate(radii) if ri == r]
        free = free_space(area, r)
        parts = free_parts(free)
        if len(parts) != 1:
            raise ValueError(
                f"for radius {r:g} the free space is {'empty' if not parts else f'{len(parts)} parts'}; "
                f"mixed radii are planned on one connected free space per radius: use radii whose discs "
                f"pass every passage (at most half the narrowest passage)"
            )
        out.append(_Class(r, members, [speeds[i] for i in members], parts[0],
                          shapely.buffer(parts[0], r, quad_segs=QUAD_SEGS), _LazyRouter(parts[0], timings)))
    return out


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


def _class_tour(cl: _Class, strip, target, coverage: float, factors, timings: dict, repairs: Repairs):
    """One class's tour: rings of its free space inside its strip, then what they leave of ``target``.

    The strip is narrowed by r at its cuts: the rings along a cut then sweep up to the cut and
    not r beyond it, into the neighbour's strip (the small diamonds left where a cut meets a
    wall get spurs like any other leftover).
    """
    r = cl.radius
    own = shapely.intersection(cl.free, strip)
    budget = (1.0 - coverage) * target.area
    cands = []
    for f in factors:
        rings = [] if own.is_empty else contour_rings(own, f * r)
        t = time.perf_counter()
        lines, kinds, leftover = generate_paths(cl.free, r, spacing=f * r, coverable=target, uncovered_budget=budget,
                                                rings=rings, repairs=repairs)
        walls, leftover = _wall_paths(leftover, cl.free, r, budget, repairs)
        lines, kinds = [*lines, *walls], [*kinds, *["medial"] * len(walls)]
        if not lines:
            raise ValueError(f"the strip of the robots of radius {r:g} holds nothing they can sweep")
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
        tour, _ = _class_tour(cl, own[c], targets[c], coverage, factors, timings, repairs)
        pieces = split_tour(tour, len(cl.members), cost_model=cost_model, speeds=cl.speeds, starts=cl.starts,
                            approach=cl.approach)
        models = speed_models(cost_model, cl.speeds)
        plans.append(_ClassPlan(tour, pieces, max(p.cost(models[p.robot]) for p in pieces),
                                float(targets[c].area)))
    return cuts, plans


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

    Returns
    -------
    Plan
        With ``radii`` and ``speeds`` set; ``plan.times`` are the robots' planned
        times; ``plan.tours`` one tour per class (largest radius first);
        ``plan.diagnostics``: ``"coverage"`` of ``coverable_region(area, min(radii))``,
        ``"capability_bound"``, ``"time_over_bound"``, the classes' ``"shares"``,
        ``"class_times"``, ``"cuts"`` and ``"rounds"`` (each round's shares and times).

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
    if speeds is not None:
        speeds = check_per_robot(speeds, k, "speeds")
        if speed is not None:
            raise ValueError("give either speed (one for all robots) or speeds (one per robot), not both")
        cm = check_cost_model(cost_model) if turn_rate is None else check_cost_model(cost_model, 1.0, turn_rate)
    else:
        cm = check_cost_model(cost_model, speed, turn_rate)
    if isinstance(coverage, bool) or not isinstance(coverage, (int, float)) or not 0 < coverage <= 1:
        raise ValueError(f"coverage must be a fraction in (0, 1], got {coverage!r}")
    if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
        raise ValueError(f"iterations must be an int >= 1, got {iterations!r}")
    r_max = max(radii)
    if spacing is None or spacing == "auto":
        factors = AUTO_SPACING
    elif isinstance(spacing, bool) or not isinstance(spacing, (int, float)) or not 0 < spacing <= 2 * r_max:
        raise ValueError(f"spacing must be 'auto' or a ring spacing in (0, 2r] = (0, {2 * r_max:g}], got {spacing!r}")
    else:
        factors = (float(spacing) / r_max,)
    timings: dict[str, float] = {}
    v = [1.0] * k if speeds is None else speeds
    classes = _classes(poly, radii, v, timings)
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
    rounds, bests = [], []
    for kind in (LAYOUTS if len(classes) > 1 else ("end",)):
        layout = _layout(len(classes), kind)
        best = None
        shares = cap / cap.sum()  # the first guess: ground in proportion to capability
        for _ in range(iterations):
            own_repairs = Repairs()  # only the chosen regions' repairs are the plan's
            cuts, plans = _plan_classes(poly, classes, shares, layout, axis, cov_min, cm, coverage, factors,
                                        timings, own_repairs)
            times = np.array([p.time for p in plans])
            rounds.append({"layout": layout, "shares": shares.tolist(), "cuts": cuts,
                           "class_times": times.tolist()})
            if best is None or times.max() < best[0]:
                best = (float(times.max()), shares, cuts, plans, layout, own_repairs)
            held = sorted(set(layout))  # the classes with strips: only their shares move
            if len(layout) == 1 or times[held].max() <= times[held].min() * (1 + 1e-3):
                break
            # time grows about in proportion to a class's share: move towards equal times, half way
            # (in ratio), since a region's time jumps where a cut crosses an obstacle or a ring
            shares = shares.copy()
            shares[held] = shares[held] * np.sqrt(times[held].mean() / times[held])
            shares = shares / shares.sum()
        bests.append(best)
    assemble = functools.partial(_assemble, classes=classes, k=k, r_min=r_min, cm=cm, poly=poly, speeds=speeds,
                                 radii=radii, st=st, cov_min=cov_min, v=v, clearance=clearance, axis=axis,
                                 rounds=rounds, timings=timings, t_start=t_start)
    if robot_radius is None:
        return assemble(min(bests, key=lambda b: b[0]))
    from .conflicts import resolve_conflicts

    resolved = [_with_waits(resolve_conflicts(assemble(b), float(robot_radius))) for b in bests]
    return min(resolved, key=lambda p: (p.diagnostics["conflicts"]["left"], max(p.times)))


def _with_waits(plan: Plan) -> Plan:
    """``time_over_bound`` with the plan's waits (its planned time); the cut's alone kept beside it."""
    d = dict(plan.diagnostics)
    d["time_over_bound_without_waits"] = d["time_over_bound"]
    bound = d["capability_bound"]
    d["time_over_bound"] = max(plan.times) / bound if bound > 0 else None
    return dataclasses.replace(plan, diagnostics=d)


def _assemble(best, *, classes, k, r_min, cm, poly, speeds, radii, st, cov_min, v, clearance, axis, rounds, timings,
              t_start) -> Plan:
    """The plan of one layout's best round (its paths, coverage and diagnostics)."""
    _, shares, cuts, plans, layout, repairs = best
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
        "classes": [{"radius": cl.radius, "robots": cl.members} for cl in classes],
        "start_clearance": clearance,
        "shares": list(map(float, shares)),
        "cuts": list(map(float, cuts)),
        "cut_axis": "xy"[axis],
        "layout": layout,
        "class_times": [cp.time for cp in plans],
        "rounds": rounds,
        "repairs": repairs.as_dict(),
        "timings": dict(timings),
    })
    return plan
