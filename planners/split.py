"""Assignment: cut the tour into k contiguous pieces minimising max C_i (paper 3.2).

The tour is one polyline whose segments either sweep or only move. A piece is
an arc-length interval ``[start, end]`` of it; a robot's cost counts only from
the first to the last sweeping point of its interval, so where a cut falls on a
repeated path or a link, the unswept tail is dropped (paper Fig. 9: "when a
cutting point is set on a repeated path, we can omit one way").

The cost along the tour is precomputed as a non-decreasing cumulative function
(``alpha*len`` or ``beta*len`` per segment plus ``turn_cost*angle`` at each
vertex), so a piece costs ``C(end) - C(start)`` and "how far can a piece reach
with budget M" is one ``np.searchsorted``. Without start positions the cut is
the exact min-max optimum (binary search on M with a greedy check). With start
positions the problem also asks which robot takes which piece; that part is a
heuristic (alternating cut and bottleneck assignment, then local search), and
:func:`split_lower_bound` bounds how far from optimal it can be.

Examples
--------
>>> import numpy as np
>>> from planners.plan import Tour
>>> tour = Tour(np.array([[0, 0], [6, 0]], float), np.array([True]), np.array([0]))
>>> [round(p.end - p.start, 6) for p in split_tour(tour, 3)]
[2.0, 2.0, 2.0]
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from numbers import Integral

import numpy as np
from shapely.geometry import LineString

from planners.inputs import check_per_robot, check_starts
from planners.plan import CostModel, Tour, turning_angles

__all__ = [
    "Piece",
    "piece_line",
    "robot_path",
    "split_lower_bound",
    "speed_models",
    "split_tour",
    "straight_approach",
]

#: ``approach(points)`` -> ``(lengths, path)``: ``lengths[i, j]`` is the travel
#: length from robot i's start to ``points[j]`` (shape (k, m)); ``path(i, j)``
#: returns that travel as a LineString from the start to ``points[j]``.
Approach = Callable[[np.ndarray], tuple[np.ndarray, Callable[[int, int], LineString]]]

_BISECT_REL = 1e-10  # relative tolerance of every search on the makespan
_CANDIDATES = 16  # makespans tried at once per search round (vectorised)


@dataclass(frozen=True)
class Piece:
    """One robot's share of the tour.

    Attributes
    ----------
    robot : int
        Index of the robot (``robot_<i>``) that drives the piece.
    start, end : float
        Arc lengths along ``tour.coords`` where the robot starts and stops
        sweeping, after trimming; ``start == end`` for an idle robot.
    sweep_length : float
        L1: length of sweeping segments inside ``[start, end]``.
    deadhead_length : float
        L2: non-sweeping length inside ``[start, end]`` plus the approach length.
    turning : float
        Total heading change (rad) along the driven path, :func:`robot_path`:
        at the tour vertices strictly inside ``(start, end)`` and, with an
        approach, its own turns and the turn where it joins the piece.
    approach : LineString
        Travel from the robot's start position to ``start`` (empty if none).
    """

    robot: int
    start: float
    end: float
    sweep_length: float
    deadhead_length: float
    turning: float
    approach: LineString = field(default_factory=LineString)

    def __post_init__(self):
        if isinstance(self.robot, bool) or not isinstance(self.robot, Integral) or self.robot < 0:
            raise TypeError(f"Piece.robot must be an int >= 0, got {self.robot!r}")
        for name in ("start", "end", "sweep_length", "deadhead_length", "turning"):
            v = getattr(self, name)
            if not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
                raise ValueError(f"Piece.{name} must be a finite number, got {v!r}")
            object.__setattr__(self, name, float(v))
        if self.end < self.start:
            raise ValueError(f"Piece.end ({self.end}) is before Piece.start ({self.start})")
        if min(self.sweep_length, self.deadhead_length, self.turning) < 0:
            raise ValueError("Piece lengths and turning must be >= 0")
        if not isinstance(self.approach, LineString):
            raise TypeError(
                f"Piece.approach must be a LineString, got {type(self.approach).__name__}"
            )

    @property
    def idle(self) -> bool:
        """True when the robot sweeps nothing and stays at its start."""
        return self.end <= self.start

    def cost(self, model: CostModel) -> float:
        """``C_i = alpha*L1 + beta*L2 + turn_cost*Theta`` under ``model``.

        Examples
        --------
        >>> Piece(0, 0.0, 2.0, 2.0, 1.0, 0.0).cost(CostModel(alpha=1, beta=3))
        5.0
        """
        if not isinstance(model, CostModel):
            raise TypeError(f"model must be a CostModel, got {type(model).__name__}")
        return float(model.path_cost(self.sweep_length, self.deadhead_length, self.turning))


# ---------------------------------------------------------------------------
# cumulative profile of the tour
# ---------------------------------------------------------------------------


class _Profile:
    """Cumulative quantities along the tour, evaluated at arbitrary arc lengths.

    Every cumulative quantity is stored per vertex twice, excluding (``*L``) and
    including (``*R``) the jump at the vertex (a turn), plus a per-segment rate.
    A piece ``[s, e]`` then has value ``V_L(e) - V_R(s)``: the jumps at vertices
    strictly inside it.
    """

    def __init__(self, tour: Tour, model: CostModel):
        c = tour.coords
        n = len(c) - 1
        seg = tour.segment_lengths
        self.n = n
        self.coords = c
        self.seg = seg
        self.S = np.concatenate([[0.0], np.cumsum(seg)])
        self.T = float(self.S[-1])
        sw = tour.sweeping
        # turn between consecutive non-degenerate segments, at the vertex where the
        # later one starts (turning_angles skips zero-length segments the same way)
        turn = np.zeros(n + 1)
        kept = np.flatnonzero(seg > 1e-12)
        if len(kept) >= 2:
            turn[kept[1:]] = turning_angles(c)
        self.turn_at = turn
        w = np.where(sw, model.alpha, model.beta).astype(float)
        self.w = np.concatenate([w, [0.0]])  # rate 0 past the end
        # interleaved breakpoints [CL_0, CR_0, CL_1, CR_1, ...]: non-decreasing
        incr = np.empty(2 * n + 1)
        incr[0::2] = model.turn_cost * turn
        incr[1::2] = w * seg
        self.bp = np.concatenate([[0.0], np.cumsum(incr)])
        self.CL = self.bp[0::2]
        self.CR = self.bp[1::2]
        # sweeping / non-sweeping length (rate, V_L, V_R)
        swl = np.concatenate([[0.0], np.cumsum(np.where(sw, seg, 0.0))])
        nsl = np.concatenate([[0.0], np.cumsum(np.where(sw, 0.0, seg))])
        self.q_sweep = (np.concatenate([sw.astype(float), [0.0]]), swl, swl)
        self.q_dead = (np.concatenate([(~sw).astype(float), [0.0]]), nsl, nsl)
        # maximal sweeping runs [a_r, b_r] of positive length
        pos = sw & (seg > 0)
        edges = np.diff(np.concatenate([[0], pos.astype(np.int8), [0]]))
        first = np.flatnonzero(edges == 1)
        last = np.flatnonzero(edges == -1)  # one past the run's last segment
        a, b = self.S[first], self.S[last]
        # runs separated only by zero-length gaps are one run
        keep = np.concatenate([[True], a[1:] > b[:-1]])
        self.run_a = a[keep]
        self.run_b = np.concatenate([b[np.flatnonzero(keep)[1:] - 1], b[-1:]]) if len(a) else b
        self.a0 = float(self.run_a[0]) if len(self.run_a) else 0.0
        self.b_last = float(self.run_b[-1]) if len(self.run_b) else 0.0
        self.snap_tol = 4e-12 * max(self.T, 1.0)  # > the 1e-12 turning_angles ignores
        self.seg_ext = np.concatenate([seg, [0.0]])
        self.invw = np.where(self.w > 0, 1.0 / np.where(self.w > 0, self.w, 1.0), 0.0)

    # -- evaluation (vectorised; np.clip is avoided: its overhead dominates small arrays)
    def _seg_R(self, p):
        j = np.searchsorted(self.S, p, side="right") - 1
        return np.minimum(np.maximum(j, 0), self.n)

    def _at_R(self, rate, VR, p):
        j = self._seg_R(p)
        return VR[j] + rate[j] * (p - self.S[j])

    def _at_L(self, rate, VL, VR, x):
        j = np.minimum(np.searchsorted(self.S, x, side="left"), self.n)
        on = self.S[j] == x
        jm = np.maximum(j - 1, 0)
        return np.where(on, VL[j], VR[jm] + rate[jm] * (x - self.S[jm]))

    def cost_R(self, p):
        return self._at_R(self.w, self.CR, p)

    def cost_L(self, x):
        return self._at_L(self.w, self.CL, self.CR, x)

    def quantity(self, q, s, e):
        rate, VL, VR = q
        return self._at_L(rate, VL, VR, e) - self._at_R(rate, VR, s)

    def reach(self, v):
        """Largest arc length x with ``cost_L(x) <= v``, for v >= 0 (vectorised)."""
        idx = np.searchsorted(self.bp, v, side="right") - 1
        j = idx >> 1
        # odd idx: inside segment j (past the turn at its start); at j == n the rate is 0
        dx = np.minimum((v - self.CR[j]) * self.invw[j], self.seg_ext[j])
        return self.S[j] + (idx & 1) * dx

    def snap(self, x):
        """Move cuts within rounding of a vertex onto it, so that no piece ends a
        hair past a vertex (its turn would count, its last sliver carry no heading)."""
        jr = np.minimum(np.searchsorted(self.S, x), self.n)
        jl = np.maximum(jr - 1, 0)
        x = np.where(np.abs(self.S[jr] - x) <= self.snap_tol, self.S[jr], x)
        return np.where(np.abs(x - self.S[jl]) <= self.snap_tol, self.S[jl], x)

    def trim_end(self, c):
        """Last sweeping point of a piece cut at c (-inf when none)."""
        r = np.searchsorted(self.run_a, c, side="left") - 1
        b = np.where(r >= 0, self.run_b[np.maximum(r, 0)], -np.inf)
        return np.minimum(c, b)

    def next_start(self, c):
        """First sweeping point of the piece after a cut at c (+inf when none)."""
        r = np.searchsorted(self.run_b, c, side="right")
        a = np.where(r < len(self.run_a), self.run_a[np.minimum(r, len(self.run_a) - 1)], np.inf)
        return np.maximum(c, a)

    def piece_cost(self, s, e):
        """Trimmed cost of the pieces ``[s, e]`` (0 where empty)."""
        s = np.asarray(s, float)
        e = np.asarray(e, float)
        ok = s < e
        ss = np.where(ok, s, 0.0)
        ee = np.where(ok, e, 0.0)
        return np.where(ok, self.cost_L(ee) - self.cost_R(ss), 0.0)

    def point(self, s):
        """Coordinates at arc lengths s, shape (m, 2)."""
        s = np.atleast_1d(np.asarray(s, float))
        j = np.minimum(np.maximum(np.searchsorted(self.S, s, side="right") - 1, 0), self.n - 1)
        L = self.seg[j]
        t = np.where(L > 0, (s - self.S[j]) / np.where(L > 0, L, 1.0), 0.0)
        t = np.minimum(np.maximum(t, 0.0), 1.0)[:, None]
        return self.coords[j] * (1 - t) + self.coords[j + 1] * t

    def bounds_of(self, cuts):
        """Trimmed starts and ends of the pieces between cuts, shape (..., k)."""
        cuts = np.asarray(cuts, float)
        shape = cuts.shape[:-1]
        lo = np.concatenate([np.full(shape + (1,), self.a0), cuts], axis=-1)
        hi = np.concatenate([cuts, np.full(shape + (1,), self.b_last)], axis=-1)
        return self.next_start(lo), self.trim_end(hi)


# ---------------------------------------------------------------------------
# input checks
# ---------------------------------------------------------------------------


def _check_common(tour, n_robots, cost_model):
    if not isinstance(tour, Tour):
        raise TypeError(f"tour must be a planners.plan.Tour, got {type(tour).__name__}")
    if isinstance(n_robots, bool) or not isinstance(n_robots, Integral):
        raise TypeError(f"n_robots must be an int, got {type(n_robots).__name__}")
    if n_robots < 1:
        raise ValueError(f"n_robots must be >= 1, got {n_robots}")
    if not isinstance(cost_model, CostModel):
        raise TypeError(f"cost_model must be a CostModel, got {type(cost_model).__name__}")
    if len(tour.coords) < 2:
        raise ValueError("tour has fewer than 2 vertices; there is nothing to split")
    if not np.isfinite(tour.coords).all():
        raise ValueError(
            "tour.coords contains NaN or infinite values; build the tour from finite coordinates"
        )
    if not (tour.sweeping & (tour.segment_lengths > 0)).any():
        raise ValueError(
            "tour has no sweeping segment of positive length; mark the first traversal of each "
            "path as sweeping (Tour.sweeping) before splitting"
        )


def straight_approach(starts) -> Approach:
    """Approach by straight lines from each start (distances and paths).

    Parameters
    ----------
    starts : array_like, shape (k, 2)
        Robot start positions.

    Returns
    -------
    callable
        ``approach(points) -> (lengths (k, m), path(i, j) -> LineString)``.

    Examples
    --------
    >>> lengths, path = straight_approach([(0, 0), (3, 0)])(np.array([[3.0, 4.0]]))
    >>> lengths.ravel().tolist(), path(0, 0).length
    ([5.0, 4.0], 5.0)
    """
    st = np.asarray(starts, dtype=float)
    if st.ndim != 2 or st.shape[1] != 2 or not np.isfinite(st).all():
        raise ValueError(f"starts must be a finite (k, 2) array, got shape {st.shape}")

    def approach(points):
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        d = pts[None, :, :] - st[:, None, :]
        lengths = np.hypot(d[..., 0], d[..., 1])

        def path(i, j):
            return LineString([st[i], pts[j]])

        return lengths, path

    return approach


class _Approach:
    """Validated wrapper: approach costs (beta * length) at arc lengths."""

    def __init__(self, fn, prof: _Profile, k: int, beta: float):
        self.fn, self.prof, self.k, self.beta = fn, prof, k, beta

    def call(self, pts):
        out = self.fn(pts)
        if not (isinstance(out, tuple) and len(out) == 2 and callable(out[1])):
            raise TypeError(
                "approach(points) must return (lengths, path) with path(i, j) -> LineString"
            )
        lengths = np.asarray(out[0], dtype=float)
        if lengths.shape != (self.k, len(pts)):
            raise ValueError(
                f"approach(points) returned lengths of shape {lengths.shape}; "
                f"expected ({self.k}, {len(pts)})"
            )
        if not np.isfinite(lengths).all() or (lengths < 0).any():
            raise ValueError(
                "approach(points) returned negative or non-finite lengths; start positions "
                "must reach the tour (check that they lie in the free space)"
            )
        return lengths, out[1]

    def cost(self, robots, s):
        """beta * approach length of robots[i] to arc length s[i] (0 for s = inf)."""
        s = np.asarray(s, float)
        fin = np.isfinite(s)
        out = np.zeros(s.shape)
        if fin.any():
            lengths, _ = self.call(self.prof.point(s[fin]))
            rob = np.broadcast_to(np.asarray(robots), s.shape)[fin]
            # a team of different speeds weighs each robot's approach by its own beta
            beta = self.beta if np.ndim(self.beta) == 0 else self.beta[rob]
            out[fin] = beta * lengths[rob, np.arange(fin.sum())]
        return out


# ---------------------------------------------------------------------------
# the cut without start positions: exact
# ---------------------------------------------------------------------------


def _evaluate(prof: _Profile, cuts, order=None, appr: _Approach | None = None):
    """Cost of every piece for cuts of shape (..., k-1): array (..., k)."""
    s, e = prof.bounds_of(cuts)
    work = s < e  # also False where s is +inf (nothing left)
    f = prof.piece_cost(np.where(work, s, 0.0), np.where(work, e, 0.0))
    if appr is not None:
        robots = np.broadcast_to(np.asarray(order), s.shape)
        f = f + appr.cost(robots, np.where(work, s, np.inf))
    return np.where(work, f, 0.0)


def _greedy(prof: _Profile, M, k, order=None, appr: _Approach | None = None):
    """Greedy cut for each makespan in M: each piece as long as the budget allows.

    Returns cuts (G, k-1), per-piece costs (G, k) and feasibility (G,).

    Why the greedy is exact without approaches: a piece's cost ``f(s, e)`` is
    non-decreasing in e and non-increasing in s, and where the next piece starts
    (``next_start``) is non-decreasing in the cut. By induction the greedy's
    i-th cut is at least as far along the tour as the i-th cut of any cut whose
    pieces all cost <= M: if greedy cut i-1 >= other cut i-1, the greedy's piece
    i starts no earlier, so the other's piece i fits the budget from the
    greedy's start too, and the greedy, taking the farthest reach, gets at least
    as far. Hence if any cut with makespan M covers the tour, the greedy does,
    and the smallest M for which it succeeds is the optimum. With approaches a
    piece's cost is no longer monotone in its start and the greedy is a heuristic.
    """
    M = np.atleast_1d(np.asarray(M, float))
    G = len(M)
    cuts = np.empty((G, max(k - 1, 0)))
    A = np.zeros((G, k))  # approach costs, kept so that each start is routed once
    prev = np.full(G, prof.a0)
    for i in range(k - 1):
        s = prof.next_start(prev)
        live = s < np.inf
        sv = np.where(live, s, prof.b_last)
        if appr is not None:
            a = A[:, i] = appr.cost(np.full(G, order[i]), np.where(live, s, np.inf))
            # a robot too far away for the budget stays idle; the next one takes over
            take = live & (a <= M)
            budget = np.maximum(M - a, 0.0)
        else:
            take, budget = live, M
        x = np.minimum(prof.reach(prof.cost_R(sv) + budget), prof.b_last)
        prev = np.where(take, np.maximum(x, prev), prev)
        cuts[:, i] = prev
    cuts = np.maximum.accumulate(prof.snap(cuts), axis=1) if k > 1 else cuts
    costs = _evaluate(prof, cuts)
    if appr is not None:
        s, e = prof.bounds_of(cuts)
        work = s < e
        A[:, -1] = appr.cost(np.full(G, order[k - 1]), np.where(work[:, -1], s[:, -1], np.inf))
        costs = np.where(work, costs + A, 0.0)
    # the earlier pieces keep to the budget by construction (up to the vertex snap)
    slack = 2.0 * prof.snap_tol * float(prof.w.max())
    feas = costs[:, -1] <= M * (1 + 1e-12) + slack
    return cuts, costs, feas


def _lower_bound(prof: _Profile, k: int) -> float:
    """A valid lower bound on the optimal makespan without approaches (narrows the search).

    The k costs sum to the trimmed tour cost less what the k-1 cuts drop, and a
    cut drops at most one link between sweeping runs (with the turns at its
    ends) or one turn: so k*M >= total - (the k-1 largest of those).
    """
    if k < 2:
        return 0.0
    total = float(prof.cost_L(prof.b_last) - prof.cost_R(prof.a0))
    gaps = prof.cost_R(prof.run_a[1:]) - prof.cost_L(prof.run_b[:-1])
    drops = np.concatenate([gaps, np.diff(prof.bp)[0::2]])
    top = np.partition(drops, len(drops) - (k - 1))[-(k - 1) :] if len(drops) >= k - 1 else drops
    return max(0.0, (total - float(top.sum())) / k) * (1 - 1e-12)


def _search(prof, k, init_cuts, order=None, appr=None, *, rel_tol=_BISECT_REL, n_cand=_CANDIDATES):
    """Smallest makespan the greedy achieves: bisection in rounds of candidates.

    ``init_cuts`` is any cut; its makespan bounds the search. Returns
    (makespan, cuts) of the best cut found.
    """
    init_cuts = np.asarray(init_cuts, float)
    best_m = float(_evaluate(prof, init_cuts, order, appr).max())
    best_c = init_cuts
    lo, hi = (_lower_bound(prof, k) if appr is None else 0.0), best_m
    while hi - lo > rel_tol * hi:
        M = lo + (hi - lo) * np.arange(1, n_cand + 1) / (n_cand + 1)
        cuts, costs, feas = _greedy(prof, M, k, order, appr)
        mk = costs.max(axis=1)
        j = int(np.argmin(mk))
        if mk[j] < best_m:
            best_m, best_c = float(mk[j]), cuts[j]
        if feas.any():
            first = int(np.argmax(feas))
            lo = float(M[first - 1]) if first > 0 else lo
            hi = min(best_m, float(M[first]))
        else:
            lo = float(M[-1])
        hi = min(hi, best_m)
    return best_m, best_c


def _pair_sweeps(
    prof, cuts, k, order=None, appr=None, *, max_sweeps=6, rel_tol=1e-9, even=False, n_cand=16
):
    """Local search: re-split adjacent pairs of pieces, never raising their max.

    Red-black order, so that the pairs of one half-sweep are disjoint and all
    are searched at once (a bisection on the pair's makespan with a 2-piece
    greedy, in rounds of candidates). A move is taken when it lowers the pair's
    max or, with ``even``, when it raises the pair's min without raising its max
    (for an optimal cut whose slack is to be shared).
    """
    cuts = np.array(cuts, float)
    if k < 2:
        return cuts
    order = None if order is None else np.asarray(order)
    G = n_cand
    for _ in range(max_sweeps):
        changed = False
        for parity in (0, 1):
            i = np.arange(parity, k - 1, 2)  # cut i separates pieces i and i+1
            if len(i) == 0:
                continue
            full = np.concatenate([[prof.a0], cuts, [prof.b_last]])
            lo_c, hi_c = full[i][:, None], full[i + 2][:, None]
            cur = _evaluate(prof, cuts, order, appr)
            m0 = np.maximum(cur[i], cur[i + 1])
            s = prof.next_start(lo_c)
            sv = np.where(s < np.inf, s, prof.b_last)
            e2 = prof.trim_end(hi_c)
            a_l = np.zeros_like(sv)
            if appr is not None:
                a_l = appr.cost(order[i][:, None], s)
            base = prof.cost_R(sv)
            lo, hi = np.zeros(len(i)), m0.copy()
            m_lo = np.minimum(cur[i], cur[i + 1])
            best_x, best_m, best_lo = cuts[i].copy(), m0.copy(), m_lo.copy()
            for _ in range(12):
                if (hi - lo <= rel_tol * np.maximum(hi, 1e-300)).all():
                    break
                M = lo[:, None] + (hi - lo)[:, None] * np.arange(1, G + 1) / (G + 1)
                x = np.minimum(prof.reach(base + np.maximum(M - a_l, 0.0)), hi_c)
                x = np.where(M >= a_l, np.maximum(x, lo_c), lo_c)
                x = prof.snap(x)
                e1, s2 = prof.trim_end(x), prof.next_start(x)
                w1, w2 = sv < e1, s2 < e2
                left = np.where(
                    w1, prof.piece_cost(np.where(w1, sv, 0.0), np.where(w1, e1, 0.0)) + a_l, 0.0
                )
                right = prof.piece_cost(np.where(w2, s2, 0.0), np.where(w2, e2, 0.0))
                if appr is not None:
                    right = right + appr.cost(
                        np.broadcast_to(order[i + 1][:, None], s2.shape), np.where(w2, s2, np.inf)
                    )
                right = np.where(w2, right, 0.0)
                m = np.maximum(left, right)
                j = np.argmin(m, axis=1)
                r = np.arange(len(i))
                mlo = np.minimum(left, right)[r, j]
                if even:
                    better = (m[r, j] <= m0 * (1 + 1e-12)) & (mlo > best_lo)
                else:
                    better = m[r, j] < best_m
                best_x = np.where(better, x[r, j], best_x)
                best_m = np.where(better, m[r, j], best_m)
                best_lo = np.where(better, mlo, best_lo)
                ok = m <= M * (1 + 1e-12)
                any_ok = ok.any(axis=1)
                first = np.argmax(ok, axis=1)
                new_hi = np.where(any_ok, M[r, first], hi)
                new_lo = np.where(
                    any_ok, np.where(first > 0, M[r, np.maximum(first - 1, 0)], lo), M[:, -1]
                )
                lo, hi = new_lo, np.minimum(new_hi, best_m)
            tol = 1e-12 * np.maximum(m0, 1.0)
            if even:
                gain = (best_m <= m0 + tol) & (best_lo > m_lo + 1e-9 * np.maximum(m0, 1.0))
            else:
                gain = best_m < m0 - tol
            if gain.any():
                changed = True
                cuts[i[gain]] = best_x[gain]
                cuts = np.maximum.accumulate(cuts)
        if not changed:
            break
    return cuts


def _quantile_cuts(prof: _Profile, k: int) -> np.ndarray:
    """The paper's initial state: cuts at equal shares of the trimmed tour cost.

    Every piece then costs at most total/k (trimming only drops cost).
    """
    c0, c1 = float(prof.cost_R(prof.a0)), float(prof.cost_L(prof.b_last))
    q = np.minimum(prof.reach(c0 + (c1 - c0) * np.arange(1, k) / k), prof.b_last)
    return np.maximum.accumulate(np.maximum(q, prof.a0))


def _balance(prof, rprof, cuts_left, k, makespan):
    """Spread the slack of an optimal cut: equal-cost cuts clamped into the optimal range.

    The left-to-right greedy gives the latest position of each cut of any cut
    with this makespan, the greedy on the reversed tour the earliest one.
    """
    if k < 2:
        return cuts_left
    rc, _, rfeas = _greedy(rprof, [makespan * (1 + 1e-12)], k)
    if not rfeas[0]:
        return cuts_left
    earliest = np.sort(prof.T - rc[0])
    lo, hi = np.minimum(earliest, cuts_left), np.maximum(earliest, cuts_left)
    quant = _quantile_cuts(prof, k)
    cand = np.maximum.accumulate(np.minimum(np.maximum(quant, lo), hi))
    if _evaluate(prof, cand).max() <= makespan * (1 + 1e-12):
        return cand
    return cuts_left


# ---------------------------------------------------------------------------
# start positions: assignment
# ---------------------------------------------------------------------------


def _perfect_matching(allowed: np.ndarray):
    """Kuhn's augmenting paths on a k x k boolean matrix; row -> column or None."""
    k = allowed.shape[0]
    adj = [np.flatnonzero(allowed[r]).tolist() for r in range(k)]
    col_of = [-1] * k  # row matched to each column
    row_of = [-1] * k

    def augment(r, seen):
        for c in adj[r]:
            if not seen[c]:
                seen[c] = True
                if col_of[c] < 0 or augment(col_of[c], seen):
                    col_of[c] = r
                    row_of[r] = c
                    return True
        return False

    for r in range(k):
        for c in adj[r]:  # greedy start: cheap and usually nearly complete
            if col_of[c] < 0:
                col_of[c], row_of[r] = r, c
                break
    for r in range(k):
        if row_of[r] < 0 and not augment(r, [False] * k):
            return None
    return np.asarray(row_of)


