"""Speed of the tour split (planners/split.py) and the quality of its start-position heuristic.

Random tours of n segments (a random walk, 85 % of segments sweeping), split among k
robots: median wall time of a few repeats, without and with start positions; with start
positions also the makespan over the lower bound of :func:`planners.split.split_lower_bound`.

Run: ``python benchmarks/split_speed.py [--quick]``
"""

from __future__ import annotations

import argparse

import numpy as np
from timing import median_time  # benchmarks/timing.py (scripts run from this folder)

from planners.plan import CostModel, Tour
from planners.split import split_lower_bound, split_tour


def random_tour(n: int, seed: int = 0) -> Tour:
    rng = np.random.default_rng(seed)
    heading = np.cumsum(rng.choice([0.0, np.pi / 2, -np.pi / 2, 0.3, -0.3], size=n))
    step = rng.uniform(0.5, 2.0, size=n)
    xy = np.vstack(
        [[0.0, 0.0], np.cumsum(np.c_[np.cos(heading), np.sin(heading)] * step[:, None], axis=0)]
    )
    sweeping = rng.random(n) < 0.85
    sweeping[0] = True
    return Tour(xy, sweeping, np.arange(n))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer sizes and repeats")
    args = ap.parse_args(argv)
    sizes = (1_000, 10_000) if args.quick else (1_000, 10_000, 20_000, 100_000)
    ks = (2, 5, 20, 50)
    timed_model = CostModel.time(speed=1.0, turn_rate=np.pi / 4)
    length = CostModel()
    print("median seconds; 'scatter' = starts uniform in the tour's bounding box, 'depot' = all")
    print("starts within 1 unit of the tour's first point; gap = makespan / split_lower_bound")
    head = (
        "n_segments",
        "k",
        "length",
        "time-cost",
        "no-improve",
        "scatter",
        "gap",
        "depot",
        "gap",
    )
    print("{:>10} {:>3} {:>8} {:>9} {:>10} {:>8} {:>6} {:>8} {:>6}".format(*head))
    for n in sizes:
        tour = random_tour(n)
        reps = 5 if n <= 20_000 else 3
        reps_st = 3 if n <= 20_000 else 1
        lo, hi = tour.coords.min(axis=0), tour.coords.max(axis=0)
        for k in ks:
            rng = np.random.default_rng(k)
            t_len, _ = median_time(lambda: split_tour(tour, k), reps)  # noqa: B023
            t_time, _ = median_time(lambda: split_tour(tour, k, cost_model=timed_model), reps)  # noqa: B023
            t_raw, _ = median_time(lambda: split_tour(tour, k, improve=False), reps)  # noqa: B023
            row = [f"{n:>10} {k:>3} {t_len:>8.4f} {t_time:>9.4f} {t_raw:>10.4f}"]
            scatter = rng.uniform(lo, hi, size=(k, 2))
            depot = tour.coords[0] + rng.uniform(-1, 1, size=(k, 2))
            for starts in (scatter, depot):
                t_st, pieces = median_time(lambda: split_tour(tour, k, starts=starts), reps_st)  # noqa: B023
                mk = max(p.cost(length) for p in pieces)
                lb = split_lower_bound(tour, k, starts=starts)
                row.append(f"{t_st:>8.3f} {mk / lb:>6.3f}")
            print(" ".join(row), flush=True)


if __name__ == "__main__":
    main()
