"""Spiral cuts: drop a short piece of a path where the tour leaves it for an excursion and comes back.

In the postman multigraph (every vertex even), a vertex ``u`` on a ring where a
link or spur leaves and the matching's duplicate returns is driven as
``... x -> u -> out ... back -> u -> y ...``. Cutting the ring a distance ``g``
before ``u`` and starting the excursion from the cut point ``u'`` instead,
``... x -> u' -> out ... back -> u -> y ...``, skips the ring piece ``u'u``: the
tour spirals from one path to the next. Both ``u'`` and ``u`` keep two edges, so
the multigraph stays Eulerian; the excursion's first segment is re-aimed from
``u'`` (a little longer, or shorter when it leaves backwards). The discs of the
neighbouring paths and of the excursion sweep most of the dropped piece's
strip; what nobody sweeps is charged to an area budget.

The re-aimed edge becomes a sweeping path of its own (a rung: the split keeps it, so
its disc is really driven). Every vertex of degree 2 or 4 is a candidate (a degree-2
vertex is a corner: cutting it is the same move); which cuts are made is decided on
sample estimates of their losses, at one price per unit area that spends the budget,
and every cut is measured on polygons before it is made.

Examples
--------
Four nested rings 1.5 r apart (r = 10), joined by links that the postman walks
twice. Cutting a ring 1.4 r from a link costs no coverage where rings lie on both
sides: the link between rings 1 and 2 becomes two parallel rungs (2 * 14 shorter),
the other two links get one cut each, on rings 1 and 2 (14 + 15 - hypot(14, 15)
shorter each); the outer and inner ring keep their strips.

>>> from shapely.geometry import LineString, box
>>> from planners.graph import build_graph
>>> from planners.postman import euler_tour, eulerian_multigraph
>>> def square(a, b):
...     return LineString([(a, a), (b, a), (b, b), (a, b), (a, a)])
>>> rings = [square(0, 120), square(15, 105), square(30, 90), square(45, 75)]
>>> links = [LineString([(60, 0), (60, 15)]), LineString([(15, 60), (30, 60)]), LineString([(60, 75), (60, 90)])]
>>> g = build_graph(rings + links, ["contour"] * 4 + ["link"] * 3)
>>> h, ends = eulerian_multigraph(g, open_path=False)
>>> euler_tour(h, ends).length
1290.0
>>> h2, lost, n = spiral_cuts(h, box(0, 0, 120, 120), 10.0, budget=0.0, cuts=(1.4,), rounds=1)
>>> n, lost, round(1290 - euler_tour(h2, ends).length, 9) == round(28 + 2 * (29 - math.hypot(14, 15)), 9)
(4, 0.0, True)
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString

from areas import QUAD_SEGS

from .graph import arc_lengths
from .postman import SWEEP_KINDS
from .repairs import count

__all__ = ["CUT_LENGTHS", "points_within", "spiral_cuts"]

# Losses are measured on polygonised discs that never understate them: those of the remaining paths
# are inscribed in the true disc, those of the dropped piece circumscribe it.
_EXACT_SEGS = QUAD_SEGS
_R_EXACT = 1.0 / math.cos(math.pi / (4 * _EXACT_SEGS))
#: Cuts measured per vertex and length: the most shortening ways to re-aim an excursion.
_TOP_COMBOS = 2
#: Cuts that shorten the tour by less than this (times r) are not worth measuring.
_MIN_GAIN = 0.1
#: Sample estimates of a loss fall short of the measured one by about this factor.
_EST_BIAS = 1.5
#: Cuts measured exactly per vertex before giving up on it.
_TRIES = 4

#: Lengths of the dropped piece tried at each vertex, as multiples of r, longest first.
CUT_LENGTHS = (1.4, 0.6)


def _trim(c: np.ndarray, g: float):
    """Split polyline ``c`` at arc length ``g``: (dropped head, kept tail), both including the cut point."""
    # the cut lies near the start of a long path: measure only as far as it
    n, k = len(c), 8
    while True:
        head = c[:k]
        cum = arc_lengths(head)
        if cum[-1] > g or k >= n:
            break
        k *= 4
    i = int(np.searchsorted(cum, g, side="right"))
    p = np.array([[np.interp(g, cum, head[:, 0]), np.interp(g, cum, head[:, 1])]])
    return np.concatenate([c[:i], p]), np.concatenate([p, c[i:]])


def _ends_near(c: np.ndarray, reach: float) -> list[np.ndarray]:
    """The first and the last ``reach`` of a polyline (all of it if it is short): the parts of a
    path starting at a cut that can sweep the ground near it (a ring comes back to the cut)."""
    # Whether the length exceeds 2 reach, from as short a prefix as decides it: the prefix's arc
    # lengths are the first of the whole polyline's (a running sum), so the answer is the same.
    n, k = len(c), 16
    while True:
        cum = arc_lengths(c[:k])
        if cum[-1] > 2 * reach:
            return [_trim(c, reach)[0], _trim(c[::-1], reach)[0]]
        if k >= n:
            return [c]
        k *= 4


def _segments_of(lines) -> np.ndarray:
    """The segments ``(x0, y0, x1, y1)`` of an array of LineStrings (parts kept apart)."""
    coords, idx = shapely.get_coordinates(lines, return_index=True)
    same = idx[1:] == idx[:-1]
    return np.hstack([coords[:-1][same], coords[1:][same]])


def _polyline_segments(polylines) -> np.ndarray:
    """The segments of coordinate arrays, as :func:`_segments_of` gives them for their LineStrings."""
    return np.vstack([np.hstack([c[:-1], c[1:]]) for c in polylines])


def _geos_point_segment(px, py, ax, ay, bx, by):
    """GEOS's point-to-segment distance (``Distance::pointToSegment``), operation for operation."""
    ex, ey = bx - ax, by - ay
    len2 = ex * ex + ey * ey
    pax, pay = px - ax, py - ay
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (pax * ex + pay * ey) / len2
        perp = np.abs(((ay - py) * ex - (ax - px) * ey) / len2) * np.sqrt(len2)
    da = np.sqrt(pax * pax + pay * pay)
    pbx, pby = px - bx, py - by
    db = np.sqrt(pbx * pbx + pby * pby)
    return np.where((t <= 0.0) | ((ax == bx) & (ay == by)), da, np.where(t >= 1.0, db, perp))


