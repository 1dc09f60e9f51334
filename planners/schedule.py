"""Time-parameterised paths: when each robot of a plan is where, and when two of them meet.

A robot drives its path at its speed, turns in place at a vertex for ``turn_cost``
seconds per radian when the plan's cost model counts turning, stands still where
the plan makes it wait (:class:`Wait`), and stays at the end of its path once it is
done. Its motion is then piecewise linear in time: :class:`RobotSchedule` holds the
breakpoints (time, arc length, position), waits and turns included.

:func:`find_conflicts` finds the pairs of robots whose bodies (discs of
``robot_radius``) come closer than ``2 * robot_radius`` at the same time, exactly:
between two consecutive breakpoints of either robot both move linearly, so their
separation is a linear function of time and its closest approach, and the times
it falls below ``2 * robot_radius``, are the roots of a quadratic.

Examples
--------
>>> import numpy as np
>>> from shapely.geometry import LineString
>>> a = RobotSchedule.drive(LineString([(0, 0), (10, 0)]), speed=1.0)
>>> b = RobotSchedule.drive(LineString([(10, 0), (0, 0)]), speed=1.0)  # head on
>>> a.position_at([0.0, 2.5, 99.0]).tolist()
[[0.0, 0.0], [2.5, 0.0], [10.0, 0.0]]
>>> [(c.robots, round(c.start, 6), round(c.end, 6), round(c.distance, 6)) for c in find_conflicts([a, b], 1.0)]
[((0, 1), 4.0, 6.0, 0.0)]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from areas.checks import check_number

__all__ = ["Conflict", "RobotSchedule", "Wait", "find_conflicts"]

# relative tolerance of the contact test: separations within this of 2 * robot_radius count as touching, not closer
_TOUCH = 1e-9


class Wait(NamedTuple):
    """A robot stands still at arc length ``arc`` of its path for ``duration`` (plan time units).

    ``after`` is the robot it waits for (-1 if none) and ``after_arc`` the arc length
    that robot has reached on its own path when the wait ends: an executor that
    runs late keeps the order by releasing the wait only once ``after`` got there.
    """

    robot: int
    arc: float
    duration: float
    after: int = -1
    after_arc: float = 0.0


class Conflict(NamedTuple):
    """Two robots' bodies closer than ``2 * robot_radius`` from ``start`` to ``end``.

    ``time`` is the moment of closest approach, ``distance`` the centres' distance
    then, and ``where`` the two robots' positions then, ``((xa, ya), (xb, yb))``.
    """

    robots: tuple[int, int]
    start: float
    end: float
    time: float
    distance: float
    where: tuple[tuple[float, float], tuple[float, float]]


@dataclass(frozen=True)
class RobotSchedule:
    """One robot's motion: piecewise linear between breakpoints, still after the last.

    Attributes
    ----------
    times : ndarray, shape (n,)
        Breakpoint times, strictly increasing, from 0.
    arcs : ndarray, shape (n,)
        Arc length along the path at each breakpoint (non-decreasing; equal across a wait or a turn).
    points : ndarray, shape (n, 2)
        Position at each breakpoint.
    """

    times: np.ndarray
    arcs: np.ndarray
    points: np.ndarray

    def __post_init__(self):
        t = np.asarray(self.times, float).reshape(-1)
        s = np.asarray(self.arcs, float).reshape(-1)
        p = np.asarray(self.points, float).reshape(-1, 2)
        if not (len(t) == len(s) == len(p) >= 1):
            raise ValueError(f"RobotSchedule: {len(t)} times, {len(s)} arcs and {len(p)} points; give one of "
                             f"each per breakpoint (at least one)")
        if len(t) > 1 and not (np.diff(t) > 0).all():
            raise ValueError("RobotSchedule.times must be strictly increasing")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "arcs", s)
        object.__setattr__(self, "points", p)
        # contiguous copies of the coordinates for np.interp (find_conflicts interpolates them many times)
        object.__setattr__(self, "xs", np.ascontiguousarray(p[:, 0]))
        object.__setattr__(self, "ys", np.ascontiguousarray(p[:, 1]))

    @classmethod
    def drive(cls, path, speed: float, *, waits=(), turn_cost: float = 0.0, start=None) -> RobotSchedule:
        """The schedule of driving ``path`` (a LineString or (n, 2) coordinates) at ``speed``.

        ``waits``: ``(arc, duration)`` pairs (or :class:`Wait`); ``turn_cost``: seconds of
        turning in place per radian of heading change at each vertex; ``start``: where an
        idle robot (empty path) stands.

        Examples
        --------
        >>> s = RobotSchedule.drive([(0, 0), (4, 0), (4, 3)], speed=2.0, waits=[(2.0, 5.0)])
        >>> s.times.tolist(), s.arcs.tolist(), s.end_time
        ([0.0, 1.0, 6.0, 7.0, 8.5], [0.0, 2.0, 2.0, 4.0, 7.0], 8.5)
        """
        check_number(speed, "speed", positive=True)
        check_number(turn_cost, "turn_cost", minimum=0.0)
        return _Route(path, turn_cost, start).drive(speed, waits)

    @property
    def end_time(self) -> float:
        """When the robot reaches the end of its path (waits and turns included)."""
        return float(self.times[-1])

    @property
    def waited(self) -> float:
        """Total time the robot stands still (waits and turns in place)."""
        dt = np.diff(self.times)
        return float(dt[np.diff(self.arcs) <= 0].sum())

    def position_at(self, t) -> np.ndarray:
        """Positions at times ``t`` (any shape; result shape ``t.shape + (2,)``); still before 0 and after the end."""
        t = np.asarray(t, float)
        flat = t.reshape(-1)
        x = np.interp(flat, self.times, self.xs)
        y = np.interp(flat, self.times, self.ys)
        return np.stack([x, y], axis=-1).reshape(t.shape + (2,))

    def arc_at(self, t) -> np.ndarray:
        """Arc length along the path reached at times ``t``."""
        return np.interp(np.asarray(t, float), self.times, self.arcs)

    def time_at(self, arc: float) -> float:
        """The first time the robot reaches arc length ``arc``."""
        i = int(np.searchsorted(self.arcs, arc, side="left"))
        if i >= len(self.arcs):
            return self.end_time
        if i == 0 or self.arcs[i] == arc:
            return float(self.times[i])
        a0, a1 = self.arcs[i - 1], self.arcs[i]
        return float(self.times[i - 1] + (arc - a0) / (a1 - a0) * (self.times[i] - self.times[i - 1]))


class _Route:
    """What :meth:`RobotSchedule.drive` needs of a path that does not depend on its waits (its
    vertices, arc lengths and turns), worked out once for a robot whose waits are tried many times
    (:func:`planners.resolve_conflicts`); :meth:`drive` gives the very same schedule as
    :meth:`RobotSchedule.drive`."""

    def __init__(self, path, turn_cost: float = 0.0, start=None):
        c = np.asarray(getattr(path, "coords", path), float).reshape(-1, 2)
        self.empty = len(c) == 0
        if self.empty:
            self.at = np.zeros(2) if start is None else np.asarray(start, float).reshape(2)
            return
        seg = np.hypot(*np.diff(c, axis=0).T)
        keep = np.concatenate([[True], seg > 1e-12])
        c = c[keep]
        arcs = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(c, axis=0).T))])
        # stops: (arc, duration) at each vertex that turns (the waits are added to them)
        stops: list[tuple[float, float]] = []
        if turn_cost > 0 and len(c) >= 3:
            d = np.diff(c, axis=0)
            h = np.arctan2(d[:, 1], d[:, 0])
            turn = np.abs((np.diff(h) + np.pi) % (2 * np.pi) - np.pi) * turn_cost
            stops += [(float(a), float(w)) for a, w in zip(arcs[1:-1], turn, strict=True) if w > 0]
        self.c, self.arcs, self.stops = c, arcs, stops

    def drive(self, speed: float, waits=()) -> RobotSchedule:
        """The schedule at ``speed`` with ``waits`` (checked by the caller)."""
        if self.empty:
            return RobotSchedule(np.zeros(1), np.zeros(1), self.at[None, :])
        c, arcs = self.c, self.arcs
        stops = list(self.stops)
        for w in waits:
            arc, duration = (w.arc, w.duration) if isinstance(w, Wait) else w
            if duration > 0:
                stops.append((float(min(max(arc, 0.0), arcs[-1])), float(duration)))
        # breakpoints: the vertices, and each stop's arc twice (arrive, leave)
        stop_arcs = np.array([a for a, _ in stops], float)
        all_arcs = np.concatenate([arcs, stop_arcs, stop_arcs])
        kind = np.concatenate([np.zeros(len(arcs)), np.ones(len(stops)), 2 * np.ones(len(stops))])
        dwell = np.concatenate([np.zeros(len(arcs)), np.zeros(len(stops)), [w for _, w in stops]])
        order = np.lexsort((kind, all_arcs))
        all_arcs, dwell = all_arcs[order], dwell[order]
        move = np.diff(all_arcs) / speed
        times = np.concatenate([[0.0], np.cumsum(move + dwell[1:])])
        pts = np.column_stack([np.interp(all_arcs, arcs, c[:, 0]), np.interp(all_arcs, arcs, c[:, 1])])
        # a vertex on a stop's arc, or a zero-length move, gives two breakpoints at one time and place: keep one
        keep = np.concatenate([[True], np.diff(times) > 0])
        return RobotSchedule(times[keep], all_arcs[keep], pts[keep])


def _pair_conflicts(a: RobotSchedule, b: RobotSchedule, reach: float, pair: tuple[int, int],
                    horizon: float, since: float = 0.0, until: float = np.inf) -> list[Conflict]:
    """Exact conflicts of two schedules: closest approach and threshold crossings per linear interval
    (from ``since`` on: a conflict under way then is reported as starting then).

    With ``until`` only the intervals that begin before it are looked at (the same intervals, so
    the same numbers, as without it): the conflicts that start before ``until`` are found with
    their exact ``start``, but the last one found may be cut short (``end``, ``time``, ``distance``).
    A caller that only wants to know whether one starts before ``until`` saves the rest.
    """
    ta, tb = a.times, b.times
    if since > 0 and since < horizon:  # only the breakpoints after since count (since itself is added)
        ta, tb = ta[ta.searchsorted(since, side="right"):], tb[tb.searchsorted(since, side="right"):]
    cut = until < np.inf and not (since > 0 and since >= horizon)
    if cut:  # up to the first breakpoint at or after until: the intervals that begin before it
        ta, tb = ta[:ta.searchsorted(until, side="left") + 1], tb[:tb.searchsorted(until, side="left") + 1]
    t = np.concatenate([ta, tb])  # their union, sorted (np.union1d without its checks)
    t.sort()
    if len(t):
        t = t[np.concatenate([[True], t[1:] != t[:-1]])]
    t = t[t <= horizon]
    if since > 0:
        t = np.concatenate([[since], t[t > since]]) if since < horizon else t[-1:]
    if len(t) == 0 or t[-1] < horizon:
        t = np.append(t, horizon)
    if cut:
        if t[0] >= until:
            return []  # nothing begins before until
        t = t[:t.searchsorted(until, side="left") + 1]
    # the separation at each breakpoint, by coordinate (np.interp on each robot's contiguous x and y)
    dx = np.interp(t, a.times, a.xs) - np.interp(t, b.times, b.xs)
    dy = np.interp(t, a.times, a.ys) - np.interp(t, b.times, b.ys)
    limit = reach * (1.0 - _TOUCH)
    if len(t) == 1:
        dist = float(np.hypot(dx[0], dy[0]))
        if dist < limit:
            return [Conflict(pair, float(t[0]), float(t[0]), float(t[0]), dist, (tuple(a.points[-1]),
                                                                                  tuple(b.points[-1])))]
        return []
    d0x, d0y = dx[:-1], dy[:-1]
    ddx, ddy = dx[1:] - d0x, dy[1:] - d0y
    qa = ddx * ddx + ddy * ddy
    qb = 2.0 * (d0x * ddx + d0y * ddy)
    qc = (d0x * d0x + d0y * d0y) - limit * limit
    with np.errstate(divide="ignore", invalid="ignore"):
        u_star = np.where(qa > 0, np.minimum(np.maximum(-qb / (2 * qa), 0.0), 1.0), 0.0)
    closest = np.hypot(d0x + u_star * ddx, d0y + u_star * ddy)
    hit = np.flatnonzero(closest < limit)
    if not len(hit):
        return []
    # where each hit interval is below the limit: between the roots of qa u^2 + qb u + qc = 0, within [0, 1]
    qa_h, qb_h, qc_h = qa[hit], qb[hit], qc[hit]
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.maximum(qb_h * qb_h - 4 * qa_h * qc_h, 0.0))
        u0 = np.where(qa_h > 0, (-qb_h - root) / (2 * qa_h), 0.0)
        u1 = np.where(qa_h > 0, (-qb_h + root) / (2 * qa_h), 1.0)
    u0, u1 = np.clip(u0, 0.0, 1.0), np.clip(u1, 0.0, 1.0)
    span = t[1:] - t[:-1]
    # an interval below the limit from end to end gives its breakpoints exactly
    starts = np.where(u0 <= 0.0, t[hit], t[hit] + u0 * span[hit])
    ends = np.where(u1 >= 1.0, t[hit + 1], t[hit] + u1 * span[hit])
    # the closest approach, kept inside [start, end] (t + u * span can round past a breakpoint)
    when = np.clip(np.where(u_star[hit] >= 1.0, t[hit + 1], t[hit] + u_star[hit] * span[hit]), starts, ends)
    dist = closest[hit]
    # one conflict per run of intervals that touch (an interval below the limit up to its end and the next from 0)
    out: list[Conflict] = []
    run = 0
    for n in range(1, len(hit) + 1):
        if n < len(hit) and hit[n] == hit[n - 1] + 1 and u1[n - 1] >= 1.0 and u0[n] <= 0.0:
            continue
        m = run + int(np.argmin(dist[run:n]))
        tm = float(when[m])
        pa, pb = a.position_at(tm), b.position_at(tm)
        out.append(Conflict(pair, float(starts[run]), float(ends[n - 1]), tm, float(dist[m]),
                            (tuple(map(float, pa)), tuple(map(float, pb)))))
        run = n
    return out


def find_conflicts(schedules, robot_radius: float, *, robots=None, against=None) -> list[Conflict]:
    """Every time two robots' bodies come closer than ``2 * robot_radius``, sorted by start time.

    Parameters
    ----------
    schedules : sequence of RobotSchedule
        One per robot.
    robot_radius : float
        Radius of the robots' bodies (discs).
    robots, against : sequence of int, optional
        Check only the pairs of a robot of ``robots`` with one of ``against`` (default: every pair).

    Returns
    -------
    list of Conflict
        A robot that is done stands at its path's end, so a conflict may last up to the
        last robot's end (``end`` is then that time).

    Examples
    --------
    >>> a = RobotSchedule.drive([(0, 0), (10, 0)], speed=1.0)
    >>> b = RobotSchedule.drive([(5, 3), (5, 2)], speed=1.0)  # stops 2 off a's path
    >>> [(c.robots, round(c.start, 6), round(c.end, 6)) for c in find_conflicts([a, b], 1.5)]
    [((0, 1), 2.763932, 7.236068)]
    >>> find_conflicts([a, b], 0.9)
    []
    """
    check_number(robot_radius, "robot_radius", minimum=0.0)
    scheds = list(schedules)
    for i, s in enumerate(scheds):
        if not isinstance(s, RobotSchedule):
            raise TypeError(f"schedules[{i}] must be a RobotSchedule, got {type(s).__name__}")
    k = len(scheds)
    rows = range(k) if robots is None else [int(i) for i in robots]
    cols = range(k) if against is None else [int(i) for i in against]
    horizon = max((s.end_time for s in scheds), default=0.0)
    reach = 2.0 * float(robot_radius)
    lo = np.array([s.points.min(axis=0) for s in scheds]) if k else np.zeros((0, 2))
    hi = np.array([s.points.max(axis=0) for s in scheds]) if k else np.zeros((0, 2))
    out: list[Conflict] = []
    seen = set()
    for i in rows:
        for j in cols:
            pair = (min(i, j), max(i, j))
            if i == j or pair in seen:
                continue
            seen.add(pair)
            # boxes further apart than the reach cannot meet
            if (lo[pair[0]] - hi[pair[1]] >= reach).any() or (lo[pair[1]] - hi[pair[0]] >= reach).any():
                continue
            out += _pair_conflicts(scheds[pair[0]], scheds[pair[1]], reach, pair, horizon)
    out.sort(key=lambda c: (c.start, c.robots))
    return out


def plan_speeds(plan) -> list[float]:
    """Each robot's speed in the plan's own time unit: ``plan.speeds / alpha`` if it has speeds, else ``1 / alpha``.

    With the paper's length cost (alpha = 1) the time unit is the length unit; with
    :meth:`planners.CostModel.time` it is the second. A plan's waits are in this unit.

    Examples
    --------
    >>> from shapely.geometry import LineString
    >>> from planners.plan import CostModel, Plan
    >>> plan_speeds(Plan.from_paths([LineString([(0, 0), (1, 0)])] * 2, 1.0, cost_model=CostModel.time(2.0)))
    [2.0, 2.0]
    """
    own = getattr(plan, "speeds", None)
    alpha = plan.cost_model.alpha
    if own is not None and len(own):
        # Plan.times: robot i drives alpha * length / v_i
        return [float(v) / alpha if alpha > 0 else float(v) for v in own]
    return [1.0 / alpha if alpha > 0 else 1.0] * plan.n_robots


@dataclass(frozen=True)
class Schedule:
    """The time-parameterised paths of a plan's robots (see :meth:`planners.Plan.schedule`).

    Attributes
    ----------
    robots : tuple of RobotSchedule
        One per robot of the plan.
    waits : tuple of Wait
        The plan's waits, their durations in this schedule's time unit.
    robot_radius : float or None
        The body radius :meth:`conflicts` uses by default.
    """

    robots: tuple[RobotSchedule, ...]
    waits: tuple[Wait, ...] = ()
    robot_radius: float | None = None

    @property
    def makespan(self) -> float:
        """When the last robot is done, waits included."""
        return max((s.end_time for s in self.robots), default=0.0)

    def position_at(self, t) -> np.ndarray:
        """Every robot's position at times ``t``: shape ``(k,) + t.shape + (2,)``."""
        return np.stack([s.position_at(t) for s in self.robots]) if self.robots else np.zeros((0, 2))

    def conflicts(self, robot_radius: float | None = None) -> list[Conflict]:
        """:func:`find_conflicts` of these schedules (``robot_radius`` defaults to the schedule's)."""
        r = self.robot_radius if robot_radius is None else robot_radius
        if r is None:
            raise ValueError("conflicts needs a robot_radius: pass one, or make the schedule with one")
        return find_conflicts(self.robots, r)


