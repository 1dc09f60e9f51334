"""Flat ring store and its compiled queries, against shapely as the reference."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import GeometryCollection, LineString, MultiPolygon, Point, Polygon, box

from sweep_env.coverage import capsules
from sweep_env.kernels import capsule_pieces
from sweep_env.rings import RingStore, boxes_inside, points_inside, region_in_convex

#: Points and boxes this close to a boundary may be answered either way.
NEAR = 1e-9
FAST = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
#: A 2 x 2 grid of 10 x 10 tiles over [0, 20]^2 (the piece tests' tile boxes).
TLO = np.array([[0.0, 0.0], [0.0, 10.0], [10.0, 0.0], [10.0, 10.0]])
THI = TLO + 10.0


def _cap_angles(quad_segs: int) -> np.ndarray:
    """The angles of one cap of a capsule with ``quad_segs`` segments per quarter circle."""
    return np.linspace(-0.5 * math.pi, 0.5 * math.pi, 2 * quad_segs + 1)


class Case(NamedTuple):
    """A tile geometry as given to the store, its polygonal part (the reference
    region) and its other parts (lines, points; they carry no area)."""

    geom: object
    region: object
    extra: object


def _rotate_rings(poly: Polygon, k_shell: int, k_hole: int) -> Polygon:
    """The same polygon with its rings starting at another vertex (the store reads
    rings by where their first vertex comes back)."""
    def rot(ring, k):
        c = np.asarray(ring.coords)[:-1]
        return np.roll(c, -(k % len(c)), axis=0)
    return Polygon(rot(poly.exterior, k_shell), [rot(h, k_hole) for h in poly.interiors])


# ---------------------------------------------------------------- strategies
def _coord(lo, hi):
    # No subnormals: GEOS's overlay, the reference here, mis-measures them.
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, allow_subnormal=False)


@st.composite
def shapes(draw, lo, hi, small=False):
    """A random box, disc or capsule (GEOS buffer, quad_segs pinned) near ``lo..hi``."""
    kind = draw(st.sampled_from(["box", "disc", "capsule"]))
    x, y = draw(_coord(lo[0] - 1, hi[0] + 1)), draw(_coord(lo[1] - 1, hi[1] + 1))
    top = 2.0 if small else 6.0
    if kind == "box":
        w, h = draw(_coord(0.05, top)), draw(_coord(0.05, top))
        return box(x, y, x + w, y + h)
    r = draw(_coord(0.05, top / 2))
    q = draw(st.sampled_from([1, 2, 3, 8]))
    if kind == "disc":
        return shapely.buffer(Point(x, y), r, quad_segs=q)
    x1, y1 = draw(_coord(lo[0] - 1, hi[0] + 1)), draw(_coord(lo[1] - 1, hi[1] + 1))
    return shapely.buffer(LineString([(x, y), (x1, y1)]), r, quad_segs=q)


@st.composite
def touching(draw, lo, hi):
    """A box with a triangular hole touching its shell at one point (given directly,
    rings starting anywhere, or as GEOS makes it), or two boxes meeting at a corner."""
    x0, y0 = draw(_coord(lo[0], lo[0] + 4)), draw(_coord(lo[1], lo[1] + 4))
    w, h = draw(_coord(1.0, 6.0)), draw(_coord(1.0, 6.0))
    x1, y1 = x0 + w, y0 + h
    form = draw(st.sampled_from(["edge", "corner", "geos_edge", "geos_corner", "multi"]))
    d = draw(st.floats(0.1, 0.9, allow_subnormal=False)) * w
    e = draw(st.floats(0.05, 0.45, allow_subnormal=False)) * h
    shell = box(x0, y0, x1, y1)
    if form == "multi":
        return shapely.MultiPolygon([shell, box(x1, y1, x1 + d, y1 + e)])
    if form.endswith("corner"):  # the hole touches the shell at the shell's corner (x1, y1)
        tri = Polygon([(x1, y1), (x1 - d, y1 - e), (x1 - 0.5 * d, y1 - 2 * e)])
    else:  # at a point of the right side: a vertex of the hole, not of the shell
        ym = 0.5 * (y0 + y1)
        tri = Polygon([(x1, ym), (x1 - d, ym - e), (x1 - d, ym + e)])
    if form.startswith("geos"):
        return shapely.difference(shell, tri)
    poly = Polygon(shell.exterior.coords, [tri.exterior.coords])
    return _rotate_rings(poly, draw(st.integers(0, 4)), draw(st.integers(0, 3)))


@st.composite
def tile_geometries(draw, lo=(0.0, 0.0), hi=(10.0, 10.0)):
    """Random tile geometries: unions of shapes less others (often MultiPolygons),
    holes touching shells, GeometryCollections with a LineString part, empties."""
    variant = draw(st.sampled_from(["plain", "plain", "multi", "touch", "touch", "gc", "empty"]))
    if variant == "empty":
        geom = draw(st.sampled_from([
            Polygon(), MultiPolygon(), GeometryCollection(), LineString([(lo[0], lo[1]), hi]),
            GeometryCollection([LineString([(lo[0], hi[1]), hi]), Point(lo)]),
        ]))
        return Case(geom, Polygon(), geom if shapely.get_type_id(geom) in (1, 7) else Polygon())
    if variant == "touch":
        region = draw(touching(lo, hi))
    else:
        adds = draw(st.lists(shapes(lo, hi), min_size=1, max_size=4))
        holes = draw(st.lists(shapes(lo, hi, small=True), max_size=3))
        region = shapely.union_all(adds)
        if holes:
            region = shapely.difference(region, shapely.union_all(holes))
        if variant == "multi":  # a part well apart from the rest
            region = shapely.union(region, box(hi[0] + 9, hi[1] + 9, hi[0] + 10, hi[1] + 11))
    if variant != "gc":
        return Case(region, region, Polygon())
    # A line through the region: it must be ignored (as a union may leave it).
    line = LineString([(draw(_coord(lo[0], hi[0])), lo[1] - 1), (draw(_coord(lo[0], hi[0])), hi[1] + 1)])
    return Case(GeometryCollection([*shapely.get_parts(region), line]), region, line)


# ---------------------------------------------------------------- helpers
def _edges(case: Case):
    """Where an answer may go either way: the region's boundary and the other parts."""
    return GeometryCollection([shapely.boundary(case.region), case.extra])


