"""plan_sweep: containment, coverage, costs, bounds, errors, parts, starts, time cost, JSON."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box

from areas import SMALL_MAPS, area_bound, builtin_map, coverable_region, free_space, map_names, validate_area
from planners import CostModel, Plan, plan_boustrophedon, plan_sweep
from planners.visibility import FreeSpaceRouter
from tests.shared_plans import builtin_plan as _builtin_plan

TOL = 1e-6


def _check_plan(plan: Plan, area: Polygon, k: int, r: float, *, starts=None, repairs=None):
    assert len(plan.paths) == k
    # no geometry fallback changed the result, unless the caller names the one expected
    assert plan.diagnostics["repairs"] == (repairs or {}), plan.diagnostics["repairs"]
    free = free_space(validate_area(area), r)
    scale = max(area.bounds[2] - area.bounds[0], area.bounds[3] - area.bounds[1])
    free_tol = free.buffer(TOL * scale, quad_segs=4)
    for i, p in enumerate(plan.paths):
        assert isinstance(p, LineString)
        if p.is_empty:
            continue
        assert free_tol.covers(p), f"path {i} leaves the free space by {p.difference(free_tol).length}"
        # the whole disc stays inside the area, but for the polygonisation of the buffered free space
        # (the sag of a 16-segment arc is 0.12 % of r; GEOS offsets of thin features were seen at 0.19 %)
        assert p.distance(area.boundary) >= 0.995 * r - 1e-9 * scale
    # coverage of the coverable area
    cov = coverable_region(area, r)
    swept = plan.swept_area(quad_segs=16)
    frac = swept.intersection(cov).area / cov.area
    assert frac >= 0.999, f"coverage {frac:.5f}"
    # costs equal what the paths say (default cost model: C_i = L_i), plus the waits that keep robots apart
    drive = [c - w for c, w in zip(plan.costs, plan.wait_times, strict=True)]
    for c, a, b, p in zip(drive, plan.sweep_lengths, plan.deadhead_lengths, plan.paths, strict=True):
        assert a >= -1e-9 and b >= -1e-9
        assert math.isclose(a + b, p.length, rel_tol=1e-9, abs_tol=1e-6)
        if plan.cost_model == CostModel():
            assert math.isclose(c, p.length, rel_tol=1e-9, abs_tol=1e-6)
    if starts is None:
        d = plan.diagnostics
        per_part = [t / n for t, n in zip(d["part_tour_lengths"], d["robots_per_part"], strict=True)]
        # the min-max cut's (planners.conflicts may then move a cut where that saves more waits than it costs)
        cut = (d.get("conflicts") or {}).get("makespan_before", max(drive))
        assert cut <= max(per_part) + 1e-6
        if len(per_part) == 1:
            assert cut <= plan.tour_length / k + 1e-6
    # never better than the physical bound
    assert plan.makespan >= area_bound(cov.area, r, k) - 1e-6
    return frac


@pytest.mark.parametrize("name", SMALL_MAPS)
@pytest.mark.parametrize("k", [1, 3, 5])
def test_builtin_maps_r15(name, k):
    area = builtin_map(name)
    plan = _builtin_plan(name, k, 15.0)
    _check_plan(plan, area, k, 15.0)


def test_kurabayashi_r30():
    area = builtin_map("kurabayashi1996")
    plan = _builtin_plan("kurabayashi1996", 5, 30.0)
    _check_plan(plan, area, 5, 30.0)


def test_deterministic():
    # two plans made apart (one shared with the other tests)
    a, b = _builtin_plan("kurabayashi1996", 5, 15.0), plan_sweep(builtin_map("kurabayashi1996"), 5, 15.0)
    assert [p.wkb for p in a.paths] == [p.wkb for p in b.paths]
    assert a.costs == b.costs


def test_single_robot_path_is_the_tour():
    plan = _builtin_plan("l_room", 1, 15.0)
    assert plan.paths[0].length <= plan.tour_length + 1e-9
    assert plan.sweep_lengths[0] == pytest.approx(plan.tour.sweep_length, rel=1e-9)


def test_json_round_trip(tmp_path):
    plan = _builtin_plan("cross", 3, 15.0)
    f = tmp_path / "plan.json"
    plan.to_json(f)
    back = Plan.from_json(f)
    assert [p.wkb for p in back.paths] == [p.wkb for p in plan.paths]
    assert back.costs == plan.costs and back.tour_length == plan.tour_length
    assert json.loads(f.read_text())["makespan"] == pytest.approx(plan.makespan)
    # where each path lies on the tours, and the area, for planners.replan
    assert back.pieces == plan.pieces and len(plan.pieces) == 3
    assert back.area.equals_exact(plan.area, 0.0)
    for p, piece in zip(plan.paths, plan.pieces, strict=True):  # the path ends where its piece does
        assert Point(p.coords[-1]).distance(plan.tour.line.interpolate(piece.end)) < 1e-9


def test_rectangle_corners_never_coverable():
    area = box(0, 0, 100, 60)
    cov = coverable_region(area, 10.0)
    assert cov.area == pytest.approx(6000 - 4 * (100 - math.pi * 100 / 4), rel=1e-3)


# -- bad input -----------------------------------------------------------------

BOWTIE = Polygon([(0, 0), (10, 10), (10, 0), (0, 10)])


@pytest.mark.parametrize(
    "area,k,r,exc,match",
    [
        (BOWTIE, 2, 1.0, ValueError, "not a valid polygon"),
        (Polygon(), 2, 1.0, ValueError, "empty"),
        ("kurabayashi1996", 2, 1.0, TypeError, "shapely Polygon"),
        (box(0, 0, 10, 10), 2, 0.0, ValueError, "radius must be"),
        (box(0, 0, 10, 10), 2, -1.0, ValueError, "radius must be"),
        (box(0, 0, 10, 10), 2, float("nan"), ValueError, "radius must be"),
        (box(0, 0, 10, 10), 2, 6.0, ValueError, "fits nowhere"),
        (box(0, 0, 10, 10), 0, 1.0, ValueError, "n_robots"),
        (box(0, 0, 10, 10), 2.5, 1.0, TypeError, "n_robots"),
        (Polygon([(0, 0), (float("inf"), 0), (0, 1)]), 1, 0.1, ValueError, "non-finite"),
    ],
)
def test_bad_input(area, k, r, exc, match):
    with pytest.raises(exc, match=match):
        plan_sweep(area, k, r)


def test_bad_options():
    with pytest.raises(ValueError, match="spacing"):
        plan_sweep(box(0, 0, 100, 100), 2, 10.0, spacing=25.0)
    with pytest.raises(ValueError, match="spacing"):
        plan_sweep(box(0, 0, 100, 100), 2, 10.0, spacing="tight")
    with pytest.raises(ValueError, match="coverage"):
        plan_sweep(box(0, 0, 100, 100), 2, 10.0, coverage=1.5)
    with pytest.raises(ValueError, match="either cost_model or speed"):
        plan_sweep(box(0, 0, 100, 100), 2, 10.0, cost_model=CostModel(), speed=1.0)
    with pytest.raises(ValueError, match="turn_rate needs speed"):
        plan_sweep(box(0, 0, 100, 100), 2, 10.0, turn_rate=1.0)


def test_bad_starts():
    room = box(0, 0, 100, 100).difference(box(40, 40, 60, 60))
    with pytest.raises(ValueError, match="shape"):
        plan_sweep(room, 2, 10.0, starts=[(20, 20)])
    with pytest.raises(ValueError, match=r"outside the work area or inside an obstacle: robot_1 at \(-1, 1\)"):
        plan_sweep(room, 2, 10.0, starts=[(20, 20), (-1, 1)])
    with pytest.raises(ValueError, match=r"outside the work area or inside an obstacle: robot_0 at \(50, 50\)"):
        plan_sweep(room, 2, 10.0, starts=[(50, 50), (20, 20)])
    with pytest.raises(ValueError, match=r"outside the work area or inside an obstacle: robot_0 at \(0, 50\)"):
        plan_sweep(room, 2, 10.0, starts=[(0, 50), (20, 20)])  # on the wall: not strictly inside
    with pytest.raises(ValueError, match=r"closer to a wall than start_clearance = 6.*robot_1 at \(20, 95\) is 5 "):
        plan_sweep(room, 2, 10.0, starts=[(20, 20), (20, 95)], start_clearance=6.0)
    for bad in (10.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="start_clearance"):
            plan_sweep(room, 2, 10.0, starts=[(20, 20), (20, 95)], start_clearance=bad)
    with pytest.raises(TypeError, match="start_clearance"):
        plan_sweep(room, 2, 10.0, starts=[(20, 20), (20, 95)], start_clearance="body")


def _pocket_room():
    """A 100 x 100 room with an L-shaped corridor 12 wide (closed for r = 10) leaving it to the right,
    and a box behind an 8-wide neck at the corridor's top."""
    return shapely.normalize(shapely.union_all([box(0, 0, 100, 100), box(100, 40, 160, 52), box(148, 52, 160, 100),
                                                box(160, 90, 170, 98), box(170, 80, 200, 100)]))


