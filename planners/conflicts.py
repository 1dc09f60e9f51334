"""resolve_conflicts: waits that keep a plan's robots out of each other's way (a prioritised pass).

The robots are fixed one after another in a priority order, as in prioritised
multi-agent path finding: each keeps its path, and where it would come closer
than ``2 * robot_radius`` to a robot fixed before it, it waits before the
conflict until the other has gone by. For the first conflict of a robot the
pass tries wait points ever further back along its path (a body's diameter and
more before the conflict) and, for each, the shortest wait (a doubling search,
then bisection) after which its first conflict lies further along its path; a
robot that cannot be freed so (another stands at its path's end for good) keeps
that conflict, counted as left. A few priority orders are tried (the longest
robot first, so that waits fall on those with time to spare, then index order
and its reverse) and the one with the fewest conflicts left, then the smallest
makespan, wins.

The waits are written into the plan (``plan.waits``, :class:`planners.schedule.Wait`)
in the plan's time unit (:func:`planners.schedule.plan_speeds`) and count in its
costs, so ``plan.makespan`` includes them. ``plan.diagnostics["conflicts"]``
says what was done: ``robot_radius``, ``before`` and ``left`` (conflicts without
and with the waits), ``waits`` (how many), ``wait_time`` (their total),
``makespan_before``, ``order`` (the priority order kept) and ``close_starts``: the pairs
of robots that start closer than ``2 * robot_radius`` (packed at a depot). Such a pair
cannot be kept that far apart at the start; it is kept from coming any closer than it
started instead (``before`` and ``left`` count its conflicts at that distance), so
``plan.conflicts(robot_radius)`` still lists its start.

Examples
--------
>>> from shapely.geometry import LineString
>>> from planners.plan import Plan
>>> plan = Plan.from_paths([LineString([(0, 0), (20, 0)]), LineString([(10, -10), (10, 10)])], 1.0)
>>> len(plan.conflicts(1.0))  # they cross (10, 0) at the same time
1
>>> safe = resolve_conflicts(plan, 1.0)
>>> safe.conflicts(1.0), len(safe.waits), safe.diagnostics["conflicts"]["left"]
([], 1, 0)
>>> bool(plan.makespan <= safe.makespan <= plan.makespan + 5.0)  # a short wait: the crossing takes 2 units
True
"""

from __future__ import annotations

import dataclasses

import numpy as np

from areas.checks import check_number

from .plan import Plan
from .schedule import RobotSchedule, Wait, _pair_conflicts, plan_schedule, plan_speeds

__all__ = ["resolve_conflicts"]

# wait points tried before a conflict, in body diameters of travel back along the path
_BACKS = (0.1, 0.5, 1.0, 2.0, 4.0, 8.0)
# fixes tried per robot before its remaining conflict is left
_MAX_FIXES = 60
# bisection steps refining the shortest wait that works
_BISECT = 7


class _Robot:
    """One robot's path, speed and waits so far, and its schedule."""

    def __init__(self, index: int, path, speed: float, turn_cost: float, start):
        self.index, self.path, self.speed, self.turn_cost, self.start = index, path, speed, turn_cost, start
        self.waits: list[Wait] = []
        self.sched = self.drive(self.waits)

    def drive(self, waits) -> RobotSchedule:
        return RobotSchedule.drive(self.path, self.speed, waits=waits, turn_cost=self.turn_cost, start=self.start)


def _reach(a: RobotSchedule, b: RobotSchedule, reach: float) -> float:
    """The distance two robots keep: ``reach``, or less for robots that start closer (packed at a depot):
    they may not come closer than they started."""
    d0 = float(np.hypot(*(a.points[0] - b.points[0])))
    return min(reach, d0 * (1 - 1e-6)) if np.isfinite(d0) else reach


def _first_conflict(sched: RobotSchedule, j: int, fixed: list[_Robot], reach: float):
    """The earliest conflict of robot ``j`` (schedule ``sched``) with the robots fixed before it."""
    best = None
    for other in fixed:
        horizon = max(sched.end_time, other.sched.end_time)
        pair = (j, other.index)
        cs = _pair_conflicts(sched, other.sched, _reach(sched, other.sched, reach), pair, horizon)
        if cs and (best is None or cs[0].start < best.start):
            best = cs[0]
    return best


def _progress(sched: RobotSchedule, j, fixed, reach, arc_end: float, end_c: float, eps: float) -> bool:
    """Whether ``sched`` is free of the old conflict: its first conflict starts past the old one's
    stretch of path (``arc_end``) or after the old one's end ``end_c`` (the fixed robots do not move
    differently, so that is another meeting)."""
    nxt = _first_conflict(sched, j, fixed, reach)
    if nxt is None:
        return True
    return float(sched.arc_at(nxt.start)) > arc_end + eps or nxt.start >= end_c + eps


