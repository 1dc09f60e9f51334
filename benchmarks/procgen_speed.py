"""Time to draw a procedural work area (``areas.procgen.random_area``), per seed.

    python benchmarks/procgen_speed.py [--seeds 60] [--radius 15]

Prints the median, the 90th percentile and the slowest of ``random_area(seed)``
over seeds ``0 .. N-1`` (after one warm-up draw), in milliseconds. The
environment draws one such area at every reset with ``area="random"``, so this
is what a random-area reset costs on top of a fixed map's.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np

from areas.procgen import random_area


def measure(seeds: int, radius: float) -> dict:
    random_area(0, sweep_radius=radius)  # warm-up: imports, shapely's first calls
    times = []
    for seed in range(seeds):
        t0 = time.perf_counter()
        random_area(seed, sweep_radius=radius)
        times.append(time.perf_counter() - t0)
    ms = np.array(times) * 1e3
    return {
        "seeds": seeds,
        "sweep_radius": radius,
        "median_ms": statistics.median(ms.tolist()),
        "p90_ms": float(np.percentile(ms, 90)),
        "max_ms": float(ms.max()),
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=60, help="seeds 0..N-1 (default 60)")
    parser.add_argument("--radius", type=float, default=15.0, help="sweep radius (default 15)")
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be >= 1")
    res = measure(args.seeds, args.radius)
    print(f"random_area, r = {args.radius:g}, {args.seeds} seeds ({platform.machine()}, "
          f"CPython {platform.python_version()})")
    print(f"  median {res['median_ms']:7.2f} ms   p90 {res['p90_ms']:7.2f} ms   max {res['max_ms']:7.2f} ms")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=2)
    return res


if __name__ == "__main__":
    main()
