"""The compiled union of a convex polygon into a tile's rings, and its use by the tiled
coverage, against shapely/GEOS as the reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, MultiPolygon, Point, Polygon, box

from sweep_env.clipper import unite_convex
from sweep_env.coverage import TiledCoverage, capsules
from sweep_env.kernels import piece_held, unite_capsule
from sweep_env.rings import RingStore, points_inside

FAST = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
#: The kernel's tolerance for the ~10-unit test frame (TiledCoverage uses 1e-9 * radius).
EPS = 1e-9
#: Points this close to a boundary may be answered either way.
NEAR = 1e-9
#: Where random regions and polygons live.
FRAME = (-3.0, -3.0, 13.0, 13.0)


# ---------------------------------------------------------------- helpers
def _arc(quad_segs: int) -> np.ndarray:
    """The cap angles of a capsule with ``quad_segs`` segments per quarter circle."""
    return np.linspace(-0.5 * math.pi, 0.5 * math.pi, 2 * quad_segs + 1)


def _convex_arrays(poly):
    """Open counter-clockwise vertex arrays of a convex polygon."""
    c = np.asarray(shapely.orient_polygons(poly).exterior.coords)[:-1]
    return np.ascontiguousarray(c[:, 0]), np.ascontiguousarray(c[:, 1])


def _store(region, tile=1, n_tiles=3):
    """A store holding ``region`` as tile ``tile`` and a decoy square in every other tile."""
    store = RingStore(n_tiles, capacity=64)
    geoms = [box(20.0 + 3 * t, 0.0, 22.0 + 3 * t, 2.0) for t in range(n_tiles)]
    geoms[tile] = region
    store.set(np.arange(n_tiles), np.array(geoms, dtype=object))
    return store


def _shoelace(ring):
    """Signed area of an open ring (counter-clockwise positive)."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _signed_areas(xy, lens):
    """Signed areas of the closed rings ``xy`` (``lens`` vertices each)."""
    return np.array([_shoelace(r[:-1]) for r in np.split(xy, np.cumsum(lens)[:-1]) if len(r)])


def _check_points(store, t, ref, rng, extra=()):
    """``points_inside`` on tile ``t`` agrees with shapely on ``ref`` off its boundary."""
    pts = [rng.uniform(FRAME[:2], FRAME[2:], (200, 2))]
    for g in (ref, *extra):
        v = shapely.get_coordinates(g)
        if len(v):  # points next to vertices: where rings meet, cross and end
            v = v[rng.integers(0, len(v), 60)]
            pts.append(v + rng.choice([-1e-7, 0.0, 1e-7], (len(v), 2)))
    pts = np.ascontiguousarray(np.concatenate(pts))
    got = points_inside(pts, np.full(len(pts), t, np.int64), *store.arrays())
    want = shapely.intersects_xy(ref, pts[:, 0], pts[:, 1])
    far = shapely.distance(shapely.boundary(ref), shapely.points(pts)) > NEAR
    np.testing.assert_array_equal(got[far], want[far])


def _stored_rings(store, t):
    """Tile ``t``'s stored (open) rings."""
    f, c = int(store.tile_first[t]), int(store.tile_count[t])
    return [store.xy[store.ring_start[q]:store.ring_start[q] + store.ring_len[q]].copy() for q in range(f, f + c)]


def _ring_areas(store, t):
    """Signed areas of tile ``t``'s stored (open) rings."""
    return np.array([_shoelace(r) for r in _stored_rings(store, t)])


def _polygons_of(rings):
    """The geometry of open oriented rings, built here (not mended): every hole goes to
    the smallest shell around its first vertex."""
    shells = [r for r in rings if _shoelace(r) > 0]
    holes = [r for r in rings if _shoelace(r) < 0]
    if not shells:
        return Polygon()
    outer = np.array([Polygon(r) for r in shells], dtype=object)
    own: list = [[] for _ in shells]
    for h in holes:
        around = np.flatnonzero(shapely.contains_xy(outer, h[0, 0], h[0, 1]))
        assert len(around), "a hole outside every shell"
        own[around[np.argmin(shapely.area(outer[around]))]].append(h)
    return MultiPolygon([Polygon(sh, hs) for sh, hs in zip(shells, own, strict=True)])


def _check_exact(region, poly, res, store, t, rng, check_gain=True):
    """An ``ok`` union (``res``: ok, new rings, their lengths, kept rings, gain) is
    GEOS's union: the kept and new rings' signed areas sum to its area (the gain is
    the change), and they make a valid geometry with no area of difference from it,
    holding the same points."""
    _, xy, lens, kept, gain = res
    ref = shapely.union(region, poly)
    scale = ref.area + 1.0
    msg = f"region={region.wkt}\npoly={poly.wkt}"
    assert lens.sum() == len(xy) and np.all(lens >= 4), msg
    if len(lens):
        starts = np.concatenate([[0], np.cumsum(lens)[:-1]]).astype(np.int64)
        assert np.array_equal(xy[starts], xy[starts + lens - 1]), "rings must be closed"
    old = _ring_areas(store, t)
    assert kept.shape == old.shape
    new_area = old[kept].sum() + _signed_areas(xy, lens).sum()
    assert abs(new_area - ref.area) <= 1e-9 * scale, msg
    if check_gain:
        assert abs(gain - (ref.area - region.area)) <= 1e-9 * scale, msg
        assert abs(gain - (new_area - old.sum())) <= 1e-9 * scale, msg
    others = [store.geometry(q) for q in range(store.n_tiles) if q != t]
    old_rings = _stored_rings(store, t)
    rings = [r for r, k in zip(old_rings, kept, strict=True) if k]
    rings += [r[:-1] for r in np.split(xy, np.cumsum(lens)[:-1]) if len(r)]
    got = _polygons_of(rings)
    assert got.is_valid, f"{shapely.is_valid_reason(got)}\n{msg}"
    assert shapely.symmetric_difference(got, ref).area < 1e-9 * scale, msg
    store.set_rings(t, xy, lens, kept)
    assert shapely.symmetric_difference(store.geometry(t), ref).area < 1e-9 * scale, msg
    _check_points(store, t, ref, rng, extra=(poly,))
    # the other tiles are untouched
    for q, g in zip([q for q in range(store.n_tiles) if q != t], others, strict=True):
        assert shapely.equals(store.geometry(q), g)


