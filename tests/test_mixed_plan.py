"""Mixed teams in the planner: robots of different speeds (planners/split.py) and radii (planners/mixed.py)."""

from __future__ import annotations

import hashlib
import itertools
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, box

from areas import builtin_map, coverable_region, free_parts, free_space
from planners import CostModel, Plan, plan_sweep
from planners.split import EXACT_ORDERS, robot_path, speed_models, split_tour
from tests.shared_plans import builtin_plan
from tests.test_split import check_pieces, random_tours, ref_cost

LENGTH = CostModel()


def times_of(pieces, models):
    return [p.cost(models[p.robot]) for p in pieces]


def brute_force(tour, speeds, model, q):
    """Best contiguous cut over every robot order, cuts on a grid of q points per segment."""
    S = np.concatenate([[0.0], np.cumsum(tour.segment_lengths)])
    grid = np.unique(np.concatenate([np.linspace(S[j], S[j + 1], q + 1) for j in range(len(S) - 1)]))
    N = len(grid)
    models = speed_models(model, speeds)
    base = np.array([[ref_cost(tour, grid[a], grid[b], model) if b > a else 0.0 for b in range(N)]
                     for a in range(N)])
    turns = np.array([[ref_cost(tour, grid[a], grid[b], CostModel(0.0, 0.0, 1.0)) if b > a else 0.0
                       for b in range(N)] for a in range(N)]) if model.turn_cost else np.zeros((N, N))
    lengths = base - model.turn_cost * turns  # alpha*L1 + beta*L2 of each interval
    best = math.inf
    for order in itertools.permutations(range(len(speeds))):
        cost = [lengths / speeds[r] + models[r].turn_cost * turns for r in order]
        b = cost[0][0].copy()  # first piece ends at grid[j]
        for i in range(1, len(order)):
            b = np.array([min(max(b[a], cost[i][a, j]) for a in range(j + 1)) for j in range(N)])
        best = min(best, float(b[-1]))
    return best


speed_sets = st.lists(st.sampled_from([0.25, 0.5, 1.0, 2.0]), min_size=1, max_size=4)
models = st.sampled_from([LENGTH, CostModel(alpha=1.0, beta=2.0), CostModel(turn_cost=0.7)])


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_tours(max_vertices=5), speed_sets, models)
def test_time_balanced_cut_matches_brute_force_over_all_orders(tour, speeds, model):
    k, q = len(speeds), 6
    pieces = split_tour(tour, k, cost_model=model, speeds=speeds)
    ms = speed_models(model, speeds)
    check_pieces(tour, pieces, k, model)
    got = max(times_of(pieces, ms))
    bf = brute_force(tour, speeds, model, q)
    # the exact optimum over all cuts and orders <= the best grid cut over all orders ...
    assert got <= bf * (1 + 1e-9) + 1e-9
    # ... which is at most one grid step (plus one turn) at the slowest speed worse
    step = max(model.alpha, model.beta) * tour.segment_lengths.max() / q / min(speeds) + model.turn_cost * math.pi
    assert bf <= got + step + 1e-9


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_tours(max_vertices=8), speed_sets,
       st.lists(st.tuples(st.integers(-4, 12), st.integers(-4, 12)), min_size=4, max_size=4))
def test_speeds_with_starts_cover_and_respect_the_no_start_optimum(tour, speeds, pts):
    k = len(speeds)
    starts = np.asarray(pts[:k], float)
    pieces = split_tour(tour, k, speeds=speeds, starts=starts)
    check_pieces(tour, pieces, k)
    ms = speed_models(LENGTH, speeds)
    got = max(times_of(pieces, ms))
    free = max(times_of(split_tour(tour, k, speeds=speeds), ms))
    assert got >= free * (1 - 1e-6) - 1e-9  # travel from the starts only adds time
    for p in pieces:
        if not p.idle:
            assert robot_path(tour, p).coords[0] == pytest.approx(tuple(starts[p.robot]))
    # no worse than any one robot alone from its start, which the heuristic also tries
    first = tour.coords[np.flatnonzero(tour.sweeping & (tour.segment_lengths > 0))[0]]
    whole = ref_cost(tour, 0.0, tour.length, LENGTH)
    alone = min((math.dist(starts[r], first) + whole) / speeds[r] for r in range(k))
    assert got <= alone * (1 + 1e-9) + 1e-9