def _bottleneck_assignment(C: np.ndarray) -> np.ndarray:
    """Assignment row -> column minimising the largest chosen entry of C (k x k).

    Binary search over the distinct entries of C with a perfect-matching test.
    """
    lb = max(C.min(axis=1).max(), C.min(axis=0).max())
    vals = np.unique(C[C >= lb])
    lo, hi = 0, len(vals) - 1
    best = _perfect_matching(C <= vals[hi])
    while lo < hi:
        mid = (lo + hi) // 2
        m = _perfect_matching(C <= vals[mid])
        if m is None:
            lo = mid + 1
        else:
            hi, best = mid, m
    return best


def _assign(prof, appr, cuts, k):
    """Robot order along the tour minimising the makespan for fixed cuts."""
    s, e = prof.bounds_of(cuts)
    work = np.isfinite(s) & (s < e)
    f = prof.piece_cost(np.where(work, s, 0.0), np.where(work, e, 0.0))
    C = np.zeros((k, k))
    if work.any():
        lengths, _ = appr.call(prof.point(s[work]))
        C[:, work] = appr.beta * lengths + f[work][None, :]
    piece_of = _bottleneck_assignment(C)  # robot -> piece
    order = np.empty(k, dtype=int)
    order[piece_of] = np.arange(k)
    return order


