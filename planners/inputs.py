"""Checks of the planners' input, before any work: the area, the radius, the robots, their starts.

The geometry itself (free space, coverable region, area bound) lives in
:mod:`areas.region`, shared with the environment.

Examples
--------
>>> from shapely.geometry import box
>>> area, k, r, free = validate_inputs(box(0, 0, 100, 60), 2, 10.0)
>>> k, r, round(free.area, 6)
(2, 10.0, 3200.0)
"""

from __future__ import annotations

import numpy as np

from areas import free_space, validate_area
from areas.checks import check_int, check_number

__all__ = [
    "MAX_AREA_RATIO",
    "check_cost_model",
    "check_late",
    "check_per_robot",
    "check_points",
    "check_radius",
    "check_robots",
    "check_starts",
    "check_team_speeds",
    "check_work",
    "validate_inputs",
]

#: The largest work area / r² (and area / spacing²) the planners take on by default. Their work
#: grows faster than this ratio: kurabayashi1996 at r = 1.5 (ratio 17,000) plans in about 40 s and
#: 170 MB on a 2-core machine; at r = 1e-3 on ``cross`` (ratio 1.8e10) it would never finish.
MAX_AREA_RATIO = 20_000.0


def check_radius(radius) -> float:
    """Validate a sweep radius (map units) and return it as float."""
    return check_number(radius, "radius")


def check_robots(n_robots) -> int:
    """Validate the number of robots and return it as int."""
    return check_int(n_robots, "n_robots", minimum=1)


