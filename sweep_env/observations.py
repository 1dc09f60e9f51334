"""Observation blocks of the sweeping environment and their spaces.

A robot's observation is one float32 vector made of the selected blocks, in this
order (``BLOCK_NAMES``: the default blocks ``OBS_BLOCKS``, then the optional ones,
``OPTIONAL_BLOCKS``, which are off unless named in ``obs_blocks``):

========== ================== ===============================================================
block      size               content
========== ================== ===============================================================
position   2                  own centre, mapped from the area's bounds to [-1, 1]
velocity   2                  own achieved velocity (last step) / ``max_speed``, clipped to
                              [-2, 2] (``VELOCITY_BOUND``: contacts can push a robot faster)
heading    2                  (cos, sin) of own heading
neighbors  3 * n_neighbors    nearest other robots, nearest first: (dx, dy) / map size and a
                              validity flag 1; missing neighbours are (0, 0, 0)
rays       n_rays             range sensor: distance from the centre to the first wall,
                              obstacle or robot along each ray / ``ray_range``, capped at 1
patch      patch_size ** 2    local coverage samples on a square grid of half-width
                              ``patch_extent`` centred on the robot: 0 = coverable and not yet
                              swept (work to do), 1 = inside the area with nothing to do
                              (swept, or never coverable), -1 = outside the area
ability    2                  optional: own max speed / the team's largest max speed, own sweep
                              radius / the team's largest sweep radius, each in (0, 1] (1 and 1
                              for every robot of a uniform team)
coverage_  coverage_grid ** 2 optional: the unswept fraction of each cell of a coarse grid over
map        + 2                the area's bounds, in [0, 1], then the offset to the nearest cell
                              with work left / map size, in [-1, 1]
                              (:mod:`sweep_env.coverage_map`; exact, from the swept geometry)
========== ================== ===============================================================

With omni kinematics (world-frame velocity actions) the rays and the patch are
world-aligned (ray 0 points along +x, patch rows run along +y); with unicycle
kinematics they turn with the robot (ray 0 points ahead, patch rows run along the
heading), matching the frame the actions are given in. ``neighbors`` is always
world-aligned.

The environment decides which robots a block sees (see ``SweepEnv``): a failed robot is
no neighbour, and its body meets the rays unless ``failed_body="removed"``; with
``position_noise`` the position, neighbours and patch read the observed positions and
the rays the true ones. The rays meet each other robot's disc at its own radius.

Examples
--------
>>> spec = ObservationSpec(n_neighbors=2, n_rays=8, patch_size=3)
>>> spec.layout()["rays"]
slice(12, 20, None)
>>> spec.size
29
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from areas.checks import check_int, check_number

from .coverage_map import coverage_map_size
from .kernels import neighbor_block, ray_distances

__all__ = [
    "BLOCK_NAMES",
    "OBS_BLOCKS",
    "OPTIONAL_BLOCKS",
    "VELOCITY_BOUND",
    "ObservationSpec",
    "RayCaster",
    "ability_block",
    "cast_rays",
    "nearest_neighbors",
    "patch_offsets",
]

#: The blocks of the default observation, in order.
OBS_BLOCKS = ("position", "velocity", "heading", "neighbors", "rays", "patch")
#: Blocks that are off unless ``obs_blocks`` names them (they come after the default ones).
OPTIONAL_BLOCKS = ("ability", "coverage_map")
#: Every block name, in the order the blocks appear in an observation.
BLOCK_NAMES = OBS_BLOCKS + OPTIONAL_BLOCKS
#: Bound of the velocity block, in units of ``max_speed``: a robot pushed by a contact
#: can move faster than commanded (random rollouts reach about 1.25), so the block is
#: clipped to ``[-VELOCITY_BOUND, VELOCITY_BOUND]``.
VELOCITY_BOUND = 2.0


@dataclass(frozen=True)
class ObservationSpec:
    """Which observation blocks to build and their sizes.

    Parameters
    ----------
    blocks : tuple of str
        Names from ``BLOCK_NAMES`` (kept in that order, duplicates rejected); the
        default is ``OBS_BLOCKS`` (no optional block).
    n_neighbors : int
        Nearest robots reported (>= 0).
    n_rays : int
        Range-sensor rays (>= 0), evenly spaced over the full turn.
    ray_range : float
        Longest distance a ray reports (> 0); set by the environment.
    patch_size : int
        Samples per side of the coverage patch (>= 1).
    patch_extent : float
        Half-width of the patch (> 0); set by the environment.
    coverage_grid : int
        Cells per side of the optional ``coverage_map`` block (>= 1).

    Examples
    --------
    >>> ObservationSpec(blocks=("position", "rays"), n_rays=4).size
    6
    >>> ObservationSpec(blocks=("ability", "position")).layout()
    {'position': slice(0, 2, None), 'ability': slice(2, 4, None)}
    """

    blocks: tuple = OBS_BLOCKS
    n_neighbors: int = 2
    n_rays: int = 16
    ray_range: float = 60.0
    patch_size: int = 9
    patch_extent: float = 45.0
    coverage_grid: int = 8

    def __post_init__(self):
        blocks = self.blocks
        if isinstance(blocks, str) or not all(isinstance(b, str) for b in blocks):
            raise TypeError(
                f"obs_blocks must be a sequence of block names from {BLOCK_NAMES}, got {blocks!r}"
            )
        unknown = [b for b in blocks if b not in BLOCK_NAMES]
        if unknown:
            raise ValueError(f"unknown observation block(s) {unknown}: choose from {BLOCK_NAMES}")
        if len(set(blocks)) != len(blocks):
            raise ValueError(f"obs_blocks lists a block twice: {blocks!r}")
        if not blocks:
            raise ValueError(f"obs_blocks is empty: choose at least one of {BLOCK_NAMES}")
        object.__setattr__(self, "blocks", tuple(b for b in BLOCK_NAMES if b in blocks))
        for name in ("n_neighbors", "n_rays"):
            object.__setattr__(self, name, check_int(getattr(self, name), name, minimum=0))
        object.__setattr__(self, "patch_size", check_int(self.patch_size, "patch_size", minimum=1))
        object.__setattr__(self, "coverage_grid", check_int(self.coverage_grid, "coverage_grid", minimum=1))
        for name in ("ray_range", "patch_extent"):
            object.__setattr__(self, name, check_number(getattr(self, name), name))

    def block_sizes(self) -> dict:
        """Size of each selected block, in order."""
        sizes = {
            "position": 2,
            "velocity": 2,
            "heading": 2,
            "neighbors": 3 * self.n_neighbors,
            "rays": self.n_rays,
            "patch": self.patch_size**2,
            "ability": 2,
            "coverage_map": coverage_map_size(self.coverage_grid),
        }
        return {b: sizes[b] for b in self.blocks}

    def layout(self) -> dict:
        """``{block: slice}`` into the observation vector."""
        out, start = {}, 0
        for name, size in self.block_sizes().items():
            out[name] = slice(start, start + size)
            start += size
        return out

    @property
    def size(self) -> int:
        """Length of the observation vector."""
        return sum(self.block_sizes().values())

    def space(self) -> spaces.Box:
        """The float32 Box of one robot's observation."""
        low, high = [], []
        bounds = {
            "position": (-1.0, 1.0),
            # Contacts can push a robot faster than commanded: the environment clips this block.
            "velocity": (-VELOCITY_BOUND, VELOCITY_BOUND),
            "heading": (-1.0, 1.0),
            "neighbors": (-1.0, 1.0),
            "rays": (0.0, 1.0),
            "patch": (-1.0, 1.0),
            # fractions of the team's largest speed and sweep radius: in (0, 1]
            "ability": (0.0, 1.0),
            # unswept fractions in [0, 1], then the offset to the nearest work in [-1, 1]
            "coverage_map": (np.r_[np.zeros(self.coverage_grid**2), -1.0, -1.0], 1.0),
        }
        for name, size in self.block_sizes().items():
            lo, hi = bounds[name]
            low.append(np.full(size, lo, dtype=np.float32))
            high.append(np.full(size, hi, dtype=np.float32))
        return spaces.Box(np.concatenate(low), np.concatenate(high), dtype=np.float32)


