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

import numpy as np
import shapely
from numba import njit

from areas.checks import check_int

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
def _swept_in_boxes(which, piece_tile, piece_box, out, xy, ring_start, ring_len, ring_box, tile_first, tile_count):
    """``out[p]`` = area of tile ``piece_tile[p]``'s region inside ``piece_box[p]``, for ``p`` in ``which``."""
    for p in which:
        out[p] = region_in_box(piece_tile[p], piece_box[p], xy, ring_start, ring_len, ring_box,
                               tile_first, tile_count)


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
        self._by_tile = {}
        for p, tt in enumerate(self._tile.tolist()):
            self._by_tile.setdefault(tt, []).append(p)
        self._by_tile = {tt: np.array(ps, dtype=np.int64) for tt, ps in self._by_tile.items()}
        self._swept_w = np.zeros(len(self._box))  # area of the tile's W (swept or static) in each box
        self._seen = None  # the tracker's tile-area array last read (a reset replaces it)
        self._seen_area = None

    def _refresh(self) -> None:
        cov = self.coverage
        area = cov._tile_area
        if area is not self._seen:
            which = np.arange(len(self._box), dtype=np.int64)
        else:
            changed = np.flatnonzero(area != self._seen_area)
            if not changed.size:
                return
            got = [self._by_tile[t] for t in changed.tolist() if t in self._by_tile]
            if not got:
                self._seen_area = area.copy()
                return
            which = np.concatenate(got)
        _swept_in_boxes(which, self._tile, self._box, self._swept_w, *cov._rings.arrays())
        self._seen = area
        self._seen_area = area.copy()

    def fractions(self) -> np.ndarray:
        """Unswept fraction of each cell's coverable area, shape (grid**2,), in [0, 1].

        The box's area less the tile geometry's area inside it (the geometry holds the
        never-coverable part too) is the unswept coverable area of a piece.
        """
        self._refresh()
        left = np.maximum(self._box_area - self._swept_w, 0.0)
        per_cell = np.bincount(self._cell, weights=left, minlength=self.grid**2)
        # two area computations (shapely's once, the rings' now) differ by round-off: a fresh
        # cell reads 1, not 0.9999999999999999
        return np.round(np.minimum(per_cell * self._inv, 1.0), 12)

    def block(self, pos: np.ndarray, heading=None) -> np.ndarray:
        """The ``coverage_map`` rows of robots at ``pos`` (k, 2), shape (k, grid**2 + 2).

        ``heading`` (k,) turns the offset to the nearest work into each robot's frame
        (unicycle kinematics); None keeps it world-aligned.
        """
        pos = np.asarray(pos, dtype=float).reshape(-1, 2)
        frac = self.fractions()
        k = len(pos)
        out = np.empty((k, self.grid**2 + 2))
        out[:, :-2] = frac
        work = np.flatnonzero(frac >= WORK_LEFT)
        if not work.size:
            out[:, -2:] = 0.0
            return out
        d = self.centroids[work][None, :, :] - pos[:, None, :]  # (k, w, 2)
        near = np.argmin((d * d).sum(axis=2), axis=1)
        off = d[np.arange(k), near] / self._span
        if heading is not None:
            c, s = np.cos(heading), np.sin(heading)
            off = np.stack([c * off[:, 0] + s * off[:, 1], -s * off[:, 0] + c * off[:, 1]], axis=1)
        out[:, -2:] = np.clip(off, -1.0, 1.0)
        return out