def points_within(pts: np.ndarray, segs: np.ndarray, d: float, size: float | None = None) -> np.ndarray:
    """Which points lie within ``d`` of a segment: ``shapely.dwithin(points, lines, d)`` without
    making a geometry per point (that costs more than the test). A quick squared distance decides
    all but the points within a round-off margin of the threshold, which GEOS's own arithmetic
    decides, so the answers are dwithin's (a point at exactly ``d`` aside).

    Parameters
    ----------
    pts : ndarray (n, 2)
    segs : ndarray (m, 4)
        Segments as ``(x0, y0, x1, y1)``.
    d : float
    size : float, optional
        The largest coordinate magnitude (default: of these points and segments).

    Examples
    --------
    >>> points_within(np.array([[5.0, 1.0], [5.0, 3.0], [12.0, 0.0]]), np.array([[0.0, 0.0, 10.0, 0.0]]), 2.0)
    array([ True, False,  True])
    """
    out = np.zeros(len(pts), bool)
    if len(pts) == 0 or len(segs) == 0:
        return out
    # segments whose box is farther than d from every point cannot count (a margin for round-off)
    pad = d * (1 + 1e-6)
    x, y = pts[:, 0], pts[:, 1]
    lo, hi = (x.min() - pad, y.min() - pad), (x.max() + pad, y.max() + pad)
    s = segs[(np.maximum(segs[:, 0], segs[:, 2]) >= lo[0]) & (np.minimum(segs[:, 0], segs[:, 2]) <= hi[0])
             & (np.maximum(segs[:, 1], segs[:, 3]) >= lo[1]) & (np.minimum(segs[:, 1], segs[:, 3]) <= hi[1])]
    if len(s) == 0:
        return out
    ax, ay = s[:, 0], s[:, 1]
    ex, ey = s[:, 2] - ax, s[:, 3] - ay
    len2 = ex * ex + ey * ey
    inv = 1.0 / np.where(len2 > 0, len2, np.inf)
    dx = pts[:, :1] - ax
    dy = pts[:, 1:] - ay
    t = dx * ex
    t += dy * ey
    t *= inv
    np.maximum(t, 0.0, out=t)
    np.minimum(t, 1.0, out=t)
    dx -= t * ex
    dy -= t * ey
    dx *= dx
    dy *= dy
    dx += dy
    d2 = dx.min(axis=1)
    # far above the round-off of either formula at these coordinates
    if size is None:
        size = max(float(np.abs(pts).max()), float(np.abs(s).max()))
    eps = 1e-9 * d + 1e-12 * size
    out = d2 <= max(d - eps, 0.0) ** 2
    unsure = np.flatnonzero(~out & (d2 <= (d + eps) ** 2))
    if len(unsure):
        q = pts[unsure]
        dist = _geos_point_segment(q[:, :1], q[:, 1:], ax, ay, s[:, 2], s[:, 3])
        out[unsure] = (dist <= d).any(axis=1)
    return out


def _cover_hits(groups, reach: float, size: float) -> None:
    """Fill in ``hit`` of each :class:`_Samples` group: which of its points the paths of its
    ``cover`` sweep. Groups with one ``cover`` array (the pieces of one vertex dropped against the
    same paths) share one :func:`points_within` call: a point's answer does not depend on the other
    points (the segments the larger box keeps are farther than ``reach`` from all of them, and
    ``size`` is fixed), so the answers are those of one call per group."""
    same_cover: dict = {}
    for g in groups:
        if g.cover is None:
            g.hit = np.zeros(len(g.points), bool)
        else:
            same_cover.setdefault(id(g.cover), []).append(g)
    for gs in same_cover.values():
        if len(gs) == 1:
            gs[0].hit = points_within(gs[0].points, gs[0].cover, reach, size)
            continue
        hit = points_within(np.vstack([g.points for g in gs]), gs[0].cover, reach, size)
        at = 0
        for g in gs:
            g.hit, at = hit[at:at + len(g.points)], at + len(g.points)


