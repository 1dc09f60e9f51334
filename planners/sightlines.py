"""Exact visibility tests of many segments from fixed way points, with few GEOS calls.

:class:`planners.visibility.FreeSpaceRouter` asks, for each query point, which of its graph nodes
the point sees: thousands of segments ``p -> v`` per re-plan, each a ``shapely.intersects`` of a new
LineString with the prepared obstacles (about 2 us, a third of it building the LineString). The
nodes are fixed, so a table built once per router answers most of them with array arithmetic:

- a segment from a node v that meets the obstacles first crosses their boundary at an edge whose
  free side faces v; so for each node only those edges are kept, each in every one of ``SECTORS``
  angular sectors round v that its angular span meets (plus a slop), and in each sector only the
  edges no farther than the far end of the nearest edge spanning the whole sector (a segment that
  reaches past it crosses it);
- each candidate pair (segment, edge) is decided by the signs of orientation determinants, each
  taken only where it exceeds a forward error bound (ten times the rounding of its terms);
- a segment is *blocked* when some edge certainly crosses it, *clear* when every candidate edge is
  certainly apart from it and its end ``p`` lies outside the obstacles (a segment that meets no edge
  of a closed set and has one end outside it lies wholly outside it); the rest (a sign within its
  error bound: a touch, a collinear run, or ``p`` not outside) go to GEOS.

So the answer is always GEOS's own (``not intersects(blocked, segment)``), exactly: the table only
skips the segments whose answer the exact signs already give.

Examples
--------
>>> import numpy as np
>>> from shapely.geometry import box
>>> blocked = box(-10, -10, 20, 20).difference(box(0, 0, 10, 10)).union(box(4, 2, 6, 8))  # walls, one obstacle
>>> table = NodeSightlines(blocked, np.array([[3.9, 1.9], [6.1, 8.1]]))
>>> table.clear(np.array([[1.0, 5.0], [9.0, 5.0]]), np.array([0, 1]), np.array([0, 0])).tolist()  # a wall hides
[True, False]
"""

from __future__ import annotations

import numpy as np
import shapely

__all__ = ["SECTORS", "NodeSightlines"]

#: Angular sectors round each node.
SECTORS = 64
#: A determinant's sign counts only beyond this times the magnitude of its terms (the rounding of the
#: differences and products is below 1e-15 of it).
_ERR = 1e-14
#: Angular slop (radians) added to each edge's span: arctan2's rounding is below 1e-15.
_SLOP = 1e-9
#: Candidate pairs per block of :meth:`NodeSightlines.clear` (its temporaries stay in the cache).
_BLOCK = 1 << 15


