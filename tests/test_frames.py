"""Maps far from the origin (UTM-like coordinates) plan and simulate as at the origin (areas.frame).

The planners and the environment work in a local frame whose origin is the map's
lower-left corner, and report in map coordinates. A map moved from the origin to where
its coordinates stay exact (here by (5e5, 4e6)) is then the very same problem: the
same tour, coverage and metrics bit for bit, with every position shifted.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import box

from areas import builtin_map
from areas.frame import FAR, LocalFrame
from planners import plan_boustrophedon, plan_sweep, replan
from planners.frame import ShiftedRouter, plan_to_local, plan_to_map

FAR_AWAY = (5e5, 4e6)
ODD_SHIFT = (512345.678, 4012345.678)


def shifted(geom, d=FAR_AWAY):
    return affinity.translate(geom, *d)


# ---------------------------------------------------------------- the frame
def test_frame_is_the_lower_left_corner_and_exact():
    area = shifted(box(0.125, 0.25, 20.125, 10.25), ODD_SHIFT)
    f = LocalFrame.of(area)
    assert f.origin == area.bounds[:2]
    local = f.to_local(area)
    assert local.bounds[:2] == (0.0, 0.0)
    # exact: the local coordinates are the map's minus the origin, with no rounding
    c = np.asarray(area.exterior.coords)
    np.testing.assert_array_equal(np.asarray(local.exterior.coords), c - np.asarray(f.origin))
    assert (np.asarray(local.exterior.coords) + np.asarray(f.origin) == c).all()


@pytest.mark.parametrize("bounds", [(0, 0, 20, 10), (-10.0, -5.0, 10.0, 5.0), (3.0, 2.0, 23.0, 12.0),
                                    (0.0, 0.0, 1e-3, 1e-3)])
def test_maps_near_the_origin_keep_the_identity_frame(bounds):
    f = LocalFrame.of(tuple(map(float, bounds)))
    assert f.is_identity
    poly = box(*bounds)
    assert f.to_local(poly) is poly and f.to_map(poly) is poly


def test_far_means_beyond_FAR_extents():
    assert LocalFrame.of((FAR * 10.0, 0.0, FAR * 10.0 + 10.0, 10.0)).origin == (FAR * 10.0, 0.0)
    assert LocalFrame.of((FAR * 10.0 - 10.0, 0.0, FAR * 10.0, 10.0)).is_identity
    assert LocalFrame.of((-4e6, -5e5, -4e6 + 20, -5e5 + 10)).origin == (-4e6, -5e5)


# ---------------------------------------------------------------- planners
def _assert_same_plan(far, near, d):
    # T is measured on the tours, which carry map coordinates (rounded to their ulp, ~5e-10); costs are exact
    assert far.tour_length == pytest.approx(near.tour_length, rel=1e-9)
    assert far.makespan == near.makespan
    assert far.costs == near.costs
    for key in ("coverage", "uncovered_area", "coverable_area", "area_bound_tour", "repairs"):
        assert far.diagnostics[key] == near.diagnostics[key], key
    for a, b in zip(far.paths, near.paths, strict=True):
        assert a.is_empty == b.is_empty
        if not a.is_empty:
            np.testing.assert_allclose(np.asarray(a.coords) - np.asarray(d), np.asarray(b.coords), rtol=0, atol=2e-9)
    for a, b in zip(far.tours, near.tours, strict=True):
        np.testing.assert_allclose(a.coords - np.asarray(d), b.coords, rtol=0, atol=2e-9)
        np.testing.assert_array_equal(a.sweeping, b.sweeping)
    assert far.area.equals(shifted(near.area, d))


def test_issue_room_plans_the_same_far_from_the_origin():
    """The issue's case: a 20 x 10 room, r = 0.3, 3 robots gave T = 350.9 at the origin, 378.8 at (5e5, 4e6)."""
    near = plan_sweep(box(0, 0, 20, 10), 3, 0.3)
    far = plan_sweep(shifted(box(0, 0, 20, 10)), 3, 0.3)
    assert near.tour_length == pytest.approx(350.859154, abs=1e-6)
    _assert_same_plan(far, near, FAR_AWAY)
    assert far.diagnostics["repairs"] == {}