# Sample offsets across a disc's strip, as fractions of r: dense towards the rim, where the
# lenses a cut leaves are (their depth is about g^2 / 8r).
_RIM = np.array([0.0, 0.4, 0.65, 0.8, 0.9, 0.95, 0.98, 0.995, 1.0])
_RIM_MID = 0.5 * (_RIM[1:] + _RIM[:-1])
_RIM_W = np.diff(_RIM)
_ALONG = 8
_CAP_ANGLES = 12


def _samples(line: np.ndarray, r: float):
    """Points and area weights that sample the ground within r of a polyline and of a half disc at its start.

    A nearly straight polyline is sampled as its chord; one that bends, as two chords
    split at its farthest vertex (estimates only: every cut is measured before it is made).
    """
    d = line[-1] - line[0]
    L = float(np.hypot(*d))
    if L > 0 and len(line) > 2:
        c, s_ = d / L
        off = np.abs((line[1:-1, 1] - line[0, 1]) * c - (line[1:-1, 0] - line[0, 0]) * s_)
        k = int(np.argmax(off)) + 1
        if off[k - 1] > 0.25 * r:
            p1, w1 = _samples(line[: k + 1], r)
            p2, w2 = _chord_samples(line[k], line[-1], r, cap=False)
            return np.vstack([p1, p2]), np.concatenate([w1, w2])
    if L > 0:
        return _chord_samples(line[0], line[-1], r)
    return _samples_polyline(line, r)


def _chord_samples(a: np.ndarray, b: np.ndarray, r: float, cap: bool = True):
    d = b - a
    L = float(np.hypot(*d))
    pts, w = _stencil(round(L / r, 3), cap)
    c, s_ = d / L
    rot = np.array([[c, s_], [-s_, c]])
    return a + (pts * r) @ rot, w * (r * r)


@functools.lru_cache(maxsize=256)
def _stencil(length: float, cap: bool = True):
    """Samples of a straight piece of length ``length`` (times r) along +x from the origin, for r = 1."""
    return _samples_polyline(np.array([[0.0, 0.0], [length, 0.0]]), 1.0, cap)


def _samples_polyline(line: np.ndarray, r: float, cap: bool = True):
    """Samples across the strip of a polyline, at offsets dense towards the rim, and (with
    ``cap``) of the half disc behind its start."""
    cum = arc_lengths(line)
    L = float(cum[-1])
    pts, w = [], []
    if L > 0:
        s = (np.arange(_ALONG) + 0.5) * (L / _ALONG)
        seg = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(line) - 2)
        d = line[seg + 1] - line[seg]
        t = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-300)[:, None]
        base = np.column_stack([np.interp(s, cum, line[:, 0]), np.interp(s, cum, line[:, 1])])
        nrm = np.column_stack([-t[:, 1], t[:, 0]])
        off = np.concatenate([_RIM_MID, -_RIM_MID]) * r
        pts.append((base[:, None, :] + off[None, :, None] * nrm[:, None, :]).reshape(-1, 2))
        w.append(np.tile(np.concatenate([_RIM_W, _RIM_W]) * r * (L / _ALONG), _ALONG))
        back = -t[0]
    else:
        back = np.array([1.0, 0.0])
    if not cap and L > 0:
        return np.vstack(pts), np.concatenate(w)
    # half disc behind the start (a full disc for a point)
    span = np.pi if L > 0 else 2 * np.pi
    ang = np.arctan2(back[1], back[0]) + (np.arange(_CAP_ANGLES) + 0.5) / _CAP_ANGLES * span - span / 2
    rad = _RIM_MID * r
    dirs = np.column_stack([np.cos(ang), np.sin(ang)])
    pts.append((line[0][None, None, :] + rad[None, :, None] * dirs[:, None, :]).reshape(-1, 2))
    w.append(np.tile(rad * _RIM_W * r * (span / _CAP_ANGLES), _CAP_ANGLES))
    return np.vstack(pts), np.concatenate(w)


class _End(NamedTuple):
    """One end of an edge at a vertex."""

    other: object  # the vertex at the far end
    key: int
    coords: np.ndarray  # oriented from the vertex
    data: dict
    loop_tail: bool  # the second end of a self-loop (its coordinates reversed)


def _degree(h: nx.MultiGraph, vertex) -> int:
    """``h.degree(vertex)`` (a self-loop counts twice) without a degree view."""
    adj = h.adj[vertex]
    return sum(len(keyed) for keyed in adj.values()) + len(adj.get(vertex, ()))


