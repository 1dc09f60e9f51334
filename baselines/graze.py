"""Reactive "graze" behaviours: each robot acts on its own observation only.

These are the naive teams of the paper's argument (Balch & Arkin's graze task,
Beckers et al.'s stigmergic robots): no plan, no division of the work, so they
overlap and get in each other's way. Every behaviour reads the observation
blocks of :mod:`sweep_env.observations` (own position and velocity, heading,
nearest robots, range rays, local coverage patch) and outputs a direction to
drive in at full speed, turned into the robot's action by :func:`drive`
(omnidirectional robots drive the direction; unicycle robots turn toward it,
turning in place when it is far off their heading).

- :class:`RandomWalk`: a new random direction at random times (and when blocked).
- :class:`RandomBounce`: straight until something is close ahead, then a random
  free direction: the household-robot pattern.
- :class:`SpiralBounce`: an outward Archimedean spiral, then bounce for a while
  when it meets something, then a new spiral.
- :class:`WallFollow`: keep a wall at one side at a set distance; after each lap,
  follow at one sweep width further out (a reactive contour-parallel sweep).
- :class:`PotentialFieldGraze`: motor schemas: attraction to the unswept samples
  of the local coverage patch, repulsion from robots and obstacles, noise.

Examples
--------
>>> import sweep_env
>>> env = sweep_env.parallel_env(n_robots=3, max_cycles=20)
>>> obs, _ = env.reset(seed=1)
>>> pol = RandomBounce()
>>> _ = pol.reset(env, seed=1)
>>> acts = pol.act(obs)
>>> sorted(acts) == sorted(obs) and all(env.action_space(a).contains(v) for a, v in acts.items())
True
"""

from __future__ import annotations

import math

import numpy as np

from sweep_env.observations import patch_offsets

from .policy import TeamPolicy

__all__ = ["PotentialFieldGraze", "RandomBounce", "RandomWalk", "SpiralBounce", "WallFollow", "drive"]


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def drive(direction: float | None, heading: float, kinematics: str, *, speed: float = 1.0,
          max_turn_step: float | None = None, turn_in_place: float = 0.6) -> np.ndarray:
    """Action that drives toward world ``direction`` (radians) at ``speed`` (fraction of max).

    ``direction=None`` stops. For unicycle robots the turn command is the heading
    error over one step's largest turn (``max_turn_step``), clipped to [-1, 1].
    """
    if direction is None:
        return np.zeros(2, dtype=np.float32)
    if kinematics == "omni":
        return np.array([speed * math.cos(direction), speed * math.sin(direction)], dtype=np.float32)
    err = _wrap(direction - heading)
    turn = float(np.clip(err / (max_turn_step or 1.0), -1.0, 1.0))
    forward = 0.0 if abs(err) > turn_in_place else speed * math.cos(err)
    return np.array([forward, turn], dtype=np.float32)


class _Reactive(TeamPolicy):
    """Shared plumbing: decode the observation blocks in the world frame."""

    def reset(self, env, seed=None):
        super().reset(env, seed)
        sim = self.sim
        spec = sim.observation_spec
        self.spec = spec
        self.uni = sim.kinematics == "unicycle"
        # the patch samples exactly where the environment takes them
        self.patch_off = patch_offsets(spec.patch_size, spec.patch_extent)
        self.step_len = sim.max_speed * sim.dt
        self.turn_step = sim.max_turn_rate * sim.dt
        self.rr = sim.robot_radius
        self.r = sim.sweep_radius
        self.state = {a: self._init_state(a) for a in self.agents}
        self.last_cmd = {a: 0.0 for a in self.agents}
        return None

    def _init_state(self, agent) -> dict:
        return {"dir": float(self.rng.uniform(-math.pi, math.pi)), "t": 0.0}

    # -- observation decoding ------------------------------------------------
    def heading(self, obs) -> float:
        return self.reader.heading(obs) if self.reader.has("heading") else 0.0

    def rays(self, obs) -> tuple[np.ndarray, np.ndarray]:
        """(world angles, distances in map units)."""
        return self.reader.rays(obs)

    def patch(self, obs) -> tuple[np.ndarray, np.ndarray]:
        """(world offsets (m, 2), values): 0 = still to sweep, 1 = done, -1 = outside."""
        vals = self.reader.block(obs, "patch").astype(float)
        off = self.patch_off
        if self.uni:
            h = self.heading(obs)
            c, s = math.cos(h), math.sin(h)
            off = np.stack([c * off[:, 0] - s * off[:, 1], s * off[:, 0] + c * off[:, 1]], axis=1)
        return off, vals

    def clearance(self, obs, direction: float) -> float:
        return self.reader.clearance(obs, direction)

    def blocked(self, agent, obs) -> bool:
        """Commanded full speed last step but barely moved: pressed against something."""
        if not self.reader.has("velocity") or self.last_cmd[agent] < 0.5:
            return False
        v = self.reader.block(obs, "velocity").astype(float)
        return float(np.hypot(*v)) < 0.25 * self.last_cmd[agent]

    def free_direction(self, obs, min_clear: float) -> float:
        """A random direction whose ray reads at least ``min_clear`` (the clearest if none)."""
        ang, d = self.rays(obs)
        if len(d) == 0:
            return float(self.rng.uniform(-math.pi, math.pi))
        ok = np.flatnonzero(d >= min_clear)
        if len(ok) == 0:
            return float(ang[int(np.argmax(d))])
        j = int(self.rng.choice(ok))
        return float(ang[j] + self.rng.uniform(-0.5, 0.5) * 2 * math.pi / len(d))

    def act_one(self, agent, obs):
        direction = self.direction(agent, obs, self.state[agent])
        self.state[agent]["t"] += self.sim.dt
        a = drive(direction, self.heading(obs), self.sim.kinematics, max_turn_step=self.turn_step)
        self.last_cmd[agent] = 0.0 if direction is None else (1.0 if not self.uni else float(a[0]))
        return a

    def direction(self, agent, obs, st) -> float | None:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def near(self) -> float:
        """Distance at which something ahead counts as an obstacle."""
        return self.rr + 1.5 * self.step_len