def test_speeds_on_a_line_split_time_evenly():
    from planners.plan import Tour

    tour = Tour(np.array([[0, 0], [10, 0]], float), np.array([True]), np.array([0]))
    pieces = split_tour(tour, 3, speeds=[1.0, 2.0, 2.0])
    assert [p.end - p.start for p in pieces] == pytest.approx([2.0, 4.0, 4.0], abs=1e-8)
    assert max(times_of(pieces, speed_models(LENGTH, [1.0, 2.0, 2.0]))) == pytest.approx(2.0, rel=1e-9)


def test_the_order_matters_and_is_searched():
    from planners.plan import Tour

    # a sweep of 2, a link of 6 that only moves, a sweep of 6; a fast (1) and a slow (0.25) robot.
    # Fast first: the best is x = 4 (14 - x), 11.2. Slow first: the slow robot sweeps the 2 (time 8),
    # the fast one the 6 (time 6): 8, the optimum.
    xy = np.array([[0, 0], [2, 0], [8, 0], [14, 0]], float)
    tour = Tour(xy, np.array([True, False, True]), np.array([0, -1, 1]))
    for speeds, slow in (([1.0, 0.25], 1), ([0.25, 1.0], 0)):
        pieces = split_tour(tour, 2, speeds=speeds)
        assert max(times_of(pieces, speed_models(LENGTH, speeds))) == pytest.approx(8.0, rel=1e-9)
        assert pieces[0].robot == slow


def test_more_orders_than_the_exact_limit_use_the_local_search():
    from planners.plan import Tour
    from planners.split import _share_cuts, _Team, _team_search

    rng = np.random.default_rng(3)
    xy = np.cumsum(rng.uniform(-5, 5, size=(30, 2)), axis=0)
    tour = Tour(xy, rng.random(29) < 0.7, np.arange(29))
    speeds = [1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4]  # 7! = 5040 orders > EXACT_ORDERS
    assert math.factorial(7) > EXACT_ORDERS
    pieces = split_tour(tour, 7, speeds=speeds)
    check_pieces(tour, pieces, 7)
    t = max(times_of(pieces, speed_models(LENGTH, speeds)))
    # all robots as fast as the fastest can only be sooner
    fixed = split_tour(tour, 7, speeds=speeds[:1] * 7)
    assert max(p.cost(LENGTH) for p in fixed) <= t * (1 + 1e-9)
    # no worse than the local search's two starting orders with their exact cuts
    team = _Team(tour, speed_models(LENGTH, speeds), speeds)
    for order in (np.arange(7), np.arange(7)[::-1]):
        assert t <= _team_search(team, order[None], _share_cuts(team, order[None]))[0] * (1 + 1e-9)
    assert split_tour(tour, 7, speeds=speeds) == pieces  # deterministic


# -- plan_sweep with speeds -------------------------------------------------------------


@pytest.fixture(scope="module")
def kura():
    return builtin_map("kurabayashi1996")


@pytest.fixture(scope="module")
def speed_plans(kura):
    return builtin_plan("kurabayashi1996", 5, 15.0), plan_sweep(kura, 5, 15.0, speeds=[1, 1, 1, 0.5, 0.5])


def test_default_plans_unchanged_and_times_are_costs(speed_plans):
    plain, _ = speed_plans
    assert plain.speeds is None and plain.radii is None
    assert plain.times == plain.costs


def test_time_balanced_plan_finishes_sooner(speed_plans):
    plain, timed = speed_plans
    assert timed.tours[0].coords.tobytes() == plain.tours[0].coords.tobytes()  # one tour, at radius
    v = [1, 1, 1, 0.5, 0.5]
    length_balanced = max(c / s for c, s in zip(plain.costs, v, strict=True))
    assert max(timed.times) <= 0.85 * length_balanced  # waits (resolve_conflicts) included
    # the cut balances the times: every robot within 1 % of the makespan before the waits are added (and
    # before planners.conflicts moves a cut where that saves more waits than it costs)
    bare = plan_sweep(builtin_map("kurabayashi1996"), 5, 15.0, speeds=v, avoid_conflicts=False)
    cut = bare.times
    assert min(cut) >= 0.99 * max(cut)
    # the layout search keeps a change only if it beats the cut with its own waits
    from planners.conflicts import resolve_conflicts

    assert max(timed.times) <= max(resolve_conflicts(bare, timed.diagnostics["conflicts"]["robot_radius"]).times) + 1e-9
    assert sum(timed.wait_times) <= 0.05 * max(timed.times)
    assert timed.speeds == [1.0, 1.0, 1.0, 0.5, 0.5]
    # the team's time is at least the fluid bound: the tour's length over the summed speeds (less the cuts)
    assert max(timed.times) >= (plain.tour_length - 4 * plain.tours[0].segment_lengths.max()) / sum(v)


