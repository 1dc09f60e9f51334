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
from areas import coverable_region, disc_area
from sweep_env.coverage import TiledCoverage, capsules

Q = 8


def _reached(swept, ground):
    """What the (capsule, segment) pairs ``swept`` reach within ``ground``: of each capsule,
    the components of ``capsule & ground`` that meet its segment (a disc does not sweep
    through a wall)."""
    pieces = []
    for c, seg in swept:
        inside = shapely.get_parts(shapely.intersection(c, ground))
        pieces += [p for p in inside if p.geom_type == "Polygon" and p.intersects(seg)]
    return shapely.union_all(pieces) if pieces else Polygon()


def _segments(a, b):
    return [LineString([p, q]) if np.any(p != q) else shapely.Point(p) for p, q in zip(a, b, strict=True)]


def _check_robot_sets(cov, path, r, coverable):
    """Each robot's own set holds everything within the inscribed radius of its path (less
    the 1 % of r by which GEOS simplifies a buffer's input line) and nothing beyond r; what
    it reached of the coverable region lies within r of the path too; the per-robot
    metrics are exactly those of these parts."""
    k = path.shape[1]
    sets = []
    for i in range(k):
        pts = path[:, i]
        keep = np.ones(len(pts), dtype=bool)
        keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
        pts = pts[keep]
        traj = LineString(pts) if len(pts) > 1 else shapely.Point(pts[0])
        inner = shapely.buffer(traj, r * (math.cos(math.pi / (4 * Q)) - 0.01) * (1 - 1e-6), quad_segs=64)
        outer = shapely.buffer(traj, r / math.cos(math.pi / 256) * (1 + 1e-6), quad_segs=64)
        own = cov.robot_swept_geometry(i, coverable_only=False)
        tol = 1e-9 * max(1.0, own.area)
        assert shapely.difference(inner, own).area < tol
        assert shapely.difference(own, outer).area < tol
        reached = cov.robot_swept_geometry(i)
        assert shapely.difference(reached, shapely.intersection(outer, coverable)).area < tol
        sets.append(reached)
    tol = 1e-9 * max(1.0, coverable.area)
    assert np.allclose(cov.robot_swept_areas(), [g.area for g in sets], rtol=0, atol=tol)
    multi = shapely.union_all([
        shapely.intersection(sets[i], sets[j]) for i in range(k) for j in range(i)
    ]) if k > 1 else Polygon()
    assert cov.overlap_area() == pytest.approx(multi.area, abs=tol)
    assert cov.robot_union_area() == pytest.approx(shapely.union_all(sets).area, abs=tol)
    return sets


def test_disc_area_is_the_polygonised_disc():
    assert disc_area(15.0, Q) == pytest.approx(shapely.Point(0, 0).buffer(15.0, quad_segs=Q).area,
                                            rel=1e-12)
    assert disc_area(1.0, quad_segs=2) == pytest.approx(2.0 * math.sqrt(2.0) * 1.0, rel=1e-12)


@pytest.mark.parametrize("theta", [0.0, 0.3, 1.0, math.pi / 2, 2.5, -2.0])
def test_capsule_equals_geos_segment_buffer(theta):
    p0 = np.array([10.0, -4.0])
    p1 = p0 + 7.5 * np.array([math.cos(theta), math.sin(theta)])
    mine = capsules([p0], [p1], [theta], 3.0)[0]
    ref = shapely.buffer(LineString([p0, p1]), 3.0, quad_segs=Q)
    assert mine.is_valid
    assert mine.area == pytest.approx(2 * 3.0 * 7.5 + disc_area(3.0, Q), rel=1e-12)
    assert mine.symmetric_difference(ref).area < 1e-9


def test_zero_length_capsule_is_the_disc():
    c = capsules([[1.0, 2.0]], [[1.0, 2.0]], [0.7], 2.0)[0]
    assert c.is_valid and shapely.get_num_coordinates(c) == 4 * Q + 1
    assert c.area == pytest.approx(disc_area(2.0, Q), rel=1e-12)


