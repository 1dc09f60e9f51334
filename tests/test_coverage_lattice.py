"""Regressions for the tiles' trims and clips: motion on a lattice aligned with the tiles.

Capsules of axis-aligned moves on a lattice put vertices on tile corners and edges on
tile borders; GEOS's rectangle clipper returned wrong or invalid geometry there. Also a
capsule too long for the raster, and a hole that touches its shell in a tile of two
shells.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from sweep_env.coverage import TiledCoverage, capsules
from sweep_env.rings import RingStore

R = 5.0
W, H = 300.0, 200.0
AREA = box(0, 0, W, H).difference(box(100, 50, 150, 150))


def _lattice_episode(seed: int, steps: int, lat: float, tile: float, k: int = 5):
    """A seeded episode of ``k`` robots moving 0-3 lattice steps along an axis each step."""
    rng = np.random.default_rng(seed)
    cov = TiledCoverage(AREA, k, R, tile_size=tile)
    pos = np.round(rng.uniform([10, 10], [90, 190], (k, 2)) / lat) * lat
    pos[1] = pos[0]  # two robots on the same spot
    dirs = np.zeros(k)
    caps, credited = [], 0.0
    axes = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]])
    for it in range(steps):
        ax = rng.integers(0, 4, k)
        n = rng.integers(0, 4, k) * lat
        if it % 3 == 0:
            ax[1], n[1] = ax[0], n[0]  # robot 1 retraces robot 0
        new = pos + axes[ax] * n[:, None]
        out = ((new[:, 0] < 2) | (new[:, 0] > W - 2) | (new[:, 1] < 2) | (new[:, 1] > H - 2)
               | ((new[:, 0] > 100 - R) & (new[:, 0] < 150 + R) & (new[:, 1] > 50 - R) & (new[:, 1] < 150 + R)))
        new[out] = pos[out]
        moved = np.any(new != pos, axis=1)
        dirs = np.where(moved, np.arctan2(new[:, 1] - pos[:, 1], new[:, 0] - pos[:, 0]), dirs)
        gained, _ = cov.add(pos, new, dirs, with_overlap=False)
        credited += gained.sum()
        caps.append(capsules(pos, new, dirs, R))
        pos = new
    ref = shapely.intersection(shapely.union_all(np.concatenate(caps)), cov.coverable)
    return cov, ref, credited, rng


@pytest.mark.parametrize(("seed", "steps", "lat", "tile"), [(6, 300, 5.0, 25.0), (1, 300, 2.5, 25.0),
                                                           (2, 300, 5.0, 7.0)])
def test_lattice_motion_is_measured_exactly(seed, steps, lat, tile):
    cov, ref, credited, rng = _lattice_episode(seed, steps, lat, tile)
    assert cov.covered_area == pytest.approx(ref.area, rel=1e-9)
    assert credited == pytest.approx(ref.area, rel=1e-9)
    swept = cov.swept_geometry()
    assert swept.is_valid
    assert shapely.symmetric_difference(swept, ref).area < 1e-9 * ref.area
    pts = rng.uniform([0, 0], [W, H], (5000, 2))
    p = shapely.points(pts)
    far = ((shapely.distance(ref.boundary, p) > 1e-6) & (shapely.distance(cov.coverable.boundary, p) > 1e-6)
           & (shapely.distance(AREA.boundary, p) > 1e-6))
    swept_or_never = (shapely.contains_xy(ref, pts[:, 0], pts[:, 1])
                      | ~shapely.contains_xy(cov.coverable, pts[:, 0], pts[:, 1]))
    assert np.array_equal(cov.done(pts)[far], swept_or_never[far])
    expect = np.where(shapely.contains_xy(AREA, pts[:, 0], pts[:, 1]), swept_or_never * 1.0, -1.0)
    assert np.array_equal(cov.sample(pts)[far], expect[far])
    assert cov.overlap_area() >= 0.0  # the per-robot fold clipped its pieces without raising
    # Lanes exactly 2r apart are the degenerate case: rebuilding a tile's shapely geometry
    # may meet rings that touch along an edge and mend them (counted, and the areas above
    # stay exact). Nothing else may be repaired.
    assert set(cov.repairs) <= {"rings_made_valid"}, cov.repairs


def test_samples_after_a_capsule_too_long_for_the_raster():
    cov = TiledCoverage(box(0, 0, 400, 100), n_robots=1, radius=5.0)
    s, e = np.array([[20.0, 50.0]]), np.array([[380.0, 50.0]])  # spans far more cells than the raster tests
    new, _ = cov.add(s, e, np.zeros(1))
    assert new[0] == pytest.approx(capsules(s, e, [0.0], 5.0)[0].intersection(cov.coverable).area, rel=1e-12)
    p = np.array([[200.0, 50.0], [100.0, 52.0], [200.0, 90.0]])
    assert cov.done(p).tolist() == [True, True, False]
    assert cov.sample(p).tolist() == [1.0, 1.0, 0.0]


def test_geometry_keeps_a_hole_touching_its_shell_in_a_tile_of_two_shells():
    holed = Polygon([(0, 0), (10, 0), (10, 10), (0, 10)], [[(0, 5), (3, 4), (3, 6)]])  # hole starts on the shell
    two = shapely.MultiPolygon([holed, box(20, 0, 30, 10)])
    store = RingStore(1)
    store.set(np.array([0]), np.array([two], dtype=object))
    g = store.geometry(0)
    assert g.is_valid and g.area == pytest.approx(two.area, rel=1e-12)
    assert shapely.symmetric_difference(g, two).area < 1e-12
