"""Tests of planners.visibility: shortest paths that never leave the free space."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, MultiPolygon, Point, Polygon, box

from areas import SMALL_MAPS, builtin_map, free_space
from planners.visibility import FreeSpaceRouter

R = 15.0


def _tol(free) -> float:
    minx, miny, maxx, maxy = free.bounds
    return 1e-6 * math.hypot(maxx - minx, maxy - miny)


def _margin(free) -> float:
    """The router's erosion margin: its paths may be this much longer per bend."""
    minx, miny, maxx, maxy = free.bounds
    return 1e-3 * math.hypot(maxx - minx, maxy - miny)


def _grown(free):
    return shapely.buffer(free, _tol(free), quad_segs=16)


def _points_in(free, n, seed):
    rng = np.random.default_rng(seed)
    minx, miny, maxx, maxy = free.bounds
    out = []
    while len(out) < n:
        p = rng.uniform([minx, miny], [maxx, maxy], (4 * n, 2))
        out.extend(p[shapely.covers(free, shapely.points(p))].tolist())
    return np.array(out[:n])


def _reference_distance(free, a, b) -> float:
    """True shortest path: visibility graph over every vertex of the free space (networkx)."""
    verts = shapely.get_coordinates(free)
    verts = np.unique(verts.round(12), axis=0)
    pts = np.vstack([a, b, verts])
    grown = _grown(free)
    shapely.prepare(grown)
    i, j = np.triu_indices(len(pts), 1)
    ok = shapely.covers(grown, shapely.linestrings(np.stack([pts[i], pts[j]], axis=1)))
    g = nx.Graph()
    g.add_nodes_from(range(len(pts)))
    for u, v in zip(i[ok], j[ok], strict=True):
        g.add_edge(int(u), int(v), weight=float(np.hypot(*(pts[u] - pts[v]))))
    return nx.shortest_path_length(g, 0, 1, weight="weight")


WALL = box(0, 0, 10, 10).difference(box(4, 2, 6, 10))  # a wall hanging from the top


