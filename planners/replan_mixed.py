"""Re-planning a team of different sweep radii (a plan from ``plan_sweep(..., radii=[...])``).

Each robot of a mixed plan has its own region, swept by its own tour at its own radius
(:mod:`planners.mixed`). A survivor of another radius cannot drive a failed robot's tour as it
is: with a larger disc the tour may not fit where the smaller disc went (it lies outside the
survivor's free space), with a smaller one it leaves gaps between the rings. So the work left
is taken as geometry:

    left       what the failed robots' paths would still have swept: their paths' ground less
               what every robot has swept so far and what the survivors' own rests will sweep
               (the ground a disc touches, deadhead included, as the environment counts it)
    reach      of that, what the survivors' smallest disc can touch (coverable_region of the
               free space less the obstacles' discs); the rest is reported as ``unreached_area``
    regions    the left ground in strips across its longer side, one per survivor radius, the
               widest first (as plan_mixed's strips); ground a wider disc cannot touch is the
               narrowest class's. Each region gets a tour at its class's radius inside that
               class's free space (:func:`planners.mixed._class_tour`: rings, Voronoi lines and
               spurs on what they leave, links, postman tour, spiral cuts)
    cut        each class's tour is cut among its survivors by the exact min-max programme of
               :func:`planners.replan` (:func:`planners.replanning._intervals`): each survivor
               first drives the rest of its own path, then the way (inside its free space) to
               its piece, each at its own speed, a late one counted late; a survivor whose own
               path is done starts from where it stands, so it takes more
    balance    the classes' shares of the left ground: each class alone (the others keep to
               their rests), and strips with shares in proportion to the classes' capability
               (sum of 2 r v), re-balanced by the classes' times; the candidate of the smallest
               makespan is kept.

The returned plan keeps ``radii`` and ``speeds``, so that it can be re-planned again; each
working survivor's path is its rest, its way and its new piece (``tours``: one per survivor with
a path). The survivor's rest counts its share of sweeping in proportion to its length (the old
path's sweeping flags are not kept by a mixed plan): costs are exact for cost models with
``alpha == beta`` (plan_sweep's length and time costs). Conflicts are resolved as
:func:`planners.replan` does.

Examples
--------
>>> from shapely.geometry import box
>>> from planners.mixed import plan_mixed
>>> plan = plan_mixed(box(0, 0, 200, 100), [15.0, 10.0, 10.0], iterations=1, layouts=["end"])
>>> half = [p.length / 2 for p in plan.paths]
>>> at = [p.interpolate(d).coords[0] for p, d in zip(plan.paths, half)]
>>> new = replan_mixed(plan, half, [0, 1], at)  # robot 2 (radius 10) failed half way
>>> new.paths[2].is_empty, new.radii == plan.radii, new.diagnostics["replan"]["left_coverage"] >= 0.999
(True, True, True)
"""

from __future__ import annotations

import dataclasses
import time
from types import SimpleNamespace

import numpy as np
import shapely
import shapely.ops
from shapely.geometry import LineString, Polygon
from shapely.ops import substring

from areas import QUAD_SEGS, free_parts, free_space

from .conflicts import resolve_conflicts
from .contours import contour_rings
from .mixed import _class_tour, _cut_positions, _NothingToSweep, _strip
from .pipeline import _difference, _swept, _union
from .plan import CostModel, Plan, Tour
from .repairs import Repairs
from .replanning import (
    _check_args,
    _clip,
    _intervals,
    _joined,
    _Line,
    _passable,
    _Prices,
)
from .split import speed_models
from .starts import enter_free_space
from .visibility import FreeSpaceRouter

__all__ = ["MIXED_REPLAN_ROUNDS", "MIXED_REPLAN_COVERAGE", "replan_mixed"]

