"""Path following: a carrot on the path, for omnidirectional and unicycle robots.

The follower keeps a carrot at arc length ``s`` on the path and moves it one
step of travel ahead whenever the robot has reached it. An omnidirectional robot
drives straight at the carrot, so it tracks the path's corners exactly instead
of cutting them as a long look-ahead would, and a path that folds back on
itself (a spur walked out and back) is followed as drawn. A unicycle robot
turns in place toward the carrot when the heading error is large (as the
paper's robots did) and steers proportionally while driving. A robot pushed
off by a contact first returns to its carrot.

With ``corner_tol`` the carrot never jumps a corner: it moves at most as far as the
straight drive from the last carrot stays within ``corner_tol`` of every path vertex
it passes (and at least to the next vertex), so however long a step of travel is
(a high ``max_speed`` or ``dt`` on a small map) the robot drives the path's corners
instead of cutting across them.

Examples
--------
>>> import numpy as np
>>> f = PathFollower(np.array([[0.0, 0.0], [10.0, 0.0]]), max_speed=2.0, dt=0.5)
>>> f.command(np.array([0.0, 0.0]))  # omni: (vx, vy) as a fraction of max speed
array([1., 0.])
>>> f.limit = 1.0  # a wait at arc length 1: the carrot stops there
>>> f.command(np.array([1.0, 0.0])), f.command(np.array([1.0, 0.0]))
(array([0., 0.]), array([0., 0.]))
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
    corner_tol : float, optional
        The most a straight drive to the next carrot may pass beside a path vertex (map
        units; default None: the carrot moves a whole step of travel, corners or not).

    Examples
    --------
    >>> square = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])
    >>> PathFollower(square, max_speed=6.0, dt=1.0).command(np.zeros(2)).round(3).tolist()  # cuts the corner
    [0.667, 0.333]
    >>> PathFollower(square, max_speed=6.0, dt=1.0, corner_tol=0.1).command(np.zeros(2)).round(3).tolist()
    [0.667, 0.0]
    """

    def __init__(self, coords, *, max_speed: float, dt: float, max_turn_rate: float | None = None,
                 reach_tol: float | None = None, corner_tol: float | None = None):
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
        if corner_tol is not None and not (math.isfinite(corner_tol) and corner_tol >= 0):
            raise ValueError(f"corner_tol must be a finite distance >= 0 (or None), got {corner_tol!r}")
        self.corner_tol = None if corner_tol is None else float(corner_tol)
        self.s = 0.0
        #: The carrot does not pass this arc length (a wait of the schedule; ``inf``: no wait ahead).
        self.limit = math.inf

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
            self.s = max(min(self._advance(self.s), self.limit), self.s)
        return self.point_at(self.s)

    def _advance(self, s: float) -> float:
        """The next carrot's arc length: a step of travel on, or (``corner_tol``) the farthest
        vertex or that step's end whose chord from ``s`` passes every vertex between within it."""
        end = min(s + self.step, self.length)
        if self.corner_tol is None:
            return end
        lo, hi = np.searchsorted(self.cum, s, side="right"), np.searchsorted(self.cum, end, side="left")
        if hi <= lo:  # no vertex strictly between: a straight piece of the path
            return end
        a = self.point_at(s)
        inner = self.coords[lo:hi]
        best = float(self.cum[lo])  # the next vertex: its chord is the path itself
        for j, cand in enumerate([*self.cum[lo + 1:hi], end], start=1):
            b = self.point_at(float(cand))
            ab = b - a
            t = np.clip((inner[:j] - a) @ ab / max(float(ab @ ab), 1e-300), 0.0, 1.0)
            off = inner[:j] - (a + t[:, None] * ab)
            if float(np.max(np.hypot(off[:, 0], off[:, 1]))) > self.corner_tol:
                break
            best = float(cand)
        return best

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
