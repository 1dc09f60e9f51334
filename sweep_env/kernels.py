"""Compiled inner loops of a step: cell marks, range rays, patch samples, neighbours.

A step of the environment handles a handful of robots, and on arrays that small
every numpy call costs more in dispatch than in arithmetic: the raster tests of
:mod:`sweep_env.coverage` and the sensors of :mod:`sweep_env.observations` took
dozens of calls each. These loops do the same arithmetic in one compiled call
(numba, cached on disk after the first run). None of them approximates anything:
the cell marks are certificates that only ever skip exact polygon work (a cell is
*inside* only if it lies wholly inside a capsule, *touched* whenever it may meet
one), the rays give the distances of the closed-form ray/segment and ray/disc
intersections, and ambiguous patch samples are handed back for exact tests.

Examples
--------
>>> import numpy as np
>>> from sweep_env.kernels import ray_distances
>>> a, e = np.array([[5.0, -10.0]]), np.array([[0.0, 20.0]])
>>> dx, dy = np.array([[1.0, -1.0]]), np.array([[0.0, 0.0]])
>>> ray_distances(np.zeros((1, 2)), dx, dy, a, e, a - 8.0, a + e + 8.0, np.ones(1), 8.0).tolist()
[[5.0, 8.0]]
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import kernel_cache
from .clipper import _unite_convex_rings
from .rings import (
    _polygon_area,
    _region_in_convex,
    _replace_block,
    _ring_in_box,
    box_inside,
    clip_to_box,
    njit_internal,
    region_parity,
    segment_meets_box,
)

__all__ = [
    "GAVE_UP", "LEFT_TO_CALLER", "NOTHING_TO_ADD", "UNITED", "UNITED_OVER_LIMIT", "capsule_cells", "capsule_pieces",
    "certify_cells", "neighbor_block", "piece_held", "ray_distances", "sample_values", "tile_pairs",
    "unite_capsule", "unite_pieces",
]

# What :func:`unite_pieces` did with each piece (its ``status``).
#: United by the compiled kernel.
UNITED = 0
#: The kernel gave up (it could not be exact): the caller unites otherwise (GEOS).
GAVE_UP = 1
#: The piece adds nothing the tile's geometry does not hold already.
NOTHING_TO_ADD = 2
#: Not tried, left to the caller in order: the store is full, or an earlier piece of
#: the same tile was left.
LEFT_TO_CALLER = 3
#: United, and the tile's geometry has outgrown its vertex limit: the caller trims it.
UNITED_OVER_LIMIT = 4


@njit(cache=True, nogil=True)
def capsule_cells(p0, p1, radius, corg, h, ncx, ncy, apo2, reach2, max_span, cell_done):
    """Raster cells of the capsules ``p0[j] -> p1[j]`` (buffer ``radius``).

    A cell is *inside* when its four corners lie within the inscribed radius
    (``sqrt(apo2)``) of the segment (capsule and cell are convex), *touched* when
    the segment comes within ``sqrt(reach2)`` of the cell (the exact distance
    between segment and box: every cell the polygonised capsule meets, whose
    vertices are at most ``radius`` from the segment, is touched). A capsule is *done* when every
    cell it touches is marked in ``cell_done``. Capsules whose box leaves the
    raster or spans more than ``max_span`` cells are not handled (``fits`` and
    ``done`` False).

    Returns
    -------
    done, fits : bool arrays, shape (m,)
    inside : int array, flat indices of every inside cell
    touched : int array, flat indices of every touched cell (capsule by capsule)
    n_touched : int array, shape (m,), how many of them each capsule touched
    """
    m = p0.shape[0]
    done = np.zeros(m, np.bool_)
    fits = np.zeros(m, np.bool_)
    a0 = np.empty(m, np.int64)
    a1 = np.empty(m, np.int64)
    n0 = np.empty(m, np.int64)
    n1 = np.empty(m, np.int64)
    total = 0
    for j in range(m):
        lo0 = min(p0[j, 0], p1[j, 0]) - radius
        lo1 = min(p0[j, 1], p1[j, 1]) - radius
        hi0 = max(p0[j, 0], p1[j, 0]) + radius
        hi1 = max(p0[j, 1], p1[j, 1]) + radius
        a0[j] = int(math.floor((lo0 - corg[0]) / h[0]))
        a1[j] = int(math.floor((lo1 - corg[1]) / h[1]))
        n0[j] = int(math.floor((hi0 - corg[0]) / h[0])) - a0[j] + 1
        n1[j] = int(math.floor((hi1 - corg[1]) / h[1])) - a1[j] + 1
        if (a0[j] >= 0 and a1[j] >= 0 and a0[j] + n0[j] <= ncx and a1[j] + n1[j] <= ncy
                and n0[j] <= max_span and n1[j] <= max_span):
            fits[j] = True
            total += n0[j] * n1[j]
    inside = np.empty(total, np.int64)
    touched = np.empty(total, np.int64)
    n_touched = np.zeros(m, np.int64)
    ni = 0
    nt = 0
    for j in range(m):
        if not fits[j]:
            continue
        nt0 = nt
        sx = p0[j, 0]
        sy = p0[j, 1]
        dx = p1[j, 0] - sx
        dy = p1[j, 1] - sy
        inv = 1.0 / max(dx * dx + dy * dy, 1e-300)
        # squared distance of every lattice corner of the box to the segment
        d2 = np.empty((n0[j] + 1, n1[j] + 1))
        for u in range(n0[j] + 1):
            px = corg[0] + (a0[j] + u) * h[0] - sx
            for v in range(n1[j] + 1):
                py = corg[1] + (a1[j] + v) * h[1] - sy
                t = (px * dx + py * dy) * inv
                t = min(max(t, 0.0), 1.0)
                qx = px - t * dx
                qy = py - t * dy
                d2[u, v] = qx * qx + qy * qy
        ok = True
        for u in range(n0[j]):
            for v in range(n1[j]):
                c00 = d2[u, v]
                c10 = d2[u + 1, v]
                c01 = d2[u, v + 1]
                c11 = d2[u + 1, v + 1]
                near = min(min(c00, c10), min(c01, c11))
                if near > reach2:
                    # the distance is also attained from an end point to the box, or
                    # is zero when the segment crosses the box
                    bx0 = corg[0] + (a0[j] + u) * h[0]
                    by0 = corg[1] + (a1[j] + v) * h[1]
                    bx1 = bx0 + h[0]
                    by1 = by0 + h[1]
                    near = min(near, _point_box2(sx, sy, bx0, by0, bx1, by1),
                               _point_box2(sx + dx, sy + dy, bx0, by0, bx1, by1))
                    if near > reach2 and not segment_meets_box(sx, sy, dx, dy, bx0, by0, bx1, by1):
                        continue
                idx = (a0[j] + u) * ncy + (a1[j] + v)
                touched[nt] = idx
                nt += 1
                if not cell_done[idx]:
                    ok = False
                if max(max(c00, c10), max(c01, c11)) <= apo2:
                    inside[ni] = idx
                    ni += 1
        done[j] = ok
        n_touched[j] = nt - nt0
    return done, fits, inside[:ni], touched[:nt], n_touched


@njit_internal
def _point_box2(x, y, x0, y0, x1, y1):
    """Squared distance from a point to a box."""
    ex = max(x0 - x, 0.0, x - x1)
    ey = max(y0 - y, 0.0, y - y1)
    return ex * ex + ey * ey


@njit(cache=True, nogil=True)
def tile_pairs(lo, hi, origin, tile, nx, ny):
    """Every (box, tile) pair of boxes ``lo..hi`` and the grid tiles they overlap.

    Boxes in order, tiles row-major (index ``ix*ny + iy``), clamped to the grid;
    ``single`` tells whether the box lies inside that one tile of the grid.
    """
    return _tile_pairs(lo, hi, origin, tile, nx, ny)


@njit_internal
def _tile_pairs(lo, hi, origin, tile, nx, ny):
    """:func:`tile_pairs`, for compiled callers."""
    m = lo.shape[0]
    a = np.empty((m, 2), np.int64)  # clamped first and last tile per axis
    b = np.empty((m, 2), np.int64)
    one = np.empty(m, np.bool_)  # the box lies inside one tile of the grid
    total = 0
    for j in range(m):
        one[j] = True
        for d in range(2):
            n = nx if d == 0 else ny
            aa = int(math.floor((lo[j, d] - origin[d]) / tile[d]))
            bb = int(math.floor((hi[j, d] - origin[d]) / tile[d]))
            one[j] = one[j] and aa == bb and aa >= 0 and bb < n
            a[j, d] = min(max(aa, 0), n - 1)
            b[j, d] = min(max(bb, 0), n - 1)
        total += (b[j, 0] - a[j, 0] + 1) * (b[j, 1] - a[j, 1] + 1)
    pc = np.empty(total, np.int64)
    pt = np.empty(total, np.int64)
    single = np.empty(total, np.bool_)
    k = 0
    for j in range(m):
        for ix in range(a[j, 0], b[j, 0] + 1):
            for iy in range(a[j, 1], b[j, 1] + 1):
                pc[k] = j
                pt[k] = ix * ny + iy
                single[k] = one[j]
                k += 1
    return pc, pt, single


@njit_internal
def _capsule_ring(ax, ay, ex, ey, phi, still, radius, arc, cx, cy):
    """The capsule of ``a -> e`` into ``cx, cy`` (open, CCW; the vertices of
    :func:`sweep_env.coverage.capsules`); returns its vertex count."""
    na = arc.shape[0]
    k = 0
    for i in range(na):
        ang = phi + arc[i]
        cx[k] = ex + radius * math.cos(ang)
        cy[k] = ey + radius * math.sin(ang)
        k += 1
    lo = 1 if still else 0
    hi = na - 1 if still else na
    for i in range(lo, hi):
        ang = phi + arc[i]
        cx[k] = ax - radius * math.cos(ang)
        cy[k] = ay - radius * math.sin(ang)
        k += 1
    return k


@njit(cache=True, nogil=True)
def capsule_pieces(p0, p1, phi, radius, arc, origin, tile, nx, ny, live, tlo, thi, tile_rings):
    """Capsule pieces and how much of each its tile's geometry already holds.

    Capsule ``c`` is the segment ``p0[c] -> p1[c]`` buffered by ``radius``, the
    polygon of :func:`sweep_env.coverage.capsules` (``arc``: its cap's angles; a
    plain disc where the segment is shorter than ``1e-9*radius``). Each capsule is
    cut into one piece per ``live`` tile of the grid (``origin``, ``tile`` size,
    ``nx*ny`` tiles, boxes ``tlo..thi``) its bounding box meets, clipped to the
    tile unless the box lies inside it; ``tile_rings`` are the tiles' geometry
    (:meth:`sweep_env.rings.RingStore.arrays`).

    Returns
    -------
    pc, pt : int arrays, shape (m,)
        Capsule and tile of each piece.
    coords : float array, shape (total, 2)
        The pieces' closed rings, one after the other (CCW, consecutive duplicate
        vertices removed).
    offsets : int array, shape (m + 1,)
        Piece ``j``'s ring is ``coords[offsets[j]:offsets[j+1]]``.
    area : float array, shape (m,)
        Area of each piece.
    held : float array, shape (m,)
        Area of each piece inside its tile's geometry.
    """
    xy, ring_start, ring_len, ring_box, tile_first, tile_count = tile_rings
    lo = np.empty((p0.shape[0], 2))
    hi = np.empty((p0.shape[0], 2))
    still = np.empty(p0.shape[0], np.bool_)
    for c in range(p0.shape[0]):
        for d in range(2):
            lo[c, d] = min(p0[c, d], p1[c, d]) - radius
            hi[c, d] = max(p0[c, d], p1[c, d]) + radius
        still[c] = math.hypot(p1[c, 0] - p0[c, 0], p1[c, 1] - p0[c, 1]) <= 1e-9 * radius
    pairs_c, pairs_t, single = _tile_pairs(lo, hi, origin, tile, nx, ny)
    # the pairs of live tiles (loops: numba's mask indexing costs seconds of compilation)
    m = 0
    for q in range(pairs_t.shape[0]):
        if live[pairs_t[q]]:
            m += 1
    pc = np.empty(m, np.int64)
    pt = np.empty(m, np.int64)
    clip = np.empty(m, np.bool_)
    m = 0
    for q in range(pairs_t.shape[0]):
        if live[pairs_t[q]]:
            pc[m] = pairs_c[q]
            pt[m] = pairs_t[q]
            clip[m] = not single[q]
            m += 1
    na = arc.shape[0]
    kmax = 2 * na + 8
    cap = kmax + 1
    coords = np.empty((m * cap, 2))
    offsets = np.zeros(m + 1, np.int64)
    area = np.zeros(m)
    held = np.zeros(m)
    cx = np.empty(2 * kmax)
    cy = np.empty(2 * kmax)
    bx = np.empty(2 * kmax)
    by = np.empty(2 * kmax)
    size = 1024
    sa = np.empty(size)
    sb = np.empty(size)
    sc = np.empty(size)
    sd = np.empty(size)
    box = np.empty(4)
    tiny = 1e-12 * radius
    pos = 0
    for j in range(m):
        c = pc[j]
        t = pt[j]
        k = _capsule_ring(p0[c, 0], p0[c, 1], p1[c, 0], p1[c, 1], phi[c], still[c], radius, arc, cx, cy)
        if clip[j]:
            k = clip_to_box(cx, cy, k, tlo[t, 0], tlo[t, 1], thi[t, 0], thi[t, 1], bx, by)
        # Drop consecutive (near) duplicates: clipping repeats points on the box, or
        # leaves a vertex a rounding error from the crossing next to it.
        w = 0
        for i in range(k):
            if w > 0 and abs(cx[i] - cx[w - 1]) <= tiny and abs(cy[i] - cy[w - 1]) <= tiny:
                continue
            cx[w] = cx[i]
            cy[w] = cy[i]
            w += 1
        while w > 1 and abs(cx[w - 1] - cx[0]) <= tiny and abs(cy[w - 1] - cy[0]) <= tiny:
            w -= 1
        k = w
        offsets[j] = pos
        if k < 3:
            offsets[j + 1] = pos
            continue
        box[0] = box[1] = np.inf
        box[2] = box[3] = -np.inf
        for i in range(k):
            coords[pos + i, 0] = cx[i]
            coords[pos + i, 1] = cy[i]
            box[0] = min(box[0], cx[i])
            box[1] = min(box[1], cy[i])
            box[2] = max(box[2], cx[i])
            box[3] = max(box[3], cy[i])
        coords[pos + k, 0] = cx[0]
        coords[pos + k, 1] = cy[0]
        pos += k + 1
        offsets[j + 1] = pos
        area[j] = _polygon_area(cx, cy, k)
        held[j] = _region_in_convex(t, cx, cy, k, box, xy, ring_start, ring_len, ring_box, tile_first, tile_count,
                                    sa, sb, sc, sd)
    return pc, pt, coords[:pos], offsets, area, held


@njit(cache=True, nogil=True)
def piece_held(t, ring, tile_rings):
    """Area of the convex piece ``ring`` (closed) inside tile ``t``'s region."""
    return _piece_held(t, ring, tile_rings)