#: Rounds of re-balancing the strips of the left ground among the survivors' radius classes.
MIXED_REPLAN_ROUNDS = 2
#: The share of each region's ground its tour sweeps (the smallest slivers beyond it get no spur).
MIXED_REPLAN_COVERAGE = 0.9995
_QUAD_SEGS = 16  # an obstacle's disc as a polygon, as replan
_SLIVER = 1e-6  # left ground pieces below this times r_min^2 are rounding, not work
_BEHIND = 4.0  # how far behind its progress (in its radii) a failed robot may stand on its path


def _is_mixed(plan) -> bool:
    """Whether ``plan`` is a team of different sweep radii (:func:`planners.replan` sends it here)."""
    return isinstance(plan, Plan) and plan.radii is not None and len(set(plan.radii)) > 1


def _check_plan(plan) -> None:
    if not isinstance(plan, Plan):
        raise TypeError(f"plan must be a planners.Plan, got {type(plan).__name__}")
    if plan.radii is None or not isinstance(plan.area, Polygon):
        raise ValueError("replan_mixed needs a plan of different sweep radii that knows its area (Plan.radii, "
                         "Plan.area): use a plan from plan_sweep(..., radii=[...]) or from replan on one")


def _rest_line(path: LineString, done: float, sweep_share: float) -> tuple[LineString, float]:
    """The rest of ``path`` from arc length ``done``, and its sweeping length (its share ``sweep_share``)."""
    if path.is_empty or done >= path.length - 1e-12:
        return LineString(), 0.0
    rest = substring(path, done, path.length) if done > 0 else path
    if not isinstance(rest, LineString) or rest.length <= 0:
        return LineString(), 0.0
    return rest, sweep_share * rest.length


def _swept_lines(lines_radii, repairs):
    """The ground the discs sweep along each (line, radius): one union."""
    by_r: dict[float, list] = {}
    for line, r in lines_radii:
        if not line.is_empty:
            by_r.setdefault(r, []).append(line)
    parts = [_swept(lines, r, repairs) for r, lines in by_r.items()]
    return _union(parts, repairs) if parts else Polygon()


class _Class(SimpleNamespace):
    """The survivors of one radius: ``radius``, ``members`` (robot indices), ``free`` (the part of their
    free space they work in), ``router``, ``coverable``, ``heads`` (per member: what it drives first, a
    _Line), ``models`` (per member cost model), ``late``."""


def _head(entries, n: int, rest, router, discs, repairs) -> _Line:
    """What survivor ``n`` of ``entries`` drives first: its way into the free space, then by ``router`` to
    the rest of its own path and along it, round the ``discs`` it crosses."""
    entry = entries.paths[n]
    line = _Line.move(entries.starts[n:n + 1] if entry is None else entry.coords)
    if rest.is_empty:
        return line
    c = np.asarray(rest.coords)
    # the rest sweeps (its own flags are not kept by a mixed plan; alpha == beta: exact costs)
    own = _Line(c, np.ones(len(c) - 1, bool), np.full(len(c) - 1, -1, np.int64))
    if len(discs):
        # the stretches through a failed body given up, the way round it instead (as replan's
        # obstacle_cut): the follower would skip them, and the ground they swept is left work
        runs = [run for _, run in _clip(own, discs)]
        try:
            clipped = _joined(runs, router) if runs else None
        except ValueError:  # a run beyond the body in another part: the rest as it was
            clipped = own
        if clipped is None or len(clipped.coords) != len(own.coords) or \
                not np.array_equal(clipped.coords, own.coords):
            repairs.count("obstacle_cut")
        own = clipped
    if own is None:
        return line
    try:
        route = _Line.move(router.path(entries.points[n], own.coords[0]).coords)
    except ValueError:
        # the rest begins off the free space the survivor enters (its old path ran where its disc does
        # not fit): it drives the rest as it was planned, from where it stands on it
        return own
    return line.then(route).then(own)


