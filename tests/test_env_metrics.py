"""Every metric on toy episodes with known answers; rewards; termination."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import box

import sweep_env
from areas import QUAD_SEGS, disc_area
from sweep_env.coverage import capsules
from sweep_env.metrics import METRIC_KEYS, EpisodeMetrics
from sweep_env.rewards import local_rewards, mix_team

R = 15.0
A_DISC = disc_area(R, 8)
EAST = np.array([1.0, 0.0], dtype=np.float32)
WEST = np.array([-1.0, 0.0], dtype=np.float32)


ROOM = box(0, 0, 300, 200)


def _env(n, area=ROOM, **kw):
    return sweep_env.parallel_env(n_robots=n, area=area, **kw)


def test_straight_drive_every_metric():
    env = _env(1)
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 100.0)}})
    for _ in range(10):
        *_, infos = env.step({"robot_0": EAST})
    m = env.unwrapped.metrics()
    assert list(m) == list(METRIC_KEYS)
    covered = 2 * R * 20.0 + A_DISC
    coverable = env.unwrapped.coverable.area
    assert m["covered_area"] == pytest.approx(covered, rel=1e-9)
    assert m["coverable_area"] == pytest.approx(coverable, rel=1e-12)
    assert m["coverage"] == pytest.approx(covered / coverable, rel=1e-9)
    assert m["overlap_area"] == 0.0
    assert m["overlap_ratio"] == pytest.approx(0.0, abs=1e-12)
    assert m["resweep_area"] == pytest.approx(0.0, abs=1e-6)
    assert m["collisions"] == 0 and m["wall_contacts"] == 0
    assert m["contact_time"] == 0.0 and m["blocked_distance"] == pytest.approx(0.0, abs=1e-9)
    assert m["path_lengths"] == [pytest.approx(20.0, rel=1e-9)]
    assert m["time"] == pytest.approx(1.0)
    assert m["completion_time"] is None
    assert m["repairs"] == {}  # nothing was mended on the way
    assert infos["robot_0"]["position"] == pytest.approx((70.0, 100.0))


def test_back_and_forth_resweeps_the_way_back():
    env = _env(1)
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 100.0)}})
    news = []
    for act in [EAST] * 10 + [WEST] * 10:
        *_, infos = env.step({"robot_0": act})
        news.append(infos["robot_0"]["new_area"])
    m = env.unwrapped.metrics()
    assert m["path_lengths"][0] == pytest.approx(40.0, rel=1e-9)
    assert m["covered_area"] == pytest.approx(2 * R * 20.0 + A_DISC, rel=1e-9)
    # 2*r*40 + A_disc - (2*r*20 + A_disc): the 20 units of the way back
    assert m["resweep_area"] == pytest.approx(2 * R * 20.0, rel=1e-6)
    assert news[0] == pytest.approx(2 * R * 2.0 + A_DISC, rel=1e-9)
    assert news[1] == pytest.approx(2 * R * 2.0, rel=1e-9)
    assert all(abs(x) < 1e-9 for x in news[10:])  # nothing new on the way back


def test_parallel_lanes_overlap_exactly_their_shared_strip():
    env = _env(2, overlap_weight=0.0, collision_weight=0.0)
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 80.0),
                                                   "robot_1": (50.0, 100.0)}})
    total = {"robot_0": 0.0, "robot_1": 0.0}
    for _ in range(20):
        _, rew, *_ = env.step({"robot_0": EAST, "robot_1": EAST})
        for a in rew:
            total[a] += rew[a]
    m = env.unwrapped.metrics()
    c0, c1 = capsules([[50, 80], [50, 100]], [[90, 80], [90, 100]], [0.0, 0.0], R)
    assert m["covered_area"] == pytest.approx(c0.union(c1).area, rel=1e-9)
    assert m["overlap_area"] == pytest.approx(c0.intersection(c1).area, rel=1e-9)
    assert m["overlap_ratio"] == pytest.approx(
        (c0.area + c1.area) / c0.union(c1).area - 1.0, rel=1e-9)
    assert m["resweep_area"] == pytest.approx(0.0, abs=1e-5)
    # without penalties the team's rewards add up to the coverage
    assert sum(total.values()) == pytest.approx(m["coverage"], rel=1e-9)
    assert m["repairs"] == {}


def test_overlap_penalty_and_team_ratio():
    env = _env(2, overlap_weight=1.0, collision_weight=0.0, team_ratio=1.0)
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 80.0),
                                                   "robot_1": (50.0, 100.0)}})
    _, rew, *_ = env.step({"robot_0": EAST, "robot_1": EAST})
    assert rew["robot_0"] == rew["robot_1"]
    c0, c1 = capsules([[50, 80], [50, 100]], [[52, 80], [52, 100]], [0.0, 0.0], R)
    cov = env.unwrapped.coverable.area
    local0 = c0.area / cov
    local1 = (c1.difference(c0).area - c1.intersection(c0).area) / cov
    assert rew["robot_0"] == pytest.approx((local0 + local1) / 2, rel=1e-9)


def test_collision_penalty_and_contact_metrics():
    env = _env(2, area=box(0, 0, 300, 100), collision_weight=0.5, overlap_weight=0.0)
    env.reset(seed=0, options={"start_positions": {"robot_0": (140.0, 50.0),
                                                   "robot_1": (160.0, 50.0)}})
    for _ in range(5):
        _, rew, _, _, infos = env.step({"robot_0": EAST, "robot_1": WEST})
        assert infos["robot_0"]["collided"] and infos["robot_1"]["collided"]
        new0 = infos["robot_0"]["new_area"]
        assert rew["robot_0"] == pytest.approx(new0 / env.unwrapped.coverable.area - 0.5,
                                               rel=1e-9, abs=1e-12)
    m = env.unwrapped.metrics()
    assert m["collisions"] == 1
    assert m["contact_time"] == pytest.approx(2 * 5 * 0.1)
    # they touch in the first step and then push: the later travel is blocked, except the
    # push-back out of the first touch's overlap (under 2 units each), which is travel too
    assert m["blocked_distance"] == pytest.approx(2 * 5 * 2.0 - sum(m["path_lengths"]), abs=1e-9)
    assert 2 * 4 * 2.0 - 2 * 2.0 < m["blocked_distance"] < 2 * 4 * 2.0
    gap = np.diff(env.unwrapped.positions[:, 0])[0]
    assert 2 * env.unwrapped.robot_radius - 2.0 < gap <= 2 * env.unwrapped.robot_radius  # pushed apart


def test_completion_time_and_termination():
    env = _env(1, area=box(0, 0, 200, 200), coverage_goal=0.1)
    env.reset(seed=0, options={"start_positions": {"robot_0": (30.0, 30.0)}})
    coverable = env.unwrapped.coverable.area
    step = 0
    while env.agents:
        _, _, term, trunc, infos = env.step({"robot_0": EAST})
        step += 1
    m = infos["robot_0"]["metrics"]
    assert term == {"robot_0": True} and trunc == {"robot_0": False}
    # the first step whose coverage reaches 0.1 of the coverable area
    need = math.ceil((0.1 * coverable - A_DISC) / (2 * R * 2.0))
    assert step == need
    assert m["completion_time"] == pytest.approx(need * 0.1)
    assert m["coverage"] >= 0.1 and m == env.unwrapped.metrics()
    assert m["repairs"] == {}


def test_truncation_carries_metrics():
    env = _env(2, max_cycles=3)
    env.reset(seed=0)
    for _ in range(3):
        _, _, term, trunc, infos = env.step({a: EAST for a in env.agents})
    assert all(trunc.values()) and not any(term.values())
    assert infos["robot_0"]["metrics"]["time"] == pytest.approx(0.3)
    assert infos["robot_0"]["metrics"] is infos["robot_1"]["metrics"]


def test_metrics_dataclass_validates():
    good = dict(coverage=0.5, covered_area=5.0, coverable_area=10.0, overlap_area=0.0,
                overlap_ratio=0.0, resweep_area=0.0, collisions=0, wall_contacts=0,
                contact_time=0.0, blocked_distance=0.0, path_lengths=[1.0], time=1.0,
                completion_time=None)
    assert EpisodeMetrics(**good).to_dict()["path_lengths"] == [1.0]
    assert EpisodeMetrics(**good).repairs == {}  # the default
    assert EpisodeMetrics(**good).failures == {}
    failed = EpisodeMetrics(**good, failures={"robot_1": 20})
    assert failed.to_dict()["failures"] == {"robot_1": 20.0} and failed.to_dict()["failures"] is not failed.failures
    mended = EpisodeMetrics(**good, repairs={"union_on_grid": 2, "dropped_hole": 1})
    assert list(mended.to_dict()["repairs"].items()) == [("dropped_hole", 1), ("union_on_grid", 2)]
    assert mended.to_dict()["repairs"] is not mended.repairs  # a copy
    for key, bad in [("coverage", 1.5), ("collisions", -1), ("covered_area", math.nan),
                     ("path_lengths", [-1.0]), ("completion_time", -2.0), ("repairs", {"x": 0}),
                     ("failures", {"robot_0": -1.0})]:
        with pytest.raises(ValueError, match=key):
            EpisodeMetrics(**dict(good, **{key: bad}))
    for key, bad in [("collisions", 1.5), ("time", "1"), ("repairs", [("x", 1)]), ("failures", [("robot_0", 1.0)])]:
        with pytest.raises(TypeError, match=key):
            EpisodeMetrics(**dict(good, **{key: bad}))


def test_metrics_repairs_are_the_coverage_trackers_and_copied(monkeypatch):
    env = _env(1)
    env.reset(seed=0)
    env.step({"robot_0": EAST})
    u = env.unwrapped
    assert u.metrics()["repairs"] == {}
    # whatever the tracker counts is reported, zero counters left out; the cached dict is not shared
    monkeypatch.setattr(type(u._cov), "repairs", property(lambda self: {"grid_union": 3, "make_valid": 0}))
    env.step({"robot_0": EAST})
    m = u.metrics()
    assert m["repairs"] == {"grid_union": 3}
    m["repairs"]["grid_union"] = 99
    assert u.metrics()["repairs"] == {"grid_union": 3}


def test_reward_functions():
    local = local_rewards(np.array([10.0, 0.0]), np.array([0.0, 4.0]), np.array([False, True]),
                          100.0, overlap_weight=0.5, collision_weight=0.01)
    assert np.allclose(local, [0.1, -0.03])
    assert np.allclose(mix_team(local, 0.0), local)
    assert np.allclose(mix_team(local, 1.0), [0.035, 0.035])
    # the team mean over the live robots only; the others keep their local reward
    three = np.array([0.3, 0.1, 0.8])
    live = np.array([True, True, False])
    assert np.allclose(mix_team(three, 0.5, live=live), [0.25, 0.15, 0.8])
    assert np.array_equal(mix_team(three, 0.5, live=np.ones(3, bool)), mix_team(three, 0.5))
    with pytest.raises(ValueError, match="no robot"):
        mix_team(three, 0.5, live=np.zeros(3, bool))


def test_blocked_robots_free_space_is_well_defined():
    env = _env(1, area=box(0, 0, 100, 100))
    u = env.unwrapped
    clearance = u.robot_radius + u._physics.wall_thickness
    assert u.body_free_space.area == pytest.approx((100 - 2 * clearance) ** 2, rel=1e-9)
    # the one definition of the coverable region, shared with the planners
    assert shapely.equals(u.coverable, box(0, 0, 100, 100).buffer(-R, quad_segs=QUAD_SEGS)
                          .buffer(R, quad_segs=QUAD_SEGS))
