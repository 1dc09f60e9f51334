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

*Finishing terms* (optional, all off by default; :func:`finish_rewards`) pay for the
last of the ground, which the area term above pays least for as it gets scarce:

- ``scarcity_cap`` (1: off): the area term ``new_area_i / coverable`` is multiplied by
  ``min(scarcity_cap, 1 / (1 - coverage))``, ``coverage`` the team's before the step;
  with a cap of 10 the last 10 % of the ground pays ten times as much per unit area.
- ``milestone_bonus`` (0: off): every acting robot gets it once for each of
  ``milestones`` (default 0.9, 0.95, 0.99) the team's coverage first reaches in the step.
- ``time_penalty`` (0: off): every acting robot loses it every step, so that finishing
  sooner pays.

They are the same for every robot of the step but the scarcity factor's, which scales
each robot's own area, so the team mix keeps them as they are.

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

__all__ = ["MILESTONES", "finish_rewards", "local_rewards", "milestones_reached", "mix_team", "scarcity_factor"]

#: Team coverages that earn ``milestone_bonus`` (see the module docstring).
MILESTONES = (0.9, 0.95, 0.99)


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


def scarcity_factor(coverage: float, cap: float) -> float:
    """How much more a unit of new ground pays at team coverage ``coverage``: ``min(cap, 1 / (1 - coverage))``.

    A cap of 1 (or less) gives 1: the plain area reward.

    Examples
    --------
    >>> scarcity_factor(0.0, 10.0), scarcity_factor(0.75, 10.0), scarcity_factor(0.95, 10.0)
    (1.0, 4.0, 10.0)
    >>> scarcity_factor(0.5, 1.0)
    1.0
    """
    if cap <= 1.0:
        return 1.0
    if coverage >= 1.0:
        return float(cap)
    return float(min(cap, 1.0 / (1.0 - coverage)))


def milestones_reached(before: float, after: float, milestones=MILESTONES) -> int:
    """How many of ``milestones`` a coverage that went from ``before`` to ``after`` reached in the step.

    A milestone ``m`` counts when ``before < m <= after``: once, in the step that reaches it.

    Examples
    --------
    >>> milestones_reached(0.89, 0.96), milestones_reached(0.9, 0.91), milestones_reached(0.5, 0.5)
    (2, 0, 0)
    """
    return sum(1 for m in milestones if before < m <= after)


def finish_rewards(
    new_area: np.ndarray,
    coverable_area: float,
    coverage_before: float,
    coverage_after: float,
    *,
    scarcity_cap: float = 1.0,
    milestone_bonus: float = 0.0,
    milestones=MILESTONES,
    time_penalty: float = 0.0,
) -> np.ndarray:
    """Each robot's finishing terms for one step, added to :func:`local_rewards` (module docstring).

    Parameters
    ----------
    new_area : numpy.ndarray, shape (k,)
        The coverable area each robot added to the team's coverage in the step.
    coverable_area : float
        The map's coverable area.
    coverage_before, coverage_after : float
        The team's coverage before and after the step.
    scarcity_cap, milestone_bonus, milestones, time_penalty
        See the module docstring; the defaults give zeros.

    Returns
    -------
    numpy.ndarray, shape (k,)
        The extra reward: ``(scarcity_factor - 1) * new_area / coverable`` (the area
        term's extra) ``+ milestone_bonus * milestones_reached - time_penalty``.

    Examples
    --------
    >>> import numpy as np
    >>> finish_rewards(np.array([2.0, 0.0]), 100.0, 0.9, 0.92, scarcity_cap=10.0,
    ...                milestone_bonus=0.5, time_penalty=0.01).round(6).tolist()
    [0.17, -0.01]
    >>> finish_rewards(np.array([2.0, 0.0]), 100.0, 0.89, 0.91, milestone_bonus=0.5).tolist()
    [0.5, 0.5]
    """
    new_area = np.asarray(new_area, dtype=float)
    extra = (scarcity_factor(coverage_before, scarcity_cap) - 1.0) * new_area / coverable_area
    return extra + (milestone_bonus * milestones_reached(coverage_before, coverage_after, milestones)
                    - time_penalty)