def _classes(plan, survivors, positions, rests, cm, discs, late, clearance, repairs) -> tuple[list, int, dict]:
    """The survivor classes, widest first, how many survivors stand in a part of their free space with
    no other work, and those survivors' heads {robot: _Line} (they keep to their rests)."""
    radii = plan.radii
    area = plan.area
    speeds = plan.speeds or [1.0] * plan.n_robots
    # each hole a polygon round its circle, as replan's
    grown = discs * np.array([1.0, 1.0, 1.0 / np.cos(np.pi / (4 * _QUAD_SEGS))]) if len(discs) else discs
    out, apart, alone = [], 0, {}
    for r in sorted({radii[i] for i in survivors}, reverse=True):
        members = [i for i in survivors if radii[i] == r]
        free = free_space(area, r)
        kept_discs = np.zeros((0, 3))
        if len(grown):
            # a disc that would split this radius's free space (in a doorway) is left out, as replan does
            kept_discs, ignored = _passable(free, grown)
            if ignored:
                repairs.count("obstacle_ignored", ignored)
            if len(kept_discs):
                holes = shapely.union_all([shapely.Point(x, y).buffer(rad, quad_segs=_QUAD_SEGS)
                                           for x, y, rad in kept_discs])
                cut = _difference(free, holes, repairs)
                if cut.is_empty:  # the discs cover this radius's whole free space: planned without them
                    repairs.count("replan.obstacles_ignored")
                    kept_discs = np.zeros((0, 3))  # the rests too
                else:
                    free = cut
        parts = free_parts(free)
        if not parts:
            continue
        router = FreeSpaceRouter(shapely.union_all(parts))
        entries = enter_free_space(area, r, positions[members], router, clearance=clearance, robots=members)
        # the part most of them stand in (the largest on a tie) is the class's; the others keep their rests
        counts = np.bincount(entries.part_of, minlength=len(router.parts))
        best = max(range(len(router.parts)), key=lambda p: (counts[p], router.parts[p].area))
        keep = [n for n in range(len(members)) if entries.part_of[n] == best]
        apart += len(members) - len(keep)
        for n in range(len(members)):
            if entries.part_of[n] != best:  # apart from its class: it still drives its own rest
                alone[members[n]] = _head(entries, n, rests[members[n]][0], router, kept_discs, repairs)
        if not keep:
            continue
        part = router.parts[best]
        part_router = FreeSpaceRouter(part) if len(router.parts) > 1 else router
        models = speed_models(cm, [speeds[members[n]] for n in keep])
        heads = [_head(entries, n, rests[members[n]][0], part_router, kept_discs, repairs) for n in keep]
        out.append(_Class(radius=float(r), members=[members[n] for n in keep], free=part, router=part_router,
                          coverable=shapely.buffer(part, r, quad_segs=QUAD_SEGS), heads=heads, models=models,
                          late=np.asarray([late[members[n]] for n in keep], float)))
    return out, apart, alone


def _targets(left, classes, shares, repairs):
    """The left ground per class: strips across its longer side in proportion to ``shares`` (widest class
    first), each within what its class's disc touches; what no wider class touches is the narrowest's."""
    n = len(classes)
    held = [c for c in range(n) if shares[c] > 0]
    out = [Polygon()] * n
    if len(held) == 1:
        strips = {held[0]: None}
    else:
        minx, miny, maxx, maxy = left.bounds
        axis = 0 if maxx - minx >= maxy - miny else 1
        w = np.array([shares[c] for c in held], float)
        cuts = _cut_positions(left, (w / w.sum()).tolist(), axis)
        edges = [-1e300, *cuts, 1e300]
        strips = {c: _strip(left, edges[j], edges[j + 1], axis) for j, c in enumerate(held)}
    for c, strip in strips.items():
        ground = left if strip is None else shapely.intersection(left, strip)
        out[c] = shapely.intersection(ground, classes[c].coverable)
    rest = _difference(left, shapely.union_all([g for g in out if not g.is_empty]) if held else Polygon(),
                       repairs)
    if rest.area > 0:
        out[n - 1] = shapely.union_all([out[n - 1], rest])  # the narrowest class touches all of it
    return out