def _entry(path: LineString, free) -> LineString:
    """The part of a path before it first reaches the free space (within rounding)."""
    c = np.asarray(path.coords)
    inside = shapely.distance(free, shapely.points(c)) <= 1e-6
    j = int(np.argmax(inside))
    return LineString(c[: j + 1]) if j > 0 else LineString()


@pytest.mark.parametrize("planner", [plan_sweep, plan_boustrophedon])
def test_starts_where_the_body_fits(planner):
    """Starts closer than r to a wall begin with the shortest way into the free space, inside the body's
    free space, and the cost counts it; the rest of the path keeps to the free space."""
    area, r, c = _pocket_room(), 10.0, 3.0
    starts = [(3.0, 3.0), (50.0, 96.0), (154.0, 95.0), (130.0, 46.0), (50.0, 50.0)]
    plan = planner(area, 5, r, starts=starts, start_clearance=c)
    assert plan.diagnostics["repairs"] == {}
    free = free_space(area, r)
    body = free_space(area, c).buffer(1e-6)
    for i, (s, p) in enumerate(zip(starts, plan.paths, strict=True)):
        assert not p.is_empty
        assert p.coords[0] == s
        entry = _entry(p, free)
        assert entry.is_empty or body.covers(entry), i
        rest = LineString(np.asarray(p.coords)[max(len(entry.coords) - 1, 0):])
        assert free.buffer(1e-6).covers(rest), i
        # the cost of the path counts every metre of it, the entry as deadhead (plus the waits that keep bodies apart)
        assert plan.sweep_lengths[i] + plan.deadhead_lengths[i] == pytest.approx(p.length, rel=1e-9)
        assert plan.costs[i] - plan.wait_times[i] == pytest.approx(p.length, rel=1e-9)
    # straight into the free space where the segment stays in the area: the nearest point
    assert _entry(plan.paths[0], free).length == pytest.approx(math.hypot(7, 7), abs=1e-6)
    assert _entry(plan.paths[1], free).length == pytest.approx(6.0, abs=1e-6)
    assert _entry(plan.paths[3], free).length == pytest.approx(free.distance(Point(130, 46)), abs=1e-6)
    # around the corridor's corner: the shortest way in the body's free space to the room's free space, up to
    # the router's margin (1e-3 of the diagonal per bend), against an exact router (no margin) to dense points
    exact_router = FreeSpaceRouter(free_space(area, c), _margin=0.0)
    targets = shapely.get_coordinates(shapely.segmentize(free.boundary, 0.05))
    exact = exact_router.distances([(154.0, 95.0)], targets).min()
    assert exact - 1e-6 <= _entry(plan.paths[2], free).length <= exact + 2 * 1e-3 * 250
    assert plan.starts == [tuple(s) for s in starts]