def test_straight_drive_across_tiles_covers_2rL_plus_disc():
    r = 10.0
    cov = TiledCoverage(box(0, 0, 400, 100), n_robots=1, radius=r)
    assert cov.n_tiles > 4
    xs = np.linspace(30.0, 370.0, 171)  # 170 steps of 2 units, crossing many tile borders
    total = 0.0
    for a, b in zip(xs[:-1], xs[1:], strict=True):
        new, _ = cov.add(np.array([[a, 50.0]]), np.array([[b, 50.0]]), np.zeros(1))
        total += new[0]
    expected = 2 * r * (xs[-1] - xs[0]) + disc_area(r, Q)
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
    assert m["covered_area"] == pytest.approx(2 * 15.0 * L + disc_area(15.0, Q), rel=1e-6)
    assert m["resweep_area"] == pytest.approx(0.0, abs=1e-6 * L * 30)


def test_first_robot_in_index_order_gets_the_credit():
    cov = TiledCoverage(box(0, 0, 200, 200), n_robots=2, radius=10.0)
    s = np.array([[50.0, 100.0], [50.0, 100.0]])
    e = np.array([[90.0, 100.0], [90.0, 100.0]])
    new, overlap = cov.add(s, e, np.zeros(2))
    cap = 2 * 10.0 * 40.0 + disc_area(10.0, Q)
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
        for i, (c, seg) in enumerate(zip(capsules(a, b, direction, r), _segments(a, b), strict=True)):
            caps[i].append((c, seg))
    coverable = coverable_region(area, r)
    ground = shapely.union(area, coverable)  # the polygonised opening pokes past convex corners by slivers
    per_robot = [shapely.intersection(_reached(c, ground), coverable) for c in caps]
    team = shapely.union_all(per_robot)
    tol = 1e-7 * max(1.0, coverable.area)
    assert cov.covered_area == pytest.approx(team.area, abs=tol)
    assert credited.sum() == pytest.approx(team.area, abs=tol)
    assert cov.repairs == {}
    sets = _check_robot_sets(cov, path, r, coverable)
    # the per-robot sets follow the same rule, in their own polygonisation
    length = np.hypot(*np.diff(path, axis=0).transpose(2, 0, 1)).sum(axis=0)
    band = r * (1 - math.cos(math.pi / (4 * Q))) * 2 * (length + math.pi * r)
    assert np.all(np.abs([g.area for g in sets] - np.array([g.area for g in per_robot])) < band + tol)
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


