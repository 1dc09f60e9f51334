"""Loading work areas: a built-in name, a WKT, GeoJSON, ROS map or MovingAI file, WKT text, or a Polygon.

Examples
--------
>>> load_area("POLYGON ((0 0, 50 0, 50 40, 0 40, 0 0))").area
2000.0
>>> load_area("cross").bounds
(0.0, 0.0, 180.0, 180.0)
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from shapely import wkt as shapely_wkt
from shapely.geometry import MultiPolygon, Polygon, shape

from .builtin import DEFAULT_MAP, builtin_map, map_names
from .validation import single_polygon, validate_area

__all__ = ["GRID_SUFFIXES", "load_area", "read_area_file"]

#: File suffixes of grid maps, which take options (see :func:`load_area`).
GRID_SUFFIXES = (".yaml", ".yml", ".map")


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
    return validate_area(single_polygon(geom, str(p)), name=f"work area in {str(p)!r}")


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


def load_area(spec=DEFAULT_MAP, **options) -> Polygon:
    """Resolve a work area from a built-in name, a file path, WKT text, or a Polygon.

    Parameters
    ----------
    spec : str, os.PathLike or shapely.geometry.Polygon
        A name from :func:`map_names`; a path to a WKT/GeoJSON file, a ROS map_server YAML
        file (``.yaml``/``.yml``, beside its PGM/PNG image; :mod:`areas.rosmap`) or a MovingAI
        grid map (``.map``; :mod:`areas.movingai`); WKT text; or a Polygon (validated and
        normalised).
    **options
        Only for grid maps (``.yaml``, ``.yml``, ``.map``):

        - ``seed_point=(x, y)``: keep the free component containing this map-frame point
          (default: the largest);
        - ``min_feature``: specks smaller than this many pixels/cells across dropped (default 3
          for a ROS map, 0 for a MovingAI map);
        - ``inflate``: grow obstacles by this distance in map units (default 0);
        - ``smooth``: simplify within one pixel without leaving the free pixels (default
          False: the exact staircase along pixel edges);
        - ``cell_size``, ``origin``: a MovingAI map's cell side and bottom-left corner.

    Returns
    -------
    Polygon

    Raises
    ------
    TypeError
        If ``spec`` is of another type, or options are given for anything but a grid map
        (or an option the format does not take).
    ValueError
        If the file or text cannot be read as a work area.

    Examples
    --------
    >>> load_area("POLYGON ((0 0, 50 0, 50 40, 0 40, 0 0))").area
    2000.0
    >>> load_area("cross", inflate=1.0)
    Traceback (most recent call last):
    ...
    TypeError: options (inflate) apply to grid map files (.yaml, .yml, .map) only, not to 'cross'
    """
    if isinstance(spec, (str, os.PathLike)) and str(spec).lower().endswith(GRID_SUFFIXES):
        return _load_grid_map(spec, options)
    if options:
        shown = spec if isinstance(spec, (str, os.PathLike)) and len(str(spec)) < 80 else type(spec).__name__
        raise TypeError(
            f"options ({', '.join(sorted(options))}) apply to grid map files ({', '.join(GRID_SUFFIXES)}) only, "
            f"not to {str(shown)!r}"
        )
    if isinstance(spec, (Polygon, MultiPolygon)):
        return validate_area(spec)
    if isinstance(spec, os.PathLike):
        return read_area_file(spec)
    if not isinstance(spec, str):
        raise TypeError(
            f"a work area is a map name, a WKT/GeoJSON/ROS map/MovingAI path, WKT text or a shapely Polygon, "
            f"got {type(spec).__name__}"
        )
    if spec in map_names():
        return builtin_map(spec)
    head = spec.lstrip()[:16].upper()
    if head.startswith(("POLYGON", "MULTIPOLYGON")):
        try:
            geom = shapely_wkt.loads(spec)
        except Exception as exc:
            raise ValueError(f"cannot parse WKT work area: {exc}") from None
        return validate_area(single_polygon(geom, "WKT work area"), name="WKT work area")
    if os.path.exists(spec) or spec.lower().endswith((".wkt", ".json", ".geojson", ".txt")):
        return read_area_file(spec)
    return builtin_map(spec)  # raises with the list of names


_GRID_OPTIONS = {
    "ros": ("seed_point", "min_feature", "inflate", "smooth"),
    "movingai": ("cell_size", "origin", "seed_point", "min_feature", "inflate", "smooth"),
}


def _load_grid_map(spec, options: dict) -> Polygon:
    kind = "movingai" if str(spec).lower().endswith(".map") else "ros"
    unknown = sorted(set(options) - set(_GRID_OPTIONS[kind]))
    if unknown:
        what = "a MovingAI .map file" if kind == "movingai" else "a ROS map YAML file"
        raise TypeError(
            f"unknown option(s) {', '.join(unknown)} for {what}; it takes {', '.join(_GRID_OPTIONS[kind])}"
        )
    if kind == "movingai":
        from .movingai import load_movingai

        return load_movingai(spec, **options)
    from .rosmap import load_rosmap

    return load_rosmap(spec, **options)