class TestSmall:
    def test_around_a_wall_not_through_it(self):
        r = FreeSpaceRouter(WALL)
        line = r.path((2, 8), (8, 8))
        exact = 2 * math.hypot(2, 6) + 2
        assert exact - 1e-9 <= line.length <= exact + 2 * 4 * _margin(WALL)
        assert line.coords[0] == (2.0, 8.0) and line.coords[-1] == (8.0, 8.0)
        assert shapely.covers(_grown(WALL), line)
        assert not line.intersects(box(4.001, 2.001, 5.999, 10))  # the wall's inside
        assert r.distance((2, 8), (8, 8)) == pytest.approx(line.length, rel=1e-12)

    def test_straight_when_visible(self):
        r = FreeSpaceRouter(WALL)
        assert list(r.path((1, 1), (9, 1)).coords) == [(1.0, 1.0), (9.0, 1.0)]
        assert r.distance((1, 1), (9, 1)) == 8.0

    def test_same_point(self):
        r = FreeSpaceRouter(WALL)
        line = r.path((1, 1), (1, 1))
        assert line.length == 0.0 and r.distance((1, 1), (1, 1)) == 0.0

    def test_convex_part_routes_straight(self):
        r = FreeSpaceRouter(box(0, 0, 5, 5))
        assert len(r.nodes) == 4  # the corners, pulled in by the margin
        assert shapely.covers(box(0, 0, 5, 5), shapely.points(r.nodes)).all()
        assert r.distances([(0, 0)], [(5, 5), (3, 4)]).tolist() == [[math.hypot(5, 5), 5.0]]

    def test_hole_between_points(self):
        free = Polygon(box(0, 0, 20, 20).exterior.coords, holes=[box(5, 5, 15, 15).exterior.coords])
        r = FreeSpaceRouter(free)
        a, b = (2, 10), (18, 10)
        line = r.path(a, b)
        assert not line.intersects(box(5.01, 5.01, 14.99, 14.99))
        exact = 2 * math.hypot(3, 5) + 10
        assert exact - 1e-9 <= line.length <= exact + 2 * 4 * _margin(free)

    def test_snapping_within_tolerance(self):
        free = box(0, 0, 100, 100)
        r = FreeSpaceRouter(free, tolerance=0.01)
        line = r.path((-0.005, 50), (50, 50))
        assert line.coords[0] == (0.0, 50.0)
        assert r.part_of([(-0.005, 50)]).tolist() == [0]

    def test_far_outside_is_an_error_naming_the_point(self):
        r = FreeSpaceRouter(box(0, 0, 100, 100))
        with pytest.raises(ValueError, match=r"#1 \(150, 50\)"):
            r.distances([(50, 50), (150, 50)], [(10, 10)])
        with pytest.raises(ValueError, match="outside the free space"):
            r.path((50, 50), (-5, 50))
        assert r.part_of([(150, 50)]).tolist() == [-1]

    def test_parts(self):
        free = MultiPolygon([box(0, 0, 10, 10), box(20, 0, 50, 10)])
        r = FreeSpaceRouter(free)
        assert [p.area for p in r.parts] == [300.0, 100.0]  # largest first
        assert r.part_of([(25, 5), (5, 5), (15, 5)]).tolist() == [0, 1, -1]
        d = r.distances([(5, 5), (25, 5)], [(1, 1), (45, 5)])
        assert np.isinf(d[0, 1]) and np.isinf(d[1, 0])
        assert d[0, 0] == pytest.approx(math.hypot(4, 4)) and d[1, 1] == 20.0
        assert math.isinf(r.distance((5, 5), (25, 5)))
        with pytest.raises(ValueError, match="part 1.*part 0"):
            r.path((5, 5), (25, 5))

    def test_empty_queries(self):
        r = FreeSpaceRouter(WALL)
        assert r.distances(np.zeros((0, 2)), [(1, 1)]).shape == (0, 1)
        assert r.part_of(np.zeros((0, 2))).shape == (0,)

    @pytest.mark.parametrize(
        "free, exc, msg",
        [
            ("not a polygon", TypeError, "Polygon or MultiPolygon"),
            (LineString([(0, 0), (1, 1)]), TypeError, "Polygon or MultiPolygon"),
            (Polygon(), ValueError, "empty"),
            (Polygon([(0, 0), (2, 2), (2, 0), (0, 2)]), ValueError, "not a valid"),
        ],
    )
    def test_bad_free_space(self, free, exc, msg):
        with pytest.raises(exc, match=msg):
            FreeSpaceRouter(free)

    @pytest.mark.parametrize(
        "tol, exc",
        [(0.0, ValueError), (-1.0, ValueError), (math.nan, ValueError), ("1", TypeError),
         (True, TypeError)],
    )
    def test_bad_tolerance(self, tol, exc):
        with pytest.raises(exc, match="tolerance"):
            FreeSpaceRouter(WALL, tolerance=tol)

    @pytest.mark.parametrize("pts", [[(1, 2, 3)], [[np.nan, 1.0]], "xy"])
    def test_bad_points(self, pts):
        r = FreeSpaceRouter(WALL)
        with pytest.raises((ValueError, TypeError), match="points|shape|non-finite"):
            r.part_of(pts)

    def test_bad_single_point(self):
        r = FreeSpaceRouter(WALL)
        with pytest.raises(ValueError, match="a must be a point"):
            r.path((1, 2, 3), (1, 1))
        with pytest.raises(ValueError, match="non-finite"):
            r.distance((1, 1), (math.inf, 1))


@pytest.fixture(scope="module", params=[*SMALL_MAPS, "warehouse"])
def router_on_map(request):
    free = free_space(builtin_map(request.param), R)
    return request.param, free, FreeSpaceRouter(free)


