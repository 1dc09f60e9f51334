"""resolve_conflicts: a layout and waits that keep a plan's robots out of each other's way.

With ``layout=True`` (what :func:`planners.plan_sweep` does) the conflicts are first
resolved by the choice of cut points and path directions, as far as they can be:
a small local search over the plan's layout, each layout scored by its makespan
*with* the waits it still needs (the objective the team lives by). Its changes, for
the robots that wait or are waited for: every combination of their directions
(a piece driven backwards, ``PathPiece.reverse``), the cut between two
neighbouring pieces of a tour moved by half a body diameter to eight, or by a
waiting robot's wait (it drives instead of waiting), the cuts of each tour
rebalanced so that every robot's time *with its waits* is the same (all of the
waits, or half; the waits' time shared out among the robots of the tour,
:meth:`_Layout.rebalance`), and, for a plan with starts, two robots swapping
pieces (each with its own way there), as they are and with the cuts rebalanced
for the new ways (a swap alone leaves the robots unbalanced). A layout that is slower
without waits than the best so far cannot win and is skipped; one without
conflicts is worth its makespan exactly; the others get the waits pass below,
given up as soon as one robot's time reaches the best so far. The best change is
kept and the search goes on from it until none gains, ``budget`` layouts were
scored (``budget + extra_budget`` while the best leaves no conflict but its waits add
more than 3 %: budget on demand), the waits add at most 1 % to the plan's makespan, or
12 layouts in a row left one pair of robots in conflict, none left fewer conflicts
and none as few with a faster makespan (a pair no change of the layout frees, as
where each of two robots starts on the other's path: the search would spend its
budget on it for nothing). Every layout's
pieces still cover the whole tour (a cut moves, it drops nothing), so the plan
sweeps what it swept; the min-max cut's makespan is kept as ``makespan_before``
and the chosen layout's before waits as ``makespan_layout``, so the cost of the
change is reported, not hidden.

Then the waits, a prioritised pass:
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
and its reverse, then the robots by their start time; for up to four robots every
order) and the one with the fewest
conflicts left, then the smallest makespan, wins. With ``late`` (a robot held up, for
:func:`planners.replan`) each robot's schedule starts ``late[i]`` later: the waits are
found on that real timeline, so the others pass a late robot instead of waiting for it,
and the makespan compared is counted from now, ``max(late[i] + times[i])``.

The waits are written into the plan (``plan.waits``, :class:`planners.schedule.Wait`)
in the plan's time unit (:func:`planners.schedule.plan_speeds`) and count in its
costs, so ``plan.makespan`` includes them. ``plan.diagnostics["conflicts"]``
says what was done: ``robot_radius``, ``before`` and ``left`` (conflicts without
and with the waits), ``waits`` (how many), ``wait_time`` (their total),
``makespan_before`` (the plan as given, without waits), ``order`` (the priority order kept),
``left_pairs`` (if a conflict is left: the pairs of robots it is between),
with ``layout=True`` ``makespan_layout``, ``layout`` (the changes kept, in order), ``layout_stuck``
(if the search stopped at a pair no layout it tried freed, see above) and
``layout_evaluations`` (or ``layout_skipped`` for a team of more than ``LAYOUT_MAX_ROBOTS``, or a plan
with starts and no ``approach``: why the waits alone were found),
with ``late`` the robots' start times ``late``, and ``close_starts``: the pairs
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
import itertools

import numpy as np
from shapely.geometry import LineString

from areas.checks import check_bool, check_int, check_number

from .inputs import check_late
from .plan import PathPiece, Plan, turning_angles
from .schedule import RobotSchedule, Wait, _pair_conflicts, _Route, plan_speeds
from .split import _line_between, _Profile

__all__ = ["LAYOUT_MAX_ROBOTS", "resolve_conflicts"]

# wait points tried before a conflict, in body diameters of travel back along the path
_BACKS = (0.1, 0.5, 1.0, 2.0, 4.0, 8.0)
# fixes tried per robot before its remaining conflict is left
_MAX_FIXES = 60
# bisection steps refining the shortest wait that works
_BISECT = 7
# up to this many robots every priority order is tried
_ALL_ORDERS = 4
#: The layout search runs for teams of at most this many driving robots: each of its evaluations is a
#: waits pass, whose cost grows with the square of the team (50 robots on kurabayashi1996: 5.5 CPU s a
#: pass, 40 passes 246 s); larger teams get the waits alone (``diagnostics["conflicts"]["layout_skipped"]``
#: says so).
LAYOUT_MAX_ROBOTS = 12


class _Robot:
    """One robot's path, speed, start time (``late``) and waits so far, and its schedule."""

    def __init__(self, index: int, path, speed: float, turn_cost: float, start, late: float = 0.0, route=None,
                 key=None):
        self.index, self.path, self.speed, self.turn_cost, self.start = index, path, speed, turn_cost, start
        self.late, self.key = late, key  # key: what the robot drives (its piece), for _prioritised's memo
        # the path's part of each schedule, worked out once (or given: _Layout keeps one per piece)
        self.route = _Route(path, turn_cost, start) if route is None else route
        self.waits: list[Wait] = []
        self.reaches: dict[int, float] = {}  # _reach with each other robot (for one reach)
        # schedules by waits: the priority orders and a fix's attempts try the same waits again (office's
        # first re-plans: 929 drives, 521 different); a schedule is never changed, so one object serves all
        self._drives: dict[tuple, RobotSchedule] = {}
        self._pairs: dict[tuple, tuple] = {}  # _pair_conflicts of this robot's schedules, see conflicts()
        self.sched = self.drive(self.waits)
        # the box of every place the robot goes (waits do not move it)
        self.lo, self.hi = self.sched.points.min(axis=0), self.sched.points.max(axis=0)

    def apart(self, other: _Robot, reach: float) -> bool:
        """Whether the two robots' boxes lie further apart than ``reach``: they cannot meet."""
        return bool((self.lo - other.hi >= reach).any() or (other.lo - self.hi >= reach).any())

    def conflicts(self, sched: RobotSchedule, other: RobotSchedule, *args, until: float = np.inf):
        """``_pair_conflicts(sched, other, *args, until=until)``, kept: with the schedules memoised the
        orders and attempts check the same pair again (office's first re-plans: 1,139 checks, 768
        different). Keyed by the schedules' identity; the entry holds them, so an id is not reused."""
        key = (id(sched), id(other), args, until)
        hit = self._pairs.get(key)
        if hit is None:
            hit = self._pairs[key] = (sched, other, _pair_conflicts(sched, other, *args, until=until))
        return hit[2]

    def drive(self, waits) -> RobotSchedule:
        # what the schedule depends on: each wait's arc and duration, in order
        key = tuple((w.arc, w.duration) if isinstance(w, Wait) else tuple(w) for w in waits)
        s = self._drives.get(key)
        if s is None:
            s = self._drives[key] = _delayed(self.route.drive(self.speed, waits), self.late)
        return s


