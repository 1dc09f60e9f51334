"""Mixed teams in the environment: per-robot speed, sweep radius and body radius.

Exact coverage against a shapely reference with each robot's own radius, the coverable
region of a mixed team, speeds honoured by the physics, bodies and rays at their own
radii, the ``ability`` block, PettingZoo's API suite, determinism, a uniform team given
as sequences identical to one given numbers, errors, metrics, rendering, and the
harness/CLI plumbing (``RunSpec.speeds``/``radii``, ``sweep-compare --speeds/--radii``).
"""

from __future__ import annotations

import hashlib
import math
import warnings

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from pettingzoo.test import api_test, parallel_api_test
from shapely.geometry import LineString, Polygon, box

import sweep_env
from areas import coverable_region, disc_area, free_space
from baselines import compare
from baselines.episode import run_episode
from baselines.records import RECORD_KEYS
from baselines.spec import RunSpec
from sweep_env.coverage import TiledCoverage, capsules, per_robot, team_coverable_region
from sweep_env.observations import OBS_BLOCKS, RayCaster, cast_rays

Q = 8
ALL_BLOCKS = (*OBS_BLOCKS, "ability")
MIXED = {"n_robots": 3, "max_speed": [20.0, 20.0, 10.0], "sweep_radius": [15.0, 15.0, 10.0]}


def _quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", category=DeprecationWarning)
        return fn(*args, **kwargs)


def _segments(a, b):
    return [LineString([p, q]) if np.any(p != q) else shapely.Point(p) for p, q in zip(a, b, strict=True)]


def _reached(swept, ground):
    """Of each (capsule, segment), the components of ``capsule & ground`` that meet the segment."""
    pieces = []
    for c, seg in swept:
        inside = shapely.get_parts(shapely.intersection(c, ground))
        pieces += [p for p in inside if p.geom_type == "Polygon" and p.intersects(seg)]
    return shapely.union_all(pieces) if pieces else Polygon()


# ------------------------------------------------------------ exact coverage
@st.composite
def mixed_episodes(draw):
    w, h = draw(st.floats(60, 200)), draw(st.floats(60, 200))
    holes = []
    for _ in range(draw(st.integers(0, 3))):
        cx, cy = draw(st.floats(0.2 * w, 0.8 * w)), draw(st.floats(0.2 * h, 0.8 * h))
        s = draw(st.floats(3, 0.15 * min(w, h)))
        hole = box(cx - s, cy - s, cx + s, cy + s)
        if all(not hole.buffer(1.0, quad_segs=Q).intersects(o) for o in holes):
            holes.append(hole)
    area = Polygon(box(0, 0, w, h).exterior.coords, [o.exterior.coords for o in holes])
    k = draw(st.integers(2, 4))
    radii = [draw(st.sampled_from([3.0, 5.5, 8.0, 12.0])) for _ in range(k)]
    steps = draw(st.integers(1, 25))
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    x0, y0, x1, y1 = area.bounds
    path = [rng.uniform([x0, y0], [x1, y1], size=(k, 2))]
    for _ in range(steps):
        stay = rng.random(k) < 0.2
        path.append(path[-1] + rng.normal(0, 4.0, size=(k, 2)) * ~stay[:, None])
    return area, np.array(radii), np.stack(path)


