"""Tests of procedural work areas (areas.procgen); their speed is measured in benchmarks/procgen_speed.py."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from areas import QUAD_SEGS, coverable_region, free_space
from areas.procgen import RandomLayout, random_area, random_layout

SEEDS = st.integers(min_value=0, max_value=2**32 - 1)
FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _coverable_fraction(area: Polygon, r: float) -> float:
    return coverable_region(area, r).area / area.area


@FAST
@given(seed=SEEDS)
def test_area_is_valid_connected_and_coverable(seed):
    area = random_area(seed)
    assert isinstance(area, Polygon)
    assert area.is_valid and area.area > 0
    free = free_space(area, 15.0)
    assert free.geom_type == "Polygon" and not free.is_empty
    assert _coverable_fraction(area, 15.0) >= 0.6
    # The default size is drawn in [10, 26.7] sweep radii per side.
    x0, y0, x1, y1 = area.bounds
    assert (x0, y0) == (0.0, 0.0)
    assert 150.0 <= x1 <= 400.0 and 150.0 <= y1 <= 400.0


@settings(max_examples=25, deadline=None)
@given(seed=SEEDS, r=st.floats(min_value=2.0, max_value=40.0))
def test_connected_for_any_radius(seed, r):
    layout = random_layout(seed, sweep_radius=r)
    free = free_space(layout.area, r)
    assert free.geom_type == "Polygon"
    assert layout.coverable_fraction == pytest.approx(_coverable_fraction(layout.area, r), abs=1e-9)
    assert layout.coverable_fraction >= 0.6
    for door, width in zip(layout.doorways, layout.door_widths, strict=True):
        assert width >= 2 * r + 0.25 * r - 1e-9
        # A doorway's opening is part of the area: nothing stands in it.
        assert door.difference(layout.area).area <= 1e-9 * door.area


@FAST
@given(seed=SEEDS)
def test_same_seed_same_polygon_bit_for_bit(seed):
    a = random_area(seed, sweep_radius=12.0)
    b = random_area(seed, sweep_radius=12.0)
    assert a.wkb == b.wkb
    g1, g2 = np.random.default_rng(seed), np.random.default_rng(seed)
    assert random_area(g1).wkb == random_area(g2).wkb
    # A generator is advanced: the next draw from it is another area.
    assert random_area(g1).wkb != random_area(seed).wkb


def test_walls_are_subtracted_and_doorways_clear():
    for seed in range(30):
        layout = random_layout(seed, walls=True)
        assert layout.walls, f"seed {seed}: walls=True drew no wall"
        assert layout.doorways
        for wall in layout.walls:
            assert layout.area.intersection(wall).area <= 1e-9
        for door in layout.doorways:
            assert layout.area.contains(door.buffer(-1e-6, quad_segs=QUAD_SEGS))
        # Obstacles keep clear of doorways by a sweep radius.
        for obstacle in layout.obstacles:
            assert shapely.distance(obstacle, shapely.union_all(layout.doorways)) >= 15.0


def test_variety_over_seeds():
    layouts = [random_layout(s) for s in range(80)]
    areas = [lay.area for lay in layouts]
    assert len({a.wkb for a in areas}) == len(areas)
    with_holes = sum(len(a.interiors) > 0 for a in areas)
    with_walls = sum(len(lay.walls) > 0 for lay in layouts)
    not_rect = sum(len(lay.shell.exterior.coords) > 5 for lay in layouts)
    assert 0 < with_holes < len(areas)
    assert 0 < with_walls < len(areas)
    assert 0 < not_rect < len(areas)
    # Obstacle outlines: triangles (3), rectangles (4), L-shapes (6), discs (32 vertices).
    vertex_counts = {len(o.exterior.coords) - 1 for lay in layouts for o in lay.obstacles}
    assert {3, 4, 6, 32} <= vertex_counts
    # Rectangles are rotated, not all axis-aligned.
    rects = [o for lay in layouts for o in lay.obstacles if len(o.exterior.coords) == 5]
    tilted = [o for o in rects if abs(o.envelope.area - o.area) > 1e-6 * o.area]
    assert tilted


def test_options_walls_obstacles_size():
    plain = random_layout(5, walls=False, obstacles=0, size=(200.0, 120.0))
    assert plain.walls == () and plain.doorways == () and plain.obstacles == ()
    assert len(plain.area.interiors) == 0
    assert plain.area.bounds == (0.0, 0.0, 200.0, 120.0)
    assert plain.size == (200.0, 120.0)
    square = random_area(5, size=300.0)
    assert square.bounds == (0.0, 0.0, 300.0, 300.0)
    # Many obstacles asked for: some are dropped, the guarantees hold.
    crowded = random_layout(2, walls=False, obstacles=60, size=200.0)
    assert 0 < len(crowded.obstacles) <= 60
    assert free_space(crowded.area, 15.0).geom_type == "Polygon"
    assert crowded.coverable_fraction >= 0.6
    strict = random_layout(2, walls=False, obstacles=60, size=200.0, min_coverable=0.9)
    assert _coverable_fraction(strict.area, 15.0) >= 0.9


def test_wide_door_margin():
    layout = random_layout(4, walls=True, door_margin=10.0)
    assert layout.door_widths and min(layout.door_widths) >= 40.0


@pytest.mark.parametrize(
    "kwargs, exc, words",
    [
        ({"sweep_radius": 0.0}, ValueError, "sweep_radius"),
        ({"sweep_radius": -2.0}, ValueError, "sweep_radius"),
        ({"sweep_radius": float("nan")}, ValueError, "sweep_radius"),
        ({"sweep_radius": float("inf")}, ValueError, "sweep_radius"),
        ({"sweep_radius": "15"}, TypeError, "sweep_radius"),
        ({"size": 50.0}, ValueError, "6*sweep_radius"),
        ({"size": 1e6}, ValueError, "200*sweep_radius"),
        ({"size": (200.0, -1.0)}, ValueError, "height"),
        ({"size": (200.0, float("nan"))}, ValueError, "height"),
        ({"size": (1.0, 2.0, 3.0)}, TypeError, "size"),
        ({"size": "big"}, TypeError, "size"),
        ({"walls": "yes"}, TypeError, "walls"),
        ({"obstacles": -1}, ValueError, "obstacles"),
        ({"obstacles": 2.5}, TypeError, "obstacles"),
        ({"door_margin": 0.0}, ValueError, "door_margin"),
        ({"min_coverable": 1.0}, ValueError, "min_coverable"),
        ({"min_coverable": 0.0}, ValueError, "min_coverable"),
    ],
)
def test_bad_arguments(kwargs, exc, words):
    with pytest.raises(exc, match=words.replace("*", r"\*")):
        random_area(0, **kwargs)


@pytest.mark.parametrize("rng, exc", [(1.5, TypeError), (True, TypeError), ("7", TypeError),
                                      (None, TypeError), (-3, ValueError)])
def test_bad_rng(rng, exc):
    with pytest.raises(exc, match="rng"):
        random_area(rng)


def test_layout_validates_itself():
    good = random_layout(1)
    with pytest.raises(ValueError, match="door_widths"):
        RandomLayout(**{**good.__dict__, "door_widths": good.door_widths + (1.0,)})
    with pytest.raises(TypeError, match="area"):
        RandomLayout(**{**good.__dict__, "area": "POLYGON"})

