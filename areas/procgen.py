"""Procedural work areas: rooms, walls with doorways and obstacles, drawn from a seed.

:func:`random_area` builds a work area in three named steps:

1. a shell (a rectangle, sometimes with one room cut away so that it becomes an
   L, U or notched outline) split into rooms by binary space partition; every
   interior wall has one or two doorways at least ``2 * sweep_radius +
   door_margin`` wide, and a later wall never ends inside an earlier doorway;
2. obstacles of several shapes (rectangles, triangles, discs, L-shapes, each at
   a random angle) placed inside the rooms;
3. a check of the result: the free space of the sweeping disc,
   ``areas.free_space(area, sweep_radius)``, must be one connected Polygon and
   the coverable area (``areas.coverable_region``) must be at least
   ``min_coverable`` of the area. Obstacles that cut the free space apart or eat
   too much coverage are dropped until the check passes.

Walls that touch the outer wall become part of the shell (the result is
``shell - walls - obstacles``); a wall piece between two doorways stands free and
becomes a hole, like the obstacles. Everything is drawn from one
``numpy.random.Generator``, so the same seed gives the same polygon bit for bit.
This module needs shapely and numpy only.

Examples
--------
>>> from areas import random_area
>>> area = random_area(7)
>>> area.is_valid and area.geom_type == "Polygon"
True
>>> random_area(7).equals_exact(area, tolerance=0.0)
True
>>> from areas import free_space
>>> free_space(area, 15.0).geom_type  # one connected free space
'Polygon'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Real

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, box

from .checks import check_bool, check_int, check_number
from .region import coverable_region, free_space
from .validation import validate_area

__all__ = ["RandomLayout", "random_area", "random_layout"]


# Side lengths of a drawn map, in sweep radii (150-400 units for the default radius 15).
_SIZE_RANGE = (10.0, 80.0 / 3.0)
# Allowed side lengths when the caller gives one, in sweep radii.
_SIZE_LIMITS = (6.0, 200.0)
_MAX_OBSTACLES = 24
_LAYOUT_TRIES = 6
_REPAIR_ROUNDS = 8
# Disc obstacles are 32-gons (8 segments a quarter), as the built-in pillars.
_DISC_SEGMENTS = 32


@dataclass(frozen=True)
class RandomLayout:
    """A procedural work area and the parts it was built from.

    Attributes
    ----------
    area : Polygon
        The work area (``shell - walls - obstacles``), normalised as
        :func:`areas.validate_area` returns it.
    sweep_radius : float
        The radius the area was checked for.
    size : tuple of float
        Width and height of the bounding rectangle of the shell.
    shell : Polygon
        The outline before walls and obstacles (a rectangle, or one with a room cut away).
    walls : tuple of Polygon
        The wall pieces (rectangles) that were subtracted from the shell.
    doorways : tuple of Polygon
        The opening of each doorway: a rectangle as wide as the doorway and as
        deep as its wall. It lies inside ``area``.
    door_widths : tuple of float
        The width of each doorway, in the order of ``doorways``.
    obstacles : tuple of Polygon
        The obstacles that were kept, before they were merged with each other and the walls.
    coverable_fraction : float
        ``coverable_region(area, r).area / area.area`` (:mod:`areas.region`).
    """

    area: Polygon
    sweep_radius: float
    size: tuple[float, float]
    shell: Polygon
    walls: tuple[Polygon, ...]
    doorways: tuple[Polygon, ...]
    door_widths: tuple[float, ...]
    obstacles: tuple[Polygon, ...]
    coverable_fraction: float

    def __post_init__(self):
        for name in ("area", "shell"):
            value = getattr(self, name)
            if not isinstance(value, Polygon) or value.is_empty:
                raise TypeError(f"RandomLayout.{name} must be a non-empty shapely Polygon")
        if len(self.doorways) != len(self.door_widths):
            raise ValueError(
                f"RandomLayout has {len(self.doorways)} doorways but {len(self.door_widths)} "
                "door_widths: give one width per doorway"
            )
        if not (math.isfinite(self.sweep_radius) and self.sweep_radius > 0):
            raise ValueError(f"RandomLayout.sweep_radius must be finite and > 0, got {self.sweep_radius}")
        if not 0.0 <= self.coverable_fraction <= 1.0 + 1e-9:
            raise ValueError(
                f"RandomLayout.coverable_fraction must be in [0, 1], got {self.coverable_fraction}"
            )


# --------------------------------------------------------------------------- arguments


def _as_generator(rng) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, bool) or not isinstance(rng, (int, np.integer)):
        raise TypeError(
            f"rng must be an int seed >= 0 or a numpy.random.Generator, got {type(rng).__name__}; "
            "e.g. random_area(42) or random_area(np.random.default_rng(42))"
        )
    if rng < 0:
        raise ValueError(f"rng seed must be >= 0, got {rng}")
    return np.random.default_rng(int(rng))


def _check_size(size, r: float) -> tuple[float, float] | None:
    if size is None:
        return None
    if isinstance(size, Real) and not isinstance(size, bool):
        sides = (size, size)
    elif isinstance(size, (tuple, list, np.ndarray)) and len(size) == 2:
        sides = tuple(size)
    else:
        raise TypeError(
            f"size must be None (drawn), one number (a square) or a (width, height) pair, got {size!r}"
        )
    lo, hi = _SIZE_LIMITS[0] * r, _SIZE_LIMITS[1] * r
    out = []
    for label, side in zip(("width", "height"), sides, strict=True):
        s = check_number(side, f"size {label}")
        if not lo <= s <= hi:
            raise ValueError(
                f"size {label} {s:g} is out of range for sweep_radius {r:g}: give a side between "
                f"{_SIZE_LIMITS[0]:g}*sweep_radius = {lo:g} (room for the sweeping disc) and "
                f"{_SIZE_LIMITS[1]:g}*sweep_radius = {hi:g}"
            )
        out.append(s)
    return out[0], out[1]


# --------------------------------------------------------------------------- step 1: rooms


@dataclass
class _Cell:
    """A BSP cell between wall centre lines; ``half`` is each side's half wall thickness."""

    x0: float
    y0: float
    x1: float
    y1: float
    half: dict  # side ("l", "r", "b", "t") -> half thickness of the wall there (0 on the shell)
    doors: dict  # side -> list of (lo, hi) doorway intervals along that side

    def room(self) -> tuple[float, float, float, float]:
        h = self.half
        return self.x0 + h["l"], self.y0 + h["b"], self.x1 - h["r"], self.y1 - h["t"]