def test_start_behind_a_neck_the_body_does_not_pass():
    area = _pocket_room()
    starts = [(50.0, 50.0), (185.0, 90.0)]
    plan_sweep(area, 2, 10.0, starts=starts, start_clearance=3.0)  # the 8-wide neck lets a body of 3 through
    with pytest.raises(ValueError, match=r"robot_1 at \(185, 90\): the region its body fits in .* reaches no part "
                                         r"of the free space of a disc of radius 10"):
        plan_sweep(area, 2, 10.0, starts=starts, start_clearance=4.5)


def _dumbbell():
    # two 100 x 100 rooms joined by a 20-wide passage: for r = 15 the free space splits
    return shapely.union_all([box(0, 0, 100, 100), box(100, 40, 140, 60), box(140, 0, 240, 100)])


def test_parts_need_enough_robots():
    with pytest.raises(ValueError, match=r"splits into 2 parts.*n_robots >= 2"):
        plan_sweep(_dumbbell(), 1, 15.0)


def test_passage_exactly_2r_wide_is_closed_and_said_so():
    # areas.region: a passage exactly 2r wide counts as closed; the message says "at most 2r wide"
    from planners import plan_boustrophedon

    area = shapely.union_all([box(0, 0, 100, 100), box(100, 40, 140, 70), box(140, 0, 240, 100)])
    with pytest.raises(ValueError, match=r"splits into 2 parts \(a passage is at most 2r = 30 wide\)"):
        plan_sweep(area, 1, 15.0)
    with pytest.raises(ValueError, match=r"at most 2r = 30 wide"):
        plan_boustrophedon(area, 1, 15.0)
    assert plan_sweep(area, 1, 14.99).diagnostics["n_parts"] == 1  # a hair narrower disc passes


