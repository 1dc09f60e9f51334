"""The union of a convex polygon into a region of rings, compiled, with a checked fallback.

A step of :class:`~sweep_env.coverage.TiledCoverage` unites a few convex capsule
pieces into their tiles' swept regions. GEOS's overlay costs some 40 us per call
before it looks at a vertex; this kernel does the one case the step needs, a
convex polygon ``P`` into a region ``W`` given as oriented rings (shells
counter-clockwise, holes clockwise, pairwise non-crossing; see
:class:`~sweep_env.rings.RingStore`), in a few microseconds:

1. every edge of ``W`` near ``P`` is intersected with ``P``'s edges (``P`` convex:
   a point is inside when it is left of every edge);
2. the crossings are ordered along each ring and along ``P``; the union's boundary
   follows ``W`` outside ``P`` and ``P`` outside ``W``, switching at every crossing
   (both regions lie to the left of their rings, holes included);
3. rings of ``W`` that ``P``'s boundary does not cross are kept unless they lie
   inside ``P``; ``P`` itself is a new ring when it crosses nothing and lies
   outside ``W``.

Degenerate contacts are common: consecutive capsules of a straight drive share
two vertices, and the new capsule's side edges continue the old one's. They are
decided as if ``P`` were shrunk by an infinitesimal factor towards its centroid
(simulation of simplicity): a vertex of ``W`` within ``eps`` of a line of ``P``'s
lies outside ``P``, and a vertex of ``P`` within ``eps`` of a line of ``W``'s lies
on the side its centroid does. The kernel gives up (returns ``ok = False``) where
that does not decide (collinear edges that overlap, two crossings at one point of
an edge, a centroid on the line too) or the crossings do not alternate in and out
as they must. It is exact or gives up: every answer is checked, and the caller
unites with GEOS when a check fails:

- the new rings stay more than ``eps`` apart from each other and from the kept
  rings, and none touches itself (:func:`_rings_apart`; this catches the slivers
  and self-touching rings that degenerate contacts can otherwise leave);
- the area they add is measured independently: :func:`unite_convex` clips the
  region by ``P`` (:func:`sweep_env.rings.region_in_convex`), and
  :func:`sweep_env.kernels.unite_capsule`, which calls :func:`unite_convex_rings`,
  compares the gain in its tile's box with the clipped piece's.

Examples
--------
>>> import numpy as np
>>> from shapely.geometry import box
>>> from sweep_env.rings import RingStore
>>> store = RingStore(1)
>>> store.set(np.array([0]), np.array([box(0, 0, 10, 10)], dtype=object))
>>> p = np.array([[5.0, 2.0], [15.0, 2.0], [15.0, 8.0], [5.0, 8.0]])
>>> ok, xy, lens, kept, gain = unite_convex(0, p[:, 0].copy(), p[:, 1].copy(), *store.arrays(), 1e-9)
>>> bool(ok), lens.tolist(), kept.tolist(), round(gain, 9)
(True, [9], [False], 30.0)
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import kernel_cache
from .rings import _polygon_area, _region_in_convex, njit_internal, ring_parity

__all__ = ["unite_convex", "unite_convex_rings"]


@njit_internal
def _side(cx, cy, k, x, y, inv_len):
    """Least signed distance of ``(x, y)`` to the lines of the convex CCW polygon's
    edges (positive inside)."""
    best = np.inf
    for e in range(k):
        f = e + 1 if e + 1 < k else 0
        d = ((cx[f] - cx[e]) * (y - cy[e]) - (cy[f] - cy[e]) * (x - cx[e])) * inv_len[e]
        if d < best:
            best = d
    return best


@njit_internal
def _order(keys, m):
    """The indices that sort ``keys[:m]`` (insertion sort: a union has a few crossings,
    and numba's own sorts cost seconds of compilation)."""
    order = np.empty(m, np.int64)
    for a in range(m):
        j = a
        b = a
        while b > 0 and keys[order[b - 1]] > keys[j]:
            order[b] = order[b - 1]
            b -= 1
        order[b] = j
    return order


@njit_internal
def _put(out, pos, start, x, y, eps):
    """Append a vertex to the ring begun at ``start``, unless it repeats the last one."""
    if pos > start and abs(out[pos - 1, 0] - x) + abs(out[pos - 1, 1] - y) <= eps:
        return pos
    out[pos, 0] = x
    out[pos, 1] = y
    return pos + 1


@njit_internal
def _point_segment2(x, y, ax, ay, bx, by):
    """Squared distance from ``(x, y)`` to the segment ``a -> b``."""
    dx = bx - ax
    dy = by - ay
    ll = dx * dx + dy * dy
    t = 0.0 if ll == 0.0 else min(1.0, max(0.0, ((x - ax) * dx + (y - ay) * dy) / ll))
    ex = ax + t * dx - x
    ey = ay + t * dy - y
    return ex * ex + ey * ey


@njit_internal
def _segments_meet(ax, ay, bx, by, cx, cy, dx, dy, eps2):
    """Whether the segments ``a -> b`` and ``c -> d`` cross or come within ``sqrt(eps2)``."""
    o1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    o2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    o3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    o4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    if ((o1 > 0.0 and o2 < 0.0) or (o1 < 0.0 and o2 > 0.0)) and ((o3 > 0.0 and o4 < 0.0) or (o3 < 0.0 and o4 > 0.0)):
        return True
    return (_point_segment2(ax, ay, cx, cy, dx, dy) <= eps2 or _point_segment2(bx, by, cx, cy, dx, dy) <= eps2
            or _point_segment2(cx, cy, ax, ay, bx, by) <= eps2 or _point_segment2(dx, dy, ax, ay, bx, by) <= eps2)


@njit_internal
def _rings_apart(out, lens, n_new, kept, first, xy, ring_start, ring_len, ring_box, x0, y0, x1, y1, eps):
    """Whether the new rings (``out``, ``lens[:n_new]`` vertices each, closed) are simple
    and stay more than ``eps`` apart from each other and from the kept rings, within the
    box ``x0..x1, y0..y1`` (P's, grown by ``eps``; elsewhere the rings are the region's
    as it was). Edges next to each other on a ring may meet only at their shared
    vertex (no spike folding back within ``eps``)."""
    # the edges meeting the box: end points, ring and position on it, ring length
    n_edges = 0
    for q in range(n_new):
        n_edges += lens[q] - 1
    for q in range(kept.shape[0]):
        if kept[q]:
            n_edges += ring_len[first + q]
    ex0 = np.empty(n_edges)
    ey0 = np.empty(n_edges)
    ex1 = np.empty(n_edges)
    ey1 = np.empty(n_edges)
    ering = np.empty(n_edges, np.int64)
    epos = np.empty(n_edges, np.int64)
    elen = np.empty(n_edges, np.int64)
    m = 0
    start = 0
    for q in range(n_new):
        n = lens[q] - 1
        for i in range(n):
            ax, ay = out[start + i, 0], out[start + i, 1]
            bx, by = out[start + i + 1, 0], out[start + i + 1, 1]
            if max(ax, bx) < x0 or min(ax, bx) > x1 or max(ay, by) < y0 or min(ay, by) > y1:
                continue
            ex0[m], ey0[m], ex1[m], ey1[m] = ax, ay, bx, by
            ering[m], epos[m], elen[m] = q, i, n
            m += 1
        start += lens[q]
    n_new_edges = m
    for q in range(kept.shape[0]):
        if not kept[q]:
            continue
        rb = ring_box[first + q]
        if rb[0] > x1 or rb[2] < x0 or rb[1] > y1 or rb[3] < y0:
            continue
        s = ring_start[first + q]
        n = ring_len[first + q]
        for i in range(n):
            j = i + 1 if i + 1 < n else 0
            ax, ay = xy[s + i, 0], xy[s + i, 1]
            bx, by = xy[s + j, 0], xy[s + j, 1]
            if max(ax, bx) < x0 or min(ax, bx) > x1 or max(ay, by) < y0 or min(ay, by) > y1:
                continue
            ex0[m], ey0[m], ex1[m], ey1[m] = ax, ay, bx, by
            ering[m], epos[m], elen[m] = n_new + q, i, n
            m += 1
    eps2 = eps * eps
    for a in range(n_new_edges):
        ax, ay, bx, by = ex0[a], ey0[a], ex1[a], ey1[a]
        for b in range(a + 1, m):
            cx, cy, dx, dy = ex0[b], ey0[b], ex1[b], ey1[b]
            if (max(cx, dx) < min(ax, bx) - eps or min(cx, dx) > max(ax, bx) + eps
                    or max(cy, dy) < min(ay, by) - eps or min(cy, dy) > max(ay, by) + eps):
                continue
            if ering[a] == ering[b]:
                n = elen[a]
                step = (epos[b] - epos[a]) % n
                if step == 1:  # b follows a: they share a's end point
                    if (_point_segment2(dx, dy, ax, ay, bx, by) <= eps2
                            or _point_segment2(ax, ay, cx, cy, dx, dy) <= eps2):
                        return False
                    continue
                if step == n - 1:  # a follows b
                    if (_point_segment2(cx, cy, ax, ay, bx, by) <= eps2
                            or _point_segment2(bx, by, cx, cy, dx, dy) <= eps2):
                        return False
                    continue
            if _segments_meet(ax, ay, bx, by, cx, cy, dx, dy, eps2):
                return False
    return True


@njit_internal
def _polygon_frame(px, py, eps):
    """P's inverse edge lengths, bounding box ``(x0, y0, x1, y1)`` and vertex
    centroid; ``ok`` False when an edge is rounding-sized (it has no direction)."""
    k = px.shape[0]
    inv_len = np.empty(k)
    box = np.empty(4)
    box[0] = box[1] = np.inf
    box[2] = box[3] = -np.inf
    mx = 0.0
    my = 0.0
    ok = True
    for e in range(k):
        f = e + 1 if e + 1 < k else 0
        ll = math.hypot(px[f] - px[e], py[f] - py[e])
        if ll <= eps:
            ok = False
            ll = 1.0
        inv_len[e] = 1.0 / ll
        box[0] = min(box[0], px[e])
        box[1] = min(box[1], py[e])
        box[2] = max(box[2], px[e])
        box[3] = max(box[3], py[e])
        mx += px[e]
        my += py[e]
    return ok, inv_len, box, mx / k, my / k


@njit_internal
def _new_crossings(cap):
    """Room for ``cap`` crossings: the ring (its index in the tile's block), the
    ring's edge and the parameter along it, P's edge and the parameter along it, the
    point, and whether the ring enters P there."""
    return (np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap), np.empty(cap, np.int64),
            np.empty(cap), np.empty(cap), np.empty(cap), np.empty(cap, np.bool_))


