"""Loading work areas: a built-in name, a WKT or GeoJSON file, WKT text, or a Polygon.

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

__all__ = ["load_area", "read_area_file"]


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
