"""A sweeping disc does not reach through walls: coverage is credited only where the robot
reaches within the area (the components of capsule & area that meet its segment).

Every test compares the tracker with an independent computation: GEOS's own segment
buffers (``quad_segs=8``, which the tracker's capsules equal), cut to the area, their
components kept by whether they meet the segment, united with ``shapely.union_all``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box

import sweep_env
from areas import builtin_map, coverable_region
from sweep_env.coverage import TiledCoverage, _thin_boundary

Q = 8
WALL = box(0, 0, 200, 100).difference(box(99, 0, 101, 70))  # a thin wall with a doorway above it
BEHIND = box(101, 0, 200, 100)


def reachable(area, start, end, r):
    """The part of the segment's buffer that the disc reaches within ``area`` (united
    with its coverable region, whose polygonised arcs poke past convex wall corners by
    slivers of about 1e-5 r^2)."""
    seg = LineString([start, end]) if np.any(np.asarray(start) != np.asarray(end)) else Point(start)
    ground = shapely.union(area, coverable_region(area, r))
    inside = shapely.intersection(shapely.buffer(seg, r, quad_segs=Q), ground)
    parts = [p for p in shapely.get_parts(inside) if p.geom_type == "Polygon" and p.intersects(seg)]
    return shapely.union_all(parts) if parts else Polygon()


def reachable_union(area, path, r):
    """Per robot, the union of what it reached along ``path`` (T+1, k, 2). As in the
    tracker, a robot standing still sweeps its disc (GEOS's point buffer, the tracker's
    disc before any motion) on the first step only: later it lies in the last capsule."""
    out = []
    for i in range(path.shape[1]):
        pts = path[:, i]
        pieces = [reachable(area, a, b, r) for t, (a, b) in enumerate(zip(pts[:-1], pts[1:], strict=True))
                  if t == 0 or np.any(a != b)]
        out.append(shapely.union_all(pieces))
    return out


def _drive(cov, path):
    """Feed ``path`` (T+1, k, 2) to ``cov``, directions along the motion; the credits."""
    k = path.shape[1]
    direction = np.zeros(k)
    credited = np.zeros(k)
    for a, b in zip(path[:-1], path[1:], strict=True):
        d = b - a
        moving = np.hypot(d[:, 0], d[:, 1]) > 0
        direction = np.where(moving, np.arctan2(d[:, 1], d[:, 0]), direction)
        new, _ = cov.add(a, b, direction)
        credited += new
    return credited


def _line(p, q, n):
    return np.linspace(p, q, n)[:, None, :]


def test_thin_wall_regression_credits_nothing_behind_the_wall():
    # The case: r = 15, one robot driven from (89, 12) to (89, 48), 10 from the wall.
    r = 15.0
    cov = TiledCoverage(WALL, n_robots=1, radius=r)
    path = _line((89.0, 12.0), (89.0, 48.0), 19)
    credited = _drive(cov, path)
    coverable = coverable_region(WALL, r)
    ref = shapely.intersection(reachable_union(WALL, path, r)[0], coverable)
    assert shapely.intersection(cov.swept_geometry(), BEHIND).area == 0.0
    assert cov.covered_area == pytest.approx(ref.area, rel=1e-9)
    assert credited[0] == pytest.approx(ref.area, rel=1e-9)
    assert shapely.symmetric_difference(cov.swept_geometry(), ref).area < 1e-9 * ref.area
    # crediting the whole capsule put 133 units behind the wall: exactly that is not credited
    whole = shapely.intersection(shapely.buffer(LineString([(89, 12), (89, 48)]), r, quad_segs=Q), coverable)
    lost = shapely.intersection(whole, BEHIND).area
    assert lost > 130.0
    assert whole.area - cov.covered_area == pytest.approx(lost, rel=1e-9)
    behind = np.array([[102.0, 30.0], [103.5, 12.0], [103.5, 48.0]])
    assert cov.sample(behind).tolist() == [0.0, 0.0, 0.0]
    assert not cov.covered(behind).any()
    # the per-robot sets follow the same rule
    assert shapely.intersection(cov.robot_swept_geometry(0), BEHIND).area == 0.0
    assert cov.robot_swept_areas()[0] == pytest.approx(cov.covered_area, rel=1e-3)
    assert cov.robot_union_area() == pytest.approx(cov.robot_swept_areas()[0], rel=1e-12)
    assert cov.overlap_area() == 0.0
    assert cov.repairs == {}
    assert cov.reach_cuts > 0


def test_a_disc_reaches_around_a_door_jamb_through_the_doorway():
    r = 15.0
    cov = TiledCoverage(WALL, n_robots=1, radius=r)
    path = _line((88.0, 72.0), (88.0, 86.0), 8)  # beside the wall's end at y = 70
    _drive(cov, path)
    ref = shapely.intersection(reachable_union(WALL, path, r)[0], coverable_region(WALL, r))
    got = cov.swept_geometry()
    assert shapely.symmetric_difference(got, ref).area < 1e-9 * ref.area
    # ground beyond the wall's line, reached around its end through the doorway
    assert shapely.intersection(got, BEHIND).area > 20.0
    assert cov.covered(np.array([[102.0, 80.0]])).tolist() == [True]
    # ...but not what lies below the jamb, behind the wall
    assert cov.covered(np.array([[102.0, 66.0]])).tolist() == [False]
    assert cov.repairs == {}


def test_a_disc_sweeps_around_a_thin_pillar_whole():
    # a disc that meets a pillar on all sides of it still reaches all round it
    r = 10.0
    area = Polygon(box(0, 0, 100, 60).exterior.coords, [box(49, 29, 51, 31).exterior.coords])
    cov = TiledCoverage(area, n_robots=1, radius=r, clearance=0.0)
    path = _line((30.0, 36.5), (70.0, 36.5), 21)
    _drive(cov, path)
    coverable = coverable_region(area, r)
    whole = shapely.intersection(shapely.buffer(LineString([(30, 36.5), (70, 36.5)]), r, quad_segs=Q), coverable)
    assert cov.covered_area == pytest.approx(whole.area, rel=1e-9)
    assert cov.reach_tests > 0 and cov.reach_cuts == 0
    assert cov.repairs == {}


def test_office_corridor_wall_regression():
    # The case: office at r = 20, a robot pressed along the corridor wall.
    env = sweep_env.parallel_env(n_robots=1, area=builtin_map("office"), sweep_radius=20.0)
    _, infos = env.reset(seed=0, options={"start_positions": {"robot_0": (100.0, 95.0)}})
    trail = [infos["robot_0"]["position"]]
    for t in range(55):
        act = np.array([0.2, -1.0] if t < 15 else [1.0, -0.3], np.float32)
        *_, infos = env.step({"robot_0": act})
        trail.append(infos["robot_0"]["position"])
    u = env.unwrapped
    cov = u.coverage_tracker
    assert cov.sample([[120, 69.5]]).tolist() == [0.0]
    path = np.array(trail, dtype=float)[:, None, :]
    ref = shapely.intersection(reachable_union(u.area, path, 20.0)[0], u.coverable)
    assert u.metrics()["covered_area"] == pytest.approx(ref.area, rel=1e-6)
    assert shapely.symmetric_difference(cov.swept_geometry(), ref).area < 1e-6 * ref.area
    # below the corridor wall, more than r from its ends (ground nearer the doorway at
    # x = 190 is reached around the jamb: the brute force agrees)
    assert shapely.intersection(cov.swept_geometry(), box(110, 0, 170, 70)).area == 0.0
    assert u.metrics()["repairs"] == {}


def test_thin_boundary_is_where_a_normal_ray_reenters_within_reach():
    walls = [(99, 101), (120, 125), (150, 150.5)]  # 2, 5 and 0.5 thick
    area = box(0, 0, 200, 100)
    for a, b in walls:
        area = area.difference(box(a, 0, b, 70))
    thin = _thin_boundary(area, 4.0)
    faces = {x for x in (99, 101, 150, 150.5)}
    for x in faces:
        assert thin.intersection(LineString([(x, 1), (x, 69)])).length == pytest.approx(68.0)
    assert thin.intersection(LineString([(120, 1), (120, 69)])).length == 0.0  # 5 > 4: not thin
    assert thin.intersection(LineString([(1, 1), (1, 99)])).length == 0.0  # the outer wall is thick
    # a thick obstacle's corners are not thin; an acute spike's are, near its tip only
    thick = Polygon(box(0, 0, 100, 100).exterior.coords, [box(40, 40, 60, 60).exterior.coords])
    assert _thin_boundary(thick, 4.0).is_empty
    spike = Polygon(box(0, 0, 100, 100).exterior.coords, [[(20, 50), (80, 40), (80, 60)]])
    t = _thin_boundary(spike, 4.0)
    assert t.distance(Point(20, 50)) == 0.0  # the tip
    assert t.distance(Point(50, 45)) > 10.0  # the middle of a long face is 10 thick there


def _walled_area(draw):
    """A room cut by 1-3 thin walls (0.3 to 8 thick) from one side, leaving doorways."""
    w, h = 160.0, 100.0
    area = box(0, 0, w, h)
    for _ in range(draw(st.integers(1, 3))):
        x = draw(st.floats(30, w - 30))
        t = draw(st.floats(0.3, 8.0))
        length = draw(st.floats(30, 80))
        wall = box(x, 0, x + t, length) if draw(st.booleans()) else box(x, h - length, x + t, h)
        cut = area.difference(wall)
        if cut.geom_type == "Polygon":
            area = cut
    if draw(st.booleans()):  # a small pillar
        cx, cy, s = draw(st.floats(20, w - 20)), draw(st.floats(20, h - 20)), draw(st.floats(0.5, 3))
        cut = area.difference(box(cx - s, cy - s, cx + s, cy + s))
        if cut.geom_type == "Polygon" and len(cut.interiors) == len(area.interiors) + 1:
            area = cut
    return area


@st.composite
def walled_episodes(draw):
    area = _walled_area(draw)
    k = draw(st.integers(1, 3))
    r = draw(st.floats(6.0, 16.0))
    steps = draw(st.integers(1, 30))
    free_only = draw(st.booleans())  # robots keep the env's clearance, or go anywhere
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    free = area.buffer(-0.63 * r) if free_only else box(*area.bounds)
    if free.is_empty:
        free = box(*area.bounds)
    shapely.prepare(free)
    x0, y0, x1, y1 = free.bounds
    p = []
    while len(p) < k:
        q = rng.uniform([x0, y0], [x1, y1])
        if shapely.contains_xy(free, *q):
            p.append(q)
    path = [np.array(p)]
    for _ in range(steps):
        stay = rng.random(k) < 0.2
        q = path[-1] + rng.normal(0, 0.3 * r, size=(k, 2)) * ~stay[:, None]
        ok = shapely.contains_xy(free, q[:, 0], q[:, 1])
        path.append(np.where(ok[:, None], q, path[-1]))
    return area, r, np.stack(path)


@settings(max_examples=30, deadline=None)
@given(walled_episodes())
def test_random_walled_episodes_match_a_brute_force_union_of_reachable_parts(ep):
    area, r, path = ep
    k = path.shape[1]
    cov = TiledCoverage(area, n_robots=k, radius=r, tile_size=2.5 * r)
    credited = _drive(cov, path)
    coverable = coverable_region(area, r)
    per_robot = [shapely.intersection(g, coverable) for g in reachable_union(area, path, r)]
    team = shapely.union_all(per_robot)
    tol = 1e-7 * max(1.0, coverable.area)
    assert cov.covered_area == pytest.approx(team.area, abs=tol)
    assert credited.sum() == pytest.approx(team.area, abs=tol)
    assert shapely.symmetric_difference(cov.swept_geometry(), team).area < tol
    assert cov.repairs == {}
    # Per-robot sets: the same rule, in their own polygonisation (trajectory buffers,
    # which differ from the capsules by less than a band along the outline).
    band = r * (1 - math.cos(math.pi / (4 * Q)))
    length = np.hypot(*np.diff(path, axis=0).transpose(2, 0, 1)).sum(axis=0)
    for i in range(k):
        own = cov.robot_swept_geometry(i)
        assert shapely.difference(own, shapely.buffer(per_robot[i], 1.01 * band)).area < tol
        slack = 2.01 * band * (length[i] + math.pi * r)
        assert abs(cov.robot_swept_areas()[i] - per_robot[i].area) < slack


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_segment_the_pre_test_clears_sweeps_its_capsule_whole(seed):
    # Segments at the env's clearance from the walls, many near thin walls and sharp
    # corners: wherever the cheap test clears a capsule, capsule & area is one piece
    # (or pieces that all meet the segment).
    rng = np.random.default_rng(seed)
    area = box(0, 0, 160, 100)
    for x, t in zip(rng.uniform(30, 130, 3), rng.uniform(0.2, 10, 3), strict=True):
        wall = box(x, 0, x + t, rng.uniform(30, 80)) if rng.random() < 0.5 else box(x, rng.uniform(20, 70), x + t, 100)
        cut = area.difference(wall)
        area = cut if cut.geom_type == "Polygon" else area
    spike = Polygon([(20, 50), (70, 44), (70, 56)])  # a sharp corner
    area = area.difference(spike) if area.difference(spike).geom_type == "Polygon" else area
    for r in (8.0, 15.0, 20.0):
        cov = TiledCoverage(area, 1, r)
        free = area.buffer(-0.62 * r)
        x0, y0, x1, y1 = free.bounds
        p0 = rng.uniform([x0, y0], [x1, y1], (1500, 2))
        p0 = p0[shapely.contains_xy(free, p0[:, 0], p0[:, 1])]
        p1 = p0 + rng.normal(0, 0.2 * r, p0.shape)
        inside = shapely.covers(free, shapely.linestrings(np.stack([p0, p1], axis=1)))
        p0, p1 = p0[inside], p1[inside]
        unsafe = cov._unsafe(np.zeros(len(p0), dtype=np.int64), p0, p1)
        clear = np.ones(len(p0), dtype=bool) if unsafe is None else ~unsafe
        assert clear.mean() > 0.2  # the test does clear segments (most, away from thin walls)
        for a, b in zip(p0[clear], p1[clear], strict=True):
            whole = shapely.intersection(shapely.buffer(LineString([a, b]), r, quad_segs=Q),
                                         shapely.union(area, cov.coverable))
            assert reachable(area, a, b, r).area == pytest.approx(whole.area, rel=1e-12, abs=1e-9)