def _delayed(s: RobotSchedule, late: float) -> RobotSchedule:
    """The schedule ``s`` started ``late`` later: the robot stands at its start until then."""
    if late <= 0:
        return s
    times = np.concatenate([[0.0], s.times + late])
    # the shift rounds: breakpoints less than an ulp of the shifted time apart (a wait placed next to a
    # vertex) fall on one time; keep the first of them, as RobotSchedule.drive does for two at one time
    keep = np.concatenate([[True], np.diff(times) > 0])
    return RobotSchedule(times[keep], np.concatenate([[0.0], s.arcs])[keep],
                         np.vstack([s.points[:1], s.points])[keep])


def _reach(a: RobotSchedule, b: RobotSchedule, reach: float) -> float:
    """The distance two robots keep: ``reach``, or less for robots that start closer (packed at a depot):
    they may not come closer than they started."""
    d0 = float(np.hypot(*(a.points[0] - b.points[0])))
    return min(reach, d0 * (1 - 1e-6)) if np.isfinite(d0) else reach


def _first_conflict(sched: RobotSchedule, robot: _Robot, fixed: list[_Robot], reach: float, since: float = 0.0,
                    whole: bool = True, until: float = np.inf):
    """The earliest conflict of ``robot`` (schedule ``sched``) with the robots fixed before it, of those that
    start at ``since`` or later (the caller knows there is none before) and before ``until`` (None if none
    does). Each pair is only looked at up to ``until`` or the earliest start so far (a later one cannot
    win), so the conflict found may be cut short; with ``whole`` it is worked out in full (the same as
    without the bounds), else only its ``start`` is sure."""
    best, best_args, bounded = None, None, False
    j = robot.index
    mine = None
    for other in fixed:
        if robot.apart(other, reach):
            continue
        bound = until if best is None else best.start
        if bound <= since:
            continue  # nothing can start in [since, bound)
        if bound < np.inf:  # only [since, bound] counts: where the two are then may lie far apart
            mine = _window_box(sched, since, bound) if mine is None or mine[0] != bound else mine
            lo, hi = _window_box(other.sched, since, bound)[1:]
            if (mine[1] - hi >= reach).any() or (lo - mine[2] >= reach).any():
                continue
        horizon = max(sched.end_time, other.sched.end_time)
        if other.index not in robot.reaches:  # waits do not move a start: the pair's reach stays
            robot.reaches[other.index] = _reach(sched, other.sched, reach)
        args = (sched, other.sched, robot.reaches[other.index], (j, other.index), horizon, since)
        cs = robot.conflicts(*args, until=bound)
        if cs and cs[0].start < bound:
            best, best_args, bounded = cs[0], args, bound < np.inf
    if whole and best is not None and bounded:
        best = robot.conflicts(*best_args)[0]
    return best


def _window_box(sched: RobotSchedule, t0: float, t1: float):
    """``(t1, lo, hi)``: the box of every place ``sched`` is at from ``t0`` to ``t1`` (it moves straight
    between breakpoints, so the breakpoints in the window and the two around it bound it)."""
    i0 = max(int(sched.times.searchsorted(t0, side="right")) - 1, 0)
    i1 = int(sched.times.searchsorted(t1, side="left")) + 1
    pts = sched.points[i0:i1]
    return t1, pts.min(axis=0), pts.max(axis=0)