def test_parts_robots_distributed():
    area = _dumbbell()
    plan = plan_sweep(area, 4, 15.0)
    assert plan.diagnostics["n_parts"] == 2
    assert sorted(plan.diagnostics["robots_per_part"]) == [2, 2]
    # every path stays in one part
    parts = list(free_space(area, 15.0).geoms)
    for p in plan.paths:
        assert sum(q.buffer(1e-6).covers(p) for q in parts) == 1
    _check_plan(plan, area, 4, 15.0)


def test_start_in_a_closed_passage_serves_the_part_it_enters():
    # the dumbbell's 20-wide passage is closed for r = 15: a robot standing in it near the right room
    # enters the right room's free space and sweeps there; the other robot takes the left room
    area, r = _dumbbell(), 15.0
    plan = plan_sweep(area, 2, r, starts=[(30, 30), (130, 50)])
    assert plan.diagnostics["robots_per_part"] == [1, 1]
    entry = _entry(plan.paths[1], free_space(area, r))
    assert entry.length == pytest.approx(free_space(area, r).distance(Point(130, 50)), abs=1e-6)
    assert np.asarray(plan.paths[1].coords)[len(entry.coords):, 0].min() > 140
    assert np.asarray(plan.paths[0].coords)[:, 0].max() < 100


def test_parts_with_starts_missing_a_part():
    with pytest.raises(ValueError, match="no robot starts"):
        plan_sweep(_dumbbell(), 2, 15.0, starts=[(30, 30), (60, 60)])


# -- beyond the paper ----------------------------------------------------------

def test_start_positions_are_path_starts():
    area = builtin_map("kurabayashi1996")
    starts = [(20.0, 20.0), (180.0, 20.0), (20.0, 180.0), (180.0, 180.0), (100.0, 30.0)]
    plan = plan_sweep(area, 5, 15.0, starts=starts)
    _check_plan(plan, area, 5, 15.0, starts=starts)
    for s, p in zip(starts, plan.paths, strict=True):
        if not p.is_empty:
            assert Point(p.coords[0]).distance(Point(s)) < 1e-6


def test_time_cost_balances_time():
    area = builtin_map("kurabayashi1996")
    speed, omega = 2.0, math.pi / 12
    plan = plan_sweep(area, 3, 15.0, speed=speed, turn_rate=omega)
    times = [p.length / speed + t / omega for p, t in zip(plan.paths, plan.turning, strict=True)]
    assert plan.costs == pytest.approx(times, rel=1e-9)
    by_length = _builtin_plan("kurabayashi1996", 3, 15.0)
    t_len = [p.length / speed + t / omega for p, t in zip(by_length.paths, by_length.turning, strict=True)]
    assert max(times) <= max(t_len) + 1e-9
    assert np.std(times) <= np.std(t_len) + 1e-9


# -- random polygons with holes ------------------------------------------------