def _unite(region, poly, eps=EPS, tile=1):
    store = _store(region, tile)
    px, py = _convex_arrays(poly)
    return store, unite_convex(tile, px, py, *store.arrays(), eps)


def _exact_or_gives_up(region, poly, eps=EPS, seed=0):
    """The kernel's contract: ``ok`` False, or the exact union."""
    store, res = _unite(region, poly, eps)
    if res[0]:
        _check_exact(region, poly, res, store, 1, np.random.default_rng(seed))
    return bool(res[0])


# ---------------------------------------------------------------- strategies
def _coord(lo, hi):
    # Nothing closer to zero than 1e-9 but zero itself: GEOS's overlay, the reference
    # here, mis-measures coordinates near the subnormal range (2.2e-308 for 0 moved
    # an area by 3e-3).
    floats = st.floats(lo, hi, allow_nan=False, allow_infinity=False, allow_subnormal=False)
    return floats.map(lambda x: 0.0 if abs(x) < 1e-9 else x).filter(lambda x: lo <= x <= hi)


@st.composite
def shapes(draw, small=False):
    """A random box, disc or capsule (GEOS buffer, quad_segs pinned) over the frame."""
    kind = draw(st.sampled_from(["box", "disc", "capsule"]))
    x, y = draw(_coord(-1.0, 11.0)), draw(_coord(-1.0, 11.0))
    top = 2.0 if small else 6.0
    if kind == "box":
        w, h = draw(_coord(0.05, top)), draw(_coord(0.05, top))
        return box(x, y, x + w, y + h)
    r = draw(_coord(0.05, top / 2))
    q = draw(st.sampled_from([1, 2, 3, 8]))
    if kind == "disc":
        return shapely.buffer(Point(x, y), r, quad_segs=q)
    x1, y1 = draw(_coord(-1.0, 11.0)), draw(_coord(-1.0, 11.0))
    return shapely.buffer(LineString([(x, y), (x1, y1)]), r, quad_segs=q)


@st.composite
def regions(draw):
    """Unions of shapes less others (holes), MultiPolygons, islands inside holes, empties."""
    variant = draw(st.sampled_from(["plain", "plain", "multi", "island", "empty"]))
    if variant == "empty":
        return draw(st.sampled_from([Polygon(), MultiPolygon()]))
    region = shapely.union_all(draw(st.lists(shapes(), min_size=1, max_size=4)))
    holes = draw(st.lists(shapes(small=True), max_size=3))
    if holes:
        region = shapely.difference(region, shapely.union_all(holes))
    if variant == "multi":  # a part well apart from the rest
        region = shapely.union(region, box(10.5, 10.5, 12.0, 12.5))
    if variant == "island":  # a frame around a hole with an island in it
        c = np.array([draw(_coord(1.0, 9.0)), draw(_coord(1.0, 9.0))])
        a, b, e = sorted(draw(st.lists(_coord(0.3, 3.0), min_size=3, max_size=3, unique=True)), reverse=True)
        hole = box(*(c - b), *(c + b))
        region = shapely.union_all([shapely.difference(region, hole),
                                    shapely.difference(box(*(c - a), *(c + a)), hole), box(*(c - e), *(c + e))])
    assume(_clean(region))
    return region


def _clean(region, tol=1e-9) -> bool:
    """A valid region none of whose vertices lies within ``tol`` of an edge of its rings
    but its own two (GEOS's overlay of round values can leave a ring a rounding error
    from touching itself, which any retracing of the ring may close)."""
    if shapely.get_type_id(region) not in (3, 6) or not region.is_valid:  # an overlay can leave lines too
        return False
    rings = [np.asarray(r.coords) for p in shapely.get_parts(region) if not p.is_empty
             for r in (p.exterior, *p.interiors)]
    if not rings:
        return True
    verts = np.concatenate([r[:-1] for r in rings])
    edges = shapely.linestrings(np.stack([verts, np.concatenate([r[1:] for r in rings])], axis=1))
    d = shapely.distance(shapely.points(verts)[:, None], edges[None, :])
    first = np.repeat(np.cumsum([0] + [len(r) - 1 for r in rings[:-1]]), [len(r) - 1 for r in rings])
    n = np.repeat([len(r) - 1 for r in rings], [len(r) - 1 for r in rings])
    own = np.arange(len(verts))
    d[own, own] = np.inf  # the edge from the vertex
    d[own, first + (own - first - 1) % n] = np.inf  # the edge to it
    return bool(d.min() > tol)