def _progress(sched: RobotSchedule, robot, fixed, reach, arc_end: float, end_c: float, eps: float,
              since: float) -> bool:
    """Whether ``sched`` is free of the old conflict: its first conflict starts past the old one's
    stretch of path (``arc_end``) or after the old one's end ``end_c`` (the fixed robots do not move
    differently, so that is another meeting). Before ``since`` (the wait) nothing changed; a conflict
    that starts at ``end_c + eps`` or later passes whatever it is, so the search stops there."""
    nxt = _first_conflict(sched, robot, fixed, reach, since, whole=False, until=end_c + eps)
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

        def attempt(w, arc_w=arc_w, t_w=t_w):
            wait = Wait(j, arc_w, float(w), other.index, 0.0)
            s = robot.drive([*robot.waits, wait])
            return s if _progress(s, robot, fixed, reach, arc_end, c.end, eps, t_w) else None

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


def _prioritised(robots: list[_Robot], order: list[int], reach: float, cutoff=None, memo=None):
    """Fix the robots in ``order``: the waits, and how many conflicts stay; None as soon as a robot's
    time with its waits, ``cutoff[0][i] + waits``, reaches ``cutoff[1]`` (it cannot win).

    ``memo`` (a dict, with each robot's ``key`` saying what it drives): a robot's waits depend only on
    the robots fixed before it and on itself, so they are kept per prefix of the order and taken from
    there when a layout changes only robots later in the order (the layout search's usual case)."""
    for r in robots:
        r.waits = []
        r.sched = r.drive(())
    fixed: list[_Robot] = []
    left, pairs = 0, []
    by_index = {r.index: r for r in robots}
    prefix: tuple = ()
    for j in order:
        robot = by_index[j]
        if memo is not None:
            prefix = (*prefix, (j, robot.key))
            if prefix in memo:
                robot.waits, robot.sched = list(memo[prefix][0]), memo[prefix][1]
                if robot.waits and cutoff is not None and (
                        cutoff[0][j] + sum(w.duration for w in robot.waits) >= cutoff[1]):
                    return None
                fixed.append(robot)
                continue
        for _ in range(_MAX_FIXES):
            c = _first_conflict(robot.sched, robot, fixed, reach)
            if c is None:
                break
            horizon = max([f.sched.end_time for f in fixed] + [robot.sched.end_time])
            fix = _fix(robot, c, fixed, reach, horizon)
            if fix is None:
                break
            robot.waits.append(fix[0])
            robot.sched = fix[1]
            if cutoff is not None and cutoff[0][j] + sum(w.duration for w in robot.waits) >= cutoff[1]:
                return None
        if memo is not None:
            memo[prefix] = (tuple(robot.waits), robot.sched)
        fixed.append(robot)
    # what stays, counted over every pair of the final schedules
    for n, a in enumerate(fixed):
        for b in fixed[n + 1:]:
            if a.apart(b, reach):
                continue
            horizon = max(a.sched.end_time, b.sched.end_time)
            n = len(a.conflicts(a.sched, b.sched, _reach(a.sched, b.sched, reach), (a.index, b.index), horizon))
            if n:
                left += n
                pairs.append((min(a.index, b.index), max(a.index, b.index)))
    return [w for r in robots for w in r.waits], left, sorted(pairs)


def _with_waits(plan, reach: float, active: list[int], late: np.ndarray, cutoff: float | None = None,
                first: list[int] | None = None, lay=None, layout=None):
    """The prioritised pass: ``(plan with waits, info)``, or None if no order finishes before ``cutoff``
    without conflicts left (the plan's time counted from now, :func:`_objective`); ``first``: a priority
    order to try before the heuristic ones (the caller's, as robots leave a depot in turn). ``lay`` and
    ``layout`` (the layout search's :class:`_Layout`, and the layout ``plan`` is of): the robots' routes and
    the waits of each prefix of a priority order are taken from, and kept in, ``lay``'s caches."""
    bare = dataclasses.replace(plan, waits=())
    speeds = plan_speeds(plan)
    turn_cost = float(plan.cost_model.turn_cost)

    def robot(i):
        start = plan.starts[i] if plan.starts is not None else (np.nan, np.nan)
        if lay is None:
            return _Robot(i, plan.paths[i], speeds[i], turn_cost, start, float(late[i]))
        return _Robot(i, plan.paths[i], speeds[i], turn_cost, start, float(late[i]), lay.route(i, layout[i]),
                      layout[i])

    team = [robot(i) for i in active]
    scheds = {r.index: r.sched for r in team}
    before = close = 0
    for n, a in enumerate(active):
        for b in active[n + 1:]:
            sa, sb = scheds[a], scheds[b]
            horizon = max(sa.end_time, sb.end_time)
            pair_reach = _reach(sa, sb, reach)  # a late start stands at the path's first point: the same
            close += pair_reach < reach
            before += len(_pair_conflicts(sa, sb, pair_reach, (a, b), horizon))
    info = {"robot_radius": reach / 2, "before": before, "left": 0, "waits": 0, "wait_time": 0.0,
            "makespan_before": bare.makespan, "order": active, "close_starts": int(close)}
    if late.any():
        info["late"] = late.tolist()
    if before == 0:
        return dataclasses.replace(plan, waits=()), info
    ends = {r.index: r.sched.end_time for r in team}
    orders = [list(first)] if first is not None else []
    for order in (sorted(active, key=lambda i: (-ends[i], i)), active, active[::-1],
                  sorted(active, key=lambda i: (late[i], -ends[i], i))):
        if order not in orders:
            orders.append(order)
    n_heuristic = len(orders)
    # a few robots: every order too (the slower ones are given up early, see _prioritised), unless one
    # of the four above already finishes within _GOOD_ENOUGH of the plan without waits and leaves no
    # conflict, or each of the four left every conflict there was (one no wait frees, as where a path
    # ends on another's: its waits are of no use, and replan drops them)
    if len(active) <= _ALL_ORDERS:
        orders += [o for o in map(list, itertools.permutations(active)) if o not in orders]
    best = None
    own = np.asarray(bare.times, float) + np.where([not p.is_empty for p in plan.paths], late, 0.0)
    good_enough = (1.0 + _GOOD_ENOUGH) * _objective(bare, late)
    lefts = set()
    for n_tried, order in enumerate(orders):
        if n_tried == n_heuristic and best is not None and (
                (best[2] == 0 and best[0][1] <= good_enough) or lefts == {before}):
            break
        # an order slower than the best so far (or than the caller's cutoff) is given up as soon as it shows
        bar = min(x for x in (cutoff, best[0][1] if best is not None and not best[0][0] else None, np.inf)
                  if x is not None)
        out = _prioritised(team, order, reach, (own, bar) if np.isfinite(bar) else None,
                           None if lay is None else lay.memo)
        if out is None:
            lefts.add(None)
            continue
        waits, left, pairs = out
        if n_tried < n_heuristic:
            lefts.add(left)
        trial = dataclasses.replace(plan, waits=tuple(waits))
        key = (left, _objective(trial, late), sum(w.duration for w in waits))
        if best is None or key < best[0]:
            best = (key, trial, left, order, pairs)
        if left == 0 and not waits:
            break
    if best is None:
        return None
    _, trial, left, order, pairs = best
    info.update(left=left, waits=len(trial.waits), wait_time=float(sum(w.duration for w in trial.waits)),
                order=list(order))
    if left:
        info["left_pairs"] = [list(p) for p in pairs]
    return trial, info


