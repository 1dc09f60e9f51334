"""Equal starts: where every team of a comparison starts (the harness's ``starts`` setting).

Three settings (:data:`START_SETTINGS`), the same for every policy of one seed:

- ``"random"`` (the default): the environment's seeded random positions (``env.reset(seed=seed)``);
  a planned team plans from where its robots stand.
- ``"depot"``: all robots packed together near one point, as robots leaving a charging dock do
  (:func:`depot_starts`): hexagonal rings around the point, centres :data:`DEPOT_SPACING` robot
  radii apart, each inside the robots' body free space. The default point is the point of the body
  free space nearest the area's lower-left corner.
- ``"planned"``: the paper's setting: the starts of the paths of the contour-parallel plan for that
  map, team and radius (:func:`planned_starts`, planned without starts); every team starts there.

Examples
--------
>>> import sweep_env
>>> env = sweep_env.parallel_env(area="cross", n_robots=3, sweep_radius=15.0)
>>> _ = env.reset(seed=0)
>>> pts = depot_starts(env.unwrapped)
>>> len(pts), bool(min(np.hypot(*(pts[0] - pts[1])), np.hypot(*(pts[1] - pts[2]))) > 2 * 9.0)
(3, True)
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.ops import nearest_points

from areas.checks import check_number

__all__ = ["DEPOT_SPACING", "START_SETTINGS", "check_depot", "default_depot", "depot_starts", "leave_depot",
           "packing_capacity", "planned_starts"]

#: The start settings of :class:`~baselines.spec.RunSpec` and ``sweep-compare --starts``.
START_SETTINGS = ("random", "depot", "planned")
#: Centre spacing of the depot packing, in robot radii (a bit more than 2: the bodies do not touch).
DEPOT_SPACING = 2.05
# the default depot point keeps this fraction of a robot radius inside the body free space (round-off)
_INSET = 0.01


def check_depot(depot) -> tuple[float, float] | None:
    """Validate a depot point: None or a finite (x, y)."""
    if depot is None:
        return None
    try:
        x, y = depot
    except (TypeError, ValueError):
        raise ValueError(f"depot must be a point (x, y), got {depot!r}") from None
    return (check_number(x, "depot x", positive=False), check_number(y, "depot y", positive=False))


def default_depot(sim) -> tuple[float, float]:
    """The point of the robots' body free space nearest the area's lower-left corner (a hair inside it)."""
    body = sim.body_free_space
    inner = body.buffer(-_INSET * sim.robot_radius)
    target = inner if not inner.is_empty else body
    minx, miny = sim.area.bounds[:2]
    corner = Point(minx, miny)
    p = nearest_points(target, corner)[0]
    return (float(p.x), float(p.y))


def depot_starts(sim, depot=None) -> np.ndarray:
    """``n_robots`` start positions packed around ``depot`` (default :func:`default_depot`).

    Candidates are the centre, then hexagonal rings of 6, 12, 18, ... points at
    :data:`DEPOT_SPACING` robot radii (ring by ring, each ring counter-clockwise
    from the +x direction); the first ones inside the body free space (the part
    the depot lies in) are taken, so the packing is
    deterministic and no two bodies overlap.

    Raises
    ------
    ValueError
        If the depot is not in the body free space, or the robots do not fit around it
        (the message says how many did).
    """
    point = default_depot(sim) if depot is None else check_depot(depot)
    body = sim.body_free_space
    parts = list(getattr(body, "geoms", [body]))
    centre = Point(point)
    if not body.contains(centre):
        raise ValueError(
            f"the depot ({point[0]:g}, {point[1]:g}) is outside the robots' body free space (inside the area, a "
            f"robot radius {sim.robot_radius:g} from every wall): give a point where a robot fits, or no --depot"
        )
    part = next(g for g in parts if g.contains(centre))
    k = sim.n_robots
    s = DEPOT_SPACING * sim.robot_radius
    # no ring beyond the part's extent can hold a point of it
    minx, miny, maxx, maxy = part.bounds
    reach = math.hypot(maxx - minx, maxy - miny) + centre.distance(part)
    out: list[np.ndarray] = []
    ring = 0
    while len(out) < k and (ring - 1) * s <= reach:
        for p in _hex_ring(np.asarray(point, float), ring, s):
            if shapely.contains_xy(part, p[0], p[1]):
                out.append(p)
                if len(out) == k:
                    break
        ring += 1
    if len(out) < k:
        raise ValueError(
            f"the {k} robots do not fit around the depot ({point[0]:g}, {point[1]:g}): only {len(out)} places "
            f"{s:g} apart lie in the robots' body free space there; give another --depot or use fewer robots"
        )
    return np.asarray(out, float)


def packing_capacity(body_free_space, robot_radius: float) -> int:
    """How many robot bodies of ``robot_radius`` fit in ``body_free_space`` (where a centre may be) on a
    hexagonal lattice of spacing :data:`DEPOT_SPACING` robot radii: a count of places that certainly fit,
    for messages that say how many robots to ask for (the best of a few lattice offsets).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> packing_capacity(box(0, 0, 100, 10), 5.0)  # one row of centres 10.25 apart
    10
    """
    rr = check_number(robot_radius, "robot_radius", positive=True)
    if body_free_space.is_empty:
        return 0
    s = DEPOT_SPACING * rr
    minx, miny, maxx, maxy = body_free_space.bounds
    h = s * math.sqrt(3.0) / 2.0
    best = 0
    for ox, oy in ((0.0, 0.0), (0.5, 0.5), (0.25, 0.75), (0.75, 0.25)):
        ys = np.arange(miny + oy * h, maxy + 1e-9, h)
        pts = [(x, y) for n, y in enumerate(ys)
               for x in np.arange(minx + (ox + 0.5 * (n % 2)) * s, maxx + 1e-9, s)]
        if pts:
            xy = np.asarray(pts, float)
            best = max(best, int(shapely.contains_xy(body_free_space, xy[:, 0], xy[:, 1]).sum()))
    return best


def _hex_ring(c: np.ndarray, n: int, s: float) -> list[np.ndarray]:
    """The 6n points of the n-th ring of a hexagonal lattice of spacing s around c (the centre for n = 0)."""
    if n == 0:
        return [c.copy()]
    corners = [c + n * s * np.array([math.cos(j * math.pi / 3), math.sin(j * math.pi / 3)]) for j in range(7)]
    return [corners[j] + (corners[j + 1] - corners[j]) * (i / n) for j in range(6) for i in range(n)]


def planned_starts(sim) -> np.ndarray:
    """The starts of the paths of the contour-parallel plan for the env's map, team and radius (no starts).

    The plan is :func:`planners.plan_sweep` with the cost model the planned policy uses
    (:func:`baselines.planned.team_cost_model`) and a mixed team's speeds and radii as it
    plans them (:func:`baselines.planned.team_plan_options`), no other options; a robot left
    without a path keeps its current position. The starts are kept per process for each map,
    team, radius and cost model (every team of a comparison asks for the same ones).
    """
    from planners import plan_sweep

    from .planned import team_cost_model, team_plan_options

    cost, _ = team_cost_model(sim)
    team = team_plan_options(plan_sweep, sim)
    key = (sim.area.wkt, sim.n_robots, float(sim.sweep_radius), float(sim.robot_radius), repr(cost),
           repr(sorted(team.items())))
    if key not in _PLANNED:
        plan = plan_sweep(sim.area, sim.n_robots, sim.sweep_radius, cost_model=cost,
                          start_clearance=min(sim.robot_radius, 0.999 * sim.sweep_radius), **team)
        if len(_PLANNED) >= _CACHE_SIZE:
            _PLANNED.pop(next(iter(_PLANNED)))
        _PLANNED[key] = [None if path.is_empty else tuple(path.coords[0]) for path in plan.paths]
    current = np.asarray(sim.positions, float)
    return np.asarray([p if p is not None else current[i] for i, p in enumerate(_PLANNED[key])], float)


# planned_starts per (area, k, r, robot radius, cost model), oldest dropped first
_PLANNED: dict[tuple, list] = {}
_CACHE_SIZE = 16


def leave_depot(plan, robot_radius: float, body_free_space, *, budget: int = 12):
    """:func:`planners.depot.leave_depot` (the depot step lives in the planner; plan_sweep runs it itself).

    Examples
    --------
    >>> from shapely.geometry import LineString
    >>> from planners import Plan
    >>> plan = Plan.from_paths([LineString([(0, 0), (20, 0)])], 1.0)
    >>> leave_depot(plan, 1.0, None) is plan
    True
    """
    from planners.depot import leave_depot as planner_step

    return planner_step(plan, robot_radius, body_free_space, budget=budget)