@settings(max_examples=25, deadline=None)
@given(mixed_episodes())
def test_mixed_radii_coverage_matches_a_shapely_reference(ep):
    """Team coverage, each robot's credit and the per-robot sets, with every capsule at its
    robot's own radius, against a brute-force shapely union."""
    area, radii, path = ep
    k = len(radii)
    cov = TiledCoverage(area, n_robots=k, radius=radii, tile_size=2.5 * radii.min())
    direction = np.zeros(k)
    caps = [[] for _ in range(k)]
    credited = np.zeros(k)
    for a, b in zip(path[:-1], path[1:], strict=True):
        d = b - a
        moving = np.hypot(d[:, 0], d[:, 1]) > 0
        direction = np.where(moving, np.arctan2(d[:, 1], d[:, 0]), direction)
        new, overlap = cov.add(a, b, direction)
        assert np.all(new >= 0) and np.all(overlap >= 0)
        credited += new
        for i, (c, seg) in enumerate(zip(capsules(a, b, direction, radii), _segments(a, b), strict=True)):
            assert c.equals_exact(capsules(a[i:i + 1], b[i:i + 1], direction[i:i + 1], radii[i])[0], 0.0)
            caps[i].append((c, seg))
    coverable = shapely.union_all([coverable_region(area, r) for r in set(radii.tolist())])
    assert cov.coverable_area == pytest.approx(coverable.area, rel=1e-12)
    ground = shapely.union(area, coverable)
    per = [shapely.intersection(_reached(c, ground), coverable) for c in caps]
    team = shapely.union_all(per)
    tol = 1e-7 * max(1.0, coverable.area)
    assert cov.covered_area == pytest.approx(team.area, abs=tol)
    assert credited.sum() == pytest.approx(team.area, abs=tol)
    assert cov.swept_geometry().symmetric_difference(team).area < tol
    assert cov.repairs == {}
    # each robot's own set lies within its own radius of its path and holds its inscribed band
    for i in range(k):
        pts = path[:, i]
        keep = np.ones(len(pts), dtype=bool)
        keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
        pts = pts[keep]
        traj = LineString(pts) if len(pts) > 1 else shapely.Point(pts[0])
        r = radii[i]
        inner = shapely.buffer(traj, r * (math.cos(math.pi / (4 * Q)) - 0.01) * (1 - 1e-6), quad_segs=64)
        outer = shapely.buffer(traj, r / math.cos(math.pi / 256) * (1 + 1e-6), quad_segs=64)
        own = cov.robot_swept_geometry(i, coverable_only=False)
        assert shapely.difference(inner, own).area < 1e-9 * max(1.0, own.area)
        assert shapely.difference(own, outer).area < 1e-9 * max(1.0, own.area)


def test_the_coverable_region_of_a_mixed_team_is_what_some_robot_can_touch():
    # a 20-wide dead-end corridor: a disc of r = 15 cannot enter it, one of r = 8 can
    area = shapely.union(box(0, 0, 200, 100), box(200, 40, 260, 60)).normalize()
    area = Polygon(area.exterior.coords)
    wide, narrow = coverable_region(area, 15.0), coverable_region(area, 8.0)
    team = team_coverable_region(area, [15.0, 8.0])
    assert team.equals(shapely.union(wide, narrow))
    assert team_coverable_region(area, [15.0, 15.0]).equals(wide)  # uniform: exactly the one region
    assert team.area > wide.area + 0.9 * 60 * 16  # the corridor is coverable by the narrow robot
    env = sweep_env.parallel_env(area=area, n_robots=2, sweep_radius=[15.0, 8.0])
    env.reset(seed=0)
    sim = env.unwrapped
    assert sim.area.equals(area)
    assert sim.coverable.equals(team_coverable_region(sim.area, [15.0, 8.0]))
    assert sim.metrics()["coverable_area"] == pytest.approx(team.area, rel=1e-9)


def test_a_team_that_sweeps_everything_it_can_reaches_full_coverage():
    """Each robot drives along the boundary rings of its own free space and along lanes
    2 r_i * 0.9 apart inside it: the capsules reach all of the team's coverable region."""
    area = Polygon(shapely.union(box(0, 0, 200, 100), box(200, 40, 260, 60)).exterior.coords)
    radii = np.array([15.0, 8.0])
    cov = TiledCoverage(area, 2, radii)
    for i, r in enumerate(radii):
        free = free_space(area, r)
        lines = [np.asarray(ring.coords) for part in getattr(free, "geoms", [free])
                 for ring in (part.exterior, *part.interiors)]
        x0, y0, x1, y1 = free.bounds
        for y in np.arange(y0, y1, 1.8 * r):
            lane = shapely.intersection(free, LineString([(x0 - 1, y), (x1 + 1, y)]))
            lines += [np.asarray(g.coords) for g in shapely.get_parts(lane) if g.geom_type == "LineString"]
        for pts in lines:
            for a, b in zip(pts[:-1], pts[1:], strict=True):
                if np.all(a == b):
                    continue
                s = np.zeros((2, 2))
                e = np.zeros((2, 2))
                s[i], e[i] = a, b
                s[1 - i] = e[1 - i] = (100.0, 50.0)  # the other robot stands still
                d = np.zeros(2)
                d[i] = math.atan2(b[1] - a[1], b[0] - a[0])
                cov.add(s, e, d, with_overlap=False)
    assert cov.coverage > 1 - 2e-4  # polygonisation only: the discs' chords against the region's
    narrow_only = shapely.difference(team_coverable_region(area, radii), coverable_region(area, 15.0))
    assert narrow_only.area > 500
    assert cov.covered(np.array([[240.0, 50.0]])).tolist() == [True]


