"""Robot failures, pauses, action and position noise: PettingZoo's test suite, exact timings, bodies, noise, errors."""

from __future__ import annotations

import hashlib
import math
import warnings

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, seed_test
from shapely.geometry import box

import sweep_env

# a contact callback that raises inside pymunk is only "unraisable": make it fail the test
pytestmark = pytest.mark.filterwarnings("error::pytest.PytestUnraisableExceptionWarning")

ROOM = box(0, 0, 300, 200)
EAST = np.array([1.0, 0.0], dtype=np.float32)
STILL = np.zeros(2, dtype=np.float32)
INFO_TYPES = {"position": tuple, "observed_position": tuple, "heading": float, "new_area": float,
              "collided": bool, "failed": bool, "paused": bool}

# Every fault at once, for PettingZoo's checks: a failure at t = 0 and two later ones, pauses (one a list).
FAULTY = dict(n_robots=4, failures={"robot_0": 0.0, "robot_2": 1.25, "robot_3": 2.0},
              pauses={"robot_1": [(0.3, 0.5), (1.0, 0.2)], "robot_2": (0.0, 0.4)},
              action_noise=0.2, position_noise=3.0)


def _env(n, area=ROOM, **kw):
    return sweep_env.parallel_env(n_robots=n, area=area, **kw)


