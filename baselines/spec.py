"""One episode to run, as plain values: what the harness sends to its worker processes.

A :class:`RunSpec` holds names and numbers only (no environment, no policy
object), so that it pickles to worker processes under every start method and to
Ray workers, and an episode depends on its spec alone.

Examples
--------
>>> spec = RunSpec("planned", "cross", n_robots=2, radius=15.0, seed=0, max_time=60.0)
>>> spec.label
'planned cross k=2 r=15 seed 0'
>>> RunSpec("planned", n_robots=0)
Traceback (most recent call last):
...
ValueError: RunSpec.n_robots must be >= 1, got 0
"""

from __future__ import annotations

from dataclasses import dataclass, field

from areas.checks import check_bool, check_int, check_number

__all__ = ["RunSpec"]


@dataclass(frozen=True)
class RunSpec:
    """One episode to run: a policy on a map with k robots of sweep radius r, from a seed.

    Attributes
    ----------
    policy : str
        A policy name known to :mod:`baselines.registry` (built-in or registered).
    map : str
        Built-in map name or WKT/GeoJSON path (or ``"random"``: a procedural area drawn from the seed).
    n_robots, radius, seed
        The team, its sweep radius, the episode seed.
    max_time : float
        Simulated seconds before truncation.
    env_kwargs, policy_kwargs : dict
        More keyword arguments for the environment and the policy.
    record_trajectory : bool
        Keep every robot's positions (for plots) in the record under ``"trajectory"``, and the
        episode's work area as WKT under ``"area_wkt"``.
    """

    policy: str
    map: str = "kurabayashi1996"
    n_robots: int = 5
    radius: float = 15.0
    seed: int = 0
    max_time: float = 300.0
    env_kwargs: dict = field(default_factory=dict)
    policy_kwargs: dict = field(default_factory=dict)
    record_trajectory: bool = False

    def __post_init__(self):
        if not isinstance(self.policy, str) or not self.policy:
            raise ValueError(f"RunSpec.policy must be a policy name, got {self.policy!r}")
        check_int(self.n_robots, "RunSpec.n_robots", minimum=1)
        check_number(self.radius, "RunSpec.radius")
        check_int(self.seed, "RunSpec.seed", minimum=0)
        check_number(self.max_time, "RunSpec.max_time")
        check_bool(self.record_trajectory, "RunSpec.record_trajectory")
        for name in ("env_kwargs", "policy_kwargs"):
            if not isinstance(getattr(self, name), dict):
                raise TypeError(f"RunSpec.{name} must be a dict, got {type(getattr(self, name)).__name__}")
        if self.env_kwargs.get("robot_sets", True) is not True:
            raise ValueError(
                "RunSpec.env_kwargs must not set robot_sets: a record scores each team's overlap and "
                "resweep, which need the per-robot swept sets (robot_sets=False is for training)"
            )

    @property
    def label(self) -> str:
        """A short human-readable name of the run (for progress and error lines)."""
        return f"{self.policy} {self.map} k={self.n_robots} r={self.radius:g} seed {self.seed}"
