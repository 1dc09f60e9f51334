"""Policies, path follower, harness records and the sweep-compare CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sweep_env
from areas import map_names
from baselines.compare import main as compare_main
from baselines.follow import PathFollower
from baselines.harness import POLICIES, RECORD_KEYS, RunSpec, make_policy, register_policy, run_episode, run_many
from baselines.policy import ObservationReader, Policy
from baselines.registry import unregister_policy

# -- the follower ----------------------------------------------------------------

def test_follower_tracks_corners_exactly():
    path = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    f = PathFollower(path, max_speed=2.0, dt=1.0)
    p = path[0].copy()
    trace = [p.copy()]
    for _ in range(20):
        p = p + f.command(p) * 2.0 * 1.0
        trace.append(p.copy())
    trace = np.array(trace)
    assert f.done
    np.testing.assert_allclose(trace[-1], path[-1], atol=1e-12)
    # it passes through the corner itself: no corner cutting
    assert np.min(np.hypot(*(trace - path[1]).T)) < 1e-12


def test_follower_walks_a_spur_out_and_back():
    # a path that folds back on itself (a spur): progress must not stall at the fold
    path = np.array([[0.0, 0.0], [5.0, 0.0], [0.0, 0.0], [0.0, 5.0]])
    f = PathFollower(path, max_speed=1.0, dt=1.0)
    p = path[0].copy()
    for _ in range(40):
        p = p + f.command(p)
    assert f.done and np.allclose(p, path[-1])


def test_follower_returns_to_its_carrot_after_a_push():
    f = PathFollower(np.array([[0.0, 0.0], [20.0, 0.0]]), max_speed=1.0, dt=1.0)
    p = np.zeros(2)
    for _ in range(5):
        p = p + f.command(p)
    p = p + np.array([0.0, 3.0])  # pushed off
    cmd = f.command(p)
    assert cmd[1] < 0 and np.hypot(*cmd) <= 1.0 + 1e-12


def test_unicycle_turns_in_place_first():
    f = PathFollower(np.array([[0.0, 0.0], [0.0, 10.0]]), max_speed=1.0, dt=0.1, max_turn_rate=math.pi)
    fwd, turn = f.unicycle_command(np.zeros(2), heading=0.0)
    assert fwd == 0.0 and turn > 0  # target to the left: turn CCW on the spot
    fwd, turn = f.unicycle_command(np.zeros(2), heading=math.pi / 2)
    assert fwd > 0.9 and abs(turn) < 1e-9


def test_follower_rejects_bad_paths():
    with pytest.raises(ValueError, match="at least one point"):
        PathFollower(np.zeros((0, 2)), max_speed=1.0, dt=1.0)
    with pytest.raises(ValueError, match="non-finite"):
        PathFollower(np.array([[0.0, np.nan]]), max_speed=1.0, dt=1.0)


# -- every policy acts validly -----------------------------------------------------

@pytest.mark.parametrize("area", ["kurabayashi1996", "office", "random"])
@pytest.mark.parametrize("kinematics", ["omni", "unicycle"])
def test_every_policy_gives_valid_actions(area, kinematics):
    env = sweep_env.parallel_env(area=area, n_robots=3, max_cycles=30, kinematics=kinematics)
    for name in POLICIES:
        obs, _ = env.reset(seed=3)
        pol = make_policy(name)
        assert isinstance(pol, Policy)
        fresh = pol.reset(env, 3)
        obs = fresh if fresh is not None else obs
        for _ in range(30):
            acts = pol.act(obs)
            assert set(acts) == set(env.agents)
            for a, v in acts.items():
                assert env.action_space(a).contains(v), (name, a, v)
            obs, *_ = env.step(acts)
            if not env.agents:
                break
    env.close()


def test_observation_reader_matches_the_env():
    env = sweep_env.parallel_env(n_robots=4)
    obs, infos = env.reset(seed=5)
    reader = ObservationReader(env)
    for i, a in enumerate(env.agents):
        np.testing.assert_allclose(reader.position(obs[a]), env.unwrapped.positions[i], atol=1e-3)
        nb = reader.neighbours(obs[a])
        assert len(nb) == 2
        others = np.delete(env.unwrapped.positions, i, axis=0) - env.unwrapped.positions[i]
        d = np.sort(np.hypot(*others.T))[:2]
        np.testing.assert_allclose(np.sort(np.hypot(*nb.T)), d, rtol=1e-4)


# -- the planned policy keeps its promise ------------------------------------------

@pytest.mark.parametrize("area", map_names())
def test_planned_policy_completes_within_its_planned_time(area):
    # the README's claim, on every built-in map, in the paper's setting (the robots start at their paths' starts);
    # the episode ends at the goal, so max_time only bounds a failure (warehouse plans about 312 s)
    rec = run_episode(RunSpec("planned", area, n_robots=5, radius=15.0, seed=0, max_time=400.0, starts="planned"))
    assert rec["status"] == "ok" and rec["repairs"] == {}
    assert rec["coverage"] >= 0.99
    assert rec["completion_time"] is not None
    assert rec["completion_time"] <= 1.05 * rec["planned_time"]  # the plan's waits included (issue 11)
    assert rec["collisions"] == 0 and rec["give_way_events"] == 0


@pytest.mark.parametrize("starts", ["planned", "random"])  # random: was a head-on wait (issue 11)
def test_planned_unicycle_completes(starts):
    rec = run_episode(RunSpec("planned", "cross", n_robots=3, radius=15.0, seed=0, max_time=60.0,
                              env_kwargs={"kinematics": "unicycle"}, starts=starts))
    assert rec["completion_time"] is not None and rec["completion_time"] <= 1.15 * rec["planned_time"]


def test_planned_beats_graze_on_the_default_map():
    planned = run_episode(RunSpec("planned", seed=0, max_time=60.0))
    graze = run_episode(RunSpec("bounce", seed=0, max_time=60.0))
    t_graze = graze["completion_time"] or 60.0
    assert planned["completion_time"] * 2 < t_graze
    assert planned["overlap_ratio"] < graze["overlap_ratio"]
    assert planned["collisions"] <= graze["collisions"]


# -- records, processes, CLI -------------------------------------------------------

def _check_record(rec, *, planned: bool | None = None):
    """Check a finished run's record; ``planned``: whether it must carry a planned time (default: by name)."""
    for k in RECORD_KEYS:
        assert k in rec, k
    assert rec["status"] == "ok" and "error" not in rec
    assert isinstance(rec["repairs"], dict) and all(v > 0 for v in rec["repairs"].values())
    assert 0.0 <= rec["coverage"] <= 1.0
    assert rec["steps"] >= 1 and rec["wall_time"] > 0
    assert rec["overlap_ratio"] >= -1e-12 and rec["collisions"] >= 0 and rec["contact_time"] >= 0
    assert rec["path_length_max"] >= 0
    assert rec["completion_time"] is None or 0 < rec["completion_time"] <= rec["sim_time"] + 1e-9
    if planned is None:
        planned = rec["policy"] in ("planned", "boustrophedon")
    assert (rec["planned_time"] is not None) == planned