def resolve_conflicts(plan, robot_radius: float, *, robots=None, late=None, layout: bool = False, approach=None,
                      budget: int = 40, extra_budget: int = 60, order=None):
    """The plan with waits that keep its robots' bodies ``2 * robot_radius`` apart, where waiting can.

    Parameters
    ----------
    plan : Plan
        Any plan; its own waits are dropped and found again.
    robot_radius : float
        The body radius to keep apart (add a margin for an executor that lags its schedule).
    robots : sequence of int, optional
        The robots that drive (default all); the others (failed ones) are ignored.
    late : array_like, shape (k,), optional
        How much later than the others each robot starts on its path (plan time units, >= 0): the
        waits are found on that timeline (a robot held up is passed by the others), and the priority
        order is chosen by the makespan counted from now, ``max(late[i] + times[i])``. Default 0.
    layout : bool
        First search the plan's layout (a plan from :func:`planners.plan_sweep`, with pieces on its
        tours): reverse a robot's piece, move the cut between two neighbouring pieces, rebalance the
        cuts for the waits, swap two robots' pieces (with starts; also with the cuts rebalanced),
        keeping a change only if the makespan with its waits drops
        (a local search of at most ``budget`` evaluations; see the module docstring). Default False:
        the paths stay as they are. Teams of more than :data:`LAYOUT_MAX_ROBOTS` driving robots get
        the waits alone.
    approach : callable, optional
        With ``layout`` and a plan with starts: ``approach(points) -> (lengths (k, m), path(i, j))``,
        each robot's way from its start to tour points (:meth:`planners.starts.Entries.approach`).
        Without it, a plan with starts keeps each robot's piece and direction: the waits alone
        (``diagnostics["conflicts"]["layout_skipped"]`` says so).
    budget : int
        The layouts evaluated with their waits (``layout=True``).
    extra_budget : int
        Further layouts evaluated while the best so far leaves no conflict but its waits add more than
        3 % to the makespan (``layout=True``; 0: at most ``budget``).
    order : sequence of int, optional
        A priority order of the driving robots tried first (with ``layout=False``), before the
        heuristic ones: the order robots packed at a depot leave it in
        (:func:`baselines.starts.leave_depot`).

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
    late = check_late(late, k)
    check_bool(layout, "layout")
    budget = check_int(budget, "budget", minimum=1)
    extra_budget = check_int(extra_budget, "extra_budget", minimum=0)
    if approach is not None and not callable(approach):
        raise TypeError(f"approach must be callable (points -> (lengths, path)), got {type(approach).__name__}")
    if layout and (not plan.pieces or len(plan.pieces) != k):
        raise ValueError("layout=True needs a plan that says where its paths lie on its tours (Plan.pieces, as "
                         "plan_sweep makes); pass layout=False to keep the paths and only add waits")
    no_ways = layout and plan.starts is not None and approach is None
    if no_ways:
        layout = False  # no way to tell the robots' ways to other pieces: directions and pieces stay
    if order is not None:
        order = [int(i) for i in order]
        if sorted(order) != active:
            raise ValueError(f"order must list each driving robot {active} once, got {order}")
        if layout:
            raise ValueError("order is for layout=False (the layout search chooses its own orders)")
    reach = 2.0 * r
    too_many = layout and len(active) > LAYOUT_MAX_ROBOTS
    if not layout or too_many:
        trial, info = _with_waits(plan, reach, active, late, first=order)
        if too_many:
            info["layout_skipped"] = f"{len(active)} robots > LAYOUT_MAX_ROBOTS = {LAYOUT_MAX_ROBOTS}"
        elif no_ways:
            info["layout_skipped"] = "the plan has starts and no approach: each robot's way to another piece is unknown"
        return dataclasses.replace(trial, diagnostics={**plan.diagnostics, "conflicts": info})
    trial, info = _search_layout(plan, reach, active, late, approach, budget, extra_budget)
    return dataclasses.replace(trial, diagnostics={**plan.diagnostics, "conflicts": info})


# -- the layout: which robot drives which stretch of the tour, in which direction ---------------------


def _objective(plan, late=None) -> float:
    """The team's planned time counted from now, waits included: ``max(late[i] + times[i])`` (``times`` the
    costs for robots of one speed)."""
    times = np.asarray(plan.times, float)
    if late is not None:  # a robot without a path is not late for anything
        times = times + np.where([not p.is_empty for p in plan.paths], late, 0.0)
    return float(np.max(times)) if len(times) else 0.0


class _Layout:
    """Plans from layouts: per robot ``(tour, start, end, reverse)`` or None (idle), on the plan's tours.

    A robot's path is its stretch of the tour (backwards if ``reverse``), after its way from its start
    (``approach``, in the form :func:`planners.split.split_tour` takes) when the plan has starts.
    """

    def __init__(self, plan: Plan, approach=None, late=None):
        self.plan, self.approach = plan, approach
        self.late = np.zeros(plan.n_robots) if late is None else late
        self.speeds = plan_speeds(plan)
        self.scheds: dict[tuple, tuple] = {}
        self.pairs: dict[tuple, int] = {}
        self.base = tuple(None if p is None else (p.tour, p.start, p.end, p.reverse) for p in plan.pieces)
        self.profiles: dict[int, _Profile] = {}
        self.paths: dict[tuple, tuple] = {}
        self.plans: dict[tuple, Plan] = {}
        self.routes: dict[tuple, _Route] = {}
        self.memo: dict[tuple, tuple] = {}  # _prioritised's waits per prefix of a priority order

    def route(self, robot: int, piece) -> _Route:
        """The :class:`planners.schedule._Route` of ``robot`` driving ``piece``, worked out once."""
        key = (robot, piece)
        if key not in self.routes:
            path, start = self._driven(robot, piece)
            self.routes[key] = _Route(path, float(self.plan.cost_model.turn_cost), start)
        return self.routes[key]

    def _driven(self, robot: int, piece) -> tuple:
        """``(path, start)`` of ``robot`` driving ``piece`` (None: its path in the plan)."""
        plan = self.plan
        path = self.path(robot, piece)[0] if piece is not None else plan.paths[robot]
        return path, plan.starts[robot] if plan.starts is not None else (np.nan, np.nan)

    def profile(self, tour: int) -> _Profile:
        if tour not in self.profiles:
            self.profiles[tour] = _Profile(self.plan.tours[tour], self.plan.cost_model)
        return self.profiles[tour]

    def path(self, robot: int, piece) -> tuple:
        """``(path, sweep length, deadhead length, turning)`` of ``robot`` driving ``piece``."""
        key = (robot, piece)
        if key in self.paths:
            return self.paths[key]
        plan = self.plan
        if piece == self.base[robot]:
            out = (plan.paths[robot], plan.sweep_lengths[robot], plan.deadhead_lengths[robot], plan.turning[robot])
        else:
            tour, s, e, rev = piece
            prof = self.profile(tour)
            line = np.asarray(_line_between(prof, s, e).coords)
            if rev:
                line = line[::-1]
            l1 = float(prof.quantity(prof.q_sweep, s, e))
            l2 = float(prof.quantity(prof.q_dead, s, e))
            if self.approach is not None:
                lengths, way = self.approach(line[:1])
                if lengths[robot, 0] > 0:
                    head = np.asarray(way(robot, 0).coords)
                    l2 += float(np.hypot(*np.diff(head, axis=0).T).sum())
                    line = np.vstack([head, line[1:]])
            out = (LineString(line), max(l1, 0.0), max(l2, 0.0), float(turning_angles(line).sum()))
        self.paths[key] = out
        return out

    def schedule(self, robot: int, piece) -> RobotSchedule:
        """The robot's schedule driving ``piece`` without waits (from its start time ``late``)."""
        key = (robot, piece)
        if key not in self.scheds:
            path, start = self._driven(robot, piece)
            s = RobotSchedule.drive(path, self.speeds[robot], turn_cost=float(self.plan.cost_model.turn_cost),
                                    start=start)
            self.scheds[key] = (_delayed(s, float(self.late[robot])), s.points.min(axis=0), s.points.max(axis=0))
        return self.scheds[key]

    def n_conflicts(self, layout: tuple, active, reach: float) -> int:
        """How many conflicts the layout has without waits (pairs of unchanged pieces counted once)."""
        n = 0
        for m, i in enumerate(active):
            for j in active[m + 1:]:
                key = (i, layout[i], j, layout[j])
                if key not in self.pairs:
                    (a, alo, ahi), (b, blo, bhi) = self.schedule(i, layout[i]), self.schedule(j, layout[j])
                    if (alo - bhi >= reach).any() or (blo - ahi >= reach).any():
                        self.pairs[key] = 0  # boxes further apart than the reach cannot meet
                    else:
                        horizon = max(a.end_time, b.end_time)
                        self.pairs[key] = len(_pair_conflicts(a, b, _reach(a, b, reach), (i, j), horizon))
                n += self.pairs[key]
        return n

    def packs(self, layout: tuple, active, reach: float) -> bool:
        """Whether two of the layout's paths begin closer than ``reach`` where the plan's did not (a start
        so close is taken for robots packed at a depot, :func:`_reach`, and kept only as close)."""
        def first(i, piece):
            path = self.path(i, piece)[0] if piece is not None else self.plan.paths[i]
            return np.asarray(path.coords[0]) if not path.is_empty else None

        for m, i in enumerate(active):
            for j in active[m + 1:]:
                if (layout[i], layout[j]) == (self.base[i], self.base[j]):
                    continue
                a, b = first(i, layout[i]), first(j, layout[j])
                if a is not None and b is not None and np.hypot(*(a - b)) < reach:
                    a0, b0 = first(i, self.base[i]), first(j, self.base[j])
                    if a0 is None or b0 is None or np.hypot(*(a0 - b0)) >= reach:
                        return True
        return False

    def plan_of(self, layout: tuple) -> Plan:
        if layout == self.base:
            return self.plan
        if layout not in self.plans:
            parts = [self.path(i, p) if p is not None else (self.plan.paths[i], 0.0, 0.0, 0.0)
                     for i, p in enumerate(layout)]
            pieces = tuple(None if p is None else PathPiece(*p) for p in layout)
            self.plans[layout] = dataclasses.replace(
                self.plan, paths=[q[0] for q in parts], sweep_lengths=[q[1] for q in parts],
                deadhead_lengths=[q[2] for q in parts], turning=[q[3] for q in parts], pieces=pieces, waits=())
        return self.plans[layout]

    # -- the changes tried ------------------------------------------------------------------------------
    def neighbours(self, layout: tuple, robots, steps) -> list[tuple[str, tuple]]:
        """Layouts one change from ``layout`` for the ``robots`` in conflict: a piece reversed, a cut
        between two neighbouring pieces of one tour moved by each of ``steps`` (arc length), either
        way, and (with starts) two robots' pieces swapped."""
        out = []
        # every choice of directions for the robots in conflict (few: their conflicts are screened cheaply)
        turnable = [i for i in robots if layout[i] is not None][:_MAX_FLIPS]
        for mask in range(1, 2 ** len(turnable)):
            flip = [i for n, i in enumerate(turnable) if mask >> n & 1]
            out.append(("reverse " + " ".join(map(str, flip)),
                        _set(layout, {i: (*layout[i][:3], not layout[i][3]) for i in flip})))
        # neighbouring pieces on each tour, in tour order
        by_tour: dict[int, list[int]] = {}
        for i, p in enumerate(layout):
            if p is not None:
                by_tour.setdefault(p[0], []).append(i)
        for tour, members in by_tour.items():
            prof = self.profile(tour)
            members.sort(key=lambda i: layout[i][1])
            for a, b in zip(members, members[1:], strict=False):
                if a not in robots and b not in robots:
                    continue
                (_, sa, ea, ra), (_, sb, eb, rb) = layout[a], layout[b]
                for d in steps:
                    for x in (sb + d, ea - d):  # the cut moved into b's piece, or into a's
                        e_new = float(prof.trim_end(np.array([x]))[0])
                        s_new = float(prof.next_start(np.array([x]))[0])
                        if not (sa < e_new and s_new < eb):
                            continue
                        out.append((f"cut {a}|{b} at {x:.1f}",
                                    _set(layout, {a: (tour, sa, e_new, ra), b: (tour, s_new, eb, rb)})))
        if self.approach is not None:
            for n, i in enumerate(robots):
                for j in list(robots)[n + 1:] + [j for j in range(len(layout)) if j not in robots]:
                    pi, pj = layout[i], layout[j]
                    if pi is not None and pj is not None and pi[0] == pj[0]:
                        out.append((f"swap {i}<>{j}", _set(layout, {i: pj, j: pi})))
        return out

    def _way_cost(self, members, layout, prof, fixed):
        """``way(n, s)``: the cost of robot ``members[n]`` besides its piece when the piece starts at ``s``:
        ``fixed[n]`` now, changed by the longer or shorter way from its start (with starts; a reversed
        piece is joined at its end, which the cut does not know yet, so its way stays)."""
        if self.approach is None:
            return lambda n, s: fixed[n]
        beta = float(self.plan.cost_model.beta)
        memo: dict[tuple[int, float], float] = {}

        def length(n, s):
            if (n, s) not in memo:
                lengths, _ = self.approach(prof.point(s))
                memo[(n, s)] = float(lengths[members[n], 0])
            return memo[(n, s)]

        def way(n, s):
            piece = layout[members[n]]
            if piece[3] or s == piece[1]:
                return fixed[n]
            return max(fixed[n] + beta * (length(n, s) - length(n, piece[1])), 0.0)

        return way

    def rebalance(self, layout: tuple, extra, aware: bool = True) -> tuple | None:
        """The cuts of each tour moved so that every robot's time *with* ``extra`` (its waits, plan time
        units) is balanced, or None if no cut moves.

        Each robot's piece cost (approach included, as in the layout) and time are taken as they are now,
        and its time per unit of piece cost kept; within each tour the pieces keep their order, the first
        its start and the last its end, and the cuts between them are found by a bisection on the
        makespan with each piece as long as its robot's budget ``M - extra[i]`` allows (exact for those
        rates). The waits a moved cut needs are found again when the layout is scored, so this is a
        guess at where the waits' time is shared out, judged like every other change."""
        bare = dataclasses.replace(self.plan_of(layout), waits=())
        bare_times, bare_costs = np.asarray(bare.times, float), np.asarray(bare.costs, float)
        extra = np.asarray(extra, float)
        by_tour: dict[int, list[int]] = {}
        for i, p in enumerate(layout):
            if p is not None:
                by_tour.setdefault(p[0], []).append(i)
        changes = {}
        for tour, members in by_tour.items():
            if len(members) < 2:
                continue
            members.sort(key=lambda i: layout[i][1])
            prof = self.profile(tour)
            piece = np.array([float(prof.piece_cost(layout[i][1], layout[i][2])) for i in members])
            # the robot's cost besides its piece (its way there) and its time per unit of cost
            fixed = np.maximum(bare_costs[members] - piece, 0.0)
            rate = np.where(bare_costs[members] > 0, bare_times[members] / np.maximum(bare_costs[members], 1e-12), 1.0)
            w = extra[members]
            first, last = layout[members[0]][1], layout[members[-1]][2]
            way = self._way_cost(members, layout, prof, fixed) if aware else (lambda n, s, fixed=fixed: fixed[n])

            def cut(m, members=members, prof=prof, rate=rate, way=way, w=w, first=first, last=last):
                """The cuts for makespan m, and the last piece's time (inf if a piece cannot start)."""
                s, cuts = first, []
                for n in range(len(members) - 1):
                    budget = (m - w[n]) / rate[n] - way(n, s)
                    if budget <= 0:
                        return cuts, np.inf
                    x = float(prof.reach(prof.cost_R(np.array([s])) + budget)[0])
                    x = min(x, last)
                    cuts.append(x)
                    s = float(prof.next_start(np.array([x]))[0])
                    if not s < last:
                        return cuts, np.inf
                c_last = float(prof.piece_cost(s, last))
                return cuts, rate[-1] * (c_last + way(len(members) - 1, s)) + w[-1]

            lo = float(np.max(rate * fixed + w))
            hi = float(np.max(rate * (piece + fixed) + w))
            best = None
            for _ in range(60):
                m = 0.5 * (lo + hi)
                cuts, t_last = cut(m)
                if t_last <= m:
                    hi, best = m, cuts
                else:
                    lo = m
                if hi - lo <= _REBALANCE_TOL * hi:
                    break
            if best is None:
                continue
            s, mine = first, {}
            for n, i in enumerate(members):
                e = float(prof.trim_end(np.array([best[n]]))[0]) if n < len(members) - 1 else last
                if not s < e:
                    break  # a piece left empty: the tour keeps its cuts
                mine[i] = (tour, s, e, layout[i][3])
                if n < len(members) - 1:
                    s = float(prof.next_start(np.array([best[n]]))[0])
            else:
                changes.update(mine)
        new = _set(layout, changes)
        return None if new == layout else new