def _alternate(best, order, rounds: int, search, assign, evaluate):
    """Alternate the cut for a fixed robot order (``search(order, cuts) -> (makespan, cuts)``)
    and the assignment for fixed cuts (``assign(cuts) -> order``) while either helps;
    ``best`` is ``(makespan, order, cuts)``, ``order`` the order the first cut starts from."""
    for _ in range(rounds):
        mk, cuts = search(order, best[2])
        improved = False
        if mk < best[0] * (1 - 1e-12):
            best = (mk, order, cuts)
            improved = True
        new_order = assign(best[2])
        mk2 = evaluate(new_order, best[2])
        if mk2 < best[0] * (1 - 1e-12):
            best = (mk2, new_order, best[2])
            improved = True
        order = best[1]
        if not improved:
            break
    return best


def _with_starts(prof, appr, k, cuts0, improve):
    def evaluate(order, cuts):
        return float(_evaluate(prof, cuts, order, appr).max())

    order = _assign(prof, appr, cuts0, k)
    best = (evaluate(order, cuts0), order, np.asarray(cuts0, float))
    # one robot sweeping everything is always a candidate: a bound on the result
    a = appr.cost(np.arange(k), np.full(k, prof.a0))
    one = np.concatenate([[int(np.argmin(a))], np.delete(np.arange(k), int(np.argmin(a)))])
    all_cuts = np.full(k - 1, prof.b_last)
    mk = evaluate(one, all_cuts)
    if mk < best[0]:
        best = (mk, one, all_cuts)
    # a heuristic here, so a looser tolerance and wider rounds (fewer approach calls)
    best = _alternate(best, order, 12 if improve else 1,
                      lambda o, c: _search(prof, k, c, o, appr, rel_tol=1e-6, n_cand=16),
                      lambda c: _assign(prof, appr, c, k), evaluate)
    if improve:
        cuts = _pair_sweeps(prof, best[2], k, best[1], appr, max_sweeps=3, rel_tol=1e-6, n_cand=8)
        mk = evaluate(best[1], cuts)
        if mk <= best[0]:
            best = (mk, best[1], cuts)
    return best[1], best[2]