@dataclass
class _Wall:
    vertical: bool  # True: at x = pos, spanning y; False: at y = pos, spanning x
    pos: float
    thickness: float
    lo: float  # cell extent along the wall (wall centre lines or the shell)
    hi: float
    lo_outer: bool  # whether the ends meet the shell (pieces then run past it)
    hi_outer: bool
    doors: list  # (a, b) openings along the wall


def _draw_rooms(rng, w, h, r, door_min, door_clear):
    """Split the rectangle [0, w] x [0, h] into rooms; return leaf cells and walls."""
    min_room = max(3.0 * r, door_min)
    root = _Cell(0.0, 0.0, w, h, dict.fromkeys("lrbt", 0.0), {s: [] for s in "lrbt"})
    leaves, walls = [], []
    stack = [(root, 0)]
    while stack:
        cell, depth = stack.pop()
        if depth > 0 and rng.random() < 0.1 + 0.22 * depth:
            leaves.append(cell)
            continue
        split = _split_cell(rng, cell, r, min_room, door_min, door_clear)
        if split is None:
            leaves.append(cell)
            continue
        a, b, wall = split
        walls.append(wall)
        stack.append((b, depth + 1))
        stack.append((a, depth + 1))
    return leaves, walls


def _split_cell(rng, cell, r, min_room, door_min, door_clear):
    rx0, ry0, rx1, ry1 = cell.room()
    rw, rh = rx1 - rx0, ry1 - ry0
    if rw > 1.25 * rh:
        order = [True]
    elif rh > 1.25 * rw:
        order = [False]
    else:
        order = [True, False] if rng.random() < 0.5 else [False, True]
    for vertical in order:
        t = rng.uniform(0.25 * r, 0.6 * r)
        lo_room, hi_room = (rx0, rx1) if vertical else (ry0, ry1)
        s_lo, s_hi = lo_room + min_room + t / 2, hi_room - min_room - t / 2
        if s_lo >= s_hi:
            continue
        # A new wall must not end inside a doorway of the walls it meets.
        across = cell.doors["b"] + cell.doors["t"] if vertical else cell.doors["l"] + cell.doors["r"]
        pos = None
        for s in rng.uniform(s_lo, s_hi, size=8):
            if all(s + t / 2 + door_clear <= a or s - t / 2 - door_clear >= b for a, b in across):
                pos = float(s)
                break
        if pos is None:
            continue
        span_lo, span_hi = (ry0, ry1) if vertical else (rx0, rx1)
        doors = _draw_doors(rng, span_lo, span_hi, r, door_min)
        if vertical:
            wall = _Wall(True, pos, t, cell.y0, cell.y1, cell.half["b"] == 0.0,
                         cell.half["t"] == 0.0, doors)
            a = _Cell(cell.x0, cell.y0, pos, cell.y1, {**cell.half, "r": t / 2},
                      {"l": cell.doors["l"], "r": doors,
                       "b": [d for d in cell.doors["b"] if d[1] <= pos],
                       "t": [d for d in cell.doors["t"] if d[1] <= pos]})
            b = _Cell(pos, cell.y0, cell.x1, cell.y1, {**cell.half, "l": t / 2},
                      {"l": doors, "r": cell.doors["r"],
                       "b": [d for d in cell.doors["b"] if d[0] >= pos],
                       "t": [d for d in cell.doors["t"] if d[0] >= pos]})
        else:
            wall = _Wall(False, pos, t, cell.x0, cell.x1, cell.half["l"] == 0.0,
                         cell.half["r"] == 0.0, doors)
            a = _Cell(cell.x0, cell.y0, cell.x1, pos, {**cell.half, "t": t / 2},
                      {"b": cell.doors["b"], "t": doors,
                       "l": [d for d in cell.doors["l"] if d[1] <= pos],
                       "r": [d for d in cell.doors["r"] if d[1] <= pos]})
            b = _Cell(cell.x0, pos, cell.x1, cell.y1, {**cell.half, "b": t / 2},
                      {"b": doors, "t": cell.doors["t"],
                       "l": [d for d in cell.doors["l"] if d[0] >= pos],
                       "r": [d for d in cell.doors["r"] if d[0] >= pos]})
        return a, b, wall
    return None


