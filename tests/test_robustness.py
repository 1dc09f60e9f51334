"""Fair and realistic scenarios in the harness: equal starts, robot failures with online re-planning, pauses, noise."""

from __future__ import annotations

import functools
import json
from types import SimpleNamespace

import numpy as np
import pytest
import shapely

import sweep_env
from baselines.compare import main as compare_main
from baselines.compare import parse_failure, parse_pause
from baselines.harness import RunSpec, run_episode, run_many
from baselines.planned import DELAY_FRACTION, BoustrophedonPolicy, PlannedSweepPolicy
from baselines.starts import DEPOT_SPACING, default_depot, depot_starts, planned_starts

TEAMS = ("planned", "boustrophedon", "bounce")


def _env(k=3, area="cross", **kw):
    env = sweep_env.parallel_env(area=area, n_robots=k, sweep_radius=15.0, **kw)
    env.reset(seed=0)
    return env


# -- equal starts ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("starts", ["random", "depot", "planned"])
def test_every_team_starts_alike(starts):
    specs = [RunSpec(p, "cross", 3, 15.0, seed=s, max_time=1.0, starts=starts) for s in (0, 1) for p in TEAMS]
    recs = run_many(specs, processes=1, progress=False)
    assert all(r["status"] == "ok" and r["starts"] == starts for r in recs)
    for s in (0, 1):
        same = [r["start_positions"] for r in recs if r["seed"] == s]
        assert len(same) == len(TEAMS) and all(np.asarray(p).shape == (3, 2) for p in same)
        assert all(p == same[0] for p in same[1:]), same
    env = _env()
    sim = env.unwrapped
    if starts == "random":  # the seed's own positions
        np.testing.assert_array_equal(recs[0]["start_positions"], sim.positions)
    elif starts == "depot":
        np.testing.assert_array_equal(recs[0]["start_positions"], depot_starts(sim))
    else:
        plan = PlannedSweepPolicy(place_robots=True)
        plan.reset(env, 0)
        np.testing.assert_allclose(recs[0]["start_positions"], [p.coords[0] for p in plan.plan.paths])
    env.close()
    # the same seed, another setting: other starts (except by accident, which these seeds avoid)
    if starts != "random":
        rand = run_episode(RunSpec("bounce", "cross", 3, 15.0, seed=0, max_time=1.0))
        assert rand["start_positions"] != recs[0]["start_positions"]


def test_random_starts_do_not_move_the_planned_team():
    env = _env()
    here = env.unwrapped.positions
    for policy in (PlannedSweepPolicy(), BoustrophedonPolicy()):
        assert policy.reset(env, 0) is None  # no new observations: nobody was re-placed
        np.testing.assert_array_equal(env.unwrapped.positions, here)
        np.testing.assert_allclose([p.coords[0] for p in policy.plan.paths], here)  # each path starts at its robot
    env.close()


def test_depot_packing():
    env = _env(k=7)
    sim = env.unwrapped
    pts = depot_starts(sim)
    assert pts.shape == (7, 2)
    np.testing.assert_allclose(pts[0], default_depot(sim))
    d = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    assert d[np.triu_indices(7, 1)].min() >= DEPOT_SPACING * sim.robot_radius * (1 - 1e-12)
    assert shapely.contains_xy(sim.body_free_space, pts[:, 0], pts[:, 1]).all()
    np.testing.assert_array_equal(depot_starts(sim), pts)  # deterministic
    # the default depot is the body free space's point nearest the lower-left corner (a hair inside it)
    corner = shapely.Point(sim.area.bounds[:2])
    assert abs(corner.distance(shapely.Point(pts[0])) - corner.distance(sim.body_free_space)) < 0.02 * sim.robot_radius
    crowd = SimpleNamespace(body_free_space=sim.body_free_space, robot_radius=sim.robot_radius, area=sim.area,
                            n_robots=200)  # more robots than the cross holds
    with pytest.raises(ValueError, match="the 200 robots do not fit around the depot"):
        depot_starts(crowd)
    with pytest.raises(ValueError, match="outside the robots' body free space"):
        depot_starts(sim, (1.0, 1.0))
    env.close()