def ability_block(max_speeds, sweep_radii) -> np.ndarray:
    """The ``ability`` rows of a team, shape (k, 2), float32: each robot's max speed
    and sweep radius as fractions of the team's largest.

    Examples
    --------
    >>> ability_block([20.0, 20.0, 10.0], [15.0, 15.0, 12.0]).tolist()
    [[1.0, 1.0], [1.0, 1.0], [0.5, 0.800000011920929]]
    """
    v = np.asarray(max_speeds, dtype=float).reshape(-1)
    r = np.asarray(sweep_radii, dtype=float).reshape(-1)
    if v.shape != r.shape or not v.size or not (np.isfinite(v).all() and np.isfinite(r).all()) \
            or (v <= 0).any() or (r <= 0).any():
        raise ValueError("max_speeds and sweep_radii must be as many finite numbers > 0, one per robot")
    return np.stack([v / v.max(), r / r.max()], axis=1).astype(np.float32)


def nearest_neighbors(positions: np.ndarray, n_neighbors: int, scale: np.ndarray) -> np.ndarray:
    """Relative positions of each robot's nearest others, shape (k, 3*n_neighbors).

    Rows hold ``(dx/scale_x, dy/scale_y, 1)`` per neighbour, nearest first (ties by
    index), padded with zeros when there are fewer than ``n_neighbors`` others.

    Examples
    --------
    >>> import numpy as np
    >>> nearest_neighbors(np.array([[0.0, 0.0], [3.0, 0.0]]), 2, np.array([10.0, 10.0]))
    array([[ 0.3,  0. ,  1. ,  0. ,  0. ,  0. ],
           [-0.3,  0. ,  1. ,  0. ,  0. ,  0. ]], dtype=float32)
    """
    positions = np.ascontiguousarray(positions, dtype=float).reshape(-1, 2)
    return neighbor_block(positions, int(n_neighbors), np.asarray(scale, dtype=float).reshape(2))


