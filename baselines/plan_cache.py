"""A small cache of plans, so that a harness process plans once per (map, robots, radius, starts).

The planned teams plan at every reset. In a sweep over seeds the planner's inputs are often the
same from one episode to the next: the path starts of ``place_robots=True`` and ``--starts planned``
do not depend on the seed, and neither do depot starts. :func:`cached_plan` keys a plan on every
input of the planner (the work area's WKB, the robot count, the radius, the start positions'
bytes, the cost model and the other options) and returns the same :class:`planners.Plan` object
for the same key. With random starts the positions differ per seed, so only the start-free plan
of ``place_robots=True`` is reused there. Plans are not changed by their users (a re-plan makes a
new one), so sharing them is safe.

The cache lives in one process (each harness worker has its own) and holds the last
:data:`MAX_PLANS` plans.

Examples
--------
>>> from shapely.geometry import box
>>> from planners import plan_sweep
>>> clear_plans()
>>> a = cached_plan(plan_sweep, box(0, 0, 100, 60), 2, 10.0)
>>> b = cached_plan(plan_sweep, box(0, 0, 100, 60), 2, 10.0)
>>> a is b, cache_info()
(True, {'hits': 1, 'misses': 1, 'size': 1})
>>> cached_plan(plan_sweep, box(0, 0, 100, 60), 2, 10.0, starts=[(5, 5), (95, 55)]) is a
False
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
import shapely

__all__ = ["MAX_PLANS", "cache_info", "cached_plan", "clear_plans"]

#: Plans kept per process (the least recently used goes first).
MAX_PLANS = 32

_plans: OrderedDict = OrderedDict()
_stats = {"hits": 0, "misses": 0}


def _freeze(value):
    """A hashable stand-in for one planner argument (arrays by dtype, shape and bytes)."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, shapely.Geometry):
        return ("geometry", shapely.to_wkb(value))
    if isinstance(value, np.ndarray) or (isinstance(value, (list, tuple))
                                         and all(isinstance(v, (list, tuple, np.ndarray)) for v in value)):
        arr = np.ascontiguousarray(np.asarray(value, dtype=float))
        return ("array", arr.shape, arr.tobytes())
    if isinstance(value, (list, tuple)):
        return (type(value).__name__, tuple(_freeze(v) for v in value))
    if isinstance(value, dict):
        return ("dict", tuple(sorted((k, _freeze(v)) for k, v in value.items())))
    try:
        hash(value)
    except TypeError:
        return None  # not hashable: the call is not cached
    return value


def cached_plan(planner, area, n_robots, radius, **options):
    """``planner(area, n_robots, radius, **options)``, or the plan it gave for the same inputs.

    Parameters
    ----------
    planner : callable
        A planner such as :func:`planners.plan_sweep` or :func:`planners.plan_boustrophedon`.
    area : shapely.geometry.Polygon
    n_robots : int
    radius : float
    **options
        The planner's keyword arguments (``starts``, ``cost_model``, ...). An option that
        cannot be keyed (an unhashable object other than arrays, lists, tuples and dicts)
        makes the call uncached.

    Returns
    -------
    Plan
        The same object for the same inputs: treat it as read-only.
    """
    frozen = [_freeze(area), _freeze(n_robots), _freeze(radius)]
    frozen += [(k, _freeze(v)) for k, v in sorted(options.items())]
    if any(f is None and v is not None for f, v in zip(frozen[:3], (area, n_robots, radius), strict=True)) \
            or any(f[1] is None and options[f[0]] is not None for f in frozen[3:]):
        _stats["misses"] += 1
        return planner(area, n_robots, radius, **options)
    key = (planner, tuple(frozen))
    if key in _plans:
        _stats["hits"] += 1
        _plans.move_to_end(key)
        return _plans[key]
    _stats["misses"] += 1
    plan = planner(area, n_robots, radius, **options)
    _plans[key] = plan
    while len(_plans) > MAX_PLANS:
        _plans.popitem(last=False)
    return plan


def cache_info() -> dict:
    """Hits, misses and the number of plans held."""
    return {**_stats, "size": len(_plans)}


def clear_plans() -> None:
    """Forget every plan and reset the counts."""
    _plans.clear()
    _stats.update(hits=0, misses=0)
