"""Schedules, conflicts and their resolution (issue 11): exact conflicts against dense sampling, resolved plans
without conflicts, and the planned team in the environment without contacts."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString

from areas import builtin_map
from baselines.episode import RunSpec, run_episode
from planners import Plan, plan_sweep
from planners.conflicts import _Layout, resolve_conflicts
from planners.plan import PathPiece, Tour
from planners.replanning import left_stretches
from planners.schedule import RobotSchedule, Wait, find_conflicts
from planners.split import piece_line

RECT_WITH_HOLE = "POLYGON ((0 0,200 0,200 120,0 120,0 0),(60 40,100 40,100 80,60 80,60 40))"

# -- schedules ---------------------------------------------------------------------


def test_schedule_breakpoints_waits_and_turns():
    s = RobotSchedule.drive([(0, 0), (4, 0), (4, 3)], speed=2.0, waits=[(2.0, 5.0)], turn_cost=1.0)
    # 1 s to x=2, 5 s wait, 1 s to the corner, a quarter turn (pi/2 s), 1.5 s up
    assert s.end_time == pytest.approx(1 + 5 + 1 + np.pi / 2 + 1.5)
    assert s.waited == pytest.approx(5 + np.pi / 2)
    assert s.position_at([0.5, 3.0, 6.5, 100.0]).tolist() == [[1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 3.0]]
    assert s.position_at(np.zeros((2, 3))).shape == (2, 3, 2)
    assert s.time_at(2.0) == pytest.approx(1.0) and s.time_at(3.0) == pytest.approx(6.5)


def test_plan_schedule_speeds_and_waits_scale():
    plan = Plan.from_paths([LineString([(0, 0), (10, 0)]), LineString([(0, 5), (10, 5)])], 1.0,
                           waits=(Wait(1, 5.0, 4.0),))
    assert plan.wait_times == [0.0, 4.0]
    assert plan.costs == [10.0, 14.0] and plan.makespan == 14.0  # the wait counts in the robot's cost
    at1 = plan.schedule()
    at2 = plan.schedule(speeds=[2.0, 2.0])  # twice the speed: every time halves, the wait too
    assert at2.makespan == pytest.approx(at1.makespan / 2) == pytest.approx(7.0)
    back = Plan.from_json(plan.to_json())
    assert back.waits == plan.waits and back.costs == plan.costs


@pytest.mark.parametrize("bad, error", [([1.0], ValueError), ([1.0, 0.0], ValueError), ([1.0, "x"], TypeError),
                                        (-2.0, ValueError)])
def test_schedule_bad_speeds(bad, error):
    plan = Plan.from_paths([LineString([(0, 0), (10, 0)]), LineString([(0, 5), (10, 5)])], 1.0)
    with pytest.raises(error, match="speeds"):
        plan.schedule(speeds=bad)


def test_bad_waits_and_radius():
    with pytest.raises(ValueError, match="waits"):
        Plan.from_paths([LineString([(0, 0), (1, 0)])], 1.0, waits=((3, 0.0, 1.0, -1, 0.0),))
    plan = Plan.from_paths([LineString([(0, 0), (1, 0)])] * 2, 1.0)
    with pytest.raises(ValueError, match="robot_radius"):
        plan.conflicts(-1.0)
    with pytest.raises(TypeError, match="avoid_conflicts"):
        plan_sweep(builtin_map("cross"), 2, 15.0, avoid_conflicts="yes")


# -- conflicts are exact: against a dense independent sampling -----------------------

_point = st.tuples(st.floats(0, 40), st.floats(0, 40))


@st.composite
def _team(draw):
    k = draw(st.integers(2, 4))
    paths = [draw(st.lists(_point, min_size=2, max_size=6)) for _ in range(k)]
    speeds = [draw(st.floats(0.5, 3.0)) for _ in range(k)]
    waits = [[(draw(st.floats(0, 60)), draw(st.floats(0.1, 10)))] if draw(st.booleans()) else [] for _ in range(k)]
    return paths, speeds, waits, draw(st.floats(0.5, 6.0))


@settings(max_examples=60, deadline=None)
@given(_team())
# the closest approach at the end of an interval, where t + u * span rounded one ulp past the conflict's end
@example(([[(0.0, 0.0), (10.0, 10.625)], [(0.0, 0.0), (9.0, 11.0)]], [2.0, 0.5], [[], []], 1.0))
def test_conflicts_match_dense_sampling(team):
    paths, speeds, waits, r = team
    scheds = [RobotSchedule.drive(p, v, waits=w) for p, v, w in zip(paths, speeds, waits, strict=True)]
    conflicts = find_conflicts(scheds, r)
    horizon = max(s.end_time for s in scheds)
    times = np.linspace(0.0, horizon, 20001)
    pos = np.stack([s.position_at(times) for s in scheds])  # (k, m, 2)
    step = times[1] - times[0]
    vmax = max(speeds)
    for a in range(len(scheds)):
        for b in range(a + 1, len(scheds)):
            d = np.hypot(*(pos[a] - pos[b]).T)
            mine = [c for c in conflicts if c.robots == (a, b)]
            inside = np.zeros(len(times), bool)
            for c in mine:
                assert c.start <= c.time <= c.end
                # the reported closest approach is real and no sample comes closer within it
                pa, pb = scheds[a].position_at(c.time), scheds[b].position_at(c.time)
                assert np.hypot(*(pa - pb)) == pytest.approx(c.distance, abs=1e-7)
                assert c.distance < 2 * r
                window = (times >= c.start) & (times <= c.end)
                if window.any():
                    assert d[window].min() >= c.distance - 1e-7
                # at its ends the separation is 2r (or the conflict runs from 0 / to the horizon)
                inside |= (times >= c.start - 1e-9) & (times <= c.end + 1e-9)
                for t_end in (c.start, c.end):
                    if 0 < t_end < horizon:
                        e = np.hypot(*(scheds[a].position_at(t_end) - scheds[b].position_at(t_end)))
                        assert e == pytest.approx(2 * r, abs=1e-6 * max(r, 1.0))
            # every sample closer than 2r lies in a reported conflict; every sample outside is not closer
            closer = d < 2 * r * (1 - 1e-6)
            assert not (closer & ~inside).any()
            # and a conflict that lasts longer than two samples has a sample closer than 2r + the drift of one step
            for c in mine:
                if c.end - c.start > 2 * step:
                    window = (times >= c.start) & (times <= c.end)
                    assert d[window].min() <= c.distance + 2 * vmax * step + 1e-9


def test_conflicts_head_on_and_crossing():
    a = RobotSchedule.drive([(0, 0), (10, 0)], 1.0)
    b = RobotSchedule.drive([(10, 0), (0, 0)], 1.0)
    (c,) = find_conflicts([a, b], 1.0)
    assert c.robots == (0, 1) and c.start == pytest.approx(4.0) and c.end == pytest.approx(6.0)
    assert c.time == pytest.approx(5.0) and c.distance == pytest.approx(0.0)
    assert c.where[0] == pytest.approx((5.0, 0.0))
    # one robot done before the other passes its end: it stands there, so they still meet
    late = RobotSchedule.drive([(5, 10), (5, -10)], 1.0)
    parked = RobotSchedule.drive([(0, 0), (5, 0)], 1.0)
    (c,) = find_conflicts([parked, late], 1.0)
    assert c.start == pytest.approx(8.0) and c.end == pytest.approx(12.0)


# -- resolution ----------------------------------------------------------------------


@settings(max_examples=10, deadline=None)
@given(_team())
def test_resolved_random_teams_have_no_conflicts_left_uncounted(team):
    paths, _, _, r = team
    plan = Plan.from_paths([LineString(p) if len({tuple(q) for q in p}) > 1 else LineString() for p in paths], 1.0)
    if any(p.is_empty for p in plan.paths):
        return
    safe = resolve_conflicts(plan, r)
    info = safe.diagnostics["conflicts"]

    def kept_apart(p):
        # a pair that starts closer than 2r is kept from coming closer than it started (see planners.conflicts)
        s = p.schedule().robots
        n = 0
        for a in range(len(s)):
            for b in range(a + 1, len(s)):
                d0 = float(np.hypot(*(s[a].points[0] - s[b].points[0])))
                n += len(find_conflicts([s[a], s[b]], min(r, 0.5 * d0 * (1 - 1e-6))))
        return n

    assert kept_apart(safe) == info["left"]
    assert info["before"] == kept_apart(plan)
    if info["close_starts"] == 0:
        assert len(safe.conflicts(r)) == info["left"] and len(plan.conflicts(r)) == info["before"]
    assert safe.paths == plan.paths  # waits only: the paths stay
    assert safe.makespan >= plan.makespan - 1e-9
    assert info["wait_time"] == pytest.approx(sum(safe.wait_times))


@pytest.mark.parametrize("area, k", [("pillar_hall", 3), ("pillar_hall", 5), (RECT_WITH_HOLE, 2),
                                     ("kurabayashi1996", 5), ("office", 3)])
def test_planned_maps_are_conflict_free(area, k):
    poly = shapely.from_wkt(area) if area.startswith("POLYGON") else builtin_map(area)
    body = 10.0  # the planned policy's: 0.6 r plus half a step
    plan = plan_sweep(poly, k, 15.0, start_clearance=9.0, robot_radius=body)
    assert plan.conflicts(body) == []
    info = plan.diagnostics["conflicts"]
    assert info["left"] == 0 and info["robot_radius"] == body
    bare = plan_sweep(poly, k, 15.0, start_clearance=9.0, avoid_conflicts=False)
    assert bare.waits == () and "conflicts" not in bare.diagnostics
    # the layout may reverse pieces and move cuts, but the pieces still sweep the whole tour
    _assert_pieces_cover_the_tour(plan)
    assert sum(plan.sweep_lengths) == pytest.approx(sum(bare.sweep_lengths), rel=1e-9)
    assert info["makespan_before"] == pytest.approx(bare.makespan)
    laid_out = dataclasses.replace(plan, waits=())
    assert info["makespan_layout"] == pytest.approx(laid_out.makespan)
    assert plan.makespan == pytest.approx(max(c + w for c, w in zip(laid_out.costs, plan.wait_times, strict=True)))
    if not info["layout"]:
        assert [p.wkb for p in bare.paths] == [p.wkb for p in plan.paths]
        assert info["before"] == len(bare.conflicts(body))
    # the plan's JSON keeps the waits
    assert Plan.from_dict(json.loads(plan.to_json())).waits == plan.waits


def test_rectangle_with_hole_needs_a_wait():
    # the ring round the hole and the outer ring run 10 apart below the hole: two bodies of 9 cannot pass there
    plan = plan_sweep(shapely.from_wkt(RECT_WITH_HOLE), 2, 15.0, start_clearance=9.0, robot_radius=10.0)
    info = plan.diagnostics["conflicts"]
    assert info["before"] >= 1 and info["waits"] >= 1 and info["left"] == 0
    assert plan.makespan <= 1.05 * info["makespan_before"]


# -- the planned team in the environment ------------------------------------------------


def _run(area, k, starts="planned", max_time=300.0):
    return run_episode(RunSpec("planned", area, k, 15.0, seed=0, max_time=max_time, starts=starts))


def test_pillar_hall_deadlock_regression():
    # was: two robots locked 17.9 apart from step ~300 on, coverage 82.2 %, 549 s of contact
    rec = _run("pillar_hall", 3)
    assert rec["coverage"] >= 0.99
    assert rec["collisions"] == 0 and rec["contact_time"] == 0.0
    assert rec["give_way_events"] == 0
    assert rec["completion_time"] <= 1.05 * rec["planned_time"]


def test_rectangle_with_hole_regression():
    # was: 39.0 s against a planned 23.5 s, 38 collisions
    rec = _run(RECT_WITH_HOLE, 2)
    assert rec["coverage"] >= 0.99 and rec["collisions"] == 0
    assert rec["completion_time"] <= 1.05 * rec["planned_time"]


# -- the layout: cut points, directions and pieces chosen against the waits ----------------------------


def _assert_pieces_cover_the_tour(plan):
    """Each robot's path is its piece of the tour (backwards if reversed) after its way there, and the
    pieces together hold every sweeping segment of the tour exactly once."""
    for t, tour in enumerate(plan.tours):
        mine = sorted((p.start, p.end) for p in plan.pieces if p is not None and p.tour == t)
        assert all(a[1] <= b[0] + 1e-9 for a, b in zip(mine, mine[1:], strict=False))  # no overlap
        seg = tour.segment_lengths
        s0 = np.concatenate([[0.0], np.cumsum(seg)])
        for n in np.flatnonzero(tour.sweeping & (seg > 1e-9)):
            mid = 0.5 * (s0[n] + s0[n + 1])
            assert sum(a - 1e-9 <= mid <= b + 1e-9 for a, b in mine) == 1, f"segment {n} of tour {t}"
    for i, (path, piece) in enumerate(zip(plan.paths, plan.pieces, strict=True)):
        if piece is None:
            continue
        line = np.asarray(piece_line(plan.tours[piece.tour], piece.start, piece.end).coords)
        if piece.reverse:
            line = line[::-1]
        tail = np.asarray(path.coords)[-len(line):]
        assert np.allclose(tail, line, atol=1e-6), f"robot {i}'s path is not its piece"
        assert path.length == pytest.approx(plan.sweep_lengths[i] + plan.deadhead_lengths[i], rel=1e-9)


@pytest.fixture(scope="module")
def pillar5():
    return plan_sweep(builtin_map("pillar_hall"), 5, 15.0, start_clearance=9.0, avoid_conflicts=False)


def test_every_layout_change_keeps_the_tour(pillar5):
    starts = [(30.0, 30.0), (150.0, 30.0), (270.0, 30.0), (150.0, 100.0), (200.0, 170.0)]
    with_starts = plan_sweep(builtin_map("pillar_hall"), 5, 15.0, starts=starts, start_clearance=9.0,
                             avoid_conflicts=False)
    router = with_starts.router
    for plan, approach in ((pillar5, None), (with_starts, router.approach(np.asarray(starts)))):
        lay = _Layout(plan, approach)
        moves = lay.neighbours(lay.base, list(range(5)), [10.0, 40.0, 160.0])
        kinds = {label.split()[0] for label, _ in moves}
        assert kinds == ({"reverse", "cut"} if approach is None else {"reverse", "cut", "swap"})
        for _, layout in moves:
            changed = lay.plan_of(layout)
            _assert_pieces_cover_the_tour(changed)
            # the whole tour's sweeping is still driven, by someone
            assert sum(changed.sweep_lengths) == pytest.approx(plan.tour.sweep_length, rel=1e-9)
            if approach is not None:  # each path still begins where its robot stands
                for p, q in zip(changed.paths, starts, strict=True):
                    assert p.coords[0] == pytest.approx(q)


def test_the_hard_case_pillar_hall_5_robots(pillar5):
    plan = resolve_conflicts(pillar5, 10.0, layout=True)
    info = plan.diagnostics["conflicts"]
    assert plan.conflicts(10.0) == [] and info["left"] == 0
    _assert_pieces_cover_the_tour(plan)
    # the hard case: waits alone miss the 5 % target (9.85 % of the min-max makespan), the layout meets it
    waits_only = resolve_conflicts(pillar5, 10.0)
    assert waits_only.makespan > 1.05 * pillar5.makespan
    assert info["layout"] and plan.makespan < waits_only.makespan
    assert plan.makespan <= 1.05 * pillar5.makespan
    assert info["layout_evaluations"] <= 40 + 60  # budget, and the extra budget while over 3 %
    # the same plan every time
    assert resolve_conflicts(pillar5, 10.0, layout=True).paths == plan.paths


@pytest.mark.xfail(strict=True, reason="issue 11: on pillar_hall with 5 robots the layout search and its waits "
                   "leave 4.93 % over the min-max makespan: robot 1 starts on the ring round pillar (120, 50) where "
                   "its bottom runs 10 from the outer ring that robot 4 drives the other way at the same time, and "
                   "ends on the ring round (180, 50) where robot 3 passes below; the two must be about 50 apart in "
                   "phase, which costs more than 3 % by waits (rebalanced or not) or by cuts alone (a grid of "
                   "every cut moved by up to 64 in steps of 8 found none within 3 % without conflicts left; all "
                   "120 priority orders of the waits on the kept layout none below 4.93 %, all five reversed 4.93 %; "
                   "the search stops at 22 layouts where no neighbour gains, so the extra budget does not help)")
def test_pillar_hall_5_robots_waits_within_3_percent(pillar5):
    plan = resolve_conflicts(pillar5, 10.0, layout=True)
    assert plan.makespan <= 1.03 * pillar5.makespan


def test_rebalance_shares_the_waits_out(pillar5):
    lay = _Layout(pillar5)
    assert lay.rebalance(lay.base, np.zeros(5)) is None  # the min-max cut is balanced already
    for extra in ([0.0, 52.4, 0.0, 0.0, 0.0], [10.0, 0.0, 30.0, 0.0, 5.0]):
        extra = np.asarray(extra)
        moved = lay.plan_of(lay.rebalance(lay.base, extra))
        _assert_pieces_cover_the_tour(moved)
        assert sum(moved.times) == pytest.approx(sum(pillar5.times), rel=1e-12)  # a cut moves, it drops nothing
        # every robot's time with its extra is the mean, up to the bisection's tolerance
        times = np.asarray(moved.times) + extra
        mean = (sum(pillar5.times) + extra.sum()) / 5
        assert times.max() <= mean * (1 + 2e-5) and times.min() >= mean * (1 - 2e-4)
        # the pieces keep their order along the tour
        assert [p.start for p in moved.pieces] == sorted(p.start for p in moved.pieces)


def _bench_case(area, k, seed):
    """A case of ``benchmarks/teams.py --part interference`` from random starts: the area and the seed's
    random positions, as the harness draws them."""
    from baselines.episode import _make_env

    env = _make_env(RunSpec("planned", area, k, 15.0, seed=seed, max_time=900.0))
    env.reset(seed=seed)
    return env.unwrapped.area, np.asarray(env.unwrapped.positions, float)


def _bench_plan(area, k, seed):
    # what PlannedSweepPolicy plans from there: bodies of 9, kept 10 apart
    area, starts = _bench_case(area, k, seed)
    return plan_sweep(area, k, 15.0, starts=starts, start_clearance=9.0, robot_radius=10.0), starts


@pytest.fixture(scope="module")
def pillar5_random():
    return _bench_plan("pillar_hall", 5, 0)


def test_pillar_hall_5_robots_random_starts(pillar5_random):
    plan, starts = pillar5_random
    info = plan.diagnostics["conflicts"]
    assert plan.conflicts(10.0) == [] and info["left"] == 0
    _assert_pieces_cover_the_tour(plan)
    for path, q in zip(plan.paths, starts, strict=True):
        assert path.coords[0] == pytest.approx(tuple(q))
    # waits alone 20.2 % over the min-max makespan, the layout search before the rebalanced swap 14.5 %
    assert any(change.endswith("rebalanced") for change in info["layout"])
    assert plan.makespan <= 1.06 * info["makespan_before"]


def test_pillar_hall_5_robots_random_starts_waits_within_3_percent(pillar5_random):
    # budget on demand: after 40 layouts a rebalanced swap of robots 2 and 4 leaves 5.33 % over the min-max
    # makespan, so the search goes on (at most 60 more) and a second rebalanced swap, 3 and 4, beats it
    plan, _ = pillar5_random
    info = plan.diagnostics["conflicts"]
    assert 40 < info["layout_evaluations"] <= 40 + 60
    assert plan.makespan <= 1.03 * info["makespan_before"]


@pytest.fixture(scope="module")
def procedural17():
    return _bench_plan("random", 3, 17)


def test_procedural_map_17_random_starts(procedural17):
    plan, _ = procedural17
    info = plan.diagnostics["conflicts"]
    assert plan.conflicts(10.0) == [] and info["left"] == 0
    _assert_pieces_cover_the_tour(plan)
    # waits alone 5.96 %, the layout search before the rebalance 4.46 % (two cuts moved)
    assert info["layout"][0].startswith("rebalance")
    assert plan.makespan <= 1.035 * info["makespan_before"]


@pytest.mark.xfail(strict=True, reason="issue 11: procedural map 17, 3 robots, random starts: the rebalance leaves "
                   "3.18 % over the min-max makespan (robots 0 and 1 start 30 apart and head the same way; the "
                   "rebalanced cut takes robot 0's start further from it, and its way there grows); the search "
                   "stops at 43 layouts where no neighbour gains (the extra budget does not help); robot 1 reversed "
                   "(its path ends next to its own start) with the cuts rebalanced would be 2.7 % under the min-max "
                   "cut, but its piece then ends where robot 0's ends: a conflict no wait frees")
def test_procedural_map_17_random_starts_waits_within_3_percent(procedural17):
    plan, _ = procedural17
    assert plan.makespan <= 1.03 * plan.diagnostics["conflicts"]["makespan_before"]


def test_a_reversed_piece_is_consistent_with_replan():
    tour = Tour(np.array([[0.0, 0.0], [10.0, 0.0]]), np.array([True]), np.array([0]))
    plan = Plan([LineString([(5, 0), (0, 0)]), LineString([(5, 0), (10, 0)])], [5.0, 5.0], [0.0, 0.0],
                [0.0, 0.0], 1.0, tours=(tour,), pieces=(PathPiece(0, 0.0, 5.0, True), (0, 5.0, 10.0)))
    # robot 0 drives 5 -> 0: after 2 it stands at 3, and 0..3 is left
    assert left_stretches(plan, [2.0, 1.0]) == [[(0.0, 3.0, 0), (6.0, 10.0, 1)]]
    assert left_stretches(plan, [5.0, 5.0]) == [[]]
    back = Plan.from_json(plan.to_json())
    assert back.pieces == plan.pieces and back.pieces[0].reverse and not back.pieces[1].reverse


def test_replan_of_a_plan_with_reversed_pieces(pillar5):
    from planners import replan

    plan = resolve_conflicts(pillar5, 10.0, layout=True)
    half = [0.5 * p.length for p in plan.paths]
    at = [p.interpolate(d).coords[0] for p, d in zip(plan.paths, half, strict=True)]
    left = sum(b - a for ps in left_stretches(plan, half) for a, b, _ in ps)
    assert left == pytest.approx(0.5 * sum(p.end - p.start for p in plan.pieces), rel=1e-9)
    new = replan(plan, half, [0, 2, 3, 4], at)
    # the work left is the unswept half of every piece, whichever way it was driven
    undone = sum(_sweep_between(plan.tour, a, b) for ps in left_stretches(plan, half) for a, b, _ in ps)
    assert new.diagnostics["replan"]["left_work"] == pytest.approx(undone, rel=1e-6)
    assert sum(new.sweep_lengths) == pytest.approx(undone, rel=1e-6)


def _sweep_between(tour, a, b):
    seg = tour.segment_lengths
    s0 = np.concatenate([[0.0], np.cumsum(seg)])
    lo, hi = np.maximum(s0[:-1], a), np.minimum(s0[1:], b)
    return float(np.where(tour.sweeping, np.maximum(hi - lo, 0.0), 0.0).sum())


# -- late-aware waits: the others' waits on a late robot's real timeline -----------------------------------


def _real_conflicts(plan, r, late):
    """Conflicts of the plan's schedules with robot i starting ``late[i]`` later (the real timeline)."""
    scheds = []
    for s, d in zip(plan.schedule().robots, late, strict=True):
        scheds.append(s if d <= 0 else RobotSchedule(np.concatenate([[0.0], s.times + d]),
                                                     np.concatenate([[0.0], s.arcs]), np.vstack([s.points[:1],
                                                                                                 s.points])))
    return find_conflicts(scheds, r)


