"""Run policies in the sweep environment and score them with the same metrics.

:func:`run_episode` plays one episode and returns a flat record (the keys of
:data:`RECORD_KEYS` and a few more); :func:`run_many` spreads many runs over
processes. Runs are described by :class:`RunSpec`, which holds only plain
values so that it pickles to worker processes (and to Ray workers).

Examples
--------
>>> rec = run_episode(RunSpec("planned", "cross", n_robots=2, radius=15.0, seed=0, max_time=60.0))
>>> rec["coverage"] >= 0.99, rec["completion_time"] <= 1.15 * rec["planned_time"]
(True, True)
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = ["POLICIES", "RECORD_KEYS", "RunSpec", "make_policy", "run_episode", "run_many"]

#: Keys every record carries (the ``--json`` contract).
RECORD_KEYS = (
    "policy", "map", "n_robots", "radius", "seed", "coverage", "completion_time", "overlap_ratio",
    "collisions", "contact_time", "path_length_max", "planned_time", "steps", "wall_time",
)

#: Coverage levels whose first-reach times every record also carries.
MILESTONES = (0.5, 0.75, 0.9, 0.95, 0.99)


def _policy_table() -> dict[str, Callable]:
    from .graze import PotentialFieldGraze, RandomBounce, RandomWalk, SpiralBounce, WallFollow
    from .planned import BoustrophedonPolicy, PlannedSweepPolicy

    return {
        "planned": PlannedSweepPolicy,
        "boustrophedon": BoustrophedonPolicy,
        "random_walk": RandomWalk,
        "bounce": RandomBounce,
        "spiral": SpiralBounce,
        "wall_follow": WallFollow,
        "potential_field": PotentialFieldGraze,
    }


POLICIES = ("planned", "boustrophedon", "random_walk", "bounce", "spiral", "wall_follow", "potential_field")

# Custom policies registered by name (e.g. a trained RL policy): name -> factory(**kwargs).
_EXTRA: dict[str, Callable] = {}


def register_policy(name: str, factory: Callable) -> None:
    """Make ``factory(**policy_kwargs)`` available to the harness under ``name``."""
    if not isinstance(name, str) or not name:
        raise ValueError("policy name must be a non-empty string")
    _EXTRA[name] = factory


def make_policy(name: str, **kwargs):
    """A fresh policy by name (see :data:`POLICIES` and :func:`register_policy`)."""
    table = {**_policy_table(), **_EXTRA}
    if name not in table:
        raise ValueError(f"unknown policy {name!r}: use one of {', '.join(table)}")
    return table[name](**kwargs)


@dataclass(frozen=True)
class RunSpec:
    """One episode to run: a policy on a map with k robots of sweep radius r, from a seed.

    Attributes
    ----------
    policy : str
        A name from :data:`POLICIES` (or registered).
    map : str
        Built-in map name or WKT/GeoJSON path (or ``"random"``).
    n_robots, radius, seed
        The team, its sweep radius, the episode seed.
    max_time : float
        Simulated seconds before truncation.
    env_kwargs, policy_kwargs : dict
        More keyword arguments for the environment and the policy.
    record_trajectory : bool
        Keep every robot's positions (for plots) in the record under ``"trajectory"``.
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
        if isinstance(self.n_robots, bool) or not isinstance(self.n_robots, int) or self.n_robots < 1:
            raise ValueError(f"RunSpec.n_robots must be an int >= 1, got {self.n_robots!r}")
        if not (isinstance(self.radius, (int, float)) and math.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"RunSpec.radius must be a finite number > 0, got {self.radius!r}")
        if not (isinstance(self.max_time, (int, float)) and math.isfinite(self.max_time) and self.max_time > 0):
            raise ValueError(f"RunSpec.max_time must be a finite number of seconds > 0, got {self.max_time!r}")
        if self.env_kwargs.get("robot_sets", True) is not True:
            raise ValueError(
                "RunSpec.env_kwargs must not set robot_sets: a record scores each team's overlap and "
                "resweep, which need the per-robot swept sets (robot_sets=False is for training)"
            )


def _make_env(spec: RunSpec, render_mode=None):
    import sweep_env

    kw = {"area": spec.map, "n_robots": spec.n_robots, "sweep_radius": float(spec.radius), **spec.env_kwargs}
    dt = kw.get("dt", 0.1)
    kw.setdefault("max_cycles", max(1, int(math.ceil(spec.max_time / dt))))
    if render_mode:
        kw["render_mode"] = render_mode
    return sweep_env.parallel_env(**kw)


