"""Data types of the planner: cost model, tour, plan.

All lengths are in the work area's units. The tour is kept as one polyline
(``coords``) with one flag per segment saying whether the segment sweeps (its
first traversal of a path) or only moves (a repeated traversal, a link between
components, or a deadhead). The assignment step cuts that polyline; the plan
holds what each robot drives.

Examples
--------
>>> from shapely.geometry import LineString
>>> plan = Plan.from_paths([LineString([(0, 0), (3, 4)]), LineString()], radius=1.0)
>>> plan.costs, plan.makespan
([5.0, 0.0], 5.0)
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import shapely
from shapely.geometry import LineString, Point

from .repairs import count
from .schedule import Wait, plan_schedule, plan_speeds

__all__ = ["CostModel", "PathPiece", "Tour", "Plan", "path_discs", "turning_angles"]


@dataclass(frozen=True)
class CostModel:
    """Cost of driving a path: ``C = alpha*L1 + beta*L2 + turn_cost*Theta`` (paper eq. 1, extended).

    Parameters
    ----------
    alpha : float
        Weight of sweeping length L1 (default 1, as in the paper).
    beta : float
        Weight of moving without sweeping, L2 (default 1, as in the paper).
    turn_cost : float
        Weight of the total turning angle Theta in radians along the path
        (default 0: the paper's length cost). Use :meth:`time` for a cost in seconds.

    Examples
    --------
    >>> m = CostModel.time(speed=2.0, turn_rate=math.pi / 12)  # the paper's experimental robots
    >>> m.alpha, m.beta, round(m.turn_cost, 9)
    (0.5, 0.5, 3.819718634)
    """

    alpha: float = 1.0
    beta: float = 1.0
    turn_cost: float = 0.0

    def __post_init__(self):
        for name in ("alpha", "beta", "turn_cost"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
                raise TypeError(f"CostModel.{name} must be a number, got {type(v).__name__}")
            if not math.isfinite(v) or v < 0:
                raise ValueError(f"CostModel.{name} must be finite and >= 0, got {v}")
        if self.alpha == 0 and self.beta == 0 and self.turn_cost == 0:
            raise ValueError("CostModel: alpha, beta and turn_cost are all 0; every path would be free")

    @classmethod
    def time(cls, speed: float, turn_rate: float | None = None) -> CostModel:
        """Time in seconds: length / speed + turning angle / turn_rate (turn in place)."""
        if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
            raise ValueError(f"speed must be a finite number > 0, got {speed!r}")
        if turn_rate is None:
            return cls(1.0 / speed, 1.0 / speed, 0.0)
        if not (isinstance(turn_rate, (int, float)) and math.isfinite(turn_rate) and turn_rate > 0):
            raise ValueError(f"turn_rate must be a finite number > 0 (rad/s), got {turn_rate!r}")
        return cls(1.0 / speed, 1.0 / speed, 1.0 / turn_rate)

    def path_cost(self, sweep_length: float, deadhead_length: float, turning: float) -> float:
        return self.alpha * sweep_length + self.beta * deadhead_length + self.turn_cost * turning


def turning_angles(coords: np.ndarray) -> np.ndarray:
    """Absolute heading change at each interior vertex of a polyline, radians.

    Zero-length segments are skipped (they carry no heading).

    Examples
    --------
    >>> turning_angles(np.array([[0, 0], [1, 0], [1, 1]], float)).round(4).tolist()
    [1.5708]
    """
    c = np.asarray(coords, dtype=float)
    if len(c) < 3:
        return np.zeros(max(len(c) - 2, 0))
    d = np.diff(c, axis=0)
    keep = np.hypot(d[:, 0], d[:, 1]) > 1e-12
    d = d[keep]
    if len(d) < 2:
        return np.zeros(0)
    h = np.arctan2(d[:, 1], d[:, 0])
    dh = np.abs((np.diff(h) + np.pi) % (2 * np.pi) - np.pi)
    return dh


@dataclass(frozen=True)
class Tour:
    """An open tour as one polyline with per-segment flags.

    Attributes
    ----------
    coords : ndarray, shape (n + 1, 2)
        Vertices in driving order.
    sweeping : ndarray of bool, shape (n,)
        True where the segment sweeps (the first traversal of a path edge);
        False for repeated traversals and links, which a robot may skip at the
        ends of its piece (paper 3.2: a cut on a repeated path drops one way).
    edge_ids : ndarray of int, shape (n,)
        The path-graph edge each segment belongs to, -1 for links.
    """

    coords: np.ndarray
    sweeping: np.ndarray
    edge_ids: np.ndarray

    def __post_init__(self):
        c = np.asarray(self.coords, dtype=float).reshape(-1, 2)
        n = max(len(c) - 1, 0)
        s = np.asarray(self.sweeping, dtype=bool).reshape(-1)
        e = np.asarray(self.edge_ids, dtype=np.int64).reshape(-1)
        if len(s) != n or len(e) != n:
            raise ValueError(
                f"Tour: {len(c)} vertices need {n} segment flags, got sweeping={len(s)}, edge_ids={len(e)}"
            )
        object.__setattr__(self, "coords", c)
        object.__setattr__(self, "sweeping", s)
        object.__setattr__(self, "edge_ids", e)

    @property
    def segment_lengths(self) -> np.ndarray:
        d = np.diff(self.coords, axis=0)
        return np.hypot(d[:, 0], d[:, 1])

    @property
    def length(self) -> float:
        """T, the length of the whole tour."""
        return float(self.segment_lengths.sum())

    @property
    def sweep_length(self) -> float:
        return float(self.segment_lengths[self.sweeping].sum())

    @property
    def line(self) -> LineString:
        return LineString(self.coords) if len(self.coords) >= 2 else LineString()


def path_discs(path: LineString, radius: float, quad_segs: int, *, repairs=None) -> list:
    """The ground a disc sweeps along a path, as valid polygons.

    GEOS may return an invalid buffer for a long path that runs over itself; such a
    path is buffered in pieces (counted as ``"buffer.pieces"`` into ``repairs``, a
    :class:`planners.repairs.Repairs`), and a piece of at most two segments that is
    still invalid is made valid (``"buffer.make_valid"``).

    Examples
    --------
    >>> [round(g.area, 3) for g in path_discs(LineString([(0, 0), (10, 0)]), 1.0, 16)]
    [23.137]
    """
    if path.length <= 0:
        return [Point(path.coords[0]).buffer(radius, quad_segs=quad_segs)]
    g = path.buffer(radius, quad_segs=quad_segs)
    if g.is_valid:
        return [g]
    c = np.asarray(path.coords)
    if len(c) <= 3:
        count(repairs, "buffer.make_valid")
        return [shapely.make_valid(g)]
    count(repairs, "buffer.pieces")
    mid = len(c) // 2
    return [*path_discs(LineString(c[: mid + 1]), radius, quad_segs, repairs=repairs),
            *path_discs(LineString(c[mid:]), radius, quad_segs, repairs=repairs)]


class PathPiece(NamedTuple):
    """Where a robot's path lies on the plan's tours: ``tours[tour]`` from arc length ``start`` to ``end``.

    The path is its approach (travel from the robot's start, not sweeping) followed by
    that stretch of the tour, so a point ``t`` along the path (``t >= approach length
    = path.length - (end - start)``) is at arc length ``start + t - approach`` on the tour;
    ``reverse``: the stretch is driven backwards, from ``end`` to ``start`` (chosen to keep
    robots out of each other's way, :mod:`planners.conflicts`), and ``t`` is at ``end - (t - approach)``.
    """

    tour: int
    start: float
    end: float
    reverse: bool = False


def _line_to_list(line: LineString) -> list[list[float]]:
    return [] if line.is_empty else np.asarray(line.coords).tolist()


@dataclass(frozen=True)
class Plan:
    """A cooperative sweeping plan: one path per robot, with its costs.

    Attributes
    ----------
    paths : list of LineString
        One per robot, in driving order; an idle robot has an empty LineString.
    sweep_lengths : list of float
        L1_i: length that sweeps (first traversal of a path edge).
    deadhead_lengths : list of float
        L2_i: length driven without sweeping new ground (repeats, links,
        travel from a start position).
    turning : list of float
        Total turning angle of each path, radians.
    radius : float
        The sweep radius the plan was made for.
    cost_model : CostModel
        How ``costs`` weigh the parts.
    tours : tuple of Tour
        The undivided tour the paths were cut from, one per connected part of
        the free space (``plan.tour`` when there is one).
    starts : list of (x, y) or None
        Robot start positions the plan accounts for, if any.
    diagnostics : dict
        Free-form facts: step timings, uncovered area, graph size, bounds.
    pieces : tuple of PathPiece or None
        Where each robot's path lies on ``tours`` (None for an idle robot); empty
        for a plan made from bare paths. :func:`planners.replan` needs it.
    area : Polygon or None
        The work area the plan was made for (:func:`planners.replan` needs it).
    router : FreeSpaceRouter or None
        The free space's router the planner used, kept for :func:`planners.replan`
        (not serialised: a plan read back builds its own).
    speeds : list of float or None
        Each robot's speed the plan was balanced for (map units per second; its time is
        ``(alpha*L1 + beta*L2) / v_i + turn_cost*Theta_i``, see ``times``); None: one speed
        for all, already in ``cost_model``.
    radii : list of float or None
        Each robot's sweep radius when they differ (:mod:`planners.mixed`; robot i's path
        lies in its own free space ``area.buffer(-radii[i])``); None: ``radius`` for all.
    waits : tuple of planners.schedule.Wait
        Where robots stand still so as not to meet (:func:`planners.conflicts.resolve_conflicts`),
        in the plan's time unit (:func:`planners.schedule.plan_speeds`); they count in ``costs``.
    """

    paths: list[LineString]
    sweep_lengths: list[float]
    deadhead_lengths: list[float]
    turning: list[float]
    radius: float
    cost_model: CostModel = field(default_factory=CostModel)
    tours: tuple[Tour, ...] = ()
    starts: list[tuple[float, float]] | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)
    graph: Any = field(default=None, compare=False, repr=False)
    pieces: tuple = ()
    area: Any = field(default=None, compare=False, repr=False)
    router: Any = field(default=None, compare=False, repr=False)
    speeds: list[float] | None = None
    radii: list[float] | None = None
    waits: tuple = ()

    def __post_init__(self):
        k = len(self.paths)
        for name in ("speeds", "radii"):
            v = getattr(self, name)
            if v is None:
                continue
            if len(v) != k:
                raise ValueError(f"Plan.{name} has {len(v)} entries for {k} paths")
            v = [float(x) for x in v]
            if not all(math.isfinite(x) and x > 0 for x in v):
                raise ValueError(f"Plan.{name} must be finite numbers > 0, got {v}")
            object.__setattr__(self, name, v)
        for name in ("sweep_lengths", "deadhead_lengths", "turning"):
            if len(getattr(self, name)) != k:
                raise ValueError(f"Plan.{name} has {len(getattr(self, name))} entries for {k} paths")
        if self.pieces:
            if len(self.pieces) != k:
                raise ValueError(f"Plan.pieces has {len(self.pieces)} entries for {k} paths")
            pieces = tuple(None if p is None else PathPiece(int(p[0]), float(p[1]), float(p[2]),
                                                            bool(p[3]) if len(p) > 3 else False)
                           for p in self.pieces)
            for i, p in enumerate(pieces):
                if p is not None and not (0 <= p.tour < len(self.tours) and p.start <= p.end):
                    raise ValueError(f"Plan.pieces[{i}] = {p} does not name a stretch of one of the "
                                     f"{len(self.tours)} tours")
            object.__setattr__(self, "pieces", pieces)
        for i, p in enumerate(self.paths):
            if not isinstance(p, LineString):
                raise TypeError(f"Plan.paths[{i}] must be a LineString, got {type(p).__name__}")
        if self.waits:
            waits = tuple(Wait(int(w[0]), float(w[1]), float(w[2]), int(w[3]), float(w[4])) for w in self.waits)
            for w in waits:
                if not (0 <= w.robot < k and w.duration >= 0 and -1 <= w.after < k):
                    raise ValueError(f"Plan.waits: {w} names no robot of the {k} or has a negative duration")
            object.__setattr__(self, "waits", waits)

    # -- derived values -------------------------------------------------
    @property
    def n_robots(self) -> int:
        return len(self.paths)

    @property
    def lengths(self) -> list[float]:
        """L_i = L1_i + L2_i, the length each robot drives."""
        return [float(p.length) for p in self.paths]

    @property
    def costs(self) -> list[float]:
        """C_i = alpha*L1_i + beta*L2_i + turn_cost*Theta_i (paper eq. 1), plus the robot's waits.

        A wait of ``w`` plan time units costs what driving for ``w`` would
        (``w * speed * alpha``, i.e. ``w`` with the length or time cost).
        """
        m = self.cost_model
        out = [
            float(m.path_cost(a, b, t))
            for a, b, t in zip(self.sweep_lengths, self.deadhead_lengths, self.turning, strict=True)
        ]
        if self.waits:
            v = plan_speeds(self)
            for w in self.waits:
                out[w.robot] += w.duration * (v[w.robot] * m.alpha if m.alpha > 0 else 1.0)
        return out

    @property
    def makespan(self) -> float:
        """max C_i: what the team's completion time depends on."""
        return max(self.costs, default=0.0)

    @property
    def times(self) -> list[float]:
        """Each robot's planned time: ``(alpha*L1_i + beta*L2_i) / v_i + turn_cost*Theta_i``.

        Waits (``waits``) included. With ``speeds`` None it is ``costs`` (seconds for a time cost model, length at
        speed 1 for the paper's length cost); ``max(plan.times)`` is the team's planned time.

        Examples
        --------
        >>> plan = Plan.from_paths([LineString([(0, 0), (4, 0)]), LineString([(0, 1), (2, 1)])],
        ...                        radius=1.0, speeds=[2.0, 0.5])
        >>> plan.costs, plan.times
        ([4.0, 2.0], [2.0, 4.0])
        """
        if self.speeds is None:
            return self.costs
        m = self.cost_model
        return [
            float((m.alpha * a + m.beta * b) / v + m.turn_cost * t + w)
            for a, b, t, v, w in zip(self.sweep_lengths, self.deadhead_lengths, self.turning, self.speeds,
                                     self.wait_times, strict=True)
        ]

    @property
    def tour(self) -> Tour | None:
        """The undivided tour when the free space is one part, else None (see ``tours``)."""
        return self.tours[0] if len(self.tours) == 1 else None

    @property
    def tour_length(self) -> float:
        """T, the length of the undivided tour (summed over parts; the paths' if there is none)."""
        if self.tours:
            return float(sum(t.length for t in self.tours))
        return float(sum(self.lengths))

    @property
    def wait_times(self) -> list[float]:
        """Each robot's total wait (plan time units)."""
        out = [0.0] * self.n_robots
        for w in self.waits:
            out[w.robot] += w.duration
        return out

    def schedule(self, speeds=None, robot_radius: float | None = None):
        """The time-parameterised paths, waits included: a :class:`planners.schedule.Schedule`.

        ``speeds`` default to the plan's (:func:`planners.schedule.plan_speeds`);
        ``robot_radius`` is what the schedule's ``conflicts()`` uses.

        Examples
        --------
        >>> plan = Plan.from_paths([LineString([(0, 0), (10, 0)])], radius=1.0)
        >>> s = plan.schedule(speeds=[2.0])
        >>> s.makespan, s.position_at([1.0]).tolist()
        (5.0, [[[2.0, 0.0]]])
        """
        return plan_schedule(self, speeds, robot_radius)

    def conflicts(self, robot_radius: float, speeds=None) -> list:
        """The times two robots' bodies come closer than ``2 * robot_radius``: :class:`planners.schedule.Conflict`.

        Exact on the piecewise-linear schedules (:func:`planners.schedule.find_conflicts`), waits included.

        Examples
        --------
        >>> plan = Plan.from_paths([LineString([(0, 0), (10, 0)]), LineString([(10, 0), (0, 0)])], radius=1.0)
        >>> [(c.robots, round(c.start, 6), round(c.end, 6)) for c in plan.conflicts(1.0)]
        [((0, 1), 4.0, 6.0)]
        """
        return self.schedule(speeds, robot_radius).conflicts()

    def swept_area(self, *, quad_segs: int = 16, repairs=None):
        """Union of the discs swept along all paths (the start points included).

        ``repairs`` (a :class:`planners.repairs.Repairs`, optional) counts the fallbacks that
        change the answer: buffers built in pieces, the union retried on a grid (``"union.grid"``).
        """
        radii = self.radii or [self.radius] * len(self.paths)
        parts = [g for p, r in zip(self.paths, radii, strict=True) if not p.is_empty
                 for g in path_discs(p, r, quad_segs, repairs=repairs)]
        if not parts:
            return shapely.Polygon()
        try:
            return shapely.union_all(parts)
        except shapely.errors.GEOSException:
            # floating-point topology failure of the overlay: snap to a fine grid and retry
            count(repairs, "union.grid")
            b = shapely.total_bounds(parts)
            return shapely.union_all(parts, grid_size=1e-9 * max(b[2] - b[0], b[3] - b[1], 1.0))

    @classmethod
    def from_paths(
        cls, paths, radius: float, *, cost_model: CostModel | None = None, **kw
    ) -> Plan:
        """A plan from bare paths, counting every metre as sweeping."""
        paths = [p if isinstance(p, LineString) else LineString(p) for p in paths]
        return cls(
            paths=paths,
            sweep_lengths=[float(p.length) for p in paths],
            deadhead_lengths=[0.0] * len(paths),
            turning=[
                float(turning_angles(np.asarray(p.coords)).sum()) if not p.is_empty else 0.0
                for p in paths
            ],
            radius=float(radius),
            cost_model=cost_model or CostModel(),
            **kw,
        )

    # -- serialisation --------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "format": "coopsweep.plan/1",
            "radius": self.radius,
            "cost_model": {
                "alpha": self.cost_model.alpha,
                "beta": self.cost_model.beta,
                "turn_cost": self.cost_model.turn_cost,
            },
            "paths": [_line_to_list(p) for p in self.paths],
            "sweep_lengths": list(map(float, self.sweep_lengths)),
            "deadhead_lengths": list(map(float, self.deadhead_lengths)),
            "turning": list(map(float, self.turning)),
            "costs": self.costs,
            "makespan": self.makespan,
            "tour_length": self.tour_length,
            "starts": None if self.starts is None else [list(map(float, s)) for s in self.starts],
            "speeds": self.speeds,
            "radii": self.radii,
            "times": self.times,
            "diagnostics": _jsonable(self.diagnostics),
        }
        d["tours"] = [
            {"coords": t.coords.tolist(), "sweeping": t.sweeping.tolist(), "edge_ids": t.edge_ids.tolist()}
            for t in self.tours
        ]
        d["pieces"] = [None if p is None else list(p) for p in self.pieces]
        d["waits"] = [list(w) for w in self.waits]
        d["area"] = None if self.area is None else shapely.to_wkt(self.area, rounding_precision=-1)
        return d

    def to_json(self, path=None, **kw) -> str:
        text = json.dumps(self.to_dict(), **kw)
        if path is not None:
            with open(path, "w") as fh:
                fh.write(text)
        return text

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Plan:
        if not isinstance(d, dict) or d.get("format") != "coopsweep.plan/1":
            raise ValueError("not a coopsweep plan: expected a dict with format 'coopsweep.plan/1'")
        tours = tuple(
            Tour(np.asarray(t["coords"], float).reshape(-1, 2), np.asarray(t["sweeping"], bool),
                 np.asarray(t["edge_ids"], np.int64))
            for t in d.get("tours") or []
        )
        return cls(
            paths=[LineString(p) if len(p) >= 2 else LineString() for p in d["paths"]],
            sweep_lengths=list(d["sweep_lengths"]),
            deadhead_lengths=list(d["deadhead_lengths"]),
            turning=list(d["turning"]),
            radius=float(d["radius"]),
            cost_model=CostModel(**d["cost_model"]),
            tours=tours,
            starts=None if d.get("starts") is None else [tuple(s) for s in d["starts"]],
            diagnostics=dict(d.get("diagnostics") or {}),
            pieces=tuple(None if p is None else tuple(p) for p in d.get("pieces") or ()),
            area=None if d.get("area") is None else shapely.from_wkt(d["area"]),
            speeds=d.get("speeds"),
            radii=d.get("radii"),
            waits=tuple(tuple(w) for w in d.get("waits") or ()),
        )

    @classmethod
    def from_json(cls, text_or_path) -> Plan:
        text = str(text_or_path)
        if not text.lstrip().startswith("{"):
            with open(text_or_path) as fh:
                text = fh.read()
        return cls.from_dict(json.loads(text))

    # -- export to robots and GIS tools (planners.export) -----------------
    def to_nav2(self, path, frame_id: str = "map") -> list:
        """One ``nav_msgs/Path`` YAML file per robot in directory ``path``; see :func:`planners.export.to_nav2`."""
        from .export import to_nav2

        return to_nav2(self, path, frame_id=frame_id)

    def to_geojson(self, path=None, *, area=None) -> str:
        """The paths (and ``area``) as a GeoJSON FeatureCollection; see :func:`planners.export.to_geojson`."""
        from .export import to_geojson

        return to_geojson(self, path, area=area)


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, (str, int, float, bool)) or x is None:
        return x
    return str(x)
