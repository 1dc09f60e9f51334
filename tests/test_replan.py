"""planners.replan: the work left after failures, re-split among the survivors.

Covers the work that was left (against the coverable area), optimal within its families on small tours
(brute force: contiguous pieces, any survivor for any piece, each driven from its nearer end), paths inside
the free space (approaches inside the body's free space), nothing done and everyone alive gives the original
work, re-plans of re-plans and of plans read back from JSON, bad input.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, box
from shapely.ops import substring

import planners.replanning as replanning
from areas import builtin_map, coverable_region, free_space
from planners import Plan, plan_sweep, replan
from planners.conflicts import _delayed
from planners.replanning import left_stretches, leftover_tour
from planners.schedule import RobotSchedule
from planners.visibility import FreeSpaceRouter

R = 15.0
QS = 16


@pytest.fixture(scope="module")
def plans():
    return {name: plan_sweep(builtin_map(name), 5, R) for name in ("kurabayashi1996", "office")}


def _at(plan: Plan, progress, stopped=None):
    """Where each robot stands: at its progress along its path (``stopped[i]`` for an empty path)."""
    return [p.interpolate(d).coords[0] if not p.is_empty else stopped[i]
            for i, (p, d) in enumerate(zip(plan.paths, progress, strict=True))]


def _progress(plan: Plan, fraction: float):
    t = fraction * plan.makespan  # the length cost: arc length = cost
    return [min(t, p.length) for p in plan.paths]


def _sweeping_runs(plan: Plan):
    """The sweeping segments of the plan's tours, as LineStrings (their flags say what sweeps)."""
    out = []
    for t in plan.tours:
        edges = np.flatnonzero(np.diff(np.concatenate([[0], t.sweeping.astype(int), [0]])))
        out += [LineString(t.coords[a:b + 1]) for a, b in zip(edges[::2], edges[1::2], strict=True)]
    return out


def _discs(lines):
    return shapely.union_all([ln.buffer(R, quad_segs=QS) for ln in lines if ln.length > 0])


def _missed(plan: Plan, new: Plan, area, driven):
    """(area of what was unswept after ``driven`` that ``new`` leaves unswept, beyond what ``plan`` itself
    never sweeps (the slivers its coverage target leaves), the area that was unswept)."""
    coverable = coverable_region(area, R)
    unswept = coverable.difference(_discs(driven))
    never = coverable.difference(_discs(_sweeping_runs(plan)))
    return unswept.difference(_discs(_sweeping_runs(new))).difference(never).area, unswept.area


def _check_inside(new: Plan, area, clearance=0.0):
    free = free_space(area, R).buffer(1e-6 * 300)
    body = (area if clearance <= 0 else free_space(area, clearance)).buffer(1e-6 * 300)
    for i, p in enumerate(new.paths):
        if p.is_empty:
            continue
        c = np.asarray(p.coords)
        inside = shapely.covers(free, shapely.points(c))
        j = int(np.argmax(inside))  # the way in from where the robot stands, then the free space
        assert body.covers(LineString(c[: j + 1])) if j > 0 else True, i
        assert free.covers(LineString(c[j:])) if len(c) - j >= 2 else True, i


@pytest.mark.parametrize("name", ["kurabayashi1996", "office"])
@pytest.mark.parametrize("failed", [[2], [1, 3]])
def test_replan_covers_the_work_left(plans, name, failed):
    plan, area = plans[name], builtin_map(name)
    progress = _progress(plan, 0.25)
    alive = [i for i in range(5) if i not in failed]
    new = replan(plan, progress, alive, _at(plan, progress))
    assert new.diagnostics["repairs"] == {}
    assert new.diagnostics["replan"]["alive"] == alive
    assert new.diagnostics["replan"]["unreached_work"] == 0.0
    for i in failed:
        assert new.paths[i].is_empty and new.costs[i] == 0.0
    driven = [substring(p, 0, d) for p, d in zip(plan.paths, progress, strict=True) if d > 0]
    missed, unswept = _missed(plan, new, area, driven)  # against what was left at the failures
    assert missed <= 1e-3 * unswept, missed / unswept
    # the work left is the sweeping length left (each metre driven did at most one metre of it)
    total = sum(plan.sweep_lengths)
    assert total - sum(progress) - 1e-6 * total <= new.diagnostics["replan"]["left_work"] < total
    assert sum(new.sweep_lengths) == pytest.approx(new.diagnostics["replan"]["left_work"], rel=1e-9)
    _check_inside(new, area)
    # the costs say what the paths are
    for p, l1, l2 in zip(new.paths, new.sweep_lengths, new.deadhead_lengths, strict=True):
        assert l1 + l2 == pytest.approx(p.length, rel=1e-9, abs=1e-9)