class RandomWalk(_Reactive):
    """Full speed in a random direction, changed at exponentially distributed times.

    Parameters
    ----------
    mean_run : float
        Mean time (s) between direction changes; also changes when blocked.
    """

    name = "random_walk"

    def __init__(self, *, mean_run: float = 2.0):
        super().__init__()
        if not mean_run > 0:
            raise ValueError(f"mean_run must be > 0 seconds, got {mean_run}")
        self.mean_run = float(mean_run)

    def _init_state(self, agent):
        return {"dir": float(self.rng.uniform(-math.pi, math.pi)), "t": 0.0,
                "next": float(self.rng.exponential(self.mean_run))}

    def direction(self, agent, obs, st):
        if st["t"] >= st["next"] or self.blocked(agent, obs):
            st["dir"] = float(self.rng.uniform(-math.pi, math.pi))
            st["next"] = st["t"] + float(self.rng.exponential(self.mean_run))
        return st["dir"]


class RandomBounce(_Reactive):
    """Straight ahead until something is close, then a random free direction."""

    name = "bounce"

    def direction(self, agent, obs, st):
        if self.clearance(obs, st["dir"]) < self.near or self.blocked(agent, obs):
            st["dir"] = self.free_direction(obs, 3 * self.near)
        return st["dir"]


class SpiralBounce(_Reactive):
    """An outward spiral with turns one sweep width apart; bounce on contact, then spiral again.

    Parameters
    ----------
    bounce_time : float
        Seconds of bouncing after the spiral meets something.
    """

    name = "spiral"

    def __init__(self, *, bounce_time: float = 8.0):
        super().__init__()
        self.bounce_time = float(bounce_time)

    def _init_state(self, agent):
        return {"dir": float(self.rng.uniform(-math.pi, math.pi)), "t": 0.0, "mode": "spiral",
                "theta": 0.0, "until": 0.0, "sign": float(self.rng.choice([-1.0, 1.0]))}

    def direction(self, agent, obs, st):
        if st["mode"] == "spiral":
            # Archimedean spiral R = a*theta with a = 2r / 2pi: successive turns 2r apart
            a = 2 * self.r / (2 * math.pi)
            radius = max(a * st["theta"], self.r)
            st["theta"] += self.step_len / radius
            st["dir"] = _wrap(st["dir"] + st["sign"] * self.step_len / radius)
            if self.clearance(obs, st["dir"]) < self.near or self.blocked(agent, obs):
                st.update(mode="bounce", until=st["t"] + self.bounce_time)
                st["dir"] = self.free_direction(obs, 3 * self.near)
            return st["dir"]
        if st["t"] >= st["until"]:
            st.update(mode="spiral", theta=0.0, sign=float(self.rng.choice([-1.0, 1.0])))
            return st["dir"]
        if self.clearance(obs, st["dir"]) < self.near or self.blocked(agent, obs):
            st["dir"] = self.free_direction(obs, 3 * self.near)
        return st["dir"]


