"""Plans between the map frame and the planner's local frame (see :mod:`areas.frame`).

:func:`planners.plan_sweep`, :func:`planners.plan_boustrophedon` and
:func:`planners.replan` plan a map far from the origin in its local frame and hand
back a plan in map coordinates: its paths, tours, starts, area and graph shifted
back, its lengths, costs and diagnostics unchanged (a translation keeps them), and
its router wrapped so that it too takes and gives map coordinates
(:class:`ShiftedRouter`, whose ``local`` router a re-plan uses as it is).

Examples
--------
>>> from shapely.geometry import LineString
>>> from areas.frame import LocalFrame
>>> from planners.plan import Plan
>>> plan = Plan.from_paths([LineString([(0, 0), (3, 4)])], radius=1.0)
>>> far = plan_to_map(plan, LocalFrame((500000.0, 4000000.0)))
>>> far.paths[0].coords[1], far.costs
((500003.0, 4000004.0), [5.0])
"""

from __future__ import annotations

import dataclasses

import networkx as nx
import numpy as np
from shapely.geometry import LineString

from areas.frame import LocalFrame

from .plan import Plan, Tour

__all__ = ["ShiftedRouter", "enter_in_map_terms", "plan_to_local", "plan_to_map"]


class ShiftedRouter:
    """A :class:`planners.visibility.FreeSpaceRouter` built in a local frame, queried in map coordinates.

    Attributes
    ----------
    local : FreeSpaceRouter
        The router itself, in the local frame.
    frame : LocalFrame
    """

    def __init__(self, local, frame: LocalFrame):
        self.local, self.frame = local, frame

    @property
    def parts(self) -> list:
        return [self.frame.to_map(p) for p in self.local.parts]

    @property
    def nodes(self) -> np.ndarray:
        return self.frame.points_to_map(self.local.nodes)

    @property
    def size(self) -> float:
        return self.local.size

    @property
    def tolerance(self) -> float:
        return self.local.tolerance

    def part_of(self, points) -> np.ndarray:
        return self.local.part_of(self.frame.points_to_local(points))

    def path(self, a, b) -> LineString:
        return self.frame.to_map(self.local.path(self.frame.points_to_local(a), self.frame.points_to_local(b)))

    def distance(self, a, b) -> float:
        return self.local.distance(self.frame.points_to_local(a), self.frame.points_to_local(b))

    def distances(self, sources, targets) -> np.ndarray:
        return self.local.distances(self.frame.points_to_local(sources), self.frame.points_to_local(targets))

    def approach(self, starts):
        """As :meth:`FreeSpaceRouter.approach`, with starts and points in map coordinates."""
        st = np.asarray(starts, dtype=float).reshape(-1, 2)

        def approach(points):
            pts = np.asarray(points, dtype=float).reshape(-1, 2)
            return self.distances(st, pts), lambda i, j: self.path(st[i], pts[j])

        return approach


def _shift_points(frame: LocalFrame, coords, sign: float) -> np.ndarray:
    return frame.points_to_map(coords) if sign > 0 else frame.points_to_local(coords)


def _shift_graph(g, frame: LocalFrame, sign: float):
    """A copy of a path graph with its vertices' ``xy`` and its edges' ``coords`` shifted."""
    if g is None or isinstance(g, list):
        return None if g is None else [_shift_graph(h, frame, sign) for h in g]
    h = g.copy()
    for _, data in h.nodes(data=True):
        if "xy" in data:
            data["xy"] = _shift_points(frame, data["xy"], sign)
    edges = h.edges(keys=True, data=True) if isinstance(h, nx.MultiGraph) else h.edges(data=True)
    for *_, data in edges:
        if "coords" in data:
            data["coords"] = _shift_points(frame, data["coords"], sign)
    return h


def _shift_plan(plan: Plan, frame: LocalFrame, sign: float, router) -> Plan:
    shift = frame.to_map if sign > 0 else frame.to_local
    return dataclasses.replace(
        plan,
        paths=[p if p.is_empty else shift(p) for p in plan.paths],
        tours=tuple(Tour(_shift_points(frame, t.coords, sign), t.sweeping, t.edge_ids) for t in plan.tours),
        starts=None if plan.starts is None else [tuple(map(float, s))
                                                 for s in _shift_points(frame, plan.starts, sign)],
        graph=_shift_graph(plan.graph, frame, sign),
        area=None if plan.area is None else shift(plan.area),
        router=router,
    )


def plan_to_map(plan: Plan, frame: LocalFrame) -> Plan:
    """A plan made in ``frame`` in map coordinates (the very plan for the identity frame).

    Its router becomes a :class:`ShiftedRouter` over the local one.
    """
    if frame.is_identity:
        return plan
    router = None if plan.router is None else ShiftedRouter(plan.router, frame)
    return _shift_plan(plan, frame, 1.0, router)


def plan_to_local(plan: Plan, frame: LocalFrame) -> Plan:
    """A plan in map coordinates moved into ``frame`` (the very plan for the identity frame).

    Its router is the local router of a :class:`ShiftedRouter` of the same frame, else None
    (a re-plan then builds one in the local frame).
    """
    if frame.is_identity:
        return plan
    r = plan.router
    router = r.local if isinstance(r, ShiftedRouter) and r.frame == frame else None
    return _shift_plan(plan, frame, -1.0, router)


def enter_in_map_terms(area, radius: float, starts, router, frame: LocalFrame, **options):
    """:func:`planners.starts.enter_free_space` in the local ``frame``; a refusal is told in map coordinates.

    The check runs on the local ``area``, ``starts`` and ``router``; when it refuses the starts, it is
    run once more in map coordinates (a :class:`ShiftedRouter`), so that the message names the robots'
    positions as the caller gave them.
    """
    from .starts import enter_free_space

    try:
        return enter_free_space(area, radius, starts, router, **options)
    except ValueError as exc:
        if frame.is_identity:
            raise
        try:
            enter_free_space(frame.to_map(area), radius, frame.points_to_map(starts), ShiftedRouter(router, frame),
                             **options)
        except ValueError as again:
            raise again from None
        raise exc from None