def _set(layout: tuple, changes: dict) -> tuple:
    return tuple(changes.get(i, p) for i, p in enumerate(layout))


# cut moves tried, in body diameters of arc length
_STEPS = (0.5, 1.0, 2.0, 4.0, 8.0)
# the search stops once the makespan with waits is within this share of the plan's without them
_GOOD_ENOUGH = 0.01
# waits that add more than this share of the makespan get the search's extra budget (issue 11's target)
_TARGET = 0.03
# layouts in a row that all leave one pair in conflict (none fewer conflicts, none a faster makespan with
# as few) after which the search stops: that pair is taken for one no layout frees (kurabayashi1996 at
# r = 30: 36 layouts instead of 40, the same layout and makespan as the whole search)
_PATIENCE = 12
# the least a change of the layout must gain, as a share of the makespan
_MIN_GAIN = 1e-4
# shares of the waits a rebalance spreads over the robots of their tour
_SHARES = (1.0, 0.5)
# how close a rebalance's bisection gets to its makespan (relative; it proposes, the waits pass judges)
_REBALANCE_TOL = 1e-5
# the most robots whose directions are tried in every combination (2^n layouts, screened for conflicts)
_MAX_FLIPS = 6


def _involved(trial: Plan, info: dict, active) -> list[int]:
    """The robots that wait, those they wait for, and those left in conflict."""
    out = {w.robot for w in trial.waits} | {w.after for w in trial.waits if w.after >= 0}
    if info.get("left"):
        out |= {i for c in trial.conflicts(info["robot_radius"]) for i in c.robots}
    return sorted(out & set(active))