# ---------------------------------------------------------------------------
# a team of different speeds: one cost profile per speed, and the robot order
# ---------------------------------------------------------------------------

#: Distinct robot orders searched exhaustively (every team of k <= 6 has at most 6! = 720).
EXACT_ORDERS = 720
#: With start positions, the heuristic starts from each of up to this many orders of the speeds.
STARTS_ORDERS = 30


def speed_models(cost_model: CostModel, speeds) -> list[CostModel]:
    """Each robot's cost model: the team's lengths at the robot's own speed.

    A robot of speed v drives a length L in L / v, so its model weighs lengths
    by ``alpha / v`` and ``beta / v`` and keeps ``turn_cost`` (turning in place
    takes as long whatever the speed). With the default length model this is
    ``CostModel.time(v)``: a piece then costs its driving time ``C_i / v_i``.

    Examples
    --------
    >>> [m.alpha for m in speed_models(CostModel(), [1.0, 0.5])]
    [1.0, 2.0]
    """
    return [CostModel(cost_model.alpha / v, cost_model.beta / v, cost_model.turn_cost) for v in speeds]


class _Team:
    """The tour's cost profiles for a team: robots of one speed share one profile.

    Everything that is geometry (sweeping runs, trimming, points, snapping) is
    the same for every robot and comes from ``geo``; costs and reaches go
    through the profile of the robot that drives the piece.
    """

    def __init__(self, tour: Tour, models: list[CostModel], speeds):
        self.speeds = np.asarray(speeds, float)
        index: dict[tuple, int] = {}
        self.profs: list[_Profile] = []
        self.cls = np.empty(len(models), dtype=int)  # robot -> profile
        for r, m in enumerate(models):
            key = (m.alpha, m.beta, m.turn_cost)
            if key not in index:
                index[key] = len(self.profs)
                self.profs.append(_Profile(tour, m))
            self.cls[r] = index[key]
        self.geo = self.profs[0]
        self.betas = np.array([m.beta for m in models])
        self.slack = 2.0 * self.geo.snap_tol * max(float(p.w.max()) for p in self.profs)

    def _per_robot(self, robots, fn, *arrays):
        arrays = np.broadcast_arrays(*(np.asarray(a, float) for a in arrays))
        cls = self.cls[np.broadcast_to(np.asarray(robots), arrays[0].shape)]
        out = np.zeros(arrays[0].shape)
        for c, prof in enumerate(self.profs):
            m = cls == c
            if m.any():
                out[m] = fn(prof, *(a[m] for a in arrays))
        return out

    def piece_cost(self, robots, s, e):
        return self._per_robot(robots, _Profile.piece_cost, s, e)

    def reach(self, robots, s, budget):
        """Farthest arc length robot ``robots`` reaches from s with ``budget``."""
        return self._per_robot(robots, lambda p, s, b: p.reach(p.cost_R(s) + b), s, budget)