def _draw_doors(rng, lo, hi, r, door_min):
    """One or two doorways inside the open span [lo, hi] of a new wall."""
    length = hi - lo
    width = float(min(rng.uniform(door_min, door_min + 0.8 * r), length))
    if length >= 4.0 * door_min and rng.random() < 0.35:
        mid = lo + length / 2
        w2 = float(min(rng.uniform(door_min, door_min + 0.8 * r), mid - lo))
        a1 = float(rng.uniform(lo, mid - width))
        a2 = float(rng.uniform(mid, hi - w2))
        return [(a1, a1 + width), (a2, a2 + w2)]
    a = float(rng.uniform(lo, hi - width))
    return [(a, a + width)]


def _wall_pieces(wall: _Wall) -> list[Polygon]:
    # Pieces meeting the shell run a little past it so the difference leaves no sliver;
    # pieces meeting another wall stop at its centre line (inside its material).
    t = wall.thickness
    lo = wall.lo - (t if wall.lo_outer else 0.0)
    hi = wall.hi + (t if wall.hi_outer else 0.0)
    cuts = [lo]
    for a, b in sorted(wall.doors):
        cuts += [a, b]
    cuts.append(hi)
    pieces = []
    for a, b in zip(cuts[::2], cuts[1::2], strict=True):
        if b - a <= 0.0:
            continue
        if wall.vertical:
            pieces.append(box(wall.pos - t / 2, a, wall.pos + t / 2, b))
        else:
            pieces.append(box(a, wall.pos - t / 2, b, wall.pos + t / 2))
    return pieces


def _doorway(wall: _Wall, a: float, b: float) -> Polygon:
    t = wall.thickness
    if wall.vertical:
        return box(wall.pos - t / 2, a, wall.pos + t / 2, b)
    return box(a, wall.pos - t / 2, b, wall.pos + t / 2)


def _door_rooms(wall: _Wall, a: float, b: float, rooms: list) -> tuple[int, int]:
    """Indices of the two rooms a doorway joins."""
    mid = (a + b) / 2
    off = wall.thickness / 2 + 1e-6
    if wall.vertical:
        probes = [(wall.pos - off, mid), (wall.pos + off, mid)]
    else:
        probes = [(mid, wall.pos - off), (mid, wall.pos + off)]
    found = []
    for px, py in probes:
        for i, (x0, y0, x1, y1) in enumerate(rooms):
            if x0 <= px <= x1 and y0 <= py <= y1:
                found.append(i)
                break
        else:
            found.append(-1)
    return found[0], found[1]


