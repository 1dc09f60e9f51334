"""Re-planning a team of different sweep radii (planners.replan_mixed, reached through planners.replan)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box
from shapely.ops import substring

from areas import builtin_map, coverable_region, free_space
from baselines.harness import RunSpec, run_episode
from planners import plan_sweep, replan
from planners.replan_mixed import _parked_meetings, replan_mixed

ROOM = Polygon(box(0, 0, 240, 140).exterior.coords, [box(100, 50, 140, 90).exterior.coords])


@pytest.fixture(scope="module")
def room():
    return plan_sweep(ROOM, 3, None, radii=[15.0, 15.0, 10.0], speeds=[1.0, 1.0, 0.5])


@pytest.fixture(scope="module")
def hall():
    return plan_sweep(builtin_map("kurabayashi1996"), 5, None, radii=[15.0, 15.0, 20.0, 20.0, 25.0])


def _at(plan, progress):
    return [p.interpolate(d).coords[0] if not p.is_empty else (0.0, 0.0)
            for p, d in zip(plan.paths, progress, strict=True)]


def _ground(lines_radii):
    return shapely.union_all([ln.buffer(r) for ln, r in lines_radii if not ln.is_empty])


def _check(plan, new, progress, alive, positions):
    """Coverage of what the failed robots left, paths inside each survivor's free space, each survivor's
    path beginning with the rest of its own, and a sane makespan."""
    k = plan.n_robots
    failed = [i for i in range(k) if i not in alive]
    done = [substring(p, 0, d) if d > 0 else p.interpolate(0) for p, d in zip(plan.paths, progress, strict=True)]
    left = shapely.difference(_ground([(plan.paths[i], plan.radii[i]) for i in failed]),
                              _ground([(done[i], plan.radii[i]) for i in range(k)]))
    left = shapely.intersection(left, coverable_region(plan.area, min(plan.radii[j] for j in alive)))
    swept = _ground([(p, new.radii[i]) for i, p in enumerate(new.paths)])
    assert left.area > 0
    assert shapely.intersection(left, swept).area >= 0.999 * left.area
    assert new.radii == plan.radii and new.speeds == plan.speeds
    for i in failed:
        assert new.paths[i].is_empty
    rest_times, speeds = [], plan.speeds or [1.0] * k
    for j in alive:
        path = new.paths[j]
        assert free_space(plan.area, plan.radii[j]).buffer(1e-6).contains(path)
        old = plan.paths[j]
        rest = substring(old, progress[j], old.length)
        if rest.length > 0:
            assert shapely.Point(path.coords[0]).distance(shapely.Point(positions[j])) < 1e-9
            assert substring(path, 0, rest.length).hausdorff_distance(rest) < 1e-6
        rest_times.append(rest.length / speeds[j])
    # no sooner than the longest rest, and no later than that plus all the failed robots' rests at the
    # slowest narrowest survivor's pace and two drives across the area
    failed_rest = sum(plan.paths[i].length - progress[i] for i in failed)
    pace = min(speeds[j] * plan.radii[j] for j in alive) / max(plan.radii[i] for i in failed)
    x0, y0, x1, y1 = plan.area.bounds
    assert max(new.times) >= max(rest_times) - 1e-6
    assert max(new.times) <= max(rest_times) + failed_rest / pace + 2 * np.hypot(x1 - x0, y1 - y0) / min(speeds)


@pytest.mark.parametrize("failed", [0, 1, 2])
def test_room_one_failure(room, failed):
    progress = [0.3 * p.length for p in room.paths]
    alive = [i for i in range(3) if i != failed]
    at = _at(room, progress)
    new = replan(room, progress, alive, at)
    _check(room, new, progress, alive, at)
    d = new.diagnostics["replan"]
    assert d["alive"] == alive and d["left_coverage"] >= 0.999 and d["unreached_area"] < 1e-6
    # kept apart: no survivor parked in another's way
    assert _parked_meetings(new, room.diagnostics["conflicts"]["robot_radius"], alive) == 0


def test_replan_dispatches_and_a_replan_replans(room):
    progress = [0.2 * p.length for p in room.paths]
    at = _at(room, progress)
    new = replan(room, progress, [0, 2], at)
    same = replan_mixed(room, progress, [0, 2], at)
    assert [p.equals_exact(q, 0.0) for p, q in zip(new.paths, same.paths, strict=True)] == [True] * 3
    again_progress = [0.5 * p.length for p in new.paths]
    again = replan(new, again_progress, [2], _at(new, again_progress))
    assert again.paths[0].is_empty and again.paths[1].is_empty and not again.paths[2].is_empty
    assert again.diagnostics["replan"]["left_coverage"] >= 0.999


def test_no_failure_keeps_every_rest(room):
    progress = [0.4 * p.length for p in room.paths]
    new = replan(room, progress, [0, 1, 2], _at(room, progress))
    assert new.diagnostics["replan"]["left_area"] == 0.0
    for old, path, d in zip(room.paths, new.paths, progress, strict=True):
        assert path.hausdorff_distance(substring(old, d, old.length)) < 1e-6


@pytest.mark.parametrize("args, error, message", [
    (dict(alive=[]), ValueError, "alive is empty"),
    (dict(alive=[0, 5]), ValueError, "unknown robots \\[5\\]"),
    (dict(alive=[0, "1"]), TypeError, "robot indices"),
    (dict(progress=[0.0, -1.0, 0.0]), ValueError, "progress out of range"),
    (dict(progress=[0.0, 0.0]), ValueError, "one arc length per robot"),
    (dict(positions=[(0.0, 0.0)]), ValueError, "positions"),
    (dict(positions=[(-50.0, -50.0)] * 3), ValueError, "outside the work area"),
    (dict(late=[0.0, -1.0, 0.0]), ValueError, "late"),
])
def test_bad_input(room, args, error, message):
    kw = dict(progress=[0.0] * 3, alive=[0, 1], positions=[p.coords[0] for p in room.paths])
    kw.update(args)
    with pytest.raises(error, match=message):
        replan(room, kw["progress"], kw["alive"], kw["positions"], late=kw.get("late"))
    with pytest.raises(TypeError, match="planners.Plan"):
        replan_mixed("plan", [0.0], [0], [(0.0, 0.0)])


def test_hall_wide_robot_fails(hall):
    """kurabayashi1996, radii 15 15 20 20 25: a robot of 20 fails at a quarter of its path; the survivors of
    15, 20 and 25 share its ground, each at its own radius."""
    progress = [0.25 * p.length for p in hall.paths]
    alive = [0, 1, 3, 4]
    at = _at(hall, progress)
    new = replan(hall, progress, alive, at)
    _check(hall, new, progress, alive, at)
    # the team of four takes less than twice the longest rest (the failed robot's rest is a fifth of the work)
    rests = [(p.length - d) for p, d in zip(hall.paths, progress, strict=True)]
    assert max(new.times) <= 2.0 * max(rests[j] for j in alive)


def test_mixed_team_replans_in_the_environment():
    """The planned team of radii 15 15 10 on cross loses robot 1 after 3 s and still reaches 99 %."""
    rec = run_episode(RunSpec("planned", "cross", 3, 10.0, radii=(15.0, 15.0, 10.0), seed=0, max_time=120.0,
                              failures=((1, 3.0),)))
    assert rec["status"] == "ok" and rec["replans"] == 1 and rec["failed"] == {"robot_1": 3.0}
    assert rec["coverage"] >= 0.99 and rec["completion_time"] is not None


TWO_ROOMS = shapely.union_all([box(0, 0, 100, 100), box(100, 37.5, 160, 62.5), box(160, 0, 260, 100)])


def test_survivor_apart_from_its_class_keeps_its_rest():
    """Two rooms joined by a corridor a disc of 15 does not fit: robot 1 (15) still stands in the right room
    when robot 2 fails, apart from its class (robot 0, left room); it keeps driving its own rest."""
    from planners.mixed import plan_mixed

    plan = plan_mixed(TWO_ROOMS, [15.0, 15.0, 10.0], iterations=1, layouts=["end"],
                      starts=[(50.0, 50.0), (210.0, 50.0), (130.0, 50.0)])
    progress = [f * p.length for f, p in zip([0.3, 0.02, 0.3], plan.paths, strict=True)]
    at = _at(plan, progress)
    new = replan(plan, progress, [0, 1], at)
    assert new.diagnostics["repairs"].get("replan.part_apart") == 1
    assert new.diagnostics["replan"]["classes"] == [{"radius": 15.0, "robots": [0]}]
    for j in (0, 1):
        old = plan.paths[j]
        rest = substring(old, progress[j], old.length)
        path = new.paths[j]
        assert shapely.Point(path.coords[0]).distance(shapely.Point(at[j])) < 1e-9
        assert substring(path, 0, rest.length).hausdorff_distance(rest) < 1e-6
    assert abs(new.sweep_lengths[1] + new.deadhead_lengths[1] - (plan.paths[1].length - progress[1])) < 1e-6
    # left coverage is honest: the survivors' new paths sweep what the failed robot left
    assert new.diagnostics["replan"]["left_coverage"] >= 0.999
    assert new.paths[2].is_empty


def test_obstacle_on_a_rest_is_cut_and_counted(room):
    """Robot 1 fails; a disc of 8 stands on survivor 0's rest (60 % along its path): no new path meets it,
    the stretch given up is counted, and what the failed robot left is still swept."""
    progress = [0.3 * p.length for p in room.paths]
    at = _at(room, progress)
    o = room.paths[0].interpolate(0.6 * room.paths[0].length)
    new = replan(room, progress, [0, 2], at, obstacles=[(o.x, o.y, 8.0)])
    disc = shapely.Point(o.x, o.y).buffer(8.0)
    assert room.paths[0].intersection(disc).length > 1.0  # the old rest ran through it
    for j in (0, 2):
        assert new.paths[j].intersection(disc).length <= 1e-9
    assert new.diagnostics["repairs"].get("obstacle_cut", 0) >= 1
    assert new.diagnostics["replan"]["left_coverage"] >= 0.99


def test_obstacles_covering_a_radius_free_space_are_counted(room):
    """One disc over the whole room: every radius plans without it, counted once per radius class."""
    progress = [0.3 * p.length for p in room.paths]
    at = _at(room, progress)
    new = replan(room, progress, [0, 2], at, obstacles=[(120.0, 70.0, 400.0)])
    assert new.diagnostics["repairs"].get("replan.obstacles_ignored") == 2
    plain = replan(room, progress, [0, 2], at)
    assert [p.equals_exact(q, 1e-9) for p, q in zip(new.paths, plain.paths, strict=True)] == [True] * 3