def _ends(h: nx.MultiGraph, vertex) -> list[_End]:
    """The edge ends at ``vertex``; a self-loop gives two."""
    out = []
    # the (public, read-only) adjacency, in the order of h.edges(vertex): the edge views cost more than the ends
    for other, keyed in h.adj[vertex].items():
        for key, d in keyed.items():
            c = d["coords"] if d["start"] == vertex else d["coords"][::-1]
            out.append(_End(other, key, c, d, False))
            if other == vertex:
                out.append(_End(other, key, c[::-1], d, True))
    return out


class _Cut(NamedTuple):
    """A way to cut at a vertex: the piece ``head`` is dropped from the path at end ``a`` (``kept``
    stays), and the edge at end ``b`` is re-aimed from the cut point to its vertex ``i``.

    Ends are named ``(token, loop tail)``. ``estimate`` is the sampled loss (times
    :data:`_EST_BIAS`), ``stamp`` the versions of the vertex's paths it was made for.
    """

    gain: float
    estimate: float
    a: tuple
    b: tuple
    i: int
    head: np.ndarray
    kept: np.ndarray
    stamp: tuple | None = None


class _Option(NamedTuple):
    """A cut with what it changes: the ground it stops sweeping (``removed``, a polyline), the
    paths whose sweep no longer counts (``skip``, tokens) and the new paths (``extra``: the kept
    path, then the rung). Options with one ``key`` drop the same piece and share samples."""

    cut: _Cut
    key: tuple
    removed: np.ndarray
    skip: set
    extra: list


@dataclass
class _Samples:
    """Sample points and area weights of a dropped piece's strip; ``cover``: the segments of the
    paths that may still sweep it, ``hit``: which points they do (filled in by the estimate)."""

    points: np.ndarray
    weights: np.ndarray
    cover: np.ndarray | None
    hit: np.ndarray | None = None


@dataclass
class _Prepared:
    """The options at a vertex and the samples of what they drop."""

    vertex: object
    options: list
    samples: dict
    stamp: tuple


def _what_changes(cut: _Cut, ends: dict):
    """What the cut stops sweeping, the paths it changes and their new geometry."""
    da, db, cb = ends[cut.a].data, ends[cut.b].data, ends[cut.b].coords
    b_sweeps = db["kind"] in SWEEP_KINDS and not db.get("repeat", False)
    new_b = np.vstack([cut.kept[:1], cb[cut.i:]])
    removed = np.vstack([cut.head[::-1], cb[1:cut.i + 1]])[::-1] if b_sweeps else cut.head
    skip = {da["_tok"], db["_tok"]} if b_sweeps else {da["_tok"]}
    # the re-aimed edge becomes a path of its own (a rung): it sweeps the gap the cut leaves
    return removed, skip, [cut.kept, new_b]


def _cut_id(cut: _Cut) -> tuple:
    """Names a cut across recomputations: its ends and the length of its dropped piece."""
    return cut.a, cut.b, round(float(np.hypot(*(cut.head[-1] - cut.head[0]))), 6)