def test_env_coverage_matches_recomputation_with_each_robots_radius():
    env = sweep_env.parallel_env(**MIXED, max_cycles=10_000)
    _, infos = env.reset(seed=4)
    rng = np.random.default_rng(4)
    trail = [np.array([infos[a]["position"] for a in env.possible_agents])]
    heading = rng.uniform(-math.pi, math.pi, 3)
    for _ in range(200):
        heading += rng.normal(0, 0.3, 3)
        *_, infos = env.step({a: np.array([math.cos(heading[i]), math.sin(heading[i])], np.float32)
                              for i, a in enumerate(env.possible_agents)})
        trail.append(np.array([infos[a]["position"] for a in env.possible_agents]))
    trail = np.stack(trail)
    radii = MIXED["sweep_radius"]
    swept = shapely.union_all([
        shapely.buffer(LineString([a, b]) if not np.array_equal(a, b) else shapely.Point(a), radii[i], quad_segs=Q)
        for i in range(3) for a, b in zip(trail[:-1, i], trail[1:, i], strict=True)])
    sim = env.unwrapped
    truth = shapely.intersection(swept, sim.coverable).area
    m = sim.metrics()
    assert m["covered_area"] == pytest.approx(truth, rel=1e-6)
    assert m["coverage"] == pytest.approx(truth / sim.coverable.area, rel=1e-6)
    # one robot alone sweeps no overlap; straight driving resweeps nothing
    assert m["overlap_ratio"] >= -1e-12 and m["resweep_area"] >= -1e-6


def test_resweep_and_swept_areas_use_each_robots_radius():
    env = sweep_env.parallel_env(area=box(0, 0, 300, 200), n_robots=2, sweep_radius=[15.0, 6.0], max_speed=[20.0, 10.0])
    env.reset(seed=0, options={"start_positions": {"robot_0": (40.0, 50.0), "robot_1": (40.0, 150.0)}})
    for _ in range(20):
        env.step({a: np.array([1.0, 0.0], np.float32) for a in env.agents})
    m = env.unwrapped.metrics()
    assert m["path_lengths"] == pytest.approx([40.0, 20.0], abs=1e-9)
    expect = [2 * 15.0 * 40.0 + disc_area(15.0, Q), 2 * 6.0 * 20.0 + disc_area(6.0, Q)]
    assert env.unwrapped.coverage_tracker.robot_swept_areas() == pytest.approx(expect, rel=1e-9)
    assert m["covered_area"] == pytest.approx(sum(expect), rel=1e-9)
    assert abs(m["resweep_area"]) < 1e-6 * sum(expect)


# ------------------------------------------------------------ physics and sensing
@pytest.mark.parametrize("kinematics", ["omni", "unicycle"])
def test_a_robot_of_half_the_speed_moves_half_as_far(kinematics):
    env = sweep_env.parallel_env(area=box(0, 0, 400, 200), n_robots=2, max_speed=[20.0, 10.0],
                                 kinematics=kinematics)
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 50.0), "robot_1": (50.0, 150.0)},
                               "start_headings": {"robot_0": 0.0, "robot_1": 0.0}})
    for _ in range(25):
        obs, *_ = env.step({a: np.array([1.0, 0.0], np.float32) for a in env.agents})
    moved = env.unwrapped.positions - np.array([[50.0, 50.0], [50.0, 150.0]])
    assert moved[:, 0] == pytest.approx([50.0, 25.0], abs=1e-6)
    assert np.abs(moved[:, 1]).max() < 1e-6
    assert env.unwrapped.metrics()["blocked_distance"] == pytest.approx(0.0, abs=1e-6)
    # the velocity block is in units of each robot's own max speed: both drive at full speed
    vel = env.unwrapped.observation_layout["velocity"]
    if kinematics == "omni":
        assert obs["robot_0"][vel].tolist() == pytest.approx([1.0, 0.0], abs=1e-6)
        assert obs["robot_1"][vel].tolist() == pytest.approx([1.0, 0.0], abs=1e-6)