@njit_internal
def _piece_held(t, ring, tile_rings):
    """:func:`piece_held`, for compiled callers."""
    xy, ring_start, ring_len, ring_box, tile_first, tile_count = tile_rings
    k = ring.shape[0] - 1
    cx = np.empty(k)
    cy = np.empty(k)
    box = np.empty(4)
    box[0] = box[1] = np.inf
    box[2] = box[3] = -np.inf
    for i in range(k):
        cx[i] = ring[i, 0]
        cy[i] = ring[i, 1]
        box[0] = min(box[0], cx[i])
        box[1] = min(box[1], cy[i])
        box[2] = max(box[2], cx[i])
        box[3] = max(box[3], cy[i])
    size = 1024
    return _region_in_convex(t, cx, cy, k, box, xy, ring_start, ring_len, ring_box, tile_first, tile_count,
                             np.empty(size), np.empty(size), np.empty(size), np.empty(size))


@njit(cache=True, nogil=True)
def unite_capsule(t, ax, ay, ex, ey, phi, radius, arc, rect, expect, tol, tile_rings, eps):
    """Unite the capsule ``a -> e`` (whole, not clipped) into tile ``t``'s region with
    :func:`sweep_env.clipper.unite_convex_rings`, and check the area it adds inside the
    tile's box ``rect`` (x0, y0, x1, y1) against ``expect`` (within ``tol``).

    Returns ``ok``, the new rings, their lengths and the kept rings (as
    ``unite_convex``), and the area gained inside the box.
    """
    return _unite_capsule(t, ax, ay, ex, ey, phi, radius, arc, rect, expect, tol, tile_rings, eps)


