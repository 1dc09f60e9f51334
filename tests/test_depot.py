"""The planned team leaving a depot (issue 11): robots packed closer than the plan's reach leave one after another.

``planners.depot.leave_depot`` (run by ``plan_sweep`` with starts; ``baselines.starts.leave_depot`` is a thin
wrapper) gives the plan the order its packed robots leave in and ways out clear of the
robots still standing; ``resolve_conflicts(order=)`` tries that order first; the safety net's backing away no
longer pushes a packed robot into the one behind it. Episodes from the default depot (the lower-left corner),
seed 0, r = 15, on the maps they fix (the others are in ``benchmarks/teams.py --part depot``).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from shapely.geometry import LineString

import sweep_env
from baselines.episode import _make_env, _place, run_episode
from baselines.planned import PlannedSweepPolicy
from baselines.spec import RunSpec
from baselines.starts import depot_starts, leave_depot
from planners.conflicts import resolve_conflicts
from planners.plan import Plan


def _from_depot(name: str, k: int):
    spec = RunSpec("planned", name, k, 15.0, seed=0, max_time=10.0, starts="depot")
    env = _make_env(spec)
    obs, _ = env.reset(seed=0)
    policy = PlannedSweepPolicy()
    _place(env, spec, policy, obs)
    policy.reset(env, 0)
    return policy, env.unwrapped


def _too_close(plan, rr: float) -> list:
    """The plan's conflicts closer than its pair may come (2 rr, or as close as they started)."""
    s = np.asarray(plan.starts, float)
    out = []
    for c in plan.conflicts(rr):
        a, b = c.robots
        if c.distance < min(2 * rr, np.hypot(*(s[a] - s[b]))) * (1 - 1e-6):
            out.append(c)
    return out


def test_resolve_conflicts_tries_the_order_given_first():
    plan = Plan.from_paths([LineString([(0, 0), (20, 0)]), LineString([(10, -10), (10, 10)])], 1.0)
    for order in ([0, 1], [1, 0]):
        safe = resolve_conflicts(plan, 1.0, order=order)
        assert safe.diagnostics["conflicts"]["order"] == order and safe.conflicts(1.0) == []
        assert [w.robot for w in safe.waits] == [order[1]]  # the second waits for the first
    with pytest.raises(ValueError, match="order must list each driving robot"):
        resolve_conflicts(plan, 1.0, order=[0])


def test_leave_depot_leaves_a_plan_without_packed_robots_alone():
    plan = Plan.from_paths([LineString([(0, 0), (20, 0)]), LineString([(10, -10), (10, 10)])], 1.0)
    assert leave_depot(resolve_conflicts(plan, 1.0), 1.0, None) is not None
    safe = resolve_conflicts(plan, 1.0)
    assert leave_depot(safe, 1.0, None) is safe  # no starts: nothing to leave
    with pytest.raises(ValueError, match="robot_radius"):
        leave_depot(safe, -1.0, None)


def test_leave_depot_skips_a_team_larger_than_the_layout_search_takes(monkeypatch):
    # each evaluation is a waits pass, quadratic in the team: 50 robots from random starts took minutes (and
    # counted depot_way_out repairs); above planners.conflicts.LAYOUT_MAX_ROBOTS the plan is left as it is, said
    import planners.conflicts
    from baselines.plan_cache import clear_plans

    monkeypatch.setattr(planners.conflicts, "LAYOUT_MAX_ROBOTS", 2)
    clear_plans()  # the plans cached for the other tests were made with the layout search
    try:
        policy, _ = _from_depot("pillar_hall", 3)
    finally:
        clear_plans()  # nor may this one's serve them
    assert policy.plan.diagnostics["depot"] == {"skipped": 3}
    assert policy.repairs == {}


