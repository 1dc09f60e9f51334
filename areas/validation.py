"""Validation of work areas: one Polygon, finite, valid, of positive area, normalised.

Examples
--------
>>> from shapely.geometry import Polygon
>>> validate_area(Polygon([(0, 0), (0, 10), (10, 10), (10, 0)])).exterior.is_ccw
True
>>> validate_area(Polygon([(0, 0), (10, 10), (10, 0), (0, 10)]))  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ValueError: area is not a valid polygon (Self-intersection[5 5]); rings must not cross ...
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

__all__ = ["single_polygon", "validate_area"]


def single_polygon(geom, label: str) -> Polygon:
    """``geom`` as one Polygon (a MultiPolygon of one part is unwrapped), else a clear ValueError."""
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
        area = single_polygon(area, name)
    if not isinstance(area, Polygon):
        raise TypeError(
            f"{name} must be a shapely Polygon whose holes are obstacles, "
            f"got {type(area).__name__}; build one with shapely.geometry.Polygon(shell, holes), "
            "or resolve a map name or WKT/GeoJSON file with areas.load_area(...)"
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
