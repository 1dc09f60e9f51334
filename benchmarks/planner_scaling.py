"""Planning time against problem size area / r^2, up to the 1200 x 800 warehouse.

    python benchmarks/planner_scaling.py [--repeats 3] [--quick]

Prints the median wall time of ``plan_sweep`` (5 robots) and its step timings
for each case, with the tour's T / area bound.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

from areas import builtin_map
from planners import plan_sweep

CASES = [
    ("kurabayashi1996", 30.0),
    ("kurabayashi1996", 15.0),
    ("kurabayashi1996", 10.0),
    ("kurabayashi1996", 7.5),
    ("office", 15.0),
    ("pillar_hall", 10.0),
    ("warehouse", 25.0),
    ("warehouse", 15.0),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--robots", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="one repeat, small cases only")
    args = ap.parse_args(argv)
    cases = CASES[:3] if args.quick else CASES
    reps = 1 if args.quick else args.repeats
    print(f"# plan_sweep scaling, k = {args.robots}; {time.strftime('%Y-%m-%d')}, {platform.machine()}, "
          f"Python {platform.python_version()}; median of {reps}")
    print(f"{'map':16s} {'r':>5} {'area/r^2':>9} {'seconds':>8} {'T/bound':>8}  steps (s)")
    for name, r in cases:
        area = builtin_map(name)
        times, plan = [], None
        for _ in range(reps):
            t0 = time.perf_counter()
            plan = plan_sweep(area, args.robots, r)
            times.append(time.perf_counter() - t0)
        d = plan.diagnostics
        steps = ", ".join(f"{k} {v:.3f}" for k, v in d["timings"].items() if k != "total")
        print(f"{name:16s} {r:>5g} {area.area / r**2:>9.0f} {statistics.median(times):>8.3f} "
              f"{d['tour_over_bound']:>8.3f}  {steps}")


if __name__ == "__main__":
    main()
