"""Reward terms of the sweeping environment, as small pure functions.

Per robot ``i`` and step, the *local* reward is

    ``new_area_i / coverable - overlap_weight * new_overlap_i / coverable
    - collision_weight * collided_i``

where ``new_area_i`` is the coverable area robot ``i`` added to the team's
coverage, ``new_overlap_i`` the coverable area it swept this step, outside its own
previous capsule, that was covered already (by a team mate or by itself earlier),
and ``collided_i`` whether it touched a robot or a wall during the step. The reward handed out mixes local and team
reward with one ratio, as in the MPE2 scenarios:
``reward_i = (1 - team_ratio) * local_i + team_ratio * mean(local)``, the mean taken
over the robots acting in the step (a failed robot no longer counts).

Examples
--------
>>> import numpy as np
>>> local = local_rewards(np.array([10.0, 0.0]), np.array([0.0, 4.0]),
...                       np.array([False, True]), 100.0,
...                       overlap_weight=0.5, collision_weight=0.01)
>>> local.tolist()
[0.1, -0.03]
>>> mix_team(local, 0.5).round(6).tolist()
[0.0675, 0.0025]
"""

from __future__ import annotations

import numpy as np

__all__ = ["local_rewards", "mix_team"]


def local_rewards(
    new_area: np.ndarray,
    new_overlap: np.ndarray,
    collided: np.ndarray,
    coverable_area: float,
    *,
    overlap_weight: float,
    collision_weight: float,
) -> np.ndarray:
    """Each robot's own reward for one step (see the module docstring).

    Examples
    --------
    >>> import numpy as np
    >>> local_rewards(np.array([5.0]), np.array([0.0]), np.array([False]), 50.0,
    ...               overlap_weight=1.0, collision_weight=1.0).tolist()
    [0.1]
    """
    return (
        np.asarray(new_area, dtype=float) / coverable_area
        - overlap_weight * np.asarray(new_overlap, dtype=float) / coverable_area
        - collision_weight * np.asarray(collided, dtype=float)
    )


def mix_team(local: np.ndarray, team_ratio: float, live: np.ndarray | None = None) -> np.ndarray:
    """Blend local rewards with their team mean: ``(1 - ratio) * local + ratio * mean``.

    Parameters
    ----------
    local : numpy.ndarray, shape (k,)
        Each robot's local reward.
    team_ratio : float
        Weight of the team mean, in [0, 1].
    live : numpy.ndarray of bool, shape (k,), optional
        The robots of the team (those acting in the step); the mean is theirs
        alone (None: every robot). The entries of the others are their local rewards.

    Examples
    --------
    >>> import numpy as np
    >>> mix_team(np.array([1.0, 0.0]), 1.0).tolist()
    [0.5, 0.5]
    >>> mix_team(np.array([1.0, 0.0, 0.0]), 1.0, live=np.array([True, True, False])).tolist()
    [0.5, 0.5, 0.0]
    """
    local = np.asarray(local, dtype=float)
    if team_ratio == 0.0:
        return local.copy()
    if live is None:
        return (1.0 - team_ratio) * local + team_ratio * float(np.mean(local))
    live = np.asarray(live, dtype=bool)
    if not live.any():
        raise ValueError("mix_team: live marks no robot; the team mean needs at least one")
    out = local.copy()
    out[live] = (1.0 - team_ratio) * local[live] + team_ratio * float(np.mean(local[live]))
    return out