def _walk(area, k, steps, r, seed, step_sd=3.0):
    """Random walks (steps+1, k, 2) and their directions (steps, k) inside the bounds."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = area.bounds
    p = [rng.uniform([x0, y0], [x1, y1], size=(k, 2))]
    dirs = []
    d = np.zeros(k)
    for _ in range(steps):
        stay = rng.random(k) < 0.1
        q = np.clip(p[-1] + rng.normal(0, step_sd, (k, 2)) * ~stay[:, None], [x0, y0], [x1, y1])
        v = q - p[-1]
        d = np.where(np.hypot(v[:, 0], v[:, 1]) > 0, np.arctan2(v[:, 1], v[:, 0]), d)
        p.append(q)
        dirs.append(d.copy())
    return np.stack(p), np.stack(dirs)


def test_per_robot_sets_stay_exact_across_many_folds():
    # 300 steps: the per-robot sets are folded in batches several times on the way
    area = Polygon(box(0, 0, 160, 120).exterior.coords, [box(60, 40, 90, 70).exterior.coords])
    r, k = 8.0, 3
    path, dirs = _walk(area, k, 300, r, seed=5)
    cov = TiledCoverage(area, n_robots=k, radius=r, tile_size=3 * r)
    credited = np.zeros(k)
    caps = [[] for _ in range(k)]
    for t in range(len(dirs)):
        new, _ = cov.add(path[t], path[t + 1], dirs[t])
        credited += new
        segs = _segments(path[t], path[t + 1])
        for i, c in enumerate(capsules(path[t], path[t + 1], dirs[t], r)):
            caps[i].append((c, segs[i]))
    coverable = coverable_region(area, r)
    ground = shapely.union(area, coverable)
    own = [shapely.union_all([c for c, _ in cs]) for cs in caps]
    per_robot = [shapely.intersection(_reached(cs, ground), coverable) for cs in caps]
    team = shapely.union_all(per_robot)
    tol = 1e-7 * coverable.area
    assert cov.covered_area == pytest.approx(team.area, abs=tol)
    assert credited.sum() == pytest.approx(team.area, abs=tol)
    sets = _check_robot_sets(cov, path, r, coverable)
    # the two polygonisations of a robot's swept region differ only in the band between
    # the inscribed and the full radius along its outline
    length = np.hypot(*np.diff(path, axis=0).transpose(2, 0, 1)).sum(axis=0)
    band = r * (1 - math.cos(math.pi / (4 * Q))) * 2 * (length + math.pi * r)
    assert np.all(np.abs(cov.robot_swept_areas_unclipped() - [g.area for g in own]) < band)
    assert np.all(np.abs([g.area for g in sets] - np.array([g.area for g in per_robot])) < band)
    assert 0.3 < cov.coverage < 1.0  # a real, partial sweep
    assert cov.repairs == {}


def test_raster_marks_are_exact_and_samples_agree_with_brute_force():
    area = Polygon(box(0, 0, 150, 100).exterior.coords, [box(50, 30, 80, 60).exterior.coords])
    r, k = 10.0, 2
    path, dirs = _walk(area, k, 120, r, seed=9)
    cov = TiledCoverage(area, n_robots=k, radius=r)
    for t in range(len(dirs)):
        cov.add(path[t], path[t + 1], dirs[t], with_overlap=False)
    coverable = coverable_region(area, r)
    swept = shapely.union_all(capsules(path[:-1].reshape(-1, 2), path[1:].reshape(-1, 2),
                                       dirs.reshape(-1), r))
    grid_box = box(*area.bounds)
    done_region = shapely.union(shapely.intersection(swept, grid_box),
                                shapely.difference(grid_box, coverable))
    h = cov._cell_size
    lo = cov._cell_origin + np.stack(np.unravel_index(np.arange(cov._cells_x * cov._cells_y),
                                               (cov._cells_x, cov._cells_y)), axis=1) * h
    cells = shapely.box(lo[:, 0], lo[:, 1], lo[:, 0] + h[0], lo[:, 1] + h[1])
    inside = shapely.intersects(grid_box, cells) & ~shapely.touches(grid_box, cells)
    marked = cov._cell_done & inside
    assert marked.sum() > 50  # the raster does mark swept ground
    # a marked cell lies wholly in swept or never-coverable ground (up to round-off)
    outside = shapely.area(shapely.difference(cells[marked], done_region))
    assert outside.max() < 1e-9 * h.prod()
    # a cell no capsule met holds nothing swept
    untouched = ~cov._cell_touched & inside
    assert shapely.area(shapely.intersection(cells[untouched], swept)).max() < 1e-9 * h.prod()
    # samples: -1 outside the area, 1 swept or never coverable, 0 work left
    rng = np.random.default_rng(1)
    pts = rng.uniform([-10, -10], [160, 110], size=(2000, 2))
    geo = shapely.points(pts)
    truth = np.where(~shapely.intersects_xy(area, pts[:, 0], pts[:, 1]), -1.0,
                     np.where(shapely.intersects_xy(done_region, pts[:, 0], pts[:, 1]), 1.0, 0.0))
    far = (shapely.distance(done_region.boundary, geo) > 1e-6) & (
        shapely.distance(area.boundary, geo) > 1e-6)
    got = cov.sample(pts)
    assert np.array_equal(got[far], truth[far])
    assert set(np.unique(got)) == {-1.0, 0.0, 1.0}


def test_memory_stays_flat_once_the_area_is_swept():
    import tracemalloc

    area = box(0, 0, 100, 80)
    path, dirs = _walk(area, 2, 3000, 10.0, seed=2, step_sd=2.0)
    cov = TiledCoverage(area, n_robots=2, radius=10.0)
    tracemalloc.start()
    try:
        marks = {}
        for t in range(len(dirs)):
            cov.add(path[t], path[t + 1], dirs[t], with_overlap=False)
            if t + 1 in (1000, 3000):
                cov.robot_swept_areas()  # fold what is recorded
                marks[t + 1] = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert cov.coverage > 0.99
    # a growing record of capsules would take 2 robots * 48 bytes per step here
    assert marks[3000] - marks[1000] < 0.25 * 2000 * 2 * 48


def _reference_rays(origins, angles, seg_a, seg_b, robot_radius, ray_range):
    """Independent numpy ray casting: the closed-form ray/segment and ray/disc hits."""
    k, n = angles.shape
    dx, dy = np.cos(angles), np.sin(angles)  # (k, n)
    best = np.full((k, n), float(ray_range))
    if len(seg_a):
        # Ray o + t*d meets segment a + s*e where t = (a-o) x e / (d x e), s = (a-o) x d / (d x e).
        ex = seg_b[:, 0] - seg_a[:, 0]
        ey = seg_b[:, 1] - seg_a[:, 1]
        ax = seg_a[None, :, 0] - origins[:, None, 0]  # (k, m)
        ay = seg_a[None, :, 1] - origins[:, None, 1]
        num_t = (ax * ey - ay * ex)[:, None, :]  # (k, 1, m): the same for all rays of a robot
        dxx, dyy = dx[:, :, None], dy[:, :, None]
        denom = dxx * ey - dyy * ex  # (k, n, m)
        num_s = ax[:, None, :] * dyy - ay[:, None, :] * dxx
        with np.errstate(divide="ignore", invalid="ignore"):
            t = num_t / denom
            s = num_s / denom
        t[~((t >= 0) & (s >= 0) & (s <= 1))] = np.inf  # parallel rays give nan: no hit
        best = np.minimum(best, t.min(axis=2))
    if k > 1:
        rel = origins[None, :, :] - origins[:, None, :]  # (k, k, 2): centre j seen from i
        proj = dx[:, :, None] * rel[None, :, :, 0].reshape(k, 1, k) + dy[:, :, None] * rel[
            :, :, 1
        ].reshape(k, 1, k)
        d2 = (rel[:, :, 0] ** 2 + rel[:, :, 1] ** 2)[:, None, :]
        disc = proj * proj - (d2 - robot_radius * robot_radius)
        with np.errstate(invalid="ignore"):
            t = proj - np.sqrt(disc)
        t[~((disc >= 0) & (t >= 0))] = np.inf
        t[np.arange(k), :, np.arange(k)] = np.inf
        best = np.minimum(best, t.min(axis=2))
    return best


def test_ray_caster_matches_cast_rays():
    from sweep_env.observations import RayCaster, cast_rays

    rng = np.random.default_rng(3)
    seg_a = rng.uniform(0, 100, (40, 2))  # many out of range of some robots: culling runs
    seg_b = seg_a + rng.normal(0, 15, (40, 2))
    seg_b[0] = seg_a[0] + [10.0, 0.0]  # a ray along +x is parallel to this one
    angles = 2 * math.pi * np.arange(12) / 12
    caster = RayCaster(seg_a, seg_b, 2.0, 30.0, angles=angles)
    for _ in range(20):
        pos = rng.uniform(-20, 120, (4, 2))
        ref = _reference_rays(pos, np.broadcast_to(angles, (4, 12)), seg_a, seg_b, 2.0, 30.0)
        assert np.allclose(caster.cast(pos), ref, rtol=0, atol=1e-9)
        assert np.allclose(cast_rays(pos, np.broadcast_to(angles, (4, 12)), seg_a, seg_b, 2.0, 30.0), ref,
                           rtol=0, atol=1e-9)
        turned = angles[None, :] + rng.uniform(-3, 3, (4, 1))
        assert np.allclose(caster.cast(pos, turned),
                           _reference_rays(pos, turned, seg_a, seg_b, 2.0, 30.0), rtol=0, atol=1e-9)
    assert (caster.cast(rng.uniform(-20, 120, (4, 2))) <= 30.0).all()
    with pytest.raises(ValueError, match="no fixed angles"):
        RayCaster(seg_a, seg_b, 2.0, 30.0).cast(pos)
    with pytest.raises(ValueError, match="ray_range"):
        RayCaster(seg_a, seg_b, 2.0, -1.0)
