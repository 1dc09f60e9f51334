"""Drawing the sweeping team with pygame, and writing episodes to GIF or MP4.

The swept area is kept as raster layers in numpy and updated incrementally, so
that :meth:`Renderer.add_sweeps` (called every environment step, whether or not
a frame is drawn) costs tens of microseconds and its cost does not grow with the
episode:

* ``first`` (int16 per pixel): the first robot whose sweep disc covered the
  pixel centre, -1 for none; ``multi`` (bool): covered by two robots or more;
* ``trail`` (int16): the robot whose centre line last passed over the pixel;
* ``label`` (uint16): the palette index the pixel is drawn with, refreshed
  only where a sweep or trail touched it.

A capsule is rasterised row by row: its intersection with a pixel row is one
interval (a capsule is convex), computed in closed form for all rows of all
robots at once. When a robot's motion continues from where its last one ended,
the pixels of the disc at the start are already marked, so only the thin
crescent ahead of it is written. The area and its obstacles are rasterised once
(an even-odd scanline fill of all rings, the same pixel-centre rule as
``shapely.contains_xy``).

pygame is imported only when a :class:`Renderer` is made, and imageio only in
:func:`write_video`; both come with ``pip install "coopsweep[render]"``.

Examples
--------
>>> import numpy as np
>>> from areas import builtin_map
>>> from sweep_env.render import Renderer
>>> r = Renderer(builtin_map("kurabayashi1996"), sweep_radius=15.0, n_robots=2, width_px=160)
>>> r.add_sweeps(np.array([[20.0, 20.0], [180.0, 180.0]]), np.array([[60.0, 20.0], [180.0, 140.0]]))
>>> frame = r.render(np.array([[60.0, 20.0], [180.0, 140.0]]), np.array([0.0, -1.57]), 8.0, "t = 1.0")
>>> frame.shape, frame.dtype
((182, 160, 3), dtype('uint8'))
>>> r.close()
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from areas import validate_area
from areas.checks import check_int, check_number
from areas.palette import robot_colors

__all__ = [
    "HEADER_PX",
    "RENDER_INSTALL_HINT",
    "DependencyNotInstalled",
    "Renderer",
    "write_video",
]

RENDER_INSTALL_HINT = 'pip install "coopsweep[render]"'
#: Height of the text band at the top of every frame, in pixels.
HEADER_PX = 22

FLOOR = (246, 246, 240)
WALL = (58, 60, 68)
OVERLAP = (112, 98, 150)
HEADER = (30, 32, 38)
TEXT = (236, 236, 236)
OUTLINE = (20, 20, 24)
#: A failed robot (stopped for good) is drawn in this grey with a cross, and without its sweep circle.
FAILED = (128, 128, 128)
# How much of the robot colour tints the floor where only that robot swept.
_TINT = 0.3
# Trails are drawn this many pixels either side of the centre line.
_TRAIL_PX = 1.0
# Steps buffered before they are rasterised together.
_BATCH = 128
# Sweep radius in blocks of the swept layers (see Renderer.block).
_SWEEP_RADIUS_PX = 16.0


class DependencyNotInstalled(ImportError):
    """A rendering dependency (pygame, imageio, imageio-ffmpeg) is missing."""


def _import_pygame():
    # pygame prints a banner to stdout on import unless asked not to.
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError as exc:
        raise DependencyNotInstalled(
            f"rendering needs pygame, which is not installed: run `{RENDER_INSTALL_HINT}`"
        ) from exc
    return pygame


def _raster_mask(area, x0: float, y1: float, scale: float, w: int, h: int) -> np.ndarray:
    """Pixels whose centre lies inside ``area`` (even-odd rule over all rings)."""
    rings = [area.exterior, *area.interiors]
    segs = []
    for ring in rings:
        xy = np.asarray(ring.coords, dtype=float)
        px = (xy[:, 0] - x0) * scale - 0.5
        py = (y1 - xy[:, 1]) * scale - 0.5
        segs.append(np.column_stack([px[:-1], py[:-1], px[1:], py[1:]]))
    s = np.concatenate(segs)
    ax, ay, bx, by = s.T
    lo, hi = np.minimum(ay, by), np.maximum(ay, by)
    # Half-open rows lo <= j < hi, so a vertex shared by two edges is counted once.
    j0 = np.clip(np.ceil(lo), 0, h).astype(np.int64)
    j1 = np.clip(np.ceil(hi), 0, h).astype(np.int64)
    counts = np.maximum(j1 - j0, 0)
    keep = counts > 0
    ax, ay, bx, by, j0, counts = ax[keep], ay[keep], bx[keep], by[keep], j0[keep], counts[keep]
    edge = np.repeat(np.arange(counts.size), counts)
    rows = j0[edge] + (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts))
    t = (rows - ay[edge]) / (by[edge] - ay[edge])
    xc = ax[edge] + t * (bx[edge] - ax[edge])
    cols = np.clip(np.ceil(xc), 0, w).astype(np.int64)
    toggles = np.zeros((h, w + 1), dtype=np.int32)
    np.add.at(toggles, (rows, cols), 1)
    return (np.cumsum(toggles, axis=1)[:, :w] & 1).astype(bool)


def _capsule_pixels(a, b, radius, skip_start, w, h):
    """Flat indices of the pixels of a ``w x h`` grid within ``radius`` (a number, or one
    per segment) of segments ``a -> b``.

    Coordinates are in pixels of that grid (pixel ``(j, i)`` has its centre at
    ``(i, j)``). Where ``skip_start`` is set, pixels of the disc at ``a`` are left
    out (they were marked by the previous motion). Returns the indices and, for
    each, the index of its segment.
    """
    rad = np.broadcast_to(np.asarray(radius, dtype=float), (a.shape[0],))
    ymin = np.minimum(a[:, 1], b[:, 1]) - rad
    ymax = np.maximum(a[:, 1], b[:, 1]) + rad
    j0 = np.clip(np.ceil(ymin), 0, h).astype(np.int64)
    j1 = np.clip(np.floor(ymax) + 1, 0, h).astype(np.int64)
    nrows = np.maximum(j1 - j0, 0)
    seg = np.repeat(np.arange(a.shape[0]), nrows)
    if seg.size == 0:
        return np.empty(0, dtype=np.int64), seg
    rows = j0[seg] + (np.arange(seg.size) - np.repeat(np.cumsum(nrows) - nrows, nrows))
    ax, ay, bx, by, r = a[seg, 0], a[seg, 1], b[seg, 0], b[seg, 1], rad[seg]
    y = rows.astype(float)
    r2 = r * r
    # Disc at a, disc at b.
    da = r2 - (y - ay) ** 2
    db = r2 - (y - by) ** 2
    sa = np.sqrt(np.maximum(da, 0.0))
    sb = np.sqrt(np.maximum(db, 0.0))
    inf = np.inf
    lo = np.minimum(np.where(da >= 0, ax - sa, inf), np.where(db >= 0, bx - sb, inf))
    hi = np.maximum(np.where(da >= 0, ax + sa, -inf), np.where(db >= 0, bx + sb, -inf))
    # The rectangle between them: two slabs, along the segment and across it.
    dx, dy = bx - ax, by - ay
    length = np.hypot(dx, dy)
    has_rect = length > 0
    safe = np.where(has_rect, length, 1.0)
    ux, uy = dx / safe, dy / safe
    ey = y - ay
    r_lo, r_hi = np.full(y.shape, -inf), np.full(y.shape, inf)
    for coef, c1, c2 in (
        (ux, -ey * uy, length - ey * uy),  # 0 <= (p - a).u <= L
        (-uy, -r - ey * ux, r - ey * ux),  # -r <= (p - a).n <= r
    ):
        tiny = np.abs(coef) < 1e-12
        cs = np.where(tiny, 1.0, coef)
        e1, e2 = c1 / cs, c2 / cs
        s_lo = np.where(tiny, np.where((c1 <= 0) & (c2 >= 0), -inf, inf), np.minimum(e1, e2))
        s_hi = np.where(tiny, np.where((c1 <= 0) & (c2 >= 0), inf, -inf), np.maximum(e1, e2))
        r_lo, r_hi = np.maximum(r_lo, s_lo), np.minimum(r_hi, s_hi)
    rect = has_rect & (r_lo <= r_hi)
    lo = np.where(rect, np.minimum(lo, ax + r_lo), lo)
    hi = np.where(rect, np.maximum(hi, ax + r_hi), hi)
    ok = lo <= hi
    c0 = np.clip(np.ceil(np.where(ok, lo, 0.0)), 0, w).astype(np.int64)
    c1 = np.clip(np.floor(np.where(ok, hi, -1.0)) + 1, 0, w).astype(np.int64)
    c1 = np.where(ok, c1, c0)
    # Crescent: leave out the columns of the disc at a where it is already marked.
    skip = skip_start[seg] & (da >= 0)
    d0 = np.clip(np.ceil(ax - sa), 0, w).astype(np.int64)
    d1 = np.clip(np.floor(ax + sa) + 1, 0, w).astype(np.int64)
    d1 = np.maximum(d1, d0)
    p_start = np.concatenate([c0, np.where(skip, d1, c1)])
    p_end = np.concatenate([np.where(skip, d0, c1), np.where(skip, c1, c1)])
    p_row = np.concatenate([rows, rows])
    p_seg = np.concatenate([seg, seg])
    count = np.maximum(p_end - p_start, 0)
    total = int(count.sum())
    if total == 0:
        return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64)
    offs = np.arange(total) - np.repeat(np.cumsum(count) - count, count)
    idx = np.repeat(p_row * w + p_start, count) + offs
    return idx, np.repeat(p_seg, count)


def _per_robot(value, n: int, name: str) -> np.ndarray:
    """``n`` radii > 0: one number for all, or a sequence of ``n`` (checked)."""
    if np.ndim(value) == 0:
        return np.full(n, check_number(value, name))
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n,) or not np.isfinite(arr).all() or (arr <= 0).any():
        raise ValueError(f"{name} must be a number > 0 or {n} finite numbers > 0 (one per robot), got {value!r}")
    return arr.copy()


def _check_failed(failed, n: int) -> np.ndarray:
    """``failed`` as n booleans (None: no robot failed)."""
    if failed is None:
        return np.zeros(n, bool)
    arr = np.asarray(failed)
    if arr.shape != (n,) or arr.dtype != bool:
        raise ValueError(f"failed must be {n} booleans, one per robot (True: the robot has failed), "
                         f"got {arr.dtype} of shape {arr.shape}")
    return arr


def _check_points(a, n: int, name: str) -> np.ndarray:
    arr = np.asarray(a, dtype=float)
    if arr.shape != (n, 2):
        raise ValueError(f"{name} must have shape ({n}, 2), one (x, y) row per robot, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} has non-finite values: every coordinate must be finite")
    return arr


class Renderer:
    """Frames of a sweeping episode: area, swept area, overlap, trails and robots.

    Parameters
    ----------
    area : shapely.geometry.Polygon
        The work area (holes are obstacles).
    sweep_radius : float or array_like of float
        Radius of each robot's sweeping disc, in map units: one for all, or one per
        robot (a mixed team; each robot's sweeps and ring are drawn at its own).
    n_robots : int
        Number of robots; robot ``i`` is drawn in ``robot_colors(n_robots)[i]``.
    render_mode : {"rgb_array", "human"}
        ``"rgb_array"``: :meth:`render` returns an ``H x W x 3`` uint8 frame.
        ``"human"``: it shows the frame in a pygame window and returns None.
    width_px : int
        Frame width in pixels; the height follows the area's aspect ratio plus a
        text band of :data:`HEADER_PX` pixels.
    fps : float
        Frames per second the window is paced to in ``"human"`` mode.

    Attributes
    ----------
    width, height : int
        Frame size in pixels.
    scale : float
        Pixels per map unit.
    colors : numpy.ndarray
        ``(n_robots, 3)`` robot colours; ``tints`` are the swept-area colours
        (robot colour on the floor), ``overlap_color`` marks pixels swept by two
        robots or more.

    Raises
    ------
    DependencyNotInstalled
        If pygame is missing (an ImportError whose message says what to install).

    Examples
    --------
    >>> import numpy as np
    >>> from shapely.geometry import box
    >>> r = Renderer(box(0, 0, 100, 50), sweep_radius=5.0, n_robots=1, width_px=200)
    >>> (r.width, r.height)
    (200, 128)
    >>> r.add_sweeps(np.array([[10.0, 25.0]]), np.array([[90.0, 25.0]]))
    >>> r.close()
    """

    metadata_render_modes = ("rgb_array", "human")

    def __init__(self, area, *, sweep_radius, n_robots, render_mode="rgb_array", width_px=640, fps=20):
        area = validate_area(area)
        # int16 robot ids in the swept layers
        n_robots = check_int(n_robots, "n_robots", minimum=1, maximum=32767)
        radii = _per_robot(sweep_radius, n_robots, "sweep_radius")
        sweep_radius = float(radii.min())
        if render_mode not in self.metadata_render_modes:
            raise ValueError(
                f"render_mode must be one of {self.metadata_render_modes}, got {render_mode!r}"
            )
        width_px = check_int(width_px, "width_px", minimum=32, maximum=8192)
        fps = check_number(fps, "fps")
        self._pg = _import_pygame()  # fail at construction, not at the first frame

        self.area = area
        self.sweep_radius = sweep_radius  # the smallest of a mixed team
        self.sweep_radii = radii
        self.n_robots = n_robots
        self.render_mode = render_mode
        self.fps = fps

        bx0, by0, bx1, by1 = area.bounds
        pad = 0.03 * max(bx1 - bx0, by1 - by0)
        self._x0, self._y1 = bx0 - pad, by1 + pad
        span_x, span_y = bx1 - bx0 + 2 * pad, by1 - by0 + 2 * pad
        self.width = int(width_px)
        self.scale = self.width / span_x
        self.map_height = max(1, int(round(span_y * self.scale)))
        self.height = self.map_height + HEADER_PX

        n = self.n_robots
        self.colors = robot_colors(n)
        floor = np.array(FLOOR, dtype=float)
        self.tints = np.round(floor + _TINT * (self.colors - floor)).astype(np.uint8)
        self.floor_color = np.array(FLOOR, dtype=np.uint8)
        self.wall_color = np.array(WALL, dtype=np.uint8)
        self.overlap_color = np.array(OVERLAP, dtype=np.uint8)
        # Palette: 0 floor, 1..n robot tints, n+1 overlap, n+2..2n+1 trails, 2n+2 wall.
        self._palette = np.vstack(
            [self.floor_color, self.tints, self.overlap_color, self.colors, self.wall_color]
        ).astype(np.uint8)
        self._overlap_code = n + 1
        self._wall_code = 2 * n + 2

        self._mixed = bool(np.ptp(radii))
        self._inside = _raster_mask(area, self._x0, self._y1, self.scale, self.width, self.map_height)
        # The swept layers use blocks of q x q frame pixels, q chosen so that the (smallest)
        # sweep radius spans about _SWEEP_RADIUS_PX blocks: the cost of a step then does not
        # depend on the frame size.
        self.block = max(1, math.ceil(self.sweep_radius * self.scale / _SWEEP_RADIUS_PX))
        q = self.block
        self._sw, self._sh = -(-self.width // q), -(-self.map_height // q)
        self._rowmap = np.arange(self.map_height) // q
        self._colmap = np.arange(self.width) // q
        self._first = np.empty(self._sw * self._sh, dtype=np.int16)
        self._multi = np.empty(self._sw * self._sh, dtype=bool)
        self._trail = np.empty(self.width * self.map_height, dtype=np.int16)
        self._last_end = np.empty((n, 2))  # pixel coordinates of the last rasterised ends
        self._buf_a = np.empty((_BATCH, n, 2))
        self._buf_b = np.empty((_BATCH, n, 2))
        self._pending = 0
        self._canvas = None
        self._window = None
        self._clock = None
        self._font = None
        self.reset()

    # ------------------------------------------------------------------ state

    def reset(self):
        """Clear the swept layers and trails (the area layer is kept)."""
        self._first.fill(-1)
        self._multi.fill(False)
        self._trail.fill(-1)
        self._last_end.fill(np.nan)
        self._pending = 0

    def to_pixels(self, xy) -> np.ndarray:
        """Map coordinates to continuous pixel coordinates of the map part (column, row).

        Pixel ``(row j, column i)`` has its centre at ``(i, j)``; add :data:`HEADER_PX`
        to the row for the frame returned by :meth:`render`.
        """
        xy = np.asarray(xy, dtype=float)
        return np.stack(
            [(xy[..., 0] - self._x0) * self.scale - 0.5, (self._y1 - xy[..., 1]) * self.scale - 0.5],
            axis=-1,
        )

    def add_sweeps(self, starts, ends):
        """Record what each robot swept this step.

        Steps are buffered and rasterised in batches (when the buffer is full and
        before a frame is drawn), which keeps the per-step cost to a few
        microseconds.

        Parameters
        ----------
        starts, ends : array_like, shape (n_robots, 2)
            Robot ``i`` swept the capsule of its sweep radius around the
            segment ``starts[i] -> ends[i]`` (map units).

        Raises
        ------
        ValueError
            If a shape is not ``(n_robots, 2)`` or a value is not finite.
        """
        k = self._pending
        self._buf_a[k] = _check_points(starts, self.n_robots, "starts")
        self._buf_b[k] = _check_points(ends, self.n_robots, "ends")
        self._pending = k + 1
        if self._pending == _BATCH:
            self._flush()

    def _flush(self):
        """Rasterise the buffered steps."""
        m = self._pending
        if m == 0:
            return
        self._pending = 0
        a = self.to_pixels(self._buf_a[:m])  # (m, n, 2)
        b = self.to_pixels(self._buf_b[:m])
        prev = np.concatenate([self._last_end[None], b[:-1]])
        self._last_end[:] = b[-1]
        # The disc at a is already marked where this motion continues the last one.
        cont = np.all(np.abs(a - prev) <= 1e-9 * (1.0 + np.abs(a)), axis=2)
        seg_a, seg_b, seg_cont = a.reshape(-1, 2), b.reshape(-1, 2), cont.reshape(-1)
        owner = np.tile(np.arange(self.n_robots, dtype=np.int16), m)
        moving = np.any(seg_a != seg_b, axis=1)
        sweep = moving | ~seg_cont
        # Sweeps on the block grid, whose centres are at q*i + (q-1)/2 in frame pixels.
        q = self.block
        shift = (q - 1) / 2.0
        radius = np.tile(self.sweep_radii, m)[sweep] if self._mixed else self.sweep_radius
        idx, seg = _capsule_pixels(
            (seg_a[sweep] - shift) / q, (seg_b[sweep] - shift) / q,
            radius * self.scale / q, seg_cont[sweep], self._sw, self._sh,
        )
        self._mark_swept(idx, owner[sweep][seg])
        if moving.any():
            idx, seg = _capsule_pixels(
                seg_a[moving], seg_b[moving], _TRAIL_PX, np.zeros(int(moving.sum()), dtype=bool),
                self.width, self.map_height,
            )
            self._trail[idx] = owner[moving][seg]

    def _mark_swept(self, idx, rid):
        if idx.size == 0:
            return
        first, multi = self._first, self._multi
        f = first[idx]
        multi[idx[(f >= 0) & (f != rid)]] = True
        new = f < 0
        if new.any():
            fresh, frid = idx[new], rid[new]
            first[fresh] = frid
            # Two robots reaching a fresh pixel in the same step: one write wins, both swept it.
            multi[fresh[first[fresh] != frid]] = True

    # ------------------------------------------------------------------ drawing

    def _codes(self) -> np.ndarray:
        """Palette index of every frame pixel of the map part."""
        n = self.n_robots
        shape = (self._sh, self._sw)
        swept = np.where(self._multi, self._overlap_code, self._first + 1).reshape(shape)
        code = swept[self._rowmap][:, self._colmap]
        trail = self._trail.reshape(self.map_height, self.width)
        code = np.where(trail >= 0, trail + (n + 2), code)
        return np.where(self._inside, code, self._wall_code)

    def layers(self) -> dict:
        """Copies of the raster layers, each ``(map_height, width)``.

        ``inside`` (bool, pixel centre in the area), ``first`` (int16, first robot
        that swept the pixel or -1), ``multi`` (bool, swept by two robots or more),
        ``trail`` (int16, robot whose centre passed, or -1).
        """
        self._flush()
        shape = (self.map_height, self.width)
        blocks = (self._sh, self._sw)
        return {
            "inside": self._inside.copy(),
            "first": self._first.reshape(blocks)[self._rowmap][:, self._colmap],
            "multi": self._multi.reshape(blocks)[self._rowmap][:, self._colmap],
            "trail": self._trail.reshape(shape).copy(),
        }

    def render(self, positions, headings, robot_radius, info_text="", failed=None):
        """Draw one frame.

        Parameters
        ----------
        positions : array_like, shape (n_robots, 2)
            Robot centres in map units.
        headings : array_like, shape (n_robots,), or None
            Headings in radians (counter-clockwise from +x); None draws no heading tick.
        robot_radius : float or array_like of float
            Radius of each robot's body, in map units (one for all, or one per robot).
        info_text : str
            One line of text for the band at the top.
        failed : array_like of bool, shape (n_robots,), optional
            The robots that have failed (stopped for good): drawn grey with a dark cross and no
            sweep circle, so that they stand out from the working ones (default: none).

        Returns
        -------
        numpy.ndarray or None
            ``(height, width, 3)`` uint8 for ``"rgb_array"``; None for ``"human"``.
        """
        pg = self._pg
        n = self.n_robots
        pos = _check_points(positions, n, "positions")
        if headings is not None:
            head = np.asarray(headings, dtype=float).reshape(-1)
            if head.shape != (n,) or not np.isfinite(head).all():
                raise ValueError(f"headings must be {n} finite angles in radians (or None)")
        robot_radius = _per_robot(robot_radius, n, "robot_radius")
        if not isinstance(info_text, str):
            raise TypeError(f"info_text must be a str, got {type(info_text).__name__}")
        dead = _check_failed(failed, n)

        self._flush()
        if self._canvas is None:
            self._canvas = pg.Surface((self.width, self.height))
        canvas = self._canvas
        rgb = self._palette[self._codes()]
        canvas.blit(pg.image.frombuffer(rgb.tobytes(), (self.width, self.map_height), "RGB"),
                    (0, HEADER_PX))
        self._draw_outline(canvas)
        self._draw_robots(canvas, pos, None if headings is None else head, robot_radius, dead)
        self._draw_header(canvas, info_text)

        if self.render_mode == "human":
            if self._window is None:
                pg.display.init()
                self._window = pg.display.set_mode((self.width, self.height))
                pg.display.set_caption("coopsweep")
                self._clock = pg.time.Clock()
            pg.event.pump()
            self._window.blit(canvas, (0, 0))
            pg.display.flip()
            self._clock.tick(self.fps)
            return None
        buf = pg.image.tobytes(canvas, "RGB")
        return np.frombuffer(buf, dtype=np.uint8).reshape(self.height, self.width, 3).copy()

    def _draw_outline(self, canvas):
        pg = self._pg
        for ring in [self.area.exterior, *self.area.interiors]:
            pts = self.to_pixels(np.asarray(ring.coords)) + (0.5, 0.5 + HEADER_PX)
            pg.draw.lines(canvas, OUTLINE, True, pts.tolist(), 1)

    def _draw_robots(self, canvas, pos, head, robot_radius, dead):
        pg = self._pg
        px = self.to_pixels(pos) + (0.5, 0.5 + HEADER_PX)
        for i in range(self.n_robots):
            rr = max(2.0, float(robot_radius[i]) * self.scale)
            rs = float(self.sweep_radii[i]) * self.scale
            c = tuple(int(v) for v in self.colors[i])
            centre = (float(px[i, 0]), float(px[i, 1]))
            if dead[i]:  # stopped for good: a grey body with a cross, no sweep circle, no heading
                pg.draw.circle(canvas, FAILED, centre, rr)
                pg.draw.circle(canvas, OUTLINE, centre, rr, 1)
                d = rr / math.sqrt(2.0)
                width = max(1, round(rr / 4))
                for sx in (-1.0, 1.0):
                    pg.draw.line(canvas, OUTLINE, (centre[0] - d, centre[1] - sx * d),
                                 (centre[0] + d, centre[1] + sx * d), width)
                continue
            pg.draw.circle(canvas, c, centre, rs, 1)
            pg.draw.circle(canvas, c, centre, rr)
            pg.draw.circle(canvas, OUTLINE, centre, rr, 1)
            if head is not None:
                tip = (centre[0] + rr * math.cos(head[i]), centre[1] - rr * math.sin(head[i]))
                pg.draw.line(canvas, (255, 255, 255), centre, tip, 2)

    def _draw_header(self, canvas, text):
        pg = self._pg
        canvas.fill(HEADER, (0, 0, self.width, HEADER_PX))
        if not text:
            return
        if self._font is None:
            try:
                pg.font.init()
                self._font = pg.font.Font(None, 18)
            except (ImportError, NotImplementedError, RuntimeError):
                self._font = False  # pygame built without its font module: draw no text
        if self._font:
            canvas.blit(self._font.render(text, True, TEXT), (6, 4))

    def close(self):
        """Close the window (if one was opened); the renderer can still add sweeps."""
        if self._window is not None:
            self._pg.display.quit()
            self._window = None
            self._clock = None


def write_video(frames, path, fps=20):
    """Write frames to an animated GIF or an MP4 file.

    Parameters
    ----------
    frames : sequence of numpy.ndarray
        Equal-sized ``H x W x 3`` uint8 frames, as :meth:`Renderer.render` returns.
    path : str or os.PathLike
        Output file ending in ``.gif`` or ``.mp4``. Its folder must exist. MP4
        frames are padded (edge pixels repeated) to sides that are multiples of 16.
    fps : float
        Frames per second.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        If there are no frames, frames differ in shape or are not ``H x W x 3``
        uint8, ``fps`` is not positive, or the suffix is neither ``.gif`` nor ``.mp4``.
    DependencyNotInstalled
        If imageio is missing, or imageio-ffmpeg for ``.mp4``.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> frames = [np.full((8, 8, 3), v, dtype=np.uint8) for v in (0, 128, 255)]
    >>> out = write_video(frames, os.path.join(tempfile.mkdtemp(), "ep.gif"), fps=10)
    >>> out.suffix
    '.gif'
    """
    p = Path(os.fspath(path))
    suffix = p.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"video path must end in .gif or .mp4, got {str(p)!r}")
    fps = check_number(fps, "fps")
    frames = list(frames)
    if not frames:
        raise ValueError("no frames to write: collect env.render() results first")
    shape = np.shape(frames[0])
    if len(shape) != 3 or shape[2] != 3:
        raise ValueError(f"frames must be H x W x 3 RGB arrays, the first has shape {shape}")
    for k, f in enumerate(frames):
        if np.shape(f) != shape or np.asarray(f).dtype != np.uint8:
            raise ValueError(
                f"frame {k} has shape {np.shape(f)} and dtype {np.asarray(f).dtype}; every frame "
                f"must be uint8 with the first frame's shape {shape}"
            )
    if not p.parent.is_dir():
        raise ValueError(f"folder {str(p.parent)!r} does not exist: create it first")
    try:
        import imageio.v3 as iio
    except ImportError as exc:
        raise DependencyNotInstalled(
            f"writing videos needs imageio, which is not installed: run `{RENDER_INSTALL_HINT}`"
        ) from exc
    stack = np.stack(frames)
    if suffix == ".gif":
        # The pillow plugin takes the frame duration in milliseconds; loop=0 repeats forever.
        iio.imwrite(p, stack, extension=".gif", duration=1000.0 / fps, loop=0)
        return p
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError as exc:
        raise DependencyNotInstalled(
            "writing .mp4 needs imageio-ffmpeg, which is not installed: run "
            "`pip install imageio-ffmpeg` (or write a .gif)"
        ) from exc
    # The ffmpeg writer rescales frames whose sides are not multiples of 16; pad instead.
    h, w = shape[0], shape[1]
    stack = np.pad(stack, ((0, 0), (0, -h % 16), (0, -w % 16), (0, 0)), mode="edge")
    iio.imwrite(p, stack, plugin="FFMPEG", fps=float(fps))
    return p
