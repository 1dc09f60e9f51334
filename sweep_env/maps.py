"""Work areas: built-in maps, loading from WKT/GeoJSON, and validation.

A work area is a shapely ``Polygon`` whose holes are obstacles, in the map's own
units. This module imports shapely only (never pymunk), so the planner and the
command-line tools can resolve map names without the physics engine.

Examples
--------
>>> from sweep_env.maps import load_area, map_names
>>> area = load_area("kurabayashi1996")
>>> area.bounds
(0.0, 0.0, 200.0, 200.0)
>>> len(area.interiors)
2
>>> "office" in map_names()
True
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import shapely
from shapely import wkt as shapely_wkt
from shapely.geometry import MultiPolygon, Point, Polygon, box, shape

__all__ = [
    "DEFAULT_MAP",
    "builtin_map",
    "load_area",
    "map_names",
    "read_area_file",
    "validate_area",
]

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
    return _single_polygon(area, "office")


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


def _single_polygon(geom, label: str) -> Polygon:
    if isinstance(geom, Polygon):
        return geom
    if isinstance(geom, MultiPolygon) and len(geom.geoms) == 1:
        return geom.geoms[0]
    raise ValueError(
        f"{label}: expected one Polygon (holes are obstacles), got {geom.geom_type} "
        f"with {len(getattr(geom, 'geoms', []))} parts; give each part as its own work area"
    )


def validate_area(area, *, name: str = "area") -> Polygon:
    """Check a work area and return it normalised (outer ring CCW, holes CW).

    Parameters
    ----------
    area : shapely.geometry.Polygon
        The work area; its holes are obstacles.
    name : str
        What to call it in error messages.

    Returns
    -------
    Polygon

    Raises
    ------
    TypeError
        If ``area`` is not a shapely Polygon.
    ValueError
        If it is empty, has non-finite coordinates, zero area, or is invalid
        (self-intersecting rings, holes outside the shell, ...). The message
        gives shapely's reason and how to repair it.
    """
    if isinstance(area, MultiPolygon):
        area = _single_polygon(area, name)
    if not isinstance(area, Polygon):
        raise TypeError(
            f"{name} must be a shapely Polygon whose holes are obstacles, "
            f"got {type(area).__name__}; build one with shapely.geometry.Polygon(shell, holes), "
            "or resolve a map name or WKT/GeoJSON file with sweep_env.maps.load_area(...)"
        )
    if area.is_empty:
        raise ValueError(f"{name} is empty: give a Polygon with at least three distinct corners")
    coords = shapely.get_coordinates(area)
    if not np.isfinite(coords).all():
        raise ValueError(f"{name} has non-finite coordinates (NaN or inf): every vertex must be finite")
    if not area.is_valid:
        reason = shapely.is_valid_reason(area)
        raise ValueError(
            f"{name} is not a valid polygon ({reason}); rings must not cross themselves or each "
            "other and holes must lie inside the shell. shapely.make_valid(area) can repair it"
        )
    if not area.area > 0.0:
        raise ValueError(f"{name} has zero area: its corners are collinear or repeated")
    return shapely.orient_polygons(shapely.normalize(area))


def read_area_file(path: str | os.PathLike) -> Polygon:
    """Read a work area from a WKT (``.wkt``, ``.txt``) or GeoJSON (``.json``, ``.geojson``) file.

    GeoJSON may be a geometry, a Feature, or a FeatureCollection holding one polygon.

    Raises
    ------
    ValueError
        If the file is missing, unreadable or holds no single polygon.
    """
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ValueError(f"cannot read work area file {str(p)!r}: {exc.strerror or exc}") from None
    stripped = text.lstrip()
    if stripped.startswith("{"):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{str(p)!r} is not valid GeoJSON: {exc}") from None
        geom = _geojson_geometry(data, str(p))
    else:
        try:
            geom = shapely_wkt.loads(text)
        except Exception as exc:  # shapely raises its own GEOSException subclasses
            raise ValueError(
                f"{str(p)!r} is neither GeoJSON nor WKT ({exc}); write e.g. "
                "'POLYGON ((0 0, 10 0, 10 10, 0 10, 0 0))'"
            ) from None
    return validate_area(_single_polygon(geom, str(p)), name=f"work area in {str(p)!r}")


def _geojson_geometry(data, label: str):
    if not isinstance(data, dict) or "type" not in data:
        raise ValueError(f"{label}: GeoJSON must be an object with a 'type'")
    kind = data["type"]
    if kind == "FeatureCollection":
        feats = data.get("features") or []
        polys = [f for f in feats if (f.get("geometry") or {}).get("type") in ("Polygon", "MultiPolygon")]
        if len(polys) != 1:
            raise ValueError(
                f"{label}: FeatureCollection must hold exactly one Polygon feature, found {len(polys)}"
            )
        data = polys[0]
        kind = "Feature"
    if kind == "Feature":
        data = data.get("geometry")
        if not data:
            raise ValueError(f"{label}: Feature has no geometry")
    try:
        return shape(data)
    except Exception as exc:
        raise ValueError(f"{label}: cannot read GeoJSON geometry ({exc})") from None


def load_area(spec=DEFAULT_MAP) -> Polygon:
    """Resolve a work area from a built-in name, a file path, WKT text, or a Polygon.

    Parameters
    ----------
    spec : str, os.PathLike or shapely.geometry.Polygon
        A name from :func:`map_names`, a path to a WKT/GeoJSON file, WKT text,
        or a Polygon (validated and normalised).

    Returns
    -------
    Polygon

    Examples
    --------
    >>> load_area("POLYGON ((0 0, 50 0, 50 40, 0 40, 0 0))").area
    2000.0
    """
    if isinstance(spec, (Polygon, MultiPolygon)):
        return validate_area(spec)
    if isinstance(spec, os.PathLike):
        return read_area_file(spec)
    if not isinstance(spec, str):
        raise TypeError(
            f"a work area is a map name, a WKT/GeoJSON path, WKT text or a shapely Polygon, "
            f"got {type(spec).__name__}"
        )
    if spec in _BUILTINS:
        return builtin_map(spec)
    head = spec.lstrip()[:16].upper()
    if head.startswith(("POLYGON", "MULTIPOLYGON")):
        try:
            geom = shapely_wkt.loads(spec)
        except Exception as exc:
            raise ValueError(f"cannot parse WKT work area: {exc}") from None
        return validate_area(_single_polygon(geom, "WKT work area"), name="WKT work area")
    if os.path.exists(spec) or spec.lower().endswith((".wkt", ".json", ".geojson", ".txt")):
        return read_area_file(spec)
    return builtin_map(spec)  # raises with the list of names


def circle_area(radius: float) -> float:
    """Exact disc area, for bounds (polygonised discs are slightly smaller)."""
    return math.pi * radius * radius