def _parts(geom):
    return [p for p in shapely.get_parts(geom) if not p.is_empty and p.area > 1e-6]


def _inscribed_disc(draw, geom):
    """A polygonised disc well inside ``geom`` (a fraction of a part's inscribed circle)."""
    parts = _parts(geom)
    if not parts:
        return None
    part = parts[draw(st.integers(0, len(parts) - 1))]
    line = shapely.maximum_inscribed_circle(part, 1e-3 * math.sqrt(part.area))
    c = np.asarray(line.coords[0])
    rad = draw(_coord(0.1, 0.9)) * line.length
    return capsules([c], [c], [draw(_coord(-math.pi, math.pi))], rad, quad_segs=draw(st.sampled_from([1, 2, 8])))[0]


@st.composite
def convex_polygons(draw, region):
    """Convex polygons: capsules, hulls of random points, boxes, discs; discs wholly inside
    the region, wholly outside it, inside one of its holes; grown hulls of one of its
    rings (swallowing a hole or an island)."""
    kind = draw(st.sampled_from(["capsule", "capsule", "hull", "box", "disc", "inside", "outside", "hole",
                                 "swallow"]))
    def c():
        return np.array([draw(_coord(FRAME[0], FRAME[2])), draw(_coord(FRAME[1], FRAME[3]))])
    poly = None
    if kind == "inside":
        poly = _inscribed_disc(draw, region)
    elif kind == "outside":
        poly = _inscribed_disc(draw, shapely.difference(box(*FRAME), region))
    elif kind == "hole":
        holes = [Polygon(h) for p in _parts(region) for h in p.interiors]
        if holes:
            poly = _inscribed_disc(draw, shapely.difference(holes[draw(st.integers(0, len(holes) - 1))], region))
    elif kind == "swallow":
        rings = [r for p in _parts(region) for r in (p.exterior, *p.interiors)]
        if rings:
            ring = rings[draw(st.integers(0, len(rings) - 1))]
            grown = shapely.buffer(shapely.convex_hull(ring), draw(_coord(0.01, 1.0)),
                                   quad_segs=draw(st.sampled_from([1, 2, 8])))
            poly = shapely.convex_hull(grown)
    elif kind == "capsule":
        a = c()
        b = a if draw(st.booleans()) else c()
        phi = math.atan2(*(b - a)[::-1]) if np.any(b != a) else draw(_coord(-math.pi, math.pi))
        poly = capsules([a], [b], [phi], draw(_coord(0.2, 4.0)), quad_segs=draw(st.sampled_from([1, 2, 8])))[0]
    elif kind == "hull":
        poly = shapely.convex_hull(shapely.multipoints([c() for _ in range(draw(st.integers(3, 10)))]))
    elif kind == "box":
        a = c()
        w, h = draw(_coord(0.05, 6.0)), draw(_coord(0.05, 6.0))
        poly = box(a[0], a[1], a[0] + w, a[1] + h)
    if poly is None or kind == "disc":  # also where the region has no part or hole to use
        kind = "disc"
        poly = shapely.buffer(Point(c()), draw(_coord(0.1, 5.0)), quad_segs=draw(st.sampled_from([1, 2, 3, 8])))
    if shapely.get_type_id(poly) != 3 or poly.area < 1e-6:  # a hull of (nearly) collinear points
        kind = "box"
        a = c()
        poly = box(a[0], a[1], a[0] + 1.0, a[1] + 0.5)
    return kind, poly


# ---------------------------------------------------------------- unite_convex
def _degenerate(region, poly, tol=1e-7) -> bool:
    """Whether a vertex of either lies within ``tol`` of the other's boundary (shared
    vertices, vertices on edges, collinear overlapping edges)."""
    if region.is_empty:
        return False
    vw = shapely.points(shapely.get_coordinates(region))
    vp = shapely.points(shapely.get_coordinates(poly))
    return bool(shapely.distance(shapely.boundary(region), vp).min() <= tol
                or shapely.distance(poly.exterior, vw).min() <= tol)


@FAST
@given(regions(), st.data())
def test_unite_convex_is_the_geos_union(region, data):
    """Generic contacts (degenerate ones, which round drawn values make, are tested
    below): whenever the kernel answers, it is GEOS's union."""
    rng = np.random.default_rng(0)
    for _ in range(3):
        kind, poly = data.draw(convex_polygons(region))
        if _degenerate(region, poly):
            continue
        store, res = _unite(region, poly)
        if not res[0]:
            continue
        gain = res[-1]
        _check_exact(region, poly, res, store, 1, rng)
        if kind == "inside":
            assert gain == pytest.approx(0.0, abs=1e-9 * (poly.area + 1))
        elif kind in ("outside", "hole"):
            assert gain == pytest.approx(poly.area, rel=1e-9)


def _random_shape(rng, small=False):
    kind = rng.integers(3)
    x, y = rng.uniform(-1.0, 11.0, 2)
    top = 2.0 if small else 6.0
    if kind == 0:
        w, h = rng.uniform(0.05, top, 2)
        return box(x, y, x + w, y + h)
    r, q = rng.uniform(0.05, top / 2), int(rng.choice([1, 2, 3, 8]))
    if kind == 1:
        return shapely.buffer(Point(x, y), r, quad_segs=q)
    return shapely.buffer(LineString([(x, y), tuple(rng.uniform(-1.0, 11.0, 2))]), r, quad_segs=q)