def _quiet(fn, *args, **kwargs):
    """Run a PettingZoo check with its warnings turned into errors (a missing key is a warning there)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", category=DeprecationWarning)
        return fn(*args, **kwargs)


# --------------------------------------------------------------- PettingZoo's suite
@pytest.mark.parametrize("failed_body", ["obstacle", "removed"])
@pytest.mark.parametrize("kinematics", ["omni", "unicycle"])
def test_parallel_api_with_faults(failed_body, kinematics):
    _quiet(parallel_api_test, sweep_env.parallel_env(max_cycles=40, failed_body=failed_body, kinematics=kinematics,
                                                     **FAULTY), num_cycles=60)


def test_parallel_api_when_every_robot_fails():
    env = sweep_env.parallel_env(n_robots=3, failures={"robot_0": 0.2, "robot_1": 0.5, "robot_2": 0.5})
    _quiet(parallel_api_test, env, num_cycles=60)


def test_aec_api_with_faults():
    _quiet(api_test, sweep_env.env(max_cycles=40, **FAULTY), num_cycles=40)


def test_seed_tests_with_faults():
    # the AEC check stops at the first termination: the first failure comes late
    late = dict(FAULTY, failures={"robot_2": 1.25, "robot_3": 2.0})
    _quiet(seed_test, lambda: sweep_env.env(max_cycles=30, **late), num_cycles=30)
    _quiet(parallel_seed_test, lambda: sweep_env.parallel_env(max_cycles=30, **FAULTY), num_cycles=30)


def test_info_keys_and_types_are_the_same_every_step():
    env = sweep_env.parallel_env(max_cycles=30, **FAULTY)
    obs, infos = env.reset(seed=3)
    seen = []
    while env.agents:
        seen.append(infos)
        obs, _, _, _, infos = env.step({a: env.action_space(a).sample() for a in env.agents})
    last = {a: {k: v for k, v in info.items() if k != "metrics"} for a, info in infos.items()}
    seen.append(last)
    assert all("metrics" in info for info in infos.values())  # only the last step adds it
    for step in seen:
        for info in step.values():
            assert set(info) == set(INFO_TYPES)
            assert all(type(info[k]) is t for k, t in INFO_TYPES.items())
            assert all(type(x) is float for x in info["position"] + info["observed_position"])


# --------------------------------------------------------------- failures
def _drive(env, steps, actions=None):
    """Step ``steps`` times (while agents remain); returns per step (terms, truncs, infos, positions)."""
    out = []
    for _ in range(steps):
        if not env.agents:
            break
        act = {a: (EAST if actions is None else actions[a]) for a in env.agents}
        _, _, terms, truncs, infos = env.step(act)
        out.append((terms, truncs, infos, env.unwrapped.positions))
    return out


def test_a_failure_at_zero_never_moves_and_leaves_the_agents():
    env = _env(2, failures={"robot_1": 0.0})
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 50.0), "robot_1": (50.0, 150.0)}})
    terms, truncs, infos, pos = _drive(env, 1)[0]
    assert terms == {"robot_0": False, "robot_1": True} and truncs == {"robot_0": False, "robot_1": False}
    assert infos["robot_1"]["failed"] is True and infos["robot_0"]["failed"] is False
    assert infos["robot_1"]["position"] == (50.0, 150.0) and pos[1].tolist() == [50.0, 150.0]
    assert env.agents == ["robot_0"]
    _drive(env, 9)
    m = env.unwrapped.metrics()
    assert m["failures"] == {"robot_1": 0.0}
    assert m["path_lengths"] == [pytest.approx(20.0, rel=1e-9), 0.0]
    assert env.unwrapped.positions[1].tolist() == [50.0, 150.0]


@pytest.mark.parametrize(("t", "moves", "fails_in"), [(0.3, 3, 3), (0.35, 3, 4), (0.1, 1, 1), (0.05, 0, 1),
                                                      (20.0, 200, 200)])
def test_a_failure_takes_effect_in_the_first_step_ending_at_or_after_it(t, moves, fails_in):
    # the robot drives in the steps that end by t, stands still after, and is terminated in the step ending >= t
    env = _env(2, area=box(0, 0, 500, 200), failures={"robot_1": t}, max_cycles=400)
    env.reset(seed=0, options={"start_positions": {"robot_0": (20.0, 20.0), "robot_1": (15.0, 100.0)}})
    east = {"robot_0": STILL, "robot_1": EAST}
    steps = _drive(env, fails_in + 3, east)
    failed_in = [n for n, (terms, _, infos, _) in enumerate(steps, 1) if terms.get("robot_1")]
    assert failed_in == [fails_in]
    assert steps[fails_in - 1][2]["robot_1"]["failed"] is True
    assert all(not s[2]["robot_1"]["failed"] for s in steps[:fails_in - 1])
    x = [s[3][1, 0] for s in steps]
    assert x[-1] == pytest.approx(15.0 + 2.0 * moves, rel=1e-9)  # max_speed * dt = 2 per step
    if moves:
        assert x[moves - 1] == x[-1]
    if moves >= 2:
        assert x[moves - 2] < x[moves - 1]
    m = env.unwrapped.metrics()
    assert m["failures"] == {"robot_1": t}
    assert m["path_lengths"][1] == pytest.approx(2.0 * moves, rel=1e-9)


def test_a_failed_body_blocks_another_robot_and_its_rays():
    env = _env(2, failures={"robot_0": 0.0})
    env.reset(seed=0, options={"start_positions": {"robot_0": (150.0, 100.0), "robot_1": (60.0, 100.0)}})
    u = env.unwrapped
    rr = u.robot_radius
    lay = u.observation_layout
    steps = _drive(env, 60, {"robot_0": EAST, "robot_1": EAST})
    x1 = [s[3][1, 0] for s in steps]
    # robot_1 stops in front of the wreck: centres about 2 robot radii apart (pymunk's slop allows a little)
    assert x1[-1] == pytest.approx(150.0 - 2 * rr, abs=0.2)
    assert max(x1) <= 150.0 - 2 * rr + 2.0  # the first touch may overlap by one substep's travel
    assert u.positions[0].tolist() == [150.0, 100.0]
    assert any(s[2]["robot_1"]["collided"] for s in steps)
    m = u.metrics()
    assert m["wall_contacts"] == 1 and m["collisions"] == 0  # a wreck is an obstacle, not a robot
    assert m["blocked_distance"] > 0
    obs = u.observe("robot_1")
    ray0 = obs[lay["rays"]][0] * u.observation_spec.ray_range  # ray 0 points along +x (omni)
    assert ray0 == pytest.approx(150.0 - rr - x1[-1], abs=1e-4)
    assert obs[lay["neighbors"]].tolist() == [0.0] * 6  # a failed robot is no neighbour
    assert (u._physics._touching >= 0).all() and (u._physics._wall_touching >= 0).all()


def test_a_removed_failed_body_blocks_nothing():
    env = _env(2, failures={"robot_0": 0.0}, failed_body="removed")
    env.reset(seed=0, options={"start_positions": {"robot_0": (150.0, 100.0), "robot_1": (60.0, 100.0)}})
    u = env.unwrapped
    steps = _drive(env, 60, {"robot_0": EAST, "robot_1": EAST})
    assert steps[-1][3][1, 0] == pytest.approx(60.0 + 2.0 * 60, rel=1e-9)  # drove straight through
    m = u.metrics()
    assert m["wall_contacts"] == 0 and m["collisions"] == 0 and not any(s[2]["robot_1"]["collided"] for s in steps)
    env.reset(seed=0, options={"start_positions": {"robot_0": (150.0, 100.0), "robot_1": (60.0, 100.0)}})
    _drive(env, 1, {"robot_0": STILL, "robot_1": STILL})
    rays = u.observe("robot_1")[u.observation_layout["rays"]]
    assert rays[0] == 1.0  # nothing within ray_range along +x (the wall is at 300)


def test_a_robot_failing_against_another_leaves_the_contacts_balanced():
    env = _env(2, failures={"robot_0": 1.0})
    env.reset(seed=0, options={"start_positions": {"robot_0": (100.0, 100.0), "robot_1": (60.0, 100.0)}})
    west = np.array([-1.0, 0.0], dtype=np.float32)
    _drive(env, 30, {"robot_0": west, "robot_1": EAST})  # they meet before t = 1 and keep pushing
    u = env.unwrapped
    m = u.metrics()
    assert m["collisions"] == 1 and m["wall_contacts"] == 1  # met as robots, then as robot and wreck
    assert u._physics._touching.tolist() == [0, 1] and u._physics._wall_touching.tolist() == [0, 1]
    d = np.hypot(*(u.positions[0] - u.positions[1]))
    assert d == pytest.approx(2 * u.robot_radius, abs=0.2)


def test_when_every_robot_fails_the_last_are_truncated_with_honest_metrics():
    env = _env(3, failures={"robot_0": 0.5, "robot_1": 1.0, "robot_2": 1.0})
    env.reset(seed=0, options={"start_positions": {"robot_0": (20.0, 20.0), "robot_1": (20.0, 100.0),
                                                   "robot_2": (20.0, 170.0)}})
    steps = _drive(env, 20)
    assert len(steps) == 10 and env.agents == []
    terms, truncs, infos, _ = steps[-1]
    assert set(terms) == {"robot_1", "robot_2"}
    assert terms == {"robot_1": False, "robot_2": False} and truncs == {"robot_1": True, "robot_2": True}
    assert infos["robot_1"]["failed"] and infos["robot_2"]["failed"]
    assert steps[4][0] == {"robot_0": True, "robot_1": False, "robot_2": False}  # the first failure: terminated
    m = infos["robot_1"]["metrics"]
    assert m == env.unwrapped.metrics()
    assert m["failures"] == {"robot_0": 0.5, "robot_1": 1.0, "robot_2": 1.0}
    assert m["completion_time"] is None and m["time"] == pytest.approx(1.0)
    assert m["path_lengths"] == [pytest.approx(v, rel=1e-9) for v in (10.0, 20.0, 20.0)]
    assert 0 < m["coverage"] < 0.2
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


def test_when_the_last_failure_meets_the_goal_the_agents_terminate():
    # the disc swept in the first step already meets a 1 % goal; both robots fail in that step
    env = _env(2, failures={"robot_0": 0.1, "robot_1": 0.05}, coverage_goal=0.01)
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 100.0), "robot_1": (150.0, 100.0)}})
    steps = _drive(env, 10)
    assert len(steps) == 1 and env.agents == []
    terms, truncs, infos, _ = steps[0]
    assert terms == {"robot_0": True, "robot_1": True} and truncs == {"robot_0": False, "robot_1": False}
    assert infos["robot_0"]["failed"] and infos["robot_1"]["failed"]
    m = env.unwrapped.metrics()
    assert m["completion_time"] == pytest.approx(0.1) and m["failures"] == {"robot_0": 0.1, "robot_1": 0.05}
    assert m["path_lengths"] == [pytest.approx(2.0, rel=1e-9), 0.0]  # robot_1 stopped at the step end before 0.05


def test_reset_options_replace_the_constructors_failures_for_one_episode():
    env = _env(2, failures={"robot_0": 0.0})
    env.reset(seed=0, options={"failures": {"robot_1": 0.2}})
    steps = _drive(env, 3)
    assert [sorted(a for a, t in s[0].items() if t) for s in steps] == [[], ["robot_1"], []]
    assert env.unwrapped.metrics()["failures"] == {"robot_1": 0.2}
    env.reset(seed=0, options={"failures": None})
    _drive(env, 3)
    assert env.unwrapped.metrics()["failures"] == {} and env.agents == ["robot_0", "robot_1"]
    env.reset(seed=0)  # the constructor's again
    _drive(env, 1)
    assert env.agents == ["robot_1"]


def test_actions_of_failed_agents_are_ignored():
    env = _env(2, failures={"robot_0": 0.0})
    env.reset(seed=0)
    _drive(env, 1)
    before = env.unwrapped.positions[0]
    env.step({"robot_0": np.array([np.nan, 5.0]), "robot_1": EAST})  # not checked, not used
    assert env.unwrapped.positions[0].tolist() == before.tolist()
    with pytest.raises(ValueError, match=r"missing for \['robot_1'\]"):
        env.step({"robot_0": EAST})


def test_team_mean_is_over_the_live_robots():
    env = _env(3, failures={"robot_1": 0.2}, team_ratio=1.0, collision_weight=0.01)
    env.reset(seed=0, options={"start_positions": {"robot_0": (20.0, 20.0), "robot_1": (20.0, 100.0),
                                                   "robot_2": (20.0, 170.0)}})
    coverable = env.unwrapped.coverable.area
    for n in range(1, 8):
        agents = list(env.agents)
        _, rew, _, _, infos = env.step({a: EAST for a in agents})
        local = [infos[a]["new_area"] / coverable - 0.01 * infos[a]["collided"] for a in agents]
        assert set(rew) == set(agents) == ({"robot_0", "robot_1", "robot_2"} if n <= 2 else {"robot_0", "robot_2"})
        assert all(rew[a] == pytest.approx(float(np.mean(local)), rel=1e-12) for a in agents)
        assert all(r > 0 for r in rew.values())


def test_a_failed_robot_keeps_its_last_observation_in_the_state():
    env = _env(2, failures={"robot_0": 0.2})
    env.reset(seed=0)
    _drive(env, 2)
    u = env.unwrapped
    last = u.observe("robot_0").copy()
    _drive(env, 5)
    assert np.array_equal(u.observe("robot_0"), last)
    assert np.array_equal(u.state()[: len(last)], last) and u.state_space.contains(u.state())


# --------------------------------------------------------------- pauses
@pytest.mark.parametrize(("spec", "held"), [((1.0, 0.5), range(11, 16)),  # steps 11..15: 5 = 0.5 / dt
                                            ((0.0, 0.3), range(1, 4)),
                                            ((1.05, 0.1), range(11, 13)),  # (1.05, 1.15) overlaps steps 11 and 12
                                            ([(0.2, 0.1), (0.5, 0.2)], [3, 6, 7])])
def test_a_pause_holds_the_robot_still_for_exactly_its_steps(spec, held):
    env = _env(2, pauses={"robot_1": spec})
    env.reset(seed=0, options={"start_positions": {"robot_0": (20.0, 20.0), "robot_1": (15.0, 100.0)}})
    x = [15.0]
    paused = []
    for _ in range(20):
        _, _, terms, truncs, infos = env.step({"robot_0": STILL, "robot_1": EAST})
        x.append(infos["robot_1"]["position"][0])
        paused.append(infos["robot_1"]["paused"])
        assert not infos["robot_0"]["paused"] and not any(terms.values()) and not any(truncs.values())
    still = [n for n in range(1, 21) if x[n] == x[n - 1]]
    assert still == list(held)
    assert [n for n, p in enumerate(paused, 1) if p] == list(held)
    assert x[-1] == pytest.approx(15.0 + 2.0 * (20 - len(held)), rel=1e-9)
    assert env.agents == ["robot_0", "robot_1"]
    m = env.unwrapped.metrics()
    assert m["failures"] == {} and m["blocked_distance"] == pytest.approx(0.0, abs=1e-9)  # it was told to stand


def test_a_pause_holds_a_unicycle_robot_from_turning():
    env = _env(1, kinematics="unicycle", pauses={"robot_0": (0.0, 0.5)})
    env.reset(seed=0, options={"start_positions": {"robot_0": (150.0, 100.0)}, "start_headings": {"robot_0": 0.0}})
    for n in range(1, 8):
        _, _, _, _, infos = env.step({"robot_0": np.array([1.0, 1.0], np.float32)})
        assert (infos["robot_0"]["heading"] == 0.0) == (n <= 5)


# --------------------------------------------------------------- noise
def _digest(env, seed, steps=400, act_seed=5):
    """Hash of every observation, reward, ending and info position of an episode, and its metrics."""
    h = hashlib.sha256()
    obs, infos = env.reset(seed=seed)
    rng = np.random.default_rng(act_seed)
    while True:
        for a in env.possible_agents:
            if a in obs:
                h.update(obs[a].tobytes())
                h.update(np.array(infos[a]["position"] + infos[a]["observed_position"]).tobytes())
        if not env.agents or steps == 0:
            break
        steps -= 1
        obs, rew, term, trunc, infos = env.step(
            {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents})
        for a in sorted(rew):
            h.update(np.float64(rew[a]).tobytes() + bytes([term[a], trunc[a]]))
    return h.hexdigest(), env.unwrapped.metrics()


def test_noise_and_failures_replay_bit_identically_over_a_long_episode():
    kw = dict(FAULTY, failures={"robot_0": 3.0, "robot_2": 60.0}, max_cycles=1500, coverage_goal=1.0)
    a = _digest(sweep_env.parallel_env(**kw), seed=7, steps=1500)
    b = _digest(sweep_env.parallel_env(**kw), seed=7, steps=1500)
    assert a == b
    assert a[1]["time"] == pytest.approx(150.0) and a[1]["failures"] == {"robot_0": 3.0, "robot_2": 60.0}
    assert a[1]["collisions"] + a[1]["wall_contacts"] > 0


def test_another_seed_draws_other_noise():
    kw = dict(n_robots=2, area=ROOM, action_noise=0.3, position_noise=2.0)
    starts = {"start_positions": {"robot_0": (50.0, 50.0), "robot_1": (200.0, 150.0)}}
    runs = []
    for seed in (1, 2):
        env = sweep_env.parallel_env(**kw)
        _, infos = env.reset(seed=seed, options=starts)
        seen = [infos["robot_0"]["observed_position"]]
        for _ in range(5):
            *_, infos = env.step({a: STILL for a in env.agents})
            seen.append(infos["robot_0"]["observed_position"] + infos["robot_0"]["position"])
        runs.append(seen)
    assert all(p != q for p, q in zip(*runs, strict=True))


def test_a_noise_changes_no_other_draw():
    base = dict(n_robots=3, area=ROOM)
    plain = sweep_env.parallel_env(**base)
    acted = sweep_env.parallel_env(**base, action_noise=0.2)
    both = sweep_env.parallel_env(**base, action_noise=0.2, position_noise=4.0)
    _, i0 = plain.reset(seed=11)
    _, i1 = acted.reset(seed=11)
    _, i2 = both.reset(seed=11)
    # the starts and headings are the same draws with or without noise
    assert [i0[a]["position"] for a in i0] == [i1[a]["position"] for a in i1] == [i2[a]["position"] for a in i2]
    assert [i0[a]["heading"] for a in i0] == [i2[a]["heading"] for a in i2]
    # position noise touches neither the physics nor the action noise: the true tracks agree bit for bit
    for _ in range(50):
        act = {a: EAST for a in plain.possible_agents}
        *_, j1 = acted.step(act)
        *_, j2 = both.step(act)
        assert [j1[a]["position"] for a in j1] == [j2[a]["position"] for a in j2]
        assert [j1[a]["position"] for a in j1] == [j1[a]["observed_position"] for a in j1]
    assert acted.unwrapped.metrics() == both.unwrapped.metrics()


def test_position_noise_is_what_the_robot_observes():
    sigma = 2.0
    env = _env(2, position_noise=sigma)
    env.reset(seed=4, options={"start_positions": {"robot_0": (100.0, 100.0), "robot_1": (160.0, 120.0)}})
    u = env.unwrapped
    lay, lo, span = u.observation_layout, np.array([0.0, 0.0]), np.array([300.0, 200.0])
    quiet = _env(2)
    quiet.reset(seed=4, options={"start_positions": {"robot_0": (100.0, 100.0), "robot_1": (160.0, 120.0)}})
    errors, patch_differs = [], 0
    for _ in range(1000):
        obs, _, _, _, infos = env.step({a: STILL for a in env.agents})
        qobs, *_ = quiet.step({a: STILL for a in quiet.agents})
        true = np.array([infos[a]["position"] for a in ("robot_0", "robot_1")])
        seen = np.array([infos[a]["observed_position"] for a in ("robot_0", "robot_1")])
        assert true.tolist() == [[100.0, 100.0], [160.0, 120.0]]  # the physics uses the true position
        errors.append(seen - true)
        o = obs["robot_0"]
        assert np.allclose(o[lay["position"]], 2 * (seen[0] - lo) / span - 1, atol=1e-6)
        assert np.allclose(o[lay["neighbors"]][:2], (seen[1] - seen[0]) / span, atol=1e-6)
        assert np.array_equal(o[lay["rays"]], qobs["robot_0"][lay["rays"]])  # rays measure from the true centre
        assert np.array_equal(o[lay["velocity"]], qobs["robot_0"][lay["velocity"]])
        patch_differs += not np.array_equal(o[lay["patch"]], qobs["robot_0"][lay["patch"]])
    e = np.concatenate(errors)
    assert e.std() == pytest.approx(sigma, rel=0.05) and abs(e.mean()) < 0.1
    assert patch_differs > 0  # the patch is sampled around the observed position


def test_observed_positions_stay_in_the_bounds_and_the_space():
    env = _env(1, position_noise=50.0)
    env.reset(seed=0, options={"start_positions": {"robot_0": (12.0, 12.0)}})
    space = env.observation_space("robot_0")
    for _ in range(50):
        obs, _, _, _, infos = env.step({"robot_0": STILL})
        x, y = infos["robot_0"]["observed_position"]
        assert 0.0 <= x <= 300.0 and 0.0 <= y <= 200.0
        assert space.contains(obs["robot_0"])


def test_action_noise_is_relative_to_max_speed_and_capped():
    sigma = 0.1
    env = _env(1, action_noise=sigma, area=box(0, 0, 3000, 3000), max_cycles=5000)
    env.reset(seed=0, options={"start_positions": {"robot_0": (1500.0, 1500.0)}})
    u = env.unwrapped
    steps = []
    for _ in range(400):
        before = u.positions[0]
        env.step({"robot_0": STILL})
        steps.append(u.positions[0] - before)
    v = np.array(steps) / u.dt / u.max_speed  # achieved velocity / max_speed = the noise itself
    assert v.std() == pytest.approx(sigma, rel=0.1)
    for _ in range(200):  # full speed plus noise is still capped at max_speed
        before = u.positions[0]
        env.step({"robot_0": EAST})
        assert np.hypot(*(u.positions[0] - before)) <= u.max_speed * u.dt * (1 + 1e-12)


# --------------------------------------------------------------- off means today
# Digests of the physics-side observation blocks (all but the patch), the info positions, headings and
# contacts, terminations and truncations, recorded at 9e52516 (before failures and noise existed) with
# _physics_digest below. The patch and rewards read the coverage tracker, whose figures may move on their own.
_RECORDED = {"kurabayashi1996": "4e5c1d6307ec2314", "office": "8364662ca099d7c3"}


def _smooth_actions(n, steps, seed):
    rng = np.random.default_rng(seed)
    heading = rng.uniform(-math.pi, math.pi, n)
    out = np.empty((steps, n, 2), dtype=np.float32)
    for t in range(steps):
        heading += rng.normal(0.0, 0.3, n)
        speed = rng.uniform(0.3, 1.0, n)
        out[t, :, 0] = speed * np.cos(heading)
        out[t, :, 1] = speed * np.sin(heading)
    return out


def _physics_digest(kw, seed, steps):
    env = sweep_env.parallel_env(**kw)
    lay = env.unwrapped.observation_layout
    phys = np.concatenate([np.arange(lay[b].start, lay[b].stop) for b in lay if b != "patch"])
    hp, hf = hashlib.sha256(), hashlib.sha256()
    obs, infos = env.reset(seed=seed)
    acts = _smooth_actions(kw["n_robots"], steps, seed + 100)
    for t in range(steps + 1):
        for a in env.possible_agents:
            hp.update(obs[a][phys].tobytes())
            hf.update(obs[a].tobytes())
            i = infos[a]
            hp.update(np.array([*i["position"], i["heading"], i["collided"]], float).tobytes())
        if t == steps:
            break
        obs, rew, term, trunc, infos = env.step({a: acts[t, j] for j, a in enumerate(env.possible_agents)})
        for a in env.possible_agents:
            hp.update(bytes([term[a], trunc[a]]))
            hf.update(np.float64(rew[a]).tobytes())
    m = env.unwrapped.metrics()
    hp.update(repr((m["collisions"], m["wall_contacts"], m["path_lengths"], m["blocked_distance"])).encode())
    return hp.hexdigest()[:16], hf.hexdigest(), m


@pytest.mark.parametrize(("kw", "seed", "steps"), [
    (dict(area="kurabayashi1996", n_robots=5, max_cycles=5000, coverage_goal=1.0), 3, 800),
    (dict(area="office", n_robots=3, max_cycles=5000, coverage_goal=1.0, kinematics="unicycle"), 4, 500),
])
def test_with_everything_off_the_environment_is_bit_identical_to_before(kw, seed, steps):
    default = _physics_digest(kw, seed, steps)
    assert default[0] == _RECORDED[kw["area"]]
    off = dict(kw, failures={}, pauses={}, failed_body="removed", action_noise=0.0, position_noise=0.0)
    explicit = _physics_digest(off, seed, steps)
    assert explicit == default  # the whole episode, patch and rewards too
    assert default[2]["failures"] == {}


# --------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("kwargs", "exc", "words"),
    [
        ({"failures": [("robot_0", 1.0)]}, TypeError, "failures must be a dict"),
        ({"failures": {"robot_9": 1.0}}, ValueError, r"unknown agent.*robot_9"),
        ({"failures": {0: 1.0}}, ValueError, "unknown agent"),
        ({"failures": {"robot_0": -1.0}}, ValueError, r"failures\['robot_0'\].*>= 0"),
        ({"failures": {"robot_0": math.nan}}, ValueError, "finite"),
        ({"failures": {"robot_0": math.inf}}, ValueError, "finite"),
        ({"failures": {"robot_0": "10"}}, TypeError, "must be a number"),
        ({"failures": {"robot_0": True}}, TypeError, "must be a number"),
        ({"failures": {"robot_0": None}}, TypeError, "must be a number"),
        ({"pauses": (1.0, 2.0)}, TypeError, "pauses must be a dict"),
        ({"pauses": {"robot_5": (1.0, 2.0)}}, ValueError, "unknown agent"),
        ({"pauses": {"robot_0": 1.0}}, TypeError, r"\(time_s, duration_s\) pair"),
        ({"pauses": {"robot_0": (1.0,)}}, TypeError, r"\(time_s, duration_s\) pair"),
        ({"pauses": {"robot_0": [(1.0, 2.0), (3.0,)]}}, TypeError, r"\(time_s, duration_s\) pair"),
        ({"pauses": {"robot_0": (-1.0, 2.0)}}, ValueError, "time_s"),
        ({"pauses": {"robot_0": (1.0, 0.0)}}, ValueError, "duration_s"),
        ({"pauses": {"robot_0": (1.0, math.inf)}}, ValueError, "duration_s"),
        ({"pauses": {"robot_0": ("1", 2.0)}}, TypeError, "time_s"),
        ({"failed_body": "ghost"}, ValueError, "failed_body"),
        ({"failed_body": None}, ValueError, "failed_body"),
        ({"action_noise": -0.1}, ValueError, "action_noise"),
        ({"action_noise": math.nan}, ValueError, "action_noise"),
        ({"position_noise": "1"}, TypeError, "position_noise"),
        ({"position_noise": -2.0}, ValueError, "position_noise"),
    ],
)
def test_bad_fault_arguments(kwargs, exc, words):
    with pytest.raises(exc, match=words):
        sweep_env.parallel_env(n_robots=2, **kwargs)


@pytest.mark.parametrize(
    ("options", "exc", "words"),
    [
        ({"failures": "robot_0@20"}, TypeError, r'options\["failures"\] must be a dict'),
        ({"failures": {"robot_3": 1.0}}, ValueError, "unknown agent"),
        ({"failures": {"robot_0": -0.5}}, ValueError, ">= 0"),
        ({"failures": {"robot_0": math.nan}}, ValueError, "finite"),
        ({"pauses": {"robot_0": (1.0, -1.0)}}, ValueError, "duration_s"),
        ({"pauses": []}, TypeError, "must be a dict"),
    ],
)
def test_bad_fault_reset_options(options, exc, words):
    env = sweep_env.parallel_env(area="random", n_robots=2)
    env.reset(seed=0)
    area = env.unwrapped.area
    with pytest.raises(exc, match=words):
        env.reset(seed=1, options=options)
    assert env.unwrapped.area is area  # refused before any work: no new random area was drawn
    assert env.agents == []  # and the old episode is over, as after any failed reset