def test_builtin_map_far_away_same_plan_and_exports(tmp_path):
    area = builtin_map("l_room")
    near = plan_sweep(area, 3, 15.0)
    far = plan_sweep(shifted(area), 3, 15.0)
    _assert_same_plan(far, near, FAR_AWAY)
    # exports are in map coordinates
    doc = json.loads(far.to_geojson())
    xs = [x for f in doc["features"] if f["geometry"]["type"] == "LineString" for x, _ in f["geometry"]["coordinates"]]
    assert min(xs) >= FAR_AWAY[0] and max(xs) <= FAR_AWAY[0] + 1000
    files = far.to_nav2(tmp_path / "nav2")
    assert str(FAR_AWAY[0])[:3] in files[0].read_text()
    back = type(far).from_json(far.to_json())
    assert back.area.equals(far.area) and back.tour_length == far.tour_length
    # the plan's router answers in map coordinates
    assert isinstance(far.router, ShiftedRouter)
    a, b = far.paths[0].coords[0], far.paths[1].coords[0]
    assert far.router.distance(a, b) == pytest.approx(near.router.distance(near.paths[0].coords[0],
                                                                            near.paths[1].coords[0]), rel=1e-10)
    path = far.router.path(a, b)
    assert path.coords[0] == pytest.approx(a) and path.coords[-1] == pytest.approx(b)


def test_odd_shift_plans_within_the_planners_own_sensitivity():
    """A shift whose map coordinates are rounded: the local map differs from the one at the origin by
    what the input lost (~5e-10), and the planner's discrete choices may follow that (measured up to 0.3 %
    on this room for 1e-10 perturbations at the origin itself): the same plan to within 1 %."""
    near = plan_sweep(box(0, 0, 20, 10), 3, 0.3)
    far = plan_sweep(shifted(box(0, 0, 20, 10), ODD_SHIFT), 3, 0.3)
    assert far.tour_length == pytest.approx(near.tour_length, rel=1e-2)
    assert far.diagnostics["coverage"] >= 0.9995
    assert shapely.contains(shapely.buffer(far.area, 1e-6), far.paths[0])


def test_starts_and_replan_in_map_coordinates():
    area = box(0, 0, 40, 20).difference(box(15, 5, 25, 15))
    starts = np.array([[2.0, 2.0], [38.0, 18.0]])
    near = plan_sweep(area, 2, 1.0, starts=starts, start_clearance=0.5)
    far = plan_sweep(shifted(area), 2, 1.0, starts=starts + FAR_AWAY, start_clearance=0.5)
    _assert_same_plan(far, near, FAR_AWAY)
    assert far.starts == [tuple(s) for s in (starts + FAR_AWAY).tolist()]
    assert far.paths[0].coords[0] == pytest.approx(tuple(starts[0] + FAR_AWAY), abs=1e-9)
    # robot 1 failed half way: robot 0 takes what is left, from where it stands
    prog = [0.5 * p.length for p in near.paths]
    here = np.array([near.paths[0].interpolate(prog[0]).coords[0], near.paths[1].interpolate(prog[1]).coords[0]])
    again_near = replan(near, prog, [0], here)
    again_far = replan(far, prog, [0], here + FAR_AWAY)
    assert again_far.tour_length == pytest.approx(again_near.tour_length, rel=1e-9)
    assert again_far.costs == pytest.approx(again_near.costs, rel=1e-9)
    # (the positions given in map coordinates are rounded there: a path may keep one more, zero-length, vertex)
    for i in (0, -1):
        assert again_far.paths[0].coords[i] == pytest.approx(tuple(np.add(again_near.paths[0].coords[i], FAR_AWAY)),
                                                             abs=1e-8)
    # the failed robot's body as an obstacle, in map coordinates too
    body = [(*here[1], 1.2)]
    blocked_near = replan(near, prog, [0], here, obstacles=body)
    blocked_far = replan(far, prog, [0], here + FAR_AWAY, obstacles=[(*(here[1] + FAR_AWAY), 1.2)])
    assert blocked_far.tour_length == pytest.approx(blocked_near.tour_length, rel=1e-9)
    assert blocked_far.diagnostics["replan"]["blocked_work"] == pytest.approx(
        blocked_near.diagnostics["replan"]["blocked_work"], rel=1e-9, abs=1e-9)
    with pytest.raises(ValueError, match=r"at \(500020, 4000010\)"):  # inside the obstacle, named in map terms
        replan(far, prog, [0], np.array([[20.0, 10.0], here[1]]) + FAR_AWAY)
    # and from a plan read back from JSON (no router: it is built in the local frame)
    read = type(far).from_json(far.to_json())
    assert replan(read, prog, [0], here + FAR_AWAY).tour_length == pytest.approx(again_near.tour_length, rel=1e-9)


