"""Tests of planners.boustrophedon: the direction-parallel comparison planner."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box

from areas import SMALL_MAPS, builtin_map, coverable_region, free_space
from planners.boustrophedon import boustrophedon_cells, plan_boustrophedon, sweep_segments
from planners.plan import CostModel, Plan

R = 15.0


def _tol(geom) -> float:
    minx, miny, maxx, maxy = geom.bounds
    return 1e-6 * math.hypot(maxx - minx, maxy - miny)


def _coverage(area, plan: Plan, r: float) -> float:
    """Swept fraction of the coverable area, computed here from the paths alone."""
    cover = coverable_region(area, r)
    discs = [
        shapely.buffer(p if p.length > 0 else Point(p.coords[0]), r, quad_segs=16)
        for p in plan.paths
        if not p.is_empty
    ]
    swept = shapely.union_all(discs)
    return 1.0 - shapely.difference(cover, swept).area / cover.area


#: Repairs a random area may need, and why: GEOS sometimes returns an invalid buffer for a long path
#: that comes back within 2r of itself, without crossing itself (a robot's zigzag); the path is then
#: buffered in pieces. No other repair is expected anywhere here.
_GEOS_BUFFER_REPAIRS = {"buffer.pieces"}


def _check_plan(area, plan: Plan, k: int, r: float, *, starts=False, allow=frozenset()):
    assert set(plan.diagnostics["repairs"]) <= set(allow), plan.diagnostics["repairs"]
    free = free_space(area, r)
    grown = shapely.buffer(free, _tol(free), quad_segs=16)
    assert len(plan.paths) == k
    for p in plan.paths:
        assert isinstance(p, LineString)
        assert p.is_empty or shapely.covers(grown, p)
    # default cost model: C_i is the length driven (split into sweep + deadhead) plus the waits that keep
    # the bodies apart
    drive = [c - w for c, w in zip(plan.costs, plan.wait_times, strict=True)]
    rows = zip(plan.paths, drive, plan.sweep_lengths, plan.deadhead_lengths, strict=True)
    for p, c, a, b in rows:
        assert c == pytest.approx(p.length, rel=1e-9, abs=1e-9)
        assert a + b == pytest.approx(p.length, rel=1e-9, abs=1e-9)
        assert a >= 0 and b >= 0
    if not starts:
        assert max(drive) <= plan.tour_length / k * (1 + 1e-9) + 1e-9
    # every connection of the tour stays inside the free space too
    tour = plan.tour
    seg = np.stack([tour.coords[:-1], tour.coords[1:]], axis=1)
    assert shapely.covers(grown, shapely.linestrings(seg)).all()
    cov = _coverage(area, plan, r)
    assert cov >= 0.999
    # the plan's own figure agrees (up to buffer round-off of the unnormalised area)
    assert plan.diagnostics["coverage"] == pytest.approx(cov, abs=1e-4)
    return cov


# ---------------------------------------------------------------------------
# sweep lines and cells
# ---------------------------------------------------------------------------


class TestSweepLines:
    def test_rectangle_levels(self):
        levels = sweep_segments(box(0, 0, 100, 50), 10.0, 20.0, 0.0)
        # extent 50; the levels must cover 10..40 (the boundary pass takes r at each side)
        # with lines 2r wide: 2 levels, evenly spread
        assert [lv.shape for lv in levels] == [(1, 2, 2), (1, 2, 2)]
        assert [float(lv[0, 0, 1]) for lv in levels] == pytest.approx([17.5, 32.5])
        assert all(np.allclose(lv[0, :, 0], [0.0, 100.0]) for lv in levels)

    def test_spacing_is_never_above_the_limit(self):
        free = box(0, 0, 100, 237)
        for spacing in (20.0, 13.0, 7.5):
            ys = [float(lv[0, 0, 1]) for lv in sweep_segments(free, 10.0, spacing, 0.0)]
            gaps = np.diff(ys)
            assert (gaps <= spacing + 1e-9).all()
            assert ys[0] - 0 <= 10.0 + spacing / 2 + 1e-9
            assert 237 - ys[-1] <= 10.0 + spacing / 2 + 1e-9

    def test_rotated_direction(self):
        levels = sweep_segments(box(0, 0, 100, 50), 10.0, 20.0, 90.0)
        d = np.concatenate([lv[:, 1] - lv[:, 0] for lv in levels])
        assert np.allclose(d[:, 0], 0.0, atol=1e-9) and (d[:, 1] > 0).all()  # along +y
        assert len(levels) == math.ceil((100 - 20) / 20)

    def test_thin_free_space_has_no_levels(self):
        assert sweep_segments(box(0, 0, 100, 20), 10.0, 20.0, 0.0) == []

    def test_u_shape_cells(self):
        u = box(0, 0, 100, 100).difference(box(30, 45, 70, 200))
        levels = sweep_segments(u, 5.0, 10.0, 0.0)  # at y = 10, 20, ..., 90
        cells = boustrophedon_cells(levels, 0.0)
        assert sorted(len(c) for c in cells) == [4, 5, 5]
        assert sum(len(c) for c in cells) == sum(len(lv) for lv in levels)
        # the two arms are cells of their own, left and right of the gap
        arms = [c for c in cells if len(c) == 5]
        xs = sorted(float(c[:, :, 0].mean()) for c in arms)
        assert xs[0] < 30 < 70 < xs[1]


# ---------------------------------------------------------------------------
# plans on the built-in maps
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module", params=SMALL_MAPS)
def map_plan(request):
    area = builtin_map(request.param)
    return request.param, area, plan_boustrophedon(area, 5, R)


class TestBuiltinMaps:
    def test_plan_properties(self, map_plan):
        _, area, plan = map_plan
        _check_plan(area, plan, 5, R)

    def test_diagnostics(self, map_plan):
        _, area, plan = map_plan
        d = plan.diagnostics
        assert d["planner"] == "boustrophedon"
        assert set(d["angles_tried"]) >= {0.0, 45.0, 90.0, 135.0}
        assert plan.tour_length == pytest.approx(min(d["angles_tried"].values()))
        assert d["angles_tried"][round(d["angle"], 9)] == pytest.approx(plan.tour_length)
        cover = coverable_region(area, R).area
        assert d["area_bound_tour"] == pytest.approx((cover - math.pi * R * R) / (2 * R))
        assert d["area_bound_makespan"] == pytest.approx((cover - 5 * math.pi * R * R) / (10 * R))
        assert plan.makespan >= d["area_bound_makespan"]
        assert d["tour_over_bound"] == pytest.approx(plan.tour_length / d["area_bound_tour"])
        assert d["tour_over_bound"] > 1.0  # nothing beats the physical bound
        assert {"validate", "router", "tour", "split", "coverage", "total"} <= set(d["timings"])

    def test_json_round_trip(self, map_plan):
        _, _, plan = map_plan
        back = Plan.from_json(plan.to_json())
        assert back.costs == pytest.approx(plan.costs)
        assert back.tour_length == pytest.approx(plan.tour_length)


def test_deterministic():
    area = builtin_map("kurabayashi1996")
    a = plan_boustrophedon(area, 3, R)
    b = plan_boustrophedon(area, 3, R)
    assert all(p.equals_exact(q, 0.0) for p, q in zip(a.paths, b.paths, strict=True))
    assert a.costs == b.costs and np.array_equal(a.tour.coords, b.tour.coords)


def test_one_robot_drives_the_whole_tour():
    area = builtin_map("l_room")
    plan = plan_boustrophedon(area, 1, R, angle=0)
    # the tour begins and ends with sweeping, so nothing is trimmed
    assert plan.paths[0].length == pytest.approx(plan.tour_length, rel=1e-12)
    assert plan.makespan == pytest.approx(plan.tour_length, rel=1e-12)
    assert list(plan.diagnostics["angles_tried"]) == [0.0]


def test_many_robots_some_idle_still_cover():
    area = box(0, 0, 60, 60)
    plan = plan_boustrophedon(area, 12, 10.0)
    _check_plan(area, plan, 12, 10.0)


def test_tour_flags():
    area = builtin_map("cross")
    plan = plan_boustrophedon(area, 2, R, angle=0)
    tour = plan.tour
    free = free_space(area, R)
    # sweeping: lines and the boundary pass; the rings' total length is swept
    rings = free.exterior.length + sum(i.length for i in free.interiors)
    levels = sweep_segments(free, R, 2 * R, 0.0)
    lines = sum(float(np.hypot(*(s[:, 1] - s[:, 0]).T).sum()) for s in levels)
    assert tour.sweep_length == pytest.approx(rings + lines, rel=1e-9)
    assert (tour.edge_ids[~tour.sweeping] == -1).all()
    assert (tour.edge_ids[tour.sweeping] >= 0).all()


def test_no_connection_crosses_an_obstacle():
    # A long obstacle splits the room into cells left and right of it: moves
    # between them must go around its ends, never through it.
    wall = box(95, 30, 105, 270)
    area = Polygon(box(0, 0, 200, 300).exterior.coords, holes=[wall.exterior.coords])
    r = 10.0
    plan = plan_boustrophedon(area, 3, r, angle=0)
    assert plan.diagnostics["n_cells"] == 2  # every level is cut by the wall
    tour = plan.tour
    blocked = shapely.buffer(wall, r - 1e-3, quad_segs=16)  # where the centre may not go
    moves = [
        LineString(tour.coords[i : i + 2])
        for i in np.flatnonzero(~tour.sweeping)
        if tour.segment_lengths[i] > 0
    ]
    assert moves
    assert not any(m.intersects(blocked) for m in moves)
    assert not any(p.intersects(blocked) for p in plan.paths)
    # the tour does cross from one side of the wall to the other, around an end
    x = tour.coords[:, 0]
    assert (x < 85).any() and (x > 115).any()
    _check_plan(area, plan, 3, r)


def test_spacing_option():
    area = builtin_map("l_room")
    wide = plan_boustrophedon(area, 2, R, angle=0)
    narrow = plan_boustrophedon(area, 2, R, angle=0, spacing=R)
    assert narrow.diagnostics["n_levels"] > wide.diagnostics["n_levels"]
    assert narrow.diagnostics["spacing"] == R
    _check_plan(area, narrow, 2, R)


def test_starts():
    area = builtin_map("kurabayashi1996")
    starts = [(20.0, 20.0), (180.0, 20.0), (20.0, 180.0)]
    plan = plan_boustrophedon(area, 3, R, starts=starts)
    _check_plan(area, plan, 3, R, starts=True)
    for p, s in zip(plan.paths, starts, strict=True):
        if not p.is_empty:
            assert p.coords[0] == pytest.approx(s)
    assert plan.starts == [tuple(s) for s in starts]


def test_starts_behind_an_obstacle_route_around_it():
    wall = box(95, 0, 105, 250)
    area = Polygon(box(0, 0, 200, 300).exterior.coords).difference(wall)
    r = 10.0
    plan = plan_boustrophedon(area, 2, r, angle=90, starts=[(30.0, 30.0), (170.0, 30.0)])
    blocked = shapely.buffer(wall, r - 1e-3, quad_segs=16)
    assert not any(p.intersects(blocked) for p in plan.paths)
    _check_plan(area, plan, 2, r, starts=True)


@pytest.mark.parametrize("how", ["cost_model", "speed"])
def test_time_cost_model(how):
    area = builtin_map("cross")
    cm = CostModel.time(speed=2.0, turn_rate=math.pi / 12)
    opts = {"cost_model": cm} if how == "cost_model" else {"speed": 2.0, "turn_rate": math.pi / 12}
    plan = plan_boustrophedon(area, 3, R, angle=0, **opts)
    assert plan.cost_model == cm
    for p, a, b, t, c in zip(plan.paths, plan.sweep_lengths, plan.deadhead_lengths, plan.turning,
                             plan.costs, strict=True):
        assert a + b == pytest.approx(p.length, rel=1e-9)
        assert c == pytest.approx(0.5 * (a + b) + t / (math.pi / 12), rel=1e-9)
    assert _coverage(area, plan, R) >= 0.999


# ---------------------------------------------------------------------------
# errors
# ---------------------------------------------------------------------------


def test_disconnected_free_space_names_the_parts():
    # two rooms joined by a passage 10 wide: too narrow for a disc of radius 10
    area = box(0, 0, 100, 100).union(box(100, 45, 120, 55)).union(box(120, 0, 220, 100))
    msg = r"2 separate parts.*part 0: area .*point.*part 1.*plan_sweep"
    with pytest.raises(ValueError, match=msg):
        plan_boustrophedon(area, 2, 10.0)


@pytest.mark.parametrize(
    "kwargs, exc, msg",
    [
        ({"spacing": 31.0}, ValueError, "spacing must be > 0 and <= 2"),
        ({"spacing": 0.0}, ValueError, "spacing"),
        ({"spacing": "2"}, TypeError, "spacing"),
        ({"angle": math.nan}, ValueError, r"angle \(degrees.*\) must be a finite number"),
        ({"angle": "north"}, TypeError, "angle"),
        ({"cost_model": {"alpha": 1}}, TypeError, "CostModel"),
        ({"cost_model": CostModel(), "speed": 1.0}, ValueError, "not both"),
        ({"turn_rate": 1.0}, ValueError, "turn_rate needs speed"),
        ({"speed": -1.0}, ValueError, "speed"),
        ({"starts": [(20, 20)]}, ValueError, r"shape \(2, 2\)"),
        ({"starts": [(20, 20), (-5, 5)]}, ValueError, r"robot_1 at \(-5, 5\)"),
        ({"starts": [(20, 20), (math.nan, 5)]}, ValueError, "NaN or infinite"),
    ],
)
def test_bad_options(kwargs, exc, msg):
    with pytest.raises(exc, match=msg):
        plan_boustrophedon(builtin_map("kurabayashi1996"), 2, R, **kwargs)


@pytest.mark.parametrize(
    "area, k, r, exc, msg",
    [
        (box(0, 0, 10, 10), 0, 1.0, ValueError, "n_robots"),
        (box(0, 0, 10, 10), 2, -1.0, ValueError, "radius"),
        (box(0, 0, 10, 10), 2, 6.0, ValueError, "fits nowhere"),
        (Polygon([(0, 0), (2, 2), (2, 0), (0, 2)]), 2, 0.1, ValueError, "not a valid polygon"),
        ("kurabayashi1996", 2, 1.0, TypeError, "Polygon"),
    ],
)
def test_bad_input(area, k, r, exc, msg):
    with pytest.raises(exc, match=msg):
        plan_boustrophedon(area, k, r)


# ---------------------------------------------------------------------------
# random areas with holes
# ---------------------------------------------------------------------------


@st.composite
def areas_with_holes(draw):
    w = draw(st.floats(80, 220))
    h = draw(st.floats(80, 220))
    holes = []
    for _ in range(draw(st.integers(0, 3))):
        x = draw(st.floats(0.1, 0.75)) * w
        y = draw(st.floats(0.1, 0.75)) * h
        hw = draw(st.floats(0.05, 0.2)) * w
        hh = draw(st.floats(0.05, 0.2)) * h
        if draw(st.booleans()):
            hole = box(x, y, x + hw, y + hh)
        else:
            hole = Polygon([(x, y), (x + hw, y), (x + hw / 2, y + hh)])
        if all(hole.distance(o) > 1.0 for o in holes):
            holes.append(hole)
    area = Polygon(box(0, 0, w, h).exterior.coords, holes=[o.exterior.coords for o in holes])
    radius = draw(st.floats(3.0, 10.0))
    k = draw(st.integers(1, 4))
    angle = draw(st.one_of(st.none(), st.floats(0, 180)))
    return area, radius, k, angle


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(areas_with_holes())
def test_random_areas(case):
    area, r, k, angle = case
    free = free_space(area, r)
    if len(getattr(free, "geoms", [free])) > 1:
        with pytest.raises(ValueError, match="separate parts"):
            plan_boustrophedon(area, k, r, angle=angle)
        return
    plan = plan_boustrophedon(area, k, r, angle=angle)
    _check_plan(area, plan, k, r, allow=_GEOS_BUFFER_REPAIRS)


def test_corridor_without_levels_is_swept_by_the_boundary_pass():
    area = box(0, 0, 200, 25)  # free space 180 x 5: no room for a level
    plan = plan_boustrophedon(area, 2, 10.0)
    assert plan.diagnostics["n_levels"] == 0 and plan.diagnostics["n_cells"] == 0
    _check_plan(area, plan, 2, 10.0)


@pytest.mark.slow
def test_warehouse():
    area = builtin_map("warehouse")
    plan = plan_boustrophedon(area, 5, R, angle=90)
    _check_plan(area, plan, 5, R)
    assert plan.diagnostics["n_cells"] > 30


def test_docstring_examples():
    import doctest

    import planners.boustrophedon as mod

    assert doctest.testmod(mod).failed == 0