def test_bodies_have_their_own_radius_against_walls_robots_and_rays():
    env = sweep_env.parallel_env(area=box(0, 0, 200, 100), n_robots=2, sweep_radius=[15.0, 10.0],
                                 robot_radius=[9.0, 4.0])
    sim = env.unwrapped
    env.reset(seed=0, options={"start_positions": {"robot_0": (100.0, 30.0), "robot_1": (100.0, 70.0)}})
    for _ in range(40):  # both drive down into the wall
        env.step({a: np.array([0.0, -1.0], np.float32) for a in env.agents})
    wall = sim._physics.wall_thickness
    assert wall == pytest.approx(0.05 * 4.0)
    slop = sim._physics.space.collision_slop
    y = sim.positions[:, 1]
    assert y[0] == pytest.approx(9.0 + wall, abs=2 * slop)
    # robot_1 stops on top of robot_0: centres 9 + 4 apart
    assert y[1] - y[0] == pytest.approx(13.0, abs=2 * slop)
    assert sim._physics.robot_radii.tolist() == [9.0, 4.0]
    # rays meet each other robot's disc at its own radius
    a, b = np.array([[0.0, -100.0]]), np.array([[0.0, 100.0]])
    caster = RayCaster(a, b, [9.0, 4.0], 50.0, angles=np.array([0.0]))
    origins = np.array([[-40.0, 0.0], [-20.0, 0.0]])
    d = caster.cast(origins)
    assert d[:, 0].tolist() == pytest.approx([20.0 - 4.0, 20.0], abs=1e-12)  # robot_0 sees robot_1's 4-disc
    assert cast_rays(origins, np.zeros((2, 1)), a, b, [9.0, 4.0], 50.0)[:, 0].tolist() == pytest.approx(d[:, 0])


def test_start_positions_respect_each_robots_own_body():
    area = box(0, 0, 100, 100)
    env = sweep_env.parallel_env(area=area, n_robots=2, sweep_radius=[15.0, 10.0], robot_radius=[9.0, 4.0])
    sim = env.unwrapped
    env.reset(seed=1, options={"start_positions": {"robot_1": (5.0, 5.0)}})  # fits the small body only
    with pytest.raises(ValueError, match="robot_0.*outside the robot's free space"):
        env.reset(seed=1, options={"start_positions": {"robot_0": (5.0, 5.0)}})
    with pytest.raises(ValueError, match="sum of their robot radii = 13"):
        env.reset(seed=1, options={"start_positions": {"robot_0": (50.0, 50.0), "robot_1": (50.0, 62.0)}})
    env.reset(seed=1, options={"start_positions": {"robot_0": (50.0, 50.0), "robot_1": (50.0, 63.5)}})
    assert sim.robot_free_space("robot_1").area > sim.robot_free_space(0).area == sim.body_free_space.area
    for seed in range(20):  # random starts: each in its own free space, bodies apart
        env.reset(seed=seed)
        p = sim.positions
        assert all(shapely.contains_xy(sim.robot_free_space(i), *p[i]) for i in range(2))
        assert np.hypot(*(p[0] - p[1])) >= 13.0


