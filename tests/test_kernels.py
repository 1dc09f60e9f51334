"""The compiled loops of a step against brute-force shapely and numpy references; the
docstring examples of the environment package."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import box

import sweep_env
from sweep_env.coverage import TiledCoverage, capsules
from sweep_env.kernels import capsule_cells, neighbor_block, tile_pairs
from sweep_env.metrics import EpisodeMetrics

Q = 8


def test_capsule_cells_inside_and_touched_are_exact_certificates():
    rng = np.random.default_rng(3)
    r, h = 6.0, np.array([2.0, 2.5])
    corg, ncx, ncy = np.array([-10.0, -20.0]), 60, 50
    p0 = rng.uniform([5, 5], [90, 90], size=(40, 2))
    p1 = p0 + rng.normal(0, 4.0, size=(40, 2))
    p1[:5] = p0[:5]  # standing still: a disc
    apo = r * math.cos(math.pi / (4 * Q)) * (1 - 1e-7)
    done = np.zeros(ncx * ncy, dtype=bool)
    done[rng.random(ncx * ncy) < 0.5] = True
    ok, fits, inside, touched, counts = capsule_cells(
        p0, p1, r, corg, h, ncx, ncy, apo * apo, (r * (1 + 1e-9)) ** 2, 48, done)
    assert fits.all() and counts.sum() == len(touched)
    ix, iy = np.divmod(np.arange(ncx * ncy), ncy)
    lo = corg + np.stack([ix, iy], axis=1) * h
    cells = shapely.box(lo[:, 0], lo[:, 1], lo[:, 0] + h[0], lo[:, 1] + h[1])
    caps = capsules(p0, p1, np.arctan2(*(p1 - p0)[:, ::-1].T), r, Q)
    starts = np.concatenate([[0], np.cumsum(counts)])
    for j, cap in enumerate(caps):
        mine = touched[starts[j]:starts[j + 1]]
        meets = np.flatnonzero(shapely.intersects(cap, cells) & ~shapely.touches(cap, cells))
        assert set(meets) <= set(mine.tolist())  # every cell the capsule meets is touched
        # and touched cells are within r of the segment
        seg = shapely.LineString([p0[j], p1[j]]) if not np.array_equal(p0[j], p1[j]) else shapely.Point(p0[j])
        assert shapely.distance(seg, cells[mine]).max() <= r * (1 + 1e-9)
        assert ok[j] == bool(done[mine].all())
    # every inside cell lies wholly inside some capsule
    union = shapely.union_all(caps)
    assert shapely.area(shapely.difference(cells[inside], union)).max() < 1e-9
    assert len(inside) > 100


def test_capsule_cells_leave_long_or_outside_capsules_to_the_exact_path():
    done = np.ones(100, dtype=bool)
    ok, fits, inside, touched, counts = capsule_cells(
        np.array([[1.0, 1.0], [50.0, 50.0]]), np.array([[2.0, 1.0], [51.0, 50.0]]), 3.0,
        np.zeros(2), np.array([1.0, 1.0]), 10, 10, 4.0, 9.0, 48, done)
    assert not fits.any() and not ok.any() and len(touched) == 0 and counts.tolist() == [0, 0]


def test_tile_pairs_match_brute_force():
    rng = np.random.default_rng(0)
    origin, tile, nx, ny = np.array([0.0, 0.0]), np.array([10.0, 8.0]), 5, 4
    lo = rng.uniform(-15, 50, size=(200, 2))
    hi = lo + rng.uniform(0, 25, size=(200, 2))
    pc, pt, single = tile_pairs(lo, hi, origin, tile, nx, ny)
    for j in range(200):
        a = np.clip(np.floor((lo[j] - origin) / tile).astype(int), 0, [nx - 1, ny - 1])
        b = np.clip(np.floor((hi[j] - origin) / tile).astype(int), 0, [nx - 1, ny - 1])
        want = [ix * ny + iy for ix in range(a[0], b[0] + 1) for iy in range(a[1], b[1] + 1)]
        assert pt[pc == j].tolist() == want
        inside = np.all(lo[j] >= origin) and np.all(hi[j] < origin + tile * [nx, ny])
        one = inside and len(want) == 1
        assert np.all(single[pc == j] == one)


def test_neighbor_block_matches_numpy_with_ties_by_index():
    rng = np.random.default_rng(1)
    pos = rng.integers(0, 4, size=(9, 2)).astype(float)  # many ties
    scale = np.array([4.0, 2.0])
    got = neighbor_block(pos, 3, scale)
    rel = pos[None, :, :] - pos[:, None, :]
    d2 = (rel ** 2).sum(axis=2)
    d2[np.diag_indices(9)] = np.inf
    order = np.argsort(d2, axis=1, kind="stable")[:, :3]
    want = np.zeros((9, 3, 3), dtype=np.float32)
    want[:, :, :2] = rel[np.arange(9)[:, None], order] / scale
    want[:, :, 2] = 1.0
    assert got.dtype == np.float32 and np.array_equal(got, want.reshape(9, -1))
    assert np.array_equal(neighbor_block(pos[:2], 3, scale)[:, 3:], np.zeros((2, 6), np.float32))


def test_without_robot_sets_the_episode_is_identical_and_those_metrics_are_none():
    runs = []
    for robot_sets in (True, False):
        env = sweep_env.parallel_env(n_robots=3, max_cycles=150, robot_sets=robot_sets)
        obs, _ = env.reset(seed=7)
        rng = np.random.default_rng(7)
        trace = [np.concatenate([*obs.values(), np.zeros(3, np.float32)])]
        while env.agents:
            act = {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents}
            obs, rew, *_ = env.step(act)
            trace.append(np.concatenate([*obs.values(), np.array(list(rew.values()), np.float32)]))
        runs.append((np.stack(trace), env.unwrapped.metrics(), env.unwrapped))
    (a, ma, _), (b, mb, lean) = runs
    assert np.array_equal(a, b)  # the per-robot sets never change what a robot sees or earns
    for key in ("overlap_area", "overlap_ratio", "resweep_area"):
        assert isinstance(ma[key], float) and mb[key] is None
    assert {k: v for k, v in ma.items() if k not in ("overlap_area", "overlap_ratio", "resweep_area")} == \
        {k: v for k, v in mb.items() if k not in ("overlap_area", "overlap_ratio", "resweep_area")}
    with pytest.raises(ValueError, match="robot_sets=True"):
        lean.coverage_tracker.robot_swept_areas()
    m = EpisodeMetrics(coverage=0.5, covered_area=1.0, coverable_area=2.0, overlap_area=None,
                       overlap_ratio=None, resweep_area=None, collisions=0, wall_contacts=0,
                       contact_time=0.0, blocked_distance=0.0, path_lengths=(1.0,), time=1.0,
                       completion_time=None)
    assert m.to_dict()["overlap_area"] is None


def test_one_robot_alone_overlaps_nothing_and_geometry_queries_check_input():
    cov = TiledCoverage(box(0, 0, 120, 80), n_robots=1, radius=8.0)
    rng = np.random.default_rng(2)
    p = np.array([[40.0, 40.0]])
    for _ in range(200):  # a wandering robot crosses its own track often
        q = np.clip(p + rng.normal(0, 2.0, (1, 2)), 10, 70)
        cov.add(p, q, np.arctan2(*(q - p)[0, ::-1])[None])
        p = q
    assert cov.overlap_area() == 0.0
    assert cov.robot_swept_areas()[0] == cov.robot_union_area()  # exactly: the same sets
    assert cov.robot_swept_geometry(0).area == pytest.approx(cov.robot_union_area(), rel=1e-12)
    with pytest.raises(ValueError, match="robot must be an index"):
        cov.robot_swept_geometry(1)
    with pytest.raises(TypeError, match="robot_sets"):
        TiledCoverage(box(0, 0, 10, 10), 1, 1.0, robot_sets=1)


@pytest.mark.parametrize("name", ["coverage", "sweep", "kernels", "metrics", "observations",
                                  "physics", "rewards", "rings", "clipper"])
def test_docstring_examples(name):
    import doctest
    import importlib

    mod = importlib.import_module(f"sweep_env.{name}")
    assert doctest.testmod(mod, optionflags=doctest.ELLIPSIS).failed == 0


def test_the_union_is_compiled_for_the_one_signature_the_helper_process_compiles():
    # The helper process of sweep_env.warmup compiles unite_pieces for union_signature()
    # ahead of the first step: a step must call it with exactly those types, or the
    # first union would compile a second time in the process itself.
    from sweep_env import warmup
    from sweep_env.kernels import unite_pieces

    warmup.warm_up()
    assert unite_pieces.signatures == [warmup.union_signature()]
    # compiled in this process already: no helper is started, and waiting returns at once
    assert warmup.compile_union_in_background() is False
    warmup.wait_for_union()