def _team_evaluate(team: _Team, cuts, orders, appr: _Approach | None = None):
    """Cost of every piece (..., k) for cuts (..., k-1), piece i driven by ``orders[..., i]``."""
    geo = team.geo
    s, e = geo.bounds_of(cuts)
    work = s < e
    orders = np.broadcast_to(np.asarray(orders), s.shape)
    f = team.piece_cost(orders, np.where(work, s, 0.0), np.where(work, e, 0.0))
    if appr is not None:
        f = f + appr.cost(orders, np.where(work, s, np.inf))
    return np.where(work, f, 0.0)


def _team_greedy(team: _Team, M, orders, appr: _Approach | None = None):
    """The greedy cut of :func:`_greedy`, one makespan and one robot order per row.

    ``M`` (G,), ``orders`` (G, k). Each robot's piece cost is non-decreasing in
    its end and non-increasing in its start whatever its speed, so the proof in
    :func:`_greedy` holds row by row: without approaches the greedy is exact
    for each order.
    """
    geo = team.geo
    M = np.asarray(M, float)
    G, k = orders.shape
    cuts = np.empty((G, k - 1))
    prev = np.full(G, geo.a0)
    for i in range(k - 1):
        s = geo.next_start(prev)
        live = s < np.inf
        sv = np.where(live, s, geo.b_last)
        if appr is not None:
            a = appr.cost(orders[:, i], np.where(live, s, np.inf))
            take, budget = live & (a <= M), np.maximum(M - a, 0.0)
        else:
            take, budget = live, M
        x = np.minimum(team.reach(orders[:, i], sv, budget), geo.b_last)
        prev = np.where(take, np.maximum(x, prev), prev)
        cuts[:, i] = prev
    cuts = np.maximum.accumulate(geo.snap(cuts), axis=1) if k > 1 else cuts
    costs = _team_evaluate(team, cuts, orders, appr)
    feas = costs[:, -1] <= M * (1 + 1e-12) + team.slack
    return cuts, costs, feas


def _share_cuts(team: _Team, orders) -> np.ndarray:
    """Cuts at shares of the (first profile's) tour cost proportional to each robot's speed."""
    geo = team.geo
    w = team.speeds[orders]
    share = np.cumsum(w, axis=-1)[..., :-1] / w.sum(axis=-1, keepdims=True)
    c0, c1 = float(geo.cost_R(geo.a0)), float(geo.cost_L(geo.b_last))
    q = np.minimum(geo.reach(c0 + (c1 - c0) * share), geo.b_last)
    return np.maximum.accumulate(np.maximum(q, geo.a0), axis=-1)