class _Cutter:
    """The postman multigraph being cut, with what the cuts are measured against.

    Sweeping edges carry a stable token (``_tok``), so that a loss is measured against
    the current geometry of every path (``token_geom``) after cuts nearby changed it;
    ``version`` counts the changes of each token, and the options of a vertex are
    recomputed when a path at it changed.
    """

    def __init__(self, h: nx.MultiGraph, free, r: float, coverable, fixed: set, cuts, tol: float):
        self.h, self.r, self.cuts, self.tol, self.fixed = h, r, cuts, tol, fixed
        b = shapely.bounds(free)
        self.scale = max(b[2] - b[0], b[3] - b[1], 1.0)
        self.free_tol = shapely.buffer(free, tol * self.scale, quad_segs=2)
        shapely.prepare(self.free_tol)
        self.coverable = coverable
        shapely.prepare(coverable)
        self.eid_count: dict[int, int] = {}
        for *_, e in h.edges(data="edge_id"):
            self.eid_count[e] = self.eid_count.get(e, 0) + 1
        self.token_geom: dict[int, LineString] = {}
        for n, (_, _, d) in enumerate(h.edges(data=True)):
            d["_tok"] = n
            if d["kind"] in SWEEP_KINDS and not d.get("repeat", False):
                self.token_geom[n] = LineString(d["coords"])
        self.toks = np.array(sorted(self.token_geom), dtype=int)
        self.tree = shapely.STRtree([self.token_geom[t] for t in self.toks]) if len(self.toks) else None
        self.min_gain = _MIN_GAIN * r
        self.reach = r * (1 - 1e-9)  # a sample counts as swept within this distance of a path
        self.free_eps = 1e-6 * r * r
        self.window_pad = max(cuts, default=0.0) * r + 2.2 * r
        # bounds every sample and path
        self.size = float(np.abs(shapely.bounds(coverable)).max()) + self.window_pad
        self.next_node = max(h.nodes) + 1
        self.next_eid = max(self.eid_count) + 1
        self.lost = 0.0
        self.last_new = None  # the vertex the last cut made
        self.version: dict[int, int] = {}
        self.cache: dict = {}

    def end_map(self, vertex) -> dict:
        return {(e.data["_tok"], e.loop_tail): e for e in _ends(self.h, vertex)}

    def window(self, vertex):
        """Window around ``vertex`` and the sweeping paths in it, clipped: {token: geometry}."""
        x, y = self.h.nodes[vertex]["xy"]
        pad = self.window_pad
        win = (x - pad, y - pad, x + pad, y + pad)
        tree, geom = self.tree, self.token_geom
        near_t = [t for t in self.toks[tree.query(shapely.box(*win))] if t in geom] if tree else []
        clipped = shapely.clip_by_rect(np.asarray([geom[t] for t in near_t], dtype=object), *win)
        return win, {t: g for t, g in zip(near_t, clipped, strict=True) if not g.is_empty}

    def _reaims(self, ends: dict, ida, end_a: _End, g: float, p: np.ndarray) -> list:
        """Per other end at the vertex, the most shortening way to re-aim it from the cut point
        ``p`` (to one of its first vertices, staying in the free space): (gain, end, vertex)."""
        combos = []
        for idb, end_b in ends.items():
            if idb == ida or (end_b.key == end_a.key and end_b.other == end_a.other):
                continue
            cb = end_b.coords
            m = min(len(cb), 4)
            gains = g + arc_lengths(cb[:m])[1:] - np.hypot(*(cb[1:m] - p).T)
            for i in np.argsort(-gains, kind="stable"):
                if gains[i] <= self.min_gain:
                    break
                if shapely.covers(self.free_tol, shapely.linestrings(np.stack([p, cb[i + 1]]))):
                    combos.append((float(gains[i]), idb, int(i) + 1))
                    break
        combos.sort(key=lambda c: (-c[0], c[1]))
        return combos

    def options(self, vertex, samples: bool = True) -> _Prepared | None:
        """Ways to cut at ``vertex`` that shorten the tour, with the sample points of what each drops
        (without ``samples``: the options only). Their estimates are filled in by :meth:`estimate`."""
        h, r = self.h, self.r
        if vertex not in h or _degree(h, vertex) not in (2, 4) or vertex in self.fixed:
            return None
        ends = self.end_map(vertex)
        own = {e.data["_tok"] for e in ends.values()}
        items = []
        for ida, end_a in ends.items():
            da = end_a.data
            if da["kind"] not in SWEEP_KINDS or da.get("repeat", False) or self.eid_count[da["edge_id"]] != 1:
                continue
            for f in self.cuts:
                g = f * r
                if da["weight"] <= g * (1 + 1e-9) + self.tol * self.scale:
                    continue
                head, kept = _trim(end_a.coords, g)
                for gain, idb, i in self._reaims(ends, ida, end_a, g, kept[0])[:_TOP_COMBOS]:
                    cut = _Cut(gain, 0.0, ida, idb, i, head, kept)
                    removed, skip, extra = _what_changes(cut, ends)
                    # the same dropped piece whatever non-sweeping edge is re-aimed
                    key = (ida, f) if len(skip) == 1 else (ida, f, idb, i)
                    items.append(_Option(cut, key, removed, skip, extra))
        stamp = tuple(sorted(self.version.get(t, 0) for t in own)), len(ends)
        if not items or not samples:
            return _Prepared(vertex, items, {}, stamp)
        _, lines = self.window(vertex)
        groups: dict = {}
        covers: dict = {}
        for opt in items:
            if opt.key not in groups:
                sk = frozenset(opt.skip)
                if sk not in covers:
                    parts = shapely.get_parts(np.asarray([g for t, g in lines.items() if t not in sk], dtype=object))
                    covers[sk] = _segments_of(parts) if len(parts) else None
                pts, w = _samples(opt.removed, r)
                groups[opt.key] = _Samples(pts, w, covers[sk])
        return _Prepared(vertex, items, groups, stamp)

    def estimate(self, preps) -> dict:
        """Estimated losses of the prepared options of many vertices, in three vectorised tests:
        which samples are coverable, which the other paths sweep, and which of the rest the
        option's own kept path and rung sweep. Returns {vertex: [cut, ...]}."""
        r, reach, size = self.r, self.reach, self.size
        preps = [p for p in preps if p is not None]
        groups = [g for p in preps for g in p.samples.values()]
        if groups:
            pts = np.vstack([g.points for g in groups])
            inside = shapely.contains_xy(self.coverable, pts[:, 0], pts[:, 1])
            at = 0
            for g in groups:
                n = len(g.points)
                keep = inside[at:at + n]
                at += n
                g.points, g.weights = g.points[keep], g.weights[keep]
            _cover_hits(groups, reach, size)
        misses, covered = [], []
        for p in preps:
            kept_near: dict = {}
            for opt in p.options:
                g = p.samples[opt.key]
                miss = np.flatnonzero(~g.hit)
                misses.append(miss)
                if len(miss):
                    ka = (opt.key[0], opt.key[1])  # one kept path for every option of one dropped piece
                    if ka not in kept_near:
                        kept_near[ka] = _polyline_segments(_ends_near(opt.extra[0], 2.5 * r))
                    segs = np.vstack([kept_near[ka],
                                      *(_polyline_segments(_ends_near(c, 2.5 * r)) for c in opt.extra[1:])])
                    covered.append(points_within(g.points[miss], segs, reach, size))
                else:
                    covered.append(np.zeros(0, bool))
        out, n = {}, 0
        for p in preps:
            found = []
            for opt in p.options:
                miss = misses[n]
                lost = float(p.samples[opt.key].weights[miss[~covered[n]]].sum())
                n += 1
                found.append(opt.cut._replace(estimate=_EST_BIAS * lost, stamp=p.stamp))
            out[p.vertex] = found
        return out

    def exact_loss(self, vertex, cut: _Cut, memo: list) -> float:
        """The coverable area the cut leaves unswept, on polygonised discs that never understate it:
        the dropped ones circumscribe the true disc, the remaining ones are inscribed in it."""
        r = self.r
        # the graph does not change between the cuts measured at one vertex: its ends and paths once
        if not memo:
            win, lines = self.window(vertex)
            memo.extend([self.end_map(vertex), lines, shapely.clip_by_rect(self.coverable, *win)])
        ends, lines, cov_win = memo
        removed, skip, extra = _what_changes(cut, ends)
        region = shapely.intersection(shapely.buffer(LineString(removed), r * _R_EXACT, quad_segs=_EXACT_SEGS), cov_win)
        if region.is_empty:
            return 0.0
        x0, y0, x1, y1 = region.bounds
        box = (x0 - r, y0 - r, x1 + r, y1 + r)
        geoms = [*(g for t, g in lines.items() if t not in skip), *(LineString(c) for c in extra)]
        geoms = shapely.clip_by_rect(np.asarray(geoms, dtype=object), *box)
        # only the paths that reach the region can sweep part of it (their discs' union is smaller)
        geoms = geoms[~shapely.is_empty(geoms)]
        geoms = geoms[shapely.dwithin(geoms, region, r)]
        if len(geoms):
            region = shapely.difference(region, shapely.union_all(shapely.buffer(geoms, r, quad_segs=_EXACT_SEGS)))
        return float(region.area)

    def apply(self, vertex, cut: _Cut) -> bool:
        """Make the cut: a new vertex at the cut point takes the kept path and the re-aimed edge.
        False (and nothing changed) if the ends are gone or the excursion would come loose."""
        h = self.h
        ends = self.end_map(vertex)
        if cut.a not in ends or cut.b not in ends:
            return False
        end_a, end_b = ends[cut.a], ends[cut.b]
        da, db = end_a.data, end_b.data
        kept = cut.kept
        new_b = np.vstack([kept[:1], end_b.coords[cut.i:]])
        new = self.next_node
        h.add_node(new, xy=kept[0].copy())
        h.remove_edge(vertex, end_a.other, end_a.key)
        h.remove_edge(vertex, end_b.other, end_b.key)
        ka2 = h.add_edge(new, end_a.other,
                         **{**da, "coords": kept, "start": new, "weight": float(arc_lengths(kept)[-1])})
        # The re-aimed edge sweeps as a path of its own; a sweeping edge whose duplicates keep the
        # old geometry gets a new id too, or the tour could mark a duplicate as its sweeping pass.
        own_id = db["kind"] in SWEEP_KINDS and not db.get("repeat", False) and self.eid_count[db["edge_id"]] == 1
        rung = db if own_id else {**db, "kind": "medial", "repeat": False, "edge_id": self.next_eid}
        kb2 = h.add_edge(new, end_b.other,
                         **{**rung, "coords": new_b, "start": new, "weight": float(arc_lengths(new_b)[-1])})
        if _degree(h, vertex) == 0:
            h.remove_node(vertex)
        elif not nx.has_path(h, new, vertex):
            # the excursion and the rest meet only at the vertex: undo
            h.remove_edge(new, end_a.other, ka2)
            h.remove_edge(new, end_b.other, kb2)
            h.remove_node(new)
            h.add_edge(vertex, end_a.other, key=end_a.key, **da)
            h.add_edge(vertex, end_b.other, key=end_b.key, **db)
            return False
        self.next_node += 1
        if rung is not db:
            self.eid_count[self.next_eid] = 1
            self.next_eid += 1
        for t in (da["_tok"], db["_tok"]):
            self.version[t] = self.version.get(t, 0) + 1
        self.token_geom[da["_tok"]] = LineString(kept)
        self.token_geom[db["_tok"]] = LineString(new_b)
        self.last_new = new
        return True

    def _stamp(self, vertex) -> tuple:
        own = {d["_tok"] for keyed in self.h.adj[vertex].values() for d in keyed.values()}
        return tuple(sorted(self.version.get(t, 0) for t in own)), _degree(self.h, vertex)

    def stale(self, vertex) -> bool:
        """Whether :meth:`current` would recompute the options at ``vertex``."""
        if vertex not in self.h:
            return False
        hit = self.cache.get(vertex)
        return hit is None or hit[0] != self._stamp(vertex)

    def current(self, vertex, estimate: bool = True) -> list:
        """The options at ``vertex``, recomputed when a path at it changed (a cut nearby changes only
        their losses, which are measured again before a cut is made). Without ``estimate`` a
        recomputed option keeps the estimate of the one it replaces (same ends, same length) or none."""
        h = self.h
        if vertex not in h:
            return []
        stamp = self._stamp(vertex)
        hit = self.cache.get(vertex)
        if hit is None or hit[0] != stamp:
            if estimate or hit is None:
                self.cache[vertex] = (stamp, self.estimate([self.options(vertex)]).get(vertex, []))
            else:
                p = self.options(vertex, samples=False)
                old = {_cut_id(c): c.estimate for c in hit[1]}
                self.cache[vertex] = (stamp, [] if p is None else [
                    opt.cut._replace(estimate=old.get(_cut_id(opt.cut), 0.0), stamp=p.stamp) for opt in p.options])
        return self.cache[vertex][1]

    def refresh(self, vertices) -> dict:
        """Options of many vertices at once (one batch of coverage tests): {vertex: cuts}, non-empty."""
        preps = [self.options(v) for v in vertices if v in self.h]
        menus = self.estimate(preps)
        for p in preps:
            if p is not None:
                self.cache[p.vertex] = ((p.stamp[0], _degree(self.h, p.vertex)), menus[p.vertex])
        return {v: m for v in vertices if (m := self.current(v))}

    def finish(self) -> nx.MultiGraph:
        for *_, d in self.h.edges(data=True):
            d.pop("_tok", None)
        return self.h


