"""Path graph, links, Voronoi leftovers and the weight-optimal postman tour."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box

from areas import free_space
from planners.contours import contour_rings
from planners.graph import build_graph
from planners.medial import leftover_paths, medial_axis, thin_axis
from planners.pipeline import generate_paths
from planners.postman import component_links, euler_tour, eulerian_multigraph, odd_matching, postman_tour
from planners.spiral import points_within, spiral_cuts


def test_graph_splits_at_crossings_and_rings_are_loops():
    ring = LineString([(0, 0), (10, 0), (10, 10), (0, 10), (0, 0)])
    g = build_graph([ring], ["contour"])
    assert g.number_of_nodes() == 1 and g.number_of_edges() == 1
    (u, v, w), = g.edges(data="weight")
    assert u == v and w == pytest.approx(40.0)
    g = build_graph([ring, LineString([(5, 0), (5, -5)]), LineString([(10, 5), (15, 5)])],
                    ["contour", "link", "link"])
    assert sorted(w for *_, w in g.edges(data="weight")) == pytest.approx([5, 5, 10, 30])
    assert sum(w for *_, w in g.edges(data="weight")) == pytest.approx(50.0)


def test_graph_edge_geometry_is_oriented():
    g = build_graph([LineString([(0, 0), (3, 0), (3, 4)])], ["medial"])
    (u, v, d), = g.edges(data=True)
    start = g.nodes[d["start"]]["xy"]
    assert tuple(d["coords"][0]) == tuple(start)
    assert d["weight"] == pytest.approx(7.0)


def _brute_force_matching(g, odd):
    dist = dict(nx.all_pairs_dijkstra_path_length(g, weight="weight"))
    best = math.inf
    for s, t in itertools.combinations(odd, 2):  # open tour: one pair stays unmatched
        rest = [v for v in odd if v not in (s, t)]
        best = min(best, _min_perfect(rest, dist))
    return best


def _min_perfect(vs, dist):
    if not vs:
        return 0.0
    a, rest = vs[0], vs[1:]
    return min(dist[a][b] + _min_perfect([x for x in rest if x != b], dist) for b in rest)


@pytest.mark.parametrize("seed", range(6))
def test_postman_is_weight_optimal(seed):
    rng = np.random.default_rng(seed)
    # a random connected geometric graph with up to 8 odd vertices
    pts = rng.uniform(0, 100, size=(7, 2))
    lines = [LineString([pts[i], pts[i + 1]]) for i in range(6)]
    for _ in range(4):
        i, j = rng.choice(7, 2, replace=False)
        lines.append(LineString([pts[i], pts[j]]))
    g = build_graph(lines, ["contour"] * len(lines))
    odd = [v for v, d in g.degree() if d % 2]
    total = sum(w for *_, w in g.edges(data="weight"))
    tour = postman_tour(g)
    expected = total + (_brute_force_matching(g, odd) if odd else 0.0)
    assert tour.length == pytest.approx(expected, rel=1e-9)
    # every edge swept exactly once, in the first traversal
    assert tour.sweep_length == pytest.approx(total, rel=1e-9)
    # nx.eulerize counts hops: never shorter than the weighted postman
    if odd:
        e = nx.eulerize(nx.MultiGraph(g))
        # eulerize's added edges carry no weight: they repeat the cheapest edge u-v
        eul = sum(d.get("weight", min(x["weight"] for x in g[u][v].values()))
                  for u, v, d in e.edges(data=True))
        assert tour.length <= eul + 1e-9


def test_tour_is_continuous():
    area = shapely.Polygon([(0, 0), (120, 0), (120, 80), (0, 80)], holes=[box(50, 30, 70, 50).exterior.coords])
    free = free_space(area, 8.0)
    lines, kinds, _ = generate_paths(free, 8.0)
    g = build_graph(lines, kinds)
    links = component_links(g, free)
    g = build_graph(lines + links, kinds + ["link"] * len(links))
    tour = postman_tour(g)
    seg = tour.segment_lengths
    assert np.all(seg >= 0)
    assert LineString(tour.coords).length == pytest.approx(tour.length)
    assert tour.length >= tour.sweep_length


def test_links_never_cross_obstacles():
    # two paths nearest across a wall: the link must go round it
    area = Polygon([(0, 0), (200, 0), (200, 100), (0, 100)], holes=[[(95, 10), (105, 10), (105, 90), (95, 90)]])
    free = free_space(area, 3.0)
    lines = [LineString([(20, 50), (80, 50)]), LineString([(120, 50), (180, 50)])]
    g = build_graph(lines, ["medial", "medial"])
    from planners.visibility import FreeSpaceRouter

    links = component_links(g, free, router=FreeSpaceRouter(free))
    assert len(links) == 1
    assert free.buffer(1e-6).covers(links[0])
    assert links[0].length > 60  # round the obstacle, not the 40 straight through


def test_odd_matching_leaves_best_pair_for_open_tour():
    # a path a-b-c-d: odd vertices a and d; the open tour needs no duplicate
    g = build_graph([LineString([(0, 0), (1, 0), (2, 0), (3, 0)])], ["contour"])
    pairs, ends, _ = odd_matching(g)
    assert pairs == [] and ends is not None and len(ends) == 2


def test_thin_axis_covers_thin_rectangle():
    piece = box(0, 0, 40, 4)
    axis = thin_axis(piece, 5.0)
    assert piece.difference(axis.buffer(5.0, quad_segs=64)).area < 1e-3
    assert axis.length == pytest.approx(40 - 2 * math.sqrt(25 - 4), rel=1e-9)
    assert thin_axis(box(0, 0, 40, 20), 5.0) is None


def test_medial_axis_of_rectangle_is_its_centre_line():
    piece = box(0, 0, 100, 10)
    lines = medial_axis(piece, step=1.0)
    merged = shapely.union_all(lines)
    assert piece.contains(merged)
    trunk = merged.intersection(box(6, 0, 94, 10))
    assert trunk.length == pytest.approx(88.0, rel=1e-6)
    assert trunk.hausdorff_distance(LineString([(6, 5), (94, 5)])) < 1e-6
    # discs of the inscribed radius on the axis cover the piece but for its corners
    assert piece.difference(merged.buffer(5.0, quad_segs=32)).area < 0.02 * piece.area


def test_leftover_paths_inside_free_space():
    area = box(0, 0, 100, 60)
    free = free_space(area, 10.0)
    rings = contour_rings(free, 20.0)
    swept = shapely.union_all([r.buffer(10.0, quad_segs=16) for r in rings])
    leftover = free.buffer(10.0, quad_segs=16).difference(swept)
    paths = leftover_paths(leftover, free=free, radius=10.0)
    for p in paths:
        assert free.buffer(1e-6).covers(p)
    new = shapely.union_all([swept] + [p.buffer(10.0, quad_segs=16) for p in paths])
    assert free.buffer(10.0, quad_segs=16).difference(new).area < 1e-3


def test_generate_paths_covers_cross():
    from areas import builtin_map

    area = builtin_map("cross")
    free = free_space(area, 15.0)
    lines, kinds, leftover = generate_paths(free, 15.0)
    assert set(kinds) <= {"contour", "medial"}
    assert leftover.area < 1e-6 * area.area
    with pytest.raises(ValueError, match="spacing"):
        generate_paths(free, 15.0, spacing=31.0)


def test_generate_paths_takes_precomputed_rings():
    from areas import builtin_map

    free = free_space(builtin_map("kurabayashi1996"), 15.0)
    rings = contour_rings(free, 26.25)
    fresh = generate_paths(free, 15.0, spacing=26.25, uncovered_budget=20.0)
    given = generate_paths(free, 15.0, spacing=26.25, uncovered_budget=20.0, rings=rings)
    assert given[1] == fresh[1] and len(given[0]) == len(fresh[0]) > len(rings)
    assert all(shapely.equals_exact(a, b, 0.0) for a, b in zip(given[0], fresh[0], strict=True))
    assert given[2].area == fresh[2].area
    assert len(rings) == len(contour_rings(free, 26.25))  # the caller's list is not extended


def test_contour_rings_of_square():
    rings = contour_rings(box(10, 10, 90, 90), 20.0)
    assert [r.length for r in rings] == pytest.approx([320.0, 160.0])
    assert all(r.is_closed for r in rings)


def test_point_visits_survive_trimming():
    # a leftover one disc covers is a short sweeping segment, so the split keeps it
    pts = leftover_paths(Point(50, 50).buffer(2.0, quad_segs=8), free=box(0, 0, 100, 100), radius=10.0)
    assert len(pts) == 1 and 0 < pts[0].length < 0.1


def test_spur_reaches_a_small_piece_from_the_paths():
    from planners.medial import spur

    ring = LineString([(0, 0), (100, 0), (100, 100), (0, 100), (0, 0)])
    free = box(-1, -1, 101, 101)
    piece = Point(50, 20).buffer(3.0, quad_segs=8)  # 17..23 from the bottom edge: out of a 10-disc's reach
    sp = spur(piece, 10.0, ring, free)
    assert sp is not None
    assert Point(sp.coords[0]).distance(ring) < 1e-9  # starts on the ring: no link needed
    assert sp.buffer(10.0, quad_segs=16).covers(piece)
    assert sp.length == pytest.approx(23.0 - 0.98 * 10.0, abs=0.05)
    # a piece too large for one disc gets no spur
    assert spur(box(30, 30, 70, 70), 10.0, ring, free) is None


# -- spiral cuts -------------------------------------------------------------------------------


def _square(a, b):
    return LineString([(a, a), (b, a), (b, b), (a, b), (a, a)])


def _nested_rings(open_path=False):
    """Four square rings 15 apart (1.5 r for r = 10), joined by three links, and its postman multigraph."""
    rings = [_square(0, 120), _square(15, 105), _square(30, 90), _square(45, 75)]
    links = [LineString([(60, 0), (60, 15)]), LineString([(15, 60), (30, 60)]), LineString([(60, 75), (60, 90)])]
    g = build_graph(rings + links, ["contour"] * 4 + ["link"] * 3)
    h, ends = eulerian_multigraph(g, open_path=open_path)
    return g, h, ends


def _sweep_cover(h, r):
    lines = [LineString(d["coords"]) for *_, d in h.edges(data=True)
             if d["kind"] in ("contour", "medial") and not d.get("repeat", False)]
    return shapely.union_all(shapely.buffer(lines, r, quad_segs=64))


def _weight(h):
    return sum(w for *_, w in h.edges(data="weight"))


def test_spiral_cuts_turn_doubled_links_into_rungs_for_free():
    _, h, ends = _nested_rings()
    assert euler_tour(h, ends).length == pytest.approx(1290.0)  # rings 1080, three links walked twice
    before = _weight(h)
    h2, lost, n = spiral_cuts(h, box(0, 0, 120, 120), 10.0, budget=0.0, cuts=(1.4,), rounds=1)
    assert _weight(h) == before  # the input is not changed
    # rings 1 and 2 have rings on both sides: their cuts cost no coverage. The link between them
    # becomes two parallel rungs (2 * 14 shorter); the outer links get one cut each, on ring 1 or
    # ring 2 (a rung from the cut point: 14 + 15 - hypot(14, 15) shorter each).
    assert n == 4 and lost == 0.0
    saved = before - _weight(h2)
    assert saved == pytest.approx(28 + 2 * (14 + 15 - math.hypot(14, 15)), abs=1e-9)
    assert euler_tour(h2, ends).length == pytest.approx(1290.0 - saved, abs=1e-9)
    assert all(d % 2 == 0 for _, d in h2.degree()) and nx.is_connected(h2)
    # the link between rings 1 (x = 15) and 2 (x = 30) is now two horizontal rungs
    between = [d["coords"] for *_, d in h2.edges(data=True) if d["weight"] == pytest.approx(15.0)
               and sorted((d["coords"][0][0], d["coords"][-1][0])) == [15.0, 30.0]]
    ys = sorted(c[0][1] for c in between)
    assert len(between) == 2 and ys[1] - ys[0] == pytest.approx(14.0)  # two rungs, 1.4 r apart
    # nothing the rings swept is lost (measured on finer discs than the cuts' own check)
    cov = shapely.buffer(box(0, 0, 120, 120), 10.0, quad_segs=16)
    gone = cov.intersection(_sweep_cover(h, 10.0)).difference(_sweep_cover(h2, 10.0)).area
    assert gone < 1e-6


def test_spiral_cuts_charge_losses_to_the_budget():
    # two rings: every cut leaves a lens at the wall or inside the inner ring unswept
    rings = [_square(0, 100), _square(20, 80)]
    g = build_graph(rings + [LineString([(50, 0), (50, 20)])], ["contour", "contour", "link"])
    h, ends = eulerian_multigraph(g, open_path=False)
    free = box(0, 0, 100, 100)
    cov = shapely.buffer(free, 12.0, quad_segs=16)
    h0, lost0, n0 = spiral_cuts(h, free, 12.0, budget=0.0, coverable=cov)
    assert (n0, lost0) == (0, 0.0) and _weight(h0) == _weight(h)
    h1, lost1, n1 = spiral_cuts(h, free, 12.0, budget=40.0, coverable=cov)
    assert n1 >= 1 and 0.0 < lost1 <= 40.0
    assert _weight(h1) < _weight(h)
    # the charged loss never understates what is really lost
    gone = cov.intersection(_sweep_cover(h, 12.0)).difference(_sweep_cover(h1, 12.0)).area
    assert gone <= lost1 + 1e-6
    assert all(d % 2 == 0 for _, d in h1.degree()) and nx.is_connected(h1)


def test_spiral_cuts_keep_the_open_tour_ends():
    _, h, ends = _nested_rings(open_path=True)
    h2, lost, n = spiral_cuts(h, box(0, 0, 120, 120), 10.0, budget=0.0, ends=ends)
    assert n >= 1 and lost == 0.0
    odd = sorted(v for v, d in h2.degree() if d % 2)
    assert odd == sorted(ends)
    tour = euler_tour(h2, ends)
    assert tuple(tour.coords[0]) in {tuple(h2.nodes[e]["xy"]) for e in ends}
    assert tour.length == pytest.approx(_weight(h2))
    # every re-aimed edge stays in the free space
    assert all(box(0, 0, 120, 120).buffer(1e-9).covers(LineString(d["coords"])) for *_, d in h2.edges(data=True))


def test_spiral_sample_test_agrees_with_shapely_dwithin():
    # the vectorised within-distance test that the loss estimates use gives dwithin's answers
    rng = np.random.default_rng(7)
    for _ in range(60):
        segs = rng.uniform(0, 100, (int(rng.integers(1, 12)), 4))
        segs[0, 2:] = segs[0, :2]  # a zero-length segment (a point to visit)
        pts = rng.uniform(-20, 120, (300, 2))
        d = float(rng.uniform(1, 40))
        lines = shapely.multilinestrings([LineString(s.reshape(2, 2)) for s in segs])
        want = shapely.dwithin(shapely.points(pts), lines, d)
        np.testing.assert_array_equal(points_within(pts, segs, d), want)
        # points on the threshold's very edge, decided by GEOS's own arithmetic
        near = shapely.get_coordinates(shapely.line_interpolate_point(
            shapely.boundary(shapely.buffer(LineString(segs[-1].reshape(2, 2)), d, quad_segs=8)),
            np.linspace(0, 1, 50), normalized=True))
        np.testing.assert_array_equal(points_within(near, segs, d), shapely.dwithin(shapely.points(near), lines, d))
    assert not points_within(np.zeros((0, 2)), segs, 1.0).size
    assert not points_within(pts, np.zeros((0, 4)), 1.0).any()


def test_spiral_cuts_reject_bad_input():
    _, h, ends = _nested_rings()
    free = box(0, 0, 120, 120)
    with pytest.raises(ValueError, match="budget"):
        spiral_cuts(h, free, 10.0, budget=-1.0)
    with pytest.raises(ValueError, match="radius"):
        spiral_cuts(h, free, 0.0, budget=1.0)
    with pytest.raises(ValueError, match="cuts"):
        spiral_cuts(h, free, 10.0, budget=1.0, cuts=())


# -- speed-ups that must not change a result ------------------------------------------------------


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(2, 30), st.lists(st.tuples(st.integers(0, 29), st.integers(0, 29),
                                              st.sampled_from([0.0, 0.5, 1.0, 2.0, 3, 7.25, 10.0])),
                                    min_size=1, max_size=120), st.booleans())
def test_blossom_gives_networkx_matching(n, edges, open_path):
    from planners.blossom import min_weight_matching

    g = nx.Graph()
    for u, v, w in edges:
        if u % n != v % n:
            g.add_edge(u % n, v % n, weight=w)
    if open_path and g.number_of_nodes():
        for u in list(g.nodes):  # the postman's two zero-cost ends
            g.add_edge(-1, u, weight=0.0)
            g.add_edge(-2, u, weight=0.0)
    ours, theirs = min_weight_matching(g), nx.min_weight_matching(g, weight="weight")
    assert ours == theirs
    assert list(ours) == list(theirs)  # the same pairs, oriented alike: the tour's ends come from this order


@pytest.mark.parametrize("seed", range(12))
def test_blossom_gives_networkx_matching_on_grid_postman_graphs(seed):
    """Odd vertices on a grid (a traced map's staircase corners), each offered its nearest by
    distance as the postman does, with the open tour's two zero-cost ends: many equal weights,
    blossoms, and the least-slack scans over many vertices, where ties must go as networkx's."""
    from planners.blossom import min_weight_matching

    rng = np.random.default_rng(seed)
    cells = rng.choice(400, size=2 * int(rng.integers(20, 45)), replace=False)
    xy = np.column_stack([cells % 20, cells // 20]).astype(float)
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    g = nx.Graph()
    for u in range(len(xy)):
        for v in np.argsort(d[u], kind="stable")[1:7]:
            g.add_edge(u, int(v), weight=float(d[u, v]))
    if seed % 2:
        for u in list(g.nodes):
            g.add_edge(-1, u, weight=0.0)
            g.add_edge(-2, u, weight=0.0)
    ours, theirs = min_weight_matching(g), nx.min_weight_matching(g, weight="weight")
    assert ours == theirs
    assert list(ours) == list(theirs)


def test_blossom_rejects_a_multigraph():
    from planners.blossom import min_weight_matching

    with pytest.raises(TypeError, match="undirected nx.Graph"):
        min_weight_matching(nx.MultiGraph([(0, 1)]))
    assert min_weight_matching(nx.Graph()) == set()


def test_spur_index_picks_what_the_union_of_the_paths_picks():
    # two rings equally far from each piece: the union's first path wins the tie, and so must the index
    from planners.medial import _Attach, spur

    free = box(-1, -1, 201, 101)
    lines = [LineString([(0, 0), (200, 0)]), LineString([(0, 40), (200, 40)]),
             LineString([(0, 80), (120, 80), (120, 100)])]
    pieces = [Point(50, 20).buffer(3.0, quad_segs=8), Point(130, 20).buffer(2.0, quad_segs=8),
              Point(150, 60).buffer(3.0, quad_segs=8), Point(60, 60).buffer(2.5, quad_segs=8),
              Point(151, 64).buffer(1.0, quad_segs=8)]
    union_attach = shapely.MultiLineString(lines)
    index = _Attach(union_attach)
    found = 0
    for piece in pieces:
        a = spur(piece, 10.0, union_attach, free)
        b = spur(piece, 10.0, index, free)
        assert (a is None) == (b is None)
        if a is not None:
            found += 1
            assert np.array_equal(np.asarray(a.coords), np.asarray(b.coords))
            union_attach = shapely.union(union_attach, a)
            index.add(b)
    assert found >= 3


# -- a ring that collapses to a line is driven once (issue 14, section 3) ---------------------------------------

def test_corridor_ring_collapses_to_its_centre_line():
    from planners import plan_sweep
    from planners.contours import COLLAPSE_WIDTH, collapsed_line

    r = 0.999
    free = free_space(box(0, 0, 200, 2), r)  # 198.002 x 0.002: its ring would be two passes 0.002 apart
    rings = contour_rings(free, 2 * r)
    assert len(rings) == 1 and not rings[0].is_closed
    assert rings[0].length == pytest.approx(198.002, abs=1e-9)
    assert rings[0].distance(Point(100, 1)) == pytest.approx(0.0, abs=1e-9)
    one = plan_sweep(box(0, 0, 200, 2), 1, r)
    assert one.tour_length == pytest.approx(198.002, abs=1e-9)  # was 396.008: both sides of the ring
    two = plan_sweep(box(0, 0, 200, 2), 2, r)
    assert two.makespan == pytest.approx(99.001, abs=1e-9)  # each robot sweeps half the corridor
    # what the centre line leaves is two slivers 0.001 wide along the walls, counted as unswept
    d = one.diagnostics
    assert d["uncovered_area"] == pytest.approx(2 * 0.001 * 198.002, rel=0.05)
    assert d["coverage"] > 0.998 and d["repairs"] == {}
    # the threshold: a strip a little wider than COLLAPSE_WIDTH * spacing stays a ring
    wide = box(0, 1 - COLLAPSE_WIDTH, 100, 1 + COLLAPSE_WIDTH)
    assert collapsed_line(wide, 1.0) is None and collapsed_line(wide, 2.0) is not None
    assert collapsed_line(box(0, 0, 10, 10).difference(box(4, 4, 6, 6)), 1e6) is None  # holes: a ring



@settings(max_examples=60, deadline=None)
# (a taper of 1e-300 puts a vertex at denormal coordinates, where GEOS's oriented envelope is garbage)
@given(st.floats(10, 200), st.floats(1e-4, 4e-3), st.one_of(st.just(0.0), st.floats(1e-3, 1)), st.floats(0, 3.1))
def test_a_tapered_strip_centre_line_stays_inside_it(length, width, taper, angle):
    # a needle (one end narrower than the other): the envelope's short-side midpoints lie off it by up to
    # half its width, which took a path out of the free space (found by hypothesis on 2026-12-17)
    from shapely import affinity

    from planners.contours import collapsed_line

    strip = Polygon([(0, 0), (length, 0), (length, width), (0, taper * width)])
    strip = affinity.rotate(strip, angle, origin=(0, 0), use_radians=True)
    line = collapsed_line(strip, 1.0)
    assert line is not None
    assert strip.buffer(1e-9 * length).covers(line)
    # it runs the strip's whole length, end to end (within the strip's width: it may end at a corner)
    assert length - width <= line.length <= length + 2 * width
    ends = shapely.points(np.asarray(line.coords)[[0, -1]])
    assert max(shapely.distance(ends, strip)) <= 1e-9 * length

def test_collapse_leaves_the_offsets_of_wide_areas_alone():
    # a room's rings never collapse: the same rings as polygon boundaries
    free = free_space(box(0, 0, 100, 80), 10.0)
    rings = contour_rings(free, 20.0)
    assert all(rg.is_closed for rg in rings)
    assert [round(rg.length, 6) for rg in rings] == [280.0, 120.0]


def test_corridor_off_a_room_is_driven_once():
    from planners import plan_sweep

    r = 0.999
    room = box(0, 0, 20, 20)
    area = room.union(box(20, 9, 220, 11))
    rings = contour_rings(free_space(area, r), 2 * r)
    # ring 0 of the room, and the corridor's centre line from the room's ring to the corridor's end
    strip = [rg for rg in rings if not rg.is_closed]
    assert len(strip) == 1 and strip[0].coords[-1][0] == pytest.approx(219.001, abs=1e-6)
    assert strip[0].distance(rings[0]) == 0.0
    alone = plan_sweep(room, 1, r)
    both = plan_sweep(area, 1, r)
    # the open tour ends at the corridor's far end: about 200 more than the room alone (both ways: +392.6)
    assert 198 < both.tour_length - alone.tour_length <= 200 + 2 * r
    assert both.diagnostics["coverage"] > 0.999 and both.diagnostics["repairs"] == {}


def test_thin_stretches_shorter_than_strip_length_stay_in_the_ring():
    from planners.contours import STRIP_LENGTH

    r = 0.999
    stub = box(0, 0, 20, 20).union(box(20, 9, 20 + 0.8 * STRIP_LENGTH * 2 * r, 11))  # its free space: 0.8 of that
    free = free_space(stub, r)
    assert free.bounds[2] > 19.001 + 0.5 * STRIP_LENGTH * 2 * r  # a thin stub sticks out of the room's square
    rings = contour_rings(free, 2 * r)
    assert all(rg.is_closed for rg in rings)
    # ring 0 is the free space's boundary, out along the stub and back
    assert rings[0].length == free.exterior.length > 4 * 18.002 + 0.5