def _random_region(rng):
    g = _draw_region(rng)
    while not _clean(g):
        g = _draw_region(rng)
    return g


def _draw_region(rng):
    v = rng.integers(5)
    if v == 0:
        return Polygon()
    g = shapely.union_all([_random_shape(rng) for _ in range(rng.integers(1, 5))])
    holes = [_random_shape(rng, small=True) for _ in range(rng.integers(0, 4))]
    if holes:
        g = shapely.difference(g, shapely.union_all(holes))
    if v == 1:
        g = shapely.union(g, box(10.5, 10.5, 12.0, 12.5))
    if v == 2:  # an island inside a hole
        c = rng.uniform(2.0, 8.0, 2)
        a, b, e = np.sort(rng.uniform(0.3, 3.0, 3))[::-1]
        hole = box(*(c - b), *(c + b))
        g = shapely.union_all([shapely.difference(g, hole), shapely.difference(box(*(c - a), *(c + a)), hole),
                               box(*(c - e), *(c + e))])
    return g


def _random_convex(rng):
    kind = rng.integers(4)
    if kind == 0:
        a = rng.uniform(-3.0, 13.0, 2)
        b = a if rng.random() < 0.3 else rng.uniform(-3.0, 13.0, 2)
        phi = math.atan2(*(b - a)[::-1]) if np.any(b != a) else rng.uniform(-math.pi, math.pi)
        return capsules([a], [b], [phi], rng.uniform(0.2, 4.0), quad_segs=int(rng.choice([1, 2, 8])))[0]
    if kind == 1:
        return shapely.convex_hull(shapely.multipoints(rng.uniform(-3.0, 13.0, (rng.integers(3, 10), 2))))
    if kind == 2:
        a = rng.uniform(-3.0, 13.0, 2)
        return box(*a, *(a + rng.uniform(0.05, 6.0, 2)))
    q = int(rng.choice([1, 2, 3, 8]))
    return shapely.buffer(Point(rng.uniform(-3.0, 13.0, 2)), rng.uniform(0.1, 5.0), quad_segs=q)


def test_unite_convex_answers_generic_input_almost_always():
    """Float coordinates share no vertex: the kernel must not give up on more than 5 %
    of them (GEOS would do nearly every union), and every answer is exact."""
    rng = np.random.default_rng(20261212)
    n_ok = 0
    n = 300
    for i in range(n):
        region, poly = _random_region(rng), _random_convex(rng)
        n_ok += _exact_or_gives_up(region, poly, seed=i)
    assert n_ok >= 0.95 * n, f"the kernel gave up on {n - n_ok} of {n} generic unions"


_W = shapely.union(box(0, 0, 10, 10).difference(box(3, 3, 7, 7)), box(4, 4, 6, 6))  # an island in a hole
_SWALLOW_P = Polygon([(1, -0.001953125), (3, 0), (0, 6)])


@pytest.mark.parametrize(("region", "poly", "gain"), [
    (_W, box(1.1, 1.2, 2.3, 2.4), 0.0),                                   # wholly inside
    (_W, box(11.1, 1.2, 12.3, 2.4), 1.2 * 1.2),                           # wholly outside
    (_W, box(3.2, 3.3, 3.8, 3.9), 0.36),                                  # inside the hole
    (_W, box(3.5, 3.6, 6.5, 6.4), 3.0 * 2.8 - 4.0),                       # swallows the island
    (_W, box(2.5, 2.6, 7.5, 7.4), 16.0 - 4.0),                            # swallows the hole
    (_W, box(-1.0, -1.1, 11.0, 11.1), 12.0 * 12.2 - 88.0),                # swallows everything
    (_W, box(-1.0, 4.9, 11.5, 5.1), 0.2 * 4.5),                           # crosses every ring
    (Polygon(), box(1.1, 1.2, 2.3, 2.4), 1.2 * 1.2),                      # an empty tile
    (MultiPolygon([box(0, 0, 2, 2), box(5, 0, 7, 2)]), box(1.5, 0.5, 5.5, 1.5), 3.0),  # joins two parts
    # swallows the square, whose corner is 0.002 from P's first vertex (found by hypothesis)
    (box(1, 0, 2, 1), _SWALLOW_P, _SWALLOW_P.area - 1.0),
], ids=["inside", "outside", "in-hole", "swallow-island", "swallow-hole", "swallow-all", "cross-all", "empty",
        "join", "swallow-near-first-vertex"])
def test_unite_convex_topologies(region, poly, gain):
    store, res = _unite(region, poly)
    assert res[0]
    assert res[-1] == pytest.approx(gain, rel=1e-12, abs=1e-12)
    _check_exact(region, poly, res, store, 1, np.random.default_rng(1))