def _distance(geom, objs) -> np.ndarray:
    if geom.is_empty:
        return np.full(len(objs), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):  # empty parts give nan
        return np.nan_to_num(shapely.distance(geom, objs), nan=np.inf)


def _vertices(geom) -> np.ndarray:
    return shapely.get_coordinates(geom).reshape(-1, 2)


def _sample_points(rng, cases, frame_lo, frame_hi, n=150):
    """Uniform points over the frame and the geometries, their vertices jittered, and
    points at a vertex's exact height or abscissa (degenerate crossings)."""
    pts, tiles = [], []
    for t, case in enumerate(cases):
        b = np.array(shapely.bounds(case.geom)) if not case.geom.is_empty else np.r_[frame_lo, frame_hi]
        lo = np.minimum(frame_lo, b[:2]) - 1.0
        hi = np.maximum(frame_hi, b[2:]) + 1.0
        p = [rng.uniform(lo, hi, (n, 2))]
        v = _vertices(case.region)
        if len(v):
            v = v[rng.integers(0, len(v), 40)]
            p.append(v + rng.choice([-1e-7, 0.0, 1e-7], (len(v), 2)))
            p.append(np.c_[rng.uniform(lo[0], hi[0], len(v)), v[:, 1]])
            p.append(np.c_[v[:, 0], rng.uniform(lo[1], hi[1], len(v))])
        p = np.concatenate(p)
        pts.append(p)
        tiles.append(np.full(len(p), t))
    return np.ascontiguousarray(np.concatenate(pts)), np.concatenate(tiles).astype(np.int64)


def _check_points(store, cases, pts, tiles):
    got = points_inside(pts, tiles, *store.arrays())
    for t, case in enumerate(cases):
        sel = tiles == t
        p = pts[sel]
        ref = shapely.intersects_xy(case.geom, p[:, 0], p[:, 1])
        far = _distance(_edges(case), shapely.points(p)) > NEAR
        np.testing.assert_array_equal(got[sel][far], ref[far], err_msg=f"tile {t}: {case.geom.wkt}")
    return got