def _class_lines(cl, target, tours: dict, repairs: Repairs, timings: dict):
    """The class's tour of ``target`` cut among its survivors: {member index: line}, and the tour's
    uncovered area (cached by the target's WKB)."""
    if target.is_empty or target.area <= 0:
        return {}, 0.0
    key = (cl.radius, shapely.to_wkb(target))
    if key not in tours:
        r = cl.radius
        # rings of the ground's inner offset within the free space: their discs reach its edge
        centres = shapely.intersection(cl.free, shapely.buffer(target, -r, quad_segs=QUAD_SEGS))
        try:
            tour, lost = _class_tour(cl, lambda f: [] if centres.is_empty else contour_rings(centres, f * r),
                                     target, MIXED_REPLAN_COVERAGE, (2.0,), timings, repairs)
        except _NothingToSweep:
            tour, lost = None, float(target.area)
        tours[key] = (tour, lost)
    tour, lost = tours[key]
    if tour is None:
        return {}, lost
    chain = _Line(tour.coords, tour.sweeping, tour.edge_ids)
    ends = np.array([h.coords[-1] for h in cl.heads])
    # a survivor whose own rest ends off the class's part (beyond a failed body) keeps to its rest
    ok = np.flatnonzero(cl.router.part_of(ends) >= 0)
    if not len(ok):
        return {}, float(target.area)
    prices = _Prices(cl.router, [chain], ends[ok])
    cut = _intervals(chain, [cl.heads[n] for n in ok], [cl.models[n] for n in ok], cl.router, prices,
                     np.arange(len(ok)), cl.late[ok])
    return {int(ok[j]): line for j, line in cut.items()}, lost


def _parked(classes, lines, body: float | None, repairs) -> list:
    """Move each survivor whose line ends within reach of another's line (it would stand in that one's
    way when done: no wait frees such a meeting) on to the nearest point of its free space out of reach
    of every other line, when there is one; in place in ``lines``, returns the robots moved."""
    if body is None:
        return []
    # the keep-out polygons lie outside their circles (a chord's sag at 8 segments a quarter)
    reach = 2.0 * body * (1 + 1e-3) / np.cos(np.pi / 32)
    flat = [(c, n) for c, got in enumerate(lines) for n in range(len(got))]
    moved = []
    for c, n in flat:
        line = lines[c][n]
        end = shapely.Point(line.coords[-1])
        others = [LineString(lines[d][m].coords) if len(lines[d][m].coords) > 1
                  else shapely.Point(lines[d][m].coords[0])
                  for d, m in flat if (d, m) != (c, n)]
        if not others:
            return moved
        keep_out = shapely.union_all(shapely.buffer(np.asarray(others, dtype=object), reach, quad_segs=8))
        if not keep_out.contains(end):
            continue
        cl = classes[c]
        spot = _difference(cl.free, keep_out, repairs)
        if spot.is_empty:
            continue
        # a hair inside the spot (its nearest point lies on its edge)
        inner = shapely.buffer(spot, -1e-6 * body)
        target = shapely.ops.nearest_points(inner if not inner.is_empty else spot, end)[0]
        way = _Line.move(cl.router.path(np.asarray(end.coords[0]), np.asarray(target.coords[0])).coords)
        lines[c][n] = line.then(way)
        moved.append(cl.members[n])
    return moved


def _candidate(left, classes, shares, tours, repairs, timings, body=None):
    """One way to share the left ground: per class its lines, the classes' times, the makespan."""
    targets = _targets(left, classes, shares, repairs)
    lines, lost = [], 0.0
    for cl, target in zip(classes, targets, strict=True):
        cut, miss = _class_lines(cl, target, tours, repairs, timings)
        lost += miss
        lines.append([cut.get(n, h) for n, h in enumerate(cl.heads)])
    moved = _parked(classes, lines, body, repairs)
    times = [max(float(cl.late[n] + cl.models[n].path_cost(*g.lengths())) for n, g in enumerate(got))
             for cl, got in zip(classes, lines, strict=True)]
    return SimpleNamespace(lines=lines, times=np.array(times), makespan=float(max(times)), shares=list(shares),
                           lost=lost, moved=len(moved), moved_robots=moved)