# ---------------------------------------------------------------- degenerate contacts
_SQ = box(0, 0, 10, 10)
_HOLED = box(0, 0, 10, 10).difference(box(4, 4, 6, 6))
_CAP = capsules([[0.0, 0.0]], [[10.0, 0.0]], [0.0], 1.0)[0]
_CAP2 = capsules([[0.0, 0.0]], [[2.0, 0.0]], [0.0], 1.0, quad_segs=2)[0]
DEGENERATE = [
    # P's vertex on W's corner, P's edge on the line of W's edge (found by hypothesis)
    ("shared-vertex-collinear-edge", box(0, 0, 0.25, 1), Polygon([(0, -1), (0, 0), (2, 0.5)])),
    ("edge-to-edge", box(0, 0.5, 1, 1), box(0, 0, 1, 0.5)),
    ("p-vertex-on-edge-outside", _SQ, Polygon([(10, 5), (12, 4), (12, 6)])),
    ("p-vertex-on-edge-inside", _SQ, Polygon([(10, 5), (8, 6), (8, 4)])),
    ("p-vertex-on-hole-edge", _HOLED, Polygon([(5, 4), (5.5, 2), (6.5, 3)])),
    ("region-vertex-on-p-edge", _SQ, Polygon([(12, 8), (12, 12), (8, 12)])),
    ("hole-vertex-on-p-edge", _HOLED, Polygon([(5, 7), (7, 5), (8, 8)])),
    ("collinear-overlap-outside", _SQ, box(10, 2, 12, 3)),
    ("collinear-overlap-inside", _SQ, box(8, 2, 10, 3)),
    ("collinear-overlap-past-corner", _SQ, box(8, -1, 12, 0)),
    ("collinear-overlap-at-corner", _SQ, box(10, 0, 12, 3)),
    ("shared-vertex-outside", _SQ, Polygon([(10, 10), (12, 11), (11, 12)])),
    ("shared-vertex-overlapping", _SQ, Polygon([(10, 10), (11, 8), (8, 11)])),
    ("p-vertex-1e-12-inside", _SQ, Polygon([(10 - 1e-12, 5), (12, 4), (12, 6)])),
    ("p-vertex-1e-12-outside", _SQ, Polygon([(10 + 1e-12, 5), (12, 4), (12, 6)])),
    ("region-vertex-1e-12-off", _SQ, Polygon([(12, 8 + 1e-12), (12, 12), (8, 12 + 1e-12)])),
    # lanes of a boustrophedon 2r apart: side edges on each other
    ("parallel-lanes", _CAP, capsules([[0.0, 2.0]], [[10.0, 2.0]], [0.0], 1.0)[0]),
    ("parallel-lanes-reversed", _CAP, capsules([[10.0, 2.0]], [[0.0, 2.0]], [math.pi], 1.0)[0]),
    ("straight-drive", _CAP, capsules([[10.0, 0.0]], [[14.0, 0.0]], [0.0], 1.0)[0]),
    ("straight-drive-oblique", capsules([[0.0, 0.0]], [[3.0, 1.0]], [math.atan2(1, 3)], 1.0)[0],
     capsules([[3.0, 1.0]], [[6.0, 2.0]], [math.atan2(1, 3)], 1.0)[0]),
    ("right-angle-turn", _CAP, capsules([[10.0, 0.0]], [[10.0, 4.0]], [math.pi / 2], 1.0)[0]),
    # a turn by a multiple of the disc's vertex spacing: vertices shared around the joint
    ("turn-sharing-vertices", shapely.union(_CAP2, box(1.5, -0.5, 4, 2)),
     capsules([[2.0, 0.0]], [[2 + math.sqrt(0.5), math.sqrt(0.5)]], [math.pi / 4], 1.0, quad_segs=2)[0]),
]


@pytest.mark.parametrize(("region", "poly"), [pytest.param(r, p, id=name) for name, r, p in DEGENERATE])
def test_degenerate_contacts_give_up_or_are_exact(region, poly):
    assert _degenerate(region, poly, tol=1e-11)  # really in contact
    _exact_or_gives_up(region, poly)


def test_a_rounding_sized_edge_of_p_gives_up_or_is_exact():
    # convex and counter-clockwise but for a 1e-12 edge from (1, 0) up to (1, 1e-12)
    poly = Polygon([(0, 0), (1, 0), (1, 1e-12), (1, 1), (0, 1)])
    for region in (box(5, 5, 6, 6), box(0.5, 0.25, 2, 0.75), box(-1, -1, 2, 2)):
        _exact_or_gives_up(region, poly)