def _connected_without(n_rooms: int, links: list, drop: int) -> bool:
    keep = [i for i in range(n_rooms) if i != drop]
    adj = {i: set() for i in keep}
    for i, j in links:
        if i != drop and j != drop and i >= 0 and j >= 0:
            adj[i].add(j)
            adj[j].add(i)
    seen, todo = {keep[0]}, [keep[0]]
    while todo:
        for j in adj[todo.pop()]:
            if j not in seen:
                seen.add(j)
                todo.append(j)
    return len(seen) == len(keep)


def _draw_shell_and_walls(rng, w, h, r, door_min, with_walls):
    """Step 1: the shell and its wall pieces and doorways."""
    door_clear = 0.25 * r
    if not with_walls:
        shell = box(0.0, 0.0, w, h)
        if rng.random() < 0.4:
            shell = _cut_corner(rng, shell, w, h, r)
        return shell, [], [], []
    leaves, walls = _draw_rooms(rng, w, h, r, door_min, door_clear)
    rooms = [c.room() for c in leaves]
    doors = [(wall, a, b) for wall in walls for a, b in wall.doors]
    links = [_door_rooms(wall, a, b, rooms) for wall, a, b in doors]
    shell = box(0.0, 0.0, w, h)
    if len(leaves) >= 3 and rng.random() < 0.4:
        # Cut away one room on the outline (not spanning it) whose loss keeps the rest joined.
        candidates = []
        for i, c in enumerate(leaves):
            on = {"l": c.x0 == 0.0, "r": c.x1 == w, "b": c.y0 == 0.0, "t": c.y1 == h}
            if any(on.values()) and not (on["l"] and on["r"]) and not (on["b"] and on["t"]):
                if _connected_without(len(leaves), links, i):
                    candidates.append(i)
        if candidates:
            gone = candidates[int(rng.integers(len(candidates)))]
            c = leaves[gone]
            shell = Polygon(shell.difference(box(c.x0, c.y0, c.x1, c.y1)))
            kept = [k for k, link in enumerate(links) if gone not in link]
            doors = [doors[k] for k in kept]
            for wall in walls:
                wall.doors = [(a, b) for ww, a, b in doors if ww is wall]
    pieces = [p for wall in walls for p in _wall_pieces(wall)]
    doorways = [_doorway(wall, a, b) for wall, a, b in doors]
    widths = [b - a for _, a, b in doors]
    return shell, pieces, doorways, widths


def _cut_corner(rng, shell, w, h, r):
    cw = rng.uniform(0.2, 0.45) * w
    ch = rng.uniform(0.2, 0.45) * h
    if min(w - cw, h - ch) < 4.0 * r:
        return shell
    # Corners are set from the shell's own edges: w - cw + cw need not equal w in floats.
    xs = (0.0, cw) if rng.random() < 0.5 else (w - cw, w)
    ys = (0.0, ch) if rng.random() < 0.5 else (h - ch, h)
    return Polygon(shell.difference(box(xs[0], ys[0], xs[1], ys[1])))


# --------------------------------------------------------------------------- step 2: obstacles


def _obstacle_coords(rng, kind: int, r: float) -> np.ndarray:
    """Outline of one obstacle centred on the origin (before rotation)."""
    if kind == 0:  # rectangle
        hw, hh = rng.uniform(0.25 * r, 1.5 * r, size=2)
        return np.array([(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)])
    if kind == 1:  # triangle with no sliver angle
        rad = rng.uniform(0.8 * r, 2.0 * r)
        gaps = rng.uniform(0.5 * np.pi, 0.8 * np.pi, size=2)
        ang = np.array([0.0, gaps[0], gaps[0] + gaps[1]])
        return rad * np.column_stack([np.cos(ang), np.sin(ang)])
    if kind == 2:  # disc, polygonised like a buffer with quad_segs=8
        rad = rng.uniform(0.4 * r, 1.5 * r)
        ang = np.linspace(0.0, 2.0 * np.pi, _DISC_SEGMENTS, endpoint=False)
        return rad * np.column_stack([np.cos(ang), np.sin(ang)])
    # L-shape
    a, b = rng.uniform(1.5 * r, 3.5 * r, size=2)
    t = rng.uniform(0.5 * r, 1.2 * r)
    pts = np.array([(0, 0), (a, 0), (a, t), (t, t), (t, b), (0, b)], dtype=float)
    return pts - pts.mean(axis=0)