@njit_internal
def _ring_crossings(q, s, n, px, py, inv_len, box, mx, my, xy, eps, side, crossings, m):
    """Add the crossings of ring ``q`` (``xy[s:s+n]``) with P's boundary from index
    ``m``. Degenerate contacts are decided as if P were shrunk towards its centroid
    ``(mx, my)`` (see the module docstring). Returns ``ok`` (False: give up), the new
    count and whether every vertex of the ring lies inside P."""
    c_ring, c_edge, c_t, c_pe, c_pu, c_x, c_y, c_enters = crossings
    k = px.shape[0]
    x0 = box[0] - eps
    y0 = box[1] - eps
    x1 = box[2] + eps
    y1 = box[3] + eps
    all_in = True
    for i in range(n):
        x, y = xy[s + i, 0], xy[s + i, 1]
        if x < x0 or x > x1 or y < y0 or y > y1:
            side[i] = -1.0  # outside P's box: outside P
        else:
            side[i] = _side(px, py, k, x, y, inv_len)
        if side[i] <= eps:
            all_in = False
    for i in range(n):
        j2 = i + 1 if i + 1 < n else 0
        if side[i] > eps and side[j2] > eps:
            continue  # inside P (convex): no crossing
        ax, ay = xy[s + i, 0], xy[s + i, 1]
        bx, by = xy[s + j2, 0], xy[s + j2, 1]
        if max(ax, bx) < x0 or min(ax, bx) > x1 or max(ay, by) < y0 or min(ay, by) > y1:
            continue
        dx = bx - ax
        dy = by - ay
        wl = math.hypot(dx, dy)
        if wl <= eps:
            return False, m, all_in
        for e in range(k):
            f = e + 1 if e + 1 < k else 0
            ex = px[f] - px[e]
            ey = py[f] - py[e]
            el = 1.0 / inv_len[e]
            # the region's end points against P's edge line (on it: outside)
            oa = ex * (ay - py[e]) - ey * (ax - px[e])
            ob = ex * (by - py[e]) - ey * (bx - px[e])
            a_in = oa > eps * el
            b_in = ob > eps * el
            if abs(oa) <= eps * el and abs(ob) <= eps * el:
                # collinear edges: overlapping (not just end to end) is beyond the
                # perturbation (it would leave rings touching along an edge)
                ua = ((ax - px[e]) * ex + (ay - py[e]) * ey) * inv_len[e]
                ub = ((bx - px[e]) * ex + (by - py[e]) * ey) * inv_len[e]
                if min(max(ua, ub), el) - max(min(ua, ub), 0.0) > eps:
                    return False, m, all_in
            if a_in == b_in:
                continue
            # P's end points against the region's edge line (on it: towards the centroid)
            oc = dx * (py[e] - ay) - dy * (px[e] - ax)
            od = dx * (py[f] - ay) - dy * (px[f] - ax)
            if abs(oc) <= eps * wl:
                oc = dx * (my - py[e]) - dy * (mx - px[e])
                if abs(oc) <= eps * wl:
                    return False, m, all_in
            if abs(od) <= eps * wl:
                od = dx * (my - py[f]) - dy * (mx - px[f])
                if abs(od) <= eps * wl:
                    return False, m, all_in
            if (oc > 0.0) == (od > 0.0):
                continue
            # They cross; where (in the limit, on the unperturbed segments)?
            den = oa - ob
            tt = 0.5 if den == 0.0 else min(1.0, max(0.0, oa / den))
            den = oc - od
            uu = 0.5 if den == 0.0 else min(1.0, max(0.0, oc / den))
            c_ring[m] = q
            c_edge[m] = i
            c_t[m] = tt
            c_pe[m] = e
            c_pu[m] = uu
            c_x[m] = ax + tt * dx
            c_y[m] = ay + tt * dy
            c_enters[m] = b_in  # from the outside of P's edge to its inside
            m += 1
    return True, m, all_in


