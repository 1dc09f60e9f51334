"""Start positions anywhere a robot's body fits: the way from a start into the sweep disc's free space.

The planners sweep with a disc of radius r whose centre keeps to the free space
``area.buffer(-r)``; a robot's body is smaller (the environment places a robot
wherever its body, radius 0.6 r by default plus a thin wall margin, fits), so a
robot may stand closer than r to a wall. Such a start is accepted when:

- it lies inside the work area (not outside it, not in a hole), and
- it is at least ``clearance`` from every wall and obstacle (``clearance = 0``:
  anywhere strictly inside the area; the natural value is the body's radius).

Its path then begins with its *entry*: the shortest way from the start into the
free space, inside the body's free space ``area.buffer(-clearance)`` (never through an obstacle):
straight to the nearest point of the free space when that segment stays in the
body's free space, else a shortest path there (routed to points of the free
space's boundary, with the last leg straightened onto the nearest point). The
robot then serves the free-space part it enters. A start already in the free
space has no entry, and its plan is exactly what it was before.

Examples
--------
>>> import numpy as np
>>> from shapely.geometry import box
>>> from areas import free_space
>>> from planners.visibility import FreeSpaceRouter
>>> area = box(0, 0, 100, 60)
>>> router = FreeSpaceRouter(free_space(area, 10.0))
>>> e = enter_free_space(area, 10.0, [(50, 30), (50, 3)], router)
>>> e.lengths.tolist(), e.points[1].tolist()  # the second start is 3 from the wall: 7 to the free space
([0.0, 7.0], [50.0, 10.0])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString

from areas import free_space
from areas.checks import check_number

from .visibility import FreeSpaceRouter

__all__ = ["BODY_FACTOR", "Entries", "body_radius", "check_clearance", "enter_free_space"]

#: The environment's default body radius as a fraction of the sweep radius (``sweep_env``'s
#: ``robot_radius`` default, ``0.6 * sweep_radius``): the body a plan keeps apart when told none.
BODY_FACTOR = 0.6

#: Spacing of the free-space boundary points a routed entry may end at, as a fraction of r
#: (the last leg is then straightened onto the nearest point of the free space).
_ENTRY_SAMPLING = 0.25


def body_radius(robot_radius, clearance: float, radius: float) -> float:
    """The body radius a planner keeps apart (:func:`planners.conflicts.resolve_conflicts`): ``robot_radius``
    if given, else the checked ``clearance`` if it is > 0 (the body's own radius, by its meaning), else
    :data:`BODY_FACTOR` times the (smallest) sweep radius, the environment's default body.

    Examples
    --------
    >>> body_radius(None, 0.0, 15.0), body_radius(None, 8.0, 15.0), body_radius(4, 8.0, 15.0)
    (9.0, 8.0, 4.0)
    """
    if robot_radius is not None:
        return check_number(robot_radius, "robot_radius", minimum=0.0)
    return float(clearance) if clearance > 0 else BODY_FACTOR * float(radius)


def check_clearance(start_clearance, radius: float) -> float:
    """Validate ``start_clearance``: a number in [0, radius)."""
    c = check_number(start_clearance, "start_clearance", minimum=0.0)
    if c >= radius:
        raise ValueError(
            f"start_clearance must be below the radius {radius:g} (a body at least r from every wall "
            f"stands in the free space already), got {c:g}"
        )
    return c


@dataclass(frozen=True)
class Entries:
    """Where each robot enters the free space from its start.

    Attributes
    ----------
    starts : ndarray, shape (k, 2)
        The start positions.
    points : ndarray, shape (k, 2)
        Where each robot enters the free space (its start when it is inside).
    lengths : ndarray, shape (k,)
        Length of each entry (0 for a start inside the free space).
    paths : tuple of LineString or None
        Each entry, from the start to its point (None for a start inside).
    part_of : ndarray of int, shape (k,)
        The free-space part (index into the router's parts) each robot enters.
    """

    starts: np.ndarray
    points: np.ndarray
    lengths: np.ndarray
    paths: tuple
    part_of: np.ndarray

    def approach(self, router, members):
        """Travel from the starts of robots ``members`` to tour points, in the form ``split_tour`` takes.

        The entry, then the router's shortest path in the free space; for a start inside the
        free space exactly what ``router.approach`` gives.
        """
        idx = np.asarray(members, dtype=int).reshape(-1)
        src = self.points[idx]
        head = self.lengths[idx]
        has_head = bool(head.any())

        def approach(points):
            pts = np.asarray(points, dtype=float).reshape(-1, 2)
            d = router.distances(src, pts)
            if has_head:
                d = d + head[:, None]

            def path(i, j):
                line = router.path(src[i], pts[j])
                entry = self.paths[idx[i]]
                if entry is None:
                    return line
                return LineString(np.vstack([np.asarray(entry.coords), np.asarray(line.coords)[1:]]))

            return d, path

        return approach


def _names(bad, pts, names, extra=None) -> str:
    # 10 significant digits: a position in UTM coordinates (4000012.5) is still told to the centimetre
    return ", ".join(f"robot_{names[i]} at ({pts[i, 0]:.10g}, {pts[i, 1]:.10g})" + ("" if extra is None else extra[i])
                     for i in bad[:5]) + (f" and {len(bad) - 5} more" if len(bad) > 5 else "")


def _check_body_fits(area, pts: np.ndarray, idx: np.ndarray, clearance: float, names) -> None:
    """Every start of ``idx`` inside the area and at least ``clearance`` from its walls."""
    geoms = shapely.points(pts[idx])
    outside = idx[~shapely.contains_properly(area, geoms)]
    if len(outside):
        raise ValueError(
            f"start positions outside the work area or inside an obstacle: {_names(outside, pts, names)}; "
            "place every robot inside the area"
        )
    wall = dict(zip(idx.tolist(), shapely.distance(area.boundary, geoms).tolist(), strict=True))
    tight = [i for i in idx.tolist() if wall[i] < clearance * (1 - 1e-9)]
    if len(tight):
        shown = _names(tight, pts, names, {i: f" is {wall[i]:.4g}" for i in tight})
        raise ValueError(
            f"start positions closer to a wall than start_clearance = {clearance:g} (the robot's body does not "
            f"fit there): {shown} from the nearest wall; move them or lower start_clearance"
        )


def _straight_ok(grown_body, a: np.ndarray, b: np.ndarray) -> bool:
    return bool(shapely.covers(grown_body, LineString([a, b]))) if not np.array_equal(a, b) else True


def _routed_entry(p: np.ndarray, body_router: FreeSpaceRouter, grown_body, free, radius: float):
    """Shortest way from ``p`` to the free space inside the body's free space, or None if there is none."""
    ring_pts = shapely.get_coordinates(shapely.segmentize(free.boundary, _ENTRY_SAMPLING * radius))
    if not len(ring_pts):
        return None
    d = body_router.distances(p[None, :], ring_pts)[0]
    j = int(np.argmin(d))
    if not np.isfinite(d[j]):
        return None
    coords = np.asarray(body_router.path(p, ring_pts[j]).coords)
    # straighten the last leg onto the nearest point of the free space from the last bend
    bend = coords[-2]
    near = shapely.get_coordinates(shapely.shortest_line(free, shapely.points(bend)))[0]
    if np.hypot(*(near - bend)) < np.hypot(*(coords[-1] - bend)) and _straight_ok(grown_body, bend, near):
        coords = np.vstack([coords[:-1], near])
    return LineString(coords)


def enter_free_space(area, radius: float, starts, router, *, clearance: float = 0.0, robots=None) -> Entries:
    """Entries into the free space of ``router`` for robots starting at ``starts``.

    Parameters
    ----------
    area : Polygon
        The work area (validated).
    radius : float
        The sweep radius r; ``router`` routes in ``free_space(area, r)``.
    starts : ndarray, shape (k, 2)
        Finite start positions (see :func:`planners.inputs.check_starts`).
    router : FreeSpaceRouter
        The free space's router (its ``part_of`` says which starts are inside).
    clearance : float
        The least distance from a start to any wall, in [0, r) (see the module's rule).
    robots : sequence of int, optional
        The robots' indices used in messages (default 0 .. k-1).

    Returns
    -------
    Entries

    Raises
    ------
    ValueError
        Naming the robots: a start outside the area or in an obstacle, closer than
        ``clearance`` to a wall, or in a region of the body's free space that reaches no
        part of the free space (every way out is a passage the disc does not fit through).
    """
    pts = np.asarray(starts, dtype=float).reshape(-1, 2)
    names = np.arange(len(pts)) if robots is None else np.asarray(robots, dtype=int)
    part_of = np.asarray(router.part_of(pts), dtype=np.int64)
    points, lengths, paths = pts.copy(), np.zeros(len(pts)), [None] * len(pts)
    out = np.flatnonzero(part_of < 0)
    if not len(out):
        return Entries(pts, points, lengths, tuple(paths), part_of)
    _check_body_fits(area, pts, out, clearance, names)
    free = shapely.union_all(router.parts)
    body = area if clearance <= 0 else free_space(area, clearance)
    tol = 1e-9 * max(radius, 1.0) + 1e-6 * float(np.hypot(*np.subtract(*np.reshape(area.bounds, (2, 2)))))
    grown_body = shapely.buffer(body, tol, join_style="mitre")
    shapely.prepare(grown_body)
    body_router = None
    stuck = []
    for i in out:
        p = pts[i]
        near = shapely.get_coordinates(shapely.shortest_line(free, shapely.points(p)))[0]
        if _straight_ok(grown_body, p, near):
            line = LineString([p, near])
        else:
            if body_router is None:
                body_router = FreeSpaceRouter(body, tolerance=tol)
            line = _routed_entry(p, body_router, grown_body, free, radius)
            if line is None:
                stuck.append(i)
                continue
        paths[i] = line
        points[i] = np.asarray(line.coords)[-1]
        lengths[i] = float(line.length)
        part_of[i] = int(router.part_of(points[i][None, :])[0])
    if stuck:
        shown = _names(stuck, pts, names)
        raise ValueError(
            f"{shown}: the region its body fits in (at least start_clearance = {clearance:g} from the walls) "
            f"reaches no part of the free space of a disc of radius {radius:g} (it is walled off, or every way out "
            "is a passage at most 2r wide): move the robot or use a smaller radius"
        )
    lost = [i for i in out if part_of[i] < 0]
    if lost:  # pragma: no cover - an entry ends on the free space by construction
        raise ValueError(f"entries of robots {[int(names[i]) for i in lost]} end outside the free space")
    return Entries(pts, points, lengths, tuple(paths), part_of)