@st.composite
def polygons_with_holes(draw):
    w = draw(st.floats(80, 220))
    h = draw(st.floats(80, 220))
    n = draw(st.integers(0, 3))
    holes = []
    for _ in range(n):
        cx = draw(st.floats(0.2 * w, 0.8 * w))
        cy = draw(st.floats(0.2 * h, 0.8 * h))
        s = draw(st.floats(5, 25))
        kind = draw(st.sampled_from(["box", "disc", "tri"]))
        if kind == "box":
            g = box(cx - s, cy - s / 2, cx + s, cy + s / 2)
        elif kind == "disc":
            g = Point(cx, cy).buffer(s, quad_segs=6)
        else:
            g = Polygon([(cx - s, cy - s), (cx + s, cy - s), (cx, cy + s)])
        holes.append(g)
    outer = box(0, 0, w, h)
    notch = draw(st.booleans())
    if notch:
        outer = outer.difference(box(0.6 * w, 0.6 * h, w + 1, h + 1))
    area = outer.difference(shapely.union_all(holes)) if holes else outer
    if area.geom_type != "Polygon":
        area = max(area.geoms, key=lambda p: p.area)
    return shapely.normalize(area)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygons_with_holes(), st.integers(1, 4), st.floats(6.0, 14.0))
def test_random_polygons(area, k, r):
    note(f"area = {area.wkt}")
    parts = free_space(area, r)
    n_parts = len(getattr(parts, "geoms", [parts])) if not parts.is_empty else 0
    if n_parts == 0:
        return
    k = max(k, n_parts)
    plan = plan_sweep(area, k, r)
    # GEOS sometimes returns an invalid buffer for a long sweeping run that comes back within 2r of
    # itself without crossing itself (6 of 150 random polygons here, e.g. the last _REGRESSION case):
    # the run is buffered in pieces and "buffer.pieces" counted; GEOS cannot build the Voronoi diagram of
    # some sampled leftovers (a square, the last _REGRESSION case), so it is built from their Delaunay
    # triangulation; sites qhull cannot triangulate would fall back to GEOS ("medial.voronoi_geos", and
    # "medial.voronoi_snap" if GEOS fails too). No other repair.
    repairs = plan.diagnostics["repairs"]
    assert set(repairs) <= {"buffer.pieces", "medial.voronoi_geos", "medial.voronoi_snap"}, repairs
    _check_plan(plan, area, k, r, repairs=repairs)


def test_deterministic_across_processes():
    # string hashing is seeded per process: nothing in the plan may depend on it
    import os
    import subprocess
    import sys

    code = ("from areas import builtin_map; from planners import plan_sweep; "
            "p = plan_sweep(builtin_map('kurabayashi1996'), 5, 15.0); print(repr(p.costs), p.tour_length)")
    outs = {
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                       env={**os.environ, "PYTHONHASHSEED": str(seed)}).stdout
        for seed in (1, 2, 3)
    }
    assert len(outs) == 1


def _measured_coverage(plan, area, r):
    cov = coverable_region(area, r)
    return plan.swept_area(quad_segs=16).intersection(cov).area / cov.area


@pytest.mark.parametrize("name", ["kurabayashi1996", "office"])
def test_spiral_cuts_shorten_the_tour_within_the_coverage_budget(name, monkeypatch):
    import planners.pipeline as pipeline

    area = builtin_map(name)
    plan = _builtin_plan(name, 5, 15.0)
    assert plan.diagnostics["spiral_cuts"] > 0
    # the coverage the plan promises (0.9995 by default) holds for what the robots really sweep
    assert plan.diagnostics["coverage"] >= 0.9995 - 1e-12
    assert _measured_coverage(plan, area, 15.0) >= 0.9995 - 1e-5
    _check_plan(plan, area, 5, 15.0)
    # the same pipeline without the cuts: a longer tour
    monkeypatch.setattr(pipeline, "spiral_cuts", lambda h, *a, **k: (h, 0.0, 0))
    uncut = plan_sweep(area, 5, 15.0)
    assert uncut.diagnostics["spiral_cuts"] == 0
    assert plan.tour_length < uncut.tour_length - 2 * 15.0


