"""Physics: substeps, robots stay inside the area at any speed, contact counting."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import box

import sweep_env
from sweep_env.physics import MAX_SUBSTEPS, PhysicsWorld, boundary_segments, substeps_for


def test_substeps_bound_the_travel_per_substep():
    assert substeps_for(20.0, 0.1, 9.0) == 1
    assert substeps_for(20.0, 0.1, 2.0) == 2  # 0.5*robot_radius = 1 < 2.5
    assert substeps_for(2000.0, 0.05, 9.0) == 40
    for speed, dt, rr in [(20.0, 0.1, 9.0), (333.0, 0.07, 3.0), (5.0, 1.0, 0.4)]:
        n = substeps_for(speed, dt, rr)
        assert speed * dt / n <= min(2.5, 0.5 * rr) + 1e-12
        assert n == 1 or speed * dt / (n - 1) > min(2.5, 0.5 * rr)
    # the documented cap, and how to lift it
    assert substeps_for(2500.0, 1.0, 9.0) == MAX_SUBSTEPS == 1000
    with pytest.raises(ValueError, match=r"needs 1001 physics substeps.*max_substeps=1000.*larger max_substeps"):
        substeps_for(2502.5, 1.0, 9.0)
    assert substeps_for(2502.5, 1.0, 9.0, max_substeps=1001) == 1001
    with pytest.raises(ValueError, match="max_substeps=5"):
        PhysicsWorld(box(0, 0, 100, 100), robot_radius=5.0, max_speed=100.0, dt=1.0, max_substeps=5)
    for args, words in [((0.0, 0.1, 9.0), "max_speed"), ((20.0, float("inf"), 9.0), "dt"),
                        ((20.0, 0.1, -1.0), "robot_radius")]:
        with pytest.raises(ValueError, match=words):
            substeps_for(*args)


def test_boundary_segments_cover_every_ring():
    area = sweep_env.SweepEnv(n_robots=1).area
    segs = boundary_segments(area)
    assert len(segs) == 4 + 3 + 4
    assert np.isclose(np.hypot(*(segs[:, 1] - segs[:, 0]).T).sum(), area.length)


def _drive_into(env, targets, steps):
    """Drive every robot at full speed at its target; return the smallest clearance seen."""
    u = env.unwrapped
    worst = np.inf
    for _ in range(steps):
        d = targets - u.positions
        if u.kinematics == "omni":
            act = d / np.linalg.norm(d, axis=1, keepdims=True)
        else:
            turn = np.mod(np.arctan2(d[:, 1], d[:, 0]) - u.headings + math.pi, 2 * math.pi) - math.pi
            act = np.stack([np.ones(len(d)), np.clip(3 * turn, -1, 1)], axis=1)
        env.step({a: act[i].astype(np.float32) for i, a in enumerate(env.possible_agents)})
        p = u.positions
        assert shapely.contains_xy(u.area, p[:, 0], p[:, 1]).all(), "a robot left the area"
        worst = min(worst, float(shapely.distance(u.area.boundary, shapely.points(p)).min()))
    return worst


# corners of the outer wall, the triangle's apex and a corner of the square obstacle
TARGETS = np.array([[0.0, 0.0], [200.0, 200.0], [80.0, 130.0], [121.0, 77.0], [0.0, 200.0]])


@pytest.mark.parametrize("kinematics", ["omni", "unicycle"])
@pytest.mark.parametrize(("max_speed", "dt"), [(20.0, 0.1), (2000.0, 0.05)])
def test_robots_never_leave_the_area(kinematics, max_speed, dt):
    env = sweep_env.parallel_env(n_robots=5, kinematics=kinematics, max_speed=max_speed, dt=dt,
                                 max_cycles=10_000)
    env.reset(seed=0)
    rr = env.unwrapped.robot_radius
    clearance = _drive_into(env, TARGETS, 120)
    # Only a first touch may overlap a wall, by less than one substep's travel.
    travel = max_speed * dt / env.unwrapped._physics.substeps
    assert clearance > rr - travel
    assert clearance > 0.5 * rr


def test_thin_wall_stops_a_fast_robot():
    # a 1-unit thick wall across most of the room: the robot must stay on its side
    area = box(0, 0, 200, 100).difference(box(99.5, 5, 100.5, 95))
    env = sweep_env.parallel_env(area=area, n_robots=1, max_speed=3000.0, dt=0.05,
                                 robot_radius=3.0, sweep_radius=5.0)
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 50.0)}})
    for _ in range(50):
        env.step({"robot_0": np.array([1.0, 0.0], dtype=np.float32)})
        assert env.unwrapped.positions[0, 0] < 99.5


def _head_on(kinematics, steps):
    env = sweep_env.parallel_env(n_robots=2, area=box(0, 0, 300, 100), kinematics=kinematics)
    env.reset(seed=0, options={
        "start_positions": {"robot_0": (100.0, 50.0), "robot_1": (200.0, 50.0)},
        "start_headings": {"robot_0": 0.0, "robot_1": math.pi},
    })
    back = -1.0 if kinematics == "omni" else 1.0
    act = {"robot_0": np.array([1.0, 0.0], dtype=np.float32),
           "robot_1": np.array([back, 0.0], dtype=np.float32)}
    collided = []
    for _ in range(steps):
        *_, infos = env.step(act)
        collided.append(infos["robot_0"]["collided"])
    return env, collided


@pytest.mark.parametrize("kinematics", ["omni", "unicycle"])
def test_head_on_meeting_counts_one_collision(kinematics):
    env, collided = _head_on(kinematics, 60)
    m = env.unwrapped.metrics()
    assert m["collisions"] == 1
    assert m["wall_contacts"] == 0
    # they meet after (100 - 2*9) / (2*2) = 20.5 steps and then push for the rest
    assert collided.index(True) == 20
    assert all(collided[20:])
    p = env.unwrapped.positions
    gap = p[1, 0] - p[0, 0]
    assert 2 * env.unwrapped.robot_radius - 0.1 <= gap <= 2 * env.unwrapped.robot_radius
    # each is in contact from the step it touches to the end: 40 steps of 0.1 s
    assert m["contact_time"] == pytest.approx(2 * 40 * 0.1, abs=0.2 + 1e-9)


def test_second_meeting_counts_again():
    env = sweep_env.parallel_env(n_robots=2, area=box(0, 0, 300, 100))
    env.reset(seed=0, options={"start_positions": {"robot_0": (130.0, 50.0),
                                                   "robot_1": (170.0, 50.0)}})
    toward = {"robot_0": np.array([1.0, 0.0], np.float32), "robot_1": np.array([-1.0, 0.0], np.float32)}
    apart = {"robot_0": np.array([-1.0, 0.0], np.float32), "robot_1": np.array([1.0, 0.0], np.float32)}
    for plan in (toward, apart, toward):
        for _ in range(15):
            env.step(plan)
    assert env.unwrapped.metrics()["collisions"] == 2


def test_wall_contact_blocked_distance_and_contact_time():
    env = sweep_env.parallel_env(n_robots=1, area=box(0, 0, 100, 100))
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 50.0)}})
    for _ in range(40):  # 80 units commanded towards the wall at x = 100
        env.step({"robot_0": np.array([1.0, 0.0], dtype=np.float32)})
    u = env.unwrapped
    m = u.metrics()
    x = u.positions[0, 0]
    stop = 100.0 - u.robot_radius - u._physics.wall_thickness
    slop = u._physics.space.collision_slop  # pymunk lets contacts overlap this much
    assert stop - 0.1 <= x <= stop + slop + 1e-3  # correction converges to the slop
    assert m["wall_contacts"] == 1 and m["collisions"] == 0
    # the first touch overlaps by < one step (2 units), then pymunk pushes the robot back
    path = m["path_lengths"][0]
    assert x - 50.0 <= path <= x - 50.0 + 2 * 2.0
    # no step achieves more than its commanded 2 units, so blocked = commanded - driven
    assert m["blocked_distance"] == pytest.approx(80.0 - path, abs=1e-9)
    # free until step ceil((stop - 50) / 2) = 21, touching from then on
    assert m["contact_time"] == pytest.approx((40 - 20) * 0.1, abs=0.1 + 1e-9)


def test_sliding_along_a_wall_keeps_the_tangential_motion():
    env = sweep_env.parallel_env(n_robots=1, area=box(0, 0, 200, 100))
    env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 80.0)}})
    for _ in range(30):
        env.step({"robot_0": np.array([0.6, 0.8], dtype=np.float32)})
    p = env.unwrapped.positions[0]
    assert p[1] < 100.0 - env.unwrapped.robot_radius + 0.2
    assert p[0] == pytest.approx(50.0 + 30 * 2.0 * 0.6, abs=0.5)


def test_unicycle_turns_in_place_and_drives_along_the_heading():
    env = sweep_env.parallel_env(n_robots=1, kinematics="unicycle", area=box(0, 0, 200, 200))
    env.reset(seed=0, options={"start_positions": {"robot_0": (100.0, 100.0)},
                               "start_headings": {"robot_0": 0.0}})
    *_, infos = env.step({"robot_0": np.array([0.0, 0.5], dtype=np.float32)})
    assert infos["robot_0"]["position"] == (100.0, 100.0)
    assert infos["robot_0"]["heading"] == pytest.approx(0.5 * math.pi * 0.1)
    covered = env.unwrapped.metrics()["covered_area"]
    *_, infos = env.step({"robot_0": np.array([0.0, -1.0], dtype=np.float32)})
    assert env.unwrapped.metrics()["covered_area"] == covered  # turning sweeps nothing new
    assert infos["robot_0"]["heading"] == pytest.approx(-0.5 * math.pi * 0.1)
    *_, infos = env.step({"robot_0": np.array([1.0, 0.0], dtype=np.float32)})
    h = -0.05 * math.pi
    x, y = infos["robot_0"]["position"]
    assert (x - 100.0, y - 100.0) == pytest.approx((2.0 * math.cos(h), 2.0 * math.sin(h)))


def test_physics_world_direct_use():
    world = PhysicsWorld(box(0, 0, 100, 100), robot_radius=5.0, max_speed=10.0, dt=0.1)
    world.place(np.array([[50.0, 50.0], [20.0, 20.0]]), np.zeros(2))
    world.step_omni(np.array([[10.0, 0.0], [0.0, -10.0]]))
    assert np.allclose(world.positions, [[51.0, 50.0], [20.0, 19.0]])
    world.place(np.array([[10.0, 10.0]]), np.zeros(1))  # re-placing resets the counters
    assert world.n == 1 and world.pair_collisions == 0 and len(world.space.bodies) == 1


@pytest.mark.parametrize("obstacle", [True, False])
@pytest.mark.filterwarnings("error::pytest.PytestUnraisableExceptionWarning")  # no callback may raise
def test_a_retired_robot_leaves_the_dynamics(obstacle):
    world = PhysicsWorld(box(0, 0, 100, 100), robot_radius=5.0, max_speed=10.0, dt=0.1)
    world.place(np.array([[50.0, 50.0], [20.0, 50.0]]), np.zeros(2))
    world.retire(0, obstacle=obstacle)
    assert world.active.tolist() == [False, True]
    assert len(world.space.bodies) == 1 and len(world.space.shapes) == 4 + 1 + obstacle  # walls, robot, wreck
    for _ in range(60):  # robot 1 drives east into (or through) robot 0's place; robot 0's command is ignored
        world.step_omni(np.array([[10.0, 0.0], [10.0, 0.0]]))
    assert world.positions[0].tolist() == [50.0, 50.0]
    if obstacle:
        assert world.positions[1, 0] == pytest.approx(40.0, abs=0.2)  # discs touch
        assert world.wall_contacts.tolist() == [0, 1] and world.pair_collisions == 0
    else:
        assert world.positions[1, 0] == pytest.approx(80.0, rel=1e-9)
        assert world.wall_contacts.tolist() == [0, 0]
    with pytest.raises(ValueError, match="already retired"):
        world.retire(0, obstacle=obstacle)
    world.place(np.array([[10.0, 10.0], [30.0, 30.0]]), np.zeros(2))  # a new episode clears the wreck
    assert world.active.tolist() == [True, True] and len(world.space.shapes) == 4 + 2