def test_planned_starts_are_the_plans_path_starts():
    env = _env()
    pol = PlannedSweepPolicy(place_robots=True)
    pol.reset(env, 0)
    np.testing.assert_allclose(planned_starts(env.unwrapped), [p.coords[0] for p in pol.plan.paths])
    np.testing.assert_allclose(env.unwrapped.positions, planned_starts(env.unwrapped))
    env.close()


# -- failures and re-planning ----------------------------------------------------------------------------------

@pytest.mark.parametrize("policy", ["planned", "boustrophedon"])
def test_the_team_replans_after_a_failure_and_reaches_the_goal(policy):
    spec = RunSpec(policy, "cross", 3, 15.0, seed=0, max_time=80.0, failures=((1, 2.0),))
    rec = run_episode(spec)
    assert rec["status"] == "ok" and rec["replans"] == 1
    assert rec["failures"] == rec["failed"] and len(rec["failed"]) == 1
    assert rec["coverage"] >= 0.99 and rec["completion_time"] is not None
    # the failed body stands on its own stretch: the re-plan gives up the work through it, or leaves the body
    # out where it would wall off part of the free space; either is counted
    assert len(rec["repairs"]) == 1 and set(rec["repairs"]) <= {"plan.obstacle_cut", "plan.obstacle_ignored"}
    never = run_episode(RunSpec(policy, "cross", 3, 15.0, seed=0, max_time=80.0, failures=((1, 2.0),),
                                policy_kwargs={"replan": "never"}))
    assert never["replans"] == 0 and never["failed"] == rec["failed"]
    assert never["coverage"] < 0.99 and never["completion_time"] is None  # the failed robot's part stays unswept


def test_two_failures_two_replans():
    rec = run_episode(RunSpec("planned", "cross", 3, 15.0, seed=0, max_time=120.0,
                              failures=(("robot_0", 2.0), ("robot_2", 5.0))))
    assert rec["replans"] == 2 and rec["failed"] == {"robot_0": 2.0, "robot_2": 5.0}
    assert rec["coverage"] >= 0.99


def test_the_policy_replans_with_the_progress_it_made():
    env = sweep_env.parallel_env(area="cross", n_robots=3, sweep_radius=15.0, failures={"robot_2": 3.0})
    obs, _ = env.reset(seed=0)
    pol = PlannedSweepPolicy()
    pol.reset(env, 0)
    first = pol.plan
    seen = None
    while env.agents and pol.replans == 0:
        seen = pol.progress()
        obs, *_ = env.step(pol.act(obs))
        if "robot_2" not in env.agents:
            obs, *_ = env.step(pol.act(obs))
    assert pol.replans == 1 and pol.failed == ["robot_2"] and pol.plan is not first
    assert pol.plan.paths[2].is_empty and not pol.plan.paths[0].is_empty
    assert all(0 < s <= p.length for s, p in zip(seen, first.paths, strict=True))
    # the work left is what the survivors' new paths sweep
    assert pol.plan.diagnostics["replan"]["alive"] == [0, 1]
    assert pol.planned_time == pytest.approx(first.makespan / env.unwrapped.max_speed)
    env.close()


@pytest.mark.parametrize("failed_body", ["obstacle", "removed"])
def test_the_replan_keeps_off_a_failed_body(failed_body):
    env = sweep_env.parallel_env(area="cross", n_robots=3, sweep_radius=15.0, failures={"robot_2": 3.0},
                                 failed_body=failed_body)
    obs, _ = env.reset(seed=0)
    pol = PlannedSweepPolicy()
    pol.reset(env, 0)
    while env.agents and pol.replans == 0:
        obs, *_ = env.step(pol.act(obs))
    sim = env.unwrapped
    body = shapely.Point(sim.positions[2])
    gap = min(pol.plan.paths[i].distance(body) for i in (0, 1))
    if failed_body == "obstacle":  # the survivors' centres keep two body radii and a margin away
        assert gap >= 2.1 * sim.robot_radius * (1 - 1e-9)
    else:  # the same re-plan without the body runs right through where it stood
        assert gap < 2.1 * sim.robot_radius
        assert pol.plan.diagnostics["replan"]["blocked_work"] == 0.0
        assert "obstacle_cut" not in pol.plan.diagnostics["repairs"]
    env.close()