def test_speeds_plan_round_trips(speed_plans):
    _, timed = speed_plans
    back = Plan.from_json(timed.to_json())
    assert back.speeds == timed.speeds and back.radii is None
    assert back.times == pytest.approx(timed.times, rel=1e-12)


def test_speeds_with_starts_and_turn_rate(kura):
    starts = [(20, 20), (180, 20), (20, 180), (180, 180), (100, 10)]
    plan = plan_sweep(kura, 5, 15.0, speeds=[1, 1, 1, 0.5, 0.5], starts=starts, turn_rate=math.pi / 4)
    assert plan.cost_model == CostModel(1.0, 1.0, 4 / math.pi)
    plain = plan_sweep(kura, 5, 15.0, starts=starts, turn_rate=math.pi / 4, speed=1.0)
    v = [1, 1, 1, 0.5, 0.5]
    slow = max((a + b) / s + t * 4 / math.pi for a, b, t, s in
               zip(plain.sweep_lengths, plain.deadhead_lengths, plain.turning, v, strict=True))
    assert max(plan.times) < 0.9 * slow
    for path, s in zip(plan.paths, starts, strict=True):
        assert path.coords[0] == pytest.approx(s)


# -- bad input ----------------------------------------------------------------------------


@pytest.mark.parametrize("kw, match", [
    ({"speeds": [1, 1]}, "speeds has 2 values for 3 robots"),
    ({"speeds": [1, 0, 1]}, r"speeds\[1\] must be a finite number > 0"),
    ({"speeds": [1, float("nan"), 1]}, r"speeds\[1\] must be a finite number"),
    ({"speeds": [1, -2, 1]}, r"speeds\[1\] must be a finite number > 0"),
    ({"speeds": [1, 1, 1], "speed": 2.0}, "either speed"),
    ({"radii": [15, 15]}, "radii has 2 values for 3 robots"),
    ({"radii": [15, 0, 10]}, r"radii\[1\] must be a finite number > 0"),
    ({"radii": [15, float("inf"), 10]}, r"radii\[1\] must be a finite number"),
])
def test_bad_speeds_and_radii_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        plan_sweep(box(0, 0, 200, 100), 3, None if "radii" in kw else 10.0, **kw)


def test_radius_must_agree_with_radii():
    with pytest.raises(ValueError, match="radius=None"):
        plan_sweep(box(0, 0, 200, 100), 2, 15.0, radii=[15, 10])
    with pytest.raises(TypeError, match="speeds must be a sequence"):
        plan_sweep(box(0, 0, 200, 100), 2, 10.0, speeds=1.0)


def test_equal_radii_are_the_plain_plan():
    a = box(0, 0, 200, 100)
    plain, same = plan_sweep(a, 2, 10.0), plan_sweep(a, 2, None, radii=[10, 10])
    assert same.radii == [10.0, 10.0]
    assert [p.wkb for p in same.paths] == [p.wkb for p in plain.paths]


# -- mixed radii ------------------------------------------------------------------------


def digest(plan):
    return hashlib.md5(b"".join(p.wkb for p in plan.paths)).hexdigest()


MIXED_CASES = [
    ("kurabayashi1996", (15.0, 15.0, 10.0), None),
    ("rect_hole", (15.0, 10.0), None),
]


def area_of(name):
    if name == "rect_hole":
        return shapely.from_wkt("POLYGON ((0 0,200 0,200 120,0 120,0 0),(60 40,100 40,100 80,60 80,60 40))")
    return builtin_map(name)


@pytest.fixture(scope="module")
def mixed_plans():
    from planners.mixed import plan_mixed

    # the target map with the defaults; the small one with one round per layout (a quicker suite)
    return {(m, r, v): plan_sweep(area_of(m), len(r), None, radii=r, speeds=v) if m == "kurabayashi1996"
            else plan_mixed(area_of(m), r, speeds=v, iterations=1) for m, r, v in MIXED_CASES}