def _left_pairs(info: dict) -> set[tuple[int, int]]:
    """The pairs of robots the waits left in conflict."""
    return {tuple(p) for p in info.get("left_pairs", ())}


def _search_layout(plan: Plan, reach: float, active: list[int], late: np.ndarray, approach, budget: int,
                   extra_budget: int = 0):
    """A local search over the plan's layout (see :func:`resolve_conflicts`), then its waits: ``budget``
    evaluations, and ``extra_budget`` more while the best layout leaves no conflict but its waits add more
    than ``_TARGET`` to the makespan (budget on demand: most plans are done well within ``budget``)."""
    lay = _Layout(plan, approach, late)

    def evaluate(layout, cutoff=None):
        out = _with_waits(lay.plan_of(layout), reach, active, late, cutoff, lay=lay, layout=layout)
        if out is None:
            return None
        trial, info = out
        return (info["left"], _objective(trial, late)), trial, info

    current = lay.base
    key, trial, info = evaluate(current)
    evaluations, changes = 1, []
    tol = 1e-9 * max(key[1], 1.0)
    gain = _MIN_GAIN * key[1]  # a change must pay this much, so the budget goes to changes that matter
    bare = _objective(dataclasses.replace(plan, waits=()), late)
    enough, target = (1.0 + _GOOD_ENOUGH) * bare, (1.0 + _TARGET) * bare

    def cap(best):
        """The evaluations allowed while ``best`` (key) is the best layout so far."""
        return budget + extra_budget if best[0] == 0 and best[1] > target else budget

    # a pair no layout frees: ``common`` the pairs left in conflict by every layout evaluated since the
    # fewest conflicts left last dropped (``streak`` of them, restarted by a faster layout leaving as few);
    # _PATIENCE such layouts in a row stop the search
    fewest, common, streak, stuck = info["left"], _left_pairs(info), 0, None
    streak_best = key[1]  # the best makespan among the layouts that leave ``fewest``
    while (stuck is None and evaluations < cap(key) and (trial.waits or info["left"])
           and (info["left"] or key[1] > enough)):
        robots = _involved(trial, info, active)
        # cut moves: body diameters, and the waits of the robots that wait (driving instead of waiting)
        speeds = plan_speeds(trial)
        steps = {f * reach for f in _STEPS}
        for i, w in enumerate(trial.wait_times):
            if w > 0:
                steps |= {0.5 * w * speeds[i], w * speeds[i]}
        candidates = []
        moves = lay.neighbours(current, robots, sorted(steps))
        # the waits' time shared out among the robots of each tour (all of it, or half: the waits change)
        for share, aware in itertools.product(_SHARES, (True, False) if lay.approach is not None else (False,)):
            cand = lay.rebalance(current, share * np.asarray(trial.wait_times, float), aware)
            if cand is not None and all(cand != m for _, m in moves):
                moves.append((f"rebalance {share:g}" + (" (ways)" if aware else ""), cand))
        # a swap changes both robots' ways there: each also with the cuts balanced for the new ways
        for label, cand in [m for m in moves if m[0].startswith("swap")]:
            cand = lay.rebalance(cand, np.zeros(plan.n_robots), True)
            if cand is not None:
                moves.append((label + " rebalanced", cand))
        for label, cand in moves:
            if lay.packs(cand, active, reach):
                continue  # paths that begin closer than the bodies allow: not a start the plan may choose
            # the waits only add: a layout slower without them cannot win
            bound = _objective(lay.plan_of(cand), late)
            if bound < key[1] - gain or key[0]:
                n = lay.n_conflicts(cand, active, reach)
                candidates.append((n > 0, bound, n, label, cand))
        found = None
        # a layout without conflicts is worth its bound exactly; the others are evaluated best bound first
        for conflicted, bound, _, label, cand in sorted(candidates, key=lambda c: c[:3]):
            if conflicted and evaluations >= cap(found[0] if found is not None and found[0] < key else key):
                break
            if found is not None and not found[0][0] and bound >= found[0][1] - tol:
                continue  # it cannot beat the best found
            evaluations += conflicted
            # only a layout faster than the current one (and the best neighbour so far) is worth finishing
            bar = None if key[0] else (found[0][1] if found is not None and not found[0][0] else key[1] - gain)
            out = evaluate(cand, bar)
            if out is None:
                continue
            c_key, c_trial, c_info = out
            if c_key < (key[0], key[1] - gain) and (found is None or c_key < found[0]):
                found = (c_key, c_trial, c_info, cand, label)
            if conflicted and fewest:
                if c_info["left"] < fewest:
                    fewest, common, streak, streak_best = c_info["left"], _left_pairs(c_info), 0, c_key[1]
                elif c_info["left"] == fewest and c_key[1] < streak_best - gain:
                    # as few conflicts left and a faster makespan: the search still gains, keep going
                    common, streak, streak_best = common & _left_pairs(c_info), 0, c_key[1]
                else:
                    common, streak = common & _left_pairs(c_info), streak + 1
                if common and streak >= _PATIENCE:
                    stuck = sorted(common)
                    break
        if found is None:
            break
        key, trial, info, current, label = found
        changes.append(label)
    info = {**info, "makespan_before": dataclasses.replace(plan, waits=()).makespan,
            "makespan_layout": lay.plan_of(current).makespan, "layout": changes,
            "layout_evaluations": evaluations}
    if stuck is not None:
        info["layout_stuck"] = [list(pair) for pair in stuck]
    return trial, info