class TestBuiltinMaps:
    def test_graph_lies_inside_the_free_space(self, router_on_map):
        _, free, r = router_on_map
        grown = _grown(free)
        assert shapely.covers(free, shapely.points(r.nodes)).all()
        g = r.graph
        assert g.number_of_nodes() == len(r.nodes) and g.number_of_edges() == r.n_edges
        lines = [LineString([g.nodes[u]["pos"], g.nodes[v]["pos"]]) for u, v in g.edges]
        assert shapely.covers(grown, np.array(lines, dtype=object)).all()

    def test_paths_stay_inside_and_match_distances(self, router_on_map):
        _, free, r = router_on_map
        pts = _points_in(free, 24, seed=1)
        a, b = pts[:12], pts[12:]
        d = r.distances(a, b)
        grown = _grown(free)
        for i in range(12):
            for j in (i, (i + 5) % 12):
                line = r.path(a[i], b[j])
                assert shapely.covers(grown, line), (i, j)
                assert np.allclose(line.coords[0], a[i]) and np.allclose(line.coords[-1], b[j])
                assert line.length == pytest.approx(d[i, j], rel=1e-9, abs=1e-9)
                assert d[i, j] >= np.hypot(*(a[i] - b[j])) - 1e-9
        assert np.isfinite(d).all()

    def test_distances_are_symmetric(self, router_on_map):
        _, free, r = router_on_map
        pts = _points_in(free, 15, seed=2)
        d = r.distances(pts, pts)
        assert np.allclose(d, d.T, rtol=1e-9, atol=1e-9)
        assert np.allclose(np.diag(d), 0.0)
        # the symmetric shortcut gives the same matrix as the general one
        assert np.allclose(d[:5], r.distances(pts[:5], pts), rtol=1e-12)

    def test_boundary_points_are_routed(self, router_on_map):
        _, free, r = router_on_map
        rings = [free.exterior, *free.interiors] if isinstance(free, Polygon) else []
        pts = np.vstack([
            shapely.get_coordinates(
                shapely.line_interpolate_point(ring, np.linspace(0, ring.length, 7))
            )
            for ring in rings
        ])[:40]
        d = r.distances(pts, pts)
        assert np.isfinite(d).all()
        grown = _grown(free)
        for i in range(0, len(pts) - 1, 3):
            assert shapely.covers(grown, r.path(pts[i], pts[-1 - i]))

    def test_deterministic(self, router_on_map):
        _, free, r = router_on_map
        r2 = FreeSpaceRouter(free)
        pts = _points_in(free, 10, seed=3)
        assert np.array_equal(r.distances(pts, pts), r2.distances(pts, pts))
        assert r.path(pts[0], pts[1]).equals_exact(r2.path(pts[0], pts[1]), 0.0)


@pytest.mark.parametrize("name", ["kurabayashi1996", "office", "cross"])
def test_near_true_shortest_paths(name):
    """Never shorter than the true shortest path, and within the erosion margin per bend of it."""
    free = free_space(builtin_map(name), R)
    r = FreeSpaceRouter(free)
    pts = _points_in(free, 8, seed=4)
    margin = _margin(free)
    for a, b in zip(pts[:4], pts[4:], strict=True):
        ref = _reference_distance(free, a, b)
        got = r.distance(a, b)
        bends = len(r.path(a, b).coords) - 2
        assert ref - 1e-6 <= got <= ref + 4 * margin * max(bends, 1)