# -- which cuts to make: one price per unit area of loss spends the budget ---------------------


def _value(cut: _Cut, lam: float, free_eps: float) -> float:
    """Gain less the priced loss; a free cut (no loss) before any other."""
    return cut.gain - lam * cut.estimate if cut.estimate > free_eps else cut.gain + 1e12


def _spend(menus: dict, lam: float, free_eps: float) -> float:
    """The estimated loss of the best cut at every vertex that is worth it at price ``lam``."""
    total = 0.0
    for opts in menus.values():
        o = max(opts, key=lambda o: _value(o, lam, free_eps))
        if _value(o, lam, free_eps) > 0 and o.estimate > free_eps:
            total += o.estimate
    return total


def _price(menus: dict, left: float, r: float, free_eps: float) -> float:
    """The least price per unit area at which the estimated losses fit ``left``."""
    if left <= 0 or not menus:
        return math.inf
    lo, hi = 1e-6 / r, 1e6 / r
    if _spend(menus, lo, free_eps) <= left:
        return lo
    for _ in range(30):
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if _spend(menus, mid, free_eps) <= left else (mid, hi)
    return hi


def _ranked(opts: list, lam: float, free_eps: float) -> list:
    """The cuts worth making at price ``lam``, best first (free ones by gain, then by value)."""
    ok = [o for o in opts if _value(o, lam, free_eps) > 0]
    return sorted(ok, key=lambda o: (o.estimate <= free_eps, _value(o, lam, free_eps) if o.estimate > free_eps
                                     else o.gain), reverse=True)