@pytest.mark.parametrize("case", MIXED_CASES)
def test_mixed_radii_cover_the_coverable_area_inside_each_free_space(mixed_plans, case):
    name, radii, speeds = case
    plan, area = mixed_plans[case], area_of(name)
    cov = coverable_region(area, min(radii))
    swept = shapely.union_all([p.buffer(r, quad_segs=16) for p, r in zip(plan.paths, radii, strict=True)
                               if not p.is_empty])
    assert shapely.difference(cov, swept).area <= 1e-3 * cov.area
    assert plan.diagnostics["coverage"] >= 0.999
    for p, r in zip(plan.paths, radii, strict=True):
        assert not p.is_empty
        assert p.within(free_space(area, r).buffer(1e-6 * r))
    assert plan.radii == list(radii) and plan.diagnostics["repairs"] == {}


def test_mixed_radii_report_the_capability_bound(mixed_plans):
    case = MIXED_CASES[0]
    plan = mixed_plans[case]
    bound = coverable_region(area_of(case[0]), 10.0).area / (2 * (15 + 15 + 10))
    assert plan.diagnostics["capability_bound"] == pytest.approx(bound, rel=1e-9)
    assert plan.diagnostics["time_over_bound"] == pytest.approx(max(plan.times) / bound, rel=1e-12)  # waits in
    cut = max(t - w for t, w in zip(plan.times, plan.wait_times, strict=True))
    assert plan.diagnostics["time_over_bound_without_waits"] == pytest.approx(cut / bound, rel=1e-9)


def test_mixed_radii_with_waits_beat_the_smallest_radius(mixed_plans):
    case = MIXED_CASES[0]
    plan = mixed_plans[case]
    small = plan_sweep(area_of(case[0]), 3, 10.0, speeds=[1.0, 1.0, 1.0])
    assert max(plan.times) < max(small.times)


@pytest.mark.parametrize("case", MIXED_CASES[:1])
def test_mixed_radii_within_1_3_of_the_capability_bound(mixed_plans, case):
    plan = mixed_plans[case]
    v = case[2] or (1.0,) * len(case[1])
    bound = coverable_region(area_of(case[0]), min(case[1])).area / sum(2 * r * s for r, s in
                                                                           zip(case[1], v, strict=True))
    assert plan.diagnostics["capability_bound"] == pytest.approx(bound, rel=1e-9)
    assert max(plan.times) <= 1.3 * bound  # waits included
    assert plan.diagnostics["layout"] == "band" and plan.diagnostics["layout_name"] == "band"
    assert plan.diagnostics["band_length"] > 0 and plan.diagnostics["cuts"] == []


def test_the_corner_bound_is_a_lower_bound(mixed_plans):
    for case in MIXED_CASES:
        plan = mixed_plans[case]
        assert 0 < plan.diagnostics["corner_bound"] <= max(plan.times)
    # kurabayashi1996: the narrow disc must visit the room's four corners, each from the one point
    # (10, 10) off it: three sides of its free space, 180 each
    plan = mixed_plans[MIXED_CASES[0]]
    assert plan.diagnostics["corner_bound"] == pytest.approx(3 * 180.0, rel=1e-6)
    # rect_hole (200 x 120, radii 15 and 10): two short sides and one long one of its free space
    assert mixed_plans[MIXED_CASES[1]].diagnostics["corner_bound"] == pytest.approx(2 * 100.0 + 180.0, rel=1e-6)


def test_a_map_without_corners_gets_a_band_from_its_ring_start():
    from shapely.geometry import Point

    from planners.mixed import plan_mixed

    disc = Point(100, 100).buffer(60, quad_segs=32)
    plan = plan_mixed(disc, [15.0, 10.0], iterations=1)
    assert plan.diagnostics["corner_bound"] == 0.0  # no corner a wide disc misses
    assert plan.diagnostics["coverage"] >= 0.999
    for path, r in zip(plan.paths, (15.0, 10.0), strict=True):
        assert not path.is_empty and path.within(free_space(disc, r).buffer(1e-6 * r))
    # the corners layout leaves the narrow robot nothing there: skipped, and alone a clear error
    assert plan.diagnostics["layout"] != [0] and plan.diagnostics["layout_name"] != "corners"
    assert plan.diagnostics["layouts_skipped"] == ["corners"]  # said, not silent
    with pytest.raises(ValueError, match="no layout of \\['corners'\\] leaves every radius something to sweep"):
        plan_mixed(disc, [15.0, 10.0], layouts=["corners"])
    with pytest.raises(ValueError, match="layouts must be a non-empty sequence"):
        plan_mixed(disc, [15.0, 10.0], layouts="band")


