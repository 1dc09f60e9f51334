"""A map-scale coverage observation: the unswept fraction of a coarse grid over the area.

The ``patch`` block shows a robot the ground around it; nothing in the default
observation tells it where the work left beyond that patch lies. The optional
``coverage_map`` block does, for every robot alike, in ``grid ** 2 + 2`` numbers:

- ``grid ** 2`` cells over the area's bounding box (row-major, ``x`` outer, ``y``
  inner, world-aligned), each the fraction of the cell's *coverable* area not yet
  swept, in [0, 1] (0 also for a cell with nothing coverable in it);
- the offset ``(dx, dy)`` from the robot to the nearest cell that still has at least
  ``WORK_LEFT`` of its coverable area unswept (the centroid of its coverable part),
  divided by the bounding box's size, in [-1, 1]; ``(0, 0)`` when no cell has.
  With unicycle kinematics the offset turns with the robot (``dx`` ahead), as the
  patch does.

The fractions are exact, read off the coverage tracker's own geometry
(:class:`sweep_env.coverage.TiledCoverage`): every (grid cell, coverage tile) overlap
is a box, whose swept area is the area of the tile's swept region inside the box
(:func:`sweep_env.rings.region_in_box`, the same clipping the tracker measures its
tiles with), and whose coverable area is computed once per map with shapely. A step
re-measures only the boxes of the tiles whose swept area changed, in one compiled
call.

Examples
--------
>>> import numpy as np
>>> from shapely.geometry import box
>>> from sweep_env.coverage import TiledCoverage
>>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
>>> cmap = CoverageMap(cov, grid=2)
>>> cmap.fractions().tolist()
[1.0, 1.0, 1.0, 1.0]
>>> _ = cov.add(np.array([[10.0, 10.0]]), np.array([[40.0, 10.0]]), np.zeros(1))
>>> cmap.fractions().round(3).tolist()   # a strip swept in the first cell
[0.632, 1.0, 1.0, 1.0]
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from numba import njit

from areas.checks import check_int

from . import kernel_cache
from .rings import region_in_box

__all__ = ["WORK_LEFT", "CoverageMap", "coverage_map_size"]

#: A cell counts as work left for the ``(dx, dy)`` offset while at least this fraction of its
#: coverable area is unswept (slivers the discs cannot reach stay behind in swept cells).
WORK_LEFT = 0.1


def coverage_map_size(grid: int) -> int:
    """Length of the ``coverage_map`` block of a ``grid`` x ``grid`` map.

    Examples
    --------
    >>> coverage_map_size(8)
    66
    """
    return check_int(grid, "coverage_grid", minimum=1) ** 2 + 2


@njit(cache=True, nogil=True)
def _fractions(full, tile_area, seen_area, piece_tile, piece_box, piece_cell, box_area, swept_w, inv, frac,
               xy, ring_start, ring_len, ring_box, tile_first, tile_count):
    """Re-measure the pieces of the tiles whose swept area changed (all of them if ``full``),
    note the areas seen, and write each cell's unswept fraction into ``frac``."""
    for p in range(len(piece_tile)):
        t = piece_tile[p]
        if full or tile_area[t] != seen_area[t]:
            swept_w[p] = region_in_box(t, piece_box[p], xy, ring_start, ring_len, ring_box, tile_first, tile_count)
    seen_area[:] = tile_area
    frac[:] = 0.0
    for p in range(len(piece_tile)):
        left = box_area[p] - swept_w[p]
        if left > 0.0:
            frac[piece_cell[p]] += left
    for c in range(len(frac)):
        # two area computations (shapely's once, the rings' now) differ by round-off: a fresh
        # cell reads 1, not 0.9999999999999999
        frac[c] = round(min(frac[c] * inv[c], 1.0) * 1e12) / 1e12


@njit(cache=True, nogil=True)
def _offsets(frac, centroids, span, pos, heading, turn, work_left, out):
    """``out[i]`` = offset from robot ``i`` to the nearest centroid of a cell with work left, / ``span``
    (turned into the robot's frame if ``turn``), clipped to [-1, 1]; (0, 0) when no cell has work."""
    for i in range(len(pos)):
        best = np.inf
        bx = by = 0.0
        for c in range(len(frac)):
            if frac[c] >= work_left:
                dx = centroids[c, 0] - pos[i, 0]
                dy = centroids[c, 1] - pos[i, 1]
                d = dx * dx + dy * dy
                if d < best:
                    best, bx, by = d, dx, dy
        bx /= span[0]
        by /= span[1]
        if turn:
            ch, sh = math.cos(heading[i]), math.sin(heading[i])
            bx, by = ch * bx + sh * by, -sh * bx + ch * by
        out[i, 0] = min(max(bx, -1.0), 1.0)
        out[i, 1] = min(max(by, -1.0), 1.0)