def check_points(points, k: int, name: str) -> np.ndarray:
    """Validate one position per robot (``name`` in the messages): a finite (k, 2) array."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a sequence of (x, y) positions, one per robot") from None
    if arr.shape != (k, 2):
        raise ValueError(f"{name} must have shape ({k}, 2), one (x, y) per robot, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or infinite coordinates; give finite positions")
    return arr


def check_starts(starts, k: int):
    """Validate robot start positions: None, or a finite (k, 2) array."""
    return None if starts is None else check_points(starts, k, "starts")


def check_per_robot(values, k: int, name: str) -> list[float]:
    """One finite number > 0 per robot (speeds, radii), as a list of float.

    Examples
    --------
    >>> check_per_robot((1, 0.5), 2, "speeds")
    [1.0, 0.5]
    >>> check_per_robot((1, 0.5), 3, "speeds")
    Traceback (most recent call last):
    ...
    ValueError: speeds has 2 values for 3 robots; give one per robot
    """
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
        raise TypeError(f"{name} must be a sequence of numbers, one per robot, got {type(values).__name__}")
    if len(values) != k:
        raise ValueError(f"{name} has {len(values)} values for {k} robots; give one per robot")
    return [check_number(v, f"{name}[{i}]") for i, v in enumerate(values)]


def check_team_speeds(speeds, k: int, cost_model=None, speed=None, turn_rate=None):
    """``(speeds, cost model)``: one speed per robot or None, and the cost model they price with.

    With ``speeds`` each robot's time is the team's unit-speed cost at its own speed
    (:func:`planners.split.speed_models`), so the cost model is the unit-speed one
    (with ``turn_rate`` if given); without, :func:`check_cost_model`.

    Examples
    --------
    >>> check_team_speeds([1, 0.5], 2)
    ([1.0, 0.5], CostModel(alpha=1.0, beta=1.0, turn_cost=0.0))
    >>> check_team_speeds([1, 0.5], 2, speed=2.0)
    Traceback (most recent call last):
    ...
    ValueError: give either speed (one for all robots) or speeds (one per robot), not both
    """
    if speeds is None:
        return None, check_cost_model(cost_model, speed, turn_rate)
    speeds = check_per_robot(speeds, k, "speeds")
    if speed is not None:
        raise ValueError("give either speed (one for all robots) or speeds (one per robot), not both")
    return speeds, (check_cost_model(cost_model) if turn_rate is None else check_cost_model(cost_model, 1.0, turn_rate))


def check_late(late, k: int, unit: str = "plan time units") -> np.ndarray:
    """How much later each of ``k`` robots starts (>= 0, finite), as an array; zeros for None.

    Examples
    --------
    >>> check_late(None, 2).tolist()
    [0.0, 0.0]
    >>> check_late([1.5, -1], 2)
    Traceback (most recent call last):
    ...
    ValueError: late must be finite and >= 0 (how much later each robot starts), got [1.5, -1.0]
    """
    if late is None:
        return np.zeros(k)
    try:
        arr = np.asarray(late, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"late must be a sequence of numbers ({unit}), one per robot of the plan") from None
    if arr.shape != (k,):
        raise ValueError(f"late must hold one number per robot of the plan ({k}), got shape {arr.shape}")
    if not (np.isfinite(arr).all() and (arr >= 0).all()):
        raise ValueError(f"late must be finite and >= 0 (how much later each robot starts), got {arr.tolist()}")
    return arr


def check_cost_model(cost_model, speed=None, turn_rate=None):
    """The cost model from ``cost_model`` or the ``speed``/``turn_rate`` shorthand (default: length)."""
    from .plan import CostModel

    if speed is None and turn_rate is not None:
        raise ValueError("turn_rate needs speed: give speed (map units per second) too")
    if cost_model is None:
        return CostModel.time(speed, turn_rate) if speed is not None else CostModel()
    if speed is not None or turn_rate is not None:
        raise ValueError("give either cost_model or speed/turn_rate, not both")
    if not isinstance(cost_model, CostModel):
        raise TypeError(f"cost_model must be a planners.CostModel, got {type(cost_model).__name__}")
    return cost_model


def check_work(area, length: float, name: str, max_area_ratio: float = MAX_AREA_RATIO) -> None:
    """Refuse a problem whose work area / ``length``² exceeds ``max_area_ratio`` (a bound on the work).

    ``length`` is the sweep radius or the spacing of the paths (``name`` says which).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> check_work(box(0, 0, 100, 100), 1.0, "radius")
    >>> check_work(box(0, 0, 1000, 1000), 1.0, "radius")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: work area / radius^2 = 1e+06 is above the limit max_area_ratio = 20000 ...
    """
    limit = check_number(max_area_ratio, "max_area_ratio")
    ratio = float(area.area) / (length * length)
    if ratio > limit:
        raise ValueError(
            f"work area / {name}^2 = {ratio:.4g} is above the limit max_area_ratio = {limit:g} (planning time "
            f"and memory grow faster than it): use a {name} of at least {(area.area / limit) ** 0.5:.3g} here, "
            f"or pass a larger max_area_ratio (sweep-plan --max-area-ratio) to plan it anyway"
        )


def validate_inputs(area, n_robots, radius, *, max_area_ratio: float = MAX_AREA_RATIO, frame=None):
    """Check planner input before any work; return ``(area, k, r, free)``.

    ``frame`` (an :class:`areas.frame.LocalFrame`, optional): ``area`` is given in that
    local frame, and messages report positions in map coordinates.

    Raises
    ------
    TypeError, ValueError
        For a non-polygon, an invalid or empty polygon, non-finite coordinates,
        a bad radius or robot count, a work area / r² above ``max_area_ratio``
        (see :func:`check_work`), and a radius so large that the disc fits
        nowhere in the area.
    """
    poly = validate_area(area)
    r = check_radius(radius)
    k = check_robots(n_robots)
    check_work(poly, r, "radius", max_area_ratio)
    free = free_space(poly, r)
    if free.is_empty or free.area <= 0 and free.length <= 0:
        minx, miny, maxx, maxy = poly.bounds if frame is None else frame.to_map(poly).bounds
        raise ValueError(
            f"a disc of radius {r:g} fits nowhere in the work area (bounds {minx:.10g},{miny:.10g} – "
            f"{maxx:.10g},{maxy:.10g}); nothing is coverable: use a smaller radius"
        )
    return poly, k, r, free