def test_run_many_same_records_in_processes_and_in_process():
    specs = [RunSpec(p, "cross", 2, 15.0, s, 8.0) for p in ("planned", "bounce") for s in (0, 1)]
    a = run_many(specs, processes=1, progress=False)
    b = run_many(specs, processes=2, progress=False)
    for ra, rb in zip(a, b, strict=True):
        _check_record(ra)
        for k in RECORD_KEYS:
            if k != "wall_time":
                assert ra[k] == rb[k], k


class Still:
    """A custom policy: every robot stands still."""

    name = "still"
    planned_time = None

    def reset(self, env, seed=None):
        self.env = env

    def act(self, obs):
        return {a: np.zeros(2, np.float32) for a in obs}


@pytest.fixture
def still_policy():
    """``"still"`` registered for one test, and forgotten after it."""
    register_policy("still", Still)
    yield "still"
    unregister_policy("still")


def test_custom_policy_plugs_in(still_policy):
    rec = run_episode(RunSpec(still_policy, "cross", 2, 15.0, 0, 2.0))
    _check_record(rec, planned=False)
    assert rec["policy"] == "still"
    assert rec["path_length_max"] == 0.0 and rec["steps"] == 20


def test_registration_does_not_leak():
    # the fixture above unregistered "still": a later test does not see it
    with pytest.raises(ValueError, match="unknown policy 'still'"):
        make_policy("still")


