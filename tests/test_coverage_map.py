"""The map-scale ``coverage_map`` observation block (sweep_env.coverage_map)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pettingzoo.test import parallel_api_test
from shapely.geometry import box

import sweep_env
from sweep_env import SweepEnv
from sweep_env.coverage import TiledCoverage
from sweep_env.coverage_map import WORK_LEFT, CoverageMap, coverage_map_size
from sweep_env.observations import OBS_BLOCKS, ObservationSpec

BLOCKS = (*OBS_BLOCKS, "coverage_map")


def _exact_fractions(cov: TiledCoverage, grid: int) -> np.ndarray:
    """The unswept fraction of each cell from shapely: (coverable - swept) / coverable."""
    x0, y0, x1, y1 = cov.area.bounds
    ex, ey = np.linspace(x0, x1, grid + 1), np.linspace(y0, y1, grid + 1)
    swept = cov.swept_geometry()
    out = []
    for i in range(grid):
        for j in range(grid):
            cell = box(ex[i], ey[j], ex[i + 1], ey[j + 1])
            c = cov.coverable.intersection(cell).area
            out.append(0.0 if c <= 1e-12 * cell.area else (c - swept.intersection(cell).area) / c)
    return np.array(out)


def test_fresh_map_is_all_work_and_a_strip_is_measured_exactly():
    cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
    cmap = CoverageMap(cov, grid=2)
    assert cmap.fractions().tolist() == [1.0, 1.0, 1.0, 1.0]
    assert math.isclose(cmap.cell_coverable.sum(), cov.coverable_area, rel_tol=1e-12)
    cov.add(np.array([[10.0, 10.0]]), np.array([[40.0, 10.0]]), np.zeros(1))
    frac = cmap.fractions()
    np.testing.assert_allclose(frac, _exact_fractions(cov, 2), atol=1e-9)
    assert frac[1:].tolist() == [1.0, 1.0, 1.0]
    # the swept strip lies in the first cell only: what it lost is the newly covered area
    assert math.isclose((1 - frac[0]) * cmap.cell_coverable[0], cov.covered_area, rel_tol=1e-9)


def test_fractions_follow_an_episode_and_its_reset():
    area = sweep_env.SweepEnv(area="office").area
    cov = TiledCoverage(area, n_robots=2, radius=15.0, robot_sets=False)
    cmap = CoverageMap(cov, grid=5)
    rng = np.random.default_rng(3)
    x0, y0, x1, y1 = area.bounds
    for _ in range(3):
        a = rng.uniform([x0, y0], [x1, y1], size=(2, 2))
        b = a + rng.uniform(-60, 60, size=(2, 2))
        d = np.arctan2(b[:, 1] - a[:, 1], b[:, 0] - a[:, 0])
        cov.add(a, b, d)
        np.testing.assert_allclose(cmap.fractions(), _exact_fractions(cov, 5), atol=1e-8)
    assert cmap.fractions().min() < 1.0
    cov.reset()
    np.testing.assert_array_equal(cmap.fractions(), np.where(cmap.cell_coverable > 0, 1.0, 0.0))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), grid=st.integers(1, 7))
def test_random_areas_bounded_and_exact(seed, grid):
    from areas.procgen import random_area

    area = random_area(seed, sweep_radius=15.0)
    cov = TiledCoverage(area, n_robots=1, radius=15.0, robot_sets=False)
    cmap = CoverageMap(cov, grid=grid)
    # the cells share out the coverable area, with no gap and no double count
    assert math.isclose(cmap.cell_coverable.sum(), cov.coverable_area, rel_tol=1e-9)
    c = shapely.centroid(cov.coverable)
    a = np.array([[c.x, c.y]])
    cov.add(a, a + [[40.0, 0.0]], np.zeros(1))
    frac = cmap.fractions()
    assert frac.shape == (grid * grid,) and (frac >= 0).all() and (frac <= 1).all()
    np.testing.assert_allclose(frac, _exact_fractions(cov, grid), atol=1e-8)
    block = cmap.block(np.array([[c.x, c.y], [area.bounds[0], area.bounds[1]]]))
    assert block.shape == (2, coverage_map_size(grid))
    assert (np.abs(block[:, -2:]) <= 1).all()


def test_offset_points_to_the_nearest_cell_with_work_left():
    cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
    cmap = CoverageMap(cov, grid=2)
    pos = np.array([[20.0, 20.0], [90.0, 90.0]])
    off = cmap.block(pos)[:, -2:]
    np.testing.assert_allclose(off * 100.0, cmap.centroids[[0, 3]] - pos, atol=1e-9)
    # sweep the whole first cell: robot 0's nearest work is now another cell's centroid
    for y in (5.0, 20.0, 35.0, 50.0):
        cov.add(np.array([[0.0, y]]), np.array([[55.0, y]]), np.zeros(1))
    frac = cmap.fractions()
    assert frac[0] < WORK_LEFT
    off = cmap.block(pos[:1])[0, -2:] * 100.0
    others = cmap.centroids[frac >= WORK_LEFT] - pos[0]
    assert np.isclose(np.hypot(*off), np.hypot(others[:, 0], others[:, 1]).min())
    # all swept: no offset
    for y in np.arange(0.0, 101.0, 10.0):
        cov.add(np.array([[0.0, y]]), np.array([[100.0, y]]), np.zeros(1))
    assert (cmap.fractions() < WORK_LEFT).all()
    assert cmap.block(pos)[:, -2:].tolist() == [[0.0, 0.0], [0.0, 0.0]]


def test_spec_sizes_and_bounds():
    spec = ObservationSpec(blocks=BLOCKS, coverage_grid=4)
    assert spec.block_sizes()["coverage_map"] == 18
    space = spec.space()
    sl = spec.layout()["coverage_map"]
    assert space.low[sl][:16].tolist() == [0.0] * 16 and space.low[sl][16:].tolist() == [-1.0, -1.0]
    assert space.high[sl].tolist() == [1.0] * 18
    with pytest.raises(ValueError, match="coverage_grid"):
        ObservationSpec(blocks=BLOCKS, coverage_grid=0)


def test_env_block_is_in_its_space_deterministic_and_matches_the_public_rows():
    def run(seed):
        env = SweepEnv(area="random", n_robots=3, obs_blocks=BLOCKS, coverage_grid=4, max_cycles=30,
                       robot_sets=False)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        seen = []
        while env.agents:
            obs, *_ = env.step({a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents})
            for a, o in obs.items():
                assert env.observation_space(a).contains(o)
            sl = env.observation_layout["coverage_map"]
            rows = env.coverage_map_rows()
            np.testing.assert_array_equal(np.stack([obs[a][sl] for a in env.possible_agents]), rows)
            seen.append(rows)
        return np.stack(seen)

    first = run(5)
    assert first[-1, 0, :16].min() < 1.0  # the robots swept something
    np.testing.assert_array_equal(first, run(5))


def test_env_block_unicycle_offset_turns_with_the_robot():
    env = SweepEnv(area="cross", n_robots=2, obs_blocks=BLOCKS, kinematics="unicycle", max_cycles=5)
    env.reset(seed=0)
    world = SweepEnv(area="cross", n_robots=2, obs_blocks=BLOCKS, max_cycles=5)
    world.reset(seed=0)
    h = env.headings
    a, b = world.coverage_map_rows()[:, -2:], env.coverage_map_rows()[:, -2:]
    np.testing.assert_allclose(b[:, 0], np.cos(h) * a[:, 0] + np.sin(h) * a[:, 1], atol=1e-6)
    np.testing.assert_allclose(np.hypot(*b.T), np.hypot(*a.T), atol=1e-6)


def test_parallel_api_with_the_block():
    parallel_api_test(sweep_env.parallel_env(area="cross", max_cycles=30, obs_blocks=BLOCKS), num_cycles=40)


def test_rows_of_another_grid_keep_their_own_map(monkeypatch):
    # the observation's grid (4) and a policy's own (3) read side by side: one map each, built once (the
    # maps follow the tracker's resets), and the same rows as a map built afresh at every step
    import sweep_env.sweep

    built = []

    class Counted(CoverageMap):
        def __init__(self, *args, **kw):
            built.append(args[1] if len(args) > 1 else kw["grid"])
            super().__init__(*args, **kw)

    monkeypatch.setattr(sweep_env.sweep, "CoverageMap", Counted)
    env = SweepEnv(area="cross", n_robots=2, obs_blocks=BLOCKS, coverage_grid=4, max_cycles=6)
    rng = np.random.default_rng(0)
    for seed in (0, 1):
        env.reset(seed=seed)
        while env.agents:
            rows = env.coverage_map_rows(3)
            fresh = CoverageMap(env._cov, 3).block(env._obs_pos)
            np.testing.assert_array_equal(rows, fresh.astype(np.float32))
            assert rows.shape == (2, coverage_map_size(3))
            env.step({a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents})
    assert sorted(built) == [3, 4]  # (the fresh ones above are not the env's)