def _random_degenerate(rng):
    """A region and a convex polygon in degenerate contact: a box spanned by two of the
    region's vertices, a polygon moved so that one of its vertices lands on a vertex or
    an edge of the region, or the next capsule of a drive that turns by a multiple of
    the disc's vertex spacing (or a rounding-sized angle)."""
    kind = rng.integers(4)
    if kind == 3:
        q = int(rng.choice([1, 2, 8]))
        r, phi = rng.uniform(0.3, 2.0), rng.uniform(-math.pi, math.pi)
        turn = rng.integers(-4 * q, 4 * q) * math.pi / (2 * q)  # a multiple of the vertex spacing
        if rng.random() < 0.4:
            turn = rng.choice([0.0, 1e-13, -1e-9])  # straight on, or all but
        a = rng.uniform(2.0, 8.0, 2)
        b = a + rng.uniform(0.3, 3.0) * np.array([math.cos(phi), math.sin(phi)])
        c = b + rng.uniform(0.3, 3.0) * np.array([math.cos(phi + turn), math.sin(phi + turn)])
        region = capsules([a], [b], [phi], r, quad_segs=q)[0]
        if rng.random() < 0.5:
            region = shapely.union(region, _random_shape(rng))
        return region, capsules([b], [c], [phi + turn], r, quad_segs=q)[0]
    region = Polygon()
    while region.is_empty:
        region = _random_region(rng)
    v = shapely.get_coordinates(region)
    if kind == 0:
        for _ in range(20):
            a, b = v[rng.integers(0, len(v), 2)]
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            if np.all(hi - lo > 1e-3):
                return region, box(*lo, *hi)
        kind = 1
    poly = _random_convex(rng)
    while poly.area < 1e-3:
        poly = _random_convex(rng)
    p = shapely.get_coordinates(poly)[:-1]
    i = rng.integers(0, len(p))
    if kind == 1:
        target = v[rng.integers(0, len(v))]
    else:
        rings = [np.asarray(r.coords) for part in _parts(region) for r in (part.exterior, *part.interiors)]
        ring = rings[rng.integers(0, len(rings))]
        j = rng.integers(0, len(ring) - 1)
        target = ring[j] + rng.uniform(0.05, 0.95) * (ring[j + 1] - ring[j])
    return region, shapely.transform(poly, lambda xy: xy + (target - p[i]))


def test_degenerate_contacts_never_answered_wrongly():
    """Random degenerate contacts (296 here; 18 were once answered with invalid rings or
    wrong areas): the validity and area checks make the kernel give up on them instead."""
    rng = np.random.default_rng(1996)
    wrong, n_ok, n = [], 0, 0
    for i in range(300):
        region, poly = _random_degenerate(rng)
        if not _degenerate(region, poly, tol=1e-9):
            continue  # the drawn shape swallowed the contact
        n += 1
        try:
            n_ok += _exact_or_gives_up(region, poly, seed=i)
        except AssertionError as err:
            wrong.append((i, str(err).splitlines()[0]))
    assert n > 250
    assert not wrong, f"{len(wrong)} wrong of {n} ({n_ok} answered): {wrong[:5]}"


# ---------------------------------------------------------------- unite_capsule
def _in_rect_gain(region, cap, rect):
    r = box(*rect)
    return shapely.intersection(shapely.union(region, cap), r).area - shapely.intersection(region, r).area


@st.composite
def capsule_args(draw):
    a = np.array([draw(_coord(-2.0, 12.0)), draw(_coord(-2.0, 12.0))])
    still = draw(st.booleans())
    ang = draw(_coord(-math.pi, math.pi))
    length = 0.0 if still else draw(_coord(0.01, 6.0))
    e = a + length * np.array([math.cos(ang), math.sin(ang)])
    return a, e, ang, draw(_coord(0.2, 3.0)), draw(st.sampled_from([1, 2, 3, 8]))


@FAST
@given(regions(), capsule_args(), st.data())
def test_unite_capsule_checks_the_gain_in_its_box(region, cap_args, data):
    a, e, phi, radius, q = cap_args
    cap = capsules([a], [e], [phi], radius, quad_segs=q)[0]
    lo = np.array([data.draw(_coord(-3.0, 10.0)), data.draw(_coord(-3.0, 10.0))])
    rect = np.concatenate([lo, lo + [data.draw(_coord(0.5, 8.0)), data.draw(_coord(0.5, 8.0))]])
    expect = _in_rect_gain(region, cap, rect)
    tol = 1e-9 * cap.area + 1e-12
    store = _store(region)

    def call(want):
        return unite_capsule(1, a[0], a[1], e[0], e[1], phi, radius, _arc(q), rect, want, tol,
                             store.arrays(), EPS)

    # an expectation off by more than the tolerance is refused
    for wrong in (expect + 2 * tol + 1e-7, expect - 2 * tol - 1e-7, expect + cap.area):
        assert not call(wrong)[0]
    res = call(expect)
    if res[0]:
        assert res[-1] == pytest.approx(expect, abs=tol)
    if not _degenerate(region, cap):  # (degenerate contacts: the tests above)
        # the capsule united is the one of ``capsules``: the same answer as unite_convex
        direct = unite_convex(1, *_convex_arrays(cap), *store.arrays(), EPS)
        assert res[0] == direct[0]
        if res[0]:
            np.testing.assert_allclose(res[1], direct[1], rtol=0, atol=1e-12)
            assert np.array_equal(res[2], direct[2]) and np.array_equal(res[3], direct[3])
            _check_exact(region, cap, direct, store, 1, np.random.default_rng(2))
    # piece_held: the capsule's piece in the box, inside the region
    piece = shapely.clip_by_rect(cap, *rect)
    if shapely.get_type_id(piece) == 3 and piece.area > 1e-9:
        ring = np.ascontiguousarray(np.asarray(shapely.orient_polygons(piece).exterior.coords))
        fresh = _store(region)
        held = piece_held(1, ring, fresh.arrays())
        assert held == pytest.approx(shapely.intersection(piece, region).area, abs=1e-9 * piece.area)