def _check_boxes(store, cases, rng, frame_lo, frame_hi, n=80):
    h = rng.uniform(0.02, 3.0, 2)
    lo, tiles = [], []
    for t, case in enumerate(cases):
        q = [rng.uniform(np.asarray(frame_lo) - 1.0, frame_hi, (n, 2))]
        v = _vertices(case.region)
        if len(v):  # boxes with a corner on the boundary: touched, never wholly inside
            q.append(v[rng.integers(0, len(v), 20)] - rng.integers(0, 2, (20, 2)) * h)
        q = np.concatenate(q)
        lo.append(q)
        tiles.append(np.full(len(q), t))
    lo = np.ascontiguousarray(np.concatenate(lo))
    tiles = np.concatenate(tiles).astype(np.int64)
    got = boxes_inside(lo, h, tiles, *store.arrays())
    for t, case in enumerate(cases):
        sel = tiles == t
        cells = shapely.box(lo[sel, 0], lo[sel, 1], lo[sel, 0] + h[0], lo[sel, 1] + h[1])
        ref = shapely.covers(case.region, cells)
        far = _distance(_edges(case), cells) > NEAR
        msg = f"tile {t}, h={h.tolist()}: {case.geom.wkt}"
        np.testing.assert_array_equal(got[sel][far], ref[far], err_msg=msg)
        assert not np.any(got[sel] & ~ref), msg  # conservative near the boundary


# ---------------------------------------------------------------- membership
@FAST
@given(st.lists(tile_geometries(), min_size=1, max_size=4), st.integers(0, 2**32 - 1),
       st.permutations(range(4)))
def test_points_and_boxes_match_shapely(cases, seed, order):
    rng = np.random.default_rng(seed)
    store = RingStore(len(cases))
    tiles = np.array([t for t in order if t < len(cases)])  # set in any order
    store.set(tiles, np.array([cases[t].geom for t in tiles], dtype=object))
    assert np.array_equal(store.tile_count > 0, [not c.region.is_empty for c in cases])
    pts, pt = _sample_points(rng, cases, (0.0, 0.0), (10.0, 10.0))
    _check_points(store, cases, pts, pt)
    _check_boxes(store, cases, rng, (0.0, 0.0), (10.0, 10.0))


def test_points_and_boxes_on_a_square_with_a_hole():
    g = box(0, 0, 10, 10).difference(box(4, 4, 6, 6))
    store = RingStore(1)
    store.set(np.array([0]), np.array([g], dtype=object))
    pts = np.array([[1.0, 1.0], [5.0, 5.0], [11.0, 5.0], [3.0, 5.0], [5.0, 4.0 - 1e-6], [-1.0, 4.0]])
    assert points_inside(pts, np.zeros(6, np.int64), *store.arrays()).tolist() == [
        True, False, False, True, True, False]
    # inside; over the hole's corner; inside; on the shell; up to the shell's corner;
    # a corner on the hole's corner; inside, left of the hole; outside
    lo = np.array([[1.0, 1.0], [3.8, 3.8], [3.5, 1.0], [0.0, 1.0], [9.5, 9.5], [6.0, 6.0], [3.0, 4.5],
                   [12.0, 1.0]])
    h = np.array([0.5, 0.5])
    got = boxes_inside(lo, h, np.zeros(len(lo), np.int64), *store.arrays())
    assert got.tolist() == [True, False, True, False, False, False, True, False]
    big = boxes_inside(np.array([[3.0, 3.0]]), np.array([4.0, 4.0]), np.zeros(1, np.int64), *store.arrays())
    assert not big[0]  # the hole lies inside the box
    # shapely's covers admits boxes touching the boundary from inside: here it is stricter
    cells = shapely.box(lo[:, 0], lo[:, 1], lo[:, 0] + h[0], lo[:, 1] + h[1])
    assert shapely.covers(g, cells).tolist() == [True, False, True, True, True, True, True, False]