def _team_search(team: _Team, orders, init_cuts, appr=None, *, rel_tol=_BISECT_REL, n_cand=_CANDIDATES):
    """Smallest makespan over the robot orders (P, k): one bisection for all of them.

    Without approaches each order's greedy is feasible exactly from its optimal
    makespan up, so "some order is feasible at M" is monotone in M and the
    search finds the minimum over the orders of each order's exact optimum.
    Returns ``(makespan, order, cuts)``.
    """
    orders = np.asarray(orders)
    P = len(orders)
    init = _team_evaluate(team, init_cuts, orders, appr).max(axis=-1)
    j = int(np.argmin(init))
    best = (float(init[j]), orders[j], np.asarray(init_cuts, float)[j])
    lo, hi = 0.0, best[0]
    rows = np.repeat(orders, n_cand, axis=0)
    while hi - lo > rel_tol * hi:
        M = lo + (hi - lo) * np.arange(1, n_cand + 1) / (n_cand + 1)
        cuts, costs, feas = _team_greedy(team, np.tile(M, P), rows, appr)
        mk = costs.max(axis=1)
        j = int(np.argmin(mk))
        if mk[j] < best[0]:
            best = (float(mk[j]), rows[j], cuts[j])
        ok = feas.reshape(P, n_cand).any(axis=0)
        if ok.any():
            first = int(np.argmax(ok))
            lo = float(M[first - 1]) if first > 0 else lo
            hi = float(M[first])
        else:
            lo = float(M[-1])
        hi = min(hi, best[0])
    return best


def _class_orders(cls: np.ndarray):
    """Every distinct sequence of the robots' speed classes (a multiset's permutations)."""
    counts = np.bincount(cls)
    k = len(cls)
    out, seq = [], []

    def rec():
        if len(seq) == k:
            out.append(list(seq))
            return
        for c in range(len(counts)):
            if counts[c]:
                counts[c] -= 1
                seq.append(c)
                rec()
                seq.pop()
                counts[c] += 1

    rec()
    return out


def _n_class_orders(cls: np.ndarray) -> int:
    n = math.factorial(len(cls))
    for c in np.bincount(cls):
        n //= math.factorial(int(c))
    return n


def _robots_in(cls: np.ndarray, seq) -> list[int]:
    """Robot order for a sequence of classes: robots of one class in index order."""
    queue = {c: [int(r) for r in np.flatnonzero(cls == c)] for c in set(cls.tolist())}
    return [queue[c].pop(0) for c in seq]


def _team_order_search(team: _Team, k: int):
    """The robot order and cut of least makespan; exact up to :data:`EXACT_ORDERS` distinct orders.

    Above it, a local search over orders: from the slowest-first and
    fastest-first orders, the best of all swaps of two robots of different
    speeds (each order with its exact cut), until no swap helps.
    Returns ``(makespan, order, cuts)``.
    """
    cls = team.cls
    if _n_class_orders(cls) <= EXACT_ORDERS:
        orders = np.array([_robots_in(cls, seq) for seq in _class_orders(cls)])
        return _team_search(team, orders, _share_cuts(team, orders))
    by_speed = np.argsort(-team.speeds, kind="stable")  # fastest first
    starts = np.array([by_speed[::-1], by_speed])
    best = _team_search(team, starts, _share_cuts(team, starts))
    for _ in range(4 * k):
        o = best[1]
        nb = [np.array([*o[:a], o[b], *o[a + 1:b], o[a], *o[b + 1:]])
              for a in range(k) for b in range(a + 1, k) if cls[o[a]] != cls[o[b]]]
        if not nb:
            break
        nb = np.array(nb)
        cand = _team_search(team, nb, _share_cuts(team, nb))
        if not cand[0] < best[0] * (1 - 1e-9):
            break
        best = cand
    return best


def _team_balance(team: _Team, rteam: _Team, cuts, order, makespan):
    """Spread the slack of an optimal cut (as :func:`_balance`): speed-share cuts clamped
    between the earliest (greedy on the reversed tour) and latest (greedy) optimal cuts."""
    k = len(order)
    if k < 2:
        return cuts
    M = np.array([makespan * (1 + 1e-12)])
    latest, _, feas = _team_greedy(team, M, np.asarray(order)[None, ::1])
    rc, _, rfeas = _team_greedy(rteam, M, np.asarray(order)[None, ::-1])
    if not (feas[0] and rfeas[0]):
        return cuts
    earliest = np.sort(team.geo.T - rc[0])
    lo, hi = np.minimum(earliest, latest[0]), np.maximum(earliest, latest[0])
    cand = np.maximum.accumulate(np.minimum(np.maximum(_share_cuts(team, np.asarray(order)), lo), hi))
    if _team_evaluate(team, cand, order).max() <= makespan * (1 + 1e-12):
        return cand
    return cuts


def _team_assign(team: _Team, appr: _Approach, cuts, k: int) -> np.ndarray:
    """Robot order minimising the makespan for fixed cuts: a bottleneck assignment on
    each robot's own cost of each piece (approach and piece at its speed)."""
    geo = team.geo
    s, e = geo.bounds_of(cuts)
    work = np.isfinite(s) & (s < e)
    C = np.zeros((k, k))
    if work.any():
        lengths, _ = appr.call(geo.point(s[work]))
        rob = np.repeat(np.arange(k)[:, None], int(work.sum()), axis=1)
        f = team.piece_cost(rob, np.broadcast_to(s[work], rob.shape), np.broadcast_to(e[work], rob.shape))
        C[:, work] = team.betas[:, None] * lengths + f
    piece_of = _bottleneck_assignment(C)
    order = np.empty(k, dtype=int)
    order[piece_of] = np.arange(k)
    return order


def _team_with_starts(team: _Team, appr: _Approach, k: int, order0, cuts0, improve: bool):
    """:func:`_with_starts` for a team of different speeds: alternate the cut for a fixed
    order and the bottleneck assignment for fixed cuts (a heuristic, as there)."""
    geo = team.geo

    def evaluate(order, cuts):
        return float(_team_evaluate(team, cuts, order, appr).max())

    cands = [np.asarray(order0), _team_assign(team, appr, cuts0, k)]
    best = min(((evaluate(o, cuts0), o, np.asarray(cuts0, float)) for o in cands), key=lambda b: b[0])
    # one robot sweeping everything: the one that finishes first alone
    all_cuts = np.full(k - 1, geo.b_last)
    for r in range(k):
        one = np.concatenate([[r], np.delete(np.arange(k), r)])
        mk = evaluate(one, all_cuts)
        if mk < best[0]:
            best = (mk, one, all_cuts)
    best = _alternate(best, best[1], 12 if improve else 1,
                      lambda o, c: _team_search(team, np.asarray(o)[None], c[None], appr, rel_tol=1e-6)[::2],
                      lambda c: _team_assign(team, appr, c, k), evaluate)
    if improve:
        # the local search on the cut points, then a new assignment for them, while it helps
        for _ in range(3):
            cuts = _team_pair_sweeps(team, best[2], best[1], appr)
            mk = evaluate(best[1], cuts)
            if mk <= best[0]:
                best = (mk, best[1], cuts)
            new_order = _team_assign(team, appr, best[2], k)
            mk2 = evaluate(new_order, best[2])
            if not mk2 < best[0] * (1 - 1e-12):
                break
            best = (mk2, new_order, best[2])
    return best[1], best[2]