def _draw_obstacles(rng, base: Polygon, doorways: list, n: int, r: float) -> list[Polygon]:
    """Step 2: up to ``n`` obstacles inside ``base`` and clear of the doorways, from 3n candidates."""
    if n == 0:
        return []
    x0, y0, x1, y1 = base.bounds
    m = 3 * n
    kinds = rng.integers(0, 4, size=m)
    angles = rng.uniform(0.0, 2.0 * np.pi, size=m)
    centres = rng.uniform((x0, y0), (x1, y1), size=(m, 2))
    polys = []
    for kind, ang, centre in zip(kinds, angles, centres, strict=True):
        pts = _obstacle_coords(rng, int(kind), r)
        c, s = math.cos(ang), math.sin(ang)
        pts = pts @ np.array([[c, s], [-s, c]]) + centre
        polys.append(shapely.polygons(pts))
    polys = np.array(polys, dtype=object)
    shapely.prepare(base)
    inside = shapely.contains_properly(base, polys)
    if doorways:
        # Keep a radius of clearance so no obstacle narrows a doorway.
        inside &= ~shapely.dwithin(polys, shapely.union_all(doorways), r)
    return list(polys[inside][:n])


# --------------------------------------------------------------------------- step 3: check


def _canonical(geom):
    # The form validate_area returns (most often a fixed point of it).
    return shapely.normalize(shapely.orient_polygons(geom))


def _check(area, r: float, min_coverable: float):
    """Free space, whether it is one Polygon, and the coverable fraction."""
    free = free_space(area, r)
    if free.is_empty:
        return free, False, 0.0
    cover = coverable_region(area, r).area / area.area
    ok = isinstance(area, Polygon) and isinstance(free, Polygon) and cover >= min_coverable
    return free, ok, cover


