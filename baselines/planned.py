"""The off-line planners as scripted team policies: plan at reset, then follow the paths.

:class:`PlannedSweepPolicy` plans with :func:`planners.plan_sweep` (the paper's
contour-parallel planner) for the environment's map, robot count and sweep
radius; :class:`BoustrophedonPolicy` does the same with the direction-parallel
planner. Each robot then follows its own path at full speed with a
:class:`~baselines.follow.PathFollower`, reading its position from its
observation.

Start positions: by default the policy re-places the robots at the starts of
their paths (``env.reset(seed, options={"start_positions": ...})``), as in the
paper. With ``place_robots=False``, or when those starts are infeasible for the
robot bodies, it plans from where the robots stand and each path begins with
the robot's way to its piece; the second case is a repair, counted in
``policy.repairs["placement_fallback"]`` and so in the harness's record.
"""

from __future__ import annotations

import numpy as np

from planners import CostModel, plan_boustrophedon, plan_sweep

from .follow import PathFollower
from .policy import TeamPolicy

__all__ = ["BoustrophedonPolicy", "PlannedSweepPolicy"]


class PlannedSweepPolicy(TeamPolicy):
    """Plan a cooperative sweep at reset; each robot follows its path.

    Parameters
    ----------
    place_robots : bool
        Re-place the robots at the starts of their paths at reset (default), or
        plan from where the environment put them.
    time_cost : bool or None
        Balance completion time (length/speed + turning/turn rate) instead of
        length. Default: only for unicycle robots, which turn in place.
    **plan_options
        Passed to the planner (e.g. ``spacing``).
    """

    name = "planned"
    planner = staticmethod(plan_sweep)

    def __init__(self, *, place_robots: bool = True, time_cost: bool | None = None, **plan_options):
        super().__init__()
        self.place_robots = place_robots
        self.time_cost = time_cost
        self.plan_options = plan_options
        self.plan = None
        #: Fallbacks of the last reset that changed the plan, ``{name: count}`` (non-zero only):
        #: ``"placement_fallback"`` when the robots could not be placed at the path starts and
        #: the plan was made again from where they stand.
        self.repairs: dict[str, int] = {}

    def reset(self, env, seed=None):
        super().reset(env, seed)
        self.repairs = {}
        sim = self.sim
        k = len(self.agents)
        unicycle = sim.kinematics == "unicycle"
        use_time = unicycle if self.time_cost is None else self.time_cost
        cost = (CostModel.time(sim.max_speed, sim.max_turn_rate if unicycle else None) if use_time
                else CostModel())
        fresh = None
        plan = None
        if self.place_robots:
            plan = self.planner(sim.area, k, sim.sweep_radius, cost_model=cost, **self.plan_options)
            starts = self._path_starts(plan, np.asarray(sim.positions, float))
            try:
                fresh, _ = env.reset(seed=seed, options={"start_positions": starts})
            except ValueError:
                # bodies would overlap there: reset as the harness did and plan from where they stand
                # (a repair: the plan is not the one from the path starts, so it is counted)
                fresh, _ = env.reset(seed=seed)
                plan = None
                self.repairs["placement_fallback"] = self.repairs.get("placement_fallback", 0) + 1
        if plan is None:
            starts = np.asarray(sim.positions, float)
            plan = self.planner(sim.area, k, sim.sweep_radius, cost_model=cost, starts=starts,
                                **self.plan_options)
        self.plan = plan
        self._cost_in_seconds = use_time
        self.followers = {}
        for agent, path in zip(self.agents, plan.paths, strict=True):
            coords = np.asarray(path.coords) if not path.is_empty else np.asarray(sim.positions)[
                self.agents.index(agent)][None, :]
            self.followers[agent] = PathFollower(coords, max_speed=sim.max_speed, dt=sim.dt,
                                                 max_turn_rate=sim.max_turn_rate)
        return fresh

    def _path_starts(self, plan, current: np.ndarray) -> dict:
        starts = {}
        for i, (agent, path) in enumerate(zip(self.agents, plan.paths, strict=True)):
            starts[agent] = tuple(path.coords[0]) if not path.is_empty else tuple(current[i])
        return starts

    def act(self, observations: dict) -> dict:
        """Follow the paths; robots give way to lower-numbered ones (a fixed priority).

        Pieces of one tour meet end to start and contour rings of different
        obstacles can run closer than two robot bodies, so robots following
        their own paths would push against each other. In index order, a robot
        whose next position would come within reach of a higher-priority robot's
        next position waits, or backs away if it stands in that robot's way; a
        robot done with its path makes room for any robot that comes near.
        """
        sim = self.sim
        agents = [a for a in self.agents if a in observations]
        pos = {a: self.reader.position(observations[a]) for a in agents}
        dt, vmax = sim.dt, sim.max_speed
        reach = 2.0 * sim.robot_radius + 0.25 * vmax * dt
        uni = sim.kinematics == "unicycle"
        nxt: dict[str, np.ndarray] = {}
        out = {}
        for a in agents:
            f, p = self.followers[a], pos[a]
            h = self.reader.heading(observations[a])
            if uni:
                cmd = f.unicycle_command(p, h)
                step = cmd[0] * vmax * dt * np.array([np.cos(h), np.sin(h)])
            else:
                cmd = f.command(p)
                step = cmd * vmax * dt
            ahead = list(nxt.values())  # where the higher-priority robots are going
            if f.done:
                others = ahead + [pos[b] for b in agents if b not in nxt and b != a]
                cmd, step = self._away(p, [q for q in others if np.hypot(*(q - p)) < 1.5 * reach], uni, cmd,
                                       observations[a])
            elif any(np.hypot(*(p + step - q)) < reach for q in ahead):
                in_way = [b for b in nxt if np.hypot(*(p - nxt[b])) < reach]
                cmd, step = self._away(p, [nxt[b] for b in in_way], uni, cmd, observations[a],
                                       [nxt[b] - pos[b] for b in in_way])
            nxt[a] = p + step
            out[a] = np.asarray(cmd, dtype=np.float32)
        return out

    def _away(self, p, threats, uni: bool, cmd, obs=None, moves=None):
        """Get out of the way of ``threats`` at half speed (stand still if there are none).

        Candidates are straight away and both sides of each threat's motion; the
        one with the most free room along the range rays wins (a robot pushed
        into a corner steps sideways out of the other's path).
        """
        still = (np.array([0.0, cmd[1]]) if uni else np.zeros(2)), np.zeros(2)
        if not threats or uni:
            return still
        away = -np.sum([(q - p) / max(np.hypot(*(q - p)), 1e-9) for q in threats], axis=0)
        cands = [away] if np.hypot(*away) > 1e-9 else []
        for m in moves or []:
            if np.hypot(*m) > 1e-9:
                cands += [np.array([m[1], -m[0]]), np.array([-m[1], m[0]])]
        if not cands:
            return still
        cands = [c / np.hypot(*c) for c in cands]
        if obs is not None and self.reader.n_rays:
            room = [self.reader.clearance(obs, float(np.arctan2(c[1], c[0]))) for c in cands]
            best = cands[int(np.argmax(room))]
        else:
            best = cands[0]
        c = 0.5 * best
        return c, c * self.sim.max_speed * self.sim.dt

    @property
    def planned_time(self) -> float | None:
        """The plan's makespan in seconds at full speed."""
        if self.plan is None:
            return None
        m = self.plan.makespan
        return m if self._cost_in_seconds else m / self.sim.max_speed

    @property
    def done(self) -> bool:
        return all(f.done for f in self.followers.values())


class BoustrophedonPolicy(PlannedSweepPolicy):
    """The direction-parallel (boustrophedon) planner as a team policy."""

    name = "boustrophedon"
    planner = staticmethod(plan_boustrophedon)
