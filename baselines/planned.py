"""The off-line planners as scripted team policies: plan at reset, then follow the paths.

:class:`PlannedSweepPolicy` plans with :func:`planners.plan_sweep` (the paper's
contour-parallel planner) for the environment's map, robot count and sweep
radius; :class:`BoustrophedonPolicy` does the same with the direction-parallel
planner. Each robot then follows its own path at full speed with a
:class:`~baselines.follow.PathFollower`, reading its position from its
observation.

Start positions: by default the policy plans from where the robots stand
(``plan_sweep(..., starts=positions, start_clearance=robot_radius)``): each path
begins with the robot's way to its piece, and the robots are not moved. With
``place_robots=True`` (the harness's ``starts="planned"`` setting, the paper's),
it plans without starts and re-places the robots at the starts of their paths
(``env.reset(seed, options={"start_positions": ...})``); when those starts are
infeasible for the robot bodies it plans from where they stand instead, a repair
counted in ``policy.repairs["placement_fallback"]`` and so in the harness's record.

Robots packed at a depot (closer than the plan keeps bodies apart) leave it one after another
(:func:`planners.depot.leave_depot`, run by plan_sweep): the plan gets the order they leave in, ways out round
the robots still standing, and its waits found again in that order.

Interference: the planner writes waits into the plan that keep the robots'
bodies apart (``plan_sweep(..., robot_radius=...)``, the body radius plus a margin
for the follower's lag, see :meth:`PlannedSweepPolicy.body_margin`); each robot follows its path on the
plan's schedule and stands where the schedule waits, until the time the schedule
gives and until the robot it waits for has got as far as the schedule says (so a
late robot is still let by first). The fixed-priority give-way rule of
:meth:`PlannedSweepPolicy.act` (in the order the waits were found in) stays only as a safety net: each step a robot
gives way by it is counted in ``policy.give_way_events`` (the record's
``give_way_events``).

Failures: with ``replan="on_failure"`` (the default) the policy notices a robot
that failed (it leaves ``env.agents`` and so the observations the policy acts
on) and calls :func:`planners.replan` with each robot's progress along its
current path (the arc length of its follower's carrot) and the robots' true
positions; the survivors then follow their new paths. ``policy.replans`` counts
the re-plans of the episode. With ``failed_body="obstacle"`` the re-plan knows the
failed bodies: the new paths keep the survivors' bodies off them (their centres
two robot radii and a 5 % margin away) and go round them, giving up the work
that ran through them (counted in the plan's diagnostics); a path of the old plan
that runs into one skips the stretch next to it. ``replan="never"`` keeps
to the first plan: the failed robots' work stays undone.

Delays: with ``replan="on_failure_or_delay"`` the policy also re-plans when a
robot falls more than ``delay_threshold`` seconds (by default a quarter of the
planned time) behind its schedule (the time
its path gives it, at full speed, to get as far as it has; paused, pushed or
slowed by noise), all the live robots taking part and each late robot counted as
starting as much later as it has been behind since it first fell behind
(``planners.replan(..., late=...)``): its stretch is shared among the others, and
its new schedule starts that much later (the delay the re-plan counted on is not
a new delay).
``policy.delay_replans`` counts these re-plans (``replans`` counts all of them).
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.ops import nearest_points

from areas.checks import check_number
from planners import CostModel, plan_boustrophedon, plan_sweep, replan

from .follow import PathFollower
from .plan_cache import cached_plan
from .policy import TeamPolicy
from .starts import leave_depot

__all__ = [
    "DELAY_FRACTION", "REPLAN_MODES", "BoustrophedonPolicy", "PairFloors", "PlannedSweepPolicy", "team_cost_model",
]

#: When a planned policy re-plans the work left: when robots fail; also when a robot falls more than
#: ``delay_threshold`` seconds behind its schedule; or never.
REPLAN_MODES = ("on_failure", "on_failure_or_delay", "never")
#: With ``replan="on_failure_or_delay"`` and no ``delay_threshold``: the delay that triggers a
#: re-plan, as a fraction of the planned time.
DELAY_FRACTION = 0.25
# a failed body as an obstacle for the re-plan: the disc a working robot's centre keeps out of, two
# robot radii and this margin (in robot radii)
_BODY_MARGIN = 0.05
#: How far (in sweep radii) a robot may pass beside a corner of its path: the follower never cuts
#: more, at any speed and dt. A step at the default speed (2/15 r) passes within 1/15 r anyway.
CORNER_TOL = 0.1
# the failed bodies' discs a detour keeps out of, in robot radii (a hair under touching: a robot
# pressed against one stands outside it)
_DISC = 1.95


def team_cost_model(sim, time_cost: bool | None = None) -> tuple[CostModel, bool]:
    """The cost model a planned team balances, and whether it is in seconds.

    Completion time (length/speed + turning/turn rate) when ``time_cost`` is True, or by
    default for unicycle robots (which turn in place); else length.
    """
    unicycle = sim.kinematics == "unicycle"
    use_time = unicycle if time_cost is None else bool(time_cost)
    cost = CostModel.time(sim.max_speed, sim.max_turn_rate if unicycle else None) if use_time else CostModel()
    return cost, use_time


def _planner_function(planner):
    """The function under a ``functools.partial`` or a ``functools.wraps`` wrapper of a planner, whose
    attributes (``mixed_radii``) say what it can plan."""
    import functools
    import inspect

    while isinstance(planner, functools.partial):
        planner = planner.func
    return inspect.unwrap(planner)


def _planner_params(planner):
    """The keyword arguments ``planner`` takes (a partial's still open ones), or None if it has no signature."""
    import inspect

    try:
        return inspect.signature(planner).parameters
    except (TypeError, ValueError):
        return None


def team_plan_options(planner, sim) -> dict:
    """A mixed team's abilities for ``planner``, where they differ and it takes them.

    ``speeds`` relative to the fastest robot (the cost model already holds ``sim.max_speed``,
    so a time cost stays in seconds) and ``radii`` (``sim.sweep_radius`` is their smallest);
    ``{}`` for a uniform team or a planner without those arguments (it then plans as for a
    uniform team at the smallest radius).
    """
    params = _planner_params(planner)
    if params is None:
        return {}
    out = {}
    speeds, radii = np.asarray(sim.max_speeds, float), np.asarray(sim.sweep_radii, float)
    if np.ptp(speeds) and "speeds" in params:
        out["speeds"] = (speeds / speeds.max()).tolist()
    # a planner that sweeps with one radius only (plan_boustrophedon) plans at the smallest
    if np.ptp(radii) and "radii" in params and getattr(_planner_function(planner), "mixed_radii", True):
        out["radii"] = radii.tolist()
    return out


class PairFloors:
    """Per pair of robots, the gap below which the safety net makes one give way to the other
    (:meth:`PlannedSweepPolicy._update_floors`): a symmetric matrix over the team, ``-inf`` for a pair
    not seen yet.

    Examples
    --------
    >>> floors = PairFloors(["robot_0", "robot_1", "robot_2"])
    >>> floors.gaps[0, 2] = floors.gaps[2, 0] = 12.5
    >>> floors[frozenset(("robot_2", "robot_0"))], floors[frozenset(("robot_0", "robot_1"))]
    (12.5, -inf)
    """

    def __init__(self, agents):
        self.index = {a: i for i, a in enumerate(agents)}
        self.gaps = np.full((len(agents), len(agents)), -np.inf)

    def __getitem__(self, pair) -> float:
        a, b = pair
        return float(self.gaps[self.index[a], self.index[b]])


def _closer_than(point, others: dict, floors: list) -> bool:
    """Whether ``point`` lies closer than its floor to one of ``others`` (``{agent: position}``)."""
    d = point - np.asarray(list(others.values()), dtype=float)
    return bool(np.any(np.hypot(d[:, 0], d[:, 1]) < np.asarray(floors)))


class PlannedSweepPolicy(TeamPolicy):
    """Plan a cooperative sweep at reset; each robot follows its path; re-plan when robots fail.

    Parameters
    ----------
    place_robots : bool
        Re-place the robots at the starts of their paths at reset (the paper's setting), or
        plan from where the environment put them (default).
    replan : {"on_failure", "on_failure_or_delay", "never"}
        Re-split the work left among the survivors when a robot fails (default); also when a
        robot falls more than ``delay_threshold`` behind its schedule (paused, pushed, slowed
        by noise), the late robots counted as starting that much later; or keep the first plan.
    delay_threshold : float or None
        Seconds behind its schedule (the time its plan gives it to get as far as it has, at
        full speed) at which a robot's delay triggers a re-plan, with
        ``replan="on_failure_or_delay"``. Default: ``DELAY_FRACTION`` (a quarter) of the
        planned time: a re-plan costs the others the way to the late robot's work, so
        it pays for a long delay only (``benchmarks/robustness.py``: a threshold of 2 s
        re-planned 4-9 times under a long pause and finished later than none).
    time_cost : bool or None
        Balance completion time (length/speed + turning/turn rate) instead of
        length. Default: only for unicycle robots, which turn in place.
    **plan_options
        Passed to the planner (e.g. ``spacing``).

    Examples
    --------
    >>> import sweep_env
    >>> env = sweep_env.parallel_env(area="cross", n_robots=3, sweep_radius=15.0, failures={"robot_1": 2.0})
    >>> obs, _ = env.reset(seed=0)
    >>> policy = PlannedSweepPolicy()
    >>> policy.reset(env, 0) is None  # planned from where the robots stand: nothing moved
    True
    >>> while env.agents:
    ...     obs, *_ = env.step(policy.act(obs))
    >>> policy.replans, policy.failed, env.unwrapped.coverage >= 0.99
    (1, ['robot_1'], True)
    """

    name = "planned"
    planner = staticmethod(plan_sweep)

    def __init__(self, *, place_robots: bool = False, replan: str = "on_failure", time_cost: bool | None = None,
                 delay_threshold: float | None = None, **plan_options):
        super().__init__()
        if not isinstance(place_robots, bool):
            raise TypeError(f"place_robots must be True or False, got {place_robots!r}")
        if replan not in REPLAN_MODES:
            raise ValueError(f"replan must be one of {REPLAN_MODES}, got {replan!r}")
        self.place_robots = place_robots
        self.replan = replan
        self.delay_threshold = (None if delay_threshold is None
                                else check_number(delay_threshold, "delay_threshold", positive=True))
        self.time_cost = time_cost
        self.plan_options = plan_options
        self.plan = None
        self.first_plan = None
        #: Re-plans of the last episode (one per step in which robots failed, with ``replan="on_failure"``,
        #: or in which a robot fell behind, with ``"on_failure_or_delay"``).
        self.replans = 0
        #: Of those, the re-plans for a delay.
        self.delay_replans = 0
        #: The robots seen to fail in the last episode, in the order they failed.
        self.failed: list[str] = []
        #: Fallbacks of the last reset that changed the plan, ``{name: count}`` (non-zero only):
        #: ``"placement_fallback"`` when the robots could not be placed at the path starts and
        #: the plan was made again from where they stand; ``"replan_nudge"`` when a survivor stood
        #: closer to a wall than the plan's start clearance (pressed there by a contact) and was
        #: re-planned from the nearest point at that clearance; ``"replan_error"`` when a re-plan
        #: raised and the survivors kept their old paths; ``"depot_way_out"`` when robots packed at a
        #: depot got new ways to their pieces, round the robots still standing there, from a planner
        #: without the depot step (:func:`planners.depot.leave_depot`, ``plan.diagnostics["depot"]``;
        #: plan_sweep takes the step itself and counts it in ``plan.diagnostics["repairs"]``).
        self.repairs: dict[str, int] = {}
        #: Steps of the last episode in which a robot gave way by the index rule (the safety net).
        self.give_way_events = 0

    def _count(self, name: str) -> None:
        self.repairs[name] = self.repairs.get(name, 0) + 1

    def reset(self, env, seed=None):
        super().reset(env, seed)
        self.repairs = {}
        self.replans = 0
        self.delay_replans = 0
        self.give_way_events = 0
        self._time = 0.0
        self.failed = []
        sim = self.sim
        k = len(self.agents)
        cost, use_time = team_cost_model(sim, self.time_cost)
        # a robot may start (and, after a failure, stand) anywhere its body fits
        self._clearance = sim.robot_radius if sim.robot_radius < sim.sweep_radius else 0.0
        fresh = None
        plan = None
        team = team_plan_options(self.planner, sim)
        options = dict(self.plan_options)
        if "robot_radius" in (_planner_params(self.planner) or {}):
            # the bodies kept apart, with a margin for the follower's lag behind its schedule
            # (decided by the signature, so that a partial or a wrapper of a planner keeps it)
            options.setdefault("robot_radius", self.body_margin())
        if self.place_robots:
            # mixed radii: each path lies in its own robot's free space, where its body fits
            # (planners.mixed takes no start_clearance)
            plan = cached_plan(self.planner, sim.area, k, sim.sweep_radius, cost_model=cost,
                               start_clearance=0.0 if "radii" in team else self._clearance, **team, **options)
            starts = self._path_starts(plan, np.asarray(sim.positions, float))
            here = np.asarray(sim.positions, float)
            if not np.allclose([starts[a] for a in self.agents], here, rtol=0.0, atol=1e-9):
                try:
                    fresh, _ = env.reset(seed=seed, options={"start_positions": starts})
                except ValueError:
                    # bodies would overlap there: reset as the harness did and plan from where they stand
                    # (a repair: the plan is not the one from the path starts, so it is counted)
                    fresh, _ = env.reset(seed=seed)
                    plan = None
                    self._count("placement_fallback")
        if plan is None:
            # robots packed at a depot leave it in turn (planners.depot, in plan_sweep's conflict step): their
            # ways out lie where the env lets a body be
            depot_space = ({"body_free_space": sim.body_free_space}
                           if "body_free_space" in (_planner_params(self.planner) or {}) else {})
            plan = cached_plan(self.planner, sim.area, k, sim.sweep_radius, cost_model=cost,
                               starts=np.asarray(sim.positions, float), start_clearance=self._clearance,
                               **team, **options, **depot_space)
        if "robot_radius" in options and plan.starts is not None and "depot" not in plan.diagnostics:
            # a planner without the depot step: the policy takes it (its way-out repairs are the policy's)
            plan = leave_depot(plan, options["robot_radius"], sim.body_free_space)
            depot = plan.diagnostics.get("depot") or {}
            if depot.get("kept") and depot["rerouted"]:
                self.repairs["depot_way_out"] = len(depot["rerouted"])
        self.plan = self.first_plan = plan
        self._cost_in_seconds = use_time
        self._alive = list(self.agents)
        self._bodies = None
        self._router = None
        self._detour: dict[str, tuple | None] = {}
        self.followers = {}
        self._gates: dict[str, list] = {}
        self._follow(plan, self.agents)
        self._steps = 0
        self._held: dict[str, float] = {}
        # per pair of robots, the gap the safety net keeps (see _update_floors)
        self._floors = PairFloors(self.agents)
        self._threshold = (DELAY_FRACTION * self.planned_time if self.delay_threshold is None
                           else self.delay_threshold)
        self._start_schedule()
        return fresh

    def body_margin(self) -> float:
        """The body radius the plan keeps apart: the robots' plus a margin for the follower's lag behind
        its schedule, half a step (at most a quarter of the body: a long step at a small scale)."""
        sim = self.sim
        return float(sim.robot_radius + min(0.5 * sim.max_speed * sim.dt, 0.25 * sim.robot_radius))

    def _follow(self, plan, agents) -> None:
        """New followers for ``agents`` on their paths of ``plan`` (a robot without a path holds its place),
        and the waits of the plan's schedule as gates (see :meth:`_open_gates`), timed from now."""
        sim = self.sim
        here = np.asarray(sim.positions, float)
        for agent in agents:
            i = self.agents.index(agent)
            path = plan.paths[i]
            coords = np.asarray(path.coords) if not path.is_empty else here[i][None, :]
            self.followers[agent] = PathFollower(coords, max_speed=float(sim.max_speeds[i]), dt=sim.dt,
                                                 max_turn_rate=sim.max_turn_rate,
                                                 corner_tol=CORNER_TOL * sim.sweep_radius)
        # the schedule in seconds: the plan's waits scaled from its time unit to the robots' speed
        schedule = plan.schedule(speeds=[float(v) for v in sim.max_speeds])
        gates: dict[str, list] = {a: [] for a in agents}
        for w in schedule.waits:
            agent = self.agents[w.robot]
            if agent not in gates:
                continue
            s = schedule.robots[w.robot]
            release = float(s.times[np.searchsorted(s.arcs, w.arc, side="right") - 1])
            after = self.agents[w.after] if w.after >= 0 else None
            gates[agent].append((w.arc, self._time + release, after, w.after_arc))
        for agent in agents:
            self._gates[agent] = sorted(gates[agent])

    def _open_gates(self, live: list[str]) -> None:
        """Hold each robot's carrot at its next wait until the wait's time is up and the robot it waits for
        (if it still works) has got as far along its path as the schedule says."""
        for a in live:
            f, gates = self.followers[a], self._gates.get(a, [])
            while gates:
                _, release, after, after_arc = gates[0]
                other = self.followers.get(after) if after in self._alive else None
                if self._time + 1e-9 < release or (other is not None and not other.done
                                                     and other.s < after_arc - 1e-6):
                    break
                gates.pop(0)
            f.limit = gates[0][0] if gates else np.inf

    def _path_starts(self, plan, current: np.ndarray) -> dict:
        starts = {}
        for i, (agent, path) in enumerate(zip(self.agents, plan.paths, strict=True)):
            starts[agent] = tuple(path.coords[0]) if not path.is_empty else tuple(current[i])
        return starts

    def progress(self) -> list[float]:
        """How far each robot got along its path of the current plan (arc length of its follower's carrot)."""
        out = []
        for agent, path in zip(self.agents, self.plan.paths, strict=True):
            f = self.followers.get(agent)
            out.append(0.0 if f is None or path.is_empty else float(min(max(f.s, 0.0), path.length)))
        return out

    def _notice_failures(self, observations: dict) -> list[str]:
        """The live agents; robots that left the env's agents (or the observations) since the last call failed."""
        working = set(getattr(self.sim, "agents", self.agents))
        live = [a for a in self._alive if a in observations and a in working]
        lost = [a for a in self._alive if a not in live]
        if lost:
            self.failed.extend(lost)
            self._alive = live
            if self.replan != "never" and live:
                self._replan(live)
        elif self.replan == "on_failure_or_delay" and live:
            late = {a: lag for a, lag in self._lags(live).items() if lag > self._threshold}
            if late:
                # a robot late again right after a re-plan for its delay is held up still: it is expected
                # to stay held up as long as it has been so far (all its delays since it fell behind)
                self._held = {a: self._held.get(a, 0.0) + lag for a, lag in late.items()}
                self._replan(live, self._held)
                self.delay_replans += 1
        self._steps += 1
        return live

    def _start_schedule(self, late: dict[str, float] | None = None) -> None:
        """From now on, the time (s, at full speed) each robot's current path gives it to reach each of
        its vertices, and to leave each place its schedule waits at (the plan's schedule, turns and waits
        included: a robot standing at a wait is not late); a robot re-planned as ``late`` (seconds it is
        expected to be held up still) starts its schedule that much later, so that the delay the re-plan
        counted on does not trigger the next one."""
        late = late or {}
        schedule = self.plan.schedule(speeds=[float(v) for v in self.sim.max_speeds])
        self._schedule = {}
        for agent, path, s in zip(self.agents, self.plan.paths, schedule.robots, strict=True):
            if path.is_empty:
                continue
            leave = np.concatenate([np.diff(s.arcs) > 0, [True]])  # the last breakpoint at each arc length
            self._schedule[agent] = (s.arcs[leave], s.times[leave] + late.get(agent, 0.0))
        self._schedule_step = self._steps

    def _lags(self, live: list[str]) -> dict[str, float]:
        """How many seconds each live robot not done with its path is behind its schedule."""
        t = (self._steps - self._schedule_step) * self.sim.dt
        out = {}
        for agent, s in zip(self.agents, self.progress(), strict=True):
            if agent in live and agent in self._schedule and not self.followers[agent].done:
                arcs, secs = self._schedule[agent]
                out[agent] = t - float(np.interp(s, arcs, secs))
        return out

    def _replan(self, live: list[str], late: dict[str, float] | None = None) -> None:
        """Re-split the work left among the ``live`` robots from where they stand; they follow the new paths.

        ``late``: seconds some of them are behind their schedules, the delay they are expected to have still.
        """
        sim = self.sim
        positions = np.asarray(sim.positions, float).copy()
        alive = [self.agents.index(a) for a in live]
        c = self._clearance
        if c > 0:
            inner = None
            for i in alive:
                p = shapely.Point(positions[i])
                if sim.area.boundary.distance(p) < c or not sim.area.contains(p):
                    # a contact pressed the body a hair into the wall's margin: plan from just inside it
                    if inner is None:
                        inner = sim.area.buffer(-c * (1 + 1e-6))
                    q = nearest_points(inner, p)[0]
                    positions[i] = (q.x, q.y)
                    self._count("replan_nudge")
        unit = 1.0 if self._cost_in_seconds else sim.max_speed  # seconds -> the plan's cost units
        held = np.array([unit * (late or {}).get(a, 0.0) for a in self.agents])
        bodies = None
        if self.failed and sim.failed_body == "obstacle":  # the new paths keep out of the failed bodies
            at = np.asarray(sim.positions, float)[[self.agents.index(a) for a in self.failed]]
            bodies = np.column_stack([at, np.full(len(at), 2 * (1 + _BODY_MARGIN) * sim.robot_radius)])
        try:
            new = replan(self.plan, self.progress(), alive, positions, cost_model=self.plan.cost_model, late=held,
                         obstacles=bodies)
        except ValueError:
            # no re-plan from here (a survivor walled off by a failed body, ...): carry on with the old paths
            self._count("replan_error")
            for a in self.failed:
                self.followers.pop(a, None)
            self._schedule_step = self._steps  # the delays count afresh (no new try every step)
            return
        self.plan = new
        self.replans += 1
        for a in self.failed:
            self.followers.pop(a, None)
        self._follow(new, live)
        self._start_schedule(late)

    def _skip_failed_bodies(self, live: list[str]) -> None:
        """Move carrots off the discs of failed robots that stay as obstacles (their bodies cover the path).

        A carrot within two body radii (and half a step) of a failed robot's centre cannot be reached:
        it moves on along the path until it can.
        """
        sim = self.sim
        self._bodies = None
        if not self.failed or sim.failed_body == "removed":
            return
        here = np.asarray(sim.positions, float)
        bodies = self._bodies = here[[self.agents.index(a) for a in self.failed]]
        keep_off = 2.0 * sim.robot_radius + 0.5 * sim.max_speed * sim.dt
        for a in live:
            f = self.followers[a]
            while not f.done and np.min(np.hypot(*(bodies - f.point_at(f.s)).T)) < keep_off:
                f.s = min(f.s + f.step, f.length)

    def _walkable(self):
        """A router in the robots' body free space without the failed bodies (built once per failure)."""
        if self._router is None or self._router[0] != len(self.failed):
            from planners.visibility import FreeSpaceRouter

            discs = shapely.union_all([shapely.Point(q).buffer(_DISC * self.sim.robot_radius, 8)
                                       for q in self._bodies])
            self._router = (len(self.failed), FreeSpaceRouter(self.sim.body_free_space.difference(discs)))
        return self._router[1]

    def _around_failed(self, agent: str, p: np.ndarray, cmd: np.ndarray, f: PathFollower) -> np.ndarray:
        """Steer an omnidirectional robot round the failed robots' bodies that lie on its way to the carrot.

        The re-planned paths do not know the failed bodies left as obstacles: when the segment to the
        carrot passes closer than two body radii (and half a step) to one, the robot follows the
        shortest way to the carrot in the body free space without those bodies, then the path again.
        """
        bodies = self._bodies
        if bodies is None or not len(bodies) or f.done:
            self._detour.pop(agent, None)
            return cmd
        target = f.point_at(f.s)
        keep_off = 2.0 * self.sim.robot_radius + 0.5 * f.step
        segment = shapely.LineString([p, target]) if np.hypot(*(target - p)) > 1e-12 else shapely.Point(p)
        blocked = bool((shapely.distance(segment, shapely.points(bodies)) < keep_off).any())
        way = self._detour.get(agent)
        if blocked and way is not None and way[0]:
            # a way found from where the robot stood earlier may lead into a body now (it was pushed, or it
            # is pressed against one): found afresh from here
            leg = shapely.LineString([p, way[0][0]]) if np.hypot(*(way[0][0] - p)) > 1e-12 else shapely.Point(p)
            if (shapely.distance(leg, shapely.points(bodies)) < 2.0 * self.sim.robot_radius - 1e-6).any():
                way = None
        if blocked and (way is None or way[1] != f.s):
            try:
                line = self._walkable().path(p, target)
                way = (list(np.asarray(line.coords)[1:]), f.s)
            except (ValueError, IndexError):
                way = None
            self._detour[agent] = way
        if way is None or not blocked and not way[0]:
            self._detour.pop(agent, None)
            return cmd
        points = way[0]
        while points and np.hypot(*(points[0] - p)) <= f.reach_tol + 1e-9:
            points.pop(0)
        if not points:
            self._detour.pop(agent, None)
            return cmd
        v = (points[0] - p) / f.dt
        speed = float(np.hypot(*v))
        if speed > f.max_speed:
            v *= f.max_speed / speed
        return v / f.max_speed

    def act(self, observations: dict) -> dict:
        """Follow the paths on the plan's schedule; as a safety net, robots give way to lower-numbered ones.

        The schedule's waits keep the robots apart (see the module docstring). Where
        they cannot (a robot pushed off its path, a start too close to another's
        path, unicycles late after turning), a fixed priority decides (the order the
        plan's waits were found in, else the index), and each step it does is
        counted in ``give_way_events``. In that order, a robot
        whose next position would come within reach of a higher-priority robot's
        next position waits, or backs away if it stands in that robot's way (robots
        that stand closer than that, packed at a depot, only when their gap would
        shrink below the one they stood at, see :meth:`_update_floors`); a
        robot done with its path makes room for any robot that comes near.
        """
        sim = self.sim
        agents = self._notice_failures(observations)
        self._skip_failed_bodies(agents)
        self._open_gates(agents)
        self._time += sim.dt
        pos = {a: self.reader.position(observations[a]) for a in agents}
        dt, vmax = sim.dt, sim.max_speed
        reach = 2.0 * sim.robot_radius + 0.25 * vmax * dt
        uni = sim.kinematics == "unicycle"
        self._update_floors(pos, reach)
        nxt: dict[str, np.ndarray] = {}
        out = {}
        index = self._floors.index
        for a in self._by_priority(agents):
            floor = self._floors.gaps[index[a]].tolist()  # (Python floats, as the pairs' own were)
            f, p = self.followers[a], pos[a]
            h = self.reader.heading(observations[a])
            if uni:
                cmd = f.unicycle_command(p, h)
                step = cmd[0] * vmax * dt * np.array([np.cos(h), np.sin(h)])
            else:
                cmd = self._around_failed(a, p, f.command(p), f)
                step = cmd * vmax * dt
            ahead = list(nxt.values())  # where the higher-priority robots are going
            # every other robot: where it is going (higher priority) or stands (the rest), and its floor
            around = [(nxt.get(b, pos[b]), floor[index[b]]) for b in agents if b != a]
            if f.done:
                others = ahead + [pos[b] for b in agents if b not in nxt and b != a]
                near = [q for q in others if np.hypot(*(q - p)) < 1.5 * reach]
                self.give_way_events += bool(near)
                cmd, step = self._away(p, near, uni, cmd, observations[a], around=around)
            elif nxt and _closer_than(p + step, nxt, [floor[index[b]] for b in nxt]):
                self.give_way_events += 1
                in_way = [b for b in nxt if np.hypot(*(p - nxt[b])) < reach]
                cmd, step = self._away(p, [nxt[b] for b in in_way], uni, cmd, observations[a],
                                       [nxt[b] - pos[b] for b in in_way], around=around)
            nxt[a] = p + step
            out[a] = np.asarray(cmd, dtype=np.float32)
        return out

    def _update_floors(self, pos: dict, reach: float) -> None:
        """Per pair, the gap below which the safety net makes a robot give way to the other: ``reach``, or
        for a pair standing closer than that (packed at a depot) the gap it stood at then (less a hair for
        the bodies' jitter), raised as they pull apart and never lowered. Such a pair is left to its
        schedule while its gap does not shrink: giving way there pushed packed robots into each other."""
        if len(pos) < 2:
            return
        tol = 0.01 * self.sim.robot_radius
        xy = np.asarray(list(pos.values()), dtype=float)
        gap = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))  # all pairs at once
        at = np.ix_(*[[self._floors.index[a] for a in pos]] * 2)
        kept = self._floors.gaps[at]
        self._floors.gaps[at] = np.where(gap >= reach, reach, np.minimum(reach, np.maximum(kept, gap - tol)))

    def _by_priority(self, agents: list[str]) -> list[str]:
        """``agents`` in the order the plan's waits were found in (a robot waits only for those before
        it), so that the safety net never makes a robot give way to one that waits for it; else by index."""
        order = (self.plan.diagnostics.get("conflicts") or {}).get("order") or []
        rank = {self.agents[i]: n for n, i in enumerate(order) if 0 <= i < len(self.agents)}
        return sorted(agents, key=lambda a: (rank.get(a, len(rank)), self.agents.index(a)))

    def _away(self, p, threats, uni: bool, cmd, obs=None, moves=None, around=()):
        """Get out of the way of ``threats`` at half speed (stand still if there are none).

        Candidates are straight away and both sides of each threat's motion; the
        one with the most free room along the range rays wins (a robot pushed
        into a corner steps sideways out of the other's path). A candidate that would take the
        robot closer than its floor (and than it stands now) to one of the robots ``around``
        (``(where it is going or stands, floor)``) is dropped: backing away from one robot of a
        depot's pack pushed it into the one behind.
        """
        still = (np.array([0.0, cmd[1]]) if uni else np.zeros(2)), np.zeros(2)
        if not threats or uni:
            return still
        away = -np.sum([(q - p) / max(np.hypot(*(q - p)), 1e-9) for q in threats], axis=0)
        cands = [away] if np.hypot(*away) > 1e-9 else []
        for m in moves or []:
            if np.hypot(*m) > 1e-9:
                cands += [np.array([m[1], -m[0]]), np.array([-m[1], m[0]])]
        step = 0.5 * self.sim.max_speed * self.sim.dt
        cands = [c / np.hypot(*c) for c in cands]
        cands = [c for c in cands if all(np.hypot(*(p + step * c - q)) >= min(floor, np.hypot(*(p - q)))
                                         for q, floor in around)]
        if not cands:
            return still
        if obs is not None and self.reader.n_rays:
            room = [self.reader.clearance(obs, float(np.arctan2(c[1], c[0]))) for c in cands]
            best = cands[int(np.argmax(room))]
        else:
            best = cands[0]
        c = 0.5 * best
        return c, c * self.sim.max_speed * self.sim.dt

    @property
    def planned_time(self) -> float | None:
        """The first plan's makespan in seconds at full speed (before any re-plan); for robots of
        different speeds the longest of the plan's ``times``."""
        if self.first_plan is None:
            return None
        plan = self.first_plan
        m = plan.makespan if getattr(plan, "speeds", None) is None else max(plan.times, default=0.0)
        return m if self._cost_in_seconds else m / self.sim.max_speed

    @property
    def done(self) -> bool:
        return all(self.followers[a].done for a in self._alive if a in self.followers)


class BoustrophedonPolicy(PlannedSweepPolicy):
    """The direction-parallel (boustrophedon) planner as a team policy."""

    name = "boustrophedon"
    planner = staticmethod(plan_boustrophedon)
