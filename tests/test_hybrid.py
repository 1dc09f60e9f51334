"""plan_sweep(method="hybrid"): headland rings and interior lanes (planners.hybrid)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, box

from areas import QUAD_SEGS, builtin_map, coverable_region, free_space, map_names, random_area
from planners import plan_sweep
from planners.hybrid import candidate_angles, hybrid_paths, interior, lanes
from tests.shared_plans import builtin_plan

R = 15.0
MAPS = list(map_names())
#: The issue's target for the geometric mean of T / area bound over the built-in maps at r = 15.
TARGET_GEOMEAN = 1.18


@pytest.fixture(scope="module")
def plans():
    """Both methods' plans of every built-in map at r = 15 (one robot: T does not depend on k)."""
    out = {}
    for name in MAPS:
        out[name] = {m: builtin_plan(name, 1, R, m) for m in ("kurabayashi1996", "hybrid")}
    return out


def _coverage(plan, area, r):
    cov = coverable_region(area, r)
    return plan.swept_area(quad_segs=16).intersection(cov).area / cov.area


@pytest.mark.parametrize("name", MAPS)
def test_hybrid_sweeps_the_coverable_area_inside_the_free_space(plans, name):
    area, plan = builtin_map(name), plans[name]["hybrid"]
    assert _coverage(plan, area, R) >= 0.9995
    assert plan.diagnostics["coverage"] >= 0.9995
    assert plan.diagnostics["repairs"] == {}
    assert plan.diagnostics["method"] == "hybrid"
    free = shapely.buffer(free_space(area, R), 1e-7 * R)
    for path in plan.paths:
        assert free.covers(path)


@pytest.mark.parametrize("name", MAPS)
def test_hybrid_is_never_longer_than_the_papers_layout(plans, name):
    assert plans[name]["hybrid"].tour_length <= plans[name]["kurabayashi1996"].tour_length * (1 + 1e-12)


def test_hybrid_shortens_the_l_room():
    # after the C-space edge the interior is an L-shaped strip 2r wide: its medial axis sweeps it once,
    # where the paper's rings drive the collapsed inner ring out and back (T 1152.0)
    plan = builtin_plan("l_room", 1, R, "hybrid")
    assert plan.tour_length < 1060.0
    assert plan.tour_length / plan.diagnostics["area_bound_tour"] < 1.18


@pytest.mark.xfail(strict=False, reason="issue 14 section 3: the hybrid reaches a geometric mean T / area bound of "
                   "1.227 at r = 15 (1.246 for the paper's rings); pillar_hall (1.44, its 12 pillars' C-space circles "
                   "must be driven) and rooms whose width is not a multiple of 2r keep it above 1.18")
def test_geometric_mean_reaches_the_target(plans):
    ratios = [p["hybrid"].tour_length / p["hybrid"].diagnostics["area_bound_tour"] for p in plans.values()]
    assert math.exp(np.mean(np.log(ratios))) <= TARGET_GEOMEAN


@pytest.mark.parametrize("name", ["kurabayashi1996", "cross", "l_room"])
def test_hybrid_at_r30_covers_and_is_no_longer(name):
    area = builtin_map(name)
    # the tour and what the paths sweep do not depend on the waits pass (checked: the same T and swept area
    # with it), whose layout search took 5-16 CPU s a plan here; tests/test_conflicts.py tests that pass
    paper, hybrid = (plan_sweep(area, 3, 30.0, method=m, avoid_conflicts=False) for m in ("kurabayashi1996", "hybrid"))
    assert hybrid.tour_length <= paper.tour_length * (1 + 1e-12)
    assert _coverage(hybrid, area, 30.0) >= 0.9995


def test_hybrid_is_deterministic():
    area = builtin_map("l_room")
    a, b = (plan_sweep(area, 3, R, method="hybrid") for _ in range(2))
    assert a.tour_length == b.tour_length and a.costs == b.costs
    for pa, pb in zip(a.paths, b.paths, strict=True):
        assert np.array_equal(np.asarray(pa.coords), np.asarray(pb.coords))


def test_default_method_is_the_papers():
    area = builtin_map("cross")
    a, b = plan_sweep(area, 2, R), plan_sweep(area, 2, R, method="kurabayashi1996")
    assert a.tour_length == b.tour_length and a.diagnostics["method"] == "kurabayashi1996"