def test_a_wider_free_space_in_parts_leaves_the_rest_to_the_narrow_robots():
    from planners.mixed import plan_mixed

    # two rooms joined by a corridor 25 wide: a disc of 10 passes it, one of 15 does not
    a = shapely.union_all([box(0, 0, 70, 70), box(69, 25, 111, 50), box(110, 0, 180, 70)])
    plan = plan_mixed(a, [15.0, 10.0], iterations=1, layouts=("band", "end"))
    assert plan.diagnostics["repairs"] == {"mixed.free_part_left": 1}  # counted: the wide robot keeps one room
    cov = coverable_region(a, 10.0)
    swept = shapely.union_all([p.buffer(r, quad_segs=16) for p, r in zip(plan.paths, (15.0, 10.0), strict=True)])
    assert shapely.difference(cov, swept).area <= 1e-3 * cov.area
    wide = max(free_parts(free_space(a, 15.0)), key=lambda g: g.area)
    assert plan.paths[0].within(wide.buffer(1e-6)) and plan.paths[1].within(free_space(a, 10.0).buffer(1e-5))
    # the smallest radius's free space must be one piece
    with pytest.raises(ValueError, match="for radius 10 the free space is 2 parts"):
        plan_mixed(shapely.union_all([box(0, 0, 70, 70), box(69, 25, 111, 40), box(110, 0, 180, 70)]), [15.0, 10.0])


def test_band_arcs_run_through_the_marks_and_have_the_length_asked():
    from planners.mixed import _band_arcs

    ring = LineString([(0, 0), (100, 0), (100, 50), (0, 50), (0, 0)])  # 300 long
    marks = {0: np.array([0.0, 100.0, 150.0, 250.0])}  # the four corners; the largest gaps 100
    for length in (150.0, 200.0, 260.0, 299.0):
        arcs = _band_arcs([ring], marks, length)
        assert sum(a.length for a in arcs) == pytest.approx(length, rel=1e-9)
        assert all(a.within(ring.buffer(1e-9)) for a in arcs)
    base = _band_arcs([ring], marks, 200.0)[0]  # the ring less one largest gap: every corner on it
    for m in marks[0]:
        assert base.distance(ring.interpolate(m)) <= 1e-9
    assert _band_arcs([ring], marks, 400.0) == [ring]  # longer than the ring: all of it
    assert _band_arcs([ring], {}, 30.0)[0].length == pytest.approx(30.0)  # no marks: from the ring's start
    # the two long gaps left out: the two short sides, each grown into its gaps evenly, never into the other
    two = _band_arcs([ring], marks, 120.0, drops=2)
    assert sorted(round(a.length, 9) for a in two) == [60.0, 60.0]
    assert sum(a.length for a in _band_arcs([ring], marks, 10_000.0, drops=2)) == pytest.approx(300.0)
    assert shapely.union_all(_band_arcs([ring], marks, 10_000.0, drops=2)).length == pytest.approx(300.0)


def test_mixed_plan_is_deterministic_and_round_trips():
    from planners.mixed import plan_mixed

    a = box(0, 0, 160, 80)
    once = plan_mixed(a, [12.0, 8.0], speeds=[1.0, 0.5], iterations=1)
    again = plan_mixed(a, [12.0, 8.0], speeds=[1.0, 0.5], iterations=1)
    assert digest(again) == digest(once) and again.times == once.times
    assert again.speeds == [1.0, 0.5] and again.diagnostics["coverage"] >= 0.999
    back = Plan.from_json(again.to_json())
    assert back.radii == again.radii and back.times == pytest.approx(again.times, rel=1e-12)
    assert back.swept_area().area == pytest.approx(again.swept_area().area, rel=1e-12)


def test_mixed_radii_from_starts():
    from planners.mixed import plan_mixed

    a = box(0, 0, 160, 80)
    starts = [(5.0, 5.0), (150.0, 70.0)]  # closer to the walls than either radius
    plan = plan_mixed(a, [12.0, 8.0], starts=starts, start_clearance=4.0, iterations=1)
    assert plan.starts == starts and plan.diagnostics["coverage"] >= 0.999
    for path, s, r in zip(plan.paths, starts, (12.0, 8.0), strict=True):
        assert path.coords[0] == pytest.approx(s)
        # the way in runs in the body's free space; the rest in the robot's own
        assert path.within(free_space(a, 4.0).buffer(1e-6))
        assert shapely.difference(path, free_space(a, r).buffer(1e-6)).length <= 2 * r
    with pytest.raises(ValueError, match="start_clearance must be below the radius 8"):
        plan_mixed(a, [12.0, 8.0], starts=starts, start_clearance=9.0)