def test_late_robot_is_passed_not_waited_for():
    plan = Plan.from_paths([LineString([(0, 0), (20, 0)]), LineString([(10, -10), (10, 10)])], 1.0)
    # both reach (10, 0) at t = 10; robot 1, held up for 15, comes there at 25, long after robot 0 passed
    safe = resolve_conflicts(plan, 1.0, late=[0.0, 15.0])
    assert safe.waits == () and safe.diagnostics["conflicts"]["late"] == [0.0, 15.0]
    assert _real_conflicts(safe, 1.0, [0.0, 15.0]) == []
    # on the timeline without the delay a wait was needed; applied to the real one it is a wait for nothing
    assert len(resolve_conflicts(plan, 1.0).waits) == 1


@pytest.mark.parametrize("d", [0.5, 1.0, 2.0, 3.0, 8.0, 9.5])
def test_late_aware_waits_hold_on_the_real_timeline(d):
    plan = Plan.from_paths([LineString([(0, 0), (20, 0)]), LineString([(10, -10), (10, 10)]),
                            LineString([(20, 2), (0, 2)])], 1.0)
    late = [0.0, d, 0.0]
    safe = resolve_conflicts(plan, 1.0, late=late)
    assert safe.diagnostics["conflicts"]["left"] == 0
    assert _real_conflicts(safe, 1.0, late) == []
    # the makespan it picks its order by counts the delay
    ends = [s.end_time + x for s, x in zip(safe.schedule().robots, late, strict=True)]
    assert max(ends) == pytest.approx(max(t + x for t, x in zip(safe.times, late, strict=True)))


