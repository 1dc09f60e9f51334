"""Leaving a depot: the order robots packed closer than the plan's reach leave in, and their ways out.

Robots that start packed together (a charging dock, ``sweep-compare --starts depot``) stand in each
other's way until they leave: a path that runs past a packed robot's start sooner cannot be freed by
a wait (the robot cannot step aside). :func:`leave_depot` gives such a plan the order its robots
leave in, each robot's way to its piece clear of the robots still standing, and its waits found
again in that order. :func:`planners.plan_sweep` runs it in its conflict step when it is given
starts (``avoid_conflicts=True``); a plan from another planner gets it from
:func:`leave_depot` directly (``baselines.starts.leave_depot`` is this function).

Examples
--------
>>> from shapely.geometry import LineString
>>> from planners import Plan, resolve_conflicts
>>> plan = resolve_conflicts(Plan.from_paths([LineString([(0, 0), (20, 0)])], 1.0), 1.0)
>>> leave_depot(plan, 1.0, None) is plan  # no starts: nothing to leave
True
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Point

from areas import free_space
from areas.checks import check_number

__all__ = ["leave_depot"]

#: A robot leaving the depot first steps this far (in body radii) straight away from the robots that stay,
#: so that its way out starts outside the discs it keeps clear of.
_STEP_OUT = 0.25
# a robot has left the depot once it stands this many reaches from every robot still there
_GONE = 2.0
# where along a piece that is looked at, in body radii
_SAMPLE = 0.25
# the discs kept clear are drawn as polygons of this many segments per quarter, round the circle
_QUAD_SEGS = 32


def leave_depot(plan, robot_radius: float, body_free_space=None, *, budget: int = 12):
    """The plan with the order its packed robots leave their depot in, each robot's way to its piece
    kept clear of the robots still standing there, and the waits found again in that order.

    A robot packed at a depot (closer than ``2 * robot_radius`` to another, see
    :func:`planners.conflicts.resolve_conflicts`) stands in the others' way until it leaves: a
    path that runs past its start sooner cannot be freed by a wait (it cannot step aside). The
    robots leave one after another: each in turn is one whose piece (the part of its path on the
    tour, which sweeps and is kept) runs clear of every robot still standing (not closer than the
    plan allows, ``min(2 * robot_radius, the start distance)``) until it stands ``_GONE`` reaches
    from all of them; its way there (the approach, which only drives) is kept if it runs clear too,
    else it steps out straight away from the robots that stay and takes the shortest way round them
    in ``body_free_space`` (where its centre may be; default: the free space at the plan's
    ``start_clearance``). Of the robots that can leave, the one with the longest planned time goes
    first (the others wait for it), then the one with the shortest detour.
    The waits are then found with that order tried first (:func:`planners.conflicts.resolve_conflicts`,
    ``order=``, the paths kept as they are). While conflicts are left, the pieces of the robots in them
    are driven backwards one at a time (a local search of at most ``budget`` layouts, each with its own
    order and ways out), as long as that leaves fewer conflicts or the same sooner.

    The plan is returned unchanged if it has no robots packed so close or no conflicts left, or, with
    ``diagnostics["depot"] = {"skipped": n}``, for a team of ``n`` driving robots more than
    :data:`planners.conflicts.LAYOUT_MAX_ROBOTS` (each evaluation is a waits pass, quadratic in the team,
    as for plan_sweep's layout search: 50 robots took minutes); else the
    better of the two (fewer conflicts left, then the sooner makespan). ``diagnostics["depot"]``
    says what was done: ``order``, ``rerouted`` (the robots whose way out changed), ``reversed`` (whose
    pieces are driven backwards), ``added`` (the length the ways out add), ``stuck`` (robots that left
    though their piece runs past one standing), ``left_before`` and ``left`` (the conflicts left
    without and with it), ``evaluations`` and ``kept`` (whether the new plan was kept); a kept plan with
    changed ways out counts them as the repair ``diagnostics["repairs"]["depot_way_out"]``. A plan that
    has ``diagnostics["depot"]`` already is returned as it is.

    Examples
    --------
    >>> from areas import builtin_map
    >>> from planners import plan_sweep
    >>> packed = [(9.54, 9.54), (27.99, 9.54), (18.765, 25.518)]  # three bodies of 9 in a corner
    >>> plan = plan_sweep(builtin_map("pillar_hall"), 3, 15.0, starts=packed, start_clearance=9.0, robot_radius=9.5)
    >>> d = plan.diagnostics["depot"]  # plan_sweep ran it: robot 2 leaves first, on a new way out
    >>> d["order"], d["rerouted"], d["left_before"], d["left"], plan.diagnostics["repairs"]
    ([2, 1, 0], [2], 1, 0, {'depot_way_out': 1})
    """
    import dataclasses

    rr = check_number(robot_radius, "robot_radius", positive=True)
    if "depot" in plan.diagnostics:  # done already (by plan_sweep): once is the step
        return plan
    info = plan.diagnostics.get("conflicts") or {}
    if plan.starts is None or not info.get("close_starts") or not info.get("left") or not plan.pieces:
        return plan
    from planners import conflicts

    driving = _driving(plan)
    if len(driving) > conflicts.LAYOUT_MAX_ROBOTS:
        return dataclasses.replace(plan, diagnostics={**plan.diagnostics, "depot": {"skipped": len(driving)}})
    if body_free_space is None:  # where a start may be (planners.starts)
        clearance = float(plan.diagnostics.get("start_clearance", 0.0))
        body_free_space = free_space(plan.area, clearance) if clearance > 0 else plan.area
    depot = _Depot(plan, rr, body_free_space)
    best = depot.evaluate(frozenset())
    tried, evaluations = {frozenset()}, 1
    while best["left"] and evaluations < budget:
        found = None
        for i in best["involved"]:
            flips = best["flips"] ^ {i}
            if flips in tried or evaluations >= budget:
                continue
            tried.add(flips)
            evaluations += 1
            out = depot.evaluate(flips)
            if (out["left"], out["plan"].makespan) < (best["left"], best["plan"].makespan) and (
                    found is None or (out["left"], out["plan"].makespan) < (found["left"], found["plan"].makespan)):
                found = out
        if found is None:
            break
        best = found
    new = best["plan"]
    kept = (best["left"], new.makespan) < (int(info["left"]), plan.makespan)
    summary = {"order": best["order"], "rerouted": best["rerouted"], "reversed": sorted(best["flips"]),
               "added": best["added"], "stuck": best["stuck"], "left_before": int(info["left"]),
               "left": best["left"], "evaluations": evaluations, "kept": bool(kept)}
    out = new if kept else plan
    diagnostics = {**out.diagnostics, "depot": summary}
    if kept and best["rerouted"]:  # a changed way out changes the result: counted
        repairs = dict(diagnostics.get("repairs") or {})
        repairs["depot_way_out"] = repairs.get("depot_way_out", 0) + len(best["rerouted"])
        diagnostics["repairs"] = repairs
    return dataclasses.replace(out, diagnostics=diagnostics)


def _driving(plan) -> list[int]:
    """The robots of ``plan`` that drive a piece of its tour."""
    return [i for i, p in enumerate(plan.paths) if not p.is_empty and plan.pieces[i] is not None]


class _Depot:
    """The robots' starts, the pieces of the plan, and the ways out found so far (see :func:`leave_depot`)."""

    def __init__(self, plan, rr: float, body_free_space):
        from shapely.ops import substring

        self.plan, self.rr, self.body = plan, rr, body_free_space
        self.reach = 2.0 * rr
        self.starts = np.asarray(plan.starts, float)
        self.active = _driving(plan)
        s = self.starts
        d0 = np.hypot(*(s[:, None, :] - s[None, :, :]).transpose(2, 0, 1))
        self.keep = np.minimum(self.reach, d0 * (1 - 1e-6))  # how close a pair may come (conflicts._reach)
        self.heads, self.pieces = {}, {}
        for i in self.active:
            path, piece = plan.paths[i], plan.pieces[i]
            a = max(path.length - (piece.end - piece.start), 0.0)  # the approach's length (PathPiece)
            self.heads[i] = substring(path, 0.0, a) if a > 1e-9 else None
            self.pieces[i] = (substring(path, a, path.length) if a < path.length - 1e-12
                              else shapely.LineString([path.coords[-1]] * 2))
        self.routers: dict = {}
        self.times = np.asarray(plan.times, float)

    def clear(self, line, i, standing) -> bool:
        return all(line.distance(Point(self.starts[j])) >= self.keep[i, j] for j in standing if j != i)

    def leaving(self, piece, standing):
        """The part of a piece before it first stands ``_GONE`` reaches from every robot standing (it has
        left the depot: a later pass is for the waits, the others gone by then)."""
        if not standing or piece.length <= 0:
            return piece
        from shapely.ops import substring

        s = np.arange(0.0, piece.length + _SAMPLE * self.rr, _SAMPLE * self.rr).clip(max=piece.length)
        xy = shapely.get_coordinates(shapely.line_interpolate_point(piece, s))
        far = np.hypot(*(xy[:, None, :] - self.starts[standing][None, :, :]).transpose(2, 0, 1)).min(axis=1)
        gone = np.flatnonzero(far >= _GONE * self.reach)
        return piece if not len(gone) else substring(piece, 0.0, max(float(s[gone[0]]), 1e-9))

    def way(self, i, standing, target):
        """Robot ``i``'s way from its start to ``target`` round the discs of the ``standing`` robots (None
        if there is none): a step straight away from those near it, then the shortest way in the body
        free space without their discs."""
        from planners.visibility import FreeSpaceRouter

        p, rr, keep, starts = self.starts[i], self.rr, self.keep, self.starts
        near = [j for j in standing if np.hypot(*(starts[j] - p)) < keep[i, j] + 2 * _STEP_OUT * rr]
        out = p
        if near:
            away = np.sum([(p - starts[j]) / np.hypot(*(p - starts[j])) for j in near], axis=0)
            if np.hypot(*away) < 1e-9:
                return None
            out = p + _STEP_OUT * rr * away / np.hypot(*away)
            # the step must take it away from every robot near it (else it is hemmed in and waits its turn)
            if any(np.hypot(*(out - starts[j])) < keep[i, j] for j in standing):
                return None
        key = (i, frozenset(standing))
        if key not in self.routers:
            grow = 1.0 / math.cos(math.pi / (4 * _QUAD_SEGS))  # the polygon round each disc, not inside it
            discs = [Point(starts[j]).buffer(keep[i, j] * grow, quad_segs=_QUAD_SEGS) for j in standing]
            free = self.body.difference(shapely.union_all(discs)) if discs else self.body
            try:
                self.routers[key] = (free, FreeSpaceRouter(free)) if not free.is_empty else None
            except ValueError:
                self.routers[key] = None
        if self.routers[key] is None:
            return None
        free, router = self.routers[key]
        grown = free.buffer(1e-9)
        if not grown.contains(Point(out)) or not grown.contains(Point(target)):
            return None
        try:
            line = router.path(tuple(out), tuple(target))
        except ValueError:
            return None
        coords = np.vstack([p[None, :], np.asarray(line.coords)]) if near else np.asarray(line.coords)
        way = shapely.LineString(coords)
        return way if self.clear(way, i, standing) else None

    def evaluate(self, flips: frozenset) -> dict:
        """The plan with the pieces of ``flips`` driven backwards, its depot order, ways out and waits."""
        import dataclasses

        from planners.conflicts import resolve_conflicts
        from planners.plan import turning_angles

        pieces = {i: (shapely.LineString(np.asarray(self.pieces[i].coords)[::-1]) if i in flips else self.pieces[i])
                  for i in self.active}
        standing, order, ways, stuck, added = list(self.active), [], {}, [], 0.0
        while standing:
            best = None
            for i in standing:
                others = [j for j in standing if j != i]
                if not self.clear(self.leaving(pieces[i], others), i, others):
                    continue
                head = self.heads[i] if i not in flips else None
                way, extra = None, 0.0
                if head is None or not self.clear(head, i, others):
                    target = pieces[i].coords[0]
                    way = self.way(i, [] if i in flips and self._plain_clear(i, target, others) else others,
                                   target)
                    if way is None:
                        continue
                    extra = way.length - (0.0 if self.heads[i] is None else self.heads[i].length)
                key = (-self.times[i], extra) if extra <= 1e-9 else (np.inf, extra)
                if best is None or key < best[0]:
                    best = (key, i, way, extra)
            if best is None:  # everyone left runs past one standing: the one in the fewest ways goes
                i = min(standing, key=lambda n: (sum(not self.clear(self.leaving(pieces[n], [j]), n, [j])
                                                     for j in standing if j != n), n))
                stuck.append(i)
                if i in flips or self.heads[i] is None:
                    ways[i] = self.way(i, [], pieces[i].coords[0])
            else:
                _, i, way, extra = best
                if way is not None:
                    ways[i], added = way, added + extra
            order.append(i)
            standing.remove(i)
        plan = self.plan
        paths, dead, turning = list(plan.paths), list(plan.deadhead_lengths), list(plan.turning)
        for i in self.active:
            if i not in ways and i not in flips:
                continue
            way = ways.get(i)
            if way is None:  # a reversed piece and no way to it: the layout cannot be driven
                return {"flips": flips, "left": np.inf, "plan": plan, "involved": [], "order": order,
                        "rerouted": [], "added": 0.0, "stuck": stuck}
            line = np.vstack([np.asarray(way.coords), np.asarray(pieces[i].coords)[1:]])
            old = 0.0 if self.heads[i] is None else self.heads[i].length
            paths[i] = shapely.LineString(line)
            dead[i] = float(dead[i] + way.length - old)
            turning[i] = float(turning_angles(line).sum())
        on_tour = tuple(None if p is None else p._replace(reverse=p.reverse != (n in flips))
                        for n, p in enumerate(plan.pieces))
        bare = dataclasses.replace(plan, paths=paths, deadhead_lengths=dead, turning=turning, pieces=on_tour,
                                   waits=())
        info = plan.diagnostics.get("conflicts") or {}
        new = resolve_conflicts(bare, info.get("robot_radius", self.rr), robots=self.active, order=order)
        left = int(new.diagnostics["conflicts"]["left"])
        involved = set()
        if left:
            for c in new.conflicts(info.get("robot_radius", self.rr)):
                a, b = c.robots
                if c.distance < self.keep[a, b]:
                    involved |= {a, b}
        return {"flips": flips, "left": left, "plan": new, "involved": sorted(involved), "order": order,
                "rerouted": sorted(ways), "added": float(added), "stuck": stuck}

    def _plain_clear(self, i, target, others) -> bool:
        """Whether robot i's shortest way to ``target`` (no discs) runs clear of the ``others`` already."""
        way = self.way(i, [], target)
        return way is not None and self.clear(way, i, others)