# ------------------------------------------------------------ spaces and the ability block
def test_ability_block_bounds_and_values():
    env = sweep_env.parallel_env(**MIXED, obs_blocks=ALL_BLOCKS)
    obs, _ = env.reset(seed=0)
    sim = env.unwrapped
    sl = sim.observation_layout["ability"]
    assert sl == slice(sim.observation_spec.size - 2, sim.observation_spec.size)
    space = env.observation_space("robot_0")
    assert all(env.observation_space(a) is space for a in env.possible_agents)
    assert all(env.action_space(a) is env.action_space("robot_0") for a in env.possible_agents)
    assert space.low[sl].tolist() == [0.0, 0.0] and space.high[sl].tolist() == [1.0, 1.0]
    assert np.isfinite(space.low).all() and np.isfinite(space.high).all()
    rows = np.array([obs[a][sl] for a in env.possible_agents])
    assert rows.ravel().tolist() == pytest.approx([1.0, 1.0, 1.0, 1.0, 0.5, 10.0 / 15.0])
    for _ in range(5):
        obs, *_ = env.step({a: env.action_space(a).sample() for a in env.agents})
        assert all(space.contains(o) for o in obs.values())
        assert np.array([obs[a][sl] for a in env.possible_agents]).tolist() == rows.tolist()
    # off by default, and the other blocks keep their layout when it is on
    plain = sweep_env.parallel_env(**MIXED)
    assert "ability" not in plain.unwrapped.observation_layout
    assert {k: v for k, v in sim.observation_layout.items() if k != "ability"} == plain.unwrapped.observation_layout
    uniform = sweep_env.parallel_env(n_robots=2, obs_blocks=("ability",))
    obs, _ = uniform.reset(seed=0)
    assert obs["robot_1"].tolist() == [1.0, 1.0]


def test_unwrapped_attributes_of_a_mixed_team():
    env = sweep_env.parallel_env(**MIXED, robot_radius=[9.0, 5.0, 6.0])
    sim = env.unwrapped
    assert sim.max_speeds.tolist() == [20.0, 20.0, 10.0] and sim.max_speeds.shape == (3,)
    assert sim.sweep_radii.tolist() == [15.0, 15.0, 10.0]
    assert sim.robot_radii.tolist() == [9.0, 5.0, 6.0]
    assert (sim.sweep_radius, sim.robot_radius, sim.max_speed) == (10.0, 9.0, 20.0)
    assert sim.mixed_team
    sim.max_speeds[0] = 1.0  # a copy
    assert sim.max_speeds[0] == 20.0
    default = sweep_env.parallel_env(n_robots=3, sweep_radius=[15.0, 15.0, 10.0]).unwrapped
    assert default.robot_radii.tolist() == pytest.approx([9.0, 9.0, 6.0])
    # the default speed is 4/3 of the largest sweep radius per second, for every robot
    assert default.max_speeds.tolist() == [20.0, 20.0, 20.0]
    assert not sweep_env.parallel_env(n_robots=2).unwrapped.mixed_team


def test_parallel_and_aec_api_with_a_mixed_team():
    kw = dict(MIXED, robot_radius=[9.0, 5.0, 6.0], obs_blocks=ALL_BLOCKS, max_cycles=40)
    _quiet(parallel_api_test, sweep_env.parallel_env(**kw), num_cycles=60)
    _quiet(parallel_api_test, sweep_env.parallel_env(**kw, kinematics="unicycle", failures={"robot_2": 1.0}),
           num_cycles=60)
    _quiet(api_test, sweep_env.env(**kw), num_cycles=40)


# ------------------------------------------------------------ determinism and the uniform team
def _episode_hash(seed=3, steps=80, **kw):
    env = sweep_env.parallel_env(**kw)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    h = hashlib.sha256()
    for _ in range(steps):
        if not env.agents:
            break
        obs, rew, *_ = env.step({a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents})
        h.update(env.unwrapped.positions.tobytes())
        for a in sorted(obs):
            h.update(obs[a].tobytes())
            h.update(np.float64(rew[a]).tobytes())
    m = env.unwrapped.metrics()
    h.update(repr(sorted(m.items())).encode())
    return h.hexdigest()


def test_mixed_episodes_replay_with_the_seed():
    kw = dict(MIXED, robot_radius=[9.0, 5.0, 6.0], area="pillar_hall", overlap_weight=0.1)
    assert _episode_hash(**kw) == _episode_hash(**kw)
    assert _episode_hash(**kw) != _episode_hash(seed=4, **kw)


@pytest.mark.parametrize("kinematics", ["omni", "unicycle"])
def test_a_uniform_team_given_as_sequences_is_the_team_given_numbers(kinematics):
    numbers = dict(n_robots=3, sweep_radius=12.0, robot_radius=7.0, max_speed=25.0, kinematics=kinematics,
                   overlap_weight=0.1, area="pillar_hall")
    sequences = dict(numbers, sweep_radius=[12.0] * 3, robot_radius=(7.0,) * 3, max_speed=np.full(3, 25.0))
    assert _episode_hash(**numbers) == _episode_hash(**sequences)