def test_replan_waits_on_the_late_robots_timeline():
    from planners import replan

    plan = plan_sweep(builtin_map("cross"), 3, 15.0, start_clearance=9.0, robot_radius=10.0)
    where = [p.coords[0] for p in plan.paths]
    late = [0.0, 60.0, 0.0]
    new = replan(plan, [0.0] * 3, [0, 1, 2], where, late=late)
    info = new.diagnostics["conflicts"]
    assert info["late"] == late and info["left"] == 0
    assert _real_conflicts(new, 10.0, late) == []


@pytest.mark.parametrize("kw, error, match", [
    ({"late": [1.0]}, ValueError, "late"), ({"late": [0.0, -1.0]}, ValueError, "late"),
    ({"late": [0.0, np.nan]}, ValueError, "late"), ({"late": ["a", "b"]}, TypeError, "late"),
    ({"layout": "yes"}, TypeError, "layout"), ({"budget": 0}, ValueError, "budget"),
    ({"budget": 2.5}, TypeError, "budget"), ({"extra_budget": -1}, ValueError, "extra_budget"),
    ({"extra_budget": 1.5}, TypeError, "extra_budget"), ({"layout": True, "approach": 3}, TypeError, "approach"),
    ({"layout": True}, ValueError, "pieces")])
def test_resolve_bad_inputs(kw, error, match):
    plan = Plan.from_paths([LineString([(0, 0), (20, 0)]), LineString([(10, -10), (10, 10)])], 1.0)
    with pytest.raises(error, match=match):
        resolve_conflicts(plan, 1.0, **kw)


