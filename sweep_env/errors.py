"""The environment's own exception types.

:class:`PlacementError` is what :meth:`sweep_env.sweep.SweepEnv.reset` raises when it cannot draw
start positions for the team: callers that have advice of their own for it (``sweep-compare`` names
its flags) catch the type, not the message's text.

Examples
--------
>>> import sweep_env
>>> from shapely.geometry import box
>>> env = sweep_env.parallel_env(area=box(0, 0, 60, 60), n_robots=40, sweep_radius=10.0)
>>> try:
...     env.reset(seed=0)
... except sweep_env.PlacementError as exc:
...     print(str(exc)[:25], isinstance(exc, ValueError))
could not place 40 robots True
"""

from __future__ import annotations

__all__ = ["PlacementError"]


class PlacementError(ValueError):
    """The robots do not fit: no start positions without overlap were found in the free space.

    A ``ValueError`` (bad input: too many robots or too large a body for the area), raised by
    ``reset`` when drawing the default starts fails; its message says what to change (fewer robots, a
    smaller ``robot_radius``, or ``start_positions``).
    """