@st.composite
def areas_with_holes(draw):
    w = draw(st.floats(60, 200))
    h = draw(st.floats(60, 200))
    holes = []
    for _ in range(draw(st.integers(0, 4))):
        x = draw(st.floats(0.1, 0.8)) * w
        y = draw(st.floats(0.1, 0.8)) * h
        hw = draw(st.floats(0.05, 0.25)) * w
        hh = draw(st.floats(0.05, 0.25)) * h
        if draw(st.booleans()):
            hole = box(x, y, min(x + hw, 0.95 * w), min(y + hh, 0.95 * h))
        else:
            hole = Polygon([(x, y), (min(x + hw, 0.95 * w), y), (x, min(y + hh, 0.95 * h))])
        if all(hole.distance(o) > 1.0 for o in holes):
            holes.append(hole)
    area = Polygon(box(0, 0, w, h).exterior.coords, holes=[o.exterior.coords for o in holes])
    radius = draw(st.floats(1.0, 8.0))
    return area, radius


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(areas_with_holes(), st.integers(0, 2**31 - 1))
def test_random_areas_paths_inside(case, seed):
    area, radius = case
    free = free_space(area, radius)
    if free.is_empty:
        return
    r = FreeSpaceRouter(free)
    pts = _points_in(free, 8, seed=seed)
    grown = _grown(free)
    d = r.distances(pts, pts)
    same = r.part_of(pts)[:, None] == r.part_of(pts)[None, :]
    assert np.isfinite(d[same]).all() and np.isinf(d[~same]).all()
    for i in range(4):
        if not same[i, 7 - i]:
            with pytest.raises(ValueError, match="no path"):
                r.path(pts[i], pts[7 - i])
            continue
        line = r.path(pts[i], pts[7 - i])
        assert shapely.covers(grown, line)
        assert line.length == pytest.approx(d[i, 7 - i], rel=1e-9, abs=1e-9)
        for hole in area.interiors:  # never through an obstacle
            inner = shapely.buffer(Polygon(hole), -radius / 2, quad_segs=16)
            assert not line.intersects(inner) or inner.is_empty


def test_point_exactly_on_a_node_and_on_the_boundary():
    free = free_space(builtin_map("kurabayashi1996"), R)
    r = FreeSpaceRouter(free)
    node = r.nodes[0]
    on_ring = shapely.get_coordinates(free.interiors[0].interpolate(10.0))[0]
    far = np.array([20.0, 20.0])
    for p in (node, on_ring):
        line = r.path(p, far)
        assert shapely.covers(_grown(free), line)
        assert line.length == pytest.approx(r.distance(p, far), rel=1e-9)
    assert r.part_of([Point(*node).coords[0]]).tolist() == [0]


def test_docstring_examples():
    import doctest

    import planners.visibility as mod

    assert doctest.testmod(mod).failed == 0


def test_point_in_a_slit_narrower_than_the_margin():
    # The grown obstacle leaves a slit 0.016 wide along the wall: the reduced
    # polygon closes it, so its points are routed by the finer router.
    area = shapely.from_wkt(
        "POLYGON ((110 0, 110 80, 0 80, 0 0, 110 0), "
        "(103.984375 40, 103.984375 50, 82.5 50, 82.5 40, 103.984375 40))"
    )
    free = free_space(area, 3.0)
    r = FreeSpaceRouter(free)
    a, b = (104.96000006148748, 37.16666666666667), (106.984375, 42.833333333333336)
    line = r.path(a, b)
    assert shapely.covers(_grown(free), line)
    assert line.length == pytest.approx(r.distance(a, b), rel=1e-9)
    d = r.distances([a, (50, 50)], [b, (5, 5)])
    assert np.isfinite(d).all() and d[0, 0] == pytest.approx(line.length, rel=1e-9)
    assert d[0, 0] >= math.dist(a, b)


def test_point_in_a_narrow_wedge():
    # An obstacle merging with the wall leaves a sharp wedge of free space.
    area = shapely.from_wkt(
        "POLYGON ((207 0, 207 214, 0 214, 0 0, 207 0), (150.3984375 43.46875, "
        "191.63671875 43.46875, 171.017578125 70.21875, 150.3984375 43.46875))"
    )
    free = free_space(area, 7.75)
    r = FreeSpaceRouter(free)
    a, b = (198.8825508973623, 46.214369250207604), (160.75481372060287, 35.71875)
    line = r.path(a, b)
    assert shapely.covers(_grown(free), line)
    assert line.length == pytest.approx(r.distance(a, b), rel=1e-9)