def test_runspec_validation():
    with pytest.raises(ValueError, match="n_robots"):
        RunSpec("planned", n_robots=0)
    with pytest.raises(ValueError, match="max_time"):
        RunSpec("planned", max_time=-1)
    with pytest.raises(ValueError, match="robot_sets"):
        RunSpec("planned", env_kwargs={"robot_sets": False})
    with pytest.raises(ValueError, match="unknown policy"):
        make_policy("nope")


def test_compare_cli_tiny(tmp_path, capsys):
    out = tmp_path / "runs.json"
    csv = tmp_path / "runs.csv"
    rc = compare_main(["--map", "cross", "--robots", "2", "--seeds", "2", "--policies", "planned", "random_walk",
                       "--max-time", "10", "--json", str(out), "--csv", str(csv), "--plots", str(tmp_path / "plots"),
                       "--gif", "--processes", "1", "--quiet"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "== cross ==" in text and "planned" in text and "random_walk" in text
    recs = json.loads(out.read_text())
    assert len(recs) == 4
    for r in recs:
        _check_record(r)
    assert csv.read_text().count("\n") == 5
    assert (tmp_path / "plots" / "coverage_cross_k2_r15.png").stat().st_size > 0
    assert (tmp_path / "plots" / "trajectories_cross_k2_r15.png").stat().st_size > 0
    assert (tmp_path / "plots" / "episode_planned.gif").stat().st_size > 0


def test_compare_cli_errors(capsys):
    assert compare_main(["--map", "nowhere", "--quiet"]) == 2
    assert "unknown map" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        compare_main(["--policies", "nope"])


def test_a_wrapped_planner_keeps_the_followers_body_margin():
    # the margin is given to any planner that takes robot_radius (it was decided by function identity, so a
    # functools.wraps wrapper or a partial of plan_sweep planned bodies 0.6 r apart instead)
    import functools

    from baselines.planned import PlannedSweepPolicy
    from planners import plan_sweep

    calls = []

    @functools.wraps(plan_sweep)
    def spy(*args, **kwargs):
        calls.append(kwargs)
        return plan_sweep(*args, **kwargs)

    env = sweep_env.parallel_env(area="cross", n_robots=2)
    env.reset(seed=0)
    pol = PlannedSweepPolicy()
    pol.planner = spy
    pol.reset(env, 0)
    assert calls and calls[0]["robot_radius"] == pol.body_margin() > env.unwrapped.robot_radius
    env.close()


def _reference_floors(floors: dict, pos: dict, reach: float, tol: float) -> None:
    """The safety net's floors pair by pair, as PlannedSweepPolicy kept them before they were vectorised."""
    agents = list(pos)
    for n, a in enumerate(agents):
        for b in agents[n + 1:]:
            gap = float(np.hypot(*(pos[a] - pos[b])))
            key = frozenset((a, b))
            floors[key] = reach if gap >= reach else min(reach, max(floors.get(key, -np.inf), gap - tol))


@given(st.integers(2, 12), st.integers(0, 2**32 - 1), st.floats(0.5, 20.0))
@settings(max_examples=60, deadline=None)
def test_update_floors_matches_the_pairwise_rule(k, seed, radius):
    # packed robots (closer than reach) pulling apart and drifting, some failing (leaving pos) on the way:
    # the vectorised floors equal the pair-by-pair rule bit for bit
    from types import SimpleNamespace

    from baselines.planned import PairFloors, PlannedSweepPolicy

    rng = np.random.default_rng(seed)
    agents = [f"robot_{i}" for i in range(k)]
    policy = PlannedSweepPolicy.__new__(PlannedSweepPolicy)
    policy.sim = SimpleNamespace(robot_radius=radius)
    policy._floors = PairFloors(agents)
    reach, tol = 2.0 * radius + 0.1 * radius, 0.01 * radius
    xy = rng.uniform(0, 3 * radius * math.sqrt(k), (k, 2))
    live, ref = list(agents), {}
    for _ in range(8):
        xy += rng.normal(0, 0.5 * radius, xy.shape)
        if len(live) > 2 and rng.uniform() < 0.3:
            live.pop(int(rng.integers(len(live))))
        pos = {a: xy[agents.index(a)].copy() for a in live}
        policy._update_floors(pos, reach)
        _reference_floors(ref, pos, reach, tol)
        for key, value in ref.items():
            assert policy._floors[key] == value
