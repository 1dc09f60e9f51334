"""ROS occupancy-grid maps (map_server YAML + PGM/PNG image) as work areas in metres.

A map built by a robot (``map_saver``, slam_toolbox, cartographer) is a YAML file beside an
image. This module reads both with PyYAML and Pillow, classifies every pixel by the
``map_server`` rules, and traces the free pixels into one shapely Polygon with holes in the
map frame (:mod:`areas.raster` does the tracing and the clean-up).

The YAML fields, as ``map_server`` reads them:

========================  ========================================================================
``image``                 the image file, relative to the YAML file (or absolute). Required.
``resolution``            metres per pixel. Required.
``origin``                ``[x, y, yaw]``: the map-frame pose of the image's bottom-left corner;
                          the image is rotated by ``yaw`` about that point. Required.
``negate``                0 or 1 (default 0): 1 swaps black and white.
``occupied_thresh``       occupancy probability above which a pixel is occupied (default 0.65).
``free_thresh``           occupancy probability below which a pixel is free (default 0.196, the
                          ROS wiki's and ROS 1 ``map_saver``'s value, below the unknown grey 205's
                          p = 0.196078); ``0 <= free <= occupied <= 1``. With Nav2's 0.25 the
                          rules make grey 205 free.
``mode``                  ``trinary`` (default), ``scale`` or ``raw``.
========================  ========================================================================

The pixel rules (as in ROS 1 ``map_server`` and Nav2 ``map_io``): a pixel's value ``v`` is
the mean of its colour channels (0..255; a 16-bit image is scaled to that range); in
``trinary`` mode an alpha channel is averaged in with them (map_server's historical
behaviour); the occupancy probability is ``p = (255 - v) / 255``, or ``v / 255`` with
``negate``. Then

- ``trinary``: occupied (100) if ``p > occupied_thresh``, free (0) if ``p < free_thresh``,
  else unknown (-1);
- ``scale``: the same, except that a pixel that is not fully opaque is unknown and one in
  between the thresholds gets ``1 + 98 (p - free_thresh) / (occupied_thresh - free_thresh)``;
- ``raw``: ``round(v)`` is the cell value itself (``negate`` does not apply): 0..100 kept,
  anything else unknown.

Only cells of value 0 are free: unknown cells, and in ``scale``/``raw`` mode every cell of
value 1..100, are not.

The image's row 0 is the top of the map; y grows upward in the map frame. A pixel
``(row i, column j)`` of an image ``H`` rows high is the square whose lower-left corner is at
``origin + R(yaw) (j, H - 1 - i) * resolution``.

Examples
--------
>>> import tempfile, numpy as np
>>> img = np.full((40, 60), 254, np.uint8)          # 3 m x 2 m of free space at 5 cm
>>> img[:, :2] = img[:, -2:] = img[:2] = img[-2:] = 0   # walls
>>> img[15:25, 25:35] = 0                              # a 0.5 m pillar
>>> with tempfile.TemporaryDirectory() as d:
...     area = load_rosmap(write_rosmap(f"{d}/room.yaml", img, resolution=0.05, origin=(10.0, 5.0, 0.0)))
>>> round(area.area, 6), len(area.interiors), area.bounds
(4.79, 1, (10.1, 5.1, 12.9, 6.9))
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from shapely.geometry import Polygon

from .checks import check_number
from .raster import GridFrame, grid_area

__all__ = [
    "MAP_MODES",
    "OccupancyMap",
    "load_rosmap",
    "read_rosmap",
    "synthetic_floor_image",
    "synthetic_floor_map",
    "write_rosmap",
]

#: The ``mode`` values map_server knows.
MAP_MODES = ("trinary", "scale", "raw")

#: Defaults of the optional YAML fields (the ROS wiki's example thresholds).
_DEFAULTS = {"negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "trinary"}

#: Grey levels ``map_saver`` writes: occupied, unknown, free.
OCCUPIED, UNKNOWN, FREE = 0, 205, 254


@dataclass(frozen=True)
class OccupancyMap:
    """A ROS map as read: the cell values and where they lie.

    Attributes
    ----------
    path : Path
        The YAML file.
    image_path : Path
        The image it names.
    cells : ndarray of int8, shape (rows, cols)
        Cell values as map_server publishes them (0 free, 100 occupied, -1 unknown, 1..99 in
        between in ``scale``/``raw`` mode), row 0 at the TOP of the map (the image's order).
    resolution : float
        Metres per pixel.
    origin : (float, float, float)
        ``(x, y, yaw)`` of the image's bottom-left corner.
    negate : bool
    occupied_thresh, free_thresh : float
    mode : str
    """

    path: Path
    image_path: Path
    cells: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str

    @property
    def free(self) -> np.ndarray:
        """Boolean image of the free cells (value 0), row 0 at the top."""
        return self.cells == 0

    @property
    def frame(self) -> GridFrame:
        """The cell-to-map-frame transform."""
        return GridFrame(self.resolution, origin=self.origin[:2], yaw=self.origin[2])

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(left, right, bottom, top)`` in metres for ``imshow(..., extent=...)`` (meaningful for yaw 0)."""
        rows, cols = self.cells.shape
        x0, y0, _ = self.origin
        return (x0, x0 + cols * self.resolution, y0, y0 + rows * self.resolution)

    def area(self, *, seed_point=None, min_feature: float = 3.0, inflate: float = 0.0,
             smooth: bool = False) -> Polygon:
        """The free space as one work area in metres; the options are those of :func:`load_rosmap`."""
        if not self.free.any():
            counts = {v: int((self.cells == c).sum()) for v, c in (("occupied", 100), ("unknown", -1))}
            raise _field_error(self.path, "free_thresh", f"({self.free_thresh:g}, mode {self.mode}) leaves no free "
                               f"pixel in {str(self.image_path)!r} ({counts['occupied']} occupied, "
                               f"{counts['unknown']} unknown): check the image, 'negate' and the thresholds")
        return grid_area(self.free, self.frame, seed_point=seed_point, min_feature=min_feature,
                         inflate=inflate, smooth=smooth, label=str(self.path))


def _field_error(path: Path, name: str, problem: str) -> ValueError:
    return ValueError(f"{str(path)!r}: field '{name}' {problem}")


def _number(doc: dict, name: str, path: Path, **bounds) -> float:
    try:
        return check_number(doc[name], "value", **bounds)
    except (TypeError, ValueError) as exc:
        raise _field_error(path, name, f"is invalid: {exc}") from None


def _read_yaml(path: Path) -> dict:
    import yaml

    try:
        text = path.read_text()
    except OSError as exc:
        raise ValueError(f"cannot read ROS map file {str(path)!r}: {exc.strerror or exc}") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ValueError(f"{str(path)!r} is not valid YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise ValueError(f"{str(path)!r}: a ROS map YAML is a mapping with 'image', 'resolution' and 'origin'")
    for name in ("image", "resolution", "origin"):
        if name not in doc:
            raise _field_error(path, name, "is missing; a ROS map YAML needs 'image', 'resolution' and 'origin'")
    return doc


def _read_pixels(image_path: Path, mode: str, yaml_path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Mean grey value (float, 0..255) and opacity (bool) of every pixel, row 0 at the top."""
    from PIL import Image, UnidentifiedImageError

    if not image_path.is_file():
        raise _field_error(yaml_path, "image", f"names {str(image_path)!r}, which does not exist")
    try:
        with Image.open(image_path) as im:
            im.load()
            img = im.copy()  # the pixels, independent of the file closed here
    except (UnidentifiedImageError, OSError, SyntaxError) as exc:
        raise _field_error(yaml_path, "image",
                           f"names {str(image_path)!r}, which cannot be read as an image ({exc})") from None
    if img.mode == "P":
        img = img.convert("RGBA" if "transparency" in img.info else "RGB")
    elif img.mode == "1":
        img = img.convert("L")
    if img.mode in ("I;16", "I;16B", "I;16L", "I"):
        arr = np.asarray(img, dtype=np.float64) * (255.0 / 65535.0)
        return arr, np.ones(arr.shape, dtype=bool)
    if img.mode not in ("L", "LA", "RGB", "RGBA"):
        raise _field_error(yaml_path, "image", f"names {str(image_path)!r} in pixel format {img.mode!r}; "
                           "save it as 8-bit grey (PGM/PNG), RGB or RGBA")
    arr = np.asarray(img, dtype=np.float64)
    if arr.ndim == 2:
        return arr, np.ones(arr.shape, dtype=bool)
    has_alpha = img.mode in ("LA", "RGBA")
    colour = arr[..., :-1] if has_alpha else arr
    opaque = arr[..., -1] >= 255 if has_alpha else np.ones(arr.shape[:2], dtype=bool)
    # map_server averages the alpha channel in with the colours in trinary mode only
    value = arr.mean(axis=-1) if (has_alpha and mode == "trinary") else colour.mean(axis=-1)
    return value, opaque


def _classify(value: np.ndarray, opaque: np.ndarray, *, mode: str, negate: bool,
              occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """map_server's cell values from mean pixel values (see the module docstring)."""
    if mode == "raw":
        v = np.rint(value)
        return np.where(v <= 100, v, -1).astype(np.int8)
    p = value / 255.0 if negate else (255.0 - value) / 255.0
    cells = np.full(value.shape, -1, dtype=np.int8)
    if mode == "scale":
        span = occupied_thresh - free_thresh
        between = 1 + 98 * (p - free_thresh) / span if span > 0 else np.ones_like(p)
        cells[:] = np.rint(np.clip(between, 1, 99)).astype(np.int8)
    cells[p < free_thresh] = 0
    cells[p > occupied_thresh] = 100
    if mode == "scale":
        cells[~opaque] = -1
    return cells


def read_rosmap(path: str | os.PathLike) -> OccupancyMap:
    """Read a ROS map_server YAML file and its image into cell values.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.yaml`` file.

    Returns
    -------
    OccupancyMap

    Raises
    ------
    ValueError
        If the YAML is missing, unreadable, not a mapping, lacks ``image``, ``resolution`` or
        ``origin``, has a field out of range (resolution not > 0, thresholds outside
        ``0 <= free_thresh <= occupied_thresh <= 1``, an unknown ``mode``), or its image is
        missing or unreadable. The message names the file and the field.
    """
    path = Path(path)
    doc = _read_yaml(path)
    resolution = _number(doc, "resolution", path)
    origin = doc["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) not in (2, 3):
        raise _field_error(path, "origin", f"must be [x, y, yaw], got {origin!r}")
    try:
        origin = tuple(check_number(v, "value", positive=False) for v in origin)
    except (TypeError, ValueError) as exc:
        raise _field_error(path, "origin",
                           f"must be [x, y, yaw] of finite numbers, got {doc['origin']!r} ({exc})") from None
    origin = (*origin, 0.0)[:3]
    fields = {**_DEFAULTS, **{k: doc[k] for k in _DEFAULTS if k in doc and doc[k] is not None}}
    negate = fields["negate"]
    if isinstance(negate, bool) or negate in (0, 1):
        negate = bool(negate)
    else:
        raise _field_error(path, "negate", f"must be 0 or 1, got {negate!r}")
    occupied = _number(fields, "occupied_thresh", path, minimum=0.0, maximum=1.0)
    free = _number(fields, "free_thresh", path, minimum=0.0, maximum=1.0)
    if free > occupied:
        raise _field_error(path, "free_thresh", f"({free:g}) must not exceed occupied_thresh ({occupied:g})")
    mode = fields["mode"]
    if mode not in MAP_MODES:
        raise _field_error(path, "mode", f"must be one of {', '.join(MAP_MODES)}, got {mode!r}")
    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise _field_error(path, "image", f"must be an image file name, got {image!r}")
    image_path = Path(image) if os.path.isabs(image) else path.parent / image
    value, opaque = _read_pixels(image_path, mode, path)
    cells = _classify(value, opaque, mode=mode, negate=negate, occupied_thresh=occupied, free_thresh=free)
    return OccupancyMap(path=path, image_path=image_path, cells=cells, resolution=resolution,
                        origin=origin, negate=negate, occupied_thresh=occupied, free_thresh=free, mode=mode)


def load_rosmap(path: str | os.PathLike, *, seed_point=None, min_feature: float = 3.0, inflate: float = 0.0,
                smooth: bool = False) -> Polygon:
    """A ROS map's free space as one work area: a Polygon with holes, in metres in the map frame.

    Parameters
    ----------
    path : str or os.PathLike
        The map_server ``.yaml`` file.
    seed_point : (float, float), optional
        A map-frame point in metres (e.g. where the robot stands): the free component holding
        it is kept. By default the largest free component is kept.
    min_feature : float
        Specks smaller than this many pixels are dropped: a connected set of free or non-free
        (occupied or unknown) pixels whose bounding box is less than ``min_feature`` pixels
        both wide and high. Obstacle specks are filled, free specks discarded. The default, 3,
        removes single noise pixels and specks up to 2 x 2 pixels (10 cm at 5 cm pixels) and
        keeps any wall, however thin. 0 keeps everything.
    inflate : float
        Metres by which obstacles (and unknown space) are grown, as a costmap's inflation
        radius; default 0.
    smooth : bool
        False (default): the exact staircase along pixel edges, whose area is exactly the
        free pixels'. True: simplified by chords inside the free pixels, within one pixel of
        the staircase (see :func:`areas.raster.grid_area`), so it never leaves the free pixels.

    Returns
    -------
    Polygon

    Raises
    ------
    ValueError
        Bad files or fields (see :func:`read_rosmap`), no free pixel, or ``seed_point`` not in
        the free space.

    Examples
    --------
    >>> from areas import load_area
    >>> area = load_area("floor.yaml", inflate=0.2)  # doctest: +SKIP
    """
    return read_rosmap(path).area(seed_point=seed_point, min_feature=min_feature, inflate=inflate, smooth=smooth)


def write_rosmap(path: str | os.PathLike, image: np.ndarray, *, resolution: float,
                 origin=(0.0, 0.0, 0.0), negate: int = 0, occupied_thresh: float = 0.65,
                 free_thresh: float = 0.196, mode: str = "trinary", image_format: str = "pgm") -> Path:
    """Write an image and its map_server YAML (as ``map_saver`` does), for tests and examples.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.yaml`` file to write; the image goes beside it with the same stem.
    image : ndarray of uint8, shape (rows, cols) or (rows, cols, 3 | 4)
        Row 0 is the top of the map. ``map_saver``'s grey levels are 254 free, 0 occupied,
        205 unknown.
    resolution, origin, negate, occupied_thresh, free_thresh, mode
        The YAML fields (written as given, unchecked, so that tests can write bad ones).
    image_format : {"pgm", "png"}
        PGM (binary P5, grey only) or PNG.

    Returns
    -------
    Path
        The YAML file.
    """
    import yaml
    from PIL import Image

    path = Path(path)
    if image_format not in ("pgm", "png"):
        raise ValueError(f"image_format must be 'pgm' or 'png', got {image_format!r}")
    arr = np.asarray(image)
    if arr.dtype != np.uint8:
        raise TypeError(f"image must be an array of uint8, got {arr.dtype}")
    image_path = path.with_suffix(f".{image_format}")
    Image.fromarray(arr).save(image_path)
    doc = {"image": image_path.name, "mode": mode, "resolution": resolution,
           "origin": [float(v) for v in origin], "negate": negate,
           "occupied_thresh": occupied_thresh, "free_thresh": free_thresh}
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def synthetic_floor_image(*, width: float = 40.0, height: float = 25.0, resolution: float = 0.05,
                          seed: int = 0, specks: int = 300) -> np.ndarray:
    """A building floor as ``map_saver`` would write it, drawn with numpy.

    A corridor along the floor with rooms on both sides, doorways, a pillared hall, tables,
    ragged wall faces and noise specks (single occupied and unknown pixels in free space),
    one unexplored room (unknown) and unknown space outside the building.

    Parameters
    ----------
    width, height : float
        Size of the image in metres (the building fills it but for a 1 m unknown margin).
    resolution : float
        Metres per pixel.
    seed : int
        Seed of the wall ragging and the specks.
    specks : int
        How many noise specks to scatter (isolated pixels, never touching anything).

    Returns
    -------
    ndarray of uint8, shape (rows, cols)
        254 free, 0 occupied, 205 unknown; row 0 at the top.
    """
    rng = np.random.default_rng(seed)

    def px(m):
        return int(round(m / resolution))

    rows, cols = px(height), px(width)
    img = np.full((rows, cols), UNKNOWN, np.uint8)
    m, wall = px(1.0), max(px(0.15), 1)
    top, bottom, left, right = m, rows - m, m, cols - m
    img[top:bottom, left:right] = OCCUPIED
    img[top + wall:bottom - wall, left + wall:right - wall] = FREE
    # a corridor 2 m wide across the middle, rooms above and below it
    c0 = rows // 2 - px(1.0)
    c1 = c0 + px(2.0)
    img[c0 - wall:c0, left:right] = OCCUPIED
    img[c1:c1 + wall, left:right] = OCCUPIED
    door = px(0.9)
    hall = (left + (right - left) * 2 // 3, right)  # the pillared hall above the corridor
    for band, (r0, r1) in enumerate(((top, c0 - wall), (c1 + wall, bottom))):
        xs = np.linspace(left, hall[0] if band == 0 else right, 5 if band == 0 else 6).astype(int)
        for x in xs[1:-1]:
            img[r0:r1, x - wall // 2:x - wall // 2 + wall] = OCCUPIED
        for a, b in zip(xs[:-1], xs[1:], strict=True):
            d = (a + b) // 2 - door // 2
            if band == 0:
                img[c0 - wall:c0, d:d + door] = FREE
            else:
                img[c1:c1 + wall, d:d + door] = FREE
    # the hall: its wall to the corridor has a wide opening, and a grid of 0.3 m pillars
    img[top:c0 - wall, hall[0] - wall // 2:hall[0] - wall // 2 + wall] = OCCUPIED
    d = (hall[0] + hall[1]) // 2
    img[c0 - wall:c0, d - px(1.5):d + px(1.5)] = FREE
    pil = px(0.3)
    for y in np.linspace(top + px(2.0), c0 - px(2.0), 3).astype(int):
        for x in np.linspace(hall[0] + px(2.0), hall[1] - px(2.0), 4).astype(int):
            img[y:y + pil, x:x + pil] = OCCUPIED
    # tables in the first two rooms below the corridor
    for k in range(2):
        x = left + px(2.0) + k * (right - left) // 5
        img[c1 + px(3.0):c1 + px(3.8), x:x + px(1.6)] = OCCUPIED
    # one unexplored room: its door was open but the scan never saw inside
    xs = np.linspace(left, right, 6).astype(int)
    img[c1 + wall:bottom - wall, xs[-2] - wall // 2 + wall:right - wall] = UNKNOWN
    # ragged wall faces: a free pixel beside a wall turns occupied now and then
    wallish = img == OCCUPIED
    near = np.zeros_like(wallish)
    near[1:, :] |= wallish[:-1, :]
    near[:-1, :] |= wallish[1:, :]
    near[:, 1:] |= wallish[:, :-1]
    near[:, :-1] |= wallish[:, 1:]
    ragged = near & (img == FREE) & (rng.random(img.shape) < 0.15)
    img[ragged] = OCCUPIED
    # noise specks: isolated pixels whose 5 x 5 neighbourhood is free
    free = img == FREE
    placed = 0
    for _ in range(specks * 20):
        if placed == specks:
            break
        i, j = rng.integers(2, rows - 2), rng.integers(2, cols - 2)
        if free[i - 2:i + 3, j - 2:j + 3].all():
            img[i, j] = OCCUPIED if placed % 2 == 0 else UNKNOWN
            free[i - 2:i + 3, j - 2:j + 3] = False
            placed += 1
    return img


def synthetic_floor_map(path: str | os.PathLike, *, origin=(0.0, 0.0, 0.0), image_format: str = "pgm",
                        **floor) -> Path:
    """Write :func:`synthetic_floor_image` as a ROS map (YAML + PGM/PNG) at ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The YAML file to write.
    origin : (x, y, yaw)
        The map's origin field.
    image_format : {"pgm", "png"}
    **floor
        Passed to :func:`synthetic_floor_image` (``width``, ``height``, ``resolution``, ``seed``,
        ``specks``).

    Returns
    -------
    Path
        The YAML file.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     area = load_rosmap(synthetic_floor_map(f"{d}/floor.yaml", width=12.0, height=8.0, specks=20))
    >>> round(area.area, 3), len(area.interiors)
    (47.725, 2)
    """
    resolution = floor.get("resolution", 0.05)
    img = synthetic_floor_image(**floor)
    if not (isinstance(origin, (list, tuple)) and len(origin) == 3 and all(map(math.isfinite, origin))):
        raise ValueError(f"origin must be (x, y, yaw) of finite numbers, got {origin!r}")
    return write_rosmap(path, img, resolution=resolution, origin=origin, image_format=image_format)
