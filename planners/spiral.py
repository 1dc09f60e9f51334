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

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString

from areas import QUAD_SEGS

from .graph import arc_lengths, edge_coords
from .postman import SWEEP_KINDS
from .repairs import count

__all__ = ["CUT_LENGTHS", "spiral_cuts"]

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
    L = float(arc_lengths(c)[-1])
    if L <= 2 * reach:
        return [c]
    return [_trim(c, reach)[0], _trim(c[::-1], reach)[0]]


def _ends(h: nx.MultiGraph, u):
    """The edge ends at ``u``: (v, key, oriented coords from u, data, is the tail of a loop); a loop gives two."""
    out = []
    for _, v, k, d in h.edges(u, keys=True, data=True):
        c = edge_coords(h, u, v, k)
        out.append((v, k, c, d, False))
        if v == u:
            out.append((v, k, c[::-1], d, True))
    return out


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


def _within(pts: np.ndarray, segs: np.ndarray, d: float, size: float | None = None) -> np.ndarray:
    """Which points lie within ``d`` of a segment: ``shapely.dwithin(points, lines, d)`` without
    making a geometry per point (that costs more than the test). A quick squared distance decides
    all but the points within a round-off margin of the threshold, which GEOS's own arithmetic
    decides, so the answers are dwithin's (a point at exactly ``d`` aside). ``size``: the largest
    coordinate magnitude (default: of these points and segments)."""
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
    b = shapely.bounds(free)
    scale = max(b[2] - b[0], b[3] - b[1], 1.0)
    free_tol = shapely.buffer(free, tol * scale, quad_segs=2)
    shapely.prepare(free_tol)
    if coverable is None:
        coverable = shapely.buffer(free, r, quad_segs=QUAD_SEGS)
    shapely.prepare(coverable)
    fixed = set(ends or ())
    eid_count: dict[int, int] = {}
    for *_, e in h.edges(data="edge_id"):
        eid_count[e] = eid_count.get(e, 0) + 1
    # Sweeping geometry by a stable token, so losses are measured against the current paths.
    token_geom: dict[int, LineString] = {}
    for n, (_, _, d) in enumerate(h.edges(data=True)):
        d["_tok"] = n
        if d["kind"] in SWEEP_KINDS and not d.get("repeat", False):
            token_geom[n] = LineString(d["coords"])
    toks = np.array(sorted(token_geom), dtype=int)
    tree = shapely.STRtree([token_geom[t] for t in toks]) if len(toks) else None
    min_gain = _MIN_GAIN * r
    reach = r * (1 - 1e-9)  # a sample counts as swept within this distance of a path
    free_eps = 1e-6 * r * r
    window_pad = max(cuts, default=0.0) * r + 2.2 * r
    size = float(np.abs(shapely.bounds(coverable)).max()) + window_pad  # bounds every sample and path
    state = {"next": max(h.nodes) + 1, "lost": 0.0, "eid": max(eid_count) + 1}
    version: dict[int, int] = {}

    def near(u):
        """Window around u and the sweeping paths in it, clipped: {token: geometry}."""
        x, y = h.nodes[u]["xy"]
        win = (x - window_pad, y - window_pad, x + window_pad, y + window_pad)
        near_t = [t for t in toks[tree.query(shapely.box(*win))] if t in token_geom] if tree else []
        clipped = shapely.clip_by_rect(np.asarray([token_geom[t] for t in near_t], dtype=object), *win)
        return win, {t: g for t, g in zip(near_t, clipped, strict=True) if not g.is_empty}

    def removed_of(opt, ends_u):
        """What the cut stops sweeping, the paths it changes and their new geometry."""
        gain, est, ida, idb, i, head, kept = opt[:7]
        da, db, cb = ends_u[ida][3], ends_u[idb][3], ends_u[idb][2]
        b_sweeps = db["kind"] in SWEEP_KINDS and not db.get("repeat", False)
        new_b = np.vstack([kept[:1], cb[i:]])
        removed = np.vstack([head[::-1], cb[1:i + 1]])[::-1] if b_sweeps else head
        skip = {da["_tok"], db["_tok"]} if b_sweeps else {da["_tok"]}
        # the re-aimed edge becomes a path of its own (a rung): it sweeps the gap the cut leaves
        return removed, skip, [kept, new_b]

    def prepare(u, samples=True):
        """Ways to cut at u that shorten the tour, with the sample points of what each drops
        (without ``samples``: the options only).

        An option is (gain, estimate, end a, end b, i, head, kept): end a is the path the
        piece ``head`` is dropped from (``kept`` stays), end b the edge re-aimed from the
        cut point to its vertex i. The estimates are filled in by :func:`evaluate`.
        """
        if u not in h or h.degree(u) not in (2, 4) or u in fixed:
            return None
        ends_u = {(e[3]["_tok"], e[4]): e for e in _ends(h, u)}
        own = {e[3]["_tok"] for e in ends_u.values()}
        items = []
        for ida, (va, ka, ca, da, _) in ends_u.items():
            if da["kind"] not in SWEEP_KINDS or da.get("repeat", False) or eid_count[da["edge_id"]] != 1:
                continue
            for f in cuts:
                g = f * r
                if da["weight"] <= g * (1 + 1e-9) + tol * scale:
                    continue
                head, kept = _trim(ca, g)
                p = kept[0]
                combos = []
                for idb, (vb, kb, cb, _, _) in ends_u.items():
                    if idb == ida or (kb == ka and vb == va):
                        continue
                    m = min(len(cb), 4)
                    gains = g + arc_lengths(cb[:m])[1:] - np.hypot(*(cb[1:m] - p).T)
                    for i in np.argsort(-gains, kind="stable"):
                        if gains[i] <= min_gain:
                            break
                        if free_tol.covers(LineString([p, cb[i + 1]])):
                            combos.append((float(gains[i]), idb, int(i) + 1))
                            break
                combos.sort(key=lambda c: (-c[0], c[1]))
                for gain, idb, i in combos[:_TOP_COMBOS]:
                    opt = (gain, 0.0, ida, idb, i, head, kept)
                    removed, skip, extra = removed_of(opt, ends_u)
                    # the same dropped piece whatever non-sweeping edge is re-aimed
                    key = (ida, f) if len(skip) == 1 else (ida, f, idb, i)
                    items.append((opt, key, removed, skip, extra))
        stamp = tuple(sorted(version.get(t, 0) for t in own)), len(ends_u)
        if not items or not samples:
            return {"u": u, "items": items, "groups": {}, "stamp": stamp}
        _, lines = near(u)
        groups: dict = {}
        covers: dict = {}
        for _, key, removed, skip, _ in items:
            if key not in groups:
                sk = frozenset(skip)
                if sk not in covers:
                    parts = shapely.get_parts(np.asarray([g for t, g in lines.items() if t not in sk], dtype=object))
                    covers[sk] = _segments_of(parts) if len(parts) else None
                pts, w = _samples(removed, r)
                groups[key] = [pts, w, covers[sk], None]
        return {"u": u, "items": items, "groups": groups, "stamp": stamp}

    def evaluate(preps) -> dict:
        """Estimated losses of the prepared options of many vertices, in three vectorised tests:
        which samples are coverable, which the other paths sweep, and which of the rest the
        option's own kept path and rung sweep."""
        preps = [p for p in preps if p is not None]
        grps = [g for p in preps for g in p["groups"].values()]
        if grps:
            pts = np.vstack([g[0] for g in grps])
            inside = shapely.contains_xy(coverable, pts[:, 0], pts[:, 1])
            at = 0
            for g in grps:
                n = len(g[0])
                keep = inside[at:at + n]
                at += n
                g[0], g[1] = g[0][keep], g[1][keep]
            for g in grps:
                g[3] = _within(g[0], g[2], reach, size) if g[2] is not None else np.zeros(len(g[0]), bool)
        misses, covered = [], []
        for p in preps:
            kept_near: dict = {}
            for _, key, _, _, extra in p["items"]:
                q, w, _, hit_k = p["groups"][key]
                miss = np.flatnonzero(~hit_k)
                misses.append(miss)
                if len(miss):
                    ka = (key[0], key[1])  # one kept path for every option of one dropped piece
                    if ka not in kept_near:
                        kept_near[ka] = _polyline_segments(_ends_near(extra[0], 2.5 * r))
                    segs = np.vstack([kept_near[ka], *(_polyline_segments(_ends_near(c, 2.5 * r)) for c in extra[1:])])
                    covered.append(_within(q[miss], segs, reach, size))
                else:
                    covered.append(np.zeros(0, bool))
        out, n = {}, 0
        for p in preps:
            found = []
            for opt, key, *_ in p["items"]:
                miss = misses[n]
                lost = float(p["groups"][key][1][miss[~covered[n]]].sum())
                n += 1
                found.append((opt[0], _EST_BIAS * lost, *opt[2:], p["stamp"]))
            out[p["u"]] = found
        return out

    def exact_loss(u, opt, memo) -> float:
        """The coverable area the cut leaves unswept, on polygonised discs that never understate it:
        the dropped ones circumscribe the true disc, the remaining ones are inscribed in it."""
        # the graph does not change between the cuts measured at one vertex: its ends and paths once
        if not memo:
            win, lines = near(u)
            memo.extend([{(e[3]["_tok"], e[4]): e for e in _ends(h, u)}, lines, shapely.clip_by_rect(coverable, *win)])
        ends_u, lines, cov_win = memo
        removed, skip, extra = removed_of(opt, ends_u)
        region = shapely.intersection(shapely.buffer(LineString(removed), r * _R_EXACT, quad_segs=_EXACT_SEGS), cov_win)
        if region.is_empty:
            return 0.0
        x0, y0, x1, y1 = region.bounds
        box = (x0 - r, y0 - r, x1 + r, y1 + r)
        geoms = [*(g for t, g in lines.items() if t not in skip), *(LineString(c) for c in extra)]
        geoms = [g for g in shapely.clip_by_rect(np.asarray(geoms, dtype=object), *box) if not g.is_empty]
        if geoms:
            region = shapely.difference(region, shapely.union_all(shapely.buffer(geoms, r, quad_segs=_EXACT_SEGS)))
        return float(region.area)

    def apply(u, opt) -> bool:
        gain, est, ida, idb, i, head, kept, _ = opt
        ends_u = {(e[3]["_tok"], e[4]): e for e in _ends(h, u)}
        if ida not in ends_u or idb not in ends_u:
            return False
        va, ka, ca, da, _ = ends_u[ida]
        vb, kb, cb, db, _ = ends_u[idb]
        new_b = np.vstack([kept[:1], cb[i:]])
        up = state["next"]
        h.add_node(up, xy=kept[0].copy())
        h.remove_edge(u, va, ka)
        h.remove_edge(u, vb, kb)
        other_a = u if va == u else va
        other_b = u if vb == u else vb
        ka2 = h.add_edge(up, other_a, **{**da, "coords": kept, "start": up, "weight": float(arc_lengths(kept)[-1])})
        # The re-aimed edge sweeps as a path of its own; a sweeping edge whose duplicates keep the
        # old geometry gets a new id too, or the tour could mark a duplicate as its sweeping pass.
        own_id = db["kind"] in SWEEP_KINDS and not db.get("repeat", False) and eid_count[db["edge_id"]] == 1
        rung = db if own_id else {**db, "kind": "medial", "repeat": False, "edge_id": state["eid"]}
        kb2 = h.add_edge(up, other_b, **{**rung, "coords": new_b, "start": up, "weight": float(arc_lengths(new_b)[-1])})
        if h.degree(u) == 0:
            h.remove_node(u)
        elif not nx.has_path(h, up, u):
            # the excursion and the rest meet only at u: undo
            h.remove_edge(up, other_a, ka2)
            h.remove_edge(up, other_b, kb2)
            h.remove_node(up)
            h.add_edge(u, va, key=ka, **da)
            h.add_edge(u, vb, key=kb, **db)
            return False
        state["next"] += 1
        if rung is not db:
            eid_count[state["eid"]] = 1
            state["eid"] += 1
        for t in (da["_tok"], db["_tok"]):
            version[t] = version.get(t, 0) + 1
        token_geom[da["_tok"]] = LineString(kept)
        token_geom[db["_tok"]] = LineString(new_b)
        state["last"] = up
        return True

    cache: dict = {}

    def current(u, estimate=True):
        """The options at u, recomputed when a path at u changed (a cut nearby changes only their
        losses, which are measured again before a cut is made). Without ``estimate`` a recomputed
        option keeps the estimate of the one it replaces (same ends, same length) or none."""
        if u not in h:
            return []
        own = {t for *_, t in h.edges(u, data="_tok")}
        stamp = (tuple(sorted(version.get(t, 0) for t in own)), h.degree(u))
        hit = cache.get(u)
        if hit is None or hit[0] != stamp:
            if estimate or hit is None:
                cache[u] = (stamp, evaluate([prepare(u)]).get(u, []))
            else:
                p = prepare(u, samples=False)
                old = {(o[2], o[3], round(float(np.hypot(*(o[5][-1] - o[5][0]))), 6)): o[1] for o in hit[1]}
                cache[u] = (stamp, [] if p is None else [
                    (opt[0], old.get((opt[2], opt[3], round(float(np.hypot(*(opt[5][-1] - opt[5][0]))), 6)), 0.0),
                     *opt[2:], p["stamp"]) for opt, *_ in p["items"]])
        return cache[u][1]

    def refresh(us):
        """Options of many vertices at once (one batch of coverage tests)."""
        preps = [prepare(u) for u in us if u in h]
        menus = evaluate(preps)
        for p in preps:
            if p is not None:
                cache[p["u"]] = ((p["stamp"][0], h.degree(p["u"])), menus[p["u"]])
        return {u: m for u in us if (m := current(u))}

    cands = sorted(v for v, deg in h.degree() if deg in (2, 4) and v not in fixed)
    menus = refresh(cands)

    def value(o, lam):
        return o[0] - lam * o[1] if o[1] > free_eps else o[0] + 1e12

    def spend(menus, lam):
        total = 0.0
        for opts in menus.values():
            o = max(opts, key=lambda o: value(o, lam))
            if value(o, lam) > 0 and o[1] > free_eps:
                total += o[1]
        return total

    def price(menus, left):
        """The least price per unit area at which the estimated losses fit ``left``."""
        if left <= 0 or not menus:
            return math.inf
        lo, hi = 1e-6 / r, 1e6 / r
        if spend(menus, lo) <= left:
            return lo
        for _ in range(30):
            mid = math.sqrt(lo * hi)
            lo, hi = (lo, mid) if spend(menus, mid) <= left else (mid, hi)
        return hi

    def ranked(opts, lam):
        ok = [o for o in opts if value(o, lam) > 0]
        return sorted(ok, key=lambda o: (o[1] <= free_eps, value(o, lam) if o[1] > free_eps else o[0]),
                      reverse=True)

    def key(t):
        return bool(t[0]) and t[0][0][1] <= free_eps, t[0][0][0] if t[0] else -1.0, t[1]

    n_cuts = 0
    batch = menus
    cut_done: set = set()
    tried: dict = {}
    for _ in range(rounds):
        # Each round prices what is left of the budget; the next one may cut again the corners
        # this one made, and still take the cuts this one could not afford.
        lam = price(batch, budget - state["lost"])
        touched = []
        for first, u in sorted(((ranked(m, lam), u) for u, m in batch.items()), key=key, reverse=True):
            if not first:
                continue
            left = budget - state["lost"]
            opts = current(u, estimate=False)
            if tried.get(u) is opts:
                continue  # these options were measured and turned down: nothing changed at u since
            tried[u] = opts
            memo: list = []
            for o in [o for o in ranked(opts, lam) if o[1] <= free_eps or o[1] <= _EST_BIAS * left][:_TRIES]:
                try:
                    lost = exact_loss(u, o, memo)
                except shapely.errors.GEOSException:
                    count(repairs, "spiral.cut_skipped")  # a floating-point topology failure: leave this cut out
                    continue
                if lost > budget - state["lost"] + free_eps:
                    continue
                if apply(u, o):
                    state["lost"] += lost
                    n_cuts += 1
                    touched += [u, state["last"]]
                    cut_done.add(u)
                    break
        batch = refresh(sorted(set(touched)))
        batch.update({u: m for u in cands if u not in cut_done and u not in batch and (m := current(u))})
        if not touched or not batch:
            break
    for *_, d in h.edges(data=True):
        d.pop("_tok", None)
    return h, state["lost"], n_cuts