@njit_internal
def _link_crossings(crossings, m, inv_len, first, xy, ring_start, ring_len, eps):
    """Order the crossings along each ring and along P: ``next_w[j]`` follows crossing
    ``j`` on its ring, ``next_p[j]`` on P. ``ok`` False (give up) unless consecutive
    crossings alternate in and out and are distinct."""
    c_ring, c_edge, c_t, c_pe, c_pu, _, _, c_enters = crossings
    key_w = np.empty(m)
    key_p = np.empty(m)
    for j in range(m):
        key_w[j] = c_ring[j] * 1e12 + c_edge[j] + c_t[j] * 0.5  # t in (0, 1)
        key_p[j] = c_pe[j] + c_pu[j] * 0.5
    ow = _order(key_w, m)
    op = _order(key_p, m)
    next_w = np.empty(m, np.int64)
    next_p = np.empty(m, np.int64)
    j = 0
    while j < m:  # ring by ring
        q = c_ring[ow[j]]
        j1 = j
        while j1 < m and c_ring[ow[j1]] == q:
            j1 += 1
        cnt = j1 - j
        if cnt % 2 == 1:
            return False, next_w, next_p
        s = ring_start[first + q]
        n = ring_len[first + q]
        for a in range(j, j1):
            b = a + 1 if a + 1 < j1 else j
            ja, jb = ow[a], ow[b]
            if c_enters[ja] == c_enters[jb]:
                return False, next_w, next_p
            if c_edge[ja] == c_edge[jb] and cnt > 1:
                ii = s + c_edge[ja]
                i2 = s + (c_edge[ja] + 1 if c_edge[ja] + 1 < n else 0)
                el = math.hypot(xy[i2, 0] - xy[ii, 0], xy[i2, 1] - xy[ii, 1])
                if abs(c_t[jb] - c_t[ja]) * el <= eps:
                    return False, next_w, next_p
            next_w[ja] = jb
        j = j1
    for a in range(m):
        b = a + 1 if a + 1 < m else 0
        ja, jb = op[a], op[b]
        if m > 1 and c_enters[ja] == c_enters[jb]:
            return False, next_w, next_p
        if m > 1 and c_pe[ja] == c_pe[jb] and abs(c_pu[jb] - c_pu[ja]) / inv_len[c_pe[ja]] <= eps:
            return False, next_w, next_p
        next_p[ja] = jb
    return True, next_w, next_p