# ------------------------------------------------------------ errors
@pytest.mark.parametrize("kw, error, match", [
    ({"sweep_radius": [15.0, 10.0]}, ValueError, r"sweep_radius must be a number or a sequence of 3 numbers"),
    ({"max_speed": [20.0] * 4}, ValueError, r"max_speed .* got 4 values"),
    ({"robot_radius": [5.0, 5.0]}, ValueError, r"robot_radius .* got 2 values"),
    ({"max_speed": [20.0, 0.0, 10.0]}, ValueError, r"max_speed\[1\] must be a finite number > 0"),
    ({"sweep_radius": [15.0, -1.0, 10.0]}, ValueError, r"sweep_radius\[1\] must be a finite number > 0"),
    ({"sweep_radius": [15.0, math.inf, 10.0]}, ValueError, r"sweep_radius\[1\] must be a finite number"),
    ({"max_speed": [20.0, math.nan, 10.0]}, ValueError, r"max_speed\[1\] must be a finite number"),
    ({"max_speed": [20.0, "fast", 10.0]}, TypeError, r"max_speed\[1\] must be a number"),
    ({"max_speed": "fast"}, TypeError, r"max_speed must be a number or a sequence"),
    ({"sweep_radius": [[15.0, 15.0, 10.0]]}, ValueError, r"flat sequence"),
    ({"sweep_radius": [15.0, 10.0, 10.0], "robot_radius": [9.0, 11.0, 6.0]}, ValueError,
     r"robot_radius \(11\) of robot_1 must not exceed sweep_radius \(10\)"),
    ({"max_speed": [20.0, 20.0, 1e9]}, ValueError, r"physics substeps"),
])
def test_bad_team_values_raise_clear_errors(kw, error, match):
    with pytest.raises(error, match=match):
        sweep_env.parallel_env(n_robots=3, **kw)


def test_per_robot_checks():
    assert per_robot(2, 3, "x").tolist() == [2.0, 2.0, 2.0]
    with pytest.raises(ValueError, match=r"x must be a number or a sequence of 2 numbers \(one per robot\), got 3"):
        per_robot([1, 2, 3], 2, "x")
    with pytest.raises(ValueError, match="radius must be a number > 0"):
        RayCaster(np.zeros((1, 2)), np.ones((1, 2)), [1.0, -1.0], 5.0)


# ------------------------------------------------------------ metrics and rendering
def test_metrics_carry_the_teams_abilities():
    env = sweep_env.parallel_env(**MIXED, robot_radius=[9.0, 5.0, 6.0], max_cycles=3)
    env.reset(seed=0)
    while env.agents:
        *_, infos = env.step({a: env.action_space(a).sample() for a in env.agents})
    m = infos["robot_0"]["metrics"]
    assert m["speeds"] == [20.0, 20.0, 10.0]
    assert m["sweep_radii"] == [15.0, 15.0, 10.0]
    assert m["robot_radii"] == [9.0, 5.0, 6.0]
    m["speeds"].append(1.0)  # the caller's copy
    assert env.unwrapped.metrics()["speeds"] == [20.0, 20.0, 10.0]
    uniform = sweep_env.parallel_env(n_robots=2)
    uniform.reset(seed=0)
    assert uniform.unwrapped.metrics()["sweep_radii"] == [15.0, 15.0]


def test_rendering_draws_each_robot_at_its_own_size():
    pytest.importorskip("pygame")
    area = box(0, 0, 300, 200)
    env = sweep_env.parallel_env(area=area, n_robots=2, sweep_radius=[20.0, 8.0], max_speed=20.0,
                                 render_mode="rgb_array")
    env.reset(seed=0, options={"start_positions": {"robot_0": (60.0, 60.0), "robot_1": (60.0, 150.0)}})
    for _ in range(30):
        env.step({a: np.array([1.0, 0.0], np.float32) for a in env.agents})
    frame = env.render()
    renderer = env.unwrapped._renderer
    first = renderer.layers()["first"]
    px = renderer.scale ** 2
    swept = [np.sum(first == i) / px for i in range(2)]
    expect = [2 * r * 60.0 + math.pi * r * r for r in (20.0, 8.0)]
    assert swept == pytest.approx(expect, rel=0.06)
    # the bodies: robot_0's disc (12 units) is drawn larger than robot_1's (4.8)
    colors = renderer.colors
    body = [np.sum(np.all(frame == colors[i], axis=2)) for i in range(2)]
    assert body[0] > 3 * body[1] > 0