def _assemble(cand, plan: Plan, classes, rests, positions, cm, alone) -> Plan:
    """The plan of one candidate: each survivor's line as its path, a survivor apart from its class its
    head ``alone[robot]`` (an empty path for the others)."""
    k = plan.n_robots
    paths, l1, l2, turn = [LineString()] * k, [0.0] * k, [0.0] * k, [0.0] * k
    tours: list[Tour] = []
    lines = [(cl.members[n], line) for cl, got in zip(classes, cand.lines, strict=True) for n, line in enumerate(got)]
    for robot, line in lines + sorted(alone.items()):
        if len(line.coords) < 2 or not (line.flags.any() or robot in cand.moved_robots):
            continue  # nothing to sweep and not in the way: the robot stays where it is
        paths[robot] = LineString(line.coords)
        tours.append(Tour(line.coords, line.flags, line.ids))
        sweep, move, turn[robot] = line.lengths()
        # the rest of the old path sweeps only its share (it was flagged as sweeping throughout)
        rest_len, rest_sweep = rests[robot][0].length, rests[robot][1]
        l1[robot] = sweep - rest_len + rest_sweep
        l2[robot] = move + rest_len - rest_sweep
    return Plan(paths=paths, sweep_lengths=l1, deadhead_lengths=l2, turning=turn, radius=float(plan.radius),
                cost_model=cm, tours=tuple(tours), starts=[tuple(map(float, p)) for p in positions],
                diagnostics={}, area=plan.area, speeds=plan.speeds, radii=list(plan.radii))


def _parked_meetings(plan: Plan, body: float, survivors) -> int:
    """How many meetings of two survivors' bodies last beyond the end of one's schedule (it stands there)."""
    sched = plan.schedule(robot_radius=body)
    ends = [float(s.times[-1]) for s in sched.robots]
    alive = set(survivors)
    eps = 1e-9 * max(max(ends, default=0.0), 1.0)
    return sum(1 for c in sched.conflicts() if set(c.robots) <= alive
               and c.end > min(ends[c.robots[0]], ends[c.robots[1]]) + eps)


def _kept_apart(new: Plan, body: float, survivors, held) -> tuple[Plan, int]:
    """``new`` with the waits that keep the survivors apart (:func:`planners.replan`'s rule: dropped when
    they leave as many conflicts as there were), and its meetings with a robot parked in the way; the plan
    without waits instead when it has fewer of those."""
    safe = resolve_conflicts(new, body, robots=survivors, late=held)
    info = safe.diagnostics["conflicts"]
    bare = {**info, "left": info["before"], "waits": 0, "wait_time": 0.0, "dropped_wait_time": info["wait_time"]}
    if not safe.waits:
        return safe, _parked_meetings(safe, body, survivors)
    without = dataclasses.replace(safe, waits=(), diagnostics={**safe.diagnostics, "conflicts": bare})
    if info["left"] >= info["before"]:
        return without, _parked_meetings(without, body, survivors)
    parked, parked_without = _parked_meetings(safe, body, survivors), _parked_meetings(without, body, survivors)
    return (without, parked_without) if parked_without < parked else (safe, parked)