def _team_pair_sweeps(team: _Team, cuts, order, appr: _Approach, *, max_sweeps: int = 3, n_grid: int = 24,
                      zooms: int = 4):
    """Local search on the cut points with approaches: re-split each adjacent pair of pieces.

    For cut i (between pieces i and i+1) a grid of positions between its neighbours is tried
    at once, then a finer grid around the best, several times; a move is taken when it lowers
    the larger of the two pieces' costs (so the makespan never rises). Sweeps repeat while
    some move helps.
    """
    geo = team.geo
    cuts = np.array(cuts, float)
    k = len(order)
    order = np.asarray(order)
    for _ in range(max_sweeps):
        changed = False
        for i in range(k - 1):
            full = np.concatenate([[geo.a0], cuts, [geo.b_last]])
            lo, hi = float(full[i]), float(full[i + 2])
            if not hi > lo:
                continue
            cur = _team_evaluate(team, cuts, order, appr)
            best_m, best_x = max(cur[i], cur[i + 1]), cuts[i]
            a, b = lo, hi
            for _ in range(zooms):
                xs = np.linspace(a, b, n_grid)
                trial = np.repeat(cuts[None], n_grid, axis=0)
                trial[:, i] = xs
                trial = np.maximum.accumulate(geo.snap(trial), axis=1)
                c = _team_evaluate(team, trial, order, appr)
                m = np.maximum(c[:, i], c[:, i + 1])
                j = int(np.argmin(m))
                if m[j] < best_m * (1 - 1e-12):
                    best_m, best_x = float(m[j]), float(trial[j, i])
                step = (b - a) / (n_grid - 1)
                a, b = max(lo, xs[j] - step), min(hi, xs[j] + step)
            if best_x != cuts[i]:
                cuts[i] = best_x
                cuts = np.maximum.accumulate(cuts)
                changed = True
        if not changed:
            break
    return cuts


def _split_team(tour, k, cost_model, speeds, st, approach, improve):
    """:func:`split_tour` for robots of different speeds."""
    models = speed_models(cost_model, speeds)
    team = _Team(tour, models, speeds)
    geo = team.geo
    total = float(team.piece_cost(np.arange(k), np.full(k, geo.a0), np.full(k, geo.b_last)).min())
    if total <= 0:
        order, cuts = np.arange(k), np.full(k - 1, geo.b_last)
    else:
        mk, order, cuts = _team_order_search(team, k)
        if improve:
            rteam = _Team(Tour(tour.coords[::-1], tour.sweeping[::-1], tour.edge_ids[::-1]), models, speeds)
            cuts = _team_balance(team, rteam, cuts, order, mk)
    appr = None
    if st is not None:
        appr = _Approach(approach or straight_approach(st), geo, k, team.betas)
        starts = [(np.asarray(order), np.asarray(cuts))]
        if improve and total > 0 and _n_class_orders(team.cls) <= STARTS_ORDERS:
            # from every order of the speeds along the tour (with its exact cut), not only the best
            # one without starts: where the robots stand can make another order better
            for seq in _class_orders(team.cls):
                o = np.array([_robots_in(team.cls, seq)])
                _, o1, c1 = _team_search(team, o, _share_cuts(team, o))
                starts.append((o1, c1))
        # one round of cut and assignment from each, the full search from the best of them
        tried = [_team_with_starts(team, appr, k, o, c, False) for o, c in starts]
        mks = [float(_team_evaluate(team, c, o, appr).max()) for o, c in tried]
        order, cuts = _team_with_starts(team, appr, k, *tried[int(np.argmin(mks))], improve)
    return _make_pieces(geo, cuts, np.asarray(order), appr, st)


# ---------------------------------------------------------------------------
# public API
# ---------------------------------------------------------------------------


def _line_between(prof: _Profile, start: float, end: float) -> LineString:
    if not end > start:
        return LineString()
    i0 = int(np.searchsorted(prof.S, start, side="right"))
    i1 = int(np.searchsorted(prof.S, end, side="left"))
    pts = np.vstack([prof.point(start), prof.coords[i0:i1], prof.point(end)])
    return LineString(pts)


def piece_line(tour: Tour, start: float, end: float) -> LineString:
    """The sub-polyline of the tour between two arc lengths.

    Parameters
    ----------
    tour : Tour
    start, end : float
        Arc lengths along ``tour.coords`` with ``0 <= start <= end <= tour.length``.

    Returns
    -------
    LineString
        Empty when ``start == end``.

    Examples
    --------
    >>> from planners.plan import Tour
    >>> xy = np.array([[0, 0], [2, 0], [2, 2]], float)
    >>> t = Tour(xy, np.array([True, True]), np.array([0, 1]))
    >>> list(piece_line(t, 1.0, 3.0).coords)
    [(1.0, 0.0), (2.0, 0.0), (2.0, 1.0)]
    """
    if not isinstance(tour, Tour):
        raise TypeError(f"tour must be a planners.plan.Tour, got {type(tour).__name__}")
    for name, v in (("start", start), ("end", end)):
        if (
            isinstance(v, bool)
            or not isinstance(v, (int, float, np.floating, np.integer))
            or not math.isfinite(v)
        ):
            raise ValueError(f"{name} must be a finite number, got {v!r}")
    T = tour.length
    tol = 1e-9 * max(T, 1.0)
    if not (-tol <= start <= end <= T + tol):
        raise ValueError(f"need 0 <= start <= end <= tour length {T}, got start={start}, end={end}")
    if len(tour.coords) < 2:
        return LineString()
    prof = _Profile(tour, CostModel())
    return _line_between(prof, float(min(max(start, 0.0), T)), float(min(max(end, 0.0), T)))


def robot_path(tour: Tour, piece: Piece) -> LineString:
    """What the robot drives: its approach, then its piece of the tour.

    Its length is ``piece.sweep_length + piece.deadhead_length`` and its total
    turning ``piece.turning``; an idle robot gets an empty LineString.

    Examples
    --------
    >>> from planners.plan import Tour
    >>> xy = np.array([[0, 0], [4, 0]], float)
    >>> t = Tour(xy, np.array([True]), np.array([0]))
    >>> (p,) = split_tour(t, 1, starts=[(0, 3)])
    >>> list(robot_path(t, p).coords), robot_path(t, p).length
    ([(0.0, 3.0), (0.0, 0.0), (4.0, 0.0)], 7.0)
    """
    if not isinstance(piece, Piece):
        raise TypeError(f"piece must be a Piece, got {type(piece).__name__}")
    if piece.idle:
        return LineString()
    line = piece_line(tour, piece.start, piece.end)
    if piece.approach.is_empty:
        return line
    return LineString(np.vstack([np.asarray(piece.approach.coords), np.asarray(line.coords)[1:]]))


