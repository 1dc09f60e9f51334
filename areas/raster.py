"""Free cells of a grid map as a work area: the exact staircase of free pixel squares, cleaned up.

Both grid formats (ROS occupancy grids in :mod:`areas.rosmap`, MovingAI ``.map`` files in
:mod:`areas.movingai`) come down to a boolean image of free cells. This module turns that
image into one shapely Polygon with holes in the map frame, in named steps:

1. :func:`free_faces`: the boundary between free and non-free cells, traced along the cell
   edges, cut into the faces of the plane it bounds (``shapely.polygonize``); the free faces
   are the free components, each exactly the union of its cell squares (the *staircase*).
   Free cells that touch only at a corner are different components: no disc passes there.
2. specks smaller than ``min_feature`` cells (a component whose bounding box is less than
   ``min_feature`` cells both wide and high) are dropped: free specks are discarded and
   obstacle specks (holes, including unknown cells) are filled, as sensor noise is;
3. ``smooth``: each component simplified within one cell by chords that stay inside the
   free cells, then cut with its own staircase, so that it never leaves them;
4. ``inflate``: obstacles grown by a distance in map units, as a costmap's inflation layer
   does (the free space eroded, with round corners); the map's border counts as an obstacle;
5. one free component kept: the one containing ``seed_point``, or else the largest;
6. the cell frame mapped to the map frame (:class:`GridFrame`: cell size, origin, yaw) and the
   result validated.

All the steps before the last work in cell units near the origin, so a map whose origin is
far from 0 (map-frame or UTM-like coordinates) is traced exactly as one at the origin; only
the final affine map adds the offset.

The cell frame: column ``j`` and row ``i`` of an image with ``rows`` rows (row 0 at the
TOP) is the square ``[j, j + 1] x [rows - 1 - i, rows - i]``, so y grows upward.

Examples
--------
>>> import numpy as np
>>> free = np.ones((4, 6), bool)
>>> free[1:3, 2:4] = False                      # a 2 x 2 pillar
>>> area = grid_area(free, GridFrame(0.5))
>>> area.area, len(area.interiors), area.bounds
(5.0, 1, (0.0, 0.0, 3.0, 2.0))
>>> grid_area(free, GridFrame(0.5), min_feature=3).area  # the pillar is a speck here
6.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.affinity import affine_transform
from shapely.geometry import Point, Polygon

from .checks import check_bool, check_number
from .region import QUAD_SEGS
from .validation import validate_area

__all__ = ["GridFrame", "free_faces", "grid_area"]


@dataclass(frozen=True)
class GridFrame:
    """Where a grid's cells lie in the map frame.

    Parameters
    ----------
    resolution : float
        Side of one cell in map units (metres per pixel for a ROS map).
    origin : (float, float)
        Map-frame position of the lower-left corner of the grid (the bottom-left corner of
        the image), as a ROS map's ``origin[:2]``.
    yaw : float
        Rotation of the grid about ``origin``, radians counter-clockwise (``origin[2]``).

    Examples
    --------
    >>> f = GridFrame(0.05, origin=(10.0, -2.0))
    >>> f.to_map(np.array([[0.0, 0.0], [20.0, 100.0]])).tolist()
    [[10.0, -2.0], [11.0, 3.0]]
    """

    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0

    def __post_init__(self):
        check_number(self.resolution, "GridFrame.resolution")
        ox, oy = (check_number(v, "GridFrame.origin", positive=False) for v in self.origin)
        object.__setattr__(self, "origin", (ox, oy))
        object.__setattr__(self, "yaw", check_number(self.yaw, "GridFrame.yaw", positive=False))

    @property
    def affine(self) -> tuple[float, float, float, float, float, float]:
        """The cell-to-map map as shapely's ``[a, b, d, e, xoff, yoff]``."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        if self.yaw == 0.0:
            c, s = 1.0, 0.0
        r = self.resolution
        return (r * c, -r * s, r * s, r * c, self.origin[0], self.origin[1])

    def to_map(self, uv: np.ndarray) -> np.ndarray:
        """Cell-frame points ``(u, v)`` (shape (n, 2)) to map-frame points."""
        a, b, d, e, x0, y0 = self.affine
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        return np.column_stack([a * uv[:, 0] + b * uv[:, 1] + x0, d * uv[:, 0] + e * uv[:, 1] + y0])

    def to_cells(self, xy: np.ndarray) -> np.ndarray:
        """Map-frame points (shape (n, 2)) to the cell frame (the inverse of :meth:`to_map`)."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = xy[:, 0] - self.origin[0], xy[:, 1] - self.origin[1]
        return np.column_stack([c * dx + s * dy, -s * dx + c * dy]) / self.resolution


def _runs(edges: np.ndarray, breaks: np.ndarray):
    """Maximal runs of True along axis 1 of ``edges`` (n, m), also cut at ``breaks`` (n, m + 1).

    Returns (line, start, end) with the run covering edge indices ``start .. end - 1``.
    """
    before = np.zeros_like(edges)
    before[:, 1:] = edges[:, :-1]
    after = np.zeros_like(edges)
    after[:, :-1] = edges[:, 1:]
    line, start = np.nonzero(edges & (~before | breaks[:, :-1]))
    _, last = np.nonzero(edges & (~after | breaks[:, 1:]))
    return line, start, last + 1


def free_faces(free: np.ndarray) -> list[Polygon]:
    """The free components of a boolean grid as exact staircase polygons in the cell frame.

    Each polygon is the union of one 4-connected set of free cells (cells that touch only at
    a corner are not connected); its holes are the non-free cells it surrounds. The boundary
    is traced along cell edges with numpy, cut into maximal straight pieces that meet only at
    their ends (a piece is also cut where four boundary edges meet, at a checkerboard
    corner), and ``shapely.polygonize`` builds the faces; the free ones are kept. All
    coordinates are integers, so the polygons and their areas are exact.

    Parameters
    ----------
    free : ndarray of bool, shape (rows, cols)
        True where a cell is free; row 0 is the top of the map.

    Returns
    -------
    list of Polygon
        In the cell frame (see the module docstring), largest first; empty if no cell is free.

    Examples
    --------
    >>> free = np.array([[1, 1, 0], [1, 0, 1]], bool)
    >>> [(p.area, p.bounds) for p in free_faces(free)]
    [(3.0, (0.0, 0.0, 2.0, 2.0)), (1.0, (2.0, 0.0, 3.0, 1.0))]
    """
    free = np.asarray(free, dtype=bool)
    rows, cols = free.shape
    if not free.any():
        return []
    f = np.zeros((rows + 2, cols + 2), dtype=bool)
    f[1:-1, 1:-1] = free
    horizontal = f[1:, 1:-1] != f[:-1, 1:-1]  # (rows + 1, cols): the edge above image row i, cells j..j+1
    vertical = f[1:-1, 1:] != f[1:-1, :-1]  # (rows, cols + 1): the edge left of column j, row i
    nw, ne, sw, se = f[:-1, :-1], f[:-1, 1:], f[1:, :-1], f[1:, 1:]
    checker = (nw == se) & (ne == sw) & (nw != ne)  # (rows + 1, cols + 1) corners where 4 edges meet
    line, s, e = _runs(horizontal, checker)
    y = (rows - line).astype(float)
    h_pieces = np.stack([np.column_stack([s, y]), np.column_stack([e, y])], axis=1)
    line, s, e = _runs(vertical.T, checker.T)
    x = line.astype(float)
    v_pieces = np.stack([np.column_stack([x, rows - s]), np.column_stack([x, rows - e])], axis=1)
    pieces = shapely.linestrings(np.concatenate([h_pieces, v_pieces]).astype(float))
    faces = shapely.get_parts(shapely.polygonize(pieces))
    # a point strictly inside a face lies in a cell of that face (or on an edge or corner
    # between cells of it), so that cell says whether the face is free
    inside = shapely.get_coordinates(shapely.point_on_surface(faces))
    col = np.clip(np.floor(inside[:, 0]).astype(np.int64), 0, cols - 1)
    row = np.clip(rows - 1 - np.floor(inside[:, 1]).astype(np.int64), 0, rows - 1)
    kept = faces[free[row, col]]
    return sorted(kept, key=lambda p: -p.area)


def _small(bounds: np.ndarray, min_feature: float) -> np.ndarray:
    """Whether each bounding box (n, 4) is less than ``min_feature`` both wide and high."""
    bounds = np.asarray(bounds, dtype=float).reshape(-1, 4)
    return ((bounds[:, 2] - bounds[:, 0]) < min_feature) & ((bounds[:, 3] - bounds[:, 1]) < min_feature)


def _fill_specks(face: Polygon, min_feature: float) -> Polygon:
    holes = list(face.interiors)
    if not holes:
        return face
    keep = ~_small(shapely.bounds(holes), min_feature)
    if keep.all():
        return face
    return Polygon(face.exterior, [h for h, k in zip(holes, keep, strict=True) if k])


def _inner_simplify(ring: np.ndarray, face, tolerance: float, window: int = 64) -> np.ndarray:
    """Simplify a closed ring by chords that ``face`` covers, each within ``tolerance`` of what it drops.

    Greedy: from each kept vertex, the chord goes to the farthest of the next ``window``
    vertices such that every vertex it drops is within ``tolerance`` of it and the chord lies
    in ``face`` (the candidates are tested together, vectorised). On a staircase such chords
    join its inner corners and cut its outer ones. Every point of the old ring is within
    ``tolerance`` of the new one.
    """
    n = len(ring) - 1
    if n <= 4:
        return ring
    kept = [0]
    i = 0
    while i < n:
        last = min(i + window, n)
        js = np.arange(i + 2, last + 1)
        if len(js) == 0:
            kept.append(last)
            break
        a = ring[i]
        ab = ring[js] - a                                   # (m, 2) chords
        mid = ring[i + 1:last] - a                          # (w, 2) the vertices they may drop
        L2 = np.einsum("ij,ij->i", ab, ab)
        t = np.clip((ab @ mid.T) / np.where(L2 > 0, L2, 1.0)[:, None], 0.0, 1.0)   # (m, w)
        off = mid[None, :, :] - t[:, :, None] * ab[:, None, :]
        d = np.hypot(off[..., 0], off[..., 1])
        dropped = np.arange(i + 1, last)[None, :] < js[:, None]
        near = np.where(dropped, d, 0.0).max(axis=1) <= tolerance
        ok = np.zeros(len(js), dtype=bool)
        if near.any():
            chords = shapely.linestrings(np.stack([np.broadcast_to(a, (near.sum(), 2)), ring[js[near]]], axis=1))
            ok[near] = shapely.covers(face, chords)
        i = int(js[ok][-1]) if ok.any() else i + 1
        kept.append(i)
    return ring[kept]


#: How far (in cells) a smoothed boundary may stray from the staircase. Half a cell cannot
#: be reached inside the free cells: a chord inside them that skips a staircase's outer
#: corner passes 1/sqrt(2) cell from it (a unit step), and k/sqrt(1 + k^2) < 1 cell for a
#: step of 1 by k. One cell lets every staircase, of any slope, become straight.
SMOOTH_TOLERANCE = 1.0


def _smooth(face: Polygon) -> list[Polygon]:
    """``face`` simplified within :data:`SMOOTH_TOLERANCE` cells without leaving it.

    Each ring is simplified by :func:`_inner_simplify` (chords inside the face). The shell
    shrinks and the holes grow, so the result is the new shell minus the new holes, cut with
    ``face`` itself: the overlay makes it valid and inside the free cells exactly, even where a
    grown hole meets the wall in a narrow place (which may cut a corner off, so the Hausdorff
    distance to the staircase can reach sqrt(2) cells there).
    """
    shapely.prepare(face)

    def simple(ring):
        coords = np.asarray(ring.coords)
        new = _inner_simplify(coords, face, SMOOTH_TOLERANCE)
        if len(new) < 4:
            return shapely.polygons(coords)
        poly = shapely.polygons(new)
        # a chord may end where the next one turns back along it (a spike of no area): the
        # "structure" rebuild keeps the enclosed area and drops what collapsed
        return poly if poly.is_valid else shapely.make_valid(poly, method="structure", keep_collapsed=False)

    shell = simple(face.exterior)
    holes = [simple(h) for h in face.interiors]
    smooth = shapely.difference(shell, shapely.union_all(holes)) if holes else shell
    # the overlay leaves a vertex wherever it met a staircase corner on a straight line
    return [shapely.simplify(p, 0.0) for p in shapely.get_parts(shapely.intersection(smooth, face))
            if isinstance(p, Polygon) and p.area > 0]


def _polygons(geom) -> list[Polygon]:
    return [p for p in shapely.get_parts(geom) if isinstance(p, Polygon) and not p.is_empty]


def grid_area(free: np.ndarray, frame: GridFrame, *, seed_point=None, min_feature: float = 0.0,
              inflate: float = 0.0, smooth: bool = False, label: str = "grid map") -> Polygon:
    """The free space of a boolean grid as one work area in the map frame.

    Parameters
    ----------
    free : ndarray of bool, shape (rows, cols)
        True where a cell is free (row 0 at the top).
    frame : GridFrame
        Cell size, origin and yaw of the grid in the map frame.
    seed_point : (float, float), optional
        A map-frame point: the free component containing it is kept. By default the largest
        component (by area) is kept.
    min_feature : float
        Size in cells: a connected speck of free or non-free cells whose bounding box is less
        than ``min_feature`` cells both wide and high is dropped (free specks discarded,
        obstacle and unknown specks filled as free). 0 keeps everything. Long thin walls are
        never specks, however thin.
    inflate : float
        Distance in map units by which obstacles (and the map's border) are grown before the
        component is chosen, as a costmap's inflation radius; 0 for none.
    smooth : bool
        False: the exact staircase along cell edges. True: each ring simplified greedily by
        chords that lie inside the free cells (tested with ``covers`` on the staircase) and
        pass within one cell (:data:`SMOOTH_TOLERANCE`) of every vertex they drop, so the
        staircase's outer corners are cut and its inner corners kept; the result is then cut
        with the staircase by a GEOS overlay, so it is inside the free cells by construction.
        (Half a cell is out of reach inside the free cells: the straightest chord past a
        unit step's outer corner is 1/sqrt(2) cell from it.)
    label : str
        What to call the map in messages (its file name).

    Returns
    -------
    Polygon
        Validated and normalised (outer ring CCW, holes CW); holes are obstacles.

    Raises
    ------
    ValueError
        If no cell is free, nothing is left after ``min_feature`` or ``inflate``, or
        ``seed_point`` is not in the free space; the message names ``label``.

    Examples
    --------
    >>> free = np.zeros((3, 8), bool)
    >>> free[:, :3] = free[:, 4:] = True           # two rooms, the left one smaller
    >>> grid_area(free, GridFrame(1.0)).bounds
    (4.0, 0.0, 8.0, 3.0)
    >>> grid_area(free, GridFrame(1.0), seed_point=(1.5, 1.5)).bounds
    (0.0, 0.0, 3.0, 3.0)
    """
    free = np.asarray(free)
    if free.ndim != 2 or free.dtype != bool:
        raise TypeError(f"{label}: the free cells must be a 2-D boolean array, got {free.dtype} of shape {free.shape}")
    min_feature = check_number(min_feature, "min_feature", minimum=0.0)
    inflate = check_number(inflate, "inflate", minimum=0.0)
    smooth = check_bool(smooth, "smooth")
    seed = None
    if seed_point is not None:
        try:
            sx, sy = seed_point
        except (TypeError, ValueError):
            raise TypeError(f"seed_point must be a point (x, y) in the map frame, got {seed_point!r}") from None
        seed = Point(frame.to_cells(np.array([[check_number(sx, "seed_point x", positive=False),
                                                check_number(sy, "seed_point y", positive=False)]]))[0])

    faces = free_faces(free)
    if not faces:
        raise ValueError(f"{label}: no free cell in the map (free space is empty)")
    if min_feature > 0:
        big = ~_small(shapely.bounds(faces), min_feature)
        if not big.any():
            raise ValueError(
                f"{label}: every free region is a speck smaller than min_feature={min_feature:g} cells; "
                "lower min_feature"
            )
        faces = [_fill_specks(p, min_feature) for p, b in zip(faces, big, strict=True) if b]
    if smooth:
        faces = [q for p in faces for q in _smooth(p)]
    if inflate > 0:
        grown = inflate / frame.resolution
        faces = [q for p in faces for q in _polygons(shapely.buffer(p, -grown, quad_segs=QUAD_SEGS))]
        if not faces:
            raise ValueError(
                f"{label}: no free space is left after inflate={inflate:g}: every free region is at most "
                f"{2 * inflate:g} wide; lower inflate"
            )
    if seed is None:
        chosen = max(faces, key=lambda p: p.area)
    else:
        hits = [p for p in faces if p.covers(seed)]
        if not hits:
            gap = min(p.distance(seed) for p in faces) * frame.resolution
            raise ValueError(
                f"{label}: seed_point {tuple(seed_point)} is not in the free space (after min_feature and inflate); "
                f"the nearest free region is {gap:.3g} map units away"
            )
        chosen = hits[0]
    return validate_area(affine_transform(chosen, frame.affine), name=f"free space of {label}")