class NodeSightlines:
    """Which segments from fixed nodes stay clear of a closed set of obstacles, decided exactly.

    Parameters
    ----------
    blocked : shapely.geometry.Polygon or MultiPolygon
        The obstacles, closed (touching their boundary is meeting them): for the router, the complement
        of its hair-grown free space within a frame. It is prepared here.
    nodes : ndarray, shape (n, 2)
        The fixed ends of the segments, outside ``blocked``.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> t = NodeSightlines(box(-4, -4, 8, 8).difference(box(0, 0, 4, 4)), np.array([[1.0, 1.0]]))
    >>> t.clear(np.array([[3.0, 3.0], [5.0, 5.0], [4.0, 1.0]]), np.arange(3), np.zeros(3, int)).tolist()
    [True, False, False]
    """

    def __init__(self, blocked, nodes: np.ndarray):
        self.blocked = blocked
        shapely.prepare(blocked)
        self.nodes = np.asarray(nodes, dtype=float).reshape(-1, 2)
        # rings oriented so that the obstacles lie left of every edge (the free side on the right)
        rings = shapely.get_rings(shapely.get_parts(shapely.orient_polygons(blocked)))
        coords = [shapely.get_coordinates(r) for r in rings]
        a = np.concatenate([c[:-1] for c in coords])
        b = np.concatenate([c[1:] for c in coords])
        n = len(self.nodes)
        v = self.nodes
        # orient(a, b, v) < 0: v on the free side; kept where certainly so, or uncertain (every segment
        # that meets such an edge goes to GEOS)
        avx, avy = a[None, :, 0] - v[:, None, 0], a[None, :, 1] - v[:, None, 1]
        abx, aby = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
        o4 = aby * avx - abx * avy  # cross(b - a, v - a)
        b4 = _ERR * (np.abs(abx) + np.abs(aby)) * (np.abs(avx) + np.abs(avy))
        node, edge = np.nonzero(o4 < b4)
        avx, avy, o4, b4 = avx[node, edge], avy[node, edge], o4[node, edge], b4[node, edge]
        abx, aby = abx[edge], aby[edge]
        bvx, bvy = b[edge, 0] - v[node, 0], b[edge, 1] - v[node, 1]
        # angular span of the edge seen from the node: [start, start + width], width in [0, pi)
        ta, tb = np.arctan2(avy, avx), np.arctan2(bvy, bvx)
        w = np.mod(tb - ta + np.pi, 2 * np.pi) - np.pi
        start = np.where(w >= 0, ta, tb)
        width = np.abs(w)
        step = 2 * np.pi / SECTORS
        s0 = np.floor((start - _SLOP + np.pi) / step).astype(np.int64)
        s1 = np.floor((start + width + _SLOP + np.pi) / step).astype(np.int64)
        count = np.where(width > np.pi - 1e-6, SECTORS, np.minimum(s1 - s0 + 1, SECTORS))
        k = np.repeat(np.arange(len(node)), count)
        offs = np.arange(len(k)) - np.repeat(np.cumsum(count) - count, count)
        unwrapped = np.repeat(s0, count) + offs  # the sector's index counted on from the span's first
        sector = np.mod(unwrapped, SECTORS)
        # the nearest far end of an edge spanning a whole sector hides what lies beyond it there
        spans = ((unwrapped * step - np.pi >= start[k] + _SLOP) & ((unwrapped + 1) * step - np.pi
                                                                   <= start[k] + width[k] - _SLOP)
                 & (count[k] < SECTORS) & (o4[k] < -b4[k]))
        ll = abx * abx + aby * aby
        t = np.clip(-(avx * abx + avy * aby) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
        near = np.hypot(avx + t * abx, avy + t * aby) * (1 - 1e-9)
        far = np.maximum(np.hypot(avx, avy), np.hypot(bvx, bvy))
        cell = node[k] * SECTORS + sector
        cutoff = np.full(n * SECTORS, np.inf)
        np.minimum.at(cutoff, cell[spans], far[k[spans]])
        keep = near[k] <= cutoff[cell] * (1 + 1e-9)
        cell, k = cell[keep], k[keep]
        order = np.argsort(cell, kind="stable")
        cell, k = cell[order], k[order]
        # per entry: a - v, b - v, b - a, orient(a, b, v) and the bounds' factors; sure: o4 certainly < 0
        base = np.empty((len(node), 10))
        for col, x in enumerate((avx, avy, bvx, bvy, abx, aby, o4)):
            base[:, col] = x
        base[:, 7] = np.abs(avx) + np.abs(avy)
        base[:, 8] = np.abs(bvx) + np.abs(bvy)
        base[:, 9] = np.abs(abx) + np.abs(aby)
        self._table = base[k]
        self._sure = o4[k] < -b4[k]
        # the front-facing argument needs the node outside the obstacles: segments from any other go to GEOS
        self._free_node = ~shapely.intersects(blocked, shapely.points(v)) if n else np.zeros(0, bool)
        self._starts = np.searchsorted(cell, np.arange(n * SECTORS + 1))

    def clear(self, points: np.ndarray, ip: np.ndarray, iv: np.ndarray) -> np.ndarray:
        """For each k: does the closed segment ``points[ip[k]] -> nodes[iv[k]]`` stay clear of the
        obstacles (``not shapely.intersects(blocked, segment)``)? The same answer as GEOS's, always.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        ip = np.asarray(ip, dtype=np.int64).reshape(-1)
        iv = np.asarray(iv, dtype=np.int64).reshape(-1)
        m = len(ip)
        if m == 0:
            return np.zeros(0, bool)
        ex = pts[ip, 0] - self.nodes[iv, 0]  # p - v
        ey = pts[ip, 1] - self.nodes[iv, 1]
        theta = np.arctan2(ey, ex)
        sector = np.minimum(np.floor((theta + np.pi) / (2 * np.pi / SECTORS)).astype(np.int64), SECTORS - 1)
        cell = iv * SECTORS + sector
        lo = self._starts[cell]
        cnt = self._starts[cell + 1] - lo
        se = np.abs(ex) + np.abs(ey)
        blocked = np.zeros(m, bool)
        unsure = np.zeros(m, bool)
        ends = np.cumsum(cnt)
        first = 0
        while first < m:  # blocks of about _BLOCK pairs
            last = max(int(np.searchsorted(ends, ends[first] - cnt[first] + _BLOCK, side="right")), first + 1)
            c = cnt[first:last]
            seg = np.repeat(np.arange(first, last), c)
            entry = np.repeat(lo[first:last], c) + (np.arange(len(seg)) - np.repeat(np.cumsum(c) - c, c))
            row = self._table[entry]
            x, y, s = ex[seg], ey[seg], se[seg]
            sa = x * row[:, 1] - y * row[:, 0]  # cross(p - v, a - v): the side of a; b's likewise
            sb = x * row[:, 3] - y * row[:, 2]
            c3 = row[:, 6] + (row[:, 4] * y - row[:, 5] * x)  # orient(a, b, p)
            ua = np.abs(sa) <= _ERR * s * row[:, 7]
            ub = np.abs(sb) <= _ERR * s * row[:, 8]
            b3 = _ERR * row[:, 9] * (row[:, 7] + s)
            sure = self._sure[entry]
            opposite = ~ua & ~ub & ((sa < 0) != (sb < 0))
            crosses = sure & opposite & (c3 > b3)
            apart = sure & ((~ua & ~ub & ~opposite) | (c3 < -b3))
            blocked |= np.bincount(seg[crosses], minlength=m) > 0
            unsure |= np.bincount(seg[~crosses & ~apart], minlength=m) > 0
            first = last
        outside = ~shapely.intersects(self.blocked, shapely.points(pts))[ip] & self._free_node[iv]
        out = ~blocked & ~unsure & outside
        ask = np.flatnonzero(~blocked & (unsure | ~outside))
        if len(ask):  # the undecided: GEOS's own test
            out[ask] = ~shapely.intersects(self.blocked, shapely.linestrings(
                np.stack([pts[ip[ask]], self.nodes[iv[ask]]], axis=1)))
        return out