class CoverageMap:
    """The unswept fraction of each cell of a ``grid`` x ``grid`` map, kept up to date.

    Parameters
    ----------
    coverage : sweep_env.coverage.TiledCoverage
        The tracker to read; the map follows its resets (a reset gives a new tile array).
    grid : int
        Cells per side (>= 1) over the area's bounding box.

    Attributes
    ----------
    cell_coverable : numpy.ndarray, shape (grid**2,)
        Coverable area of each cell.
    centroids : numpy.ndarray, shape (grid**2, 2)
        Centroid of each cell's coverable part (the cell's centre when it has none).

    Examples
    --------
    >>> import numpy as np
    >>> from shapely.geometry import box
    >>> from sweep_env.coverage import TiledCoverage
    >>> cov = TiledCoverage(box(0, 0, 100, 100), n_robots=1, radius=10.0)
    >>> cmap = CoverageMap(cov, grid=2)
    >>> block = cmap.block(np.array([[20.0, 20.0]]))
    >>> block.shape, block[0, 4:].round(3).tolist()   # the nearest work: its own cell's centroid
    ((1, 6), [0.052, 0.052])
    """

    def __init__(self, coverage, grid: int = 8):
        self.grid = g = check_int(grid, "coverage_grid", minimum=1)
        self.coverage = cov = coverage
        x0, y0, x1, y1 = cov.area.bounds
        self._lo = np.array([x0, y0], dtype=float)
        self._span = np.array([x1 - x0, y1 - y0], dtype=float)
        ex = np.linspace(x0, x1, g + 1)
        ey = np.linspace(y0, y1, g + 1)
        ix, iy = np.meshgrid(np.arange(g), np.arange(g), indexing="ij")
        ix, iy = ix.ravel(), iy.ravel()
        cells = np.stack([ex[ix], ey[iy], ex[ix + 1], ey[iy + 1]], axis=1)
        tiles = np.concatenate([cov._tile_lo, cov._tile_hi], axis=1)
        # every (cell, tile) pair whose boxes overlap with positive area
        lo = np.maximum(cells[:, None, :2], tiles[None, :, :2])
        hi = np.minimum(cells[:, None, 2:], tiles[None, :, 2:])
        c, t = np.nonzero(((hi - lo) > 0).all(axis=2) & cov._tile_live[None, :])
        boxes = np.concatenate([lo[c, t], hi[c, t]], axis=1)
        rects = shapely.box(boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3])
        parts = shapely.intersection(rects, cov.coverable)
        coverable = shapely.area(parts)
        keep = coverable > 1e-12 * shapely.area(rects)
        self._cell = c[keep].astype(np.int64)
        self._tile = t[keep].astype(np.int64)
        self._box = np.ascontiguousarray(boxes[keep])
        self._box_area = shapely.area(rects[keep])
        self._piece_coverable = coverable[keep]
        self.cell_coverable = np.bincount(self._cell, weights=self._piece_coverable, minlength=g * g)
        # centroid of each cell's coverable part (area-weighted over its pieces)
        cent = shapely.get_coordinates(shapely.centroid(parts[keep]))
        w = self._piece_coverable
        has = self.cell_coverable > 0
        centre = 0.5 * (cells[:, :2] + cells[:, 2:])
        self.centroids = centre.copy()
        for d in range(2):
            s = np.bincount(self._cell, weights=w * cent[:, d], minlength=g * g)
            self.centroids[has, d] = s[has] / self.cell_coverable[has]
        self._has = has
        self._inv = np.where(has, 1.0 / np.where(has, self.cell_coverable, 1.0), 0.0)
        self._swept_w = np.zeros(len(self._box))  # area of the tile's W (swept or static) in each box
        self._frac = np.zeros(g * g)
        self._no_heading = np.zeros(0)
        self._seen = None  # the tracker's tile-area array last read (a reset replaces it)
        self._seen_area = np.zeros_like(cov._tile_area)

    def fractions(self) -> np.ndarray:
        """Unswept fraction of each cell's coverable area, shape (grid**2,), in [0, 1] (a copy).

        The box's area less the tile geometry's area inside it (the geometry holds the
        never-coverable part too) is the unswept coverable area of a piece; a step
        re-measures only the pieces of the tiles whose swept area changed.
        """
        return self._refresh().copy()

    def _refresh(self) -> np.ndarray:
        cov = self.coverage
        area = cov._tile_area
        full = area is not self._seen
        _fractions(full, area, self._seen_area, self._tile, self._box, self._cell, self._box_area, self._swept_w,
                   self._inv, self._frac, *cov._rings.arrays())
        self._seen = area
        return self._frac

    def block(self, pos: np.ndarray, heading=None) -> np.ndarray:
        """The ``coverage_map`` rows of robots at ``pos`` (k, 2), shape (k, grid**2 + 2).

        ``heading`` (k,) turns the offset to the nearest work into each robot's frame
        (unicycle kinematics); None keeps it world-aligned.
        """
        pos = np.ascontiguousarray(pos, dtype=float).reshape(-1, 2)
        frac = self._refresh()
        out = np.empty((len(pos), self.grid**2 + 2))
        out[:, :-2] = frac
        turn = heading is not None
        h = np.ascontiguousarray(heading, dtype=float).reshape(-1) if turn else self._no_heading
        _offsets(frac, self.centroids, self._span, pos, h, turn, WORK_LEFT, out[:, -2:])
        return out


# Serve these kernels from the prebuilt file where numba's own cache misses (sweep_env.kernel_cache).
kernel_cache.adopt(globals())