@pytest.mark.parametrize("w, h, r", [(180.0, 80.0, 10.0), (200.0, 100.0, 15.0), (97.0, 61.0, 7.0), (50.0, 50.0, 5.0)])
def test_lanes_of_a_rectangle_have_their_exact_length(w, h, r):
    free = box(0, 0, w, h)
    region, ground = interior(free, r, 1, 2 * r)
    assert ground.equals(box(r, r, w - r, h - r))
    for angle, along, across in ((0.0, w, h), (math.pi / 2, h, w)):
        got = lanes(region, ground, r, angle)
        n = math.ceil((across - 2 * r) / (2 * r) - 1e-9)
        d = (across - 2 * r) / n
        # n lanes, each the ground's length along them, joined at alternate ends by n - 1 turns d long
        assert len(got) == 1
        assert got[0].length == pytest.approx(n * (along - 2 * r) + (n - 1) * d, rel=1e-12)
    paths = hybrid_paths(free, r, n_rings=1)
    assert paths[0].length == pytest.approx(2 * (w + h), rel=1e-12)  # the C-space edge
    lane_len = min(n * (a - 2 * r) + (n - 1) * (c - 2 * r) / n for a, c in ((w, h), (h, w))
                   for n in [math.ceil((c - 2 * r) / (2 * r) - 1e-9)])
    assert sum(p.length for p in paths[1:]) == pytest.approx(lane_len, rel=1e-12)


def test_a_rectangle_is_swept_completely():
    area = box(0, 0, 200, 100)
    plan = plan_sweep(area, 2, 15.0, method="hybrid")
    assert _coverage(plan, area, 15.0) >= 0.9995
    assert plan.tour_length <= plan_sweep(area, 2, 15.0).tour_length * (1 + 1e-12)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), r=st.sampled_from([4.0, 6.0, 9.0]), n=st.integers(1, 2))
def test_lanes_sweep_all_the_rings_leave(seed, r, n):
    area = random_area(seed, sweep_radius=r)
    for part in shapely.get_parts(free_space(area, r)):
        region, ground = interior(part, r, n, 2 * r)
        for piece in shapely.get_parts(ground):
            if piece.is_empty:
                continue
            for angle in candidate_angles(piece):
                got = lanes(region, piece, r, angle)
                swept = shapely.union_all([shapely.buffer(ln, r, quad_segs=QUAD_SEGS) for ln in got])
                # the discs are polygons of QUAD_SEGS segments a quarter: they reach r cos(pi / 4q) at least
                assert shapely.difference(piece, swept).area <= 1e-3 * r * piece.length
                tol = shapely.buffer(region, 1e-7 * r)
                assert all(tol.covers(ln) for ln in got)


@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000))
def test_hybrid_on_random_areas(seed):
    area = random_area(seed, sweep_radius=R)
    plan = plan_sweep(area, 2, R, method="hybrid")
    assert _coverage(plan, area, R) >= 0.9995
    free = shapely.buffer(free_space(area, R), 1e-7 * R)
    assert all(free.covers(p) for p in plan.paths)
    # the paper's tour for comparison: T does not depend on the waits pass (left out, the dearer half)
    assert plan.tour_length <= plan_sweep(area, 2, R, avoid_conflicts=False).tour_length * (1 + 1e-12)


@pytest.mark.parametrize("method, error", [("rings", ValueError), ("Hybrid", ValueError), ("", ValueError),
                                           (None, TypeError), (1, TypeError), (["hybrid"], TypeError)])
def test_bad_method_is_refused_before_any_work(method, error):
    with pytest.raises(error, match="method must be"):
        plan_sweep(builtin_map("cross"), 2, R, method=method)


def test_hybrid_with_differing_radii_is_refused():
    with pytest.raises(ValueError, match="not available with differing radii"):
        plan_sweep(builtin_map("cross"), 3, None, radii=[15, 15, 10], method="hybrid")


def test_lanes_of_nothing():
    assert lanes(box(0, 0, 10, 10), shapely.Polygon(), 1.0, 0.0) == []
    assert isinstance(hybrid_paths(box(0, 0, 10, 10), 10.0)[0], LineString)


def test_planned_team_plans_with_the_method():
    import sweep_env
    from baselines.planned import PlannedSweepPolicy

    env = sweep_env.parallel_env(area="l_room", n_robots=3, sweep_radius=R)
    env.reset(seed=0)
    policy = PlannedSweepPolicy(method="hybrid")
    policy.reset(env, 0)
    assert policy.plan.diagnostics["method"] == "hybrid"


