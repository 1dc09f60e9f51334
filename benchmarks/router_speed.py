"""Speed of the free-space router (planners.visibility.FreeSpaceRouter) on the built-in maps.

Run from the repository root::

    python benchmarks/router_speed.py            # all built-in maps at r = 15
    python benchmarks/router_speed.py --radius 30 --maps warehouse
    python benchmarks/router_speed.py --plans    # also boustrophedon T / area bound

Construction is timed as the best of ``--repeat`` runs (the machine may be
shared); queries as the median over random point pairs inside the free space.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
import shapely

from areas import builtin_map, free_space, map_names
from planners.visibility import FreeSpaceRouter


def _points_in(free, n: int, rng) -> np.ndarray:
    minx, miny, maxx, maxy = free.bounds
    out = np.zeros((0, 2))
    while len(out) < n:
        p = rng.uniform([minx, miny], [maxx, maxy], (4 * n, 2))
        out = np.vstack([out, p[shapely.covers(free, shapely.points(p))]])
    return out[:n]


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def _median_ms(fn, args) -> float:
    times = []
    for a in args:
        t = time.perf_counter()
        fn(*a)
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def bench_router(name: str, radius: float, repeat: int, queries: int, seed: int) -> dict:
    free = free_space(builtin_map(name), radius)
    build = _best(lambda: FreeSpaceRouter(free), repeat)
    router = FreeSpaceRouter(free)
    rng = np.random.default_rng(seed)
    pts = _points_in(free, 2 * queries, rng)
    pairs = list(zip(pts[:queries], pts[queries:], strict=True))
    m = min(100, queries)
    t = time.perf_counter()
    router.distances(pts[:m], pts[queries : queries + m])
    matrix = time.perf_counter() - t
    return {
        "map": name,
        "vertices": len(shapely.get_coordinates(free)),
        "nodes": len(router.nodes),
        "edges": router.n_edges,
        "build_s": build,
        "distance_ms": _median_ms(router.distance, pairs),
        "path_ms": _median_ms(router.path, pairs),
        "matrix_s": matrix,
        "matrix_n": m,
    }


def bench_plans(names, radius: float) -> list[dict]:
    from planners.boustrophedon import plan_boustrophedon

    rows = []
    for name in names:
        t = time.perf_counter()
        plan = plan_boustrophedon(builtin_map(name), 5, radius)
        d = plan.diagnostics
        rows.append({
            "map": name,
            "T": plan.tour_length,
            "bound": d["area_bound_tour"],
            "ratio": d["tour_over_bound"],
            "makespan": plan.makespan,
            "coverage": d["coverage"],
            "angle": d["angle"],
            "cells": d["n_cells"],
            "seconds": time.perf_counter() - t,
        })
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="*", default=map_names(), help="built-in map names")
    ap.add_argument("--radius", type=float, default=15.0)
    ap.add_argument("--repeat", type=int, default=3, help="construction runs (best is kept)")
    ap.add_argument("--queries", type=int, default=200, help="random point pairs per map")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--plans", action="store_true", help="also plan boustrophedon sweeps (k = 5)")
    args = ap.parse_args(argv)

    print(f"FreeSpaceRouter, r = {args.radius:g}")
    print(f"{'map':16s} {'verts':>6s} {'nodes':>6s} {'edges':>6s} {'build s':>8s} "
          f"{'dist ms':>8s} {'path ms':>8s} {'matrix':>14s}")
    for name in args.maps:
        r = bench_router(name, args.radius, args.repeat, args.queries, args.seed)
        print(f"{r['map']:16s} {r['vertices']:6d} {r['nodes']:6d} {r['edges']:6d} "
              f"{r['build_s']:8.3f} {r['distance_ms']:8.2f} {r['path_ms']:8.2f} "
              f"{r['matrix_s']:7.3f} s {r['matrix_n']}x{r['matrix_n']}")
    if args.plans:
        print(f"\nplan_boustrophedon, k = 5, r = {args.radius:g}; "
              "area bound = (coverable - pi r^2) / (2r)")
        print(f"{'map':16s} {'T':>9s} {'bound':>9s} {'T/bound':>8s} {'max C':>8s} {'coverage':>9s} "
              f"{'angle':>6s} {'cells':>5s} {'s':>6s}")
        rows = bench_plans(args.maps, args.radius)
        for p in rows:
            print(f"{p['map']:16s} {p['T']:9.1f} {p['bound']:9.1f} {p['ratio']:8.3f} "
                  f"{p['makespan']:8.1f} {p['coverage']:9.5f} {p['angle']:6.1f} "
                  f"{p['cells']:5d} {p['seconds']:6.2f}")
        small = [p["ratio"] for p in rows if p["map"] != "warehouse"]
        if small:
            gm = math.exp(sum(map(math.log, small)) / len(small))
            print(f"geometric mean T/bound (without warehouse): {gm:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