class WallFollow(_Reactive):
    """Keep the nearest wall at one side at a set distance; step outward after each lap.

    Robots alternate sides (even ids keep the wall on the right). The follow
    distance starts at the sweep radius (the disc brushes the wall) and grows by
    one sweep width (2r) every ``lap_time`` seconds, so the team works inward in
    rings, reactively; past the rays' reach it starts again at the wall.

    Parameters
    ----------
    lap_time : float, optional
        Seconds before the follow distance grows (default: the time to drive the
        area's perimeter once).
    gain : float
        Steering toward the set distance (radians per sweep radius of error).
    """

    name = "wall_follow"

    def __init__(self, *, lap_time: float | None = None, gain: float = 0.8):
        super().__init__()
        self.lap_time = lap_time
        self.gain = float(gain)

    def reset(self, env, seed=None):
        out = super().reset(env, seed)
        sim = self.sim
        self.lap = self.lap_time or (sim.area.exterior.length / sim.max_speed)
        return out

    def _init_state(self, agent):
        i = self.agents.index(agent) if agent in self.agents else 0
        return {"dir": float(self.rng.uniform(-math.pi, math.pi)), "t": 0.0,
                "side": -1.0 if i % 2 == 0 else 1.0, "found": False}

    def direction(self, agent, obs, st):
        ang, d = self.rays(obs)
        # one sweep width further out each lap, back to the wall once the rays no longer reach
        levels = max(1, int((self.spec.ray_range - self.r) // (2.0 * self.r)) + 1)
        want = self.r * (1.0 + 2.0 * (math.floor(st["t"] / self.lap) % levels))
        j = int(np.argmin(d))
        if d[j] >= self.spec.ray_range * 0.999 and not st["found"]:
            # nothing in sight: go straight until a wall appears
            if self.clearance(obs, st["dir"]) < self.near or self.blocked(agent, obs):
                st["dir"] = self.free_direction(obs, 3 * self.near)
            return st["dir"]
        st["found"] = True
        wall = float(ang[j])
        # tangent with the wall on the chosen side; steer in or out on the distance error
        err = float(np.clip((d[j] - want) / self.r, -1.5, 1.5))
        side = st["side"]
        st["dir"] = _wrap(wall - side * (math.pi / 2 - self.gain * err))
        if self.clearance(obs, st["dir"]) < self.near:
            st["dir"] = _wrap(st["dir"] - side * math.pi / 3)
        return st["dir"]


class PotentialFieldGraze(_Reactive):
    """Motor schemas (Balch & Arkin): move-to-goal toward unswept ground, avoid robots and obstacles, noise.

    The goal is the nearest unswept sample of the local coverage patch, kept
    (in world coordinates) until it is swept, out of sight, or has not come
    closer for ``give_up`` seconds; with no unswept ground in view the robot
    wanders in a persistent random direction. The schemas' vectors are summed
    with their gains and the robot drives along the sum.

    Parameters
    ----------
    w_goal, w_robot, w_obstacle, w_noise : float
        Gains of the schemas.
    persistence : float
        Seconds a wander direction is kept.
    give_up : float
        Seconds without getting closer before a goal is dropped.
    """

    name = "potential_field"

    def __init__(self, *, w_goal: float = 1.0, w_robot: float = 0.8, w_obstacle: float = 0.8,
                 w_noise: float = 0.15, persistence: float = 3.0, give_up: float = 3.0):
        super().__init__()
        self.w = (float(w_goal), float(w_robot), float(w_obstacle), float(w_noise))
        self.persistence = float(persistence)
        self.give_up = float(give_up)

    def _init_state(self, agent):
        return {"dir": float(self.rng.uniform(-math.pi, math.pi)), "t": 0.0, "until": 0.0,
                "goal": None, "best": math.inf, "since": 0.0, "banned": []}

    def _pick_goal(self, p, obs, st):
        off, vals = self.patch(obs)
        todo = off[vals == 0.0]
        if len(todo):
            pts = p + todo
            for b in st["banned"]:
                pts = pts[np.hypot(*(pts - b).T) > self.r]
            if len(pts):
                d = np.hypot(*(pts - p).T)
                return pts[int(np.argmin(d))]
        return None

    def direction(self, agent, obs, st):
        wg, wr, wo, wn = self.w
        p = self.reader.position(obs)
        goal = st["goal"]
        if goal is not None:
            dist = float(np.hypot(*(goal - p)))
            if dist < st["best"] - 0.1 * self.step_len:
                st["best"], st["since"] = dist, st["t"]
            off, vals = self.patch(obs)
            # swept now, or stuck behind something: look for another
            near = np.hypot(*(p + off - goal).T) < 0.5 * self.r
            if dist < 0.5 * self.r or (near.any() and (vals[near] != 0.0).all()) or \
                    st["t"] - st["since"] > self.give_up:
                if st["t"] - st["since"] > self.give_up:
                    st["banned"] = (st["banned"] + [goal])[-8:]
                goal = st["goal"] = None
        if goal is None:
            goal = self._pick_goal(p, obs, st)
            if goal is not None:
                st.update(goal=goal, best=float(np.hypot(*(goal - p))), since=st["t"])
        if goal is not None:
            v = goal - p
            force = wg * v / max(np.hypot(*v), 1e-9)
        else:
            if st["t"] >= st["until"] or self.clearance(obs, st["dir"]) < self.near:
                st["dir"] = self.free_direction(obs, 3 * self.near)
                st["until"] = st["t"] + self.persistence
            force = wg * np.array([math.cos(st["dir"]), math.sin(st["dir"])])
        for rel in self.reader.neighbours(obs):
            dist = float(np.hypot(*rel))
            reach = 2.0 * self.r
            if 1e-9 < dist < reach:
                force = force - wr * (rel / dist) * (reach - dist) / reach
        ang, dist = self.rays(obs)
        reach = 2.0 * self.near
        close = dist < reach
        if close.any():
            push = (reach - dist[close]) / reach
            force = force - wo * np.stack([np.cos(ang[close]) * push, np.sin(ang[close]) * push], axis=1).sum(axis=0)
        force = force + wn * self.rng.normal(size=2)
        if np.hypot(*force) < 1e-9:
            return st["dir"]
        st["dir"] = math.atan2(force[1], force[0])
        return st["dir"]