def plan_schedule(plan, speeds=None, robot_radius: float | None = None) -> Schedule:
    """The schedule of ``plan``: each robot drives its path at its speed, turns and waits included.

    ``speeds`` (one per robot, or one for all) default to :func:`plan_speeds`; the
    plan's waits are scaled by each robot's ``plan speed / speed``, so that a schedule
    at other speeds keeps the waits' meaning when all speeds scale alike (the
    environment's ``max_speed`` for a plan in length units). Turning in place keeps
    its ``turn_cost`` seconds per radian. A robot without a path stands at its start
    (NaN, meeting no one, if the plan has no starts).
    """
    k = plan.n_robots
    own = plan_speeds(plan)
    if speeds is None:
        v = own
    elif np.ndim(speeds) == 0:
        v = [check_number(speeds, "speeds", positive=True)] * k
    else:
        v = [check_number(s, f"speeds[{i}]", positive=True) for i, s in enumerate(speeds)]
        if len(v) != k:
            raise ValueError(f"speeds has {len(v)} entries for a plan of {k} robots; give one per robot")
    if robot_radius is not None:
        check_number(robot_radius, "robot_radius", minimum=0.0)
    waits = tuple(Wait(w.robot, w.arc, w.duration * own[w.robot] / v[w.robot], w.after, w.after_arc)
                  for w in getattr(plan, "waits", ()) or ())
    turn_cost = float(plan.cost_model.turn_cost)
    robots = []
    for i, path in enumerate(plan.paths):
        start = plan.starts[i] if plan.starts is not None else (np.nan, np.nan)
        robots.append(RobotSchedule.drive(path, v[i], waits=[w for w in waits if w.robot == i],
                                          turn_cost=turn_cost, start=start))
    return Schedule(tuple(robots), waits, robot_radius)
