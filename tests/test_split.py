"""Tests of the min-max cut of the tour (planners/split.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString

from planners.plan import CostModel, Tour, turning_angles
from planners.split import (
    Piece,
    piece_line,
    robot_path,
    split_lower_bound,
    split_tour,
    straight_approach,
)

LENGTH = CostModel()


def make_tour(xy, sweeping):
    xy = np.asarray(xy, float)
    return Tour(xy, np.asarray(sweeping, bool), np.arange(len(xy) - 1))


def fig9_tour():
    # paths 0, 1, 1, 2 with lengths 5.5, 1.5, 1.5, 3.5; path 1 is a spur driven back
    xy = [(0, 0), (5.5, 0), (5.5, 1.5), (5.5, 0), (9, 0)]
    return make_tour(xy, [True, True, False, True])


# -- an independent reference evaluation of a piece ---------------------------------


def vertex_turns(tour):
    """Heading change at each vertex between the nearest non-degenerate segments."""
    c = tour.coords
    d = np.diff(c, axis=0)
    L = np.hypot(d[:, 0], d[:, 1])
    turns = np.zeros(len(c))
    prev = None
    for j in range(len(d)):
        if L[j] <= 1e-12:
            continue
        if prev is not None:
            a = math.atan2(d[prev, 1], d[prev, 0])
            b = math.atan2(d[j, 1], d[j, 0])
            turns[j] = abs((b - a + math.pi) % (2 * math.pi) - math.pi)
        prev = j
    return turns


def ref_cost(tour, a, b, model):
    """Trimmed cost of the arc interval [a, b], computed segment by segment."""
    L = tour.segment_lengths
    S = np.concatenate([[0.0], np.cumsum(L)])
    lo = np.maximum(S[:-1], a)
    hi = np.minimum(S[1:], b)
    over = np.clip(hi - lo, 0, None)
    sw = tour.sweeping & (over > 0)
    if not sw.any():
        return 0.0
    fs, ls = lo[sw].min(), hi[sw].max()
    lo2, hi2 = np.maximum(S[:-1], fs), np.minimum(S[1:], ls)
    ov2 = np.clip(hi2 - lo2, 0, None)
    turns = vertex_turns(tour)
    inside = (S > fs) & (S < ls)
    return float(
        model.alpha * ov2[tour.sweeping].sum()
        + model.beta * ov2[~tour.sweeping].sum()
        + model.turn_cost * turns[inside].sum()
    )


def check_pieces(tour, pieces, k, model=LENGTH):
    """Contiguous, in order, disjoint, covering every sweeping segment; stats honest."""
    assert len(pieces) == k
    assert sorted(p.robot for p in pieces) == list(range(k))
    S = np.concatenate([[0.0], np.cumsum(tour.segment_lengths)])
    busy = [p for p in pieces if not p.idle]
    for p, q in zip(busy, busy[1:], strict=False):
        assert p.end <= q.start + 1e-12
    # the sweeping length inside the pieces is all of it, counted once
    covered = sum(p.sweep_length for p in busy)
    assert covered == pytest.approx(tour.sweep_length, rel=1e-9, abs=1e-9)
    for j in np.flatnonzero(tour.sweeping & (tour.segment_lengths > 0)):
        inside = sum(max(0.0, min(p.end, S[j + 1]) - max(p.start, S[j])) for p in busy)
        assert inside == pytest.approx(S[j + 1] - S[j], rel=1e-9, abs=1e-9)
    for p in pieces:
        if p.idle:
            assert p.cost(model) == 0.0 and p.approach.is_empty
            continue
        line = piece_line(tour, p.start, p.end)
        assert line.length == pytest.approx(
            p.sweep_length + p.deadhead_length - p.approach.length, rel=1e-9, abs=1e-9
        )
        if p.approach.is_empty:
            assert p.turning == pytest.approx(
                turning_angles(np.asarray(line.coords)).sum(), abs=1e-9
            )
            # the path's turning at a sliver a hair past a vertex is the vertex's turn
            # only up to rounding of the sliver's heading
            assert p.cost(model) == pytest.approx(
                ref_cost(tour, p.start, p.end, model), rel=1e-9, abs=1e-9 + 1e-6 * model.turn_cost
            )
        # trimmed: both ends sweep
        for s in (p.start, p.end):
            touching = (S[:-1] - 1e-9 <= s) & (s <= S[1:] + 1e-9)
            assert (touching & tour.sweeping & (tour.segment_lengths > 0)).any()


def makespan(pieces, model=LENGTH):
    return max(p.cost(model) for p in pieces)


# -- the paper's example and exact small cases ---------------------------------------


def test_fig9_three_robots_makespan_is_3_5():
    tour = fig9_tour()
    assert tour.length == 12.0
    pieces = split_tour(tour, 3)
    check_pieces(tour, pieces, 3)
    assert makespan(pieces) == pytest.approx(3.5, rel=1e-9)
    costs = [p.cost(LENGTH) for p in pieces]
    assert costs == pytest.approx([3.5, 3.5, 3.5], rel=1e-9)
    # the second robot ends at the tip of the spur: the way back is dropped
    assert pieces[1].end == pytest.approx(7.0, rel=1e-9)
    assert pieces[2].start == pytest.approx(8.5, rel=1e-9)
    assert sum(p.deadhead_length for p in pieces) == pytest.approx(0.0, abs=1e-9)


def test_k1_takes_the_whole_trimmed_tour():
    # a link first, then sweeping, a repeated stretch, sweeping, and a trailing link
    xy = [(-3, 0), (0, 0), (4, 0), (4, 2), (4, 0), (8, 0), (8, -5)]
    tour = make_tour(xy, [False, True, True, False, True, False])
    (p,) = split_tour(tour, 1)
    assert (p.start, p.end) == pytest.approx((3.0, 15.0))
    assert p.sweep_length == pytest.approx(10.0)
    assert p.deadhead_length == pytest.approx(2.0)
    assert p.turning == pytest.approx(math.pi / 2 + math.pi + math.pi / 2)
    assert p.cost(LENGTH) == pytest.approx(12.0)


def runs_tour(n_runs, run=4.0, gap=2.0):
    xy, flags = [(0.0, 0.0)], []
    x = 0.0
    for r in range(n_runs):
        x += run
        xy.append((x, 0.0))
        flags.append(True)
        if r < n_runs - 1:
            x += gap
            xy.append((x, 0.0))
            flags.append(False)
    return make_tour(xy, flags)


@pytest.mark.parametrize(
    ("k", "expected"), [(1, 16.0), (2, 8.0), (3, 4.0), (4, 4.0), (6, 2.0), (12, 1.0)]
)
def test_runs_split_down_to_sweep_length_over_k(k, expected):
    tour = runs_tour(3)  # sweeping 12, links 4
    pieces = split_tour(tour, k)
    check_pieces(tour, pieces, k)
    assert makespan(pieces) == pytest.approx(expected, rel=1e-9)
    if k % 3 == 0:  # robots a multiple of the runs: every link is dropped
        assert makespan(pieces) == pytest.approx(tour.sweep_length / k, rel=1e-9)
        assert sum(p.deadhead_length for p in pieces) == pytest.approx(0.0, abs=1e-9)


def test_equal_pieces_on_a_straight_line():
    tour = make_tour([(0, 0), (10, 0)], [True])
    pieces = split_tour(tour, 4)
    assert [p.end - p.start for p in pieces] == pytest.approx([2.5] * 4, rel=1e-9)
    assert [p.robot for p in pieces] == [0, 1, 2, 3]


def test_balance_spreads_slack_without_raising_the_makespan():
    # two runs of 6 far apart, 3 robots: the optimum 6 leaves slack for one robot
    tour = make_tour([(0, 0), (6, 0), (6, 100), (12, 100)], [True, False, True])
    greedy = split_tour(tour, 3, improve=False)
    check_pieces(tour, greedy, 3)
    assert makespan(greedy) == pytest.approx(6.0, rel=1e-9)
    assert sum(p.idle for p in greedy) == 1  # "each piece as long as possible" leaves one idle
    balanced = split_tour(tour, 3)
    check_pieces(tour, balanced, 3)
    assert makespan(balanced) == pytest.approx(6.0, rel=1e-9)
    assert sorted(p.cost(LENGTH) for p in balanced) == pytest.approx([3.0, 3.0, 6.0], rel=1e-9)


def test_time_aware_cost_balances_time_not_length():
    # a straight 21 then a staircase of 10 unit steps (10 right-angle turns in total)
    xy = [(0.0, 0.0), (21.0, 0.0)]
    for i in range(10):
        x, y = xy[-1]
        xy.append((x, y + 1) if i % 2 == 0 else (x + 1, y))
    tour = make_tour(xy, [True] * 11)
    timed = CostModel.time(speed=1.0, turn_rate=math.pi / 2)  # a right-angle turn takes 1 s
    by_time = split_tour(tour, 2, cost_model=timed)
    check_pieces(tour, by_time, 2, timed)
    assert [p.cost(timed) for p in by_time] == pytest.approx([20.5, 20.5], rel=1e-9)
    assert [p.sweep_length for p in by_time] == pytest.approx([20.5, 10.5], rel=1e-9)
    by_length = split_tour(tour, 2)
    assert [p.sweep_length for p in by_length] == pytest.approx([15.5, 15.5], rel=1e-9)
    assert [p.cost(timed) for p in by_length] == pytest.approx([15.5, 25.5], rel=1e-9)


def test_cut_at_a_vertex_saves_the_turn_there():
    # an L of legs 3 and 3 with turn cost 1 per radian: cutting at the corner costs 3 each
    tour = make_tour([(0, 0), (3, 0), (3, 3)], [True, True])
    model = CostModel(turn_cost=1.0)
    pieces = split_tour(tour, 2, cost_model=model)
    assert [p.cost(model) for p in pieces] == pytest.approx([3.0, 3.0], rel=1e-9)
    (whole,) = split_tour(tour, 1, cost_model=model)
    assert whole.cost(model) == pytest.approx(6 + math.pi / 2)


def test_zero_cost_sweeping_goes_to_one_robot():
    tour = make_tour([(0, 0), (5, 0), (5, 5)], [True, True])
    model = CostModel(alpha=0.0, beta=1.0)
    pieces = split_tour(tour, 3, cost_model=model)
    check_pieces(tour, pieces, 3, model)
    assert makespan(pieces, model) == 0.0


def test_piece_line_geometry():
    tour = fig9_tour()
    line = piece_line(tour, 5.0, 8.0)
    assert list(line.coords) == [(5.0, 0.0), (5.5, 0.0), (5.5, 1.5), (5.5, 0.5)]
    assert line.length == pytest.approx(3.0)
    assert piece_line(tour, 2.0, 2.0).is_empty
    assert piece_line(tour, 0.0, 12.0).equals(tour.line)


# -- start positions -------------------------------------------------------------------


def test_starts_all_at_the_depot_match_the_lower_bound():
    tour = make_tour([(0, 0), (12, 0)], [True])
    starts = [(0, 0), (0, 0)]
    pieces = split_tour(tour, 2, starts=starts)
    check_pieces(tour, pieces, 2)
    lb = split_lower_bound(tour, 2, starts=starts)
    assert lb == pytest.approx(12.0)
    assert makespan(pieces) == pytest.approx(12.0, rel=1e-9)


def test_starts_decide_which_robot_takes_which_piece():
    tour = make_tour([(0, 0), (100, 0)], [True])
    starts = [(100, 0), (0, 0)]  # robot 0 waits at the far end
    pieces = split_tour(tour, 2, starts=starts)
    check_pieces(tour, pieces, 2)
    # robot 1 sweeps [0, x]; robot 0 drives back to x and sweeps to 100: x = 2 (100 - x)
    assert [p.robot for p in pieces] == [1, 0]
    assert makespan(pieces) == pytest.approx(200 / 3, rel=1e-7)
    far = pieces[1]
    assert far.approach.length == pytest.approx(100 / 3, rel=1e-6)
    assert far.deadhead_length == pytest.approx(100 / 3, rel=1e-6)
    assert far.turning == pytest.approx(math.pi)  # it turns round to sweep forward
    assert list(far.approach.coords)[0] == (100.0, 0.0)
    assert split_lower_bound(tour, 2, starts=starts) == pytest.approx(50.0)


def test_starts_on_the_optimal_cuts_give_the_optimum():
    tour = make_tour([(0, 0), (12, 0)], [True])
    starts = [(8, 0), (0, 0), (4, 0)]
    pieces = split_tour(tour, 3, starts=starts)
    check_pieces(tour, pieces, 3)
    assert [p.robot for p in pieces] == [1, 2, 0]
    assert makespan(pieces) == pytest.approx(4.0, rel=1e-7)
    assert all(p.approach.is_empty or p.approach.length < 1e-6 for p in pieces)


def test_far_robot_stays_idle():
    tour = make_tour([(0, 0), (1, 0)], [True])
    pieces = split_tour(tour, 2, starts=[(0, 0), (1000, 1000)])
    check_pieces(tour, pieces, 2)
    idle = [p for p in pieces if p.idle]
    assert [p.robot for p in idle] == [1]
    assert idle[0].cost(LENGTH) == 0.0
    assert makespan(pieces) == pytest.approx(1.0)


def test_custom_approach_callable_is_used():
    tour = make_tour([(0, 0), (10, 0)], [True])
    starts = np.array([(0.0, 0.0), (10.0, 0.0)])
    calls = []

    def detour(points):  # travel costs double the straight line
        calls.append(len(points))
        lengths, path = straight_approach(starts)(points)

        def bent(i, j):
            line = path(i, j)
            (x0, y0), (x1, y1) = line.coords
            mid = ((x0 + x1) / 2, (y0 + y1) / 2 + math.sqrt(3) / 2 * line.length)
            return LineString([(x0, y0), mid, (x1, y1)])

        return 2 * lengths, bent

    pieces = split_tour(tour, 2, starts=starts, approach=detour)
    assert calls
    check_pieces(tour, pieces, 2)
    assert [p.robot for p in pieces] == [0, 1]
    # robot 1 (at 10) pays 2 (10 - x) to reach its piece and 10 - x to sweep it: x = 3 (10 - x)
    assert pieces[0].end == pytest.approx(7.5, rel=1e-6)
    assert makespan(pieces) == pytest.approx(7.5, rel=1e-6)


# -- hypothesis: random tours ------------------------------------------------------------


@st.composite
def random_tours(draw, max_vertices=12):
    n = draw(st.integers(2, max_vertices))
    pts = draw(st.lists(st.tuples(st.integers(0, 8), st.integers(0, 8)), min_size=n, max_size=n))
    flags = draw(st.lists(st.booleans(), min_size=n - 1, max_size=n - 1))
    tour = make_tour(pts, flags)
    if not (tour.sweeping & (tour.segment_lengths > 0)).any():
        flags = [True] * (n - 1)
        tour = make_tour(pts, flags)
    if not (tour.sweeping & (tour.segment_lengths > 0)).any():
        tour = make_tour([(0, 0), (3, 4)], [True])
    return tour


models = st.sampled_from(
    [
        LENGTH,
        CostModel(alpha=1.0, beta=2.0),
        CostModel(turn_cost=0.7),
        CostModel(alpha=0.5, beta=0.25, turn_cost=2.0),
    ]
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_tours(), st.integers(1, 7), models, st.booleans())
def test_random_tours_cover_and_beat_the_average(tour, k, model, improve):
    pieces = split_tour(tour, k, cost_model=model, improve=improve)
    check_pieces(tour, pieces, k, model)
    S = np.concatenate([[0.0], np.cumsum(tour.segment_lengths)])
    total = ref_cost(tour, 0.0, S[-1], model)
    assert makespan(pieces, model) <= total / k * (1 + 1e-9) + 1e-9
    assert split_lower_bound(tour, k, cost_model=model) == pytest.approx(
        makespan(split_tour(tour, k, cost_model=model, improve=False), model), rel=1e-8, abs=1e-9
    )


def dp_optimum(tour, k, model, q):
    """Brute force: best contiguous cut with cuts on a grid of q points per segment."""
    S = np.concatenate([[0.0], np.cumsum(tour.segment_lengths)])
    grid = np.unique(
        np.concatenate([np.linspace(S[j], S[j + 1], q + 1) for j in range(len(S) - 1)])
    )
    N = len(grid)
    cost = np.array(
        [
            [ref_cost(tour, grid[a], grid[b], model) if b > a else 0.0 for b in range(N)]
            for a in range(N)
        ]
    )
    best = cost[0].copy()  # one piece ending at grid[b]
    for _ in range(k - 1):
        best = np.array([min(max(best[a], cost[a, b]) for a in range(b + 1)) for b in range(N)])
    return float(best[-1]), float(cost.max())


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_tours(max_vertices=6), st.integers(1, 4), models)
def test_binary_search_matches_brute_force_dp(tour, k, model):
    q = 6
    dp, _ = dp_optimum(tour, k, model, q)
    got = makespan(split_tour(tour, k, cost_model=model), model)
    # exact optimum over all cuts <= the best grid cut ...
    assert got <= dp * (1 + 1e-9) + 1e-9
    # ... and a grid cut is at most one grid step (plus one turn) worse than any cut
    step = max(model.alpha, model.beta) * tour.segment_lengths.max() / q + model.turn_cost * math.pi
    assert dp <= got + step + 1e-9


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    random_tours(max_vertices=8),
    st.integers(1, 5),
    st.lists(st.tuples(st.integers(-4, 12), st.integers(-4, 12)), min_size=5, max_size=5),
)
def test_random_starts_cover_and_respect_bounds(tour, k, pts):
    starts = np.asarray(pts[:k], float)
    pieces = split_tour(tour, k, starts=starts)
    check_pieces(tour, pieces, k)
    mk = makespan(pieces)
    lb = split_lower_bound(tour, k, starts=starts)
    assert mk >= lb * (1 - 1e-9) - 1e-9
    S = np.concatenate([[0.0], np.cumsum(tour.segment_lengths)])
    whole = ref_cost(tour, 0.0, S[-1], LENGTH)
    first = S[np.flatnonzero(tour.sweeping & (tour.segment_lengths > 0))[0]]
    p0 = tour.coords[np.searchsorted(S, first)]
    one_robot = whole + np.hypot(*(starts - p0).T).min()
    assert mk <= one_robot * (1 + 1e-9) + 1e-9
    for p in pieces:
        path = robot_path(tour, p)
        assert path.length == pytest.approx(p.sweep_length + p.deadhead_length, rel=1e-9, abs=1e-9)
        if not p.idle:
            assert turning_angles(np.asarray(path.coords)).sum() == pytest.approx(
                p.turning, abs=1e-9
            )
        if not p.approach.is_empty:
            assert p.approach.coords[0] == pytest.approx(tuple(starts[p.robot]))
            end = piece_line(tour, p.start, p.end).coords[0]
            assert p.approach.coords[-1] == pytest.approx(end)


def test_split_is_deterministic():
    rng = np.random.default_rng(3)
    xy = np.cumsum(rng.normal(size=(300, 2)), axis=0)
    tour = make_tour(xy, rng.random(299) < 0.8)
    starts = rng.uniform(xy.min(axis=0), xy.max(axis=0), size=(6, 2))
    for kw in ({}, {"starts": starts}, {"cost_model": CostModel(turn_cost=0.5)}):
        a, b = split_tour(tour, 6, **kw), split_tour(tour, 6, **kw)
        assert [(p.robot, p.start, p.end, p.turning) for p in a] == [
            (p.robot, p.start, p.end, p.turning) for p in b
        ]
        check_pieces(tour, a, 6, kw.get("cost_model", LENGTH))


# -- errors ---------------------------------------------------------------------------------


def test_bad_input_is_refused_with_a_message():
    tour = fig9_tour()
    with pytest.raises(ValueError, match="n_robots must be >= 1"):
        split_tour(tour, 0)
    with pytest.raises(TypeError, match="n_robots must be an int"):
        split_tour(tour, 2.0)
    with pytest.raises(TypeError, match="Tour"):
        split_tour(tour.line, 2)
    with pytest.raises(ValueError, match="no sweeping segment"):
        split_tour(make_tour([(0, 0), (1, 0)], [False]), 2)
    with pytest.raises(ValueError, match="no sweeping segment"):
        split_tour(make_tour([(0, 0), (0, 0), (1, 0)], [True, False]), 2)
    with pytest.raises(ValueError, match=r"shape \(2, 2\)"):
        split_tour(tour, 2, starts=[(0, 0)])
    with pytest.raises(ValueError, match="NaN or infinite"):
        split_tour(tour, 2, starts=[(0, 0), (np.nan, 1)])
    with pytest.raises(ValueError, match="NaN or infinite"):
        split_tour(make_tour([(0, 0), (np.inf, 0)], [True]), 2)
    with pytest.raises(ValueError, match="approach needs starts"):
        split_tour(tour, 2, approach=straight_approach([(0, 0), (1, 1)]))
    with pytest.raises(ValueError, match="expected \\(2, "):
        split_tour(tour, 2, starts=[(0, 0), (1, 1)], approach=straight_approach([(0, 0)] * 3))
    with pytest.raises(TypeError, match="CostModel"):
        split_tour(tour, 2, cost_model=(1, 1))
    with pytest.raises(ValueError, match="start <= end"):
        piece_line(tour, 5.0, 2.0)
    with pytest.raises(ValueError, match="before"):
        Piece(0, 2.0, 1.0, 0.0, 0.0, 0.0)