@pytest.fixture(scope="module")
def plans_r15():
    """plan_sweep on every built-in map, k = 5, r = 15 (the README's planner-quality table)."""
    return {name: _builtin_plan(name, 5, 15.0) for name in map_names()}


@pytest.mark.slow
def test_readme_claim_geometric_mean_of_tour_over_area_bound(plans_r15):
    # README: "The geometric mean of T / area bound over the six built-in maps at r = 15 is within the
    # 1.25 target", with every plan keeping >= 99.95 % of the coverable area
    assert len(plans_r15) == 6
    ratios = {name: plan.tour_length / plan.diagnostics["area_bound_tour"] for name, plan in plans_r15.items()}
    geomean = math.exp(np.mean(np.log(list(ratios.values()))))
    assert geomean <= 1.25, f"geometric mean {geomean:.4f} over {ratios}"


@pytest.mark.slow
@pytest.mark.parametrize("name", map_names())
def test_readme_claim_coverage_of_each_builtin_map(plans_r15, name):
    plan = plans_r15[name]
    area = builtin_map(name)
    assert plan.diagnostics["coverage"] >= 0.9995 - 1e-12
    assert _measured_coverage(plan, area, 15.0) >= 0.9995
    assert plan.diagnostics["repairs"] == {}


# Found by the property test: a rung re-aimed from a swept edge that the matching had duplicated
# (the duplicate kept the old geometry and could take the sweeping pass), two polygons whose
# path buffers GEOS could not union (an invalid buffer, a topology exception), and a rectangle
# whose spiral cuts, each measured in its own window, together left 99.865 % swept: the
# whole-tour check now keeps the uncut tour there. The two GEOS failures are repaired, and the
# repairs are reported: GEOS returns an invalid buffer for two paths that run over themselves
# (each is buffered in two pieces, "buffer.pieces"), and raises a topology exception on one union
# of path buffers (retried on a 1e-9 grid, "union.grid").
_REGRESSION = [
    ("POLYGON ((0 0, 0 107.43818182843027, 95 107.43818182843027, 95 0, 0 0))", 1, 6.163969363915436),
    (shapely.normalize(box(0, 0, 158, 150).difference(shapely.union_all(
        [Point(126, 67).buffer(24, quad_segs=6), box(44, 29.5, 54, 34.5), box(29, 65.5, 63, 82.5)]))).wkt, 5, 7.0),
    ("POLYGON ((0 0, 0 102.5, 190 102.5, 190 0, 0 0), (85.47819522304808 42.23909761152404, "
     "96.52180477695192 42.23909761152404, 96.52180477695192 47.76090238847596, 85.47819522304808 "
     "47.76090238847596, 85.47819522304808 42.23909761152404), (57.34519599223983 26.735097996119915, "
     "82.65480400776018 26.735097996119915, 82.65480400776018 39.38990200388009, 57.34519599223983 "
     "39.38990200388009, 57.34519599223983 26.735097996119915), (108 35, 134 35, 121 61, 108 35))",
     1, 8.205251776134041),
    ("POLYGON ((0 0, 0 101, 152 101, 152 0, 0 0), (114 38.5, 124 38.5, 124 43.5, 114 43.5, 114 38.5), "
     "(78.47819522304808 40.23909761152404, 89.52180477695192 40.23909761152404, 89.52180477695192 "
     "45.76090238847596, 78.47819522304808 45.76090238847596, 78.47819522304808 40.23909761152404), "
     "(57.34519599223983 27.235097996119915, 80.65480400776018 27.235097996119915, 80.65480400776018 "
     "38.88990200388009, 57.34519599223983 38.88990200388009, 57.34519599223983 27.235097996119915))",
     1, 8.205251776134041),
    # a simple sweeping run of 57 vertices whose GEOS buffer is invalid (a self-intersection at 45.4, 103.5)
    ("POLYGON ((0 0, 0 197.02478769693334, 52.36423344357568 197.02478769693334, 52.36423344357568 "
     "118.21487261816, 87.27372240595946 118.21487261816, 87.27372240595946 0, 0 0))", 2, 8.158051537924347),
    # a square whose leftover's sampled boundary GEOS cannot build a Voronoi diagram of ("Edge direction
    # cannot be determined because endpoints are equal"; was built again with the sites snapped): the
    # diagram from the Delaunay triangulation (planners.medial._voronoi_edges) needs no repair, same tour
    ("POLYGON ((0 0, 0 97.54911392926968, 97.54911392926968 97.54911392926968, 97.54911392926968 0, 0 0))",
     1, 6.0),
]