@pytest.mark.parametrize("q", [8, 2])
def test_unite_capsule_on_an_empty_tile_is_the_capsule(q):
    store = _store(Polygon())
    a, e, phi, radius = np.array([1.0, 2.0]), np.array([4.0, 6.0]), math.atan2(4.0, 3.0), 1.5
    cap = capsules([a], [e], [phi], radius, quad_segs=q)[0]
    rect = np.array([-10.0, -10.0, 20.0, 20.0])
    ok, xy, lens, kept, gain = unite_capsule(1, *a, *e, phi, radius, _arc(q), rect, cap.area, 1e-9 * cap.area,
                                             store.arrays(), EPS)
    assert ok and lens.tolist() == [4 * q + 3] and len(kept) == 0
    np.testing.assert_allclose(xy, np.asarray(cap.exterior.coords), rtol=0, atol=1e-12)
    assert gain == pytest.approx(cap.area, rel=1e-12)
    # a still capsule is the disc: 4q vertices
    ok, xy, lens, _, _ = unite_capsule(1, *a, *a, phi, radius, _arc(q), rect, 0.0, 1e9, store.arrays(), EPS)
    assert ok and lens.tolist() == [4 * q + 1]
    np.testing.assert_allclose(xy, np.asarray(capsules([a], [a], [phi], radius, quad_segs=q)[0].exterior.coords),
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("phi", [0.0, math.pi / 2, 0.3, -2.2])
@pytest.mark.parametrize("q", [8, 2])
def test_unite_capsule_along_a_straight_drive_never_answers_wrongly(phi, q):
    """Consecutive capsules of a straight drive share the joint's vertices and continue
    each other's side edges: the kernel gives up or unites exactly."""
    radius, step = 1.0, 0.7
    u = np.array([math.cos(phi), math.sin(phi)])
    pts = np.array([2.0, 3.0]) + step * np.arange(10)[:, None] * u
    rect = np.array([-1.0, 0.0, 6.0, 7.0])  # the drive leaves this box on the way
    region = capsules(pts[:1], pts[1:2], [phi], radius, quad_segs=q)[0]
    store = _store(region)
    rng = np.random.default_rng(3)
    for a, e in zip(pts[1:-1], pts[2:], strict=True):
        cap = capsules([a], [e], [phi], radius, quad_segs=q)[0]
        expect = _in_rect_gain(region, cap, rect)
        tol = 1e-9 * cap.area + 1e-12
        args = (1, a[0], a[1], e[0], e[1], phi, radius, _arc(q), rect)
        assert not unite_capsule(*args, expect + 1e-3, tol, store.arrays(), EPS)[0]
        res = unite_capsule(*args, expect, tol, store.arrays(), EPS)
        union = shapely.union(region, cap)
        if res[0]:
            assert res[-1] == pytest.approx(expect, abs=tol)
            _check_exact(region, cap, res, store, 1, rng, check_gain=False)
        else:
            store.set(np.array([1]), np.array([union], dtype=object))
        region = union
    assert region.area == pytest.approx(2 * radius * step * (len(pts) - 1) + capsules(
        pts[:1], pts[:1], [phi], radius, quad_segs=q)[0].area, rel=1e-9)


# ---------------------------------------------------------------- TiledCoverage
#: An L-shaped work area with a square obstacle.
L_AREA = Polygon([(0, 0), (90, 0), (90, 40), (40, 40), (40, 75), (0, 75)], [[(12, 12), (24, 12), (24, 24), (12, 24)]])
R = 2.5
_LANES = ("lanes 2r apart make GEOS unions (the kernel gives up on them) whose vertices lie 7e-15 apart; "
          "shapely.clip_by_rect, which trims a grown tile (_geos_unite) and clips tiles in swept_geometry, "
          "raises GEOSException on such valid geometry (shapely.intersection with the box does not)")


def _walk(rng, n_steps, straight, k=3, step=1.3):
    """Seeded walks of ``k`` robots inside ``L_AREA``: small heading noise, or straight
    axis-aligned drives turning by right angles at the walls (every capsule degenerate
    with the one before). Returns (starts, ends) per step."""
    pos = np.array([[5.5, 5.5], [80.5, 30.5], [20.5, 60.5]])[:k]
    head = rng.integers(0, 4, k) * (math.pi / 2) if straight else rng.uniform(-math.pi, math.pi, k)
    shapely.prepare(L_AREA)
    out = []
    for _ in range(n_steps):
        s = pos.copy()
        for i in range(k):
            for _try in range(100):
                h = head[i] if straight else head[i] + rng.normal(0.0, 0.2)
                q = pos[i] + step * np.array([math.cos(h), math.sin(h)])
                if straight:  # exact axis-aligned moves
                    q = pos[i] + step * np.round([math.cos(h), math.sin(h)])
                if shapely.contains(L_AREA, LineString([pos[i], q])):
                    break
                head[i] = (head[i] + rng.choice([-1, 1]) * math.pi / 2 if straight
                           else rng.uniform(-math.pi, math.pi))
            head[i] = h
            pos[i] = q
        out.append((s, pos.copy()))
    return out


def _lanes(n_steps, step=1.3):
    """Three robots sweeping boustrophedon lanes exactly ``2*R`` apart (the lanes'
    capsules share their side edges), each in its own part of ``L_AREA``; a robot
    that is done stands still."""
    paths = []
    for x0, y0, x1, y1 in [(28.0, 3.0, 37.0, 70.0), (42.0, 3.0, 87.0, 37.0), (3.0, 28.0, 37.0, 72.0)]:
        pts, y, right = [(x0, y0)], y0, True
        while len(pts) <= n_steps:
            a, b = (x0, x1) if right else (x1, x0)
            pts += [(x, y) for x in np.arange(a, b, step if right else -step)[1:]] + [(b, y)]
            if y + 2 * R > y1:
                break
            y += 2 * R
            pts.append((b, y))
            right = not right
        pts = (pts + [pts[-1]] * n_steps)[:n_steps + 1]
        paths.append(np.array(pts, dtype=float))
    p = np.stack(paths, axis=1)
    return [(p[i], p[i + 1]) for i in range(n_steps)]


@pytest.mark.parametrize("mode", ["noisy", "straight", "lanes"])
def test_tiled_coverage_is_the_union_of_its_capsules(mode):
    rng = np.random.default_rng(11)
    steps = _lanes(600) if mode == "lanes" else _walk(rng, 600, mode == "straight")
    cov = TiledCoverage(L_AREA, 3, R)
    total = 0.0
    starts, ends, dirs = [], [], []
    d = np.zeros(3)
    for s, e in steps:
        still = np.all(s == e, axis=1)
        # the motion's angle; a robot standing still keeps its last one
        d = np.where(still, d, np.arctan2(e[:, 1] - s[:, 1], e[:, 0] - s[:, 0]))
        new, _ = cov.add(s, e, d)
        assert np.all(new >= 0.0)
        total += float(new.sum())
        starts.append(s)
        ends.append(e)
        dirs.append(d)
    ref = shapely.intersection(
        shapely.union_all(capsules(np.concatenate(starts), np.concatenate(ends), np.concatenate(dirs), R)),
        cov.coverable)
    assert 0.3 < cov.coverage < 0.95  # a partly swept area: the test sees both kinds of ground
    assert cov.covered_area == pytest.approx(ref.area, rel=1e-9)
    assert total == pytest.approx(cov.covered_area, rel=1e-12)
    swept = cov.swept_geometry()
    assert swept.is_valid and swept.area == pytest.approx(cov.covered_area, rel=1e-9)
    assert shapely.symmetric_difference(swept, ref).area < 1e-9 * ref.area
    # point queries against the reference, off its and the area's boundaries
    x0, y0, x1, y1 = L_AREA.bounds
    pts = rng.uniform([x0 - 2, y0 - 2], [x1 + 2, y1 + 2], (6000, 2))
    far = shapely.distance(shapely.union_all([shapely.boundary(ref), shapely.boundary(cov.coverable),
                                              shapely.boundary(L_AREA)]), shapely.points(pts)) > NEAR
    swept_ref = shapely.intersects_xy(ref, pts[:, 0], pts[:, 1])
    coverable = shapely.intersects_xy(cov.coverable, pts[:, 0], pts[:, 1])
    inside = shapely.intersects_xy(L_AREA, pts[:, 0], pts[:, 1])
    in_box = np.all((pts >= [x0, y0]) & (pts <= [x1, y1]), axis=1)
    done_ref = swept_ref | ~coverable | ~in_box
    np.testing.assert_array_equal(cov.done(pts)[far], done_ref[far])
    sample_ref = np.where(~inside, -1.0, np.where(swept_ref | ~coverable, 1.0, 0.0))
    np.testing.assert_array_equal(cov.sample(pts)[far], sample_ref[far])
    assert (swept_ref & far).sum() > 1000 and (~swept_ref & coverable & far).sum() > 300


def test_swept_geometry_after_a_u_turn_between_lanes_two_radii_apart():
    cov = TiledCoverage(box(0, 0, 20, 10), 1, 2.0)
    s = np.array([[10, 4], [12, 4], [14, 4], [14, 8], [12, 8]], float)
    e = np.array([[12, 4], [14, 4], [14, 8], [12, 8], [10, 8]], float)
    d = np.array([0.0, 0.0, math.pi / 2, math.pi, math.pi])
    for j in range(len(s)):
        cov.add(s[j:j + 1], e[j:j + 1], d[j:j + 1])
    ref = shapely.intersection(shapely.union_all(capsules(s, e, d, 2.0)), cov.coverable)
    assert cov.covered_area == pytest.approx(ref.area, rel=1e-9)  # this much holds
    swept = cov.swept_geometry()  # once a GEOSException: a LinearRing of 3 points, from an invalid tile
    assert swept.is_valid and shapely.symmetric_difference(swept, ref).area < 1e-9 * ref.area


def test_lanes_two_radii_apart_do_not_break_a_step():
    # capsules of three lanes 2r apart (positions as 1.3-unit steps from x = 4 leave them)
    s = np.array([[30.000000000000007, 12.0], [39.099999999999994, 16.0], [31.300000000000008, 16.0],
                  [27.400000000000006, 20.0]])
    e = np.array([[31.300000000000008, 12.0], [37.8, 16.0], [30.000000000000007, 16.0], [28.700000000000006, 20.0]])
    d = np.array([0.0, math.pi, math.pi, 0.0])
    cov = TiledCoverage(box(0, 0, 60, 40), 1, 2.0)
    for j in range(len(s)):
        cov.add(s[j:j + 1], e[j:j + 1], d[j:j + 1])  # the last one raises
    ref = shapely.intersection(shapely.union_all(capsules(s, e, d, 2.0)), cov.coverable)
    assert cov.covered_area == pytest.approx(ref.area, rel=1e-9)
    assert shapely.symmetric_difference(cov.swept_geometry(), ref).area < 1e-9 * ref.area