@njit_internal
def _unite_capsule(t, ax, ay, ex, ey, phi, radius, arc, rect, expect, tol, tile_rings, eps):
    """:func:`unite_capsule`, for compiled callers."""
    xy, ring_start, ring_len, ring_box, tile_first, tile_count = tile_rings
    na = arc.shape[0]
    cx = np.empty(2 * na)
    cy = np.empty(2 * na)
    still = math.hypot(ex - ax, ey - ay) <= 1e-9 * radius
    k = _capsule_ring(ax, ay, ex, ey, phi, still, radius, arc, cx, cy)
    ok, out, lens, kept, _, _, _ = _unite_convex_rings(t, cx[:k], cy[:k], xy, ring_start, ring_len, ring_box,
                                                       tile_first, tile_count, eps)
    if not ok:
        return ok, out, lens, kept, 0.0
    # The area gained in the box: the new rings' less the replaced rings'.
    f = tile_first[t]
    gain = 0.0
    for q in range(kept.shape[0]):
        if not kept[q]:
            s = ring_start[f + q]
            n = ring_len[f + q]
            gain -= _ring_in_box(xy[s:s + n, 0], xy[s:s + n, 1], n, rect)
    start = 0
    for q in range(lens.shape[0]):
        n = lens[q] - 1
        gain += _ring_in_box(out[start:start + n, 0], out[start:start + n, 1], n, rect)
        start += lens[q]
    if abs(gain - expect) > tol:
        return False, out, lens, kept, 0.0
    return True, out, lens, kept, gain