def test_a_large_team_gets_waits_without_the_layout_search():
    # the layout search costs a waits pass per evaluation, quadratic in the team: above LAYOUT_MAX_ROBOTS the
    # plan gets the waits alone, and its diagnostics say why
    from planners.conflicts import LAYOUT_MAX_ROBOTS

    k = LAYOUT_MAX_ROBOTS + 1
    area = shapely.box(0, 0, 60.0 * k, 120)
    plan = plan_sweep(area, k, 15.0, robot_radius=10.0)
    info = plan.diagnostics["conflicts"]
    assert info["layout_skipped"] == f"{k} robots > LAYOUT_MAX_ROBOTS = {LAYOUT_MAX_ROBOTS}"
    assert "layout_evaluations" not in info
    # exactly the waits pass alone
    bare = plan_sweep(area, k, 15.0, avoid_conflicts=False)
    from planners.conflicts import resolve_conflicts

    alone = resolve_conflicts(bare, 10.0, layout=False)
    assert plan.waits == alone.waits and info["before"] > 0
    assert [list(p.coords) for p in plan.paths] == [list(p.coords) for p in alone.paths]


@pytest.fixture(scope="module")
def kurabayashi30():
    return plan_sweep(builtin_map("kurabayashi1996"), 5, 30.0)