def _try_vertex(cutter: _Cutter, vertex, opts: list, lam: float, budget: float, repairs) -> bool:
    """Measure the best few cuts at ``vertex`` exactly and make the first that fits the budget."""
    free_eps = cutter.free_eps
    left = budget - cutter.lost
    memo: list = []
    affordable = [o for o in _ranked(opts, lam, free_eps) if o.estimate <= free_eps or o.estimate <= _EST_BIAS * left]
    for o in affordable[:_TRIES]:
        try:
            lost = cutter.exact_loss(vertex, o, memo)
        except shapely.errors.GEOSException:
            count(repairs, "spiral.cut_skipped")  # a floating-point topology failure: leave this cut out
            continue
        if lost > budget - cutter.lost + free_eps:
            continue
        if cutter.apply(vertex, o):
            cutter.lost += lost
            return True
    return False


def _cut_rounds(cutter: _Cutter, budget: float, rounds: int, repairs) -> int:
    """Rounds of cutting; returns the number of cuts made."""
    free_eps = cutter.free_eps
    cands = sorted(v for v, deg in cutter.h.degree() if deg in (2, 4) and v not in cutter.fixed)
    batch = cutter.refresh(cands)

    def order(t):
        first, vertex = t
        return bool(first) and first[0].estimate <= free_eps, first[0].gain if first else -1.0, vertex

    n_cuts = 0
    cut_done: set = set()
    tried: dict = {}
    for _ in range(rounds):
        # Each round prices what is left of the budget; the next one may cut again the corners
        # this one made, and still take the cuts this one could not afford.
        lam = _price(batch, budget - cutter.lost, cutter.r, free_eps)
        touched = []
        for first, vertex in sorted(((_ranked(m, lam, free_eps), v) for v, m in batch.items()), key=order,
                                    reverse=True):
            if not first:
                continue
            opts = cutter.current(vertex, estimate=False)
            if tried.get(vertex) is opts:
                continue  # these options were measured and turned down: nothing changed here since
            tried[vertex] = opts
            if _try_vertex(cutter, vertex, opts, lam, budget, repairs):
                n_cuts += 1
                touched += [vertex, cutter.last_new]
                cut_done.add(vertex)
        batch = cutter.refresh(sorted(set(touched)))
        # the options the cuts made stale, estimated in one batch (as one by one: each vertex's alone)
        cutter.refresh([v for v in cands if v not in cut_done and v not in batch and cutter.stale(v)])
        batch.update({v: m for v in cands if v not in cut_done and v not in batch and (m := cutter.current(v))})
        if not touched or not batch:
            break
    return n_cuts


