"""Episode metrics of the sweeping environment.

Examples
--------
>>> m = EpisodeMetrics(coverage=0.5, covered_area=50.0, coverable_area=100.0,
...                    overlap_area=0.0, overlap_ratio=0.0, resweep_area=0.0, collisions=0,
...                    wall_contacts=1, contact_time=0.2, blocked_distance=1.5,
...                    path_lengths=(10.0, 12.0), time=3.0, completion_time=None)
>>> m.to_dict()["path_lengths"], m.failures, m.repairs
([10.0, 12.0], {}, {})

The team's abilities, one value per robot (the environment always fills them in):

>>> EpisodeMetrics(0, 0, 1, 0, 0, 0, 0, 0, 0, 0, (0.0, 0.0), 0, None, speeds=(20, 10),
...                sweep_radii=(15, 10), robot_radii=(9, 6)).to_dict()["speeds"]
[20.0, 10.0]
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from areas.checks import check_int, check_number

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
    "failures",
    "repairs",
    "speeds",
    "sweep_radii",
    "robot_radii",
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
        Area of ``area.buffer(-r).buffer(r)``: all a disc of the sweep radius can touch
        (a mixed team's: the union of those of its radii).
    overlap_area : float or None
        Coverable area swept by two robots or more (``None`` when the environment
        keeps no per-robot swept sets: ``robot_sets=False``; so too the next two).
    overlap_ratio : float or None
        ``sum_i area(S_i) / area(union_i S_i) - 1`` over the coverable region, with
        ``S_i`` robot i's own swept set (0 when no two robots swept the same ground;
        0 before anything is swept). The union agrees with ``covered_area`` up to
        polygonisation (a few 1e-4).
    resweep_area : float or None
        Sum over robots of ``2*r_i*path_length_i + A_disc(r_i) - area(S_i)``: the area a
        robot's sweep disc passed over more than once (0 for straight driving).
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
    failures : dict of str to float
        The robots that failed during the episode, ``{agent: failure time}`` (the
        scheduled time, seconds); ``{}`` when none did (the default). A failed
        robot's path length stops growing at its failure.
    repairs : dict of str to int
        Fallbacks that changed a result during the episode, ``{name: count}`` with
        only non-zero counts (``{}`` when none happened; the default). The
        environment reports its coverage tracker's (``TiledCoverage.repairs``, e.g.
        a union retried on a grid), merged with its own; a fallback that gives the
        same answer is not a repair.
    speeds, sweep_radii, robot_radii : tuple of float
        The team's abilities, one per robot in agent order: largest speed (units/s),
        sweep radius and body radius (``()`` when not given; each non-empty one has
        as many entries as ``path_lengths``).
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
    failures: dict = field(default_factory=dict)
    repairs: dict = field(default_factory=dict)
    speeds: tuple = ()
    sweep_radii: tuple = ()
    robot_radii: tuple = ()

    def __post_init__(self):
        def number(name, value, **bounds):
            return check_number(value, f"EpisodeMetrics.{name}", **bounds)

        put = object.__setattr__
        put(self, "path_lengths", tuple(number("path_lengths", x, minimum=0.0) for x in self.path_lengths))
        for name in ("covered_area", "coverable_area", "overlap_area", "contact_time",
                     "blocked_distance", "time"):
            v = getattr(self, name)
            if not (v is None and name == "overlap_area"):
                put(self, name, number(name, v, minimum=0.0))
        for name in ("collisions", "wall_contacts"):
            put(self, name, check_int(getattr(self, name), f"EpisodeMetrics.{name}", minimum=0))
        # round-off of an area ratio may pass 1 by a few ulps
        put(self, "coverage", number("coverage", self.coverage, minimum=0.0, maximum=1.0 + 1e-9))
        if self.completion_time is not None:
            put(self, "completion_time", number("completion_time", self.completion_time, minimum=0.0))
        if not isinstance(self.failures, dict):
            raise TypeError(f"EpisodeMetrics.failures must be a dict {{agent: time}}, got {self.failures!r}")
        put(self, "failures", {str(k): number(f"failures[{k!r}]", v, minimum=0.0)
                               for k, v in self.failures.items()})
        if not isinstance(self.repairs, dict):
            raise TypeError(f"EpisodeMetrics.repairs must be a dict {{name: count}}, got {self.repairs!r}")
        put(self, "repairs", {str(k): check_int(v, f"EpisodeMetrics.repairs[{k!r}]", minimum=1)
                              for k, v in sorted(self.repairs.items())})
        for name in ("speeds", "sweep_radii", "robot_radii"):
            values = tuple(number(name, x) for x in getattr(self, name))
            if values and len(values) != len(self.path_lengths):
                raise ValueError(f"EpisodeMetrics.{name} has {len(values)} values for {len(self.path_lengths)} "
                                 "robots: give one per robot (or none)")
            put(self, name, values)

    def to_dict(self) -> dict:
        """Plain dict with the keys ``METRIC_KEYS`` (``path_lengths`` and the abilities as lists,
        ``failures`` and ``repairs`` copies).

        Examples
        --------
        >>> list(EpisodeMetrics(0, 0, 1, 0, 0, 0, 0, 0, 0, 0, (), 0, None).to_dict())[:3]
        ['coverage', 'covered_area', 'coverable_area']
        """
        d = asdict(self)
        for name in ("path_lengths", "speeds", "sweep_radii", "robot_radii"):
            d[name] = list(getattr(self, name))
        d["failures"] = dict(self.failures)
        d["repairs"] = dict(self.repairs)
        return {k: d[k] for k in METRIC_KEYS}