def test_nothing_done_everyone_alive_is_the_original_work(plans):
    for plan in plans.values():
        new = replan(plan, [0.0] * 5, range(5), [p.coords[0] for p in plan.paths])
        assert sum(new.sweep_lengths) == pytest.approx(sum(plan.sweep_lengths), rel=1e-9)
        assert new.makespan <= plan.makespan * (1 + 1e-9)
        for a, b in zip(plan.paths, new.paths, strict=True):  # each robot keeps its own piece
            assert np.allclose(np.asarray(a.coords), np.asarray(b.coords), atol=1e-9)
        assert new.diagnostics["repairs"] == {}


def test_survivor_pushed_off_its_path_near_a_wall(plans):
    """A survivor standing closer than r to a wall first drives into the free space (inside the area at its
    body's clearance), and its cost counts it."""
    plan, area = plans["kurabayashi1996"], builtin_map("kurabayashi1996")
    progress = _progress(plan, 0.25)
    at = _at(plan, progress)
    at[0] = (4.0, 100.0)  # 4 from the left wall
    new = replan(plan, progress, [0, 1, 3, 4], at)
    assert new.paths[0].coords[0] == (4.0, 100.0)
    _check_inside(new, area)
    assert new.deadhead_lengths[0] >= free_space(area, R).distance(Point(4, 100)) - 1e-9
    driven = [substring(p, 0, d) for p, d in zip(plan.paths, progress, strict=True) if d > 0]
    missed, unswept = _missed(plan, new, area, driven)
    assert missed <= 1e-3 * unswept, missed / unswept


def test_replan_of_a_replan_and_of_a_plan_read_back(plans):
    plan, area = plans["office"], builtin_map("office")
    progress = _progress(plan, 0.25)
    first = replan(plan, progress, [0, 1, 3, 4], _at(plan, progress))
    again = Plan.from_json(plan.to_json())
    assert again.router is None and again.area.equals(plan.area)
    same = replan(again, progress, [0, 1, 3, 4], _at(plan, progress))
    assert same.makespan == pytest.approx(first.makespan, rel=1e-6)
    # a second failure later on: the re-plan's own tours are re-planned
    p2 = [min(0.3 * first.makespan, p.length) for p in first.paths]
    second = replan(first, p2, [0, 3, 4], _at(first, p2, stopped=_at(plan, progress)))
    assert second.paths[1].is_empty and second.paths[2].is_empty
    driven = ([substring(p, 0, d) for p, d in zip(plan.paths, progress, strict=True) if d > 0]
              + [substring(p, 0, d) for p, d in zip(first.paths, p2, strict=True) if d > 0])
    missed, unswept = _missed(plan, second, area, driven)
    assert missed <= 1e-3 * unswept, missed / unswept
    _check_inside(second, area)


def test_a_late_robot_gets_less_of_the_work(plans):
    """Nobody failed, robot 2 is held up: it is counted as starting 0.3 x the makespan later, so its stretch is
    shared; the new paths still cover all the work left, and the makespan counted from now (its delay
    included) is better than the plan that does not know of the delay."""
    plan, area = plans["kurabayashi1996"], builtin_map("kurabayashi1996")
    progress = _progress(plan, 0.25)
    at = _at(plan, progress)
    late = np.zeros(5)
    late[2] = 0.3 * plan.makespan
    blind = replan(plan, progress, range(5), at)
    new = replan(plan, progress, range(5), at, late=late)
    assert new.costs[2] < blind.costs[2] - 0.05 * plan.makespan
    assert max(late + new.costs) < max(late + blind.costs)
    driven = [substring(p, 0, d) for p, d in zip(plan.paths, progress, strict=True) if d > 0]
    missed, unswept = _missed(plan, new, area, driven)
    assert missed <= 1e-3 * unswept, missed / unswept
    _check_inside(new, area)
    assert replan(plan, progress, range(5), at, late=np.zeros(5)).makespan == pytest.approx(blind.makespan)


