"""Plans out to robots and GIS tools: Nav2 paths (YAML) and GeoJSON.

- :func:`to_nav2` writes one ``nav_msgs/Path`` message per robot as YAML (``robot_<i>.yaml``
  in a directory): a header with the frame, and one ``geometry_msgs/PoseStamped`` per path
  vertex with its position and its heading along the path as a quaternion. That is the
  ``path`` field of Nav2's ``FollowPath`` action goal and what ``ros2 topic pub`` takes for a
  ``nav_msgs/msg/Path``; no ROS install is needed to write it.
- :func:`to_geojson` writes a FeatureCollection: one LineString per robot with its costs, and
  the work area as a Polygon. The coordinates are the plan's own (map frame, e.g. metres), not
  longitude and latitude: a GIS tool shows them in a local, unnamed reference system.

Examples
--------
>>> import tempfile, yaml
>>> from shapely.geometry import LineString
>>> from planners.plan import Plan
>>> plan = Plan.from_paths([LineString([(0, 0), (2, 0), (2, 1)])], radius=0.25)
>>> with tempfile.TemporaryDirectory() as d:
...     files = to_nav2(plan, d)
...     msg = yaml.safe_load(files[0].read_text())
>>> [p["pose"]["position"]["x"] for p in msg["poses"]], msg["header"]["frame_id"]
([0.0, 2.0, 2.0], 'map')
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon, mapping

__all__ = ["geojson_dict", "headings", "nav2_path", "to_geojson", "to_nav2"]


def headings(coords: np.ndarray) -> np.ndarray:
    """Heading (yaw, radians) at each vertex of a polyline: along the segment that leaves it.

    The last vertex keeps the heading of the segment that reaches it. Zero-length segments
    carry no heading: a vertex repeated takes the heading of the next real segment (the
    previous one at the end). A single point, or a path with no length, heads along +x (0).

    Examples
    --------
    >>> headings(np.array([[0, 0], [1, 0], [1, 0], [1, 1]], float)).round(4).tolist()
    [0.0, 1.5708, 1.5708, 1.5708]
    """
    c = np.asarray(coords, dtype=float).reshape(-1, 2)
    n = len(c)
    if n < 2:
        return np.zeros(n)
    d = np.diff(c, axis=0)
    real = np.hypot(d[:, 0], d[:, 1]) > 0
    if not real.any():
        return np.zeros(n)
    seg = np.arctan2(d[:, 1], d[:, 0])
    # each segment's heading: its own, or the next real one's; past the last real one, the last real one's
    idx = np.where(real, np.arange(len(d)), len(d))
    nxt = np.minimum.accumulate(idx[::-1])[::-1]
    last = np.flatnonzero(real)[-1]
    nxt = np.where(nxt == len(d), last, nxt)
    return np.append(seg[nxt], seg[last])


def _quaternion(yaw: float) -> dict[str, float]:
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2.0), "w": math.cos(yaw / 2.0)}


def nav2_path(coords, *, frame_id: str = "map") -> dict:
    """A ``nav_msgs/Path`` message as a dict: one stamped pose per vertex, heading along the path.

    Parameters
    ----------
    coords : array_like, shape (n, 2)
        The path's vertices in the map frame.
    frame_id : str
        The frame of every header.

    Returns
    -------
    dict
        ``{"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ...}, "poses": [...]}``;
        each pose is ``{"header": ..., "pose": {"position": {x, y, z}, "orientation": {x, y, z, w}}}``.
        A stamp of 0 means "the latest transform" to tf.
    """
    c = np.asarray(coords, dtype=float).reshape(-1, 2)
    header = {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": frame_id}
    poses = [
        {"header": dict(header, stamp=dict(header["stamp"])),
         "pose": {"position": {"x": float(x), "y": float(y), "z": 0.0}, "orientation": _quaternion(float(yaw))}}
        for (x, y), yaw in zip(c, headings(c), strict=True)
    ]
    return {"header": header, "poses": poses}


def to_nav2(plan, path: str | os.PathLike, *, frame_id: str = "map") -> list[Path]:
    """Write each robot's path as a ``nav_msgs/Path`` YAML file, ``robot_<i>.yaml``, in a directory.

    Parameters
    ----------
    plan : Plan
    path : str or os.PathLike
        The directory (created if missing). One file per robot, numbered as ``plan.paths``;
        an idle robot's file has no poses, so that file ``i`` is always robot ``i``.
    frame_id : str
        The map frame's name in every header (default ``"map"``).

    Returns
    -------
    list of Path
        The files written, in robot order.

    Raises
    ------
    ValueError
        If ``frame_id`` is empty or ``path`` is an existing file.
    """
    import yaml

    if not isinstance(frame_id, str) or not frame_id.strip():
        raise ValueError(f"frame_id must be a non-empty frame name such as 'map', got {frame_id!r}")
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"to_nav2 writes one file per robot into a directory; {str(out)!r} is a file")
    out.mkdir(parents=True, exist_ok=True)
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    files = []
    for i, line in enumerate(plan.paths):
        coords = np.zeros((0, 2)) if line.is_empty else np.asarray(line.coords)[:, :2]
        f = out / f"robot_{i}.yaml"
        f.write_text(yaml.dump(nav2_path(coords, frame_id=frame_id), Dumper=dumper, sort_keys=False))
        files.append(f)
    return files


def geojson_dict(plan, area: Polygon | None = None) -> dict:
    """The FeatureCollection :func:`to_geojson` writes, as a dict."""
    if area is None:
        area = getattr(plan, "area", None)
    features = []
    costs = plan.costs
    for i, line in enumerate(plan.paths):
        features.append({
            "type": "Feature",
            "geometry": None if line.is_empty else mapping(line),
            "properties": {
                "kind": "path",
                "robot": i,
                "cost": float(costs[i]),
                "sweep_length": float(plan.sweep_lengths[i]),
                "deadhead_length": float(plan.deadhead_lengths[i]),
                "length": float(line.length),
                "turning": float(plan.turning[i]),
            },
        })
    if area is not None:
        if not isinstance(area, Polygon):
            raise TypeError(f"area must be the work area's shapely Polygon, got {type(area).__name__}")
        # RFC 7946: outer rings counter-clockwise, holes clockwise
        features.append({"type": "Feature", "geometry": mapping(shapely.orient_polygons(area)),
                         "properties": {"kind": "work_area", "area": float(area.area)}})
    return {
        "type": "FeatureCollection",
        "features": features,
        "coopsweep": {"format": "coopsweep.plan-geojson/1", "radius": float(plan.radius),
                      "n_robots": plan.n_robots, "tour_length": float(plan.tour_length),
                      "makespan": float(plan.makespan)},
    }


def to_geojson(plan, path: str | os.PathLike | None = None, *, area: Polygon | None = None) -> str:
    """Write the plan as a GeoJSON FeatureCollection (and return the text).

    Parameters
    ----------
    plan : Plan
    path : str or os.PathLike, optional
        The file to write; None only returns the text.
    area : Polygon, optional
        The work area, added as a Polygon feature (``properties.kind == "work_area"``). Without
        it, ``plan.area`` is used if the plan has one, else the collection holds the paths only.

    Returns
    -------
    str
        The GeoJSON text. The features are, in order: one per robot (``kind`` ``"path"``; a
        LineString, or a null geometry for an idle robot) with properties ``robot``, ``cost``,
        ``sweep_length``, ``deadhead_length``, ``length``, ``turning``; then the work area. A
        foreign member ``coopsweep`` carries the radius, tour length and makespan. With the
        area present, :func:`areas.load_area` reads the file back as that area.

    Examples
    --------
    >>> from shapely.geometry import LineString, box, shape
    >>> from planners.plan import Plan
    >>> plan = Plan.from_paths([LineString([(1, 1), (9, 1)])], radius=1.0)
    >>> doc = json.loads(to_geojson(plan, area=box(0, 0, 10, 2)))
    >>> [f["properties"]["kind"] for f in doc["features"]], shape(doc["features"][0]["geometry"]).length
    (['path', 'work_area'], 8.0)
    """
    text = json.dumps(geojson_dict(plan, area))
    if path is not None:
        Path(path).write_text(text)
    return text
