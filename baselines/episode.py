"""Play one episode of a policy in the sweep environment and score it: one record (see :mod:`baselines.records`).

:func:`run_episode` plays the episode a :class:`~baselines.spec.RunSpec` describes and
raises if it fails; :func:`run_recorded` is what the harness's workers call: it turns
a failure into a failed record, so that one failing run does not lose the others.

Examples
--------
>>> rec = run_episode(RunSpec("planned", "cross", n_robots=2, radius=15.0, seed=0, max_time=60.0))
>>> rec["status"], rec["coverage"] >= 0.99, rec["completion_time"] <= 1.15 * rec["planned_time"]
('ok', True, True)
"""

from __future__ import annotations

import math
import time

import numpy as np

import sweep_env
from planners import plan_sweep

from . import registry
from .records import MILESTONES, failed_record, plan_method, spec_fields
from .spec import RunSpec
from .starts import depot_starts, planned_starts

__all__ = ["RunSpec", "run_episode", "run_recorded"]

# a planned policy that has driven all its paths for this many steps has nothing more to do
_IDLE_STEPS = 3
# coverage is sampled for the curve every this many steps (and at the end)
_CURVE_EVERY = 5


def _make_env(spec: RunSpec, render_mode=None):
    failures, pauses = spec.fault_schedule()
    # the faults and noises go to the constructor, so that a policy's own reset (re-placing the robots) keeps them
    kw = {"area": spec.map, "n_robots": spec.n_robots, **spec.env_kwargs, **spec.env_team_kwargs(),
          "failures": failures or None, "pauses": pauses or None, "action_noise": float(spec.action_noise),
          "position_noise": float(spec.position_noise)}
    dt = kw.get("dt", 0.1)
    kw.setdefault("max_cycles", max(1, int(math.ceil(spec.max_time / dt))))
    if render_mode:
        kw["render_mode"] = render_mode
    return sweep_env.parallel_env(**kw)


def _repairs(env_metrics: dict, policy) -> dict:
    """The environment's repairs, the plan's as ``plan.<name>`` and the policy's own (non-zero counters only)."""
    out = dict(env_metrics.get("repairs", {}))
    plan = getattr(policy, "plan", None)
    diagnostics = getattr(plan, "diagnostics", None) or {}
    out.update({f"plan.{k}": v for k, v in diagnostics.get("repairs", {}).items()})
    out.update(getattr(policy, "repairs", None) or {})
    return {k: int(v) for k, v in out.items() if v}


def _place(env, spec: RunSpec, policy, obs) -> tuple[dict, dict]:
    """Put the robots where ``spec.starts`` says; the observations and the placement's repairs.

    ``"random"``: where the seeded reset put them. ``"depot"``: packed around the depot.
    ``"planned"``: at the contour-parallel plan's path starts; the planned policy itself
    (``place_robots``) plans and places them there as the paper did, and when those starts
    do not fit the bodies every team starts from the random positions instead, a repair
    counted as ``placement_fallback`` in every team's record alike.
    """
    sim = env.unwrapped
    if spec.starts == "random":
        return obs, {}
    if spec.starts == "depot":
        points = depot_starts(sim, spec.depot)
    else:
        if hasattr(policy, "place_robots") and getattr(policy, "planner", None) is plan_sweep:
            policy.place_robots = True  # the paper's setting: the planned team places itself at its path starts
            return obs, {}
        points = planned_starts(sim)
    try:
        obs, _ = env.reset(seed=spec.seed, options={"start_positions": dict(zip(sim.possible_agents,
                                                                                 map(tuple, points), strict=True))})
    except ValueError:
        if spec.starts == "depot":
            raise
        obs, _ = env.reset(seed=spec.seed)
        return obs, {"placement_fallback": 1}
    return obs, {}