def test_a_late_survivor_on_office_replans(plans):
    """replan_speed.py's scenario on office (robot 3 failed at 25 % of the planned time) with the first
    survivor 5 later: one of its schedules tried has two waits an ulp of arc apart, a leg of 1e-13 s that
    starting 5 later rounds away; it raised "RobotSchedule.times must be strictly increasing"."""
    plan = plans["office"]
    progress = _progress(plan, 0.25)
    alive = [0, 1, 2, 4]
    late = np.zeros(5)
    late[alive[0]] = 5.0
    new = replan(plan, progress, alive, _at(plan, progress), late=late)
    assert new.n_robots == 5 and new.paths[3].is_empty
    info = new.diagnostics["conflicts"]
    assert info["late"] == late.tolist() and info["left"] <= info["before"]  # as without the delay: 1 and 1


def test_delayed_keeps_a_leg_the_shift_rounds_away():
    """The breakpoints of that schedule: 1022.6765302391567 and ...568 s are one time once 5 is added."""
    s = RobotSchedule([0.0, 1004.1150119891653, 1022.6765302391567, 1022.6765302391568, 1060.0895904617971],
                      [0.0, 219.3701545530003, 219.3701545530003, 219.37015455300036, 219.37015455300036],
                      [(0.0, 0.0), (87.78964214879755, 123.65370738970164), (87.78964214879755, 123.65370738970164),
                       (87.78964214879751, 123.65370738970168), (87.78964214879751, 123.65370738970168)])
    d = _delayed(s, 5.0)
    assert d.times.tolist() == [0.0, 5.0, 1009.1150119891653, 1027.6765302391568, 1065.0895904617971]
    assert d.arcs.tolist() == [0.0, 0.0, 219.3701545530003, 219.3701545530003, 219.37015455300036]
    assert np.array_equal(d.points, s.points[[0, 0, 1, 2, 4]])
    assert _delayed(s, 0.0) is s


@st.composite
def _schedules(draw):
    """A schedule of a random path with random waits, some of them an ulp of arc off a vertex or another
    wait (the legs a shift rounds away), and a random delay."""
    n = draw(st.integers(2, 6))
    coords = draw(st.lists(st.tuples(st.floats(0, 1000), st.floats(0, 1000)), min_size=n, max_size=n))
    route = LineString(coords)
    speed = draw(st.floats(0.05, 20))
    arcs = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(np.asarray(coords), axis=0).T))])
    waits = []
    for _ in range(draw(st.integers(0, 5))):
        arc = draw(st.one_of(st.floats(0, float(arcs[-1])), st.sampled_from(arcs.tolist()),
                             st.sampled_from([a for a, _ in waits] or [0.0])))
        arc = float(np.nextafter(arc, np.inf) if draw(st.booleans()) else arc)
        waits.append((arc, draw(st.floats(1e-6, 500))))
    late = draw(st.floats(1e-6, 1e5))
    return RobotSchedule.drive(route, speed, waits=waits), late


@settings(max_examples=300, deadline=None)
@given(_schedules())
def test_delayed_stands_at_its_start_then_drives_the_same(case):
    s, late = case
    d = _delayed(s, late)  # RobotSchedule checks its times strictly increasing
    assert d.times[0] == 0.0 and d.times[1] == late and d.end_time == s.end_time + late
    assert (np.diff(d.arcs) >= 0).all()
    before = np.linspace(0.0, late, 7)
    assert (d.position_at(before) == s.points[0]).all() and (d.arc_at(before) == 0.0).all()
    # every breakpoint after the start is one of s's, shifted (those the shift merged are dropped)
    j = np.searchsorted(s.times + late, d.times[1:])
    assert np.array_equal(d.times[1:], (s.times + late)[j])
    assert np.array_equal(d.points[1:], s.points[j]) and np.array_equal(d.arcs[1:], s.arcs[j])
    t = np.linspace(0.0, s.end_time * 1.1, 41)
    tol = 1e-9 * (1 + late + s.end_time) * (1 + float(np.abs(np.diff(s.arcs)).max(initial=0.0)))
    assert np.allclose(d.position_at(t + late), s.position_at(t), rtol=0, atol=tol)


