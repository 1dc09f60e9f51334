"""A local frame for maps far from the origin: work near (0, 0), report in map coordinates.

A map in UTM or world coordinates (x ~ 500000, y ~ 4000000) keeps only about nine
decimal digits of room below the metre in a float: tolerances of the planner and the
environment that are relative to r (1e-9 r, 1e-12 of a length) fall below the spacing
of the floats there, and results drift (a 20 x 10 m room gave a tour 8 % longer at
(5e5, 4e6) than at the origin). The planner and the environment therefore run in a
*local frame*: the map shifted by an origin near its lower-left corner, and shift
everything they report back.

The origin is the map's lower-left bounding-box corner. Every coordinate is then within
a factor of two of the origin's, so ``x - origin`` is exact (Sterbenz's lemma): the
local map is the map at the origin up to what its input coordinates already lost, and
a map moved by any amount from the origin to where its coordinates are exact (e.g. a
whole number of metres) is bit for bit the map at the origin again, planned and
simulated the same. A map whose coordinates are within :data:`FAR` times its extent of
the origin keeps the identity frame (no copy, the results of before).

Examples
--------
>>> from shapely.geometry import box
>>> f = LocalFrame.of(box(500000, 4000000, 500020, 4000010))
>>> f.origin, f.to_local(box(500000, 4000000, 500020, 4000010)).bounds
((500000.0, 4000000.0), (0.0, 0.0, 20.0, 10.0))
>>> f.points_to_map([[1.5, 2.0]]).tolist()
[[500001.5, 4000002.0]]
>>> LocalFrame.of(box(0, 0, 20, 10)).is_identity
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

__all__ = ["FAR", "LocalFrame"]

#: A map whose largest |coordinate| exceeds FAR times its extent gets a shifted local frame.
FAR = 4.0


@dataclass(frozen=True)
class LocalFrame:
    """The translation between map coordinates and a local frame: ``local = map - origin``.

    Attributes
    ----------
    origin : (float, float)
        Where the local frame's (0, 0) lies in map coordinates.
    """

    origin: tuple[float, float] = (0.0, 0.0)

    @classmethod
    def of(cls, geom) -> LocalFrame:
        """The local frame of a geometry (or of ``(minx, miny, maxx, maxy)`` bounds).

        Examples
        --------
        >>> LocalFrame.of((1000.5, 2000.25, 1010.5, 2003.0)).origin  # the lower-left corner
        (1000.5, 2000.25)
        >>> LocalFrame.of((-10.0, -5.0, 10.0, 5.0)).is_identity  # near the origin: kept as it is
        True
        """
        bounds = geom if isinstance(geom, tuple) else shapely.total_bounds(geom)
        x0, y0, x1, y1 = (float(v) for v in bounds)
        if not all(math.isfinite(v) for v in (x0, y0, x1, y1)):
            return cls()
        extent = max(x1 - x0, y1 - y0)
        far = max(abs(x0), abs(y0), abs(x1), abs(y1))
        if not extent > 0 or far <= FAR * extent:
            return cls()
        # far: every x lies within a factor of 2 of x0 (of one sign), so x - x0 is exact
        return cls((x0, y0))

    @property
    def is_identity(self) -> bool:
        return self.origin == (0.0, 0.0)

    def to_local(self, geom):
        """A shapely geometry in the local frame (the same object for the identity frame)."""
        return self._shift(geom, -1.0)

    def to_map(self, geom):
        """A shapely geometry from the local frame back in map coordinates."""
        return self._shift(geom, 1.0)

    def points_to_local(self, points) -> np.ndarray:
        """An array of points ``(..., 2)`` in the local frame (a float copy)."""
        return np.asarray(points, dtype=float) - np.asarray(self.origin)

    def points_to_map(self, points) -> np.ndarray:
        """An array of points ``(..., 2)`` from the local frame in map coordinates (a float copy)."""
        return np.asarray(points, dtype=float) + np.asarray(self.origin)

    def _shift(self, geom, sign: float):
        if self.is_identity or geom is None:
            return geom
        o = sign * np.asarray(self.origin)
        return shapely.transform(geom, lambda c: c + o)
