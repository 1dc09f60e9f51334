"""The spiral cuts' fast paths give the answers of the plain computations they replace.

- ``_ends_near`` decides whether a path is longer than twice the reach from as short a prefix as
  decides it, not from the whole path's length;
- ``_cover_hits`` tests the sample groups that share one set of covering paths in one
  ``points_within`` call, not one call per group;
- ``_Cutter.exact_loss`` unions the discs of the paths that reach the dropped strip only, not of
  every path in its box.

Each is compared with the plain version (written out here) on random input, and the whole plan
with all three plain versions put back on the small built-in maps at r = 15 and 30: the same T to
1e-9, the same coverage and the same number of cuts.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Polygon

from areas import SMALL_MAPS, builtin_map
from planners import plan_sweep
from planners import spiral as S
from planners.graph import arc_lengths


def _ends_near_plain(c: np.ndarray, reach: float) -> list[np.ndarray]:
    L = float(arc_lengths(c)[-1])
    if L <= 2 * reach:
        return [c]
    return [S._trim(c, reach)[0], S._trim(c[::-1], reach)[0]]


def _cover_hits_plain(groups, reach: float, size: float) -> None:
    for g in groups:
        g.hit = np.zeros(len(g.points), bool) if g.cover is None else S.points_within(g.points, g.cover, reach, size)


def _exact_loss_plain(self, vertex, cut, memo) -> float:
    r = self.r
    if not memo:
        win, lines = self.window(vertex)
        memo.extend([self.end_map(vertex), lines, shapely.clip_by_rect(self.coverable, *win)])
    ends, lines, cov_win = memo
    removed, skip, extra = S._what_changes(cut, ends)
    region = shapely.intersection(shapely.buffer(LineString(removed), r * S._R_EXACT, quad_segs=S._EXACT_SEGS),
                                  cov_win)
    if region.is_empty:
        return 0.0
    x0, y0, x1, y1 = region.bounds
    box = (x0 - r, y0 - r, x1 + r, y1 + r)
    geoms = [*(g for t, g in lines.items() if t not in skip), *(LineString(c) for c in extra)]
    geoms = [g for g in shapely.clip_by_rect(np.asarray(geoms, dtype=object), *box) if not g.is_empty]
    if geoms:
        region = shapely.difference(region, shapely.union_all(shapely.buffer(geoms, r, quad_segs=S._EXACT_SEGS)))
    return float(region.area)


_coord = st.floats(-200.0, 200.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(_coord, _coord), min_size=2, max_size=120), st.floats(0.01, 300.0))
def test_ends_near_decides_from_a_prefix_as_from_the_whole_length(points, reach):
    c = np.array(points, dtype=float)
    fast, plain = S._ends_near(c, reach), _ends_near_plain(c, reach)
    assert len(fast) == len(plain)
    for a, b in zip(fast, plain, strict=True):
        np.testing.assert_array_equal(a, b)


def test_ends_near_long_path_just_over_and_under_twice_the_reach():
    # 200 unit steps: the prefix test has to read the whole path to decide 'not longer'
    c = np.column_stack([np.arange(201.0), np.zeros(201)])
    for reach in (99.999, 100.0, 100.001, 3.0):
        fast, plain = S._ends_near(c, reach), _ends_near_plain(c, reach)
        assert [len(x) for x in fast] == [len(x) for x in plain]
        for a, b in zip(fast, plain, strict=True):
            np.testing.assert_array_equal(a, b)


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_cover_hits_in_one_call_equal_one_call_per_group(data):
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    d = data.draw(st.floats(0.5, 20.0))
    covers = [rng.uniform(-50, 50, size=(int(rng.integers(1, 30)), 4)) for _ in range(data.draw(st.integers(1, 3)))]
    # points near and at the threshold distance of the segments as well as random ones
    groups = []
    for _ in range(data.draw(st.integers(1, 6))):
        pts = rng.uniform(-60, 60, size=(int(rng.integers(0, 40)), 2))
        pick = data.draw(st.integers(-1, len(covers) - 1))
        cover = None if pick < 0 else covers[pick]
        if cover is not None and len(pts):
            s = cover[rng.integers(0, len(cover), size=len(pts))]
            t = rng.uniform(0, 1, size=(len(pts), 1))
            foot = s[:, :2] + t * (s[:, 2:] - s[:, :2])
            ang = rng.uniform(0, 2 * np.pi, size=len(pts))
            pts[: len(pts) // 2] = (foot + d * np.column_stack([np.cos(ang), np.sin(ang)]))[: len(pts) // 2]
        groups.append((pts, cover))
    size = 200.0
    fast = [S._Samples(p, np.ones(len(p)), c) for p, c in groups]
    plain = [S._Samples(p, np.ones(len(p)), c) for p, c in groups]
    S._cover_hits(fast, d, size)
    _cover_hits_plain(plain, d, size)
    for a, b in zip(fast, plain, strict=True):
        np.testing.assert_array_equal(a.hit, b.hit)


def _plain(monkeypatch):
    monkeypatch.setattr(S, "_ends_near", _ends_near_plain)
    monkeypatch.setattr(S, "_cover_hits", _cover_hits_plain)
    monkeypatch.setattr(S._Cutter, "exact_loss", _exact_loss_plain)


def _robots(name: str, r: float) -> int:
    # enough robots for the parts a large radius splits the map into
    return {("office", 30.0): 7}.get((name, r), 5)


@pytest.mark.parametrize("r", [15.0, 30.0])
@pytest.mark.parametrize("name", [m for m in SMALL_MAPS if m != "pillar_hall"] + ["pillar_hall"])
def test_plans_with_the_fast_paths_equal_the_plain_ones(monkeypatch, name, r):
    area = builtin_map(name)
    k = _robots(name, r)
    try:
        fast = plan_sweep(area, k, r, avoid_conflicts=False)
    except ValueError as e:
        assert "fits nowhere" in str(e)  # pillar_hall at r = 30: no plan either way
        return
    with monkeypatch.context() as m:
        _plain(m)
        plain = plan_sweep(area, k, r, avoid_conflicts=False)
    assert math.isclose(fast.tour_length, plain.tour_length, rel_tol=0, abs_tol=1e-9)
    assert fast.diagnostics["spiral_cuts"] == plain.diagnostics["spiral_cuts"]
    assert math.isclose(fast.diagnostics["coverage"], plain.diagnostics["coverage"], rel_tol=0, abs_tol=1e-12)


@settings(max_examples=15, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 300), st.floats(0, 300)), min_size=5, max_size=12),
       st.floats(8.0, 15.0))
def test_plans_on_random_polygons_with_the_fast_paths_equal_the_plain_ones(points, r):
    poly = shapely.convex_hull(shapely.multipoints(points))
    if not isinstance(poly, Polygon) or poly.area < 40 * r * r:
        return
    # a notch and a hole make rings with corners and medial spurs
    x0, y0, x1, y1 = poly.bounds
    cx, cy = poly.centroid.x, poly.centroid.y
    hole = shapely.box(cx - 0.1 * (x1 - x0), cy - 0.1 * (y1 - y0), cx + 0.1 * (x1 - x0), cy + 0.1 * (y1 - y0))
    area = shapely.difference(poly, hole)
    if not isinstance(area, Polygon) or not area.is_valid:
        return
    try:
        fast = plan_sweep(area, 2, r, avoid_conflicts=False)
    except ValueError:
        return  # too narrow for the disc at this radius: not what this test is about
    with pytest.MonkeyPatch.context() as m:
        _plain(m)
        plain = plan_sweep(area, 2, r, avoid_conflicts=False)
    assert math.isclose(fast.tour_length, plain.tour_length, rel_tol=0, abs_tol=1e-9)
    assert fast.diagnostics["spiral_cuts"] == plain.diagnostics["spiral_cuts"]