def test_waits_that_free_no_conflict_are_dropped():
    """kurabayashi1996 with the bodies kept apart, robot 0 failed at 25 %: one survivor's path ends on
    another's, which no wait frees; the waits found for it only made the re-plan later, so it has none
    (said in its conflicts diagnostics), and its makespan is the cut's."""
    from planners.conflicts import resolve_conflicts

    plan = plan_sweep(builtin_map("kurabayashi1996"), 5, R, robot_radius=10.0)
    progress = _progress(plan, 0.25)
    new = replan(plan, progress, [1, 2, 3, 4], _at(plan, progress))
    info = new.diagnostics["conflicts"]
    assert new.waits == () and info["waits"] == 0 and info["left"] == info["before"] >= 1
    assert info["dropped_wait_time"] > 0
    again = resolve_conflicts(new, 10.0, robots=[1, 2, 3, 4])
    assert again.waits and again.diagnostics["conflicts"]["left"] == info["left"]  # the waits free nothing
    assert new.makespan < again.makespan
    # a re-plan whose waits do free its conflicts keeps them
    kept = replan(plan, progress, [0, 1, 3, 4], _at(plan, progress))
    assert kept.waits and "dropped_wait_time" not in kept.diagnostics["conflicts"]
    assert kept.diagnostics["conflicts"]["left"] < kept.diagnostics["conflicts"]["before"]


def test_a_mixed_speed_team_keeps_its_speeds():
    """A team of two fast and two slow robots (plan_sweep(speeds=)): the re-plan keeps the speeds, cuts the
    work at each survivor's own speed (its planned time in seconds-like units beats the speed-blind cut's at
    the same speeds), covers the work left, and its speed-1 survivor gets more sweeping than either slow one."""
    import dataclasses

    area = builtin_map("kurabayashi1996")
    speeds = [1.0, 1.0, 0.5, 0.5]
    plan = plan_sweep(area, 4, R, speeds=speeds)
    t = 0.25 * max(plan.times)
    progress = [min(t * v, p.length) for v, p in zip(speeds, plan.paths, strict=True)]
    at = _at(plan, progress)
    new = replan(plan, progress, [0, 2, 3], at)
    assert new.speeds == speeds
    blind = dataclasses.replace(replan(dataclasses.replace(plan, speeds=None), progress, [0, 2, 3], at),
                                speeds=speeds)
    assert max(new.times) < 0.9 * max(blind.times)
    assert new.sweep_lengths[0] > max(new.sweep_lengths[2], new.sweep_lengths[3])
    driven = [substring(p, 0, d) for p, d in zip(plan.paths, progress, strict=True) if d > 0]
    missed, unswept = _missed(plan, new, area, driven)
    assert missed <= 1e-3 * unswept, missed / unswept
    _check_inside(new, area)
    again = replan(new, [0.0] * 4, [0, 2], _at(new, [0.0] * 4, at))  # a re-plan of the re-plan keeps them too
    assert again.speeds == speeds and again.paths[3].is_empty


def test_failed_body_as_an_obstacle(plans):
    """Robot 2 failed where it stands, its body a disc the survivors' centres keep out of: the new paths go
    round it, the work through it is given up and counted, the rest of the work left is covered."""
    plan, area = plans["kurabayashi1996"], builtin_map("kurabayashi1996")
    progress = _progress(plan, 0.25)
    at = _at(plan, progress)
    disc = (*at[2], 18.9)
    new = replan(plan, progress, [0, 1, 3, 4], at, obstacles=[disc])
    blind = replan(plan, progress, [0, 1, 3, 4], at)
    centre = Point(at[2])
    assert min(blind.paths[i].distance(centre) for i in (0, 1, 3, 4)) < 18.9  # the blind plan runs through it
    for i in (0, 1, 3, 4):
        assert new.paths[i].distance(centre) >= 18.9 * (1 - 1e-9), i
    diag = new.diagnostics
    assert diag["repairs"] == {"obstacle_cut": 1} and diag["replan"]["unreached_work"] == 0.0
    given_up = blind.diagnostics["replan"]["left_work"] - diag["replan"]["left_work"]
    assert diag["replan"]["blocked_work"] == pytest.approx(given_up, rel=1e-9) and 0 < given_up <= 2 * 18.9 * 1.01
    assert sum(new.sweep_lengths) == pytest.approx(diag["replan"]["left_work"], rel=1e-9)
    driven = [substring(p, 0, d) for p, d in zip(plan.paths, progress, strict=True) if d > 0]
    coverable = coverable_region(area, R)
    unswept = coverable.difference(_discs(driven)).difference(centre.buffer(18.9 + R))
    never = coverable.difference(_discs(_sweeping_runs(plan)))
    missed = unswept.difference(_discs(_sweeping_runs(new))).difference(never).area
    assert missed <= 1e-3 * unswept.area, missed / unswept.area
    _check_inside(new, area)