@njit(cache=True, nogil=True)
def unite_pieces(s, e, d, tiles, coords, starts, stops, p_area, held, radius, arc, rect, limit, gain_tol,
                 eps, xy, ring_start, ring_len, ring_box, tile_first, tile_count, n_xy, n_rings,
                 w_area, w_ver, stale):
    """Unite capsule ``j`` (``s[j] -> e[j]``, direction ``d[j]``) into tile
    ``tiles[j]`` for every ``j`` in order, with :func:`unite_capsule`, storing the new
    rings in place (the :class:`~sweep_env.rings.RingStore` arrays; its counts
    ``n_xy``, ``n_rings`` are returned) and updating each tile's area, version and
    stale flag.

    ``coords[starts[j]:stops[j]]`` is the capsule's piece in its tile, of area
    ``p_area[j]``, ``held[j]`` of it inside the tile's region before the step (a
    piece in a tile changed earlier in the loop, or whose ``held`` is NaN, is
    measured here). Returns each piece's ``status`` (:data:`UNITED`,
    :data:`UNITED_OVER_LIMIT` past ``limit``, :data:`NOTHING_TO_ADD`, :data:`GAVE_UP`
    or :data:`LEFT_TO_CALLER`), the areas gained, the counts, and the room (vertices,
    ring entries) that the last piece left for lack of room needed (0, 0 if none):
    the caller makes that room and calls again for that piece alone.
    """
    m = tiles.shape[0]
    status = np.empty(m, np.int8)
    for j in range(m):
        status[j] = UNITED
    gain = np.zeros(m)
    changed = np.zeros(w_area.shape[0], np.bool_)
    blocked = np.zeros(w_area.shape[0], np.bool_)
    need_xy = 0
    need_rings = 0
    for j in range(m):
        t = tiles[j]
        if blocked[t]:
            status[j] = LEFT_TO_CALLER
            continue
        rings = (xy, ring_start, ring_len, ring_box, tile_first, tile_count)
        h = held[j]
        if changed[t] or h != h:
            h = _piece_held(t, coords[starts[j]:stops[j]], rings)
        if p_area[j] - h <= gain_tol * p_area[j]:
            status[j] = NOTHING_TO_ADD
            continue
        ok, out, lens, kept, g = _unite_capsule(t, s[j, 0], s[j, 1], e[j, 0], e[j, 1], d[j], radius, arc,
                                               rect[t], p_area[j] - h, 1e-9 * p_area[j] + 1e-12, rings, eps)
        size = out.shape[0]
        f = tile_first[t]
        for q in range(kept.shape[0]):
            if kept[q]:
                size += ring_len[f + q]
        if not ok:
            status[j] = GAVE_UP
            blocked[t] = True
            continue
        if n_xy + out.shape[0] > xy.shape[0] or n_rings + lens.shape[0] + kept.shape[0] > ring_start.shape[0]:
            status[j] = LEFT_TO_CALLER
            blocked[t] = True
            need_xy = out.shape[0]
            need_rings = lens.shape[0] + kept.shape[0]
            continue
        n_xy, n_rings = _replace_block(t, kept, out, lens, xy, n_xy, ring_start, ring_len, ring_box, n_rings,
                                       tile_first, tile_count)
        if size > limit[t]:
            status[j] = UNITED_OVER_LIMIT
        gain[j] = g
        w_area[t] += g
        w_ver[t] += 1
        stale[t] = True
        changed[t] = True
    return status, gain, n_xy, n_rings, need_xy, need_rings