def spiral_cuts(
    h: nx.MultiGraph,
    free,
    radius: float,
    *,
    budget: float,
    coverable=None,
    ends=None,
    cuts=CUT_LENGTHS,
    rounds: int = 2,
    tol: float = 1e-7,
    repairs=None,
):
    """Cut paths where the tour leaves them for an excursion, within an unswept-area budget.

    Parameters
    ----------
    h : networkx.MultiGraph
        The postman multigraph: the path graph with the matching's duplicates
        (see :func:`planners.postman.eulerian_multigraph`). It is not changed.
    free : Polygon or MultiPolygon
        The free space: every re-aimed segment stays in it.
    radius : float
        The sweep radius r.
    budget : float
        Area the cuts may leave unswept in total (>= 0). Cuts whose dropped strip
        the other paths sweep completely are free.
    coverable : Polygon, optional
        What must be swept (default: ``free`` grown by r); only losses inside it count.
    ends : tuple, optional
        The open tour's start and goal (odd vertices): never cut.
    cuts : sequence of float
        Dropped lengths to try at each vertex, as multiples of r, longest first.
    rounds : int
        Rounds of cutting: each may cut again the corners the previous one made.
    tol : float
        Containment tolerance, relative to the map size.
    repairs : Repairs, optional
        Counts the cuts left out because GEOS failed to measure them (``"spiral.cut_skipped"``).

    Returns
    -------
    h : networkx.MultiGraph
        A new Eulerian multigraph, shorter by the dropped pieces.
    lost : float
        Coverable area the cuts leave unswept (an upper bound: links and repeated
        traversals, which a robot may skip at the ends of its piece, count as not
        sweeping; a re-aimed edge becomes a sweeping path of its own, a rung).
    n_cuts : int

    Raises
    ------
    ValueError
        For a negative budget, a non-positive radius or cut length.

    Examples
    --------
    A ring and a spur walked out and back: with rings on neither side, the cut at the
    spur costs coverage, so a zero budget makes none and a generous one makes it.

    >>> from shapely.geometry import LineString, box
    >>> from planners.graph import build_graph
    >>> from planners.postman import eulerian_multigraph
    >>> ring = LineString([(0, 0), (100, 0), (100, 100), (0, 100), (0, 0)])
    >>> g = build_graph([ring, LineString([(50, 0), (50, 30)])], ["contour", "medial"])
    >>> h, ends = eulerian_multigraph(g, open_path=False)
    >>> spiral_cuts(h, box(0, 0, 100, 100), 10.0, budget=0.0)[1:]
    (0.0, 0)
    >>> h2, lost, n = spiral_cuts(h, box(0, 0, 100, 100), 10.0, budget=100.0)
    >>> n > 0 and 0 < lost <= 100.0
    True
    """
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius!r}")
    if not budget >= 0:
        raise ValueError(f"budget must be an area >= 0, got {budget!r}")
    if len(cuts) == 0 or min(cuts) <= 0:
        raise ValueError(f"cuts must be positive multiples of r, got {cuts!r}")
    h = nx.MultiGraph(h)
    if h.number_of_edges() == 0:
        return h, 0.0, 0
    r = float(radius)
    if coverable is None:
        coverable = shapely.buffer(free, r, quad_segs=QUAD_SEGS)
    cutter = _Cutter(h, free, r, coverable, set(ends or ()), cuts, tol)
    n_cuts = _cut_rounds(cutter, budget, rounds, repairs)
    return cutter.finish(), cutter.lost, n_cuts