@pytest.mark.xfail(strict=True, reason=(
    "r = 30 on kurabayashi1996, 5 robots: the ring round the hole (x = 166, y = 32) and the outer lane (x = 170, "
    "y = 30) run 2-4 apart along the corridor right of and below the hole, driven head-on by pieces 2 and 4, and "
    "each of the two starts on the other's path (robot 2's start 2.0 from path 4, robot 4's 4.0 from path 2, "
    "reach 36): no wait frees the pair; every reversal but all five starts a path on a neighbour's start "
    "(packed), all five reversed mirror the deadlock (2 left), the cut moves 2|3, 3|4 by 1-4 body diameters "
    "leave 1-2, and a lead-in along the tour before robot 2's or 4's piece (20-300) leaves 1-4; the layout "
    "search stops after 12 layouts in a row leave the pair and none is faster (36 evaluations): 1 conflict left, "
    "makespan 236.8 as the whole 40-layout search (waits alone: 236.8 with 2 left) vs 186.3 bare"))
def test_kurabayashi1996_at_r30_has_no_conflict_left(kurabayashi30):
    plan = kurabayashi30
    info = plan.diagnostics["conflicts"]
    assert info["robot_radius"] == pytest.approx(18.0)
    assert info["left"] == 0 and plan.conflicts(18.0) == []