@njit_internal
def _trace_union(crossings, m, next_w, next_p, px, py, first, xy, ring_start, ring_len, out, lens, eps):
    """The union's new rings: from each crossing where a ring leaves P, along the ring
    to where it enters P, then along P to where P leaves the region, and so on round.
    Returns ``ok``, the vertices written, the rings written and their area."""
    c_ring, c_edge, c_t, c_pe, c_pu, c_x, c_y, c_enters = crossings
    k = px.shape[0]
    # np.int64(0), not 0: a counter that starts as a literal 0 would have numba compile
    # every helper it is passed to twice (once for the literal type, once for int64)
    pos = np.int64(0)
    nl = 0
    area = 0.0
    seen = np.zeros(m, np.bool_)
    for j0 in range(m):
        if seen[j0] or c_enters[j0]:
            continue  # start where the ring leaves P
        start = pos
        j = j0
        steps = 0
        while True:
            seen[j] = True
            # along the ring from crossing j (leaving P) to the next one (entering P)
            pos = _put(out, pos, start, c_x[j], c_y[j], eps)
            q = c_ring[j]
            s = ring_start[first + q]
            n = ring_len[first + q]
            jn = next_w[j]
            i = c_edge[j]
            if not (c_edge[jn] == i and c_t[jn] > c_t[j]):
                while True:
                    i = i + 1 if i + 1 < n else 0
                    pos = _put(out, pos, start, xy[s + i, 0], xy[s + i, 1], eps)
                    if i == c_edge[jn]:
                        break
            seen[jn] = True
            # along P from crossing jn (the ring enters P, P leaves the region) onward
            pos = _put(out, pos, start, c_x[jn], c_y[jn], eps)
            jp = next_p[jn]
            e = c_pe[jn]
            if not (c_pe[jp] == e and c_pu[jp] > c_pu[jn]):
                while True:
                    e = e + 1 if e + 1 < k else 0
                    pos = _put(out, pos, start, px[e], py[e], eps)
                    if e == c_pe[jp]:
                        break
            j = jp
            steps += 1
            if c_enters[j] or steps > m:
                return False, pos, nl, area
            if j == j0:
                break
        # close the ring (a crossing at a vertex repeats it: drop the repeat)
        while pos - 1 > start and (abs(out[pos - 1, 0] - out[start, 0])
                                   + abs(out[pos - 1, 1] - out[start, 1])) <= eps:
            pos -= 1
        if pos - start < 3:
            pos = start  # nothing left of it
            continue
        out[pos, 0] = out[start, 0]
        out[pos, 1] = out[start, 1]
        pos += 1
        lens[nl] = pos - start
        nl += 1
        area += _polygon_area(out[start:pos - 1, 0], out[start:pos - 1, 1], pos - 1 - start)
    for j in range(m):
        if not seen[j]:
            return False, pos, nl, area
    return True, pos, nl, area


