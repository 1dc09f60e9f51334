"""The built-in work areas: the paper's maps and a few rooms, halls and a warehouse.

A work area is a shapely ``Polygon`` whose holes are obstacles, in the map's own
units. Every built-in map is returned normalised (outer ring CCW, holes CW).

Examples
--------
>>> area = builtin_map("kurabayashi1996")
>>> area.bounds
(0.0, 0.0, 200.0, 200.0)
>>> len(area.interiors)
2
>>> "office" in map_names()
True
"""

from __future__ import annotations

from collections.abc import Callable

import shapely
from shapely.geometry import Point, Polygon, box

from .validation import single_polygon

__all__ = ["DEFAULT_MAP", "SMALL_MAPS", "builtin_map", "map_names"]

DEFAULT_MAP = "kurabayashi1996"

# Circles are polygonised with this many segments per quarter so that maps are
# identical whichever shapely buffer entry point built them.
_PILLAR_QUAD_SEGS = 8


def _kurabayashi1996() -> Polygon:
    """Reconstruction of the paper's Fig. 10: 200 x 200 with a triangle and a square."""
    triangle = [(62.0, 118.0), (98.0, 118.0), (80.0, 148.0)]
    square = [(106.0, 62.0), (136.0, 62.0), (136.0, 92.0), (106.0, 92.0)]
    return Polygon(
        [(0.0, 0.0), (200.0, 0.0), (200.0, 200.0), (0.0, 200.0)], holes=[triangle, square]
    )


def _cross() -> Polygon:
    """The paper's Fig. 6: a cross of five 60 x 60 squares (180 x 180 overall)."""
    s = 60.0
    return Polygon(
        [
            (s, 0), (2 * s, 0), (2 * s, s), (3 * s, s), (3 * s, 2 * s), (2 * s, 2 * s),
            (2 * s, 3 * s), (s, 3 * s), (s, 2 * s), (0, 2 * s), (0, s), (s, s),
        ]
    )


def _l_room() -> Polygon:
    """An L-shaped room, 200 x 200 with the upper-right 110 x 110 quarter missing."""
    return Polygon([(0, 0), (200, 0), (200, 90), (90, 90), (90, 200), (0, 200)])


def _office() -> Polygon:
    """A 300 x 200 office: a 48-wide corridor across the middle and four rooms.

    Walls are 6 thick; each room opens onto the corridor through one doorway
    50 wide, so the free space stays connected for sweep radii below 22.
    """
    outer = box(0, 0, 300, 200)
    t = 6.0
    walls = [
        # lower corridor wall (y 70..76), doorways at x 40..90 and 190..240
        box(0, 70, 40, 70 + t), box(90, 70, 190, 70 + t), box(240, 70, 300, 70 + t),
        # upper corridor wall (y 124..130), doorways at x 60..110 and 200..250
        box(0, 124, 60, 124 + t), box(110, 124, 200, 124 + t), box(250, 124, 300, 124 + t),
        # room dividers
        box(147, 0, 147 + t, 70), box(147, 130, 147 + t, 200),
    ]
    area = outer.difference(shapely.union_all(walls))
    return single_polygon(area, "office")


def _pillar_hall() -> Polygon:
    """A 300 x 200 hall with a 4 x 3 grid of round pillars of radius 10."""
    pillars = [
        Point(x, y).buffer(10.0, quad_segs=_PILLAR_QUAD_SEGS)
        for x in (60.0, 120.0, 180.0, 240.0)
        for y in (50.0, 100.0, 150.0)
    ]
    return Polygon(
        [(0, 0), (300, 0), (300, 200), (0, 200)],
        holes=[p.exterior.coords for p in pillars],
    )


def _warehouse() -> Polygon:
    """A 1200 x 800 warehouse with 30 shelf rows (two blocks of 15) and a cross aisle."""
    shelves = []
    pitch = 1200.0 / 16.0
    for i in range(1, 16):
        x = i * pitch - 7.5
        shelves.append(box(x, 80.0, x + 15.0, 370.0).exterior.coords)
        shelves.append(box(x, 430.0, x + 15.0, 720.0).exterior.coords)
    return Polygon([(0, 0), (1200, 0), (1200, 800), (0, 800)], holes=shelves)


_BUILTINS: dict[str, Callable[[], Polygon]] = {
    "kurabayashi1996": _kurabayashi1996,
    "cross": _cross,
    "l_room": _l_room,
    "office": _office,
    "pillar_hall": _pillar_hall,
    "warehouse": _warehouse,
}

#: Built-in maps small enough for quick comparisons (the warehouse is for scaling).
SMALL_MAPS = ("kurabayashi1996", "cross", "l_room", "office", "pillar_hall")


def map_names() -> list[str]:
    """Names of the built-in maps, in a stable order."""
    return list(_BUILTINS)


def builtin_map(name: str) -> Polygon:
    """Return the built-in work area ``name``.

    Raises
    ------
    ValueError
        If ``name`` is not a built-in map; the message lists the names.
    """
    try:
        builder = _BUILTINS[name]
    except KeyError:
        raise ValueError(
            f"unknown map {name!r}: use one of {', '.join(_BUILTINS)}, "
            "or a path to a WKT/GeoJSON file"
        ) from None
    return shapely.orient_polygons(shapely.normalize(builder()))
