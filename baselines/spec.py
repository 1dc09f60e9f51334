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

Faults: ``failures`` entries are ``(who, time_s)`` and ``pauses`` entries ``(who, time_s,
duration_s)``, where ``who`` names a robot (``"robot_2"``) or is a number of robots drawn from
the seed (the same robots for every policy of that seed):

>>> spec = RunSpec("planned", "cross", n_robots=3, seed=0, failures=((1, 20.0),), pauses=(("robot_0", 5.0, 2.0),))
>>> spec.fault_schedule()
({'robot_1': 20.0}, {'robot_0': [(5.0, 2.0)]})

A mixed team: ``speeds`` are factors of the environment's ``max_speed`` (``env_kwargs``'s, or
its default, 4/3 of the largest sweep radius per second: 20 units/s for r = 15), ``radii``
each robot's sweep radius (``radius`` is then the smallest):

>>> spec = RunSpec("planned", "cross", n_robots=3, radius=10.0, speeds=(1, 1, 0.5), radii=(15, 15, 10))
>>> spec.label, spec.sweep_radii, spec.max_speeds
('planned cross k=3 r=10 seed 0 (speeds 1,1,0.5; radii 15,15,10)', (15.0, 15.0, 10.0), (20.0, 20.0, 10.0))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from numbers import Integral

import numpy as np

from areas.checks import check_bool, check_int, check_number
from sweep_env.sweep import SPEED_PER_RADIUS_DEN, SPEED_PER_RADIUS_NUM

from .starts import START_SETTINGS, check_depot

__all__ = ["RunSpec"]