def test_an_obstacle_in_a_doorway_is_left_out():
    """A disc that would wall off one room of the free space from the other is not used (counted)."""
    area = shapely.union_all([box(0, 0, 100, 100), box(99, 30, 141, 70), box(140, 0, 240, 100)])
    plan = plan_sweep(area, 2, R)
    at = _at(plan, [0.0, 0.0])
    new = replan(plan, [0.0, 0.0], [0], at, obstacles=[(120.0, 50.0, 18.9)])
    assert new.diagnostics["repairs"] == {"obstacle_ignored": 1}
    assert new.diagnostics["replan"]["unreached_work"] == 0.0 and new.diagnostics["replan"]["blocked_work"] == 0.0
    assert sum(new.sweep_lengths) == pytest.approx(sum(plan.sweep_lengths), rel=1e-9)


# -- brute force on small tours ------------------------------------------------------------------

def _trimmed_costs(tour, cuts):
    """Length cost of the contiguous pieces between cuts (arc lengths), each trimmed to its sweeping
    segments (first to last sweeping point), and the trimmed starts and ends; cost 0 and nan if empty."""
    seg = tour.segment_lengths
    S = np.concatenate([[0.0], np.cumsum(seg)])
    sw = tour.sweeping & (seg > 0)
    a, b = S[:-1][sw], S[1:][sw]  # sweeping segments
    bounds = np.concatenate([[0.0], cuts, [S[-1]]])
    costs, starts, ends = [], [], []
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
        ov = (np.minimum(b, hi) > np.maximum(a, lo))
        if not ov.any():
            costs.append(0.0)
            starts.append(np.nan)
            ends.append(np.nan)
            continue
        s = max(a[ov].min(), lo)
        e = min(b[ov].max(), hi)
        costs.append(e - s)
        starts.append(s)
        ends.append(e)
    return np.array(costs), np.array(starts), np.array(ends)


def _point(tour, s):
    return LineString(tour.coords).interpolate(s).coords[0]


def _brute(tour, sources, offsets, router, n_grid, before=None):
    """min over cuts (grid and vertices) and assignments of max(offset + way to the nearer end + piece);
    ``before = (positions, own starts, own costs)``: a robot with its own stretch may instead take its piece
    first (from where it stands, through the piece either way, then to its own stretch)."""
    S = np.concatenate([[0.0], np.cumsum(tour.segment_lengths)])
    grid = np.unique(np.concatenate([np.linspace(0, S[-1], n_grid), S]))
    k = len(sources)
    best = np.inf
    cache = {}

    def way(robot, p):
        if (robot, p) not in cache:
            cache[(robot, p)] = router.distance(sources[robot], p)
        return cache[(robot, p)]

    def dist(a, b):
        if (a, b) not in cache:
            cache[(a, b)] = router.distance(a, b)
        return cache[(a, b)]

    def first(robot, ends, cost):  # the piece before the robot's own stretch, the cheaper way through it
        at, start, own = before[0][robot], before[1][robot], before[2][robot]
        return own + cost + min(dist(at, ends[0]) + dist(ends[1], start), dist(at, ends[1]) + dist(ends[0], start))

    for cuts in itertools.combinations_with_replacement(grid, k - 1):
        costs, starts, ends = _trimmed_costs(tour, np.array(cuts))
        pts = [None if np.isnan(s) else (_point(tour, s), _point(tour, e)) for s, e in zip(starts, ends, strict=True)]
        for perm in itertools.permutations(range(k)):
            worst = 0.0
            for piece, robot in enumerate(perm):
                if pts[piece] is None:
                    c = offsets[robot]  # an idle robot does its own work only
                else:  # driven from the nearer end, forwards or backwards
                    c = offsets[robot] + min(way(robot, pts[piece][0]), way(robot, pts[piece][1])) + costs[piece]
                    if before is not None:
                        c = min(c, first(robot, pts[piece], costs[piece]))
                worst = max(worst, c)
                if worst >= best:
                    break
            best = min(best, worst)
    return best, grid