@pytest.mark.parametrize(("name", "k"), [("pillar_hall", 3), ("warehouse", 3), ("warehouse", 5)])
def test_plan_from_the_depot_has_no_conflict_left(name, k):
    # was (issue 11), pillar_hall 3: robot 2's way to its piece ran 6.4 from robot 1's start while robot 1 stood
    # there (no wait frees that: 86 collisions); now robot 2 leaves first, round robot 1, and robot 1 waits its
    # turn. warehouse: 1 and 2 conflicts left (2 and 22 collisions). pillar_hall 5 (4 left, 105 collisions, now
    # 0 and 0) is in benchmarks/teams.py --part depot only: its plan takes a minute of CPU
    policy, sim = _from_depot(name, k)
    plan, rr = policy.plan, policy.body_margin()
    depot = plan.diagnostics["depot"]
    assert depot["left_before"] >= 1 and depot["left"] == 0 and depot["kept"]
    assert plan.diagnostics["conflicts"]["order"] == depot["order"]
    assert _too_close(plan, rr) == []
    # plan_sweep took the depot step (planners.depot) and counted the ways out as its repair
    assert plan.diagnostics["repairs"].get("depot_way_out", 0) == len(depot["rerouted"])
    assert "depot_way_out" not in policy.repairs
    # a way out starts where the robot stands and lies where its body fits
    for i in depot["rerouted"]:
        np.testing.assert_allclose(plan.paths[i].coords[0], plan.starts[i])
        assert sim.body_free_space.buffer(1e-6).covers(plan.paths[i])
    # the pieces still cut the whole tour (a way out only drives): the team sweeps what it swept
    assert len(plan.tours) == 1
    assert sum(p.end - p.start for p in plan.pieces) == pytest.approx(plan.tours[0].length)
    for i, p in enumerate(plan.pieces):
        assert plan.paths[i].length >= p.end - p.start - 1e-6


@functools.cache
def _episode(name: str, k: int) -> dict:
    return run_episode(RunSpec("planned", name, k, 15.0, seed=0, max_time=150.0, starts="depot"))


@pytest.mark.parametrize(("name", "k"), [("pillar_hall", 3), ("l_room", 5), ("kurabayashi1996", 3)])
def test_planned_team_leaves_the_depot_without_contacts(name, k):
    # pillar_hall 3: was 86 collisions and 84.8 s against a planned 53.5 (the plan's ways out ran through a
    # robot standing at the depot); l_room 5: was 1 collision (robot 1, backing away from robot 3 at half
    # speed, backed into robot 0 behind it)
    rec = _episode(name, k)
    assert rec["collisions"] == 0 and rec["contact_time"] == 0.0
    assert rec["coverage"] >= 0.99
    assert rec["completion_time"] <= 1.05 * rec["planned_time"]


def test_backing_away_does_not_push_into_the_robot_behind():
    env = sweep_env.parallel_env(area="pillar_hall", n_robots=3, sweep_radius=15.0)
    env.reset(seed=0)
    policy = PlannedSweepPolicy()
    policy.reset(env, 0)
    p, front, behind = np.array([100.0, 100.0]), np.array([117.0, 100.0]), np.array([81.6, 100.0])
    # the robot in front drives at it from +x: straight away (-x) would close in on the one behind
    cmd, step = policy._away(p, [front], False, np.zeros(2), None, [np.array([-2.0, 0.0])],
                             around=[(front, 18.45), (behind, 18.45)])
    assert np.hypot(*(p + step - behind)) >= np.hypot(*(p - behind))
    assert np.hypot(*step) > 0  # it still steps aside
    cmd, step = policy._away(p, [front], False, np.zeros(2), None, [np.array([-2.0, 0.0])])
    assert step[0] < 0  # without the robot behind: straight away


def test_depot_starts_of_the_tests_are_packed():
    env = sweep_env.parallel_env(area="pillar_hall", n_robots=3, sweep_radius=15.0)
    env.reset(seed=0)
    pts = depot_starts(env.unwrapped)
    assert np.hypot(*(pts[0] - pts[1])) < 2 * 10.0  # closer than the plan's reach: the case leave_depot is for


def test_plan_sweep_takes_the_depot_step_itself():
    """``plan_sweep(starts=...)`` users get the depot step (planners.depot): the same plan as the policy's, and
    the step is not taken twice; planners imports neither baselines nor pymunk."""
    import subprocess
    import sys

    from planners import plan_sweep

    policy, sim = _from_depot("pillar_hall", 3)
    plan = plan_sweep(sim.area, 3, 15.0, starts=policy.plan.starts, start_clearance=sim.robot_radius,
                      robot_radius=policy.body_margin(), body_free_space=sim.body_free_space)
    assert plan.diagnostics["depot"] == policy.plan.diagnostics["depot"]
    assert [p.equals_exact(q, 0.0) for p, q in zip(plan.paths, policy.plan.paths, strict=True)] == [True] * 3
    assert leave_depot(plan, policy.body_margin(), sim.body_free_space) is plan
    with pytest.raises(TypeError, match="body_free_space must be a shapely Polygon"):
        plan_sweep(sim.area, 3, 15.0, starts=policy.plan.starts, body_free_space="everywhere")
    code = ("import sys, planners.depot, planners; "
            "sys.exit(any(m.split('.')[0] in ('baselines', 'pymunk') for m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