def test_boustrophedon_far_away():
    area = builtin_map("cross")
    near = plan_boustrophedon(area, 3, 15.0)
    far = plan_boustrophedon(shifted(area), 3, 15.0)
    assert far.tour_length == pytest.approx(near.tour_length, rel=1e-9) and far.costs == near.costs
    assert far.diagnostics["coverage"] == near.diagnostics["coverage"]
    np.testing.assert_allclose(np.asarray(far.paths[0].coords) - FAR_AWAY, np.asarray(near.paths[0].coords),
                               atol=1e-9)


def test_plan_round_trip_between_frames():
    plan = plan_sweep(box(0, 0, 30, 20), 2, 2.0)
    f = LocalFrame((5e5, 4e6))
    far = plan_to_map(plan, f)
    back = plan_to_local(far, f)
    assert back.router is plan.router
    for a, b in zip(back.paths, plan.paths, strict=True):
        np.testing.assert_allclose(np.asarray(a.coords), np.asarray(b.coords), atol=1e-9)
    xy = [d["xy"] for _, d in far.graph.nodes(data=True)]
    assert min(p[0] for p in xy) >= 5e5 and min(p[1] for p in xy) >= 4e6
    assert plan_to_map(plan, LocalFrame()) is plan


def test_messages_name_map_coordinates():
    with pytest.raises(ValueError, match="500000"):
        plan_sweep(shifted(box(0, 0, 20, 10)), 2, 6.0)
    with pytest.raises(ValueError, match=r"at \(5001\d\.00, \d\.00\)"):
        # two rooms joined by a passage too narrow for the disc: the parts are listed where they are
        two = shifted(box(0, 0, 10, 10).union(box(10, 4, 12, 5)).union(box(12, 0, 22, 10)), (5e4, 0))
        plan_sweep(two, 1, 1.0)


# ---------------------------------------------------------------- environment
def _random_episode(area, steps=120, **kw):
    import sweep_env

    env = sweep_env.parallel_env(area=area, n_robots=3, sweep_radius=15.0, max_cycles=steps, **kw)
    obs, infos = env.reset(seed=3)
    rng = np.random.default_rng(0)
    seen = [(obs, infos)]
    while env.agents:
        obs, _, _, _, infos = env.step({a: rng.uniform(-1, 1, 2) for a in env.agents})
        seen.append((obs, infos))
    return env.unwrapped, seen


def test_env_far_away_same_episode_in_map_coordinates():
    area = builtin_map("cross")
    near, a = _random_episode(area)
    far, b = _random_episode(shifted(area))
    assert far.frame.origin == FAR_AWAY and near.frame.is_identity
    assert far.metrics() == near.metrics()  # bit for bit
    for (oa, ia), (ob, ib) in zip(a, b, strict=True):
        for agent in oa:
            np.testing.assert_array_equal(oa[agent], ob[agent])  # observations are frame-free
            for key in ("position", "observed_position"):
                assert ib[agent][key] == pytest.approx(tuple(np.add(ia[agent][key], FAR_AWAY)), abs=1e-9)
            assert ib[agent]["new_area"] == ia[agent]["new_area"]
    np.testing.assert_allclose(far.positions - FAR_AWAY, near.positions, atol=1e-9)
    assert far.area.equals(shifted(area)) and far.bounds == shifted(area).bounds
    assert far.coverable.symmetric_difference(shifted(near.coverable)).area < 1e-6
    p = far.positions[0]
    assert shapely.contains_xy(far.body_free_space, p[0], p[1])


def test_env_far_away_start_positions_are_map_coordinates():
    import sweep_env

    env = sweep_env.parallel_env(area=shifted(builtin_map("cross")), n_robots=2, sweep_radius=15.0)
    start = {"robot_0": (FAR_AWAY[0] + 100.0, FAR_AWAY[1] + 100.0), "robot_1": (FAR_AWAY[0] + 100.0,
                                                                                FAR_AWAY[1] + 130.0)}
    _, infos = env.reset(seed=0, options={"start_positions": start})
    assert infos["robot_0"]["position"] == start["robot_0"]
    np.testing.assert_array_equal(env.unwrapped.positions, np.array(list(start.values())))
    with pytest.raises(ValueError, match=r"= \(500000, 4000000\) is outside"):
        env.reset(seed=0, options={"start_positions": {"robot_0": FAR_AWAY}})


