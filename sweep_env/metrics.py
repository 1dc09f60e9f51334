"""Episode metrics of the sweeping environment.

Examples
--------
>>> m = EpisodeMetrics(coverage=0.5, covered_area=50.0, coverable_area=100.0,
...                    overlap_area=0.0, overlap_ratio=0.0, resweep_area=0.0, collisions=0,
...                    wall_contacts=1, contact_time=0.2, blocked_distance=1.5,
...                    path_lengths=(10.0, 12.0), time=3.0, completion_time=None)
>>> m.to_dict()["path_lengths"]
[10.0, 12.0]
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

__all__ = ["METRIC_KEYS", "EpisodeMetrics"]

#: Keys of :meth:`EpisodeMetrics.to_dict`, in order.
METRIC_KEYS = (
    "coverage",
    "covered_area",
    "coverable_area",
    "overlap_area",
    "overlap_ratio",
    "resweep_area",
    "collisions",
    "wall_contacts",
    "contact_time",
    "blocked_distance",
    "path_lengths",
    "time",
    "completion_time",
)


@dataclass(frozen=True)
class EpisodeMetrics:
    """What an episode achieved and what it cost, all in the map's units and seconds.

    Attributes
    ----------
    coverage : float
        ``covered_area / coverable_area`` in [0, 1].
    covered_area : float
        Coverable area swept by the team.
    coverable_area : float
        Area of ``area.buffer(-r).buffer(r)``: all a disc of the sweep radius can touch.
    overlap_area : float or None
        Coverable area swept by two robots or more (``None`` when the environment
        keeps no per-robot swept sets: ``robot_sets=False``; so too the next two).
    overlap_ratio : float or None
        ``sum_i area(S_i) / area(union_i S_i) - 1`` over the coverable region, with
        ``S_i`` robot i's own swept set (0 when no two robots swept the same ground;
        0 before anything is swept). The union agrees with ``covered_area`` up to
        polygonisation (a few 1e-4).
    resweep_area : float or None
        Sum over robots of ``2*r*path_length_i + A_disc - area(S_i)``: the area a robot's
        sweep disc passed over more than once (0 for straight driving).
    collisions : int
        Robot-robot contacts begun (one per meeting of a pair).
    wall_contacts : int
        Robot-wall contacts begun.
    contact_time : float
        Simulated seconds robots spent in any contact, summed over robots.
    blocked_distance : float
        Sum over robots and steps of commanded travel minus achieved travel (only
        where positive: a robot pushed further than commanded is not counted).
    path_lengths : tuple of float
        Distance driven by each robot (sum of its per-step displacements).
    time : float
        Simulated seconds elapsed.
    completion_time : float or None
        First time coverage reached the goal, ``None`` if it has not.
    """

    coverage: float
    covered_area: float
    coverable_area: float
    overlap_area: float | None
    overlap_ratio: float | None
    resweep_area: float | None
    collisions: int
    wall_contacts: int
    contact_time: float
    blocked_distance: float
    path_lengths: tuple
    time: float
    completion_time: float | None

    def __post_init__(self):
        object.__setattr__(self, "path_lengths", tuple(float(x) for x in self.path_lengths))
        for name in ("covered_area", "coverable_area", "overlap_area", "contact_time",
                     "blocked_distance", "time"):
            v = getattr(self, name)
            if v is None and name == "overlap_area":
                continue
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"EpisodeMetrics.{name} must be finite and >= 0, got {v!r}")
        for name in ("collisions", "wall_contacts"):
            v = getattr(self, name)
            if int(v) != v or v < 0:
                raise ValueError(f"EpisodeMetrics.{name} must be a count >= 0, got {v!r}")
            object.__setattr__(self, name, int(v))
        if not (0.0 <= self.coverage <= 1.0 + 1e-9):
            raise ValueError(f"EpisodeMetrics.coverage must lie in [0, 1], got {self.coverage!r}")
        if any(not (math.isfinite(x) and x >= 0) for x in self.path_lengths):
            raise ValueError(f"EpisodeMetrics.path_lengths must be >= 0, got {self.path_lengths}")
        if self.completion_time is not None and not self.completion_time >= 0:
            raise ValueError(
                f"EpisodeMetrics.completion_time must be >= 0 or None, got {self.completion_time!r}"
            )

    def to_dict(self) -> dict:
        """Plain dict with the keys ``METRIC_KEYS`` (``path_lengths`` as a list).

        Examples
        --------
        >>> list(EpisodeMetrics(0, 0, 1, 0, 0, 0, 0, 0, 0, 0, (), 0, None).to_dict())[:3]
        ['coverage', 'covered_area', 'coverable_area']
        """
        d = asdict(self)
        d["path_lengths"] = list(self.path_lengths)
        return {k: d[k] for k in METRIC_KEYS}
