"""Tiles' swept geometry as flat ring arrays, and the compiled exact queries on them.

:class:`~sweep_env.coverage.TiledCoverage` unites each capsule piece into its
tile's shapely geometry with GEOS (the one operation that builds geometry), but a
step asks many more questions than it makes unions: does this piece add anything,
is this cell wholly swept, is this sample point swept. Asked of shapely, each
question costs a GEOS call of tens of microseconds (and a ``prepare`` after every
change). :class:`RingStore` keeps a copy of every tile's geometry as its rings'
vertices in one array, refreshed after each union, and the compiled kernels here
answer those questions from it:

- :func:`region_in_convex`: the area of a tile's region inside a convex polygon,
  by Sutherland-Hodgman clipping of every ring against it (the signed area of a
  clipped ring is the area of the ring's region inside the polygon, for shells and
  holes alike, degenerate contacts included);
- :func:`boxes_inside`: whether cells lie wholly inside the geometry (no boundary
  edge meets the closed box, and its centre is inside);
- :func:`points_inside`: point membership by crossing parity over the rings.

Rings are stored open (the closing vertex dropped), one block per tile; a tile
changed by a union gets a new block at the end, and the store is compacted when
full, so memory stays bounded.

The small exact helpers that :mod:`sweep_env.kernels` and :mod:`sweep_env.clipper`
share (:func:`polygon_area`, :func:`clip_to_box`, :func:`segment_meets_box`,
:func:`ring_parity`, :func:`region_parity`, :func:`box_inside`) live here. Those
compiled with :data:`njit_internal` are called from compiled code only: they get
no Python wrapper, which saves first-run compilation of every kernel.

Examples
--------
>>> import numpy as np
>>> from shapely.geometry import box
>>> store = RingStore(2)
>>> store.set(np.array([0, 1]), np.array([box(0, 0, 10, 10).difference(box(4, 4, 6, 6)),
...                                       box(10, 0, 20, 10)], dtype=object))
>>> inside = points_inside(np.array([[1.0, 1.0], [5.0, 5.0], [15.0, 5.0]]), np.array([0, 0, 1]),
...                        *store.arrays())
>>> inside.tolist()
[True, False, True]
"""

from __future__ import annotations

import numpy as np
import shapely
from numba import njit

from . import kernel_cache

__all__ = [
    "RingStore", "box_inside", "boxes_inside", "clip_to_box", "njit_internal", "points_inside", "polygon_area",
    "region_in_box", "region_in_convex", "region_parity", "replace_block", "ring_in_box", "ring_parity",
    "segment_meets_box",
]


#: Compile a helper that only other compiled code calls: no Python or C-callable
#: wrapper is generated for it (there is nothing to call it from Python with), which
#: saves compilation time on the first run of every kernel that uses it. A kernel
#: called from Python calls only such helpers, never another kernel called from
#: Python (a public kernel that others need is a thin shell over its helper), so that
#: what a step uses compiles once, and the shells only if they are called. Calling a
#: helper from Python raises.
njit_internal = njit(cache=True, nogil=True, no_cpython_wrapper=True, no_cfunc_wrapper=True)