def _families(plan, progress, alive, router):
    """The two families replan searches: (the whole leftover in tour order, from the positions) and
    (each survivor's own stretch, with a piece of the dead robots' stretches after or before it)."""
    stretches = left_stretches(plan, progress)[0]
    whole = leftover_tour(plan.tours[0], stretches, router)
    at = np.array(_at(plan, progress))
    fam = [(whole, at[alive], np.zeros(len(alive)), None)]
    dead = [s for s in stretches if s[2] not in alive]
    own = {s[2]: leftover_tour(plan.tours[0], [s], router) for s in stretches if s[2] in alive}
    if dead and all(i in own for i in alive):
        shared = leftover_tour(plan.tours[0], dead, router)
        ends = np.array([own[i].coords[-1] for i in alive])
        ways = [router.distance(at[i], own[i].coords[0]) for i in alive]  # from where it stands to its stretch
        before = ([tuple(at[i]) for i in alive], [tuple(own[i].coords[0]) for i in alive],
                  [own[i].length for i in alive])
        fam.append((shared, ends, np.array([w + own[i].length for w, i in zip(ways, alive, strict=True)]), before))
    return fam


@pytest.mark.parametrize(("k", "failed", "fraction", "n_grid"), [(3, 1, 0.3, 600), (3, 0, 0.5, 600), (4, 2, 0.2, 90)])
def test_makespan_is_the_brute_force_optimum_on_small_tours(k, failed, fraction, n_grid, monkeypatch):
    monkeypatch.setattr(replanning, "APPROACH_POINTS", 3000)  # approach prices within 1e-3 of a tour
    monkeypatch.setattr(replanning, "INTERVAL_SAMPLES", 20000)  # cuts within 5e-5 of a tour
    area = box(0, 0, 100, 60)
    plan = plan_sweep(area, k, 10.0)
    assert len(plan.tours) == 1 and len(plan.tour.coords) <= 40
    progress = _progress(plan, fraction)
    alive = [i for i in range(k) if i != failed]
    new = replan(plan, progress, alive, _at(plan, progress))
    router = FreeSpaceRouter(free_space(area, 10.0))
    best, step = np.inf, 0.0
    for tour, sources, offsets, before in _families(plan, progress, alive, router):
        b, grid = _brute(tour, sources, offsets, router, n_grid, before)
        best = min(best, b)
        step = max(step, float(np.diff(grid).max()))
    # the brute force on a grid is within 2 grid steps of its family's optimum (costs are 2-Lipschitz in a cut);
    # the re-plan prices its approaches within h of the exact length, cuts within 2 of its samples' spacing
    # (the whole leftover is at most the tour) and balances to 1e-4
    h = plan.tour.length / 3000 + plan.tour.length / 20000
    # (the cut's makespan: without the waits that keep the survivors apart, see planners.conflicts)
    drive = max(c - w for c, w in zip(new.costs, new.wait_times, strict=True))
    assert best - 2 * step - 1e-9 <= drive <= best + 2 * h + 1e-4 * best


# -- bad input ---------------------------------------------------------------------------------