@njit_internal
def _polygon_outside(px, py, mx, my, kept, first, xy, ring_start, ring_len, ring_box):
    """Whether P, which crosses no ring, lies outside the region of the ``kept`` rings
    (those it swallows are not kept: they lie inside P)."""
    inside = False
    # a point just inside P by its first vertex (off any boundary through it)
    x = px[0] + 1e-3 * (mx - px[0])
    y = py[0] + 1e-3 * (my - py[0])
    for q in range(kept.shape[0]):
        if not kept[q]:
            continue
        rb = ring_box[first + q]
        if x < rb[0] or x > rb[2] or y < rb[1] or y > rb[3]:
            continue
        if ring_parity(x, y, xy, ring_start[first + q], ring_len[first + q]):
            inside = not inside
    return not inside


@njit(cache=True, nogil=True)
def unite_convex_rings(t, px, py, xy, ring_start, ring_len, ring_box, tile_first, tile_count, eps):
    """:func:`unite_convex` but for the area check, which is the caller's: its rings
    stay apart, and the caller checks the area they add against a measurement of its
    own (:func:`unite_convex` the whole gain; :func:`sweep_env.kernels.unite_capsule`
    the gain in its tile's box, which is all a tile's coverage counts).

    Returns ``ok``, the new rings, their vertex counts, the kept rings, the area
    gained, P's area and the area of the rings replaced (as :func:`unite_convex`).
    """
    return _unite_convex_rings(t, px, py, xy, ring_start, ring_len, ring_box, tile_first, tile_count, eps)