class RingStore:
    """Every tile's geometry as open rings in flat arrays (see the module docstring).

    Parameters
    ----------
    n_tiles : int
        Number of tiles.
    capacity : int
        Initial vertex capacity (grows, and is compacted, as needed).
    """

    def __init__(self, n_tiles: int, capacity: int = 1 << 16):
        self.n_tiles = int(n_tiles)
        self.xy = np.empty((capacity, 2))
        self.n_xy = 0
        self.ring_start = np.empty(capacity // 8, dtype=np.int64)
        self.ring_len = np.empty(capacity // 8, dtype=np.int64)
        self.ring_box = np.empty((capacity // 8, 4))
        self.n_rings = 0
        self.tile_first = np.zeros(self.n_tiles, dtype=np.int64)  # first ring of a tile
        self.tile_count = np.zeros(self.n_tiles, dtype=np.int64)  # its number of rings
        #: Repairs :meth:`geometry` made (they may change a result): ``rings_made_valid``
        #: (rings touching along an edge mended by make_valid), ``hole_without_shell_dropped``.
        self.repairs: dict[str, int] = {}

    def _count(self, name: str) -> None:
        self.repairs[name] = self.repairs.get(name, 0) + 1

    def _valid(self, g):
        if shapely.is_valid(g):
            return g
        self._count("rings_made_valid")
        return shapely.make_valid(g, method="structure")

    def arrays(self):
        """The arrays the kernels read: vertices, ring starts, lengths, boxes, tile blocks."""
        return self.xy, self.ring_start, self.ring_len, self.ring_box, self.tile_first, self.tile_count

    def copy_from(self, other: RingStore) -> None:
        """Become a copy of ``other`` (the same tiles)."""
        self.xy = other.xy.copy()
        self.n_xy = other.n_xy
        self.ring_start = other.ring_start.copy()
        self.ring_len = other.ring_len.copy()
        self.ring_box = other.ring_box.copy()
        self.n_rings = other.n_rings
        self.tile_first = other.tile_first.copy()
        self.tile_count = other.tile_count.copy()

    def set(self, tiles: np.ndarray, geoms: np.ndarray) -> None:
        """Store ``geoms[j]`` (polygonal; other parts ignored) as tile ``tiles[j]``'s rings
        (the tiles distinct)."""
        tiles = np.asarray(tiles, dtype=np.int64)
        # Shells counter-clockwise, holes clockwise: signed areas then add up.
        geoms = shapely.orient_polygons(geoms)
        kind = shapely.get_type_id(geoms)
        if not np.all((kind == 3) | (kind == 6)):  # keep only the polygonal parts
            parts, owner = shapely.get_parts(geoms, return_index=True)
            kind = shapely.get_type_id(parts)
            while np.any(kind >= 4):  # collections (make_valid nests them): flatten
                multi = kind >= 4
                sub, sub_owner = shapely.get_parts(parts[multi], return_index=True)
                parts = np.concatenate([parts[~multi], sub])
                owner = np.concatenate([owner[~multi], owner[multi][sub_owner]])
                kind = shapely.get_type_id(parts)
            poly = kind == 3
            order = np.argsort(owner[poly], kind="stable")
            geoms = shapely.multipolygons(parts[poly][order], indices=owner[poly][order],
                                          out=np.empty(len(geoms), dtype=object))
            geoms[shapely.is_missing(geoms)] = shapely.from_wkt("POLYGON EMPTY")
        coords, owner = shapely.get_coordinates(geoms, return_index=True)
        self._ensure(len(coords), len(coords) // 3 + 1)
        n_xy, n_rings = _append_rings(
            coords, owner, tiles, True, self.xy, self.n_xy, self.ring_start, self.ring_len, self.ring_box,
            self.n_rings, self.tile_first, self.tile_count,
        )
        if n_xy < 0:
            # A ring passes its first vertex again and the rings of a polygon touch
            # there: read ring by ring instead (slower, and never ambiguous).
            parts, powner = shapely.get_parts(geoms, return_index=True)
            rings, rpart = shapely.get_rings(parts, return_index=True)
            coords, rid = shapely.get_coordinates(rings, return_index=True)
            n_xy, n_rings = _append_rings(
                coords, rid, tiles[powner[rpart]], False, self.xy, self.n_xy, self.ring_start,
                self.ring_len, self.ring_box, self.n_rings, self.tile_first, self.tile_count,
            )
        self.n_xy, self.n_rings = n_xy, n_rings

    def set_rings(self, tile: int, coords: np.ndarray, lens: np.ndarray, kept=None) -> None:
        """Make ``tile``'s rings its ``kept`` ones (a bool per current ring; default
        none) and the closed rings ``coords`` (``lens[i]`` vertices each, closing
        vertex included; oriented: shells counter-clockwise, holes clockwise)."""
        if kept is None:
            kept = np.zeros(int(self.tile_count[tile]), dtype=bool)
        self._ensure(len(coords), len(lens) + len(kept))
        self.n_xy, self.n_rings = replace_block(
            int(tile), kept, np.asarray(coords, dtype=float), np.asarray(lens, dtype=np.int64), self.xy,
            self.n_xy, self.ring_start, self.ring_len, self.ring_box, self.n_rings, self.tile_first,
            self.tile_count,
        )

    def make_room(self, n_xy: int, n_rings: int) -> None:
        """Make room for ``n_xy`` more vertices and ``n_rings`` more ring entries
        (compacting, or growing, the arrays as :meth:`set_rings` does)."""
        self._ensure(int(n_xy), int(n_rings))

    def geometry(self, tile: int):
        """Tile ``tile``'s region as a shapely geometry (holes assigned to the smallest
        shell around them)."""
        f, c = int(self.tile_first[tile]), int(self.tile_count[tile])
        rings = [self.xy[self.ring_start[q]:self.ring_start[q] + self.ring_len[q]] for q in range(f, f + c)]
        area = np.array([polygon_area(r[:, 0].copy(), r[:, 1].copy(), len(r)) for r in rings])
        shells = [r for r, a in zip(rings, area, strict=True) if a > 0]
        holes = [r for r, a in zip(rings, area, strict=True) if a < 0]
        if not shells:
            return shapely.from_wkt("POLYGON EMPTY")
        if len(shells) == 1:
            return self._valid(shapely.Polygon(shells[0], holes))
        polys = np.array([shapely.Polygon(sh) for sh in shells], dtype=object)
        size = shapely.area(polys)
        own: list = [[] for _ in shells]
        for h in holes:
            # A hole's vertex may lie on its shell (touching it): test its edges'
            # midpoints until one lies strictly inside a shell (islands in the hole
            # lie inside the hole, not on its edges).
            mid = 0.5 * (h + np.roll(h, -1, axis=0))
            for x, y in mid.tolist():
                around = np.flatnonzero(shapely.contains_xy(polys, x, y))
                if len(around):
                    own[around[np.argmin(size[around])]].append(h)
                    break
            else:
                self._count("hole_without_shell_dropped")
        g = shapely.MultiPolygon([shapely.Polygon(sh, hs) for sh, hs in zip(shells, own, strict=True)])
        # Rings may touch along an edge where a union met degenerate input: mend it (counted).
        return self._valid(g)

    def _ensure(self, n_xy: int, n_rings: int) -> None:
        if self.n_xy + n_xy <= len(self.xy) and self.n_rings + n_rings <= len(self.ring_start):
            return
        self._compact()
        need_xy = self.n_xy + n_xy
        need_r = self.n_rings + n_rings
        if need_xy > len(self.xy) // 2 or need_r > len(self.ring_start) // 2:
            # Mostly live data: grow instead of compacting again soon.
            cap = max(2 * len(self.xy), 2 * need_xy)
            xy = np.empty((cap, 2))
            xy[:self.n_xy] = self.xy[:self.n_xy]
            self.xy = xy
            rcap = max(2 * len(self.ring_start), 2 * need_r)
            for name in ("ring_start", "ring_len"):
                arr = np.empty(rcap, dtype=np.int64)
                arr[:self.n_rings] = getattr(self, name)[:self.n_rings]
                setattr(self, name, arr)
            box = np.empty((rcap, 4))
            box[:self.n_rings] = self.ring_box[:self.n_rings]
            self.ring_box = box

    def _compact(self) -> None:
        """Move every tile's current block to the front, in tile order."""
        live = np.flatnonzero(self.tile_count)
        if not len(live):
            self.n_xy = self.n_rings = 0
            return
        ring_ids = np.concatenate([np.arange(self.tile_first[t], self.tile_first[t] + self.tile_count[t])
                                   for t in live.tolist()])
        lens = self.ring_len[ring_ids]
        starts = self.ring_start[ring_ids]
        vid = np.concatenate([np.arange(s, s + n) for s, n in zip(starts.tolist(), lens.tolist(), strict=True)])
        self.xy[:len(vid)] = self.xy[vid]
        new_start = np.concatenate([[0], np.cumsum(lens)[:-1]])
        k = len(ring_ids)
        self.ring_box[:k] = self.ring_box[ring_ids]
        self.ring_start[:k] = new_start
        self.ring_len[:k] = lens
        self.tile_first[live] = np.concatenate([[0], np.cumsum(self.tile_count[live])[:-1]])
        self.n_xy, self.n_rings = len(vid), k


@njit_internal
def _push_ring(coords, i0, m, xy, n_xy, ring_start, ring_len, ring_box, r):
    """Store ``coords[i0:i0+m]`` as ring entry ``r`` at vertex ``n_xy`` (with its box);
    returns the new vertex count."""
    ring_start[r] = n_xy
    ring_len[r] = m
    bx0 = by0 = np.inf
    bx1 = by1 = -np.inf
    for i in range(i0, i0 + m):
        x = coords[i, 0]
        y = coords[i, 1]
        xy[n_xy, 0] = x
        xy[n_xy, 1] = y
        n_xy += 1
        bx0 = min(bx0, x)
        by0 = min(by0, y)
        bx1 = max(bx1, x)
        by1 = max(by1, y)
    ring_box[r, 0] = bx0
    ring_box[r, 1] = by0
    ring_box[r, 2] = bx1
    ring_box[r, 3] = by1
    return n_xy


@njit(cache=True, nogil=True)
def _append_rings(coords, owner, tiles, split, xy, n_xy, ring_start, ring_len, ring_box, n_rings,
                  tile_first, tile_count):
    """Append the closed rings in ``coords`` (of geometry ``owner[i]``, stored as tile
    ``tiles[owner[i]]``) as open rings, each tile's rings one block.

    With ``split`` a ring ends where its first vertex comes back (rings of one
    geometry follow each other); if that reading fails (a ring passes its first
    vertex twice and the geometry's next ring touches it there), nothing is kept
    and ``(-1, -1)`` is returned. Without it every owner is one ring. Returns the
    new vertex and ring counts.
    """
    for j in range(tiles.shape[0]):
        tile_count[tiles[j]] = 0
    i = np.int64(0)  # not a literal 0: numba would compile _push_ring for it as well
    n = coords.shape[0]
    while i < n:
        g = owner[i]
        x0 = coords[i, 0]
        y0 = coords[i, 1]
        j = i + 1
        if split:
            while j < n and owner[j] == g and not (coords[j, 0] == x0 and coords[j, 1] == y0):
                j += 1
            if j == n or owner[j] != g:
                # Not closed: undo (the tile blocks written so far are rewritten by the caller).
                for q in range(tiles.shape[0]):
                    tile_count[tiles[q]] = 0
                return -1, -1
        else:
            while j < n and owner[j] == g:
                j += 1
            j -= 1  # the closing vertex
        # coords[i:j] is the open ring, coords[j] its closing vertex
        m = j - i
        if m >= 3:
            t = tiles[g]
            if tile_count[t] == 0:
                tile_first[t] = n_rings
            n_xy = _push_ring(coords, i, m, xy, n_xy, ring_start, ring_len, ring_box, n_rings)
            n_rings += 1
            tile_count[t] += 1
        i = j + 1
    return n_xy, n_rings


@njit(cache=True, nogil=True)
def replace_block(t, kept, coords, lens, xy, n_xy, ring_start, ring_len, ring_box, n_rings, tile_first,
                  tile_count):
    """Tile ``t``'s rings become its ``kept`` rings (their vertices stay where they
    are) and the closed rings ``coords`` (``lens`` each, closing vertex included),
    as a new block of ring entries. The caller makes sure the arrays have room.
    Returns the new vertex and ring counts."""
    return _replace_block(t, kept, coords, lens, xy, n_xy, ring_start, ring_len, ring_box, n_rings, tile_first,
                          tile_count)


@njit_internal
def _replace_block(t, kept, coords, lens, xy, n_xy, ring_start, ring_len, ring_box, n_rings, tile_first,
                   tile_count):
    """:func:`replace_block`, for compiled callers."""
    f = tile_first[t]
    first = n_rings
    for q in range(kept.shape[0]):
        if kept[q]:
            ring_start[n_rings] = ring_start[f + q]
            ring_len[n_rings] = ring_len[f + q]
            for c in range(4):
                ring_box[n_rings, c] = ring_box[f + q, c]
            n_rings += 1
    pos = np.int64(0)  # not a literal 0: numba would compile _push_ring for it as well
    for q in range(lens.shape[0]):
        m = lens[q] - 1
        if m >= 3:
            n_xy = _push_ring(coords, pos, m, xy, n_xy, ring_start, ring_len, ring_box, n_rings)
            n_rings += 1
        pos += lens[q]
    tile_first[t] = first
    tile_count[t] = n_rings - first
    return n_xy, n_rings


# ------------------------------------------------------------------ clipping
@njit_internal
def _clip_line(xs, ys, n, ax, ay, bx, by, ox, oy):
    """Sutherland-Hodgman pass: the part of the closed polygon ``xs, ys`` (``n``
    vertices, open) left of the directed line ``a -> b``, into ``ox, oy``."""
    m = 0
    ex = bx - ax
    ey = by - ay
    px = xs[n - 1]
    py = ys[n - 1]
    sp = ex * (py - ay) - ey * (px - ax)
    for i in range(n):
        qx = xs[i]
        qy = ys[i]
        sq = ex * (qy - ay) - ey * (qx - ax)
        if (sp >= 0.0) != (sq >= 0.0):
            t = sp / (sp - sq)
            ox[m] = px + t * (qx - px)
            oy[m] = py + t * (qy - py)
            m += 1
        if sq >= 0.0:
            ox[m] = qx
            oy[m] = qy
            m += 1
        px, py, sp = qx, qy, sq
    return m


@njit_internal
def _clip_axis(xs, ys, n, axis, bound, keep_above, ox, oy):
    """Sutherland-Hodgman pass against an axis-aligned line (exact crossing values
    on the line itself)."""
    m = 0
    pv = xs[n - 1] if axis == 0 else ys[n - 1]
    px = xs[n - 1]
    py = ys[n - 1]
    pin = pv >= bound if keep_above else pv <= bound
    for i in range(n):
        qx = xs[i]
        qy = ys[i]
        qv = qx if axis == 0 else qy
        qin = qv >= bound if keep_above else qv <= bound
        if pin != qin:
            t = (bound - pv) / (qv - pv)
            if axis == 0:
                ox[m] = bound
                oy[m] = py + t * (qy - py)
            else:
                ox[m] = px + t * (qx - px)
                oy[m] = bound
            m += 1
        if qin:
            ox[m] = qx
            oy[m] = qy
            m += 1
        px, py, pv, pin = qx, qy, qv, qin
    return m


@njit(cache=True, nogil=True)
def polygon_area(xs, ys, n):
    """Signed (shoelace) area of the closed polygon ``xs, ys`` (``n`` vertices, open)."""
    return _polygon_area(xs, ys, n)


@njit_internal
def _polygon_area(xs, ys, n):
    """:func:`polygon_area`, for compiled callers."""
    if n < 3:
        return 0.0
    s = 0.0
    x0 = xs[0]
    y0 = ys[0]
    for i in range(1, n - 1):
        s += (xs[i] - x0) * (ys[i + 1] - y0) - (xs[i + 1] - x0) * (ys[i] - y0)
    return 0.5 * s


@njit_internal
def clip_to_box(xs, ys, n, x0, y0, x1, y1, bx, by):
    """Clip in place (``xs, ys`` and scratch ``bx, by``, both large enough) to a box."""
    bounds = (x0, x1, y0, y1)
    for e in range(4):  # x >= x0, x <= x1, y >= y0, y <= y1 (one compiled signature of _clip_axis)
        if e % 2 == 0:
            n = _clip_axis(xs, ys, n, e // 2, bounds[e], e % 2 == 0, bx, by)
        else:
            n = _clip_axis(bx, by, n, e // 2, bounds[e], e % 2 == 0, xs, ys)
        if n == 0:
            return 0
    return n


@njit_internal
def _ring_in_convex(rx, ry, n, cx, cy, k, box, sa, sb, sc, sd):
    """Signed area of the region of one ring inside the convex CCW polygon ``cx, cy``
    (``k`` vertices, open) whose bounding box is ``box``. ``sa..sd`` are scratch
    arrays; a pass needs at most twice its input's vertices, and larger scratch is
    allocated here when that could overflow them."""
    if 2 * n + 8 > sa.shape[0]:
        size = 4 * n + 16
        sa, sb, sc, sd = np.empty(size), np.empty(size), np.empty(size), np.empty(size)
    for i in range(n):
        sa[i] = rx[i]
        sb[i] = ry[i]
    m = n
    tiny = 1e-12 * (box[2] - box[0] + box[3] - box[1])
    src_x, src_y, dst_x, dst_y = sa, sb, sc, sd
    for e in range(4 + k):
        if 2 * m + 8 > dst_x.shape[0]:
            size = 4 * m + 16
            nx, ny = np.empty(size), np.empty(size)
            for i in range(m):  # a loop: slice assignment pulls in numba's shape-error formatting
                nx[i] = src_x[i]
                ny[i] = src_y[i]
            src_x, src_y = nx, ny
            dst_x, dst_y = np.empty(size), np.empty(size)
        if e < 4:  # first the box: cheap, and it leaves only the ring's nearby part
            m = _clip_axis(src_x, src_y, m, e // 2, box[(e % 2) * 2 + e // 2], e % 2 == 0, dst_x, dst_y)
        else:
            a = e - 4
            b = a + 1 if a + 1 < k else 0
            if abs(cx[b] - cx[a]) + abs(cy[b] - cy[a]) <= tiny:
                continue  # a rounding-sized edge has no direction to clip by
            m = _clip_line(src_x, src_y, m, cx[a], cy[a], cx[b], cy[b], dst_x, dst_y)
        if m < 3:
            return 0.0
        src_x, src_y, dst_x, dst_y = dst_x, dst_y, src_x, src_y
    return _polygon_area(src_x, src_y, m)


@njit(cache=True, nogil=True)
def region_in_convex(t, cx, cy, k, box, xy, ring_start, ring_len, ring_box, tile_first, tile_count,
                     sa, sb, sc, sd):
    """Area of tile ``t``'s region inside the convex CCW polygon ``cx, cy`` (``k``
    vertices, open; bounding box ``box``): the sum of every ring's signed part.
    ``sa..sd`` are scratch arrays (any size; larger ones are made when needed)."""
    return _region_in_convex(t, cx, cy, k, box, xy, ring_start, ring_len, ring_box, tile_first, tile_count,
                             sa, sb, sc, sd)


@njit_internal
def _region_in_convex(t, cx, cy, k, box, xy, ring_start, ring_len, ring_box, tile_first, tile_count,
                      sa, sb, sc, sd):
    """:func:`region_in_convex`, for compiled callers."""
    total = 0.0
    f = tile_first[t]
    for q in range(f, f + tile_count[t]):
        rb = ring_box[q]
        if rb[0] > box[2] or rb[2] < box[0] or rb[1] > box[3] or rb[3] < box[1]:
            continue
        s = ring_start[q]
        n = ring_len[q]
        total += _ring_in_convex(xy[s:s + n, 0], xy[s:s + n, 1], n, cx, cy, k, box, sa, sb, sc, sd)
    return total


@njit(cache=True, nogil=True)
def ring_in_box(rx, ry, n, rect):
    """Signed area of one ring's region (``n`` vertices, open) inside the box ``rect``
    (x0, y0, x1, y1): :func:`_ring_in_convex` with no edges beyond the box."""
    return _ring_in_box(rx, ry, n, rect)


@njit_internal
def _ring_in_box(rx, ry, n, rect):
    """:func:`ring_in_box`, for compiled callers."""
    size = 2 * n + 16
    none = np.empty(0)
    return _ring_in_convex(rx, ry, n, none, none, np.int64(0), rect, np.empty(size), np.empty(size), np.empty(size),
                           np.empty(size))


@njit(cache=True, nogil=True)
def region_in_box(t, rect, xy, ring_start, ring_len, ring_box, tile_first, tile_count):
    """Area of tile ``t``'s region inside the box ``rect`` (x0, y0, x1, y1)."""
    total = 0.0
    f = tile_first[t]
    for q in range(f, f + tile_count[t]):
        rb = ring_box[q]
        if rb[0] > rect[2] or rb[2] < rect[0] or rb[1] > rect[3] or rb[3] < rect[1]:
            continue
        s = ring_start[q]
        n = ring_len[q]
        if rb[0] >= rect[0] and rb[2] <= rect[2] and rb[1] >= rect[1] and rb[3] <= rect[3]:
            total += _polygon_area(xy[s:s + n, 0], xy[s:s + n, 1], n)
        else:
            total += _ring_in_box(xy[s:s + n, 0], xy[s:s + n, 1], n, rect)
    return total


# ------------------------------------------------------------------ membership
@njit_internal
def ring_parity(x, y, xy, s, n):
    """Whether the ray from ``(x, y)`` towards +x crosses the ring ``xy[s:s+n]`` an odd
    number of times."""
    odd = False
    px = xy[s + n - 1, 0]
    py = xy[s + n - 1, 1]
    for i in range(s, s + n):
        qx = xy[i, 0]
        qy = xy[i, 1]
        if (qy > y) != (py > y):
            xc = px + (y - py) * (qx - px) / (qy - py)
            if x < xc:
                odd = not odd
        px = qx
        py = qy
    return odd


@njit_internal
def region_parity(x, y, t, xy, ring_start, ring_len, ring_box, tile_first, tile_count):
    """Whether ``(x, y)`` lies inside tile ``t``'s region: crossing parity over its rings
    (a point on the boundary may go either way)."""
    inside = False
    f = tile_first[t]
    for q in range(f, f + tile_count[t]):
        rb = ring_box[q]
        if x < rb[0] or x > rb[2] or y < rb[1] or y > rb[3]:
            continue
        if ring_parity(x, y, xy, ring_start[q], ring_len[q]):
            inside = not inside
    return inside


@njit(cache=True, nogil=True)
def points_inside(pts, tiles, xy, ring_start, ring_len, ring_box, tile_first, tile_count):
    """Whether each point ``pts[j]`` lies inside tile ``tiles[j]``'s region
    (crossing parity; a point on the boundary may go either way)."""
    out = np.zeros(pts.shape[0], np.bool_)
    for j in range(pts.shape[0]):
        out[j] = region_parity(pts[j, 0], pts[j, 1], tiles[j], xy, ring_start, ring_len, ring_box,
                         tile_first, tile_count)
    return out


@njit_internal
def segment_meets_box(sx, sy, dx, dy, x0, y0, x1, y1):
    """Whether the segment ``s + t*d``, ``0 <= t <= 1``, meets the box (Liang-Barsky)."""
    t0 = 0.0
    t1 = 1.0
    for p, q in ((-dx, sx - x0), (dx, x1 - sx), (-dy, sy - y0), (dy, y1 - sy)):
        if p == 0.0:
            if q < 0.0:
                return False
        else:
            t = q / p
            if p < 0.0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 > t1:
                return False
    return True


@njit_internal
def box_inside(x0, y0, x1, y1, t, xy, ring_start, ring_len, ring_box, tile_first, tile_count):
    """Whether the closed box ``x0..x1, y0..y1`` lies wholly inside tile ``t``'s region."""
    f = tile_first[t]
    for q in range(f, f + tile_count[t]):
        rb = ring_box[q]
        if rb[0] > x1 or rb[2] < x0 or rb[1] > y1 or rb[3] < y0:
            continue
        s = ring_start[q]
        n = ring_len[q]
        px = xy[s + n - 1, 0]
        py = xy[s + n - 1, 1]
        for i in range(s, s + n):
            qx = xy[i, 0]
            qy = xy[i, 1]
            if not (max(px, qx) < x0 or min(px, qx) > x1 or max(py, qy) < y0 or min(py, qy) > y1):
                if segment_meets_box(px, py, qx - px, qy - py, x0, y0, x1, y1):
                    return False
            px = qx
            py = qy
    return region_parity(0.5 * (x0 + x1), 0.5 * (y0 + y1), t, xy, ring_start, ring_len, ring_box,
                   tile_first, tile_count)


@njit(cache=True, nogil=True)
def boxes_inside(lo, h, tiles, xy, ring_start, ring_len, ring_box, tile_first, tile_count):
    """Whether each closed box ``lo[j] .. lo[j] + h`` lies wholly inside tile
    ``tiles[j]``'s region: no boundary edge meets the box and its centre is inside
    (exact; a box merely touched by the boundary counts as not inside)."""
    m = lo.shape[0]
    out = np.zeros(m, np.bool_)
    for j in range(m):
        out[j] = box_inside(lo[j, 0], lo[j, 1], lo[j, 0] + h[0], lo[j, 1] + h[1], tiles[j], xy, ring_start,
                            ring_len, ring_box, tile_first, tile_count)
    return out


# Serve these kernels from the prebuilt file where numba's own cache misses (sweep_env.kernel_cache).
kernel_cache.adopt(globals())