def test_rings_with_repeated_vertices_are_read_ring_by_ring():
    """A ring passing its first vertex again (a repeated start, valid for GEOS)
    cannot be cut where that vertex comes back: the store reads it ring by ring."""
    shell = [(0, 0), (0, 0), (10, 0), (10, 10), (0, 10), (0, 0)]
    hole = [(2, 2), (2, 2), (2, 4), (4, 4), (4, 2), (2, 2)]
    geoms = [Polygon(shell, [hole]), box(20, 0, 30, 10), Polygon([(0, 0), (5, 0), (5, 0), (5, 5), (0, 0)])]
    assert all(shapely.is_valid(geoms))
    cases = [Case(g, g, Polygon()) for g in geoms]
    store = RingStore(3, capacity=64)
    store.set(np.arange(3), np.array(geoms, dtype=object))
    pts, pt = _sample_points(np.random.default_rng(1), cases, (0.0, 0.0), (30.0, 10.0), n=400)
    _check_points(store, cases, pts, pt)
    _check_boxes(store, cases, np.random.default_rng(2), (0.0, 0.0), (30.0, 10.0))
    for t, c in zip([0, 0, 1, 2], [[3.0, 3.0], [8.0, 5.0], [25.0, 5.0], [3.0, 1.0]], strict=True):
        disc = capsules([c], [c], [0.0], 1.5)[0]
        ref = shapely.intersection(disc, geoms[t]).area
        assert _held(store, t, disc) == pytest.approx(ref, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("geom", [
    GeometryCollection([MultiPolygon([box(0, 0, 4, 4), box(8, 8, 12, 12)]), LineString([(0, 5), (10, 5)])]),
    # what make_valid makes of two squares joined by a zero-width spike (simplify can leave one)
    shapely.make_valid(Polygon([(0, 0), (4, 0), (4, 4), (0, 4), (0, 0), (8, 8), (8, 12), (12, 12), (12, 8),
                                (8, 8), (0, 0)])),
], ids=["constructed", "make_valid"])
def test_nested_polygonal_parts_of_a_collection_are_kept(geom):
    assert shapely.get_type_id(geom) == 7 and shapely.get_type_id(shapely.get_parts(geom)[0]) == 6
    store = RingStore(1)
    store.set(np.array([0]), np.array([geom], dtype=object))
    got = points_inside(np.array([[2.0, 2.0], [10.0, 10.0]]), np.zeros(2, np.int64), *store.arrays())
    assert shapely.intersects_xy(geom, [2.0, 10.0], [2.0, 10.0]).all()
    assert got.all()


# ---------------------------------------------------------------- pieces
def _convex_arrays(poly):
    """The open CCW vertex arrays and bounding box of a convex polygon."""
    c = np.asarray(shapely.orient_polygons(poly).exterior.coords)[:-1]
    return np.ascontiguousarray(c[:, 0]), np.ascontiguousarray(c[:, 1]), len(c), np.array(poly.bounds)


def _held(store, t, poly, scratch=1024):
    """:func:`region_in_convex` of tile ``t`` and the convex polygon ``poly``, with
    scratch arrays of ``scratch`` values cut from one guarded buffer: nothing may be
    written past their ends (the kernel must make larger ones instead)."""
    cx, cy, k, bb = _convex_arrays(poly)
    pad = 4096
    buf = np.full(4 * (scratch + pad), -7.0)
    s = [buf[i * (scratch + pad):i * (scratch + pad) + scratch] for i in range(4)]
    held = region_in_convex(t, cx, cy, k, bb, *store.arrays(), *s)
    guard = np.ones(len(buf), bool)
    for i in range(4):
        guard[i * (scratch + pad):i * (scratch + pad) + scratch] = False
    assert np.all(buf[guard] == -7.0), "scratch overrun"
    return held


@st.composite
def convex_polygons(draw, case, lo, hi):
    """Convex polygons over ``lo..hi``: capsules (some clipped to a box), hulls of
    random points, and boxes spanned by the region's own vertices (edges on edges)."""
    kind = draw(st.sampled_from(["capsule", "capsule", "hull", "aligned"]))
    c = lambda: np.array([draw(_coord(lo[0] - 2, hi[0] + 2)), draw(_coord(lo[1] - 2, hi[1] + 2))])  # noqa: E731
    if kind == "capsule":
        a = c()
        b = a if draw(st.booleans()) else c()
        # The disc is oriented along the motion (any way for a still one).
        phi = math.atan2(*(b - a)[::-1]) if np.any(b != a) else draw(_coord(-math.pi, math.pi))
        poly = capsules([a], [b], [phi], draw(_coord(0.2, 4.0)), quad_segs=draw(st.sampled_from([1, 2, 8])))[0]
        if draw(st.booleans()):
            u, v = c(), c()
            poly = shapely.clip_by_rect(poly, *np.minimum(u, v), *np.maximum(u, v) + 0.5)
    elif kind == "hull":
        poly = shapely.convex_hull(shapely.multipoints([c() for _ in range(draw(st.integers(3, 10)))]))
    else:
        v = _vertices(case.region)
        if len(v) < 2:
            return Polygon()
        i, j = draw(st.integers(0, len(v) - 1)), draw(st.integers(0, len(v) - 1))
        poly = box(*np.minimum(v[i], v[j]), *np.maximum(v[i], v[j]))
    return poly if shapely.get_type_id(poly) == 3 and poly.area > 1e-6 else Polygon()


@FAST
@given(st.data())
def test_region_in_convex_matches_shapely(data):
    cases = [data.draw(tile_geometries(tuple(TLO[t] - 2), tuple(THI[t] + 2))) for t in range(4)]
    store = RingStore(4)
    store.set(np.arange(4), np.array([c.geom for c in cases], dtype=object))
    for _ in range(6):
        t = data.draw(st.integers(0, 3))
        poly = data.draw(convex_polygons(cases[t], TLO[t], THI[t]))
        if poly.is_empty:
            continue
        ref = shapely.intersection(poly, cases[t].region).area
        held = _held(store, t, poly)
        assert held == pytest.approx(ref, abs=1e-9 * poly.area), (poly.wkt, cases[t].geom.wkt)
        assert _held(store, t, poly, scratch=1) == held  # scratch arrays too small: made larger


def test_region_in_convex_of_rings_wrapping_a_disc():
    """Two wide quadrants joined at the centre: clipped to a disc, the ring follows
    the disc's arcs and gets several times its own vertices (the scratch grows)."""
    fans = shapely.union_all([box(0.01, 0.01, 50, 50), box(-50, -50, -0.01, -0.01), box(-0.02, -0.02, 0.02, 0.02)])
    holed = shapely.difference(fans, box(0.5, 0.5, 1.0, 1.0))
    assert len(fans.exterior.coords) == 13 and len(holed.interiors) == 1
    store = RingStore(2)
    store.set(np.array([0, 1]), np.array([fans, holed], dtype=object))
    disc = capsules([[0.0, 0.0]], [[0.0, 0.0]], [0.3], 2.0, quad_segs=16)[0]
    for t, g in ((0, fans), (1, holed)):
        ref = shapely.intersection(disc, g).area
        assert 0.45 * disc.area < ref < 0.5 * disc.area
        for scratch in (1, 40, 1024):
            assert _held(store, t, disc, scratch=scratch) == pytest.approx(ref, rel=1e-12)


def test_region_in_convex_ignores_rounding_sized_edges():
    # Convex and counter-clockwise but for a 1e-16 edge from (1, 1e-16) down to (1, 0).
    cx = np.array([0.0, 1.0, 1.0, 3.0, 3.0, 0.0])
    cy = np.array([1.0, 1e-16, 0.0, 0.0, 2.0, 2.0])
    poly = Polygon(np.c_[cx, cy])
    store = RingStore(1)
    store.set(np.array([0]), np.array([box(-1, -1, 4, 4)], dtype=object))  # holds all of it
    s = [np.empty(64) for _ in range(4)]
    held = region_in_convex(0, cx, cy, 6, np.array(poly.bounds), *store.arrays(), *s)
    assert held == pytest.approx(poly.area, rel=1e-12)  # 4.0 (x >= 1 only) instead of 5.5


def test_held_area_of_a_disc_clipped_at_a_vertex():
    # A still disc (quad_segs 3) crossing the tile's bottom y = 0 where two of its
    # vertices lie, one of them at y = 1.7e-16 (0.5 - sin(pi/6) in floating point).
    store = RingStore(1)
    store.set(np.array([0]), np.array([box(0, 0, 3, 1)], dtype=object))
    p = np.array([[3.0, 0.5]])
    _, _, coords, offsets, area, held = capsule_pieces(
        p, p, np.zeros(1), 1.0, _cap_angles(3), np.zeros(2), np.full(2, 10.0), 1, 1, np.ones(1, bool),
        np.zeros((1, 2)), np.full((1, 2), 10.0), store.arrays())
    ref = shapely.clip_by_rect(capsules(p, p, [0.0], 1.0, quad_segs=3)[0], 0, 0, 10, 10)
    assert area[0] == pytest.approx(ref.area, rel=1e-12)
    assert held[0] == pytest.approx(shapely.intersection(ref, box(0, 0, 3, 1)).area, rel=1e-9)


def _tile_range(lo, hi):
    """Clamped first and last tile index per axis of boxes ``lo..hi`` on the 2 x 2 grid."""
    return np.clip(np.floor(lo / 10.0), 0, 1).astype(int), np.clip(np.floor(hi / 10.0), 0, 1).astype(int)


def _check_pieces(store, cases, p0, p1, phi, radius, q, live=None):
    """Run :func:`capsule_pieces` and check every piece against shapely."""
    live = np.ones(4, bool) if live is None else live
    caps = capsules(p0, p1, phi, radius, quad_segs=q)
    pc, pt, coords, offsets, area, held = capsule_pieces(
        p0, p1, phi, radius, _cap_angles(q), np.zeros(2), np.full(2, 10.0), 2, 2, live, TLO, THI,
        store.arrays())
    # One piece per live tile the capsule's box (segment box grown by the radius) meets.
    lo, hi = np.minimum(p0, p1) - radius, np.maximum(p0, p1) + radius
    a, b = _tile_range(lo, hi)
    want = [(c, ix * 2 + iy) for c in range(len(p0)) for ix in range(a[c, 0], b[c, 0] + 1)
            for iy in range(a[c, 1], b[c, 1] + 1) if live[ix * 2 + iy]]
    assert list(zip(pc.tolist(), pt.tolist(), strict=True)) == want
    assert offsets.shape == (len(pc) + 1,) and offsets[0] == 0 and offsets[-1] == len(coords)
    for j, (c, t) in enumerate(zip(pc.tolist(), pt.tolist(), strict=True)):
        cap = caps[c]
        tol = 1e-9 * cap.area
        ref = shapely.clip_by_rect(cap, *TLO[t], *THI[t])
        inside = bool(np.all(lo[c] >= TLO[t]) and np.all(hi[c] < THI[t]))  # not clipped
        assert area[j] == pytest.approx(ref.area, abs=tol)
        assert held[j] == pytest.approx(shapely.intersection(ref, cases[t].region).area, abs=tol)
        ring = coords[offsets[j]:offsets[j + 1]]
        if inside:  # the capsule itself, vertex for vertex
            np.testing.assert_allclose(ring, np.asarray(cap.exterior.coords), rtol=0, atol=1e-12)
        if len(ring) == 0:
            assert ref.area <= tol
            continue
        assert len(ring) >= 4 and np.array_equal(ring[0], ring[-1])
        assert not np.any(np.all(ring[1:] == ring[:-1], axis=1)), "consecutive duplicate vertices"
        piece = Polygon(ring)
        assert piece.area == pytest.approx(area[j], rel=1e-12, abs=1e-300)
        if area[j] > tol:
            assert piece.exterior.is_ccw and piece.is_valid
        assert shapely.symmetric_difference(piece, ref).area < max(1e-9, tol)
    return pc, pt, area, held


@st.composite
def capsule_sets(draw):
    """Random capsules over the tile grid (some still: ``p0 == p1``), a radius and quad_segs."""
    n = draw(st.integers(1, 6))
    radius = draw(_coord(0.2, 4.0))
    q = draw(st.sampled_from([1, 2, 3, 8]))
    p0, p1, phi = [], [], []
    for _ in range(n):
        a = np.array([draw(_coord(-3.0, 23.0)), draw(_coord(-3.0, 23.0))])
        ang = draw(_coord(-math.pi, math.pi))
        length = draw(st.one_of(st.just(0.0), _coord(0.0, 9.0)))
        p0.append(a)
        p1.append(a + length * np.array([math.cos(ang), math.sin(ang)]))
        phi.append(ang)
    return np.array(p0), np.array(p1), np.array(phi), radius, q


@FAST
@given(capsule_sets(), st.lists(st.booleans(), min_size=4, max_size=4), st.data())
def test_capsule_pieces_match_shapely(caps_args, live, data):
    # Each tile's geometry lies around its own tile box (and reaches past it).
    cases = [data.draw(tile_geometries(tuple(TLO[t] - 2), tuple(THI[t] + 2))) for t in range(4)]
    store = RingStore(4)
    store.set(np.arange(4), np.array([c.geom for c in cases], dtype=object))
    _check_pieces(store, cases, *caps_args, live=np.array(live) | [True, False, False, False])


def test_capsule_pieces_of_clipped_and_still_capsules():
    whole = box(-5, -5, 25, 25)
    cases = [Case(whole, whole, Polygon()), Case(Polygon(), Polygon(), Polygon()),
             Case(box(10, 0, 15, 10), box(10, 0, 15, 10), Polygon()),
             Case(GeometryCollection(), Polygon(), Polygon())]
    store = RingStore(4)
    store.set(np.arange(4), np.array([c.geom for c in cases], dtype=object))
    p0 = np.array([[5.0, 5.0], [8.0, 5.0], [9.0, 9.0], [12.5, 5.0]])
    p1 = np.array([[5.0, 5.0], [12.0, 5.0], [9.0, 9.0], [12.5, 5.0]])
    phi = np.array([0.4, 0.0, 1.0, 2.0])
    pc, pt, area, held = _check_pieces(store, cases, p0, p1, phi, 1.5, 8)
    caps = capsules(p0, p1, phi, 1.5)
    assert pc.tolist() == [0, 1, 1, 2, 2, 2, 2, 3] and pt.tolist() == [0, 0, 2, 0, 1, 2, 3, 2]
    # The still disc at (5, 5) lies in tile 0, wholly held.
    assert held[0] == pytest.approx(area[0], rel=1e-12) and area[0] == pytest.approx(caps[0].area, rel=1e-12)
    # The drive from x=8 to 12 is cut at x=10; tile 2's box(10, 0, 15, 10) holds its right part.
    assert area[1] + area[2] == pytest.approx(caps[1].area, rel=1e-12)
    assert held[2] == pytest.approx(area[2], rel=1e-12)
    assert held[4] == 0.0  # tile 1 is empty
    assert area[3:7].sum() == pytest.approx(caps[2].area, rel=1e-12)
    assert held[7] == pytest.approx(area[7], rel=1e-12) == pytest.approx(caps[3].area, rel=1e-12)


# ---------------------------------------------------------------- the store
def _random_geometry(rng, lo, hi):
    """A union of random capsules and boxes less random holes (many rings at times)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    parts = []
    for _ in range(rng.integers(1, 4)):
        a, b = rng.uniform(lo, hi, (2, 2))
        if rng.random() < 0.5:
            parts.append(shapely.buffer(LineString([a, b]), rng.uniform(0.3, 2.5), quad_segs=int(rng.integers(1, 9))))
        else:
            parts.append(box(*np.minimum(a, b), *np.maximum(a, b) + 0.1))
    g = shapely.union_all(parts)
    if rng.random() < 0.5:  # a grid of small holes: more rings than the initial ring capacity
        c = rng.uniform(lo, hi, (rng.integers(1, 12), 2))
        g = shapely.difference(g, shapely.union_all(shapely.buffer(shapely.points(c), 0.2, quad_segs=2)))
    return g


@FAST
@given(st.integers(0, 2**32 - 1),
       st.lists(st.sets(st.integers(0, 2), min_size=1), min_size=10, max_size=30))
def test_store_stays_exact_through_many_sets(seed, calls):
    rng = np.random.default_rng(seed)
    n_tiles = 3
    store = RingStore(n_tiles, capacity=64)
    current = [Polygon()] * n_tiles
    bound = 0
    for tiles in calls:
        tiles = np.array(sorted(tiles))
        rng.shuffle(tiles)
        new = [Polygon() if rng.random() < 0.1 else _random_geometry(rng, (0, 0), (10, 10)) for _ in tiles]
        live = sum(shapely.get_num_coordinates(current))
        bound = max(bound, live + sum(shapely.get_num_coordinates(new)))
        store.set(tiles, np.array(new, dtype=object))
        for t, g in zip(tiles.tolist(), new, strict=True):
            current[t] = g
        cases = [Case(g, g, Polygon()) for g in current]
        pts, pt = _sample_points(rng, cases, (0.0, 0.0), (10.0, 10.0), n=40)
        _check_points(store, cases, pts, pt)
        assert store.n_xy <= len(store.xy) and store.n_rings <= len(store.ring_start)
    _check_boxes(store, cases, rng, (0.0, 0.0), (10.0, 10.0), n=30)
    # Memory stays bounded by the live geometry (compaction, then growth by doubling;
    # the vertex array also doubles when only the ring arrays must grow).
    assert len(store.xy) <= 64 + 12 * bound


def test_store_compacts_and_grows():
    rng = np.random.default_rng(7)
    store = RingStore(2, capacity=64)
    current = [Polygon(), Polygon()]
    n_before, shrunk, bound, total = 0, False, 0, 0
    for i in range(150):
        g = _random_geometry(rng, (0, 0), (10, 10))
        bound = max(bound, int(sum(shapely.get_num_coordinates([*current, g]))))
        total += int(shapely.get_num_coordinates(g))
        store.set(np.array([i % 2]), np.array([g], dtype=object))
        current[i % 2] = g
        shrunk |= store.n_xy < n_before
        n_before = store.n_xy
        if i % 10 == 0 or i > 140:
            cases = [Case(c, c, Polygon()) for c in current]
            _check_points(store, cases, *_sample_points(rng, cases, (0.0, 0.0), (10.0, 10.0), n=60))
    assert shrunk, "compaction never ran"
    assert len(store.xy) > 64 and len(store.ring_start) > 8, "the store never grew"
    # Bounded by the live geometry, far below everything ever stored.
    assert len(store.xy) <= 64 + 12 * bound < total
    # Compacted, only the two tiles' open rings are left.
    rings = shapely.get_rings(shapely.get_parts(np.array(current, dtype=object)))
    store._compact()
    assert store.n_xy == int(shapely.get_num_coordinates(rings).sum()) - len(rings)
    assert store.n_rings == len(rings) == store.tile_count.sum()
    cases = [Case(c, c, Polygon()) for c in current]
    _check_points(store, cases, *_sample_points(rng, cases, (0.0, 0.0), (10.0, 10.0)))


def test_copy_from_is_independent():
    rng = np.random.default_rng(3)
    first = [_random_geometry(rng, (0, 0), (10, 10)) for _ in range(3)]
    second = [_random_geometry(rng, (0, 0), (10, 10)) for _ in range(3)]
    a = RingStore(3, capacity=64)
    a.set(np.arange(3), np.array(first, dtype=object))
    b = RingStore(3, capacity=64)
    b.copy_from(a)
    cases = [Case(g, g, Polygon()) for g in first]
    pts, pt = _sample_points(rng, cases, (0.0, 0.0), (10.0, 10.0))
    assert np.array_equal(points_inside(pts, pt, *a.arrays()), points_inside(pts, pt, *b.arrays()))
    # Change a's tile 0 and b's tiles 1 and 2 (many times: b grows and compacts on its own).
    a.set(np.array([0]), np.array([second[0]], dtype=object))
    for _ in range(10):
        b.set(np.array([1, 2]), np.array(second[1:], dtype=object))
    a_cases = [Case(g, g, Polygon()) for g in (second[0], first[1], first[2])]
    b_cases = [Case(g, g, Polygon()) for g in (first[0], second[1], second[2])]
    pa = _check_points(a, a_cases, pts, pt)
    pb = _check_points(b, b_cases, pts, pt)
    assert not np.array_equal(pa, pb)  # they did diverge
    assert a.xy is not b.xy and a.tile_first is not b.tile_first


def test_emptied_tile_has_nothing_inside():
    g = box(0, 0, 10, 10)
    store = RingStore(2)
    store.set(np.array([0, 1]), np.array([g, g], dtype=object))
    pts = np.random.default_rng(0).uniform(0.1, 9.9, (200, 2))
    t0 = np.zeros(len(pts), np.int64)
    assert points_inside(pts, t0, *store.arrays()).all()
    assert _held(store, 0, box(2, 2, 8, 8)) == pytest.approx(36.0, rel=1e-12)
    for empty in (Polygon(), MultiPolygon(), GeometryCollection(), LineString([(0, 0), (10, 10)])):
        store.set(np.array([0]), np.array([empty], dtype=object))
        assert not points_inside(pts, t0, *store.arrays()).any()
        assert not boxes_inside(pts, np.array([0.05, 0.05]), t0, *store.arrays()).any()
        assert _held(store, 0, box(2, 2, 8, 8)) == 0.0
        assert points_inside(pts, t0 + 1, *store.arrays()).all()  # the other tile is untouched
        store.set(np.array([0]), np.array([g], dtype=object))
        assert points_inside(pts, t0, *store.arrays()).all()


# ---------------------------------------------------------------- orientation
@FAST
@given(capsule_sets(), st.data())
def test_clockwise_shells_give_the_same_answers(caps_args, data):
    cases = [data.draw(tile_geometries(tuple(TLO[t] - 2), tuple(THI[t] + 2))) for t in range(4)]
    cw = [Case(shapely.orient_polygons(c.geom, exterior_cw=True), c.region, c.extra) for c in cases]
    for c in cw:  # really clockwise shells and counter-clockwise holes now
        for p in shapely.get_parts(c.geom):
            if shapely.get_type_id(p) == 3 and not p.is_empty:
                assert not p.exterior.is_ccw and all(h.is_ccw for h in p.interiors)
    ccw_store, cw_store = RingStore(4), RingStore(4)
    ccw_store.set(np.arange(4), np.array([c.geom for c in cases], dtype=object))
    cw_store.set(np.arange(4), np.array([c.geom for c in cw], dtype=object))
    _, _, _, held_ccw = _check_pieces(ccw_store, cases, *caps_args)
    _, _, _, held_cw = _check_pieces(cw_store, cw, *caps_args)
    np.testing.assert_allclose(held_cw, held_ccw, rtol=1e-12, atol=1e-12)
    pts, pt = _sample_points(np.random.default_rng(0), cases, (0.0, 0.0), (20.0, 20.0), n=60)
    assert np.array_equal(points_inside(pts, pt, *cw_store.arrays()), _check_points(ccw_store, cases, pts, pt))