@pytest.mark.parametrize("clearance, error", [("4", TypeError), (-1.0, ValueError), (8.0, ValueError)])
def test_plan_sweep_mixed_radii_checks_start_clearance(clearance, error):
    # the body the conflict pass keeps apart comes from the checked start_clearance (it was float()ed unchecked)
    with pytest.raises(error, match="start_clearance"):
        plan_sweep(box(0, 0, 160, 80), 2, None, radii=(12.0, 8.0), start_clearance=clearance)


def test_times_field_checks():
    with pytest.raises(ValueError, match="Plan.speeds has 1 entries for 2 paths"):
        Plan.from_paths([LineString([(0, 0), (1, 0)]), LineString()], radius=1.0, speeds=[1.0])
    with pytest.raises(ValueError, match="finite numbers > 0"):
        Plan.from_paths([LineString([(0, 0), (1, 0)])], radius=1.0, radii=[0.0])


# -- sweep-plan ---------------------------------------------------------------------------


def test_sweep_plan_takes_speeds_and_radii(tmp_path, capsys):
    from planners.cli import main

    out = tmp_path / "plan.json"
    assert main(["cross", "--speeds", "1", "1", "0.5", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "3 robots, radius 15" in text and "planned time max t_i" in text
    plan = Plan.from_json(out)
    assert plan.speeds == [1.0, 1.0, 0.5] and plan.radii is None
    assert max(plan.times) == pytest.approx(min(plan.times), rel=0.01)


def test_sweep_plan_refuses_bad_teams(capsys):
    from planners.cli import main

    assert main(["cross", "--speeds", "1", "0"]) == 2
    assert "speeds[1] must be a finite number > 0" in capsys.readouterr().err
    assert main(["cross", "--robots", "3", "--radii", "15", "10"]) == 2
    assert "radii has 2 values for 3 robots" in capsys.readouterr().err
    for argv in (["cross", "--speed", "1", "--speeds", "1", "1"], ["cross", "--planner", "boustrophedon",
                                                                   "--radii", "15", "10"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2


def test_sweep_plan_boustrophedon_takes_speeds(tmp_path, capsys):
    from planners.cli import main

    out = tmp_path / "plan.json"
    assert main(["cross", "--planner", "boustrophedon", "--speeds", "1", "1", "0.5", "--out", str(out)]) == 0
    assert "planned time max t_i" in capsys.readouterr().out
    assert Plan.from_json(out).speeds == [1.0, 1.0, 0.5]


# -- the direction-parallel planner and the planned starts with mixed teams ----------------------------------


@pytest.fixture(scope="module")
def boustrophedon_plans():
    from planners import plan_boustrophedon

    cross = builtin_map("cross")
    return (plan_boustrophedon(cross, 3, 15.0, avoid_conflicts=False),
            plan_boustrophedon(cross, 3, 15.0, speeds=[1.0, 1.0, 0.5], avoid_conflicts=False),
            plan_boustrophedon(cross, 3, 15.0, speeds=[1.0, 1.0, 0.5]))


def test_boustrophedon_cuts_its_tour_by_time(boustrophedon_plans):
    plain, timed, waited = boustrophedon_plans
    assert timed.tours[0].coords.tobytes() == plain.tours[0].coords.tobytes()  # the same tour, another cut
    assert timed.speeds == [1.0, 1.0, 0.5] and plain.speeds is None
    v = [1.0, 1.0, 0.5]
    length_balanced = max(c / s for c, s in zip(plain.costs, v, strict=True))
    assert max(timed.times) < 0.9 * length_balanced
    assert min(timed.times) >= 0.99 * max(timed.times)  # every robot within 1 % of the makespan
    # the slow robot drives half as far as each fast one
    slow = timed.sweep_lengths[2] + timed.deadhead_lengths[2]
    assert slow == pytest.approx(0.5 * (timed.sweep_lengths[0] + timed.deadhead_lengths[0]), rel=0.02)
    assert waited.diagnostics["conflicts"]["left"] == 0 and waited.conflicts(9.0) == []
    assert Plan.from_json(waited.to_json()).times == pytest.approx(waited.times, rel=1e-12)


def test_boustrophedon_plans_one_radius_only():
    from planners import plan_boustrophedon

    a = box(0, 0, 200, 100)
    plain, same = plan_boustrophedon(a, 2, 10.0), plan_boustrophedon(a, 2, None, radii=[10, 10])
    assert [p.wkb for p in same.paths] == [p.wkb for p in plain.paths] and same.radii == [10.0, 10.0]
    with pytest.raises(ValueError, match=r"plan_boustrophedon sweeps with one radius.*plan_sweep\(area, k, None"):
        plan_boustrophedon(a, 2, None, radii=[15, 10])
    with pytest.raises(ValueError, match="radii has 1 values for 2 robots"):
        plan_boustrophedon(a, 2, None, radii=[15])
    with pytest.raises(ValueError, match="radius=None"):
        plan_boustrophedon(a, 2, 12.0, radii=[10, 10])
    with pytest.raises(ValueError, match=r"speeds\[1\] must be a finite number > 0"):
        plan_boustrophedon(a, 2, 10.0, speeds=[1, 0])
    with pytest.raises(ValueError, match="either speed"):
        plan_boustrophedon(a, 2, 10.0, speeds=[1, 1], speed=2.0)


def test_planned_starts_of_a_mixed_team_are_its_plans_path_starts():
    import sweep_env
    from baselines.planned import team_cost_model, team_plan_options
    from baselines.starts import planned_starts
    from planners import plan_boustrophedon

    env = sweep_env.parallel_env(area=area_of("rect_hole"), n_robots=3, max_speed=[20.0, 20.0, 10.0],
                                 sweep_radius=[15.0, 15.0, 10.0])
    env.reset(seed=0)
    sim = env.unwrapped
    team = team_plan_options(plan_sweep, sim)
    assert team == {"speeds": [1.0, 1.0, 0.5], "radii": [15.0, 15.0, 10.0]}
    assert team_plan_options(plan_boustrophedon, sim) == {"speeds": [1.0, 1.0, 0.5]}  # one radius: the smallest
    # a partial of a planner is the planner: what it can plan is decided on the function under it
    from functools import partial
    assert team_plan_options(partial(plan_boustrophedon, angle=0.0), sim) == {"speeds": [1.0, 1.0, 0.5]}
    assert team_plan_options(partial(plan_sweep, method="hybrid"), sim) == team
    plan = plan_sweep(sim.area, 3, None, cost_model=team_cost_model(sim)[0],
                      start_clearance=min(sim.robot_radius, 0.999 * 10.0), **team)
    pts = planned_starts(sim)
    np.testing.assert_allclose(pts, [p.coords[0] for p in plan.paths])
    for p, r in zip(pts, (15.0, 15.0, 10.0), strict=True):  # each where its own disc's paths begin
        assert free_space(sim.area, r).buffer(1e-6).contains(shapely.Point(p))
    env.close()


@pytest.mark.parametrize("kwargs, error, match", [({"robot_radius": -1.0}, ValueError, "robot_radius"),
                                                   ({"robot_radius": "9"}, TypeError, "robot_radius"),
                                                   ({"coverage": 1.5}, ValueError, "coverage must be a fraction"),
                                                   ({"coverage": "all"}, TypeError, "coverage"),
                                                   ({"iterations": 0}, ValueError, "iterations must be >= 1"),
                                                   ({"iterations": 2.0}, TypeError, "iterations")])
def test_plan_mixed_checks_its_options_before_planning(kwargs, error, match):
    from planners.mixed import plan_mixed

    with pytest.raises(error, match=match):
        plan_mixed(box(0, 0, 200, 100), [15.0, 10.0], **kwargs)


def test_plan_mixed_names_the_strip_layout_it_kept():
    from planners.mixed import LAYOUTS, plan_mixed

    plan = plan_mixed(box(0, 0, 200, 100), [15.0, 10.0], iterations=1, layouts=("end",))
    assert plan.diagnostics["layout_name"] == "end" and plan.diagnostics["layout"] == [0, 1]
    assert plan.diagnostics["band_length"] is None and len(plan.diagnostics["cuts"]) == 1
    assert plan.diagnostics["layouts_skipped"] == []
    assert set(LAYOUTS) == {"ends", "end", "corners"}
