"""Path following: a carrot on the path, for omnidirectional and unicycle robots.

The follower keeps a carrot at arc length ``s`` on the path and moves it one
step of travel ahead whenever the robot has reached it. An omnidirectional robot
drives straight at the carrot, so it tracks the path's corners exactly instead
of cutting them as a long look-ahead would, and a path that folds back on
itself (a spur walked out and back) is followed as drawn. A unicycle robot
turns in place toward the carrot when the heading error is large (as the
paper's robots did) and steers proportionally while driving. A robot pushed
off by a contact first returns to its carrot.

Examples
--------
>>> import numpy as np
>>> f = PathFollower(np.array([[0.0, 0.0], [10.0, 0.0]]), max_speed=2.0, dt=0.5)
>>> f.command(np.array([0.0, 0.0]))  # omni: (vx, vy) as a fraction of max speed
array([1., 0.])
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["PathFollower"]


def _cum(c: np.ndarray) -> np.ndarray:
    d = np.diff(c, axis=0)
    return np.concatenate([[0.0], np.cumsum(np.hypot(d[:, 0], d[:, 1]))])


class PathFollower:
    """Follow a polyline at full speed.

    Parameters
    ----------
    coords : ndarray, shape (n, 2)
        The path, in driving order.
    max_speed : float
        Robot speed limit (map units per second).
    dt : float
        Control period (seconds): the carrot is one step of travel ahead.
    max_turn_rate : float, optional
        Unicycle turn-rate limit (rad/s); needed by :meth:`unicycle_command`.
    reach_tol : float, optional
        Distance at which the carrot counts as reached (default a quarter step).
    """

    def __init__(self, coords, *, max_speed: float, dt: float, max_turn_rate: float | None = None,
                 reach_tol: float | None = None):
        c = np.asarray(coords, dtype=float).reshape(-1, 2)
        if len(c) == 0:
            raise ValueError("PathFollower needs a path with at least one point")
        if not np.isfinite(c).all():
            raise ValueError("PathFollower: the path has non-finite coordinates")
        if not (max_speed > 0 and dt > 0):
            raise ValueError(f"max_speed and dt must be > 0, got {max_speed}, {dt}")
        keep = np.concatenate([[True], np.hypot(*np.diff(c, axis=0).T) > 1e-12]) if len(c) > 1 else [True]
        self.coords = c[keep]
        self.cum = _cum(self.coords)
        self.length = float(self.cum[-1])
        self.step = max_speed * dt
        self.max_speed = float(max_speed)
        self.dt = float(dt)
        self.max_turn_rate = max_turn_rate
        self.reach_tol = 0.25 * self.step if reach_tol is None else float(reach_tol)
        self.s = 0.0

    @property
    def done(self) -> bool:
        return self.s >= self.length - 1e-9

    def point_at(self, s: float) -> np.ndarray:
        s = min(max(s, 0.0), self.length)
        return np.array([np.interp(s, self.cum, self.coords[:, 0]), np.interp(s, self.cum, self.coords[:, 1])])

    def _carrot(self, p: np.ndarray) -> np.ndarray:
        # The carrot moves one step of travel along the path each time the robot
        # has reached it, so progress follows the robot, not the nearest path point:
        # on a path that folds back on itself (a spur walked out and back) the
        # nearest point is ambiguous, the last carrot is not. A robot pushed off by
        # a contact heads back to the carrot it had, then goes on.
        if float(np.hypot(*(self.point_at(self.s) - p))) <= self.reach_tol:
            self.s = min(self.s + self.step, self.length)
        return self.point_at(self.s)

    def command(self, position) -> np.ndarray:
        """Omnidirectional command: velocity as a fraction of max speed, norm <= 1."""
        p = np.asarray(position, float)
        if self.done and np.hypot(*(p - self.coords[-1])) < 1e-6:
            return np.zeros(2)
        target = self._carrot(p)
        v = (target - p) / self.dt
        speed = float(np.hypot(*v))
        if speed > self.max_speed:
            v *= self.max_speed / speed
        return v / self.max_speed

    def unicycle_command(self, position, heading: float, *, turn_in_place: float = 0.35) -> np.ndarray:
        """Unicycle command (forward, turn) as fractions of the limits.

        Turns in place while the heading error exceeds ``turn_in_place`` radians.
        """
        if self.max_turn_rate is None:
            raise ValueError("unicycle_command needs max_turn_rate")
        p = np.asarray(position, float)
        if self.done and np.hypot(*(p - self.coords[-1])) < 1e-6:
            return np.zeros(2)
        target = self._carrot(p)
        delta = target - p
        dist = float(np.hypot(*delta))
        if dist < 1e-9:
            return np.zeros(2)
        err = (math.atan2(delta[1], delta[0]) - heading + math.pi) % (2 * math.pi) - math.pi
        turn = float(np.clip(err / (self.max_turn_rate * self.dt), -1.0, 1.0))
        if abs(err) > turn_in_place:
            return np.array([0.0, turn])
        forward = min(dist / self.dt, self.max_speed) * math.cos(err) / self.max_speed
        return np.array([max(forward, 0.0), turn])