def _fix(robot: _Robot, c, fixed: list[_Robot], reach: float, horizon: float):
    """The wait (and its schedule) that frees ``robot`` of its first conflict ``c``, or None."""
    j, sched = robot.index, robot.sched
    arc_c, arc_end = float(sched.arc_at(c.start)), float(sched.arc_at(c.end))
    other = next(f for f in fixed if f.index in c.robots and f.index != j)
    if c.start >= other.sched.end_time and c.end >= horizon * (1 - 1e-12):
        return None  # the other robot stands there for good: no wait gets past it
    unit = reach / robot.speed  # time to drive one body diameter
    eps = 1e-9 * max(robot.path.length, 1.0)
    tried = set()
    for back in _BACKS:
        arc_w = max(arc_c - back * reach, 0.0)
        if arc_w in tried:
            continue
        tried.add(arc_w)
        t_w = sched.time_at(arc_w)

        def attempt(w, arc_w=arc_w):
            wait = Wait(j, arc_w, float(w), other.index, 0.0)
            s = robot.drive([*robot.waits, wait])
            return s if _progress(s, j, fixed, reach, arc_end, c.end, eps) else None

        # the longest useful wait outlasts every fixed robot
        w_max = max(horizon - t_w, 0.0) + unit
        w = max(0.05 * unit, (c.end - c.start) / 8.0)
        lo, found = 0.0, None
        while w <= 2 * w_max:
            s = attempt(w)
            if s is not None:
                found = (w, s)
                break
            lo, w = w, 2 * w
        if found is None:
            continue
        hi = found[0]
        for _ in range(_BISECT):
            mid = 0.5 * (lo + hi)
            s = attempt(mid)
            if s is not None:
                found, hi = (mid, s), mid
            else:
                lo = mid
        w, s = found
        release = float(s.times[np.searchsorted(s.arcs, arc_w, side="right") - 1])
        wait = Wait(j, float(arc_w), float(w), other.index, float(other.sched.arc_at(release)))
        return wait, s
    return None


def _prioritised(robots: list[_Robot], order: list[int], reach: float) -> tuple[list[Wait], int]:
    """Fix the robots in ``order``: the waits, and how many conflicts stay."""
    for r in robots:
        r.waits = []
        r.sched = r.drive(())
    fixed: list[_Robot] = []
    left = 0
    by_index = {r.index: r for r in robots}
    for j in order:
        robot = by_index[j]
        for _ in range(_MAX_FIXES):
            c = _first_conflict(robot.sched, j, fixed, reach)
            if c is None:
                break
            horizon = max([f.sched.end_time for f in fixed] + [robot.sched.end_time])
            fix = _fix(robot, c, fixed, reach, horizon)
            if fix is None:
                break
            robot.waits.append(fix[0])
            robot.sched = fix[1]
        fixed.append(robot)
    # what stays, counted over every pair of the final schedules
    for n, a in enumerate(fixed):
        for b in fixed[n + 1:]:
            horizon = max(a.sched.end_time, b.sched.end_time)
            left += len(_pair_conflicts(a.sched, b.sched, _reach(a.sched, b.sched, reach), (a.index, b.index),
                                        horizon))
    return [w for r in robots for w in r.waits], left


def resolve_conflicts(plan, robot_radius: float, *, robots=None):
    """The plan with waits that keep its robots' bodies ``2 * robot_radius`` apart, where waiting can.

    Parameters
    ----------
    plan : Plan
        Any plan; its own waits are dropped and found again.
    robot_radius : float
        The body radius to keep apart (add a margin for an executor that lags its schedule).
    robots : sequence of int, optional
        The robots that drive (default all); the others (failed ones) are ignored.

    Returns
    -------
    Plan
        A copy with ``waits`` and ``diagnostics["conflicts"]`` (see the module docstring).
    """
    if not isinstance(plan, Plan):
        raise TypeError(f"plan must be a planners.Plan, got {type(plan).__name__}")
    r = check_number(robot_radius, "robot_radius", minimum=0.0)
    k = plan.n_robots
    active = list(range(k)) if robots is None else sorted({int(i) for i in robots})
    if any(not 0 <= i < k for i in active):
        raise ValueError(f"robots must be indices of the plan's {k} robots, got {list(robots)}")
    bare = dataclasses.replace(plan, waits=())
    base = plan_schedule(bare)
    speeds = plan_speeds(plan)
    reach = 2.0 * r
    team = [_Robot(i, plan.paths[i], speeds[i], float(plan.cost_model.turn_cost),
                   plan.starts[i] if plan.starts is not None else (np.nan, np.nan)) for i in active]
    before = close = 0
    for n, a in enumerate(active):
        for b in active[n + 1:]:
            sa, sb = base.robots[a], base.robots[b]
            horizon = max(sa.end_time, sb.end_time)
            pair_reach = _reach(sa, sb, reach)
            close += pair_reach < reach
            before += len(_pair_conflicts(sa, sb, pair_reach, (a, b), horizon))
    info = {"robot_radius": r, "before": before, "left": 0, "waits": 0, "wait_time": 0.0,
            "makespan_before": bare.makespan, "order": active, "close_starts": int(close)}
    if before == 0:
        return dataclasses.replace(plan, waits=(), diagnostics={**plan.diagnostics, "conflicts": info})
    ends = {i: base.robots[i].end_time for i in active}
    orders = []
    for order in (sorted(active, key=lambda i: (-ends[i], i)), active, active[::-1]):
        if order not in orders:
            orders.append(order)
    best = None
    for order in orders:
        waits, left = _prioritised(team, order, reach)
        trial = dataclasses.replace(plan, waits=tuple(waits))
        key = (left, trial.makespan, sum(w.duration for w in waits))
        if best is None or key < best[0]:
            best = (key, trial, left, order)
        if left == 0 and not waits:
            break
    _, trial, left, order = best
    info.update(left=left, waits=len(trial.waits), wait_time=float(sum(w.duration for w in trial.waits)),
                order=list(order))
    return dataclasses.replace(trial, diagnostics={**plan.diagnostics, "conflicts": info})
