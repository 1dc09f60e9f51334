"""The spiral cuts' batched option estimates equal the one-by-one ones, and arc_lengths its plain formula.

``_cut_rounds`` estimates the options that the cuts of a round made stale in one batch
(``_Cutter.refresh``) instead of one vertex at a time (``_Cutter.current``): each vertex's
estimates must not depend on which others share its batch.
"""

import math

import networkx as nx
import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, box

from planners.graph import arc_lengths, build_graph
from planners.postman import euler_tour, eulerian_multigraph
from planners.spiral import _Cutter, spiral_cuts


def _square(a, b):
    return LineString([(a, a), (b, a), (b, b), (a, b), (a, a)])


def _nested(gap: float, n: int, link_at: float):
    """``n`` nested squares ``gap`` apart, joined by links at ``link_at`` along their sides."""
    size = 2 * gap * n + 20
    rings = [_square(gap * i, size - gap * i) for i in range(n)]
    links = [LineString([(gap * i + link_at * (size - 2 * gap * i), gap * i),
                         (gap * i + link_at * (size - 2 * gap * i), gap * (i + 1))]) for i in range(n - 1)]
    g = build_graph(rings + links, ["contour"] * n + ["link"] * (n - 1))
    return g, box(0, 0, size, size)


@settings(max_examples=25, deadline=None)
@given(gap=st.floats(12.0, 20.0), n=st.integers(2, 4), link_at=st.floats(0.2, 0.8), r=st.floats(8.0, 10.0))
def test_batched_estimates_equal_one_by_one(gap, n, link_at, r):
    g, free = _nested(gap, n, link_at)
    h, ends = eulerian_multigraph(g, open_path=False)
    coverable = shapely.buffer(free, r)
    vertices = sorted(v for v, deg in h.degree() if deg in (2, 4))
    one = _Cutter(nx.MultiGraph(h), free, r, coverable, set(), (1.4, 0.6), 1e-7)
    alone = {v: one.current(v) for v in vertices}
    many = _Cutter(nx.MultiGraph(h), free, r, coverable, set(), (1.4, 0.6), 1e-7)
    together = many.refresh(vertices)
    assert together and {v for v, m in alone.items() if m} == set(together)
    for v, menu in together.items():
        assert [(c.gain, c.estimate, c.a, c.b, c.i) for c in menu] == \
               [(c.gain, c.estimate, c.a, c.b, c.i) for c in alone[v]]
        assert not many.stale(v)


def test_cuts_with_batched_refresh_match_the_doc_example():
    # the module's example, two rounds: 4 cuts, none of them losing coverage, the tour shorter as designed
    rings = [_square(0, 120), _square(15, 105), _square(30, 90), _square(45, 75)]
    links = [LineString([(60, 0), (60, 15)]), LineString([(15, 60), (30, 60)]), LineString([(60, 75), (60, 90)])]
    g = build_graph(rings + links, ["contour"] * 4 + ["link"] * 3)
    h, ends = eulerian_multigraph(g, open_path=False)
    h2, lost, n = spiral_cuts(h, box(0, 0, 120, 120), 10.0, budget=0.0, cuts=(1.4,), rounds=2)
    assert n == 4 and lost == 0.0
    assert math.isclose(1290 - euler_tour(h2, ends).length, 28 + 2 * (29 - math.hypot(14, 15)), abs_tol=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4)), min_size=0, max_size=30))
def test_arc_lengths_equal_the_plain_formula(points):
    c = np.array(points, dtype=float).reshape(-1, 2)
    d = c[1:] - c[:-1]
    want = np.concatenate([[0.0], np.cumsum(np.hypot(d[:, 0], d[:, 1]))])
    np.testing.assert_array_equal(arc_lengths(c), want)
