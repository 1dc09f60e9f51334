"""Units and scale: a map in metres with r = 0.25 works as one in centimetres with r = 25.

The planner's tolerances and the environment's defaults (speed, robot radius, ray range,
patch extent) are relative to r or to the map's size. Scaling a map by a power of two is
exact in floating point, so there the plan and the episode must be the same bit for bit
up to the scale; by 0.01 the map's coordinates are rounded, and the planner's discrete
choices may follow that rounding (the same plan within 1 %).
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

import sweep_env
from areas import builtin_map
from baselines.compare import main as compare_main
from baselines.episode import run_episode
from baselines.follow import PathFollower
from baselines.planned import CORNER_TOL
from baselines.spec import RunSpec
from planners import plan_boustrophedon, plan_sweep
from sweep_env.sweep import SPEED_PER_RADIUS


def scaled(geom, s):
    return affinity.scale(geom, s, s, origin=(0, 0))


def _wkt(tmp_path, name, geom) -> str:
    path = tmp_path / f"{name}.wkt"
    path.write_text(shapely.to_wkt(geom, rounding_precision=-1))
    return str(path)


# ---------------------------------------------------------------- planner
@pytest.mark.parametrize("name", ["cross", "l_room", "office"])
@pytest.mark.parametrize("s", [2.0 ** -7, 2.0 ** -10, 16.0])
def test_plan_is_the_same_up_to_an_exact_scale(name, s):
    """2^-10 puts the whole map below one unit: no tolerance may be absolute (max(extent, 1) ...)."""
    area = builtin_map(name)
    ref = plan_sweep(area, 3, 15.0)
    plan = plan_sweep(scaled(area, s), 3, 15.0 * s)
    assert plan.tour_length == pytest.approx(ref.tour_length * s, rel=1e-12)
    assert plan.costs == pytest.approx([c * s for c in ref.costs], rel=1e-12)
    assert plan.diagnostics["coverage"] == pytest.approx(ref.diagnostics["coverage"], abs=1e-10)
    assert plan.diagnostics["repairs"] == ref.diagnostics["repairs"] == {}
    np.testing.assert_allclose(np.asarray(plan.paths[0].coords), np.asarray(ref.paths[0].coords) * s,
                               rtol=0, atol=1e-12 * 1000 * s)


def test_boustrophedon_is_the_same_up_to_an_exact_scale():
    ref = plan_boustrophedon(builtin_map("office"), 3, 15.0)
    plan = plan_boustrophedon(scaled(builtin_map("office"), 2.0 ** -7), 3, 15.0 * 2.0 ** -7)
    assert plan.tour_length == pytest.approx(ref.tour_length * 2.0 ** -7, rel=1e-12)
    assert plan.diagnostics["coverage"] == pytest.approx(ref.diagnostics["coverage"], abs=1e-10)


@pytest.mark.parametrize("name", ["cross", "l_room", "office", "kurabayashi1996"])
def test_plan_in_metres_from_centimetres(name):
    """The issue's case, centimetres to metres (0.01, not exact): within the planner's own sensitivity."""
    area = builtin_map(name)
    ref = plan_sweep(area, 3, 15.0)
    plan = plan_sweep(scaled(area, 0.01), 3, 0.15)
    assert plan.tour_length == pytest.approx(ref.tour_length * 0.01, rel=1e-2)
    assert plan.diagnostics["coverage"] >= 0.9995
    assert plan.diagnostics["repairs"] == {}


# ---------------------------------------------------------------- environment
def test_env_defaults_are_relative_to_the_sweep_radius():
    env = sweep_env.parallel_env(area=scaled(builtin_map("cross"), 0.01), n_robots=2, sweep_radius=0.15).unwrapped
    assert env.max_speed == pytest.approx(SPEED_PER_RADIUS * 0.15, rel=1e-15)
    assert env.robot_radius == pytest.approx(0.6 * 0.15)
    assert env.observation_spec.ray_range == pytest.approx(4 * 0.15)
    assert env.observation_spec.patch_extent == pytest.approx(3 * 0.15)
    assert sweep_env.parallel_env().unwrapped.max_speed == 20.0  # r = 15: as before, exactly


@pytest.mark.parametrize("name", ["cross", "office"])
def test_planned_team_is_the_same_up_to_an_exact_scale(tmp_path, name):
    s = 2.0 ** -7
    ref = run_episode(RunSpec("planned", name, n_robots=3, radius=15.0, seed=0, max_time=200.0))
    rec = run_episode(RunSpec("planned", _wkt(tmp_path, name, scaled(builtin_map(name), s)), n_robots=3,
                              radius=15.0 * s, seed=0, max_time=200.0))
    assert ref["coverage"] >= 0.99
    for key in ("coverage", "completion_time", "collisions", "steps", "overlap_ratio"):
        assert rec[key] == ref[key], key
    assert rec["path_length_max"] == pytest.approx(ref["path_length_max"] * s, rel=1e-12)


def test_planned_team_in_metres_from_centimetres(tmp_path):
    ref = run_episode(RunSpec("planned", "cross", n_robots=3, radius=15.0, seed=0, max_time=200.0))
    rec = run_episode(RunSpec("planned", _wkt(tmp_path, "cross", scaled(builtin_map("cross"), 0.01)), n_robots=3,
                              radius=0.15, seed=0, max_time=200.0))
    assert rec["coverage"] >= 0.99
    assert rec["completion_time"] == pytest.approx(ref["completion_time"], abs=0.5)


@pytest.mark.parametrize("max_speed, dt", [(20.0, 0.1), (2.0, 0.5), (None, 1.0)])
def test_planned_team_never_cuts_corners_on_a_metre_room(tmp_path, max_speed, dt):
    """The issue's room: 20 x 10 m, r = 0.3 m. At the old default of 20 m/s (6.7 r per step) the
    follower cut the corners and the team stopped at 94.4 %; now it drives them at any speed and dt."""
    kw = {"dt": dt} if max_speed is None else {"max_speed": max_speed, "dt": dt}
    rec = run_episode(RunSpec("planned", _wkt(tmp_path, "room", box(0, 0, 20, 10)), n_robots=3, radius=0.3, seed=0,
                              max_time=600.0, env_kwargs=kw))
    assert rec["coverage"] >= 0.99 and rec["completion_time"] is not None
    assert rec["repairs"] == {}


# ---------------------------------------------------------------- the follower
def _drive(f: PathFollower, limit: int = 100000):
    """An ideal omni robot: it lands where it is told (capped at a step); the positions it passes."""
    p = f.coords[0].copy()
    out = [p.copy()]
    for _ in range(limit):
        if f.done and np.hypot(*(p - f.coords[-1])) < 1e-9:
            break
        p = p + f.command(p) * f.max_speed * f.dt
        out.append(p.copy())
    return np.array(out)


def _seg_dist(pts, a, b):
    ab = b - a
    t = np.clip((pts - a) @ ab / max(float(ab @ ab), 1e-300), 0.0, 1.0)
    return np.hypot(*(pts - (a + t[:, None] * ab)).T)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=2, max_size=12),
       st.floats(0.05, 30.0), st.floats(0.01, 1.0))
def test_follower_passes_every_corner_within_corner_tol(points, step, tol):
    c = np.array(points, dtype=float)
    f = PathFollower(c, max_speed=step, dt=1.0, corner_tol=tol)
    trail = _drive(f)
    assert np.hypot(*(trail[-1] - f.coords[-1])) < 1e-9  # it gets to the end
    # every vertex of the path is passed within corner_tol by one of the straight drives
    for v in f.coords:
        d = min(_seg_dist(v[None, :], a, b)[0] for a, b in zip(trail[:-1], trail[1:], strict=True)) \
            if len(trail) > 1 else np.hypot(*(v - trail[0]))
        assert d <= tol + 1e-9


def test_follower_without_corner_tol_cuts_and_with_it_does_not():
    square = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    cut = _drive(PathFollower(square, max_speed=7.0, dt=1.0))
    kept = _drive(PathFollower(square, max_speed=7.0, dt=1.0, corner_tol=0.0))
    corner = np.array([10.0, 0.0])
    assert np.min(np.hypot(*(cut - corner).T)) > 1.0
    assert np.min(np.hypot(*(kept - corner).T)) == 0.0
    with pytest.raises(ValueError, match="corner_tol"):
        PathFollower(square, max_speed=1.0, dt=1.0, corner_tol=-1.0)


def test_default_speed_never_reaches_the_planned_corner_tolerance():
    """A step at the default speed (2/15 r) passes within step / 2 of a vertex: below CORNER_TOL * r, so
    the default episodes are the same as before the tolerance existed."""
    assert SPEED_PER_RADIUS * 0.1 / 2 < CORNER_TOL


# ---------------------------------------------------------------- sweep-compare
def test_compare_takes_max_speed_and_dt(tmp_path, capsys):
    out = tmp_path / "runs.json"
    code = compare_main(["--map", "cross", "--robots", "2", "--seeds", "1", "--policies", "planned",
                         "--max-time", "60", "--max-speed", "40", "--dt", "0.2", "--json", str(out), "--quiet",
                         "--processes", "1"])
    assert code == 0
    text = capsys.readouterr().out
    assert "max speed 40 units/s; dt 0.2 s" in text
    rec = json.loads(out.read_text())[0]
    ref = run_episode(RunSpec("planned", "cross", n_robots=2, radius=15.0, seed=0, max_time=60.0,
                              env_kwargs={"max_speed": 40.0, "dt": 0.2}))
    assert rec["completion_time"] == ref["completion_time"] and rec["steps"] == ref["steps"]
    for bad in (["--max-speed", "0"], ["--dt", "-1"], ["--dt", "nan"]):
        assert compare_main(["--map", "cross", "--seeds", "1", "--quiet", *bad]) == 2
