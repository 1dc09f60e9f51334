"""Exact, grid-free swept geometry of a robot team, tiled so a step costs the same all episode.

Each step each robot sweeps the *capsule* of its achieved motion: the segment from
its position before the step to its position after, buffered by the sweep radius
``r`` with ``quad_segs`` segments per quarter circle. The capsule is built here in
numpy as the Minkowski sum of the segment with a regular ``4*quad_segs``-gon whose
vertices are aligned with the direction of motion (exactly what GEOS's round-capped
segment buffer produces). Consecutive collinear capsules therefore union to the
capsule of the whole drive, whose area is ``2*r*L + A_disc`` with ``A_disc`` the
area of the polygonised disc (:func:`disc_area`).

Coverage is measured on the *coverable* region, the morphological opening
``area.buffer(-r).buffer(r)`` (all that a disc of radius ``r`` inside the area can
touch). The bounding box of the area is cut into square tiles (side about
``5*r``); each tile keeps its own small shapely geometry, and a step touches only
the tiles its capsules overlap, so the cost of a step does not grow with the
episode (larger tiles: fewer pieces per capsule, more vertices per union). Each
tile keeps ``W``: the team's swept region united with the tile's
*static* part ``tile \\ coverable`` (what can never be covered). The covered
coverable area of the tile is ``area(W) - area(static)``, so one union per capsule
piece gives both the new geometry and, by the change of area, the robot's newly
covered area. Within a step robots are processed in index order (``robot_0``
first): when two robots reach the same fresh ground in one step the lower index
is credited.

Each robot's own swept set ``S_i`` (for the overlap and resweep metrics) is the
union of its capsules; it is built lazily from the recorded capsules when a metric
asks for it, from the same capsule polygons, so it is exact in the same sense.
The per-step *overlap* of robot ``i`` is the coverable area it swept this step,
outside its own previous capsule, that was covered already (by a team mate, or by
itself earlier): sweeping covered ground again. It needs no per-robot geometry.

Examples
--------
>>> import numpy as np
>>> from shapely.geometry import box
>>> area = box(0, 0, 100, 60)
>>> cov = TiledCoverage(area, n_robots=1, radius=10.0)
>>> new, overlap = cov.add(np.array([[20.0, 30.0]]), np.array([[70.0, 30.0]]), np.zeros(1))
>>> bool(np.isclose(new[0], 2 * 10.0 * 50.0 + disc_area(10.0)))
True
>>> cov.covered(np.array([[45.0, 30.0], [45.0, 55.0]])).tolist()
[True, False]
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

__all__ = ["TiledCoverage", "capsules", "coverable_region", "disc_area"]


def disc_area(radius: float, quad_segs: int = 8) -> float:
    """Area of the disc of ``radius`` polygonised with ``quad_segs`` segments per quarter.

    Examples
    --------
    >>> round(disc_area(1.0, quad_segs=8), 6)  # a regular 32-gon
    3.121445
    """
    n = 4 * quad_segs
    return 0.5 * n * radius * radius * math.sin(2.0 * math.pi / n)


def coverable_region(area: Polygon, radius: float, quad_segs: int = 8):
    """All a disc of ``radius`` inside ``area`` can touch: ``area.buffer(-r).buffer(r)``.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> c = coverable_region(box(0, 0, 10, 10), 1.0)
    >>> bool(c.within(box(0, 0, 10, 10))) and c.area < 100.0
    True
    """
    return shapely.buffer(
        shapely.buffer(area, -radius, quad_segs=quad_segs), radius, quad_segs=quad_segs
    )


def _arc_offsets(radius: float, quad_segs: int) -> np.ndarray:
    """Unit half-circle angles of one cap: 2*quad_segs+1 points from -pi/2 to pi/2."""
    return np.linspace(-0.5 * math.pi, 0.5 * math.pi, 2 * quad_segs + 1)


def capsules(starts, ends, directions, radius: float, quad_segs: int = 8) -> np.ndarray:
    """Capsule polygons of the segments ``starts[i] -> ends[i]`` buffered by ``radius``.

    Parameters
    ----------
    starts, ends : array_like, shape (k, 2)
        Segment end points.
    directions : array_like, shape (k,)
        Orientation (radians) of the polygonised disc; it must be the direction of
        the segment when the segment has non-zero length (the caller passes the
        last direction of motion for a robot that stands still, so that its disc
        lies exactly inside its previous capsule).
    radius : float
        Buffer radius.
    quad_segs : int
        Segments per quarter circle.

    Returns
    -------
    numpy.ndarray of shapely Polygons, shape (k,)

    Examples
    --------
    >>> import numpy as np
    >>> c = capsules([[0, 0]], [[10, 0]], [0.0], 1.0)
    >>> bool(np.isclose(c[0].area, 2 * 10 + disc_area(1.0)))
    True
    """
    p0 = np.asarray(starts, dtype=float).reshape(-1, 2)
    p1 = np.asarray(ends, dtype=float).reshape(-1, 2)
    phi = np.asarray(directions, dtype=float).reshape(-1)
    arc = _arc_offsets(radius, quad_segs)
    ang = phi[:, None] + arc[None, :]
    unit = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    front = p1[:, None, :] + radius * unit
    back = p0[:, None, :] - radius * unit  # the opposite half, same vertex angles + pi
    ring = np.concatenate([front, back, front[:, :1, :]], axis=1)
    out = np.empty(len(p0), dtype=object)
    # A (near) zero-length segment would repeat vertices, which GEOS's noding
    # rejects in later unions: such a capsule is the plain disc at the end point.
    still = np.hypot(*(p1 - p0).T) <= 1e-9 * radius
    if (~still).any():
        out[~still] = shapely.polygons(ring[~still])
    if still.any():
        disc = np.concatenate([front[still], back[still][:, 1:-1], front[still][:, :1]], axis=1)
        out[still] = shapely.polygons(disc)
    return out


#: A tile's geometry is simplified (collinear vertices removed) whenever its vertex
#: count grows past ``_SIMPLIFY_GROWTH`` times the count after the last
#: simplification (and past ``_SIMPLIFY_MIN``): fewer vertices, cheaper unions.
_SIMPLIFY_MIN = 48
_SIMPLIFY_GROWTH = 1.3


class TiledCoverage:
    """Team and per-robot swept geometry of a sweeping episode, tiled for flat cost.

    Parameters
    ----------
    area : shapely.geometry.Polygon
        The work area (holes are obstacles).
    n_robots : int
        Number of robots.
    radius : float
        Sweep radius ``r``.
    quad_segs : int
        Segments per quarter circle for every buffer (default 8).
    tile_size : float, optional
        Side of the square tiles; default ``5*r``.
    coverable : shapely geometry, optional
        The coverable region if already computed (default :func:`coverable_region`).

    Examples
    --------
    >>> import numpy as np
    >>> from shapely.geometry import box
    >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=2, radius=10.0)
    >>> _ = cov.add(np.array([[30.0, 50.0], [70.0, 50.0]]),
    ...             np.array([[70.0, 50.0], [30.0, 50.0]]), np.array([0.0, math.pi]))
    >>> bool(np.isclose(cov.overlap_area(), cov.covered_area))  # both swept the same strip
    True
    """

    #: Test pieces against already-swept ground before uniting them (pays off once
    #: much is swept); a class switch so benchmarks can compare.
    skip_covered = True

    def __init__(
        self,
        area: Polygon,
        n_robots: int,
        radius: float,
        *,
        quad_segs: int = 8,
        tile_size: float | None = None,
        coverable=None,
    ):
        if not isinstance(area, Polygon) or area.is_empty:
            raise TypeError("area must be a non-empty shapely Polygon (holes are obstacles)")
        if int(n_robots) != n_robots or n_robots < 1:
            raise ValueError(f"n_robots must be a positive integer, got {n_robots!r}")
        if not (math.isfinite(radius) and radius > 0):
            raise ValueError(f"radius must be a positive finite number, got {radius!r}")
        self.radius = float(radius)
        self.quad_segs = int(quad_segs)
        self.n_robots = int(n_robots)
        self.area = area
        self.coverable = (
            coverable_region(area, self.radius, self.quad_segs) if coverable is None else coverable
        )
        self.coverable_area = float(self.coverable.area)
        if not self.coverable_area > 0:
            raise ValueError(
                f"nothing of the area is coverable with sweep radius {radius}: every passage "
                "is narrower than 2*radius; use a smaller sweep_radius or a larger area"
            )
        size = 5.0 * self.radius if tile_size is None else float(tile_size)
        if not (math.isfinite(size) and size > 0):
            raise ValueError(f"tile_size must be a positive finite number, got {tile_size!r}")
        x0, y0, x1, y1 = area.bounds
        self.nx = max(1, math.ceil((x1 - x0) / size))
        self.ny = max(1, math.ceil((y1 - y0) / size))
        # Stretch the tiles so the grid exactly spans the bounds.
        self.origin = np.array([x0, y0])
        self.tile = np.array([(x1 - x0) / self.nx, (y1 - y0) / self.ny])
        ix, iy = np.meshgrid(np.arange(self.nx), np.arange(self.ny), indexing="ij")
        lo = self.origin + np.stack([ix.ravel(), iy.ravel()], axis=1) * self.tile
        hi = lo + self.tile
        # Close the last row/column exactly on the bounds (no float gap at the edge).
        hi[ix.ravel() == self.nx - 1, 0] = x1
        hi[iy.ravel() == self.ny - 1, 1] = y1
        self._lo, self._hi = lo, hi
        self._grid_hi = np.array([x1, y1])
        rects = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
        static = shapely.difference(rects, self.coverable)
        self._static_area = shapely.area(static)
        self._rect_area = shapely.area(rects)
        # A tile with no coverable part never changes: skip it in every update.
        self._live = (self._rect_area - self._static_area) > 1e-12 * self._rect_area
        # Tiles wholly coverable: nothing to clip against the coverable region there.
        self._full = self._static_area <= 1e-12 * self._rect_area
        self._static = static
        # Vertices closer than this to the line through their neighbours are dropped
        # (collinear points left on tile borders and along straight drives).
        self._tol = 1e-9 * self.radius
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget everything swept (start of an episode)."""
        n = self.nx * self.ny
        self._W = self._static.copy()
        self._W_area = self._static_area.copy()
        self._prepared = np.zeros(n, dtype=bool)
        self._limit_W = np.full(n, _SIMPLIFY_MIN)
        self._prev_cap = np.full(self.n_robots, None, dtype=object)
        # Record of every sweeping capsule: robot, start xy, end xy, direction.
        self._log: list[np.ndarray] = []
        self._folded = 0  # log entries already united into the per-robot sets
        self._robot_sets = np.full(self.n_robots, None, dtype=object)
        self._robot_cache = None
        self.covered_area = 0.0

    @property
    def coverage(self) -> float:
        """Covered fraction of the coverable area, in [0, 1]."""
        return self.covered_area / self.coverable_area

    @property
    def n_tiles(self) -> int:
        """Number of tiles of the grid."""
        return self.nx * self.ny

    def _tile_ranges(self, lo: np.ndarray, hi: np.ndarray):
        """Index ranges [i0, i1] x [j0, j1] of tiles overlapping boxes lo..hi, shape (k, 2)."""
        a = np.floor((lo - self.origin) / self.tile).astype(int)
        b = np.floor((hi - self.origin) / self.tile).astype(int)
        n = np.array([self.nx, self.ny])
        # A box inside one tile needs no clipping; one reaching past the grid does.
        single = np.all((a == b) & (a >= 0) & (b < n), axis=1)
        return np.clip(a, 0, n - 1), np.clip(b, 0, n - 1), single

    def add(self, starts, ends, directions, *, with_overlap: bool = True):
        """Sweep one step: robot ``i`` moved from ``starts[i]`` to ``ends[i]``.

        Parameters
        ----------
        starts, ends : numpy.ndarray, shape (n_robots, 2)
            Positions before and after the step.
        directions : numpy.ndarray, shape (n_robots,)
            Disc orientation per robot (see :func:`capsules`).
        with_overlap : bool
            Compute ``new_overlap`` (two more polygon operations per robot);
            ``False`` returns zeros there.

        Returns
        -------
        new_area : numpy.ndarray, shape (n_robots,)
            Coverable area each robot added to the team's coverage (lower index first).
        new_overlap : numpy.ndarray, shape (n_robots,)
            Coverable area each robot swept this step, outside its own previous
            capsule, that was covered already (sweeping covered ground again).

        Examples
        --------
        >>> import numpy as np
        >>> from shapely.geometry import box
        >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
        >>> new, _ = cov.add(np.array([[50.0, 50.0]]), np.array([[50.0, 50.0]]), np.zeros(1))
        >>> bool(np.isclose(new[0], disc_area(10.0)))
        True
        """
        starts = np.asarray(starts, dtype=float)
        ends = np.asarray(ends, dtype=float)
        directions = np.asarray(directions, dtype=float)
        k = self.n_robots
        new_area = np.zeros(k)
        new_overlap = np.zeros(k)
        # A robot that stands still sweeps its disc, which lies inside its previous
        # capsule (same orientation): nothing changes, so skip it.
        first = shapely.is_missing(self._prev_cap)
        still = np.all(starts == ends, axis=1) & ~first
        todo = np.flatnonzero(~still)
        if todo.size == 0:
            return new_area, new_overlap
        caps = capsules(starts[todo], ends[todo], directions[todo], self.radius, self.quad_segs)
        self._log.append(np.column_stack([todo, starts[todo], ends[todo], directions[todo]]))
        self._robot_cache = None
        if with_overlap:
            # What each capsule adds beyond the robot's previous one (all of it at first).
            fresh = caps.copy()
            had = ~first[todo]
            if had.any():
                fresh[had] = shapely.difference(caps[had], self._prev_cap[todo][had])
        self._prev_cap[todo] = caps
        r = self.radius
        lo = np.minimum(starts[todo], ends[todo]) - r
        hi = np.maximum(starts[todo], ends[todo]) + r
        a, b, single_tile = self._tile_ranges(lo, hi)
        # Every (capsule, tile) pair, capsules in robot order.
        pair_cap, pair_tile = [], []
        ny = self.ny
        for n in range(len(todo)):
            ti = np.arange(a[n, 0], b[n, 0] + 1)
            tj = np.arange(a[n, 1], b[n, 1] + 1)
            tiles = (ti[:, None] * ny + tj[None, :]).ravel()
            pair_cap.append(np.full(len(tiles), n))
            pair_tile.append(tiles)
        pc = np.concatenate(pair_cap)
        pt = np.concatenate(pair_tile)
        keep = self._live[pt]
        pc, pt = pc[keep], pt[keep]
        # Only coverable ground counts for the overlap: clip where a capsule reaches
        # ground that is not coverable (outside the grid, or a tile not wholly coverable).
        inside = np.all(lo >= self.origin, axis=1) & np.all(hi <= self._grid_hi, axis=1)
        all_full = inside & np.logical_and.reduceat(
            np.concatenate([self._full[t] & self._live[t] for t in pair_tile]),
            np.cumsum([0] + [len(t) for t in pair_tile[:-1]]),
        )
        if pc.size:
            tlo, thi = self._lo[pt], self._hi[pt]
            pieces = caps[pc].copy()
            cut = ~single_tile[pc]
            for j in np.flatnonzero(cut):  # clip_by_rect takes one rectangle per call
                pieces[j] = shapely.clip_by_rect(
                    caps[pc[j]], tlo[j, 0], tlo[j, 1], thi[j, 0], thi[j, 1]
                )
            ok = ~shapely.is_empty(pieces)
            pc, pt, pieces = pc[ok], pt[ok], pieces[ok]
            gain = self._apply(pt, pieces)
            np.add.at(new_area, todo[pc], gain)
        if with_overlap:
            for n, i in enumerate(todo):
                f = fresh[n]
                f_area = shapely.area(f) if all_full[n] else shapely.area(
                    shapely.intersection(f, self.coverable)
                )
                new_overlap[i] = max(0.0, f_area - new_area[i])
        self.covered_area = float(np.sum(self._W_area - self._static_area))
        return new_area, new_overlap

    def _apply(self, tiles: np.ndarray, pieces: np.ndarray) -> np.ndarray:
        """Unite ``pieces[j]`` into tile ``tiles[j]`` in order; return each one's area gain.

        A tile hit several times is updated in rounds (its first piece in the first
        round, ...), so each round is one vectorised union over distinct tiles and
        the result equals processing the pairs one by one.
        """
        gain = np.zeros(len(tiles))
        if not len(tiles):
            return gain
        order = np.argsort(tiles, kind="stable")
        st = tiles[order]
        first = np.concatenate([[0], np.flatnonzero(np.diff(st)) + 1])
        rank = np.empty(len(tiles), dtype=int)
        rank[order] = np.arange(len(tiles)) - np.repeat(first, np.diff(np.append(first, len(st))))
        W, W_area = self._W, self._W_area
        for rnd in range(int(rank.max()) + 1):
            sel = np.flatnonzero(rank == rnd)
            t = tiles[sel]
            p = pieces[sel]
            # Ground already swept (common late in an episode) needs no union; tiles
            # near robots are prepared for the observation patch anyway.
            prepared = np.flatnonzero(self._prepared[t]) if self.skip_covered else ()
            if len(prepared):
                # Cheap filter first: a piece with a corner outside W is not covered.
                # Only pieces with every corner inside get the exact ``covers`` test.
                xy, which = shapely.get_coordinates(p[prepared], return_index=True)
                inside = shapely.intersects_xy(W[t[prepared]][which], xy[:, 0], xy[:, 1])
                starts = np.flatnonzero(np.diff(which, prepend=-1))
                maybe = prepared[np.logical_and.reduceat(inside, starts)]
                if maybe.size:
                    done = np.zeros(len(t), dtype=bool)
                    done[maybe] = shapely.covers(W[t[maybe]], p[maybe])
                    sel, t, p = sel[~done], t[~done], p[~done]
                    if not len(t):
                        continue
            try:
                w = shapely.union(W[t], p)
            except shapely.errors.GEOSException:
                # Robustness fallback for near-degenerate noding: repair and retry.
                w = shapely.union(shapely.make_valid(W[t]), shapely.make_valid(p))
            n = shapely.get_num_coordinates(w)
            big = n > self._limit_W[t]
            if big.any():
                s = shapely.simplify(w[big], self._tol, preserve_topology=False)
                bad = ~shapely.is_valid(s)
                if bad.any():
                    s[bad] = shapely.make_valid(s[bad])
                w[big] = s
                self._limit_W[t[big]] = np.maximum(
                    _SIMPLIFY_MIN, (_SIMPLIFY_GROWTH * shapely.get_num_coordinates(s)).astype(int)
                )
            wa = shapely.area(w)
            gain[sel] = wa - W_area[t]
            W[t] = w
            W_area[t] = wa
            self._prepared[t] = False
        return gain

    # ---------------------------------------------------------------- queries
    def _tile_of(self, xy: np.ndarray) -> np.ndarray:
        ij = np.floor((xy - self.origin) / self.tile).astype(int)
        inside = (ij[:, 0] >= 0) & (ij[:, 0] < self.nx) & (ij[:, 1] >= 0) & (ij[:, 1] < self.ny)
        return np.where(inside, ij[:, 0] * self.ny + ij[:, 1], -1)

    def done(self, xy) -> np.ndarray:
        """Points already swept by the team *or* never coverable (``True``), shape (n,).

        Points outside the area's bounding box count as done.
        """
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        t = self._tile_of(xy)
        out = np.ones(len(xy), dtype=bool)
        ok = t >= 0
        tt = t[ok]
        if tt.size:
            stale = ~self._prepared
            if stale.any():
                touched = np.zeros(self.n_tiles, dtype=bool)
                touched[tt] = True
                todo = np.flatnonzero(touched & stale)
                if todo.size:
                    shapely.prepare(self._W[todo])
                    self._prepared[todo] = True
            out[ok] = shapely.intersects_xy(self._W[tt], xy[ok, 0], xy[ok, 1])
        return out

    def covered(self, xy) -> np.ndarray:
        """Points of the coverable region swept by the team (``True``), shape (n,).

        Examples
        --------
        >>> import numpy as np
        >>> from shapely.geometry import box
        >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
        >>> cov.covered(np.array([[50.0, 50.0]])).tolist()
        [False]
        """
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        cov = shapely.intersects_xy(self.coverable, xy[:, 0], xy[:, 1])
        return self.done(xy) & cov

    def swept_geometry(self):
        """The team's swept coverable region as one shapely geometry (for plots and checks)."""
        parts = shapely.difference(self._W[self._live], self._static[self._live])
        return shapely.union_all(parts)

    def _robot_geometries(self) -> np.ndarray:
        """Each robot's swept set: the union of its capsules (unclipped), updated lazily."""
        if self._folded < len(self._log):
            rows = np.concatenate(self._log[self._folded:], axis=0)
            caps = capsules(rows[:, 1:3], rows[:, 3:5], rows[:, 5], self.radius, self.quad_segs)
            who = rows[:, 0].astype(int)
            for i in np.unique(who):
                parts = list(caps[who == i])
                if self._robot_sets[i] is not None:
                    parts.append(self._robot_sets[i])
                self._robot_sets[i] = shapely.union_all(parts)
            self._folded = len(self._log)
        return self._robot_sets

    def _robot_coverable(self) -> list:
        if self._robot_cache is None:
            sets = self._robot_geometries()
            self._robot_cache = [
                Polygon() if g is None else shapely.intersection(g, self.coverable) for g in sets
            ]
        return self._robot_cache

    def robot_swept_areas(self) -> np.ndarray:
        """Coverable area swept by each robot, shape (n_robots,)."""
        return np.array([g.area for g in self._robot_coverable()])

    def robot_swept_areas_unclipped(self) -> np.ndarray:
        """Area of each robot's swept set (its capsules' union, walls ignored), shape (n_robots,)."""
        return np.array([0.0 if g is None else g.area for g in self._robot_geometries()])

    def overlap_area(self) -> float:
        """Coverable area swept by two robots or more."""
        if self.n_robots < 2:
            return 0.0
        sets = self._robot_coverable()
        union = sets[0]
        multi = []
        for s in sets[1:]:
            multi.append(shapely.intersection(s, union))
            union = shapely.union(union, s)
        return float(shapely.union_all(multi).area)