def test_bad_input(plans):
    plan = plans["kurabayashi1996"]
    progress = _progress(plan, 0.25)
    at = _at(plan, progress)
    with pytest.raises(ValueError, match="no robot survives"):
        replan(plan, progress, [], at)
    with pytest.raises(ValueError, match=r"unknown robots \[5\]"):
        replan(plan, progress, [0, 5], at)
    with pytest.raises(ValueError, match=r"unknown robots \[-1\]"):
        replan(plan, progress, [-1, 2], at)
    with pytest.raises(TypeError, match="ints"):
        replan(plan, progress, [True, 2], at)
    with pytest.raises(ValueError, match="more than once"):
        replan(plan, progress, [1, 1], at)
    with pytest.raises(ValueError, match=r"one arc length per robot of the plan \(5\)"):
        replan(plan, progress[:4], [0, 1], at)
    with pytest.raises(ValueError, match="progress out of range.*robot 2: -1"):
        replan(plan, [0, 0, -1, 0, 0], [0, 1], at)
    with pytest.raises(ValueError, match="progress out of range.*robot 3"):
        replan(plan, [0, 0, 0, plan.paths[3].length + 1, 0], [0, 1], at)
    with pytest.raises(ValueError, match="progress out of range"):
        replan(plan, [0, 0, np.nan, 0, 0], [0, 1], at)
    with pytest.raises(ValueError, match=r"shape \(5, 2\)"):
        replan(plan, progress, [0, 1], at[:3])
    with pytest.raises(ValueError, match="NaN or infinite"):
        replan(plan, progress, [0, 1], [(np.nan, 0.0)] * 5)
    outside = list(at)
    outside[1] = (-5.0, 10.0)
    with pytest.raises(ValueError, match=r"outside the work area or inside an obstacle: robot_1 at \(-5, 10\)"):
        replan(plan, progress, [0, 1], outside)
    inside_obstacle = list(at)
    inside_obstacle[4] = (120.0, 80.0)  # in the rectangular obstacle
    with pytest.raises(ValueError, match=r"robot_4 at \(120, 80\)"):
        replan(plan, progress, [0, 4], inside_obstacle)
    replan(plan, progress, [0, 1], inside_obstacle)  # a dead robot's position is not checked beyond shape
    with pytest.raises(ValueError, match="Plan.pieces"):
        replan(Plan.from_paths(plan.paths, R), progress, [0, 1], at)
    with pytest.raises(TypeError, match="planners.Plan"):
        replan("plan", progress, [0, 1], at)
    with pytest.raises(TypeError, match="CostModel"):
        replan(plan, progress, [0, 1], at, cost_model="time")
    with pytest.raises(ValueError, match="late must hold one number per robot"):
        replan(plan, progress, [0, 1], at, late=[1.0])
    with pytest.raises(ValueError, match="late must be finite and >= 0"):
        replan(plan, progress, [0, 1], at, late=[0, -1, 0, 0, 0])
    with pytest.raises(TypeError, match="late must be a sequence"):
        replan(plan, progress, [0, 1], at, late=["soon"] * 5)
    with pytest.raises(ValueError, match=r"obstacles must have shape \(n, 3\)"):
        replan(plan, progress, [0, 1], at, obstacles=[(1.0, 2.0)])
    with pytest.raises(ValueError, match="radius > 0"):
        replan(plan, progress, [0, 1], at, obstacles=[(1.0, 2.0, 0.0)])
    with pytest.raises(TypeError, match="obstacles must be a sequence of discs"):
        replan(plan, progress, [0, 1], at, obstacles=[("a", 2.0, 1.0)])


def test_prices_sampling_and_nearest():
    """_Prices takes at least one sample (0 is an error, not the default), and its nearest sample is the
    dense argmin's (the first of equally near ones)."""
    router = FreeSpaceRouter(box(0, 0, 100, 20))
    line = replanning._Line.move([(0.0, 10.0), (100.0, 10.0)])
    line = replanning._Line(line.coords, np.ones(1, bool), np.zeros(1, np.int64))
    for bad in (0, -3, 2.5, True):
        with pytest.raises(ValueError, match="points"):
            replanning._Prices(router, [line], np.array([[0.0, 0.0]]), bad)
    prices = replanning._Prices(router, [line], np.array([[0.0, 0.0]]), 10)
    assert len(prices.samples) == 11
    rng = np.random.default_rng(0)
    pts = np.vstack([rng.uniform([0, 0], [100, 20], (300, 2)), [[5.0, 10.0], [15.0, 3.0]]])  # ties: halfway
    dense = np.argmin(((pts[:, None, :] - prices.samples[None, :, :]) ** 2).sum(axis=2), axis=1)
    assert np.array_equal(prices.nearest(pts), dense)
    assert prices.nearest(pts[-2:]).tolist() == [0, 1]