def test_a_mixed_speed_team_replans_at_its_speeds_and_reaches_the_goal():
    """Two fast robots and a slow one; the slow one fails and its body stays: the re-plan keeps the team's
    speeds, and a survivor pressed against the failed body finds its way round it afresh (it pushed into
    the body for good when the way it had found earlier led through it)."""
    env = sweep_env.parallel_env(area="cross", n_robots=3, sweep_radius=15.0, max_speed=[2.0, 2.0, 1.0],
                                 failures={"robot_2": 2.0})
    obs, _ = env.reset(seed=0)
    pol = PlannedSweepPolicy()
    pol.reset(env, 0)
    assert pol.plan.speeds == [1.0, 1.0, 0.5]
    while env.agents:
        obs, *_ = env.step(pol.act(obs))
    assert pol.replans == 1 and pol.plan.speeds == [1.0, 1.0, 0.5]
    assert env.unwrapped.coverage >= 0.99
    env.close()


def test_every_policy_of_a_seed_loses_the_same_robots():
    drawn = {RunSpec(p, "cross", 5, seed=3, failures=((2, 10.0),)).fault_schedule()[0] == {} for p in TEAMS}
    assert drawn == {False}
    schedules = [RunSpec(p, "cross", 5, seed=3, failures=((2, 10.0),)).fault_schedule() for p in TEAMS]
    assert all(s == schedules[0] for s in schedules) and len(schedules[0][0]) == 2
    other = {tuple(RunSpec("planned", "cross", 5, seed=s, failures=((2, 10.0),)).fault_schedule()[0])
             for s in range(6)}
    assert len(other) > 1  # drawn from the seed
    named = RunSpec("planned", "cross", 5, seed=0, failures=(("robot_4", 1.0), (3, 2.0))).fault_schedule()[0]
    assert named["robot_4"] == 1.0 and sorted(named.values()) == [1.0, 2.0, 2.0, 2.0]


def test_pauses_and_noise_are_recorded():
    spec = RunSpec("planned", "cross", 3, 15.0, seed=0, max_time=60.0, pauses=(("robot_1", 1.0, 2.0),),
                   action_noise=0.05, position_noise=0.5)
    rec = run_episode(spec)
    assert rec["status"] == "ok" and rec["pauses"] == {"robot_1": [[1.0, 2.0]]}
    assert rec["action_noise"] == 0.05 and rec["position_noise"] == 0.5
    assert rec["replans"] == 0 and rec["failed"] == {} and rec["failures"] == {}
    assert rec == {**run_episode(spec), "wall_time": rec["wall_time"], "plan_seconds": rec["plan_seconds"]}


# -- re-planning for delays ------------------------------------------------------------------------------------

def test_the_default_delay_threshold_is_a_quarter_of_the_planned_time():
    env = _env()
    pol = PlannedSweepPolicy(replan="on_failure_or_delay")
    pol.reset(env, 0)
    assert pol.delay_threshold is None and pol._threshold == pytest.approx(DELAY_FRACTION * pol.planned_time)
    env.close()


def test_no_delay_replan_in_ideal_conditions():
    rec = run_episode(RunSpec("planned", "cross", 3, 15.0, seed=0, max_time=60.0,
                              policy_kwargs={"replan": "on_failure_or_delay"}))
    assert rec["status"] == "ok" and rec["replans"] == 0 and rec["coverage"] >= 0.99


