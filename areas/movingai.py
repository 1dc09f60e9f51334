"""MovingAI grid benchmark maps (``.map``) as work areas.

The format of the grid-based path-finding and coverage benchmarks (Sturtevant, "Benchmarks
for Grid-Based Pathfinding", 2012)::

    type octile
    height 4
    width 6
    map
    ......
    .@@...
    .@@.T.
    ......

``.``, ``G`` (ground) and ``S`` (swamp) are passable; ``@``, ``O`` (out of bounds), ``T``
(trees) and ``W`` (water) are not. Row 0 is the TOP of the map; one cell is ``cell_size``
units (default 1), and the cell in row ``i``, column ``j`` is the square
``[j, j + 1] x [height - 1 - i, height - i]`` times ``cell_size``, shifted by ``origin``.
The free cells are traced exactly along the cell edges (:mod:`areas.raster`).

Examples
--------
>>> import tempfile, pathlib
>>> with tempfile.TemporaryDirectory() as d:
...     p = pathlib.Path(d) / "room.map"
...     _ = p.write_text("type octile\\nheight 4\\nwidth 6\\nmap\\n......\\n.@@...\\n.@@.T.\\n......\\n")
...     area = load_movingai(p)
>>> area.area, len(area.interiors), area.bounds
(19.0, 2, (0.0, 0.0, 6.0, 4.0))
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from shapely.geometry import Polygon

from .checks import check_number
from .raster import GridFrame, grid_area

__all__ = ["PASSABLE", "BLOCKED", "load_movingai", "read_movingai"]

#: Terrain characters a robot may cross, and those it may not.
PASSABLE = ".GS"
BLOCKED = "@OTW"


def read_movingai(path: str | os.PathLike) -> np.ndarray:
    """The passable cells of a MovingAI ``.map`` file, row 0 at the top.

    Returns
    -------
    ndarray of bool, shape (height, width)

    Raises
    ------
    ValueError
        If the file is missing or unreadable, its header lacks ``type``, ``height``, ``width``
        or ``map``, a size is not a positive integer, a row has the wrong length, there are
        too few rows, or a character is not a MovingAI terrain; the message names the file
        and the line.
    """
    p = Path(path)
    try:
        lines = p.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read MovingAI map {str(p)!r}: {getattr(exc, 'strerror', None) or exc}") from None
    header: dict[str, str] = {}
    body = None
    for n, line in enumerate(lines):
        words = line.split()
        if not words:
            continue
        if words[0].lower() == "map" and len(words) == 1:
            body = n + 1
            break
        if len(words) != 2 or words[0].lower() not in ("type", "height", "width"):
            raise ValueError(f"{str(p)!r} line {n + 1}: expected 'type T', 'height H', 'width W' or 'map', "
                             f"got {line!r}")
        header[words[0].lower()] = words[1]
    for field in ("type", "height", "width"):
        if field not in header:
            raise ValueError(f"{str(p)!r}: the header has no '{field}' line; a MovingAI map starts with "
                             "'type octile', 'height H', 'width W', 'map'")
    if body is None:
        raise ValueError(f"{str(p)!r}: no 'map' line after the header")
    size = {}
    for field in ("height", "width"):
        try:
            size[field] = int(header[field])
        except ValueError:
            size[field] = 0
        if size[field] <= 0:
            raise ValueError(f"{str(p)!r}: field '{field}' must be a positive integer, got {header[field]!r}")
    h, w = size["height"], size["width"]
    rows = lines[body:body + h]
    if len(rows) < h:
        raise ValueError(f"{str(p)!r}: field 'height' says {h} rows, the map has {len(rows)}")
    rows = [r.rstrip("\r\n") for r in rows]
    for n, r in enumerate(rows):
        if len(r) != w:
            raise ValueError(f"{str(p)!r} line {body + n + 1}: field 'width' says {w} cells, the row has {len(r)}")
    grid = np.array([list(r) for r in rows])
    known = np.isin(grid, list(PASSABLE + BLOCKED))
    if not known.all():
        i, j = map(int, np.argwhere(~known)[0])
        raise ValueError(f"{str(p)!r} line {body + i + 1}, column {j + 1}: {str(grid[i, j])!r} is not a MovingAI "
                         f"terrain (passable {PASSABLE!r}, blocked {BLOCKED!r})")
    return np.isin(grid, list(PASSABLE))


def load_movingai(path: str | os.PathLike, *, cell_size: float = 1.0, origin=(0.0, 0.0), seed_point=None,
                  min_feature: float = 0.0, inflate: float = 0.0, smooth: bool = False) -> Polygon:
    """A MovingAI map's passable cells as one work area.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.map`` file.
    cell_size : float
        Side of one cell in map units (default 1).
    origin : (float, float)
        Where the map's bottom-left corner lies (default (0, 0)).
    seed_point : (float, float), optional
        Keep the passable component containing this point; by default the largest.
    min_feature : float
        Specks (connected blocked or passable cells whose bounding box is less than
        ``min_feature`` cells both wide and high) dropped; default 0 keeps every cell, since
        a benchmark map's single trees and rocks are real.
    inflate : float
        Map units by which blocked cells and the map's border are grown (default 0).
    smooth : bool
        Simplify within one cell without leaving the passable cells (default False: the
        exact staircase).

    Returns
    -------
    Polygon

    Raises
    ------
    ValueError
        For a bad file (see :func:`read_movingai`), no passable cell, or ``seed_point``
        outside the passable cells.
    """
    cell_size = check_number(cell_size, "cell_size")
    try:
        ox, oy = origin
    except (TypeError, ValueError):
        raise TypeError(f"origin must be a point (x, y), got {origin!r}") from None
    frame = GridFrame(cell_size, origin=(ox, oy))
    return grid_area(read_movingai(path), frame, seed_point=seed_point, min_feature=min_feature,
                     inflate=inflate, smooth=smooth, label=str(path))