@njit(cache=True, nogil=True)
def certify_cells(touched, counts, idle, cell_done, cell_ver, cell_tile, tile_ver, corg, h, ncy, tile_rings):
    """Mark the cells touched by the ``idle`` capsules (``touched``: every capsule's
    cells, ``counts`` per capsule) that lie wholly inside their tile's geometry
    (:func:`sweep_env.rings.boxes_inside`). A cell is tested once per version of its
    tile (``cell_ver`` against ``tile_ver``), so repeats cost nothing."""
    xy, ring_start, ring_len, ring_box, tile_first, tile_count = tile_rings
    start = 0
    for c in range(counts.shape[0]):
        stop = start + counts[c]
        if idle[c]:
            for q in range(start, stop):
                cell = touched[q]
                if cell_done[cell]:
                    continue
                t = cell_tile[cell]
                if cell_ver[cell] == tile_ver[t]:
                    continue
                cell_ver[cell] = tile_ver[t]
                x0 = corg[0] + (cell // ncy) * h[0]
                y0 = corg[1] + (cell % ncy) * h[1]
                if box_inside(x0, y0, x0 + h[0], y0 + h[1], t, xy, ring_start, ring_len, ring_box, tile_first,
                              tile_count):
                    cell_done[cell] = True
        start = stop


@njit(cache=True, nogil=True)
def ray_distances(origins, dx, dy, seg_a, seg_e, smin, smax, robot_radii, ray_range):
    """Distance along each ray to the first wall segment or other robot's disc, capped.

    ``dx, dy`` (k, n) are the ray directions of robot ``i`` in row ``i``; segment
    ``s`` runs from ``seg_a[s]`` to ``seg_a[s] + seg_e[s]`` and is skipped for a
    robot outside its box ``smin[s]..smax[s]`` (the box grown by ``ray_range``:
    no ray of that robot can meet it within range). Robot ``q``'s disc has radius
    ``robot_radii[q]`` (shape (k,)); a robot's own disc is ignored.
    """
    k = origins.shape[0]
    n = dx.shape[1]
    m = seg_a.shape[0]
    best = np.empty((k, n))
    for i in range(k):
        for j in range(n):
            best[i, j] = ray_range
    for i in range(k):
        ox = origins[i, 0]
        oy = origins[i, 1]
        for s in range(m):
            if ox < smin[s, 0] or ox > smax[s, 0] or oy < smin[s, 1] or oy > smax[s, 1]:
                continue
            ax = seg_a[s, 0] - ox
            ay = seg_a[s, 1] - oy
            ex = seg_e[s, 0]
            ey = seg_e[s, 1]
            num_t = ax * ey - ay * ex
            for j in range(n):
                denom = dx[i, j] * ey - dy[i, j] * ex
                if denom == 0.0:
                    continue  # parallel: no hit
                inv = 1.0 / denom
                t = num_t * inv
                u = (ax * dy[i, j] - ay * dx[i, j]) * inv
                if t >= 0.0 and u >= 0.0 and u <= 1.0 and t < best[i, j]:
                    best[i, j] = t
        for q in range(k):
            if q == i:
                continue
            rx = origins[q, 0] - ox
            ry = origins[q, 1] - oy
            c = rx * rx + ry * ry - robot_radii[q] * robot_radii[q]
            for j in range(n):
                proj = dx[i, j] * rx + dy[i, j] * ry
                disc = proj * proj - c
                if disc < 0.0:
                    continue
                t = proj - math.sqrt(disc)
                if t >= 0.0 and t < best[i, j]:
                    best[i, j] = t
    return best


@njit(cache=True, nogil=True)
def sample_values(xy, corg, h, ncx, ncy, cell_out_area, cell_in_area, cell_done, cell_clean,
                  cell_touched, cell_tile, untracked, area_rings, tile_rings):
    """Coverage samples: -1 outside the area, 1 swept or never coverable, 0 not yet swept.

    The cell raster settles most points (outside the raster or in a cell wholly
    outside the area: -1; in a marked cell: 1; in a wholly coverable cell no capsule
    has touched, in a tile no capsule too long for the raster (``untracked``) met: 0).
    A point in a cell that crosses the area's boundary is tested
    against the area's rings (``area_rings``, the arrays of a one-tile
    :class:`~sweep_env.rings.RingStore`), and a point the raster cannot settle
    against its tile's swept geometry (``tile_rings``; a cell inside the bounds
    lies in one tile, ``cell_tile``).
    """
    a_xy, a_start, a_len, a_box, a_first, a_count = area_rings
    t_xy, t_start, t_len, t_box, t_first, t_count = tile_rings
    area_tile = np.int64(0)  # the area's one tile (not a literal 0: region_parity would compile twice)
    n = xy.shape[0]
    val = np.empty(n)
    for p in range(n):
        val[p] = -1.0
        x = xy[p, 0]
        y = xy[p, 1]
        fx = (x - corg[0]) / h[0]
        fy = (y - corg[1]) / h[1]
        if not (fx >= 0.0 and fy >= 0.0):
            continue  # also rejects nan
        ix = int(fx)
        iy = int(fy)
        if ix >= ncx or iy >= ncy:
            continue
        c = ix * ncy + iy
        if cell_out_area[c]:
            continue
        if not cell_in_area[c] and not region_parity(x, y, area_tile, a_xy, a_start, a_len, a_box, a_first, a_count):
            continue
        if cell_done[c]:
            val[p] = 1.0
        elif cell_clean[c] and not cell_touched[c] and not untracked[cell_tile[c]]:
            val[p] = 0.0
        else:
            inside = region_parity(x, y, cell_tile[c], t_xy, t_start, t_len, t_box, t_first, t_count)
            val[p] = 1.0 if inside else 0.0
    return val


@njit(cache=True, nogil=True)
def neighbor_block(positions, n_neighbors, scale):
    """Each robot's nearest others as rows ``(dx/scale_x, dy/scale_y, 1)``, nearest
    first (ties by index), zero-padded: float32, shape (k, 3*n_neighbors)."""
    k = positions.shape[0]
    out = np.zeros((k, 3 * n_neighbors), np.float32)
    m = min(n_neighbors, k - 1)
    d2 = np.empty(k)
    order = np.empty(k, np.int64)
    for i in range(k):
        for j in range(k):
            dx = positions[j, 0] - positions[i, 0]
            dy = positions[j, 1] - positions[i, 1]
            d2[j] = dx * dx + dy * dy
        d2[i] = np.inf
        # the m nearest, ties by index: insertion into a sorted list (k is small, and
        # numba's sorts cost seconds of compilation)
        for j in range(k):
            order[j] = j
        for a in range(1, k):
            j = order[a]
            b = a
            while b > 0 and d2[order[b - 1]] > d2[j]:
                order[b] = order[b - 1]
                b -= 1
            order[b] = j
        for q in range(m):
            j = order[q]
            out[i, 3 * q] = (positions[j, 0] - positions[i, 0]) / scale[0]
            out[i, 3 * q + 1] = (positions[j, 1] - positions[i, 1]) / scale[1]
            out[i, 3 * q + 2] = 1.0
    return out


# Serve these kernels from the prebuilt file where numba's own cache misses (sweep_env.kernel_cache).
kernel_cache.adopt(globals())