def _guilty(area, free, obstacles: list, r: float, cover: float, min_coverable: float):
    """Indices of the obstacles to drop so that the next check can pass."""
    obs = np.array(obstacles, dtype=object)
    if isinstance(area, MultiPolygon):
        # Obstacles closed a region off: drop those touching any part but the largest.
        parts = sorted(area.geoms, key=lambda g: g.area)
        return np.flatnonzero(shapely.dwithin(obs, shapely.union_all(parts[:-1]), 1e-6 * r))
    if isinstance(free, MultiPolygon):
        parts = sorted(free.geoms, key=lambda g: g.area)
        # The cut-off parts are bounded by obstacles lying within r of them.
        bad = np.flatnonzero(shapely.dwithin(obs, shapely.union_all(parts[:-1]), 1.05 * r))
        if bad.size:
            return bad
        return np.arange(len(obstacles))
    if cover < min_coverable:
        return np.arange(len(obstacles) // 2, len(obstacles))
    return np.arange(len(obstacles))


# --------------------------------------------------------------------------- public


def random_layout(
    rng,
    *,
    sweep_radius: float = 15.0,
    size=None,
    walls: bool | None = None,
    obstacles: int | None = None,
    door_margin: float | None = None,
    min_coverable: float = 0.6,
) -> RandomLayout:
    """Draw a procedural work area and return it with the parts it was built from.

    Parameters are those of :func:`random_area`, which returns ``.area`` of this.

    Returns
    -------
    RandomLayout

    Examples
    --------
    >>> layout = random_layout(3, walls=True)
    >>> all(w >= 2 * 15.0 + 0.25 * 15.0 for w in layout.door_widths)
    True
    >>> layout.coverable_fraction >= 0.6
    True
    """
    r = check_number(sweep_radius, "sweep_radius")
    fixed = _check_size(size, r)
    if walls is not None:
        check_bool(walls, "walls (True, False or None: drawn)")
    if obstacles is not None:
        check_int(obstacles, "obstacles (None: drawn)", minimum=0, maximum=200)
    # doorways are 2*sweep_radius + door_margin wide at least
    margin = 0.25 * r if door_margin is None else check_number(door_margin, "door_margin")
    # corners are never coverable: a fraction above 0.95 may be unreachable
    min_coverable = check_number(min_coverable, "min_coverable", maximum=0.95)
    gen = _as_generator(rng)
    door_min = 2.0 * r + margin

    for attempt in range(_LAYOUT_TRIES + 1):
        w, h = fixed if fixed is not None else tuple(gen.uniform(*_SIZE_RANGE, size=2) * r)
        w, h = float(w), float(h)
        last = attempt == _LAYOUT_TRIES
        with_walls = False if last else (bool(walls) if walls is not None else gen.random() < 0.65)
        if last:
            # Fallback that always passes: a plain rectangle without walls.
            shell, pieces, doorways, widths = box(0.0, 0.0, w, h), [], [], []
        else:
            shell, pieces, doorways, widths = _draw_shell_and_walls(
                gen, w, h, r, door_min, with_walls
            )
        base = _canonical(shell.difference(shapely.union_all(pieces)) if pieces else shell)
        free, ok, cover = _check(base, r, min_coverable)
        if not ok:
            continue
        if obstacles is None:
            n_max = min(_MAX_OBSTACLES, int(base.area / (45.0 * r * r)))
            n_obs = int(gen.integers(0, n_max + 1))
        else:
            n_obs = int(obstacles)
        kept = _draw_obstacles(gen, base, doorways, n_obs, r)
        area = base
        for _ in range(_REPAIR_ROUNDS):
            if not kept:
                area = base
                break
            area = _canonical(base.difference(shapely.union_all(kept)))
            free, ok, cover = _check(area, r, min_coverable)
            if ok and area.is_valid:
                break
            drop = set(_guilty(area, free, kept, r, cover, min_coverable).tolist())
            kept = [o for i, o in enumerate(kept) if i not in drop]
        else:
            kept, area = [], base
        if area is base:
            free, ok, cover = _check(base, r, min_coverable)
        final = validate_area(area, name="random area")
        if final.wkb != area.wkb:
            # Normalising again can reorder vertices, and buffers follow the order in
            # their last digits: the promise is about the polygon returned, so check it.
            free, ok, cover = _check(final, r, min_coverable)
            if not ok and not last:
                continue
        area = final
        return RandomLayout(
            area=area,
            sweep_radius=r,
            size=(w, h),
            shell=shell,
            walls=tuple(pieces),
            doorways=tuple(doorways),
            door_widths=tuple(float(x) for x in widths),
            obstacles=tuple(kept),
            coverable_fraction=float(min(cover, 1.0)),
        )
    raise AssertionError("unreachable: the last attempt is a plain rectangle")  # pragma: no cover


def random_area(
    rng,
    *,
    sweep_radius: float = 15.0,
    size=None,
    walls: bool | None = None,
    obstacles: int | None = None,
    door_margin: float | None = None,
    min_coverable: float = 0.6,
) -> Polygon:
    """Draw a procedural work area: rooms, walls with doorways, and obstacles.

    Parameters
    ----------
    rng : int or numpy.random.Generator
        A seed (int >= 0) or a generator, which is advanced. The same seed gives
        the same polygon bit for bit.
    sweep_radius : float
        Radius of the sweeping disc the area must suit: doorways are wider than
        its diameter and the free space ``free_space(area, sweep_radius)``
        is one connected Polygon.
    size : None, float or (float, float)
        Width and height of the bounding rectangle. None draws each side in
        ``[10, 26.7] * sweep_radius`` (150-400 for the default radius); a number
        gives a square. Each side must lie in ``[6, 200] * sweep_radius``.
    walls : bool or None
        Whether to split the area into rooms; None draws it (about two in three).
        A map too small for two rooms of ``3 * sweep_radius`` has none.
    obstacles : int or None
        How many obstacles to try to place (some may be dropped by the check or
        find no room); None draws it from the area's size.
    door_margin : float or None
        Doorways are at least ``2 * sweep_radius + door_margin`` wide; None means
        ``0.25 * sweep_radius``.
    min_coverable : float
        Least fraction of the area the disc must be able to cover (the opening
        ``coverable_region(area, sweep_radius)``), in (0, 0.95].

    Returns
    -------
    Polygon
        A valid, normalised work area whose holes are obstacles (and free-standing
        wall pieces); walls joined to the outer wall are part of its shell.

    Raises
    ------
    TypeError
        If ``rng`` is neither an int nor a Generator, or an option has the wrong type.
    ValueError
        If ``sweep_radius`` is not finite and positive, a side of ``size`` is out of
        range for it, or another option is out of range.

    See Also
    --------
    random_layout : the same area together with its walls, doorways and obstacles.

    Examples
    --------
    >>> area = random_area(11, sweep_radius=10.0, size=(200.0, 150.0))
    >>> area.bounds[2] <= 200.0 and area.bounds[3] <= 150.0
    True
    >>> free_space(area, 10.0).geom_type
    'Polygon'
    """
    return random_layout(
        rng,
        sweep_radius=sweep_radius,
        size=size,
        walls=walls,
        obstacles=obstacles,
        door_margin=door_margin,
        min_coverable=min_coverable,
    ).area
