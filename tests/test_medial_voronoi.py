"""The medial axis's Voronoi edges from the Delaunay triangulation equal GEOS's ``voronoi_polygons`` edges.

``planners.medial._voronoi_edges`` builds the finite Voronoi edges from scipy's Delaunay triangulation
(circumcentres in extended precision, near-coincident ones merged); the old path was
``shapely.voronoi_polygons(only_edges=True)``, clipped to its envelope. The edges that lie inside the
sampled polygon, which is all the medial axis keeps, must be the same: same total length, same segments
to round-off, and the same medial axis.
"""

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from planners.medial import _voronoi_edges, medial_axis


def _sites(piece, step):
    return np.unique(shapely.get_coordinates(shapely.segmentize(piece.boundary, step)), axis=0)


def _geos_edges(coords):
    return shapely.get_parts(shapely.voronoi_polygons(shapely.multipoints(coords), only_edges=True))


def _inside(piece, segs):
    return segs[shapely.contains_properly(piece, segs)] if len(segs) else segs


@st.composite
def pieces(draw):
    """Star-shaped polygons (some with a rectangular hole) and rectangles: the leftovers' shapes."""
    if draw(st.booleans()):
        w, h = draw(st.floats(5, 80)), draw(st.floats(5, 80))
        return box(0, 0, w, h)
    n = draw(st.integers(5, 12))
    radii = draw(st.lists(st.floats(10, 40), min_size=n, max_size=n))
    phase = draw(st.floats(0, 1))
    ang = (np.arange(n) + phase) * 2 * math.pi / n
    poly = Polygon(np.column_stack([np.cos(ang) * radii, np.sin(ang) * radii]))
    if draw(st.booleans()):
        hole = box(-3, -3, 3, 3)
        if poly.buffer(-1).contains(hole):
            poly = poly.difference(hole)
    return shapely.make_valid(poly) if not poly.is_valid else poly


@settings(max_examples=60, deadline=None)
@given(pieces(), st.floats(1.0, 4.0))
def test_voronoi_edges_inside_equal_geos(piece, step):
    if not isinstance(piece, Polygon) or piece.area < 1:
        return
    coords = _sites(piece, step)
    mine = _inside(piece, _voronoi_edges(coords, step, None))
    geos = _inside(piece, _geos_edges(coords))
    # GEOS keeps edges of length ~1e-12 between the centres of near-cocircular sites: not length
    assert math.isclose(shapely.length(mine).sum(), shapely.length(geos).sum(), rel_tol=1e-9, abs_tol=1e-9)
    # every edge of one lies on the other's (to round-off), and the other way round
    um, ug = shapely.union_all(mine), shapely.union_all(geos)
    assert um.is_empty == ug.is_empty
    if not um.is_empty:
        assert shapely.hausdorff_distance(um, ug) <= 1e-9 * max(1.0, *np.abs(coords).max(axis=0))


@settings(max_examples=30, deadline=None)
@given(pieces(), st.floats(1.0, 4.0))
def test_medial_axis_length_unchanged(piece, step):
    if not isinstance(piece, Polygon) or piece.area < 1:
        return
    import planners.medial as medial

    new = medial_axis(piece, step=step)
    saved = medial._voronoi_edges
    medial._voronoi_edges = lambda coords, step, repairs: _geos_edges(coords)
    try:
        old = medial_axis(piece, step=step)
    finally:
        medial._voronoi_edges = saved
    assert math.isclose(sum(ln.length for ln in new), sum(ln.length for ln in old), rel_tol=1e-9, abs_tol=1e-9)


def test_square_geos_cannot_build_needs_no_snap():
    # the sampled square GEOS fails on ("Edge direction cannot be determined"): the triangulation's diagram
    # is built without a repair, and its medial axis is the square's two diagonals pruned at the corners
    from planners.repairs import Repairs

    s = 97.54911392926968 - 2 * 6.0
    piece = box(0, 0, s, s)
    rep = Repairs()
    lines = medial_axis(piece, step=1.5, repairs=rep)
    assert rep.as_dict() == {}
    assert lines and all(piece.contains(ln) for ln in lines)