_REGRESSION_REPAIRS = [{}, {"buffer.pieces": 2}, {}, {}, {"buffer.pieces": 1}, {}]


@pytest.mark.parametrize(("wkt", "k", "r", "repairs"),
                         [(*case, rep) for case, rep in zip(_REGRESSION, _REGRESSION_REPAIRS, strict=True)])
def test_regressions_keep_the_promised_coverage(wkt, k, r, repairs):
    area = shapely.from_wkt(wkt)
    plan = plan_sweep(area, k, r)
    _check_plan(plan, area, k, r, repairs=repairs)
    measured = _measured_coverage(plan, area, r)
    assert measured >= 0.9995 - 1e-5
    assert plan.diagnostics["coverage"] == pytest.approx(measured, abs=2e-5)  # honest diagnostics


def test_repairs_are_counted_across_threads():
    # the spacing candidates are built in threads that share one counter
    from concurrent.futures import ThreadPoolExecutor

    from planners.repairs import Repairs

    rep = Repairs()
    with ThreadPoolExecutor(max_workers=8) as pool:
        list(pool.map(lambda i: [rep.count("union.grid") for _ in range(1000)], range(8)))
    rep.count("buffer.pieces", 0)  # a zero count leaves no entry
    assert rep.as_dict() == {"union.grid": 8000}


def test_builtin_maps_need_no_repairs_at_r30():
    for name in ("kurabayashi1996", "cross", "l_room"):
        assert _builtin_plan(name, 5, 30.0).diagnostics["repairs"] == {}, name


# -- the complete-sweep lower bound of benchmarks/planner_quality.py (issue 14, section 3) ---------------------

def _quality_module():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "planner_quality.py"
    spec = importlib.util.spec_from_file_location("planner_quality", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_complete_sweep_bound_of_a_room_and_below_every_complete_plan():
    bound = _quality_module().complete_sweep_bound
    b = bound(box(0, 0, 100, 60), 10.0)
    # the C-space edge 80 x 40 is driven (240); the core 60 x 20 it cannot reach needs (1200 - pi 100) / 20 more
    assert b["edge"] == pytest.approx(240.0, abs=1e-9)
    assert b["rest"] == pytest.approx((1200 - math.pi * 100) / 20, abs=1e-9)
    assert b["bound"] > b["area_bound"]
    # round stretches (about an obstacle's corners) need not be driven: only the offsets of its 4 sides count
    room = box(0, 0, 200, 120).difference(box(90, 50, 110, 70))
    b2 = bound(room, 10.0)
    assert b2["edge"] == pytest.approx(2 * (180 + 100) + 4 * 20, abs=1e-9)
    for area, r in ((box(0, 0, 100, 60), 10.0), (room, 10.0), (builtin_map("cross"), 30.0)):
        plan = plan_sweep(area, 1, r, coverage=1.0)
        assert plan.diagnostics["coverage"] >= 1 - 1e-6  # (up to polygonisation slivers)
        assert plan.tour_length >= bound(area, r)["bound"]


def test_random_polygon_path_stays_in_the_free_space():
    # found by hypothesis on 2026-12-17: a needle-thin stretch of the free space between a hole's corner and a
    # wall was driven once along its centre line, whose end lay 0.006 outside the free space (planners.contours)
    area = shapely.from_wkt(
        "POLYGON ((0 0, 0 80, 93 80, 93 11.25, 74 49.25, 49.75 0.75, 93 0.75, 93 0, 0 0), (9.1875 36.171875, "
        "50.1875 36.171875, 29.6875 77.171875, 9.1875 36.171875))")
    r = 8.30859375
    plan = plan_sweep(area, 3, r)  # the free space falls into 3 parts
    _check_plan(plan, area, 3, r)