def test_a_paused_robot_triggers_delay_replans():
    """robot_1 stands still 6 s from 1 s: with a threshold of 1.5 s the team re-plans as it falls behind, the
    late robot counted as held up as long again as it has been, and its new schedule starts that much later
    (so the delay the re-plan counted on triggers no other): a re-plan at 1.5 s behind (expected to stand
    1.5 s more), one more 1.5 s past that (its new schedule's own wait included), as the pause ends, and none
    once it goes on (a schedule started afresh at each re-plan re-planned 3 or 4 times); it gets less of the
    work, and the team reaches the goal."""
    env = sweep_env.parallel_env(area="cross", n_robots=3, sweep_radius=15.0, pauses={"robot_1": (1.0, 6.0)})
    obs, _ = env.reset(seed=0)
    pol = PlannedSweepPolicy(replan="on_failure_or_delay", delay_threshold=1.5)
    pol.reset(env, 0)
    first = pol.plan
    seen, held, when = [], [], []
    while env.agents and env.unwrapped.coverage < 0.99:
        before = pol.delay_replans
        lags = pol._lags(pol._alive)
        obs, *_ = env.step(pol.act(obs))
        if pol.delay_replans > before:
            seen.append(lags)
            held.append(dict(pol._held))
            when.append(pol._time)
    assert env.unwrapped.coverage >= 0.99
    assert pol.delay_replans == pol.replans == 2 and pol.failed == []
    assert all(lags["robot_1"] > 1.5 and max(v for a, v in lags.items() if a != "robot_1") <= 1.5 for lags in seen)
    assert [h["robot_1"] for h in held] == pytest.approx([1.5, 3.0], abs=0.11)  # each lag a step past 1.5 s
    assert when[0] == pytest.approx(2.7, abs=0.11) and when[1] <= 7.1 + 1e-9  # the pause ends at 7 s
    assert pol.plan is not first and not pol.plan.paths[1].is_empty
    env.close()
    same = run_episode(RunSpec("planned", "cross", 3, 15.0, seed=0, max_time=60.0, pauses=((1, 1.0, 6.0),),
                               policy_kwargs={"replan": "on_failure"}))
    assert same["replans"] == 0  # on_failure does not re-plan for a pause


# -- bad inputs ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, error, message", [
    ({"starts": "nowhere"}, ValueError, "RunSpec.starts must be one of"),
    ({"depot": (1.0, 2.0)}, ValueError, "depot is for starts='depot'"),
    ({"starts": "depot", "depot": (1.0,)}, ValueError, "depot must be a point"),
    ({"failures": (("robot_9", 1.0),)}, ValueError, "unknown robot 'robot_9'"),
    ({"failures": ((4, 1.0),)}, ValueError, "must be <= 3"),
    ({"failures": ((2, 1.0), (2, 3.0))}, ValueError, "4 robots fail, the team has 3"),
    ({"failures": (("robot_1", 1.0), ("robot_1", 3.0))}, ValueError, "names a robot twice"),
    ({"failures": ((1, -1.0),)}, ValueError, "time must be >= 0"),
    ({"failures": ((1,),)}, ValueError, "entries must be"),
    ({"failures": ((True, 1.0),)}, ValueError, "who must be a robot name or a number"),
    ({"pauses": (("robot_0", 1.0, 0.0),)}, ValueError, "duration must be a finite number > 0"),
    ({"action_noise": -0.1}, ValueError, "action_noise must be >= 0"),
    ({"env_kwargs": {"failures": {"robot_0": 1.0}}}, ValueError, "must not set"),
])
def test_runspec_rejects_bad_scenarios(kwargs, error, message):
    with pytest.raises(error, match=message):
        RunSpec("planned", "cross", 3, **kwargs)


def test_policy_rejects_bad_options():
    with pytest.raises(ValueError, match="replan must be one of"):
        PlannedSweepPolicy(replan="sometimes")
    with pytest.raises(ValueError, match="delay_threshold"):
        PlannedSweepPolicy(replan="on_failure_or_delay", delay_threshold=0.0)
    with pytest.raises(TypeError, match="delay_threshold"):
        PlannedSweepPolicy(delay_threshold="soon")
    with pytest.raises(TypeError, match="place_robots must be True or False"):
        PlannedSweepPolicy(place_robots="yes")


@pytest.mark.parametrize("text, fn, message", [
    ("1", parse_failure, "give WHO@T"), ("x@3", parse_failure, "who must be"),
    ("1@soon", parse_failure, "must be a number of seconds"), ("1@-2", parse_failure, ">= 0"),
    ("robot_1@3", parse_pause, "give WHO@T\\+D"), ("robot_1@3+0", parse_pause, "> 0"),
    ("robot_1@3+inf", parse_pause, "finite"),
])
def test_fault_syntax_errors(text, fn, message):
    with pytest.raises(ValueError, match=message):
        fn(text)


