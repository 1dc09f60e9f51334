"""Shortest paths that stay inside the free space (a visibility-graph router).

Links between tour components, moves between sweep lines and a robot's drive
from its start position must never cut through an obstacle. The router answers
"how far, and along which polyline" inside the C-space of the sweeping disc.

How it works
------------
1. Each free-space part is eroded by a small margin ``delta`` and simplified
   with a tolerance below ``delta``. The rounded (buffered) corners of the C-space
   carry many vertices; the eroded, simplified copy keeps a handful per arc and
   lies strictly inside the free space, so its vertices are safe way points.
2. Its vertices are the graph nodes: reflex ones, where a shortest path
   bends, and convex ones, which only link band points (below) to the ring.
   Candidate edges must be tangent at both ends (both ring neighbours on one side
   of the edge's line); the survivors are tested in one vectorised
   ``shapely.intersects`` call against the prepared complement. All-pairs
   distances come from a vectorised Floyd-Warshall, once per part; a path is
   read back by descending them.
3. A query point is joined on the fly to the nodes it sees (again tangent
   filtered, one vectorised test), and to the other point directly.

Every segment a path is made of was tested to lie inside the free space grown
by ``tolerance / 10`` (mitred, so it keeps its vertices; corner spikes at most
twice that), so paths never leave the free space by more than ``tolerance / 5``. Points within ``tolerance`` of the
free space are snapped onto it; points farther out raise a ValueError.

Examples
--------
>>> from shapely.geometry import Polygon
>>> free = Polygon([(0, 0), (10, 0), (10, 10), (0, 10)], holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
>>> router = FreeSpaceRouter(free)
>>> exact = 2 * math.hypot(2, 3) + 2  # around the wall, not through it
>>> bool(exact <= router.distance((2, 5), (8, 5)) < exact + 0.05)
True
>>> router.path((2, 5), (8, 5)).within(free.buffer(1e-6))
True
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon

from areas.checks import check_number

from .sightlines import NodeSightlines

__all__ = ["FreeSpaceRouter"]

#: Erosion margin before simplification, as a fraction of the free space's diagonal.
_MARGIN = 1e-3
#: Default snapping/containment tolerance, as a fraction of the diagonal.
_TOLERANCE = 1e-6
#: Query points whose visible nodes are remembered.
_CACHE_SIZE = 200_000


class FreeSpaceRouter:
    """Shortest paths inside a free space (Polygon or MultiPolygon).

    Parameters
    ----------
    free : shapely.geometry.Polygon or MultiPolygon
        Where a robot's centre may go (the C-space of the sweeping disc, e.g.
        :func:`areas.free_space`). Holes are obstacles.
    tolerance : float, optional
        Points this close outside the free space are snapped onto it, and paths
        leave it by at most ``tolerance / 5``. Default: 1e-6 of the diagonal of
        the free space's bounding box.
    _margin : float, optional
        Internal: the erosion margin (default 1e-3 of the diagonal); 0 routes
        on the free space's own vertices.

    Attributes
    ----------
    parts : list of Polygon
        The connected parts of the free space, largest first (the order of
        :func:`areas.free_parts`); :meth:`part_of` indexes them.
    nodes : ndarray, shape (V, 2)
        The graph's way points (the vertices of the reduced free space).
    tolerance : float
    size : float
        Diagonal of the free space's bounding box (the scale of the defaults).

    Notes
    -----
    Paths are shortest in the visibility graph of the reduced free space, so
    they can be longer than the true shortest paths by about the erosion margin
    (1e-3 of the diagonal) per bend.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> r = FreeSpaceRouter(box(0, 0, 10, 10).difference(box(4, 2, 6, 10)))
    >>> r.distances([(2, 8)], [(8, 8), (2, 0)]).round(1).tolist()  # exact: 14.65 and 8
    [[14.7, 8.0]]
    """

    def __init__(self, free, *, tolerance=None, _margin=None):
        parts = _check_free(free)
        minx, miny, maxx, maxy = shapely.total_bounds(np.array(parts, dtype=object))
        self.size = float(math.hypot(maxx - minx, maxy - miny)) or 1.0
        if tolerance is None:
            tol = _TOLERANCE * self.size
        else:
            tol = check_number(tolerance, "tolerance (map units)")
        self.tolerance = tol
        self.parts = parts
        # Erosion margin; a finer router per part (built on demand) serves points
        # in slits narrower than twice the margin, which the reduced polygon closes.
        self._margin = _MARGIN * self.size if _margin is None else float(_margin)
        self._finer: dict[int, FreeSpaceRouter] = {}
        self._parts_arr = np.array(parts, dtype=object)
        eps = tol / 10.0
        # Visibility is tested against a hair-grown free space so that points on
        # the boundary (snapped, or cut from it) still see along and into it.
        self._eps = eps
        self._grown = [_grow(p, eps) for p in parts]
        self._blocked = [_complement(g) for g in self._grown]
        for g in parts:
            shapely.prepare(g)

        nodes, prev, nxt, reflex, part_ids = [], [], [], [], []
        self._reduced = []
        for pi, part in enumerate(parts):
            red = _reduce(part, self._margin) if self._margin > 0 else part
            shapely.prepare(red)
            self._reduced.append(red)
            v, a, b, f = _ring_vertices(red)
            nodes.append(v)
            prev.append(a)
            nxt.append(b)
            reflex.append(f)
            part_ids.append(np.full(len(v), pi, dtype=np.int64))
        self.nodes = np.concatenate(nodes) if nodes else np.zeros((0, 2))
        self._prev = np.concatenate(prev) if prev else np.zeros((0, 2))
        self._next = np.concatenate(nxt) if nxt else np.zeros((0, 2))
        self._reflex = np.concatenate(reflex) if reflex else np.zeros(0, dtype=bool)
        self._node_part = np.concatenate(part_ids) if part_ids else np.zeros(0, np.int64)
        # Per part: global node indices, edges, adjacency and all-pairs distances.
        self._part_nodes = [np.flatnonzero(self._node_part == pi) for pi in range(len(parts))]
        self._dist = []
        self._adj = []
        self._edges = []
        for pi in range(len(parts)):
            n = len(self._part_nodes[pi])
            i, j, w = self._node_edges(pi)
            self._edges.append((self._part_nodes[pi][i], self._part_nodes[pi][j], w))
            self._adj.append(_csr_neighbours(n, i, j, w))
            self._dist.append(_all_pairs(n, i, j, w))
        self._graph = None
        self._sees_cache: dict = {}
        self._sight: dict[int, NodeSightlines] = {}  # per part, built on first use

    # ------------------------------------------------------------------ build
    def _node_edges(self, pi: int):
        """Edges (i, j, length), local indices i < j, of the visibility graph of part ``pi``."""
        idx = self._part_nodes[pi]
        n = len(idx)
        if n < 2:
            return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
        i, j = np.triu_indices(n, 1)
        p, q = self.nodes[idx[i]], self.nodes[idx[j]]
        keep = _tangent(p, self._prev[idx[i]], self._next[idx[i]], q) & _tangent(
            q, self._prev[idx[j]], self._next[idx[j]], p
        )
        i, j, p, q = i[keep], j[keep], p[keep], q[keep]
        # Node-to-node edges are tested against the reduced polygon (hair-grown so
        # that its own vertices are interior): it lies inside the free space
        # (checked in _reduce) and has fewer vertices.
        blocked = _complement(_grow(self._reduced[pi], self._eps))
        ok = _visible(blocked, p, q)
        i, j = i[ok], j[ok]
        return i, j, np.hypot(*(self.nodes[idx[i]] - self.nodes[idx[j]]).T)

    @property
    def n_edges(self) -> int:
        """Number of edges of the visibility graph among the nodes."""
        return int(sum(len(e[2]) for e in self._edges))

    @property
    def graph(self):
        """The visibility graph as a networkx Graph (nodes carry ``pos`` and ``part``)."""
        if self._graph is None:
            g = nx.Graph()
            for k, (x, y) in enumerate(self.nodes):
                g.add_node(k, pos=(float(x), float(y)), part=int(self._node_part[k]))
            for ii, jj, dd in self._edges:
                g.add_weighted_edges_from(zip(ii.tolist(), jj.tolist(), dd.tolist(), strict=True))
            self._graph = g
        return self._graph

    # ---------------------------------------------------------------- queries
    def approach(self, starts):
        """Travel from robot start positions, in the form :func:`planners.split.split_tour` takes.

        ``approach(points) -> (lengths (k, m), path)`` with ``path(i, j)`` the
        shortest path from ``starts[i]`` to ``points[j]``.
        """
        st = np.asarray(starts, dtype=float).reshape(-1, 2)

        def approach(points):
            pts = np.asarray(points, dtype=float).reshape(-1, 2)
            return self.distances(st, pts), lambda i, j: self.path(st[i], pts[j])

        return approach

    def part_of(self, points) -> np.ndarray:
        """Index of the free-space part holding each point, -1 if outside (beyond tolerance).

        Parameters
        ----------
        points : array_like, shape (m, 2) or (2,)

        Returns
        -------
        ndarray of int, shape (m,)

        Examples
        --------
        >>> from shapely.geometry import box
        >>> r = FreeSpaceRouter(box(0, 0, 1, 1).union(box(5, 0, 7, 1)))
        >>> r.part_of([(6, 0.5), (0.5, 0.5), (3, 0.5)]).tolist()
        [0, 1, -1]
        """
        pts = _as_points(points)
        return self._locate(pts)[0]

    def path(self, a, b) -> LineString:
        """Shortest path from ``a`` to ``b`` inside the free space.

        Parameters
        ----------
        a, b : (x, y)
            End points, inside the free space or within ``tolerance`` of it.

        Returns
        -------
        LineString
            From (snapped) ``a`` to (snapped) ``b``; two equal points if a == b.

        Raises
        ------
        ValueError
            If a point is outside the free space, or the two lie in different
            parts (no path exists).

        Examples
        --------
        >>> from shapely.geometry import box
        >>> r = FreeSpaceRouter(box(0, 0, 10, 10).difference(box(4, 2, 6, 10)))
        >>> line = r.path((2, 8), (8, 8))  # under the wall, bending at its two lower corners
        >>> sorted({tuple(map(round, c)) for c in line.coords})
        [(2, 8), (4, 2), (6, 2), (8, 8)]
        """
        return self._paths(np.array([_as_point(a, "a")]), np.array([_as_point(b, "b")]))[0]

    def paths(self, a, b) -> list[LineString]:
        """Shortest paths from each ``a[i]`` to ``b[i]``: ``[path(p, q) for p, q in zip(a, b)]``, the same
        lines, with the points' checks, snapping and straight-line tests done for all pairs at once.

        Examples
        --------
        >>> from shapely.geometry import box
        >>> r = FreeSpaceRouter(box(0, 0, 10, 10).difference(box(4, 2, 6, 10)))
        >>> [round(line.length, 3) for line in r.paths([(2, 8), (1, 1)], [(8, 8), (3, 1)])]
        [14.681, 2.0]
        """
        pa, pb = _as_points(a, "a"), _as_points(b, "b")
        if len(pa) != len(pb):
            raise ValueError(f"a and b must hold as many points (one path per pair), got {len(pa)} and {len(pb)}")
        return self._paths(pa, pb)

    def _paths(self, a: np.ndarray, b: np.ndarray) -> list[LineString]:
        m = len(a)
        pts, parts = self._prepare(np.vstack([a, b]))  # the points' checks are per point: as one by one
        for i in range(m):
            if parts[i] != parts[m + i]:
                raise ValueError(
                    f"no path from {tuple(pts[i])} (free-space part {parts[i]}) to {tuple(pts[m + i])} "
                    f"(part {parts[m + i]}): the parts are separated by a passage narrower than the robot"
                )
        pa, pb = pts[:m], pts[m:]
        out: list[LineString | None] = [None] * m
        same = np.array([np.array_equal(pa[i], pb[i]) for i in range(m)], dtype=bool)
        # the straight line first, as _direct tests it (nothing is shorter than a free straight line)
        d = np.hypot(pa[:, 0] - pb[:, 0], pa[:, 1] - pb[:, 1])
        ok = same | (d <= 1e-12 * self.size)
        for pi in np.unique(parts[:m]).tolist():
            test = np.flatnonzero((parts[:m] == pi) & ~ok)
            if len(test):
                ok[test] = _visible(self._blocked[pi], pa[test], pb[test])
        for i in np.flatnonzero(ok).tolist():
            out[i] = LineString([pa[i], pb[i]])
        for i in np.flatnonzero(~ok).tolist():
            out[i] = self._bent(pa[i], pb[i], int(parts[i]))
        return out

    def _bent(self, pa: np.ndarray, pb: np.ndarray, pi: int) -> LineString:
        """The shortest path from pa to pb (snapped, in part pi) when the straight line is blocked."""
        ia, da = self._sees(pa[None, :], pi)
        ib, db = self._sees(pb[None, :], pi)
        best = np.inf
        pair = None
        if len(ia[0]) and len(ib[0]):
            d = self._dist[pi]
            tot = da[0][:, None] + d[np.ix_(ia[0], ib[0])] + db[0][None, :]
            k = np.unravel_index(np.argmin(tot), tot.shape)
            if tot[k] < best:
                best = tot[k]
                pair = (ia[0][k[0]], ib[0][k[1]])
        if not np.isfinite(best):  # a point in a slit the reduced polygon closes
            finer = self._finer_router(pi)
            if finer is None:  # pragma: no cover - the raw polygon always connects a part
                raise ValueError(f"no path found from {tuple(pa)} to {tuple(pb)} in the free space")
            return finer.path(pa, pb)
        idx = self._part_nodes[pi]
        chain = _hops(self._dist[pi], self._adj[pi], *pair)
        return LineString([pa, *self.nodes[idx[chain]], pb])

    def distance(self, a, b) -> float:
        """Length of the shortest path from ``a`` to ``b``; inf if they lie in different parts.

        Examples
        --------
        >>> from shapely.geometry import box
        >>> FreeSpaceRouter(box(0, 0, 10, 10)).distance((0, 0), (3, 4))
        5.0
        """
        return float(self.distances([_as_point(a, "a")], [_as_point(b, "b")])[0, 0])

    def distances(self, sources, targets) -> np.ndarray:
        """Shortest-path lengths from every source to every target.

        Parameters
        ----------
        sources : array_like, shape (n, 2)
        targets : array_like, shape (m, 2)

        Returns
        -------
        ndarray, shape (n, m)
            inf where source and target lie in different free-space parts.

        Examples
        --------
        >>> from shapely.geometry import box
        >>> r = FreeSpaceRouter(box(0, 0, 10, 10).difference(box(4, 2, 6, 10)))
        >>> r.distances([(2, 8), (8, 8)], [(8, 8)]).round(1).tolist()
        [[14.7], [0.0]]
        """
        src = _as_points(sources, "sources")
        tgt = _as_points(targets, "targets")
        sym = src.shape == tgt.shape and np.array_equal(src, tgt)
        s, ps = self._prepare(src)
        t, pt = (s, ps) if sym else self._prepare(tgt)
        out = np.full((len(s), len(t)), np.inf)
        for pi in range(len(self.parts)):
            si = np.flatnonzero(ps == pi)
            ti = np.flatnonzero(pt == pi)
            if not len(si) or not len(ti):
                continue
            block = self._direct(s[si], t[ti], pi, symmetric=sym)
            if len(self._part_nodes[pi]):
                block = np.minimum(block, self._via_nodes(s[si], t[ti], pi, symmetric=sym))
            stuck = ~np.isfinite(block)
            if stuck.any() and (finer := self._finer_router(pi)) is not None:
                rows = np.flatnonzero(stuck.any(axis=1))
                cols = np.flatnonzero(stuck.any(axis=0))
                if len(rows) <= len(cols):
                    block[rows] = finer.distances(s[si[rows]], t[ti])
                else:
                    block[:, cols] = finer.distances(s[si], t[ti[cols]])
            out[np.ix_(si, ti)] = block
        return out

    # -------------------------------------------------------------- internals
    def _finer_router(self, pi: int):
        """Router of part ``pi`` with a 100 times finer margin, then none (None past that)."""
        if self._margin <= 0:
            return None
        if pi not in self._finer:
            m = self._margin / 100 if self._margin >= 0.5 * _MARGIN * self.size else 0.0
            self._finer[pi] = FreeSpaceRouter(self.parts[pi], tolerance=self.tolerance, _margin=m)
        return self._finer[pi]

    def _locate(self, pts: np.ndarray):
        """Part index of each point and its distance to that part (0 inside)."""
        m = len(pts)
        part = np.full(m, -1, dtype=np.int64)
        dist = np.full(m, np.inf)
        if m == 0:
            return part, dist
        geoms = shapely.points(pts)
        for pi in range(len(self.parts) - 1, -1, -1):  # parts are disjoint; order is moot
            inside = shapely.covers(self.parts[pi], geoms)
            part[inside] = pi
            dist[inside] = 0.0
        rest = np.flatnonzero(part < 0)
        if len(rest):
            d = shapely.distance(self._parts_arr[:, None], geoms[None, rest])
            k = np.argmin(d, axis=0)
            dk = d[k, np.arange(len(rest))]
            near = dk <= self.tolerance
            part[rest[near]] = k[near]
            dist[rest] = dk
        return part, dist

    def _prepare(self, pts: np.ndarray):
        """Snap points onto the free space; raise for points beyond tolerance."""
        part, dist = self._locate(pts)
        bad = np.flatnonzero(part < 0)
        if len(bad):
            shown = ", ".join(
                f"#{i} ({pts[i, 0]:g}, {pts[i, 1]:g}) is {dist[i]:.3g} away" for i in bad[:5]
            )
            more = f" and {len(bad) - 5} more" if len(bad) > 5 else ""
            raise ValueError(
                f"{len(bad)} point(s) lie outside the free space by more than the tolerance "
                f"{self.tolerance:.3g}: {shown}{more}; move them inside (the robot's centre must "
                "keep its radius from walls and obstacles) or pass a larger tolerance"
            )
        out = pts.copy()
        snap = np.flatnonzero(dist > 0)
        for i in snap:
            near = shapely.shortest_line(self.parts[part[i]], shapely.points(pts[i]))
            out[i] = shapely.get_coordinates(near)[0]
        return out, part

    def _sees(self, pts: np.ndarray, pi: int):
        """For each point: the part-local nodes it sees (and may bend at next) and the distances.

        Results are cached per point: planners ask about the same line ends and
        entry points many times.
        """
        if len(self._part_nodes[pi]) == 0 or len(pts) == 0:
            e = np.zeros(0, np.int64)
            return [e] * len(pts), [np.zeros(0)] * len(pts)
        cache = self._sees_cache
        keys = [(pi, q.tobytes()) for q in pts]
        miss = [k for k, key in enumerate(keys) if key not in cache]
        if miss:
            if len(cache) + len(miss) > _CACHE_SIZE:
                cache.clear()
            iv, dv = self._sees_uncached(pts[miss], pi)
            for k, a, b in zip(miss, iv, dv, strict=True):
                cache[keys[k]] = (a, b)
        got = [cache[key] for key in keys]
        return [g[0] for g in got], [g[1] for g in got]

    def _sees_uncached(self, pts: np.ndarray, pi: int):
        idx = self._part_nodes[pi]
        n = len(idx)
        ip, iv = np.divmod(np.arange(len(pts) * n), n)
        p = pts[ip]
        v = self.nodes[idx[iv]]
        a, b = self._prev[idx[iv]], self._next[idx[iv]]
        # A segment ending at a node is useful when it is tangent there or, for a
        # point in the thin band between the reduced polygon and the free boundary,
        # when it arrives from outside (the point is in the node's exterior wedge).
        band = ~shapely.covers(self._reduced[pi], shapely.points(pts))
        keep = _tangent(v, a, b, p) | (band[ip] & _in_wedge(v, a, b, p, self._reflex[idx[iv]]))
        ok = self._node_segments_ok(pts, ip, iv, keep, pi)
        seen = np.bincount(ip[ok], minlength=len(pts))
        lost = np.flatnonzero(seen == 0)
        if len(lost):  # rare: no filtered node is visible; try every node
            again = np.isin(ip, lost) & ~keep
            ok |= self._node_segments_ok(pts, ip, iv, again, pi)
        ip, iv = ip[ok], iv[ok]
        d = np.hypot(*(p[ok] - v[ok]).T)
        cuts = np.searchsorted(ip, np.arange(len(pts) + 1))
        return (
            [iv[cuts[k] : cuts[k + 1]] for k in range(len(pts))],
            [d[cuts[k] : cuts[k + 1]] for k in range(len(pts))],
        )

    def _node_segments_ok(self, pts, ip, iv, mask, pi) -> np.ndarray:
        """Visibility of the segments pts[ip[k]] - (part pi's node iv[k]) where mask (False elsewhere):
        :func:`_visible`'s answers, from the part's sightline table (:mod:`planners.sightlines`)."""
        ok = np.zeros(len(ip), dtype=bool)
        sel = np.flatnonzero(mask)
        if len(sel):
            v = self.nodes[self._part_nodes[pi]]
            d = np.hypot(*(pts[ip[sel]] - v[iv[sel]]).T)
            same = d <= 1e-12 * self.size
            ok[sel[same]] = True
            rest = sel[~same]
            ok[rest] = self._sightlines(pi).clear(pts, ip[rest], iv[rest])
        return ok

    def _sightlines(self, pi: int) -> NodeSightlines:
        """Part pi's table of visibility from its nodes (built on first use)."""
        if pi not in self._sight:
            self._sight[pi] = NodeSightlines(self._blocked[pi], self.nodes[self._part_nodes[pi]])
        return self._sight[pi]

    def _direct(self, s: np.ndarray, t: np.ndarray, pi: int, *, symmetric=False) -> np.ndarray:
        """Straight-line length where the segment stays inside the free space, else inf."""
        d = np.hypot(s[:, None, 0] - t[None, :, 0], s[:, None, 1] - t[None, :, 1])
        out = np.full(d.shape, np.inf)
        same = d <= 1e-12 * self.size
        out[same] = d[same]
        test = ~same
        if symmetric:  # s is t: test each pair once
            test &= np.triu(np.ones(d.shape, dtype=bool), 1)
        ii, jj = np.nonzero(test)
        if len(ii):
            ok = _visible(self._blocked[pi], s[ii], t[jj])
            out[ii[ok], jj[ok]] = d[ii[ok], jj[ok]]
        if symmetric:
            out = np.minimum(out, out.T)
        return out

    def _via_nodes(self, s: np.ndarray, t: np.ndarray, pi: int, *, symmetric=False) -> np.ndarray:
        """Shortest lengths through at least one graph node (min-plus products)."""
        dmat = self._dist[pi]
        n = dmat.shape[0]
        si, sd = self._sees(s, pi)
        ti, td = (si, sd) if symmetric else self._sees(t, pi)
        # source -> every node
        a = np.full((len(s), n), np.inf)
        for k, (iv, dv) in enumerate(zip(si, sd, strict=True)):
            if len(iv):
                a[k] = (dv[:, None] + dmat[iv]).min(axis=0)
        out = np.full((len(s), len(t)), np.inf)
        for k, (iv, dv) in enumerate(zip(ti, td, strict=True)):
            if len(iv):
                out[:, k] = (a[:, iv] + dv[None, :]).min(axis=1)
        return out


# ---------------------------------------------------------------------- helpers
def _check_free(free) -> list[Polygon]:
    if not isinstance(free, (Polygon, MultiPolygon)):
        raise TypeError(
            f"free must be a shapely Polygon or MultiPolygon (the free space, e.g. "
            f"areas.free_space(area, r)), got {type(free).__name__}"
        )
    if free.is_empty:
        raise ValueError("free space is empty: there is nowhere to route")
    if not np.isfinite(shapely.get_coordinates(free)).all():
        raise ValueError("free space has non-finite coordinates (NaN or inf)")
    if not free.is_valid:
        raise ValueError(
            f"free space is not a valid geometry ({shapely.is_valid_reason(free)}); "
            "repair it with shapely.make_valid"
        )
    if not free.area > 0:
        raise ValueError("free space has zero area: there is nowhere to route")
    parts = list(free.geoms) if isinstance(free, MultiPolygon) else [free]
    parts = [shapely.orient_polygons(p) for p in parts if p.area > 0]
    return sorted(parts, key=lambda p: -p.area)


def _inside(outer: Polygon, inner: Polygon) -> bool:
    return bool(shapely.covers(outer, inner))


def _grow(poly: Polygon, eps: float) -> Polygon:
    # Mitred so that the vertex count stays; the mitre limit bounds corner spikes.
    return shapely.buffer(poly, eps, join_style="mitre", mitre_limit=2.0)


def _complement(poly: Polygon):
    """Everything outside ``poly`` within a frame around it, prepared for fast tests."""
    minx, miny, maxx, maxy = poly.bounds
    pad = max(maxx - minx, maxy - miny, 1.0)
    frame = shapely.box(minx - pad, miny - pad, maxx + pad, maxy + pad)
    out = shapely.difference(frame, poly)
    shapely.prepare(out)
    return out


def _visible(blocked, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Segments a[i]-b[i] that stay clear of ``blocked`` (so inside its complement).

    ``intersects`` on a prepared complement is about ten times faster than
    ``covers`` on the polygon itself, and equivalent for closed segments.
    """
    if len(a) == 0:
        return np.zeros(0, dtype=bool)
    return ~shapely.intersects(blocked, shapely.linestrings(np.stack([a, b], axis=1)))


def _reduce(part: Polygon, margin: float) -> Polygon:
    """Erode by ``margin``, simplify below it: fewer vertices, still one polygon, inside ``part``.

    Obstacles closer than ``2 * margin`` may merge (gaps that narrow are no use
    to a route). Falls back to smaller margins, and to the part itself, where
    erosion would cut the part in two.
    """
    for d in (margin, margin / 10, margin / 100):
        e = shapely.buffer(part, -d, quad_segs=4, join_style="round")
        if not isinstance(e, Polygon) or e.is_empty:
            continue
        s = shapely.simplify(e, d / 2, preserve_topology=True)
        if (
            isinstance(s, Polygon)
            and s.is_valid
            and not s.is_empty
            and _inside(part, s)
        ):
            return shapely.orient_polygons(s)
        if _inside(part, e):
            return shapely.orient_polygons(e)
    return part


def _ring_vertices(poly: Polygon):
    """Vertices of a polygon oriented CCW outside / CW holes, their ring neighbours, reflex flags.

    Reflex vertices are where shortest paths bend. Convex ones never are, but a
    point in the thin band outside the reduced polygon (a narrow wedge of the
    free space, say) may see nothing else, so they are nodes too; their edges
    are only the ring's own (no other line is tangent at a convex vertex).
    """
    vs, ps, ns, fl = [], [], [], []
    for ring in (poly.exterior, *poly.interiors):
        c = np.asarray(ring.coords)[:-1]
        if len(c) < 3:
            continue
        prev = np.roll(c, 1, axis=0)
        nxt = np.roll(c, -1, axis=0)
        u = c - prev
        w = nxt - c
        cross = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
        scale = np.hypot(*u.T) * np.hypot(*w.T)
        vs.append(c)
        ps.append(prev)
        ns.append(nxt)
        fl.append(cross < -1e-12 * np.maximum(scale, 1e-300))
    if not vs:
        z = np.zeros((0, 2))
        return z, z, z, np.zeros(0, dtype=bool)
    return np.concatenate(vs), np.concatenate(ps), np.concatenate(ns), np.concatenate(fl)


def _tangent(v, prev, nxt, other) -> np.ndarray:
    """True where the line from node ``v`` to ``other`` has both ring neighbours of v on one side.

    Only such lines can be part of a shortest path that bends at v.
    """
    d = other - v
    a = prev - v
    b = nxt - v
    ca = d[:, 0] * a[:, 1] - d[:, 1] * a[:, 0]
    cb = d[:, 0] * b[:, 1] - d[:, 1] * b[:, 0]
    return ca * cb >= 0


def _in_wedge(v, prev, nxt, p, reflex) -> np.ndarray:
    """True where p lies outside the polygon's corner at v: right of both ring edges at a
    reflex vertex, right of either at a convex one."""
    e1 = v - prev
    e2 = nxt - v
    c1 = e1[:, 0] * (p[:, 1] - prev[:, 1]) - e1[:, 1] * (p[:, 0] - prev[:, 0])
    c2 = e2[:, 0] * (p[:, 1] - v[:, 1]) - e2[:, 1] * (p[:, 0] - v[:, 0])
    return np.where(reflex, (c1 < 0) & (c2 < 0), (c1 < 0) | (c2 < 0))


def _csr_neighbours(n: int, i, j, w):
    """Neighbour lists (CSR: offsets, neighbours, weights) of an undirected graph."""
    src = np.concatenate([i, j]).astype(np.int64)
    dst = np.concatenate([j, i]).astype(np.int64)
    ww = np.concatenate([w, w])
    o = np.argsort(src, kind="stable")
    offsets = np.searchsorted(src[o], np.arange(n + 1))
    return offsets, dst[o], ww[o]


def _all_pairs(n: int, i, j, w) -> np.ndarray:
    """All-pairs shortest distances of an undirected graph (inf where unreachable).

    Floyd-Warshall with one vectorised relaxation per pivot; paths are read
    back from the distances by :func:`_hops`, so no first-hop matrix is kept.
    """
    d = np.full((n, n), np.inf)
    np.fill_diagonal(d, 0.0)
    d[i, j] = w
    d[j, i] = w
    cand = np.empty_like(d)
    for k in range(n):
        np.add(d[:, k, None], d[None, k, :], out=cand)
        np.minimum(d, cand, out=d)
    return d


def _hops(d: np.ndarray, adj, i: int, j: int) -> list[int]:
    """Node chain of a shortest path from i to j, descending the distance matrix."""
    offsets, nbr, w = adj
    chain = [int(i)]
    while chain[-1] != j:
        c = chain[-1]
        lo, hi = offsets[c], offsets[c + 1]
        if lo == hi or len(chain) > d.shape[0]:  # pragma: no cover - guarded by finite distance
            raise ValueError("visibility graph is inconsistent: no hop towards the target")
        k = int(np.argmin(w[lo:hi] + d[nbr[lo:hi], j]))
        chain.append(int(nbr[lo + k]))
    return chain


def _as_point(p, name: str) -> np.ndarray:
    a = np.asarray(p, dtype=float).reshape(-1) if not hasattr(p, "geom_type") else np.asarray(
        shapely.get_coordinates(p), dtype=float
    ).reshape(-1)
    if a.shape != (2,):
        raise ValueError(f"{name} must be a point (x, y), got shape {np.shape(p)}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name} has non-finite coordinates: {tuple(a)}")
    return a


def _as_points(points, name: str = "points") -> np.ndarray:
    try:
        a = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of (x, y) pairs, shape (m, 2)") from None
    if a.ndim == 1 and a.shape == (2,):
        a = a[None, :]
    if a.ndim == 1 and a.size == 0:
        a = a.reshape(0, 2)
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{name} must have shape (m, 2), got {a.shape}")
    if not np.isfinite(a).all():
        bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
        raise ValueError(f"{name} has non-finite coordinates at rows {bad[:5].tolist()}")
    return a