def run_episode(spec: RunSpec, *, policy=None, frames: list | None = None, frame_every: int = 5) -> dict:
    """Play one episode and return its record.

    Parameters
    ----------
    spec : RunSpec
    policy : Policy, optional
        Use this policy object instead of ``make_policy(spec.policy)``.
    frames : list, optional
        If given, rendered RGB frames are appended to it (every ``frame_every`` steps).

    Returns
    -------
    dict
        The keys of :data:`RECORD_KEYS`, plus ``time_to`` (first time each
        coverage level of :data:`MILESTONES` was reached), ``coverage_curve``
        (time, coverage) samples, ``wall_contacts``, ``overlap_area``,
        ``resweep_area``, ``plan_seconds`` and ``sim_time``.
    """
    t_wall = time.perf_counter()
    env = _make_env(spec, render_mode="rgb_array" if frames is not None else None)
    try:
        obs, _ = env.reset(seed=spec.seed)
        pol = policy if policy is not None else make_policy(spec.policy, **spec.policy_kwargs)
        t_plan = time.perf_counter()
        fresh = pol.reset(env, spec.seed)
        plan_seconds = time.perf_counter() - t_plan
        if fresh is not None:
            obs = fresh
        u = env.unwrapped
        dt = u.dt
        curve = [(0.0, float(u.coverage))]
        reached = {m: None for m in MILESTONES}
        traj = [np.asarray(u.positions, float).copy()] if spec.record_trajectory else None
        steps = 0
        idle = 0
        while env.agents:
            actions = pol.act(obs)
            obs, _, _, _, _ = env.step(actions)
            steps += 1
            t = steps * dt
            if steps % 5 == 0 or not env.agents:
                cov = float(u.coverage)
                curve.append((t, cov))
                for m in MILESTONES:
                    if reached[m] is None and cov >= m:
                        reached[m] = t
            if traj is not None:
                traj.append(np.asarray(u.positions, float).copy())
            if frames is not None and steps % frame_every == 0:
                frames.append(env.render())
            # a planned policy that has driven all its paths has nothing more to do
            idle = idle + 1 if getattr(pol, "done", False) else 0
            if idle >= 3:
                break
        m = u.metrics()
        planned = pol.planned_time
        record = {
            "policy": spec.policy,
            "map": spec.map,
            "n_robots": spec.n_robots,
            "radius": float(spec.radius),
            "seed": spec.seed,
            "coverage": float(m["coverage"]),
            "completion_time": None if m["completion_time"] is None else float(m["completion_time"]),
            "overlap_ratio": float(m["overlap_ratio"]),
            "collisions": int(m["collisions"]),
            "contact_time": float(m["contact_time"]),
            "path_length_max": float(max(m["path_lengths"])),
            "planned_time": None if planned is None else float(planned),
            "steps": steps,
            "wall_time": time.perf_counter() - t_wall,
            "wall_contacts": int(m["wall_contacts"]),
            "overlap_area": float(m["overlap_area"]),
            "resweep_area": float(m["resweep_area"]),
            "blocked_distance": float(m["blocked_distance"]),
            "sim_time": float(m["time"]),
            "plan_seconds": plan_seconds if planned is not None else None,
            "time_to": {str(k): v for k, v in reached.items()},
            "coverage_curve": curve,
        }
        if traj is not None:
            record["trajectory"] = np.stack(traj).tolist()
        return record
    finally:
        env.close()


def _run_spec(spec_dict: dict) -> dict:
    return run_episode(RunSpec(**spec_dict))


def run_many(specs: Iterable[RunSpec], *, processes: int | None = None, progress: bool = True,
             backend: str = "local", address: str | None = None) -> list[dict]:
    """Run many episodes over a process pool; records come back in the order of ``specs``.

    ``processes=1`` runs in this process (no pool). ``backend="ray"`` runs each
    episode as a Ray task instead (:func:`baselines.ray_backend.run_many_ray`), on
    the cluster at ``address`` or on a local Ray; the records are the same.
    """
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be 'local' or 'ray', got {backend!r}")
    if address is not None and backend != "ray":
        raise ValueError("address is for the Ray backend: pass backend='ray' with it")
    if backend == "ray":
        from .ray_backend import run_many_ray

        return run_many_ray(specs, address=address, progress=progress)
    specs = list(specs)
    n = len(specs)
    if processes is None:
        processes = min(os.cpu_count() or 1, n) or 1
    out: list[dict | None] = [None] * n
    bar = _Progress(n, enabled=progress)
    if processes <= 1 or n <= 1:
        for i, s in enumerate(specs):
            out[i] = run_episode(s)
            bar.tick(out[i])
    else:
        with ProcessPoolExecutor(max_workers=processes) as pool:
            futs = {pool.submit(_run_spec, asdict(s)): i for i, s in enumerate(specs)}
            for fut in as_completed(futs):
                out[futs[fut]] = fut.result()
                bar.tick(out[futs[fut]])
    bar.close()
    return out  # type: ignore[return-value]


class _Progress:
    """A one-line progress bar on stderr (no dependency)."""

    def __init__(self, total: int, *, enabled: bool = True):
        self.total, self.done, self.enabled = total, 0, enabled and total > 0
        self.t0 = time.perf_counter()
        self._draw("")

    def tick(self, record):
        self.done += 1
        self._draw(f"{record['policy']} {record['map']} seed {record['seed']}")

    def _draw(self, last: str):
        if not self.enabled:
            return
        w = 30
        filled = int(w * self.done / self.total)
        el = time.perf_counter() - self.t0
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (w - filled)}] {self.done}/{self.total} {el:5.1f}s {last[:40]:40s}")
        sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()