# env_kwargs that have a RunSpec field of their own (so that every record carries them)
_OWN_FIELDS = ("failures", "pauses", "action_noise", "position_noise", "sweep_radius")
# the seed streams that choose the failing and the pausing robots
_FAIL_STREAM, _PAUSE_STREAM = 0xFA11, 0x9A05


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
    starts : {"random", "depot", "planned"}
        Where every team starts (see :mod:`baselines.starts`): the seed's random positions, packed
        around ``depot``, or at the starts of the contour-parallel plan's paths.
    depot : (float, float), optional
        With ``starts="depot"``: the point to pack the robots around (default: the point of the body
        free space nearest the area's lower-left corner).
    failures : tuple of (who, time_s)
        Robots that stop for good at ``time_s``: ``who`` is an agent name, or a number of robots
        chosen from the seed (:meth:`fault_schedule`).
    pauses : tuple of (who, time_s, duration_s)
        Robots that stand still for ``duration_s`` from ``time_s`` (``who`` as for failures).
    action_noise, position_noise : float
        The environment's noises (std relative to ``max_speed``; std in world units), >= 0.
    speeds : tuple of float, optional
        A mixed team's speeds, one factor > 0 per robot of the environment's ``max_speed``
        (``env_kwargs["max_speed"]``, a number, or the default 4/3 of the largest sweep radius per
        second): ``(1, 1, 0.5)`` makes the last robot half as fast. None: every robot at ``max_speed``.
    radii : tuple of float, optional
        A mixed team's sweep radii, one > 0 per robot; ``radius`` must then be ``min(radii)``
        (it names the team in tables). None: every robot at ``radius``. The bodies are
        ``0.6 *`` each robot's radius unless ``env_kwargs["robot_radius"]`` says otherwise.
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
    starts: str = "random"
    depot: tuple | None = None
    failures: tuple = ()
    pauses: tuple = ()
    action_noise: float = 0.0
    position_noise: float = 0.0
    speeds: tuple | None = None
    radii: tuple | None = None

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
        own = [k for k in _OWN_FIELDS if k in self.env_kwargs]
        if own:
            raise ValueError(f"RunSpec.env_kwargs must not set {own}: give them as RunSpec fields (they are recorded)")
        if self.starts not in START_SETTINGS:
            raise ValueError(f"RunSpec.starts must be one of {START_SETTINGS}, got {self.starts!r}")
        if self.depot is not None:
            if self.starts != "depot":
                raise ValueError(f"RunSpec.depot is for starts='depot', got starts={self.starts!r}")
            object.__setattr__(self, "depot", check_depot(self.depot))
        check_number(self.action_noise, "RunSpec.action_noise", minimum=0.0)
        check_number(self.position_noise, "RunSpec.position_noise", minimum=0.0)
        for name in ("speeds", "radii"):
            object.__setattr__(self, name, self._check_team(name))
        if self.radii is not None and min(self.radii) != self.radius:
            raise ValueError(f"RunSpec.radius = {self.radius:g} with radii = {list(self.radii)}: with radii, radius "
                             f"must be the smallest of them, {min(self.radii):g}")
        if self.speeds is not None and np.ndim(self.env_kwargs.get("max_speed", 0.0)) != 0:
            raise ValueError("RunSpec.speeds are factors of env_kwargs['max_speed']: give max_speed as one number "
                             "(or leave it out for the environment's default)")
        object.__setattr__(self, "failures", tuple(self._check_fault(e, "failures", 2) for e in self.failures))
        object.__setattr__(self, "pauses", tuple(self._check_fault(e, "pauses", 3) for e in self.pauses))
        named = [e[0] for e in self.failures if isinstance(e[0], str)]
        if len(set(named)) < len(named):
            raise ValueError(f"RunSpec.failures names a robot twice: {named}")
        drawn = sum(e[0] for e in self.failures if not isinstance(e[0], str))
        if drawn + len(set(named)) > self.n_robots:
            raise ValueError(f"RunSpec.failures: {drawn + len(set(named))} robots fail, the team has {self.n_robots}")
        drawn = max([e[0] for e in self.pauses if not isinstance(e[0], str)], default=0)
        if drawn > self.n_robots:
            raise ValueError(f"RunSpec.pauses: {drawn} robots pause at once, the team has {self.n_robots}")

    def _check_team(self, name: str) -> tuple | None:
        values = getattr(self, name)
        if values is None:
            return None
        if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
            raise TypeError(f"RunSpec.{name} must be a sequence of {self.n_robots} numbers (one per robot), "
                            f"got {values!r}")
        if len(values) != self.n_robots:
            raise ValueError(f"RunSpec.{name} has {len(values)} values for {self.n_robots} robots: give one per robot")
        return tuple(check_number(v, f"RunSpec.{name}[{i}]") for i, v in enumerate(values))

    @property
    def sweep_radii(self) -> tuple:
        """Each robot's sweep radius."""
        return self.radii if self.radii is not None else (float(self.radius),) * self.n_robots

    @property
    def max_speeds(self) -> tuple:
        """Each robot's largest speed (units/s): the speed factors times the environment's ``max_speed``."""
        base = self.env_kwargs.get("max_speed")
        if base is None:  # the environment's default: 4/3 of the (largest) sweep radius per second
            base = max(self.sweep_radii) * SPEED_PER_RADIUS_NUM / SPEED_PER_RADIUS_DEN
        if self.speeds is None:
            return tuple(np.broadcast_to(np.asarray(base, dtype=float), (self.n_robots,)).tolist())
        return tuple(float(f * base) for f in self.speeds)

    @property
    def team(self) -> str:
        """The mixed team in a few words (``""`` for a uniform one): its speed factors and radii."""
        parts = []
        if self.speeds is not None:
            parts.append("speeds " + ",".join(f"{v:g}" for v in self.speeds))
        if self.radii is not None:
            parts.append("radii " + ",".join(f"{v:g}" for v in self.radii))
        return "; ".join(parts)

    def env_team_kwargs(self) -> dict:
        """The environment's ``sweep_radius`` and (for a mixed team) ``max_speed`` arguments."""
        kw = {"sweep_radius": list(self.radii) if self.radii is not None else float(self.radius)}
        if self.speeds is not None:
            kw["max_speed"] = list(self.max_speeds)
        return kw

    def _check_fault(self, entry, name: str, size: int) -> tuple:
        form = "(who, time_s)" if size == 2 else "(who, time_s, duration_s)"
        if not isinstance(entry, (tuple, list)) or len(entry) != size:
            raise ValueError(f"RunSpec.{name} entries must be {form}, got {entry!r}")
        who = entry[0]
        if isinstance(who, str):
            agents = [f"robot_{i}" for i in range(self.n_robots)]
            if who not in agents:
                raise ValueError(f"RunSpec.{name} names an unknown robot {who!r}: the team is robot_0 .. "
                                 f"robot_{self.n_robots - 1}")
        elif isinstance(who, Integral) and not isinstance(who, bool):
            who = check_int(who, f"RunSpec.{name} robot count", minimum=1, maximum=self.n_robots)
        else:
            raise ValueError(f"RunSpec.{name}: who must be a robot name or a number of robots, got {who!r}")
        t = check_number(entry[1], f"RunSpec.{name} time", minimum=0.0)
        if size == 2:
            return (who, t)
        return (who, t, check_number(entry[2], f"RunSpec.{name} duration"))

    def fault_schedule(self) -> tuple[dict, dict]:
        """The failures ``{agent: time_s}`` and pauses ``{agent: [(time_s, duration_s), ...]}`` of this run.

        Counted entries draw their robots from the seed (one stream for failures, one for
        pauses), in entry order and without replacement among the failing robots, from
        the robots not named; so every policy of one seed loses the same robots.
        """
        agents = [f"robot_{i}" for i in range(self.n_robots)]
        failures: dict[str, float] = {}
        pool = [a for a in agents if a not in {e[0] for e in self.failures}]
        rng = np.random.default_rng([self.seed, _FAIL_STREAM])
        for who, t in self.failures:
            if isinstance(who, str):
                failures[who] = t
            else:
                for j in sorted(rng.choice(len(pool), size=who, replace=False).tolist(), reverse=True):
                    failures[pool.pop(j)] = t
        pauses: dict[str, list] = {}
        rng = np.random.default_rng([self.seed, _PAUSE_STREAM])
        for who, t, d in self.pauses:
            chosen = [who] if isinstance(who, str) else [agents[j] for j in
                                                         sorted(rng.choice(self.n_robots, size=who, replace=False))]
            for a in chosen:
                pauses.setdefault(a, []).append((t, d))
        return dict(sorted(failures.items())), dict(sorted(pauses.items()))

    @property
    def label(self) -> str:
        """A short human-readable name of the run (for progress and error lines)."""
        team = f" ({self.team})" if self.team else ""
        return f"{self.policy} {self.map} k={self.n_robots} r={self.radius:g} seed {self.seed}{team}"