def _make_pieces(prof, cuts, order, appr, starts):
    cuts = np.maximum.accumulate(prof.snap(np.asarray(cuts, float))) if len(cuts) else cuts
    s, e = prof.bounds_of(cuts)
    k = len(order)
    work = np.isfinite(s) & (s < e)
    pts = prof.point(np.where(work, s, 0.0))
    getter = None
    lengths = None
    if appr is not None and work.any():
        lengths, getter = appr.call(pts)
    full = np.concatenate([[prof.a0], cuts, [prof.b_last]])
    pieces = []
    for i in range(k):
        r = int(order[i])
        if not work[i]:
            at = float(min(full[i + 1], prof.T))
            pieces.append(Piece(r, at, at, 0.0, 0.0, 0.0, LineString()))
            continue
        si, ei = float(s[i]), float(e[i])
        L1 = float(prof.quantity(prof.q_sweep, si, ei))
        L2 = float(prof.quantity(prof.q_dead, si, ei))
        # the turning the driven path says (the cut optimised the turns at the
        # tour's vertices; a cut a hair from a vertex leaves a sliver whose heading
        # is only approximately the segment's)
        line = np.asarray(_line_between(prof, si, ei).coords)
        th = float(turning_angles(line).sum())
        path = LineString()
        if getter is not None and lengths[r, i] > 0:
            path = getter(r, i)
            if not isinstance(path, LineString):
                raise TypeError(
                    f"approach path(i, j) must return a LineString, got {type(path).__name__}"
                )
            L2 += float(path.length)
            th = float(turning_angles(np.vstack([np.asarray(path.coords), line[1:]])).sum())
        pieces.append(Piece(r, si, ei, max(L1, 0.0), max(L2, 0.0), max(th, 0.0), path))
    return pieces


def split_tour(
    tour: Tour,
    n_robots: int,
    *,
    cost_model: CostModel | None = None,
    starts=None,
    approach: Approach | None = None,
    improve: bool = True,
    speeds=None,
) -> list[Piece]:
    """Cut the tour into contiguous pieces, one per robot, minimising max C_i.

    Parameters
    ----------
    tour : Tour
        The undivided tour (one polyline with per-segment sweeping flags).
    n_robots : int
        Number of robots k >= 1.
    cost_model : CostModel, optional
        How lengths and turns are weighed (default: the paper's length cost).
    starts : array_like, shape (k, 2), optional
        Start positions. Each robot's cost then includes its travel to its
        piece, and which robot takes which piece is optimised too (heuristic).
    approach : callable, optional
        ``approach(points (m, 2)) -> (lengths (k, m), path)`` with
        ``path(i, j) -> LineString`` from start i to ``points[j]``; lengths
        are weighed by ``cost_model.beta``. Default: straight lines from
        ``starts`` (:func:`straight_approach`); a free-space router should
        supply shortest paths instead.
    improve : bool
        Without starts: spread the slack of the optimal cut so pieces are as
        even as the optimum allows. With starts: alternate cutting and
        re-assignment and finish with a local search on the cut points.
    speeds : sequence of float, optional
        Each robot's speed (map units per unit of time). Robot i's piece then
        costs ``(alpha*L1 + beta*L2) / v_i + turn_cost*Theta`` (its time; see
        :func:`speed_models`), the makespan is the largest time, and which robot
        drives which piece is searched: every distinct order of the speeds (up
        to :data:`EXACT_ORDERS` of them, which includes every team of k <= 6),
        each with its exact cut, so the result is the optimum over all
        contiguous cuts and assignments; above that, a local search over the
        orders (swaps of two robots of different speeds). ``None`` (default)
        is the same-speed cut above, unchanged.

    Returns
    -------
    list of Piece
        k pieces in tour order; they cover every sweeping segment exactly
        once. An idle robot gets a piece with ``start == end`` and cost 0.

    Notes
    -----
    Without starts the makespan is optimal over all contiguous cuts (up to a
    relative tolerance of 1e-10), and at most the trimmed tour cost over k.
    With starts the result is a heuristic; compare it with
    :func:`split_lower_bound`. Turns along an approach are reported in
    ``Piece.turning`` but not weighed while cutting.

    Examples
    --------
    Paper Fig. 9: paths 0, 1, 1, 2 of lengths 5.5, 1.5, 1.5, 3.5, split among 3:

    >>> from planners.plan import Tour
    >>> xy = np.array([[0, 0], [5.5, 0], [5.5, 1.5], [5.5, 0], [9, 0]], float)
    >>> tour = Tour(xy, np.array([True, True, False, True]), np.array([0, 1, 1, 2]))
    >>> round(max(p.cost(CostModel()) for p in split_tour(tour, 3)), 6)
    3.5
    """
    cost_model = CostModel() if cost_model is None else cost_model
    _check_common(tour, n_robots, cost_model)
    if not isinstance(improve, bool):
        raise TypeError(f"improve must be True or False, got {improve!r}")
    k = int(n_robots)
    if approach is not None and starts is None:
        raise ValueError("approach needs starts: give the robots' start positions too")
    st = None if starts is None else check_starts(starts, k)
    if approach is not None and not callable(approach):
        raise TypeError(f"approach must be callable, got {type(approach).__name__}")
    if speeds is not None:
        return _split_team(tour, k, cost_model, check_per_robot(speeds, k, "speeds"), st, approach, improve)

    prof = _Profile(tour, cost_model)
    total = float(prof.piece_cost(prof.a0, prof.b_last))
    if total <= 0:  # nothing costs anything: the first robot takes all
        cuts = np.full(k - 1, prof.b_last)
        opt = 0.0
    else:
        opt, cuts = _search(prof, k, _quantile_cuts(prof, k))
        if improve:
            rprof = _Profile(
                Tour(tour.coords[::-1], tour.sweeping[::-1], tour.edge_ids[::-1]), cost_model
            )
            cuts = _balance(prof, rprof, cuts, k, opt)
            cuts = _pair_sweeps(prof, cuts, k, max_sweeps=2, rel_tol=1e-9, even=True)
    order = np.arange(k)
    appr = None
    if st is not None:
        appr = _Approach(approach or straight_approach(st), prof, k, cost_model.beta)
        order, cuts = _with_starts(prof, appr, k, cuts, improve)
    return _make_pieces(prof, cuts, order, appr, st)


def split_lower_bound(
    tour: Tour,
    n_robots: int,
    *,
    cost_model: CostModel | None = None,
    starts=None,
    approach: Approach | None = None,
) -> float:
    """A lower bound on the makespan of any contiguous split (with starts: any assignment).

    The optimum without starts (start positions only add cost), and with
    starts also ``min(alpha, beta) * max_q min_i dist(start_i, q)`` over the
    sweeping vertices q of the tour: whoever sweeps q drives at least that far.
    The second term assumes ``approach`` gives shortest-path lengths.

    Examples
    --------
    >>> from planners.plan import Tour
    >>> tour = Tour(np.array([[0, 0], [6, 0]], float), np.array([True]), np.array([0]))
    >>> split_lower_bound(tour, 2, starts=[(0, 0), (0, 0)])
    6.0
    """
    cost_model = CostModel() if cost_model is None else cost_model
    _check_common(tour, n_robots, cost_model)
    k = int(n_robots)
    prof = _Profile(tour, cost_model)
    total = float(prof.piece_cost(prof.a0, prof.b_last))
    lb = _search(prof, k, _quantile_cuts(prof, k))[0] if total > 0 else 0.0
    if starts is not None:
        st = check_starts(starts, k)
        fn = approach or straight_approach(st)
        sw = tour.sweeping & (tour.segment_lengths > 0)
        q = np.unique(np.concatenate([np.flatnonzero(sw), np.flatnonzero(sw) + 1]))
        lengths, _ = _Approach(fn, prof, k, cost_model.beta).call(tour.coords[q])
        lb = max(lb, min(cost_model.alpha, cost_model.beta) * float(lengths.min(axis=0).max()))
    return float(lb)