def cast_rays(
    origins: np.ndarray,
    angles: np.ndarray,
    seg_a: np.ndarray,
    seg_b: np.ndarray,
    robot_radius: float,
    ray_range: float,
) -> np.ndarray:
    """Distance along each ray to the first wall segment or other robot disc, capped.

    Parameters
    ----------
    origins : numpy.ndarray, shape (k, 2)
        Ray origins (robot centres); robot ``i``'s own disc is ignored by its rays.
    angles : numpy.ndarray, shape (k, n)
        Ray directions (radians).
    seg_a, seg_b : numpy.ndarray, shape (m, 2)
        Wall segment end points.
    robot_radius : float or array_like of float
        Radius of the other robots' discs (one per robot of ``origins`` for a
        mixed team).
    ray_range : float
        Cap on the distance.

    Returns
    -------
    numpy.ndarray, shape (k, n)
        Distances in ``[0, ray_range]``.

    Examples
    --------
    >>> import numpy as np
    >>> a, b = np.array([[5.0, -10.0]]), np.array([[5.0, 10.0]])
    >>> cast_rays(np.zeros((1, 2)), np.array([[0.0, np.pi]]), a, b, 1.0, 8.0)
    array([[5., 8.]])
    """
    ray_range = check_number(ray_range, "ray_range")
    o = np.ascontiguousarray(origins, dtype=float).reshape(-1, 2)
    radii = _radii(robot_radius, len(o))
    a = np.ascontiguousarray(seg_a, dtype=float).reshape(-1, 2)
    e = np.ascontiguousarray(seg_b, dtype=float).reshape(-1, 2) - a
    ang = np.asarray(angles, dtype=float)
    inf = np.full_like(a, np.inf)  # no culling
    return ray_distances(o, np.cos(ang), np.sin(ang), a, e, -inf, inf, radii, float(ray_range))


def _radii(robot_radius, k: int) -> np.ndarray:
    """Disc radii of ``k`` robots, shape (k,): a number for all, or one per robot (checked)."""
    if np.ndim(robot_radius) == 0:
        return np.full(k, check_number(robot_radius, "robot_radius"))
    radii = np.ascontiguousarray(robot_radius, dtype=float).reshape(-1)
    if radii.shape != (k,) or not np.isfinite(radii).all() or (radii <= 0).any():
        raise ValueError(f"robot_radius must be a number > 0 or {k} finite numbers > 0 (one per ray origin), "
                         f"got {robot_radius!r}")
    return radii