def test_env_far_away_renders_the_same_frame():
    near, _ = _random_episode(builtin_map("cross"), steps=5, render_mode="rgb_array")
    far, _ = _random_episode(shifted(builtin_map("cross")), steps=5, render_mode="rgb_array")
    np.testing.assert_array_equal(far.render(), near.render())


def test_planned_team_far_away_same_coverage_and_metrics(tmp_path):
    """The planned team (plan, follower, give-way) on a map at (5e5, 4e6): the same run as at the origin."""
    from baselines.episode import run_episode
    from baselines.spec import RunSpec

    area = builtin_map("cross")
    recs = []
    for name, geom in (("near", area), ("far", shifted(area))):
        path = tmp_path / f"{name}.wkt"
        path.write_text(shapely.to_wkt(geom, rounding_precision=-1))
        recs.append(run_episode(RunSpec("planned", str(path), n_robots=3, radius=15.0, seed=0, max_time=120.0)))
    near, far = recs
    assert near["coverage"] >= 0.99
    # the policy steers in map coordinates (its targets rounded to ~5e-10 there): the same run to 1e-7
    for key in ("coverage", "completion_time", "collisions", "steps", "overlap_ratio", "planned_time",
                "path_length_max", "resweep_area"):
        assert far[key] == pytest.approx(near[key], rel=1e-7, abs=1e-9), key
    np.testing.assert_allclose(np.asarray(far["start_positions"]) - FAR_AWAY, near["start_positions"], atol=1e-9)
    assert far["repairs"] == near["repairs"] == {}


@pytest.mark.parametrize("planner", [plan_sweep, plan_boustrophedon])
def test_start_messages_name_map_coordinates(planner):
    with pytest.raises(ValueError, match=r"robot_1 at \(500030, 4000000\)"):
        planner(shifted(box(0, 0, 20, 10)), 2, 1.0, starts=[(500002.0, 4000002.0), (500030.0, 4000000.0)])


@settings(max_examples=8, deadline=None)
@given(st.integers(640, 3840), st.integers(640, 2560), st.floats(0.2, 0.6), st.floats(0.2, 0.6),
       st.integers(100_000, 10_000_000), st.integers(-10_000_000, -100_000), st.sampled_from([1.0, 1.5, 2.5]))
def test_random_rooms_plan_the_same_anywhere(w64, h64, fx, fy, dx, dy, r):
    """Rooms with a pillar, on a 1/64 grid (so that the far coordinates stay exact), moved by whole units
    up to 1e7 in x and down to -1e7 in y: the same plan, shifted."""
    w, h = w64 / 64, h64 / 64
    px, py = round(fx * w * 64) / 64, round(fy * h * 64) / 64
    area = box(0, 0, w, h).difference(box(px, py, px + w / 8, py + h / 8))
    near = plan_sweep(area, 2, r)
    far = plan_sweep(shifted(area, (dx, dy)), 2, r)
    assert far.costs == near.costs
    assert far.tour_length == pytest.approx(near.tour_length, rel=1e-9)
    assert far.diagnostics["coverage"] == near.diagnostics["coverage"]


@pytest.mark.parametrize("policy", ["boustrophedon", "random_walk", "bounce", "spiral", "wall_follow",
                                    "potential_field"])
def test_every_team_far_away_scores_as_at_the_origin(tmp_path, policy):
    from baselines.episode import run_episode
    from baselines.spec import RunSpec

    recs = []
    for name, geom in (("near", builtin_map("cross")), ("far", shifted(builtin_map("cross")))):
        path = tmp_path / f"{name}.wkt"
        path.write_text(shapely.to_wkt(geom, rounding_precision=-1))
        recs.append(run_episode(RunSpec(policy, str(path), n_robots=3, radius=15.0, seed=0, max_time=30.0)))
    near, far = recs
    for key in ("coverage", "collisions", "steps", "overlap_ratio", "path_length_max"):
        assert far[key] == pytest.approx(near[key], rel=1e-7, abs=1e-9), key