@pytest.mark.parametrize("args, message", [
    (["--fail", "one@20"], "--fail 'one@20'"),
    (["--fail", "robot_5@20"], "unknown robot 'robot_5'"),
    (["--pause", "robot_1@10"], "give WHO@T+D"),
    (["--depot", "1", "1"], "--depot needs --starts depot"),
    (["--starts", "depot", "--depot", "1", "1"], "outside the robots' body free space"),
    (["--action-noise", "-1"], "--action-noise must be a finite number >= 0"),
    (["--position-noise", "nan"], "--position-noise must be a finite number >= 0"),
])
def test_compare_rejects_bad_scenarios(capsys, args, message):
    assert compare_main(["--map", "cross", "--robots", "3", "--policies", "bounce", "--seeds", "1", "--quiet",
                         "--processes", "1", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("sweep-compare: error: ") and message in err, err


def test_compare_says_how_many_robots_fit(capsys):
    """Too many robots for the map: the message names the map, robots and radius and how many fit."""
    assert compare_main(["--map", "l_room", "--robots", "200", "--policies", "bounce", "--seeds", "1", "--quiet",
                         "--processes", "1"]) == 2
    err = capsys.readouterr().err
    assert "the map l_room has no room for --robots 200 with --radius 15" in err, err
    assert "radius 9" in err and "Use fewer robots (--robots " in err, err
    fit = int(err.split("about ")[1].split(" fit")[0])
    env = sweep_env.parallel_env(area="l_room", n_robots=fit // 2, sweep_radius=15.0)
    env.reset(seed=0)  # the number it suggests places
    env.close()
    assert fit < 200


def test_packing_capacity_is_a_packing():
    from baselines.starts import packing_capacity

    body = shapely.box(0, 0, 100, 10)
    assert packing_capacity(body, 5.0) == 10  # a row of centres 10.25 apart in [0, 100]
    assert packing_capacity(shapely.box(0, 0, 1, 1).difference(shapely.box(0, 0, 1, 1)), 1.0) == 0
    env = sweep_env.parallel_env(area="kurabayashi1996", n_robots=3, sweep_radius=15.0)
    env.reset(seed=0)
    sim = env.unwrapped
    n = packing_capacity(sim.body_free_space, sim.robot_radius)
    # no more bodies than the free space's area allows (discs of the spacing's radius do not overlap)
    assert 0 < n <= sim.body_free_space.buffer(DEPOT_SPACING / 2 * sim.robot_radius).area / (
        np.pi * (DEPOT_SPACING / 2 * sim.robot_radius) ** 2)
    env.close()


def test_compare_records_the_scenario(tmp_path, capsys):
    out = tmp_path / "o.json"
    assert compare_main(["--map", "cross", "--robots", "3", "--policies", "planned", "bounce", "--seeds", "1",
                         "--quiet", "--processes", "1", "--max-time", "4", "--starts", "depot", "--fail", "1@2",
                         "--pause", "robot_0@1+1", "--action-noise", "0.02", "--json", str(out)]) == 0
    assert "scenario: starts: depot; failures: 1@2; pauses: robot_0@1+1; action noise 0.02" in capsys.readouterr().out
    recs = json.loads(out.read_text())
    assert [r["starts"] for r in recs] == ["depot", "depot"]
    assert recs[0]["start_positions"] == recs[1]["start_positions"]
    assert recs[0]["failures"] == recs[1]["failures"] == recs[0]["failed"] and len(recs[0]["failures"]) == 1
    assert recs[0]["pauses"] == {"robot_0": [[1.0, 1.0]]} and recs[1]["action_noise"] == 0.02
    assert recs[0]["replans"] == 1 and recs[1]["replans"] == 0


@functools.lru_cache(maxsize=1)
def _from_the_depot() -> dict:
    return run_episode(RunSpec("planned", "kurabayashi1996", 5, 15.0, seed=0, max_time=60.0, starts="depot"))


def test_planned_team_leaves_the_depot():
    # was (issue 11): the fixed-priority give-way rule herded robot_3 off its path into robots 0 and 1 and the
    # three stood locked (66 % coverage, 71 collisions); the plan's waits now let them out one after another
    rec = _from_the_depot()
    assert rec["coverage"] >= 0.99
    assert rec["completion_time"] <= 1.05 * rec["planned_time"]


def test_planned_team_leaves_the_depot_without_contacts():
    # was an xfail (issue 11: 3 contacts, 2.1 s): robots packed 18.45 apart stand inside the safety net's reach
    # (2 x 9 + 0.5), so the first step made robots 0 and 1 give way, into each other; a packed pair whose gap
    # does not shrink is now left to its schedule, which keeps it from coming closer than it started
    rec = _from_the_depot()
    assert rec["collisions"] == 0 and rec["contact_time"] == 0.0
    assert rec["give_way_events"] <= 1


def _packed_pair(toward: bool):
    """Two robots packed at a depot in the middle of a plain rectangle: the first in the safety net's order
    holds at the start of its path, the other drives away from it or, with ``toward``, straight at it (the
    plan's waits replaced: only the safety net keeps them apart). The gaps after each of 20 steps."""
    from baselines.follow import PathFollower

    env = sweep_env.parallel_env(area=shapely.box(0, 0, 200, 120), n_robots=2, sweep_radius=15.0)
    obs, _ = env.reset(seed=0)
    sim = env.unwrapped
    obs, _ = env.reset(seed=0, options={"start_positions": dict(zip(sim.possible_agents,
                                                                     map(tuple, depot_starts(sim, (100.0, 60.0))),
                                                                     strict=True))})
    policy = PlannedSweepPolicy()
    policy.reset(env, 0)
    first, mover = policy._by_priority(list(sim.possible_agents))
    at = dict(zip(sim.possible_agents, np.asarray(sim.positions, float), strict=True))
    way = (at[first] - at[mover]) / np.hypot(*(at[first] - at[mover])) * (1.0 if toward else -1.0)
    policy.followers = {first: PathFollower(np.array([at[first], at[first] + (0.0, 60.0)]), max_speed=sim.max_speed,
                                            dt=sim.dt),
                        mover: PathFollower(np.array([at[mover], at[mover] + 60.0 * way]), max_speed=sim.max_speed,
                                            dt=sim.dt)}
    policy._gates = {first: [(0.0, np.inf, None, 0.0)], mover: []}  # the first waits at its start for good
    gaps = []
    for _ in range(20):
        obs, *_ = env.step(policy.act(obs))
        gaps.append(float(np.hypot(*np.subtract(*sim.positions))))
    return policy, sim, gaps


def test_safety_net_leaves_a_packed_pair_that_pulls_apart_alone():
    policy, sim, gaps = _packed_pair(toward=False)
    step = sim.max_speed * sim.dt
    np.testing.assert_allclose(gaps[:3], DEPOT_SPACING * sim.robot_radius + step * np.arange(1, 4), atol=1e-3)
    assert policy.give_way_events == 0 and sim.metrics()["collisions"] == 0
    # the pair's floor rose with its gap, back to the full reach once they stood farther apart
    assert policy._floors[frozenset(sim.possible_agents)] == pytest.approx(2.0 * sim.robot_radius + 0.25 * step)


def test_safety_net_still_stops_a_packed_robot_that_closes_in():
    policy, sim, gaps = _packed_pair(toward=True)
    assert policy.give_way_events == 20  # every step: it would close in each time
    assert sim.metrics()["collisions"] == 0
    assert min(gaps) >= DEPOT_SPACING * sim.robot_radius - 0.01 * sim.robot_radius - 1e-6  # never below its start


def test_planned_team_leaves_the_depot_on_cross():
    # was an xfail (issue 11): 5 robots from the default depot (its lower-left corner) locked: 50 collisions,
    # 90.6 % at 40 s against a planned 10.7 s; robot 2's way to its piece ran 8.0 from robot 1 standing at its
    # start (no wait frees that). Now the robots leave the depot in turn (planners.depot.leave_depot): robot 2
    # drives its piece backwards, round the robots still standing, and robot 1 waits its turn
    rec = run_episode(RunSpec("planned", "cross", 5, 15.0, seed=0, max_time=40.0, starts="depot"))
    assert rec["collisions"] == 0 and rec["coverage"] >= 0.99
    assert rec["completion_time"] <= 1.05 * rec["planned_time"]