# ------------------------------------------------------------ harness and CLI
def test_runspec_team_fields_and_errors():
    spec = RunSpec("bounce", "cross", n_robots=3, radius=10.0, speeds=(1, 1, 0.5), radii=(15, 15, 10),
                   env_kwargs={"max_speed": 30.0})
    assert spec.max_speeds == (30.0, 30.0, 15.0) and spec.sweep_radii == (15.0, 15.0, 10.0)
    assert spec.env_team_kwargs() == {"sweep_radius": [15.0, 15.0, 10.0], "max_speed": [30.0, 30.0, 15.0]}
    assert RunSpec("bounce", n_robots=2).team == ""
    with pytest.raises(ValueError, match="speeds has 2 values for 3 robots"):
        RunSpec("bounce", n_robots=3, speeds=(1, 1))
    with pytest.raises(ValueError, match=r"speeds\[1\] must be a finite number > 0"):
        RunSpec("bounce", n_robots=2, speeds=(1, 0))
    with pytest.raises(ValueError, match="radius must be the smallest of them, 10"):
        RunSpec("bounce", n_robots=3, radius=15.0, radii=(15, 15, 10))
    with pytest.raises(TypeError, match="sequence of 2 numbers"):
        RunSpec("bounce", n_robots=2, speeds=0.5)
    with pytest.raises(ValueError, match="must not set"):
        RunSpec("bounce", n_robots=2, env_kwargs={"sweep_radius": [15.0, 10.0]})


def test_records_carry_the_team_and_its_speeds_are_driven():
    spec = RunSpec("bounce", "cross", n_robots=3, radius=10.0, seed=0, max_time=3.0, speeds=(1, 1, 0.5),
                   radii=(15, 15, 10))
    rec = run_episode(spec)
    assert set(RECORD_KEYS) <= set(rec)
    assert rec["status"] == "ok"
    assert rec["speeds"] == [20.0, 20.0, 10.0]
    assert rec["sweep_radii"] == [15.0, 15.0, 10.0]
    assert rec["robot_radii"] == pytest.approx([9.0, 9.0, 6.0])
    assert rec["team"] == "speeds 1,1,0.5; radii 15,15,10" and rec["radius"] == 10.0


@pytest.mark.parametrize("argv, match", [
    (["--robots", "3", "--speeds", "1", "1"], "--speeds has 2 values for --robots 3"),
    (["--robots", "3", "--radii", "15", "15", "0"], "--radii must be finite numbers > 0"),
    (["--robots", "3", "--speeds", "1", "inf", "1"], "--speeds must be finite numbers > 0"),
    (["--robots", "2", "3", "--speeds", "1", "1"], "give a single --robots value"),
    (["--robots", "2", "--radius", "15", "--radii", "15", "10"], "not both"),
    (["--robots", "2", "--map", "cross", "--radii", "15", "500"], "--radii 500 is too large for the map cross"),
])
def test_cli_checks_the_team_up_front(argv, match, capsys):
    assert compare.main([*argv, "--seeds", "1", "--policies", "bounce", "--quiet"]) == compare.EXIT_USAGE
    assert match in capsys.readouterr().err


def test_cli_runs_a_mixed_team(tmp_path, capsys):
    out = tmp_path / "runs.json"
    code = compare.main(["--map", "cross", "--robots", "2", "--speeds", "1", "0.5", "--radii", "15", "10",
                         "--seeds", "1", "--policies", "bounce", "--max-time", "2", "--processes", "1", "--quiet",
                         "--json", str(out), "--csv", str(tmp_path / "runs.csv")])
    assert code == compare.EXIT_OK
    text = capsys.readouterr().out
    assert "speeds 20, 10 units/s; sweep radii 15, 10" in text
    import json

    rec = json.loads(out.read_text())[0]
    assert rec["speeds"] == [20.0, 10.0] and rec["sweep_radii"] == [15.0, 10.0] and rec["radius"] == 10.0