class RayCaster:
    """Range sensor over fixed wall segments, with everything per-map computed once.

    Equivalent to :func:`cast_rays` (the same distances) but faster in a step loop:
    the segment directions and boxes are stored, the loops are compiled
    (:func:`sweep_env.kernels.ray_distances`), and a segment is tested only by the
    robots within ``ray_range`` of its box.

    Parameters
    ----------
    seg_a, seg_b : numpy.ndarray, shape (m, 2)
        Wall segment end points.
    robot_radius : float or array_like of float
        Radius of the robots' discs (other robots block rays): a number, or one
        per robot (then :meth:`cast` takes the ``robot_radii`` of the origins it
        is given, or casts from all of them).
    ray_range : float
        Cap on the distance.
    angles : numpy.ndarray, shape (n,), optional
        Fixed ray directions (radians) for :meth:`cast` calls without angles.

    Examples
    --------
    >>> import numpy as np
    >>> a, b = np.array([[5.0, -10.0]]), np.array([[5.0, 10.0]])
    >>> RayCaster(a, b, 1.0, 8.0, angles=np.array([0.0, np.pi])).cast(np.zeros((1, 2)))
    array([[5., 8.]])
    """

    def __init__(self, seg_a, seg_b, robot_radius: float, ray_range: float, angles=None):
        self.seg_a = np.ascontiguousarray(seg_a, dtype=float).reshape(-1, 2)
        self.seg_b = np.ascontiguousarray(seg_b, dtype=float).reshape(-1, 2)
        if self.seg_a.shape != self.seg_b.shape:
            raise ValueError(
                f"seg_a and seg_b must have the same shape (m, 2), got {self.seg_a.shape} "
                f"and {self.seg_b.shape}"
            )
        self.robot_radius = (check_number(robot_radius, "robot_radius") if np.ndim(robot_radius) == 0
                             else _radii(robot_radius, np.size(robot_radius)))
        self.ray_range = check_number(ray_range, "ray_range")
        self._e = self.seg_b - self.seg_a
        self._smin = np.minimum(self.seg_a, self.seg_b) - self.ray_range
        self._smax = np.maximum(self.seg_a, self.seg_b) + self.ray_range
        self._fixed = None
        self._rows: dict = {}
        self._radii_rows: dict = {}
        if angles is not None:
            ang = np.asarray(angles, dtype=float).reshape(-1)
            self._fixed = (ang, np.cos(ang), np.sin(ang))

    def cast(self, origins: np.ndarray, angles=None, robot_radii=None) -> np.ndarray:
        """Distances, shape (k, n), from ``origins`` (k, 2) along ``angles`` (k, n)
        (or the fixed angles given at construction), capped at ``ray_range``.

        ``robot_radii`` (k,): the disc radii of the robots at ``origins`` (default:
        those given at construction)."""
        o = np.ascontiguousarray(origins, dtype=float).reshape(-1, 2)
        k = len(o)
        radii = self._disc_radii(k) if robot_radii is None else _radii(robot_radii, k)
        if angles is None:
            if self._fixed is None:
                raise ValueError("no fixed angles were given: pass angles of shape (k, n_rays)")
            dx, dy = self._fixed_rows(k)
        else:
            ang = np.asarray(angles, dtype=float)
            if ang.ndim != 2 or ang.shape[0] != k:
                raise ValueError(f"angles must have shape ({k}, n_rays), got {ang.shape}")
            dx, dy = np.cos(ang), np.sin(ang)
        return ray_distances(o, dx, dy, self.seg_a, self._e, self._smin, self._smax, radii, self.ray_range)

    def _disc_radii(self, k: int) -> np.ndarray:
        radii = self._radii_rows.get(k)
        if radii is None:
            radii = self._radii_rows[k] = _radii(self.robot_radius, k)
        return radii

    def _fixed_rows(self, k: int):
        rows = self._rows.get(k)
        if rows is None:
            _, dx, dy = self._fixed
            rows = self._rows[k] = (np.tile(dx, (k, 1)), np.tile(dy, (k, 1)))
        return rows


def patch_offsets(patch_size: int, extent: float) -> np.ndarray:
    """Sample offsets of the coverage patch in the robot frame, shape (patch_size**2, 2).

    Row-major: ``offsets[i * patch_size + j] = (u_i, v_j)`` with ``u`` and ``v``
    running from ``-extent`` to ``extent`` (a single sample sits at the centre).

    Examples
    --------
    >>> patch_offsets(3, 1.0)[:3].tolist()
    [[-1.0, -1.0], [-1.0, 0.0], [-1.0, 1.0]]
    """
    u = np.linspace(-extent, extent, patch_size) if patch_size > 1 else np.zeros(1)
    uu, vv = np.meshgrid(u, u, indexing="ij")
    return np.stack([uu.ravel(), vv.ravel()], axis=1)