def run_episode(spec: RunSpec, *, policy=None, frames: list | None = None, frame_every: int = 5) -> dict:
    """Play one episode and return its record.

    Parameters
    ----------
    spec : RunSpec
    policy : Policy, optional
        Use this policy object instead of ``make_policy(spec.policy, **spec.policy_kwargs)``.
    frames : list, optional
        If given, rendered RGB frames are appended to it (every ``frame_every`` steps).

    Returns
    -------
    dict
        The keys of :data:`~baselines.records.RECORD_KEYS` (``status`` ``"ok"``) and the
        others a finished run carries (see :mod:`baselines.records`).

    Raises
    ------
    Exception
        Whatever the environment, the policy or its planner raised (see :func:`run_recorded`).
    """
    t_wall = time.perf_counter()
    env = _make_env(spec, render_mode="rgb_array" if frames is not None else None)
    try:
        obs, _ = env.reset(seed=spec.seed)
        sim = env.unwrapped  # the SweepEnv core under any wrappers
        pol = policy if policy is not None else registry.make_policy(spec.policy, **spec.policy_kwargs)
        obs, placement = _place(env, spec, pol, obs)
        t_plan = time.perf_counter()
        fresh = pol.reset(env, spec.seed)
        plan_seconds = time.perf_counter() - t_plan
        if fresh is not None:
            obs = fresh
        start_positions = np.asarray(sim.positions, float).tolist()
        dt = sim.dt
        curve = [(0.0, float(sim.coverage))]
        reached = {m: None for m in MILESTONES}
        traj = [np.asarray(sim.positions, float).copy()] if spec.record_trajectory else None
        steps = 0
        idle = 0
        while env.agents:
            obs, _, _, _, _ = env.step(pol.act(obs))
            steps += 1
            t = steps * dt
            if steps % _CURVE_EVERY == 0 or not env.agents:
                cov = float(sim.coverage)
                curve.append((t, cov))
                for m in MILESTONES:
                    if reached[m] is None and cov >= m:
                        reached[m] = t
            if traj is not None:
                traj.append(np.asarray(sim.positions, float).copy())
            if frames is not None and steps % frame_every == 0:
                frames.append(env.render())
            idle = idle + 1 if getattr(pol, "done", False) else 0
            if idle >= _IDLE_STEPS:
                break
        metrics = sim.metrics()
        planned = pol.planned_time
        record = {
            **spec_fields(spec),
            "coverage": float(metrics["coverage"]),
            "completion_time": None if metrics["completion_time"] is None else float(metrics["completion_time"]),
            "overlap_ratio": float(metrics["overlap_ratio"]),
            "collisions": int(metrics["collisions"]),
            "contact_time": float(metrics["contact_time"]),
            "path_length_max": float(max(metrics["path_lengths"])),
            "planned_time": None if planned is None else float(planned),
            "steps": steps,
            "wall_time": time.perf_counter() - t_wall,
            "status": "ok",
            "repairs": {**_repairs(metrics, pol), **placement},
            "start_positions": start_positions,
            "replans": int(getattr(pol, "replans", 0) or 0),
            "give_way_events": int(getattr(pol, "give_way_events", 0) or 0),
            "failed": dict(metrics.get("failures", {})),
            "speeds": [float(v) for v in metrics["speeds"]],
            "sweep_radii": [float(v) for v in metrics["sweep_radii"]],
            "robot_radii": [float(v) for v in metrics["robot_radii"]],
            "wall_contacts": int(metrics["wall_contacts"]),
            "overlap_area": float(metrics["overlap_area"]),
            "resweep_area": float(metrics["resweep_area"]),
            "blocked_distance": float(metrics["blocked_distance"]),
            "sim_time": float(metrics["time"]),
            "plan_seconds": plan_seconds if planned is not None else None,
            "plan_method": plan_method(getattr(pol, "first_plan", None)),
            "time_to": {str(k): v for k, v in reached.items()},
            "coverage_curve": curve,
        }
        if traj is not None:
            record["trajectory"] = np.stack(traj).tolist()
            record["area_wkt"] = sim.area.wkt
        return record
    finally:
        env.close()


def run_recorded(spec: RunSpec | dict, factories: dict | None = None) -> dict:
    """:func:`run_episode`, with a failure turned into a failed record (see :func:`~baselines.records.failed_record`).

    Parameters
    ----------
    spec : RunSpec or dict
        The run (a dict of RunSpec fields, as sent to worker processes).
    factories : dict, optional
        Registered policies sent by the parent process (see
        :func:`baselines.registry.registered_factories`), adopted here first.
    """
    t_wall = time.perf_counter()
    if isinstance(spec, dict):
        spec = RunSpec(**spec)
    try:
        if factories:
            registry.adopt(factories)
        return run_episode(spec)
    except Exception as exc:  # noqa: BLE001 - any failure of one run becomes its record
        return failed_record(spec, exc, time.perf_counter() - t_wall)
