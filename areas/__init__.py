"""areas: the work areas every part of coopsweep shares, with shapely and numpy alone.

A work area is a shapely ``Polygon`` whose holes are obstacles, in the map's own
units. This package is the one home of what the planners and the environment both
need about it, and it imports neither of them:

- :mod:`areas.builtin`: the built-in maps (:func:`builtin_map`, :func:`map_names`);
- :mod:`areas.loading`: :func:`load_area` from a name, a WKT/GeoJSON file, WKT text, a Polygon, a ROS
  map_server map (:mod:`areas.rosmap`) or a MovingAI grid (:mod:`areas.movingai`), both traced from
  their free pixels by :mod:`areas.raster`;
- :mod:`areas.validation`: :func:`validate_area`;
- :mod:`areas.region`: the free space of a disc, the coverable region, the area bound;
- :mod:`areas.procgen`: procedural areas drawn from a seed (:func:`random_area`);
- :mod:`areas.checks`: the argument checks every layer uses;
- :mod:`areas.palette`: the robot colours every plot and frame uses.

The layers: ``areas`` <- ``planners`` (shapely, networkx) and ``areas`` <- ``sweep_env``
(pymunk, gymnasium, pettingzoo); ``baselines`` uses both. ``planners`` and ``sweep_env``
never import each other.

Examples
--------
>>> from areas import load_area, coverable_region
>>> area = load_area("kurabayashi1996")
>>> round(coverable_region(area, 15.0).area / area.area, 4)
0.995
"""

from .builtin import DEFAULT_MAP, SMALL_MAPS, builtin_map, map_names
from .loading import load_area, read_area_file
from .movingai import load_movingai, read_movingai
from .procgen import random_area, random_layout
from .region import QUAD_SEGS, area_bound, coverable_region, disc_area, free_parts, free_space
from .rosmap import load_rosmap, read_rosmap
from .validation import validate_area

__all__ = [
    "DEFAULT_MAP",
    "QUAD_SEGS",
    "SMALL_MAPS",
    "area_bound",
    "builtin_map",
    "coverable_region",
    "disc_area",
    "free_parts",
    "free_space",
    "load_area",
    "load_movingai",
    "load_rosmap",
    "map_names",
    "random_area",
    "random_layout",
    "read_area_file",
    "read_movingai",
    "read_rosmap",
    "validate_area",
]