@njit_internal
def _unite_convex_rings(t, px, py, xy, ring_start, ring_len, ring_box, tile_first, tile_count, eps):
    """:func:`unite_convex_rings`, for compiled callers."""
    k = px.shape[0]
    first = tile_first[t]
    nr = tile_count[t]
    kept = np.ones(nr, np.bool_)
    no_rings = np.empty((0, 2))
    no_lens = np.empty(0, np.int64)
    no_kept = np.zeros(nr, np.bool_)
    ok, inv_len, box, mx, my = _polygon_frame(px, py, eps)
    if not ok:
        return False, no_rings, no_lens, no_kept, 0.0, 0.0, 0.0
    # 1. The crossings of P's boundary with the rings near P's box (only they can change).
    near = np.empty(nr, np.bool_)
    cap = np.int64(0)  # at most two crossings per edge of the region (P is convex); int64: see _trace_union
    for q in range(nr):
        rb = ring_box[first + q]
        near[q] = not (rb[0] > box[2] + eps or rb[2] < box[0] - eps or rb[1] > box[3] + eps
                       or rb[3] < box[1] - eps)
        if near[q]:
            cap += 2 * ring_len[first + q]
    crossings = _new_crossings(cap)
    side = np.empty(256)  # each vertex's least distance inside P's edge lines
    m = np.int64(0)
    traced = 0  # vertices of the rings replaced or swallowed
    area_old = 0.0
    for q in range(nr):
        if not near[q]:
            continue
        s = ring_start[first + q]
        n = ring_len[first + q]
        if side.shape[0] < n:
            side = np.empty(2 * n)
        m0 = m
        ok, m, all_in = _ring_crossings(q, s, n, px, py, inv_len, box, mx, my, xy, eps, side, crossings, m)
        if not ok:
            return False, no_rings, no_lens, no_kept, 0.0, 0.0, 0.0
        if m > m0 or all_in:
            kept[q] = False  # traced below, or swallowed by P
            area_old += _polygon_area(xy[s:s + n, 0], xy[s:s + n, 1], n)
            traced += n
    # 2. The union's new rings: traced through the crossings, or P itself.
    out = np.empty((traced + (k + 2) * (m + 1) + m + 2, 2))
    lens = np.empty(m + 1, np.int64)
    if m == 0:
        pos = nl = 0
        area_new = 0.0
        if _polygon_outside(px, py, mx, my, kept, first, xy, ring_start, ring_len, ring_box):
            for i in range(k):
                out[i, 0] = px[i]
                out[i, 1] = py[i]
            out[k, 0] = px[0]
            out[k, 1] = py[0]
            pos = k + 1
            lens[0] = k + 1
            nl = 1
            area_new = _polygon_area(px, py, k)
    else:
        ok, next_w, next_p = _link_crossings(crossings, m, inv_len, first, xy, ring_start, ring_len, eps)
        if ok:
            ok, pos, nl, area_new = _trace_union(crossings, m, next_w, next_p, px, py, first, xy, ring_start,
                                                 ring_len, out, lens, eps)
        if not ok:
            return False, no_rings, no_lens, no_kept, 0.0, 0.0, 0.0
    # 3. Exact or give up: the rings stay apart (no ring touching itself or another).
    if not _rings_apart(out, lens, nl, kept, first, xy, ring_start, ring_len, ring_box,
                        box[0] - eps, box[1] - eps, box[2] + eps, box[3] + eps, eps):
        return False, no_rings, no_lens, no_kept, 0.0, 0.0, 0.0
    return True, out[:pos].copy(), lens[:nl].copy(), kept, area_new - area_old, _polygon_area(px, py, k), area_old


