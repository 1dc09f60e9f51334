"""Tests of planners.sightlines: the table of visibility from fixed nodes gives GEOS's answers exactly."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon, box

from areas import builtin_map, free_space, map_names
from planners.sightlines import NodeSightlines
from planners.visibility import FreeSpaceRouter, _visible


def _geos(blocked, pts, ip, nodes, iv) -> np.ndarray:
    """The per-segment answer: one LineString per segment, tested against the prepared obstacles."""
    return _visible(blocked, pts[ip], nodes[iv])


def _queries(router: FreeSpaceRouter, pi: int, n: int, seed: int) -> np.ndarray:
    """Query points as the router meets them, and harder ones: random points inside the part, points on
    its boundary (the outermost contour, cut from it), the ring vertices of the free space and of the
    reduced polygon (collinear with their edges), and the nodes themselves."""
    rng = np.random.default_rng(seed)
    part = router.parts[pi]
    minx, miny, maxx, maxy = part.bounds
    p = rng.uniform([minx, miny], [maxx, maxy], (4 * n, 2))
    inside = p[shapely.covers(part, shapely.points(p))][:n]
    ring = shapely.get_coordinates(shapely.line_interpolate_point(part.exterior, rng.uniform(0, 1, n),
                                                                  normalized=True))
    return np.vstack([inside, ring, shapely.get_coordinates(part)[::3],
                      shapely.get_coordinates(router._reduced[pi])[::2], router.nodes[router._part_nodes[pi]]])


def _check(router: FreeSpaceRouter, pi: int, pts: np.ndarray) -> int:
    nodes = router.nodes[router._part_nodes[pi]]
    table = NodeSightlines(router._blocked[pi], nodes)
    ip, iv = np.divmod(np.arange(len(pts) * len(nodes)), len(nodes))
    far = np.hypot(*(pts[ip] - nodes[iv]).T) > 1e-12 * router.size  # zero-length segments: the caller's
    ip, iv = ip[far], iv[far]
    got = table.clear(pts, ip, iv)
    want = _geos(router._blocked[pi], pts, ip, nodes, iv)
    bad = np.flatnonzero(got != want)
    assert not len(bad), f"{len(bad)} segments differ, first {pts[ip[bad[0]]]} -> {nodes[iv[bad[0]]]}"
    return int(want.sum())


@pytest.mark.parametrize("name", map_names())
def test_every_builtin_map_as_geos(name):
    router = FreeSpaceRouter(free_space(builtin_map(name), 15.0))
    for pi in range(len(router.parts)):
        seen = _check(router, pi, _queries(router, pi, 60 if len(router.nodes) < 300 else 15, seed=pi))
        assert seen > 0  # some segments are clear (the test is not of blocked segments only)


@pytest.mark.parametrize("radius", [5.0, 30.0])
def test_office_other_radii_as_geos(radius):
    router = FreeSpaceRouter(free_space(builtin_map("office"), radius))
    for pi in range(len(router.parts)):
        _check(router, pi, _queries(router, pi, 40, seed=7))


@st.composite
def free_spaces(draw):
    """A rectangle (maybe notched) with up to four obstacles (boxes, discs, triangles, thin walls)."""
    w, h = draw(st.floats(60, 200)), draw(st.floats(60, 200))
    holes = []
    for _ in range(draw(st.integers(0, 4))):
        cx, cy = draw(st.floats(0.15 * w, 0.85 * w)), draw(st.floats(0.15 * h, 0.85 * h))
        s = draw(st.floats(2, 20))
        kind = draw(st.sampled_from(["box", "disc", "tri", "wall"]))
        if kind == "box":
            holes.append(box(cx - s, cy - s / 2, cx + s, cy + s / 2))
        elif kind == "disc":
            holes.append(Point(cx, cy).buffer(s, quad_segs=draw(st.integers(2, 8))))
        elif kind == "tri":
            holes.append(Polygon([(cx - s, cy - s), (cx + s, cy - s), (cx, cy + s)]))
        else:
            holes.append(box(cx - 0.2, cy - 3 * s, cx + 0.2, cy + 3 * s))
    outer = box(0, 0, w, h)
    if draw(st.booleans()):
        outer = outer.difference(box(0.6 * w, 0.6 * h, w + 1, h + 1))
    area = outer.difference(shapely.union_all(holes)) if holes else outer
    return area, draw(st.sampled_from([1.0, 3.0, 6.0])), draw(st.integers(0, 2**31 - 1))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(free_spaces())
def test_random_free_spaces_as_geos(case):
    area, r, seed = case
    free = free_space(area, r)
    if free.is_empty or free.area <= 0:
        return
    router = FreeSpaceRouter(free)
    for pi in range(len(router.parts)):
        _check(router, pi, _queries(router, pi, 25, seed))


def test_touching_and_collinear_segments_go_to_geos():
    # a segment along an obstacle's side, one through its corner, one ending on it: GEOS decides them
    blocked = box(-10, -10, 20, 20).difference(box(0, 0, 10, 10)).union(box(4, 4, 6, 6))
    nodes = np.array([[2.0, 4.0], [2.0, 2.0], [1.0, 1.0]])
    pts = np.array([[8.0, 4.0], [8.0, 8.0], [4.0, 5.0], [9.0, 1.0]])
    ip, iv = np.divmod(np.arange(len(pts) * len(nodes)), len(nodes))
    got = NodeSightlines(blocked, nodes).clear(pts, ip, iv)
    assert got.tolist() == _geos(blocked, pts, ip, nodes, iv).tolist()
    assert not got[0] and not got[4] and not got[6]  # along y = 4, through (4, 4), ending on x = 4


def test_router_distances_unchanged_by_the_table(monkeypatch):
    """The router's distances with the table equal those with a GEOS test per segment, bit for bit."""
    free = free_space(builtin_map("office"), 15.0)
    rng = np.random.default_rng(3)
    minx, miny, maxx, maxy = free.bounds
    p = rng.uniform([minx, miny], [maxx, maxy], (400, 2))
    pts = p[shapely.covers(free, shapely.points(p))][:80]
    fast = FreeSpaceRouter(free).distances(pts[:6], pts)

    class _PerSegment:
        def __init__(self, blocked, nodes):
            self.blocked, self.nodes = blocked, nodes

        def clear(self, q, ip, iv):
            return _geos(self.blocked, q, ip, self.nodes, iv)

    monkeypatch.setattr("planners.visibility.NodeSightlines", _PerSegment)
    slow = FreeSpaceRouter(free).distances(pts[:6], pts)
    assert np.array_equal(fast, slow)
