"""Exact coverage: capsules, tiles, credits, overlap, point queries, recomputation."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Polygon, box

import sweep_env
from sweep_env.coverage import TiledCoverage, capsules, coverable_region, disc_area

Q = 8


def test_disc_area_is_the_polygonised_disc():
    assert disc_area(15.0) == pytest.approx(shapely.Point(0, 0).buffer(15.0, quad_segs=Q).area,
                                            rel=1e-12)
    assert disc_area(1.0, quad_segs=2) == pytest.approx(2.0 * math.sqrt(2.0) * 1.0, rel=1e-12)


@pytest.mark.parametrize("theta", [0.0, 0.3, 1.0, math.pi / 2, 2.5, -2.0])
def test_capsule_equals_geos_segment_buffer(theta):
    p0 = np.array([10.0, -4.0])
    p1 = p0 + 7.5 * np.array([math.cos(theta), math.sin(theta)])
    mine = capsules([p0], [p1], [theta], 3.0)[0]
    ref = shapely.buffer(LineString([p0, p1]), 3.0, quad_segs=Q)
    assert mine.is_valid
    assert mine.area == pytest.approx(2 * 3.0 * 7.5 + disc_area(3.0), rel=1e-12)
    assert mine.symmetric_difference(ref).area < 1e-9


def test_zero_length_capsule_is_the_disc():
    c = capsules([[1.0, 2.0]], [[1.0, 2.0]], [0.7], 2.0)[0]
    assert c.is_valid and shapely.get_num_coordinates(c) == 4 * Q + 1
    assert c.area == pytest.approx(disc_area(2.0), rel=1e-12)


def test_straight_drive_across_tiles_covers_2rL_plus_disc():
    r = 10.0
    cov = TiledCoverage(box(0, 0, 400, 100), n_robots=1, radius=r)
    assert cov.n_tiles > 4
    xs = np.linspace(30.0, 370.0, 171)  # 170 steps of 2 units, crossing many tile borders
    total = 0.0
    for a, b in zip(xs[:-1], xs[1:], strict=True):
        new, _ = cov.add(np.array([[a, 50.0]]), np.array([[b, 50.0]]), np.zeros(1))
        total += new[0]
    expected = 2 * r * (xs[-1] - xs[0]) + disc_area(r)
    assert cov.covered_area == pytest.approx(expected, rel=1e-9)
    assert total == pytest.approx(expected, rel=1e-9)
    assert cov.robot_swept_areas()[0] == pytest.approx(expected, rel=1e-9)
    assert cov.overlap_area() == pytest.approx(0.0, abs=1e-9)


def test_straight_drive_in_the_env_covers_2rL_plus_disc():
    env = sweep_env.parallel_env(n_robots=1, area=box(0, 0, 300, 100))
    env.reset(seed=0, options={"start_positions": {"robot_0": (40.0, 50.0)}})
    for _ in range(100):
        env.step({"robot_0": np.array([1.0, 0.0], dtype=np.float32)})
    m = env.unwrapped.metrics()
    L = 200.0
    assert m["path_lengths"][0] == pytest.approx(L, rel=1e-6)
    assert m["covered_area"] == pytest.approx(2 * 15.0 * L + disc_area(15.0), rel=1e-6)
    assert m["resweep_area"] == pytest.approx(0.0, abs=1e-6 * L * 30)


def test_first_robot_in_index_order_gets_the_credit():
    cov = TiledCoverage(box(0, 0, 200, 200), n_robots=2, radius=10.0)
    s = np.array([[50.0, 100.0], [50.0, 100.0]])
    e = np.array([[90.0, 100.0], [90.0, 100.0]])
    new, overlap = cov.add(s, e, np.zeros(2))
    cap = 2 * 10.0 * 40.0 + disc_area(10.0)
    assert new[0] == pytest.approx(cap, rel=1e-9) and new[1] == pytest.approx(0.0, abs=1e-9)
    assert overlap[0] == pytest.approx(0.0, abs=1e-9)
    assert overlap[1] == pytest.approx(cap, rel=1e-9)
    assert cov.overlap_area() == pytest.approx(cap, rel=1e-9)


def test_standing_still_sweeps_nothing_new():
    cov = TiledCoverage(box(0, 0, 200, 200), n_robots=1, radius=10.0)
    cov.add(np.array([[50.0, 50.0]]), np.array([[60.0, 50.0]]), np.zeros(1))
    before = cov.covered_area
    new, _ = cov.add(np.array([[60.0, 50.0]]), np.array([[60.0, 50.0]]), np.zeros(1))
    assert new[0] == 0.0 and cov.covered_area == before


def _random_area(draw):
    w = draw(st.floats(60, 200))
    h = draw(st.floats(60, 200))
    n_holes = draw(st.integers(0, 3))
    holes = []
    for _ in range(n_holes):
        cx = draw(st.floats(0.2 * w, 0.8 * w))
        cy = draw(st.floats(0.2 * h, 0.8 * h))
        s = draw(st.floats(3, 0.15 * min(w, h)))
        hole = box(cx - s, cy - s, cx + s, cy + s)
        if all(not hole.buffer(1.0, quad_segs=Q).intersects(o) for o in holes):
            holes.append(hole)
    return Polygon(box(0, 0, w, h).exterior.coords, [o.exterior.coords for o in holes])


@st.composite
def episodes(draw):
    area = _random_area(draw)
    k = draw(st.integers(1, 3))
    r = draw(st.floats(3.0, 12.0))
    steps = draw(st.integers(1, 25))
    x0, y0, x1, y1 = area.bounds
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    p = rng.uniform([x0, y0], [x1, y1], size=(k, 2))
    path = [p]
    for _ in range(steps):
        stay = rng.random(k) < 0.2
        step = rng.normal(0, 4.0, size=(k, 2)) * ~stay[:, None]
        path.append(path[-1] + step)
    return area, r, np.stack(path)  # (T+1, k, 2)


@settings(max_examples=25, deadline=None)
@given(episodes())
def test_tiles_match_a_brute_force_union(ep):
    area, r, path = ep
    k = path.shape[1]
    cov = TiledCoverage(area, n_robots=k, radius=r, tile_size=2.5 * r)
    direction = np.zeros(k)
    caps = [[] for _ in range(k)]
    credited = np.zeros(k)
    for a, b in zip(path[:-1], path[1:], strict=True):
        d = b - a
        moving = np.hypot(d[:, 0], d[:, 1]) > 0
        direction = np.where(moving, np.arctan2(d[:, 1], d[:, 0]), direction)
        new, _ = cov.add(a, b, direction)
        credited += new
        for i, c in enumerate(capsules(a, b, direction, r)):
            caps[i].append(c)
    coverable = coverable_region(area, r, Q)
    per_robot = [shapely.intersection(shapely.union_all(c), coverable) for c in caps]
    team = shapely.union_all(per_robot)
    tol = 1e-7 * max(1.0, coverable.area)
    assert cov.covered_area == pytest.approx(team.area, abs=tol)
    assert credited.sum() == pytest.approx(team.area, abs=tol)
    assert np.allclose(cov.robot_swept_areas(), [g.area for g in per_robot], atol=tol)
    multi = shapely.union_all([
        shapely.intersection(per_robot[i], per_robot[j]) for i in range(k) for j in range(i)
    ]) if k > 1 else Polygon()
    assert cov.overlap_area() == pytest.approx(multi.area, abs=tol)
    # point queries agree with the brute force away from boundaries
    rng = np.random.default_rng(0)
    x0, y0, x1, y1 = area.bounds
    pts = rng.uniform([x0, y0], [x1, y1], size=(300, 2))
    far = shapely.distance(team.boundary, shapely.points(pts)) > 1e-6 if not team.is_empty else \
        np.ones(len(pts), bool)
    truth = shapely.intersects_xy(team, pts[:, 0], pts[:, 1])
    assert np.array_equal(cov.covered(pts)[far], truth[far])


def test_coverage_matches_recomputation_from_reported_positions():
    env = sweep_env.parallel_env(n_robots=3, max_cycles=10_000)
    _, infos = env.reset(seed=4)
    rng = np.random.default_rng(4)
    trail = [np.array([infos[a]["position"] for a in env.possible_agents])]
    heading = rng.uniform(-math.pi, math.pi, 3)
    for _ in range(250):
        heading += rng.normal(0, 0.3, 3)
        act = {a: np.array([math.cos(heading[i]), math.sin(heading[i])], np.float32)
               for i, a in enumerate(env.possible_agents)}
        *_, infos = env.step(act)
        trail.append(np.array([infos[a]["position"] for a in env.possible_agents]))
    trail = np.stack(trail)
    segs = [LineString([a, b]) if not np.array_equal(a, b) else shapely.Point(a)
            for i in range(3) for a, b in zip(trail[:-1, i], trail[1:, i], strict=True)]
    swept = shapely.union_all(shapely.buffer(np.array(segs), 15.0, quad_segs=Q))
    coverable = env.unwrapped.coverable
    truth = shapely.intersection(swept, coverable).area
    m = env.unwrapped.metrics()
    assert m["covered_area"] == pytest.approx(truth, rel=1e-6)
    assert m["coverage"] == pytest.approx(truth / coverable.area, rel=1e-6)


def test_swept_geometry_and_patch_agree():
    env = sweep_env.parallel_env(n_robots=1, area=box(0, 0, 200, 200))
    env.reset(seed=0, options={"start_positions": {"robot_0": (100.0, 100.0)}})
    for _ in range(10):
        obs, *_ = env.step({"robot_0": np.array([1.0, 0.0], np.float32)})
    u = env.unwrapped
    geom = u.coverage_tracker.swept_geometry()
    assert geom.area == pytest.approx(u.metrics()["covered_area"], rel=1e-9)
    patch = obs["robot_0"][u.observation_layout["patch"]].reshape(9, 9)
    # the robot is at (120, 100); patch rows run along +x, samples 11.25 apart over +-45
    assert patch[4, 4] == 1.0  # under the robot: swept
    assert patch[1, 4] == 1.0  # 33.75 behind: on the swept strip, which starts at x = 85
    assert patch[0, 4] == 0.0  # 45 behind: before the start
    assert patch[8, 4] == 0.0  # 45 ahead: not yet
    assert patch[4, 0] == 0.0  # 45 to the side: outside the 15-wide strip
    env.reset(options={"start_positions": {"robot_0": (24.5, 24.5)}})
    obs, *_ = env.step({"robot_0": np.array([0.0, 0.0], np.float32)})
    patch = obs["robot_0"][u.observation_layout["patch"]].reshape(9, 9)
    assert patch[0, 0] == -1.0  # (-20.5, -20.5): outside the area
    assert patch[2, 2] == 1.0  # (2, 2): inside, but in a corner no disc reaches
    assert patch[3, 4] == 1.0  # (13.25, 24.5): 11.25 from the start, swept
    assert patch[3, 3] == 0.0  # (13.25, 13.25): 15.9 from the start, not swept
    assert patch[8, 8] == 0.0  # (69.5, 69.5): still to sweep


def test_unicycle_patch_and_rays_turn_with_the_robot():
    env = sweep_env.parallel_env(n_robots=1, area=box(0, 0, 200, 200), kinematics="unicycle")
    env.reset(seed=0, options={"start_positions": {"robot_0": (100.0, 60.0)},
                               "start_headings": {"robot_0": math.pi / 2}})
    for _ in range(10):  # drive 20 north
        obs, *_ = env.step({"robot_0": np.array([1.0, 0.0], np.float32)})
    u = env.unwrapped
    patch = obs["robot_0"][u.observation_layout["patch"]].reshape(9, 9)
    assert patch[1, 4] == 1.0  # 33.75 behind (south): swept
    assert patch[8, 4] == 0.0  # 45 ahead (north): not yet
    rays = obs["robot_0"][u.observation_layout["rays"]] * (4 * 15.0)
    # ray 0 points ahead (north): the wall at y = 200 is 120 away, beyond the 60 range
    assert rays[0] == pytest.approx(60.0)
    # ray 8 points behind (south): the wall at y = 0 is 80 away, beyond range too;
    # ray 4 points left (west): the wall at x = 0 is 100 away
    assert rays[4] == pytest.approx(60.0)
    env.reset(options={"start_positions": {"robot_0": (30.0, 100.0)},
                       "start_headings": {"robot_0": math.pi}})
    obs, *_ = env.step({"robot_0": np.array([0.0, 0.0], np.float32)})
    rays = obs["robot_0"][u.observation_layout["rays"]] * (4 * 15.0)
    assert rays[0] == pytest.approx(30.0, rel=1e-6)  # ahead is west: the wall at x = 0
    assert rays[8] == pytest.approx(60.0)  # behind is east: open room
