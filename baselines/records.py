"""The harness's records: one flat dict per run, the ``sweep-compare --json`` contract.

Every record carries the keys of :data:`RECORD_KEYS`:

- ``policy``, ``map``, ``n_robots``, ``radius``, ``seed``: the run's spec;
- the team's abilities: ``speeds`` (each robot's largest speed, units/s) and ``sweep_radii`` (one
  per robot; the spec's, as the environment reports them), ``robot_radii`` (each robot's body
  radius, from the environment; None in a failed record) and ``team`` (the spec's mixed team in a
  few words, ``""`` for a uniform team, see :attr:`baselines.spec.RunSpec.team`);
- the scenario: ``starts`` (``"random"``, ``"depot"`` or ``"planned"``, see :mod:`baselines.starts`),
  ``start_positions`` (one ``[x, y]`` per robot, where the episode started, after the policy's reset;
  None in a failed record), ``failures`` (the failure schedule ``{agent: time_s}``, robots drawn from
  the seed resolved), ``pauses`` (``{agent: [[time_s, duration_s], ...]}``), ``action_noise`` and
  ``position_noise``;
- ``replans``: how many times the policy re-planned after failures (0 for a policy that does not plan;
  None in a failed record);
- ``coverage`` (fraction of the coverable area), ``completion_time`` (s to the coverage goal, None if
  never), ``overlap_ratio``, ``collisions``, ``contact_time``, ``path_length_max``, ``planned_time``
  (planned policies, else None), ``steps``, ``wall_time``;
- ``status``: ``"ok"``, or ``"failed"`` for a run that raised;
- ``repairs``: ``{name: count}`` of the fallbacks that changed a result (only non-zero counters, ``{}``
  when none happened): the environment's (``env.unwrapped.metrics()["repairs"]``), the plan's as
  ``"plan.<name>"`` (``plan.diagnostics["repairs"]``), and the policy's own (``policy.repairs``, e.g.
  ``"placement_fallback"``: a planned policy that could not place the robots at its path starts and
  re-planned from where they stand).

A run that finished also carries ``give_way_events`` (steps in which a planned team's robot gave way
by its fixed-priority safety net instead of following its schedule; 0 for other policies), ``failed``
(``{agent: time_s}`` of the robots that did fail within
the episode, the environment's ``metrics()["failures"]``), ``wall_contacts``, ``overlap_area``, ``resweep_area``,
``blocked_distance``, ``sim_time``, ``plan_seconds``, ``plan_method`` (which planner made a planned team's
first plan: ``plan_sweep``'s ``method`` (``"kurabayashi1996"`` or ``"hybrid"``), ``"boustrophedon"``, or
``"mixed:<layout>"`` for a team of different sweep radii; None for a policy that does not plan),
``time_to`` (``{"0.5": s, ...}``: the first time each coverage level of :data:`MILESTONES` was
reached) and ``coverage_curve`` ((time, coverage) samples); a run that recorded its trajectory also
``trajectory`` and ``area_wkt`` (plot data, left out of ``--json``). A failed run carries ``error``
(``"<type>: <message>"``), its metrics are None and ``time_to`` and ``coverage_curve`` are empty
(:func:`failed_record`).

Examples
--------
>>> from baselines.spec import RunSpec
>>> rec = failed_record(RunSpec("planned", "office", 1, 26.0), ValueError("free space splits"), 0.5)
>>> rec["status"], rec["error"], rec["coverage"], rec["map"]
('failed', 'ValueError: free space splits', None, 'office')
"""

from __future__ import annotations

__all__ = ["MILESTONES", "RECORD_KEYS", "failed_record", "is_failed", "plan_method", "spec_fields"]

#: Keys every record carries (the ``--json`` contract).
RECORD_KEYS = (
    "policy", "map", "n_robots", "radius", "seed", "coverage", "completion_time", "overlap_ratio",
    "collisions", "contact_time", "path_length_max", "planned_time", "steps", "wall_time", "status", "repairs",
    "starts", "start_positions", "failures", "pauses", "action_noise", "position_noise", "replans",
    "speeds", "sweep_radii", "robot_radii", "team",
)

#: Coverage levels whose first-reach times every record also carries.
MILESTONES = (0.5, 0.75, 0.9, 0.95, 0.99)

# the keys of a finished run beyond RECORD_KEYS (None in a failed record)
_MORE_METRICS = ("give_way_events", "failed", "wall_contacts", "overlap_area", "resweep_area", "blocked_distance",
                 "sim_time", "plan_seconds", "plan_method")


def spec_fields(spec) -> dict:
    """The record keys that come from the spec alone."""
    failures, pauses = spec.fault_schedule()
    return {"policy": spec.policy, "map": spec.map, "n_robots": spec.n_robots, "radius": float(spec.radius),
            "seed": spec.seed, "starts": spec.starts, "failures": failures,
            "pauses": {a: [list(p) for p in spans] for a, spans in pauses.items()},
            "action_noise": float(spec.action_noise), "position_noise": float(spec.position_noise),
            "speeds": list(spec.max_speeds), "sweep_radii": list(spec.sweep_radii), "team": spec.team}


def plan_method(plan) -> str | None:
    """Which planner made ``plan`` (see the module's ``plan_method`` key); None for no plan."""
    if plan is None:
        return None
    d = plan.diagnostics
    if "layout_name" in d:  # planners.plan_mixed: one plan per sweep radius, laid out by this layout
        return f"mixed:{d['layout_name']}"
    return d.get("method") or d.get("planner")


def failed_record(spec, error: BaseException, wall_time: float) -> dict:
    """The record of a run that raised ``error``: the spec's fields, no metrics, the error's type and message."""
    rec = {key: None for key in RECORD_KEYS}
    rec.update(spec_fields(spec))
    rec.update({key: None for key in _MORE_METRICS})
    rec.update(wall_time=float(wall_time), status="failed", repairs={}, time_to={}, coverage_curve=[],
               error=f"{type(error).__name__}: {error}")
    return rec


def is_failed(record: dict) -> bool:
    """True for the record of a run that failed."""
    return record.get("status") == "failed"
