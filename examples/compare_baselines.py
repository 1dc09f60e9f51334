"""Score the planned team against reactive graze teams, from Python.

    python examples/compare_baselines.py [--map kurabayashi1996] [--seeds 3] [--max-time 300]
        [--starts random|depot|planned] [--fail 1@20 ...]

The same as ``sweep-compare``, spelled out: describe runs as RunSpecs, run them
over a process pool, summarise and print the table. Every team of one seed starts
from the same positions (``--starts``, recorded as ``start_positions``), and
``--fail 1@20`` makes one robot, drawn from the seed, fail at t = 20 s (the planned
teams re-plan the work left among the survivors). A run that fails comes back
as a failed record (``"status": "failed"`` and its ``"error"``); it is listed, and
the script exits with status 1.
"""

from __future__ import annotations

import argparse
import sys

from baselines.compare import failure_lines, format_table, parse_failure, speedups, summarise
from baselines.harness import POLICIES, RunSpec, run_many


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", default="kurabayashi1996")
    ap.add_argument("--robots", type=int, default=5)
    ap.add_argument("--radius", type=float, default=15.0)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--max-time", type=float, default=300.0)
    ap.add_argument("--policies", nargs="+", default=list(POLICIES))
    ap.add_argument("--starts", choices=("random", "depot", "planned"), default="random")
    ap.add_argument("--fail", nargs="+", default=[], metavar="WHO@T", help="e.g. 1@20 or robot_2@20")
    args = ap.parse_args(argv)
    try:
        failures = tuple(parse_failure(f) for f in args.fail)
    except ValueError as exc:
        ap.error(str(exc))

    specs = [RunSpec(p, args.map, args.robots, args.radius, seed, args.max_time, starts=args.starts,
                     failures=failures)
             for p in args.policies for seed in range(args.seeds)]
    records = run_many(specs, progress=False)
    rows = summarise(records)
    print(format_table(rows, goal=0.99))
    for line in speedups(rows, max_time=args.max_time):
        print(line)
    for line in failure_lines(records):
        print(f"failed: {line}")
    return records


if __name__ == "__main__":
    sys.exit(1 if any(r["status"] == "failed" for r in main()) else 0)