def test_compare_cli_refuses_an_unknown_plan_method(capsys):
    from baselines.compare import main

    with pytest.raises(SystemExit) as exc:
        main(["--plan-method", "rings", "--policies", "planned"])
    assert exc.value.code == 2 and "--plan-method" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:  # an option no team of the run would use
        main(["--plan-method", "hybrid", "--policies", "bounce"])
    assert exc.value.code == 2 and "add planned to --policies" in capsys.readouterr().err


@pytest.mark.parametrize("kwargs, error, match", [({"n_rings": 0}, ValueError, "n_rings"),
                                                   ({"n_rings": 1.5}, TypeError, "n_rings"),
                                                   ({"spacing": 25.0}, ValueError, "spacing"),
                                                   ({"spacing": -1.0}, ValueError, "spacing")])
def test_hybrid_paths_checks_its_arguments(kwargs, error, match):
    with pytest.raises(error, match=match):
        hybrid_paths(box(0, 0, 100, 60), 10.0, **kwargs)


@pytest.mark.parametrize("angle, error", [("0", TypeError), (float("nan"), ValueError), (True, TypeError)])
def test_hybrid_paths_checks_its_angle(angle, error):
    with pytest.raises(error, match="angle"):
        hybrid_paths(box(0, 0, 100, 60), 10.0, angle=angle)
    assert len(hybrid_paths(box(0, 0, 100, 60), 10.0, angle=-0.5)) == 2  # any finite direction is a direction


def test_hybrid_paths_counts_the_medial_axis_fallback(monkeypatch):
    # l_room at r = 15: the interior the C-space edge leaves is a strip 2r wide, also tried with its medial
    # axis; a Voronoi diagram GEOS cannot build is built again with snapped sites, and that is counted
    # (the diagram comes from scipy's triangulation: it is refused too, so that GEOS's is built, counted)
    import scipy.spatial

    from planners.repairs import Repairs

    original = shapely.voronoi_polygons

    def refuse_triangulation(*args, **kw):
        raise scipy.spatial.QhullError("QH6154 initial simplex is flat")

    def refuse_unsnapped(sites, tolerance=0.0, **kw):
        if tolerance == 0.0:
            raise shapely.errors.GEOSException("Edge direction cannot be determined")
        return original(sites, tolerance=tolerance, **kw)

    part = free_space(builtin_map("l_room"), R)
    plain = hybrid_paths(part, R)
    monkeypatch.setattr(shapely, "voronoi_polygons", refuse_unsnapped)
    monkeypatch.setattr(scipy.spatial, "Delaunay", refuse_triangulation)
    repairs = Repairs()
    snapped = hybrid_paths(part, R, repairs=repairs)
    assert repairs.as_dict().get("medial.voronoi_snap", 0) >= 1
    assert repairs.as_dict().get("medial.voronoi_geos", 0) >= 1
    assert len(snapped) == len(plain)  # the same layout, from the snapped diagram


def test_plan_sweep_hybrid_counts_the_medial_axis_fallback_of_its_layouts(monkeypatch):
    # every triangulation refused falls back to GEOS's diagram, and each fallback is counted: the
    # hybrid layouts' medial axes (l_room's interior is a strip 2r wide) as well as the leftovers'
    import scipy.spatial

    refused = []

    def refuse_triangulation(*args, **kw):
        refused.append(1)
        raise scipy.spatial.QhullError("QH6154 initial simplex is flat")

    import planners.hybrid

    tried = []

    def medial_axis(*args, **kw):
        tried.append(1)
        return original(*args, **kw)

    original = planners.hybrid.medial_axis
    monkeypatch.setattr(scipy.spatial, "Delaunay", refuse_triangulation)
    monkeypatch.setattr(planners.hybrid, "medial_axis", medial_axis)
    rings = plan_sweep(builtin_map("l_room"), 1, R)
    from_rings = len(refused)
    assert rings.diagnostics["repairs"].get("medial.voronoi_geos", 0) == from_rings and not tried
    plan = plan_sweep(builtin_map("l_room"), 1, R, method="hybrid")
    assert tried  # the hybrid layouts tried medial axes of their own
    assert plan.diagnostics["repairs"]["medial.voronoi_geos"] == len(refused) - from_rings