def test_kurabayashi1996_at_r30_the_search_stops_at_the_stuck_pair(kurabayashi30):
    # the pair no layout frees is named, and the search gives up on it instead of spending its budget
    info = kurabayashi30.diagnostics["conflicts"]
    assert info["left"] == 1 and info["left_pairs"] == [[2, 4]] and info["layout_stuck"] == [[2, 4]]
    assert info["layout_evaluations"] < 40
    assert {c.robots for c in kurabayashi30.conflicts(18.0)} == {(2, 4)}
    # the stop costs no makespan: a faster layout leaving as few conflicts restarts the streak, so the
    # search keeps the 40-layout search's cut 1|2 (236.77; stopping at the first 12 in a row kept 249.5)
    assert kurabayashi30.makespan <= 236.8 * (1 + 1e-3)


def test_layout_with_starts_and_no_approach_says_it_found_the_waits_alone():
    area = shapely.box(0, 0, 200, 120)
    plan = plan_sweep(area, 2, 15.0, starts=[(20.0, 20.0), (180.0, 100.0)], avoid_conflicts=False)
    out = resolve_conflicts(plan, 10.0, layout=True)
    info = out.diagnostics["conflicts"]
    assert "no approach" in info["layout_skipped"] and "layout_evaluations" not in info
    alone = resolve_conflicts(plan, 10.0)
    assert out.waits == alone.waits and out.paths == alone.paths