def replan_mixed(plan: Plan, progress, alive, positions, *, cost_model: CostModel | None = None, late=None,
                 obstacles=None) -> Plan:
    """Re-plan a team of different sweep radii after robots fail: :func:`planners.replan` for ``plan.radii``.

    Parameters
    ----------
    plan, progress, alive, positions, cost_model, late, obstacles
        As in :func:`planners.replan`; ``plan`` has ``radii`` (from ``plan_sweep(..., radii=[...])``
        or a re-plan of one). A survivor's rest of its own path is kept; the ground the failed robots
        left is planned afresh at the survivors' radii (see the module). ``obstacles`` are cut out of
        each radius's free space (a disc that would split it is left out: ``repairs["obstacle_ignored"]``;
        discs covering all of it are ignored for that radius: ``repairs["replan.obstacles_ignored"]``); a
        survivor's rest through a disc is cut there and joined round it (``repairs["obstacle_cut"]``),
        the ground it gives up is left work, and left ground no survivor's disc can touch is in
        ``unreached_area``.

    Returns
    -------
    Plan
        With ``radii`` and ``speeds`` kept, an empty path for each robot not alive, and
        ``diagnostics["replan"]``: ``alive``, ``left_area`` (the failed robots' ground still to sweep,
        that the survivors' discs touch), ``left_coverage`` (the share of it the new paths sweep),
        ``unreached_area`` (left ground no survivor's disc touches), ``shares`` (each survivor class's
        share of the left ground, widest first), ``classes`` and ``seconds``; ``"repairs"`` as in
        :func:`planners.replan` (``replan.part_apart``: survivors standing in a part of their free space
        apart from their class, who keep to their rests).

    Raises
    ------
    TypeError, ValueError
        As :func:`planners.replan`: no survivor, unknown robot, progress out of range, positions or
        ``late`` of the wrong shape, a survivor walled off from its free space.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> from planners.mixed import plan_mixed
    >>> plan = plan_mixed(box(0, 0, 200, 100), [15.0, 10.0], iterations=1, layouts=["end"])
    >>> new = replan_mixed(plan, [0.0, 0.0], [1], [p.coords[0] for p in plan.paths])
    >>> new.paths[0].is_empty, round(new.diagnostics["replan"]["left_coverage"], 3) >= 0.999
    (True, True)
    """
    t0 = time.perf_counter()
    _check_plan(plan)
    k = plan.n_robots
    progress, survivors, positions, cm, held, discs = _check_args(
        plan, progress, alive, positions, cost_model, late, obstacles)
    repairs = Repairs()
    timings: dict[str, float] = {}
    radii = list(plan.radii)
    clearance = float(plan.diagnostics.get("start_clearance", 0.0))

    t = time.perf_counter()
    share = [plan.sweep_lengths[i] / p.length if p.length > 0 else 0.0 for i, p in enumerate(plan.paths)]
    rests = [_rest_line(p, float(progress[i]), share[i]) for i, p in enumerate(plan.paths)]
    failed = [i for i in range(k) if i not in survivors and not rests[i][0].is_empty]
    # a failed robot swept its path up to where it stands, which may lie behind its progress (a follower's
    # target runs ahead of the robot): the nearest point of the stretch behind its progress
    reached = [float(d) for d in progress]
    for i in failed:
        p, d = plan.paths[i], reached[i]
        back = substring(p, max(d - _BEHIND * radii[i], 0.0), d) if d > 0 else None
        if isinstance(back, LineString) and back.length > 0:
            at = shapely.Point(positions[i])
            if back.distance(at) <= radii[i]:
                reached[i] = max(d - _BEHIND * radii[i], 0.0) + float(back.project(at))
    done = [substring(p, 0.0, reached[i]) if not p.is_empty and reached[i] > 0 else LineString()
            for i, p in enumerate(plan.paths)]
    r_min = min(radii[i] for i in survivors)
    reach = shapely.buffer(free_space(plan.area, r_min), r_min, quad_segs=QUAD_SEGS)
    timings["leftover"] = time.perf_counter() - t

    t = time.perf_counter()
    classes, apart, alone = _classes(plan, survivors, positions, rests, cm, discs, held, clearance, repairs)
    if not classes:
        raise ValueError("no survivor stands where its disc's free space lets it work; check positions")
    if failed:
        # what the survivors will sweep anyway: their heads (ways in and rests, round the failed bodies),
        # those apart from their class too
        heads = [(LineString(h.coords), cl.radius) for cl in classes for h in cl.heads if len(h.coords) > 1]
        heads += [(LineString(h.coords), radii[i]) for i, h in alone.items() if len(h.coords) > 1]
        # the failed robots' ground, and the survivors' own where a failed body made them give a stretch up
        region = _swept_lines([(plan.paths[i], radii[i]) for i in failed]
                              + ([(rests[j][0], radii[j]) for j in survivors] if len(discs) else []), repairs)
        swept = _swept_lines([(d, radii[i]) for i, d in enumerate(done) if not d.is_empty] + heads, repairs)
        left_all = _difference(region, swept, repairs)
    else:
        left_all = Polygon()
    reachable = shapely.union_all([cl.coverable for cl in classes])
    left = shapely.intersection(left_all, shapely.intersection(reach, reachable))
    pieces = [g for g in getattr(left, "geoms", [left]) if g.area > _SLIVER * r_min * r_min]
    left = shapely.union_all(pieces) if pieces else Polygon()
    unreached = float(shapely.intersection(left_all, reach).area - left.area)
    timings["classes"] = time.perf_counter() - t

    t = time.perf_counter()
    body = (plan.diagnostics.get("conflicts") or {}).get("robot_radius")
    tours: dict = {}
    n = len(classes)
    idle = SimpleNamespace(lines=[list(cl.heads) for cl in classes], shares=[0.0] * n, lost=0.0, makespan=0.0,
                           moved=0, moved_robots=[])
    cands = [idle]
    if left.is_empty:
        best = idle
    else:
        cands = [_candidate(left, classes, [1.0 if c == j else 0.0 for c in range(n)], tours, repairs, timings, body)
                 for j in range(n)]
        if n > 1:
            shares = np.array([sum(2.0 * cl.radius * (plan.speeds[i] if plan.speeds else 1.0) for i in cl.members)
                               for cl in classes])
            shares = shares / shares.sum()
            for _ in range(MIXED_REPLAN_ROUNDS):
                cand = _candidate(left, classes, shares.tolist(), tours, repairs, timings, body)
                cands.append(cand)
                times = np.maximum(cand.times, 1e-12)
                # a class's time grows about with its share: half way (in ratio) towards equal times
                shares = shares * np.sqrt(times.mean() / times)
                shares = shares / shares.sum()
        spans = np.array([c.makespan for c in cands])
        best = cands[int(np.flatnonzero(spans <= spans.min() * (1 + 1e-9))[0])]
    timings["split"] = time.perf_counter() - t

    t = time.perf_counter()
    if body is None or len(survivors) < 2:
        new = _assemble(best, plan, classes, rests, positions, cm, alone)
    else:
        # kept apart as replan does (the survivors only, on the real timeline); a robot done with its path
        # stands where it ended, and a plan whose waits hold another robot until it has parked in that one's
        # way leaves a meeting no wait frees: the candidates in order of makespan, the first without such a
        # meeting (else the fewest, then the fewest conflicts, then the smallest makespan)
        order = sorted(range(len(cands)), key=lambda c: cands[c].makespan)
        tried = []
        for c in order:
            safe, parked = _kept_apart(_assemble(cands[c], plan, classes, rests, positions, cm, alone), body, survivors,
                                       held)
            tried.append((parked, safe.diagnostics["conflicts"]["left"], max(safe.times), len(tried), c, safe))
            if not parked:
                break
        *_, pick, new = min(tried)
        best = cands[pick]
        if tried[0][0]:
            repairs.count("replan.parked_in_way", tried[0][0])  # the fastest candidate's meetings avoided
    timings["apart"] = time.perf_counter() - t
    ground = _swept_lines([(p, radii[i]) for i, p in enumerate(new.paths)], repairs)
    covered = float(shapely.intersection(left, ground).area) if not left.is_empty else 0.0
    seconds = time.perf_counter() - t0
    timings["total"] = seconds
    if apart:
        repairs.count("replan.part_apart", apart)
    new.diagnostics.update({
        "replan": {
            "alive": survivors,
            "left_area": float(left.area),
            "left_coverage": covered / left.area if left.area > 0 else 1.0,
            "unreached_area": max(unreached, 0.0),
            "shares": [float(s) for s in best.shares],
            "parked": int(getattr(best, "moved", 0)),
            "classes": [{"radius": cl.radius, "robots": list(cl.members)} for cl in classes],
            "seconds": seconds,
        },
        "start_clearance": clearance,
        "repairs": repairs.as_dict(),
        "timings": timings,
    })
    return new