@njit(cache=True, nogil=True)
def unite_convex(t, px, py, xy, ring_start, ring_len, ring_box, tile_first, tile_count, eps):
    """Rings of tile ``t``'s region united with the convex CCW polygon ``px, py`` (open).

    Returns ``ok``; the new rings (closed, one after the other) and their vertex
    counts (closing vertex included); which of the tile's rings are kept as they
    are (the region is the kept rings and the new ones); and the area gained. When
    ``ok`` is False the caller must unite otherwise: the answer is exact or there
    is none (see the module docstring): its rings stay apart
    (:func:`unite_convex_rings`), and add the area that clipping the region by P
    measures independently.
    """
    ok, out, lens, kept, gain, p_area, area_old = _unite_convex_rings(
        t, px, py, xy, ring_start, ring_len, ring_box, tile_first, tile_count, eps)
    if not ok:
        return False, out, lens, kept, 0.0
    box = np.empty(4)
    box[0] = box[1] = np.inf
    box[2] = box[3] = -np.inf
    for i in range(px.shape[0]):
        box[0] = min(box[0], px[i])
        box[1] = min(box[1], py[i])
        box[2] = max(box[2], px[i])
        box[3] = max(box[3], py[i])
    scratch = 256
    held = _region_in_convex(t, px, py, px.shape[0], box, xy, ring_start, ring_len, ring_box, tile_first,
                             tile_count, np.empty(scratch), np.empty(scratch), np.empty(scratch), np.empty(scratch))
    if abs(gain - (p_area - held)) > 1e-9 * (p_area + abs(area_old)) + eps * eps:
        return False, out[:0], lens[:0], np.zeros(kept.shape[0], np.bool_), 0.0
    return True, out, lens, kept, gain


# Serve these kernels from the prebuilt file where numba's own cache misses (sweep_env.kernel_cache).
kernel_cache.adopt(globals())