def _no_memo(monkeypatch):
    """The waits pass with every schedule driven and every pair checked afresh (no memo)."""
    from planners import conflicts as cm

    monkeypatch.setattr(cm._Robot, "drive", lambda self, waits: cm._delayed(self.route.drive(self.speed, waits),
                                                                            self.late))
    monkeypatch.setattr(cm._Robot, "conflicts",
                        lambda self, sched, other, *args, until=np.inf: cm._pair_conflicts(sched, other, *args,
                                                                                            until=until))


@pytest.mark.parametrize("area, k, layout", [("pillar_hall", 3, True), ("pillar_hall", 5, False),
                                             (RECT_WITH_HOLE, 2, True), ("office", 4, False)])
def test_memoised_waits_pass_equals_the_fresh_one(monkeypatch, area, k, layout):
    # the schedules kept per waits and the pair checks kept per pair of schedules give the very same waits
    poly = shapely.from_wkt(area) if area.startswith("POLYGON") else builtin_map(area)
    bare = plan_sweep(poly, k, 15.0, start_clearance=9.0, avoid_conflicts=False)
    memo = resolve_conflicts(bare, 10.0, layout=layout)
    assert memo.diagnostics["conflicts"]["before"] > 0  # the pass has work to do
    with monkeypatch.context() as m:
        _no_memo(m)
        fresh = resolve_conflicts(bare, 10.0, layout=layout)
    assert memo.waits == fresh.waits
    assert [p.wkb for p in memo.paths] == [p.wkb for p in fresh.paths]
    assert memo.diagnostics["conflicts"] == fresh.diagnostics["conflicts"]
