"""Plan quality: tour length T, max C_i and T / area bound on the built-in maps, beside the paper.

    python benchmarks/planner_quality.py [--robots 5] [--radius 15 30] [--json out.json] [--check]
    python benchmarks/planner_quality.py --spacing-scan [--radius 15] [--maps NAME ...]
    python benchmarks/planner_quality.py --planners contour hybrid [--radius 15 30]
    python benchmarks/planner_quality.py --planners contour hybrid --radius 10 --maps random:1 random:2 ...

The planners: ``contour`` (``plan_sweep``, the paper's rings, ``method="kurabayashi1996"``), ``hybrid``
(``plan_sweep(method="hybrid")``: headland rings with lanes or medial lines in the interior, tried
beside the rings, :mod:`planners.hybrid`) and ``boustrophedon``. "time s" is wall time, "cpu s"
the process's CPU time (the machine is shared: compare methods within one run).

With ``--check`` it exits 1 unless the README's claims hold: the geometric mean of
T / area bound of the contour planner over the built-in maps at r = 15 is at most
1.25, every plan sweeps at least 99.95 % of the coverable area, none needed a
geometry repair, and (when both ran) no hybrid tour is longer than the paper's on the same
map and radius.

The area bound is (coverable - pi r^2) / (2r): a disc sweeps at most 2r of new
area per unit length, so no tour is shorter. The C-space edge (the boundary of
the free space) is a second bound for a near-complete sweep: ground near a wall
is reached only from the edge itself, so "T/both" divides by the larger of the two.

"T/comb" divides by :func:`complete_sweep_bound`, the two combined and proven for a complete sweep:
each straight stretch of the C-space edge (the offset of a wall segment) must be driven, and the
ground those stretches cannot sweep needs 1/(2r) more length per unit area. The plans sweep
99.95 %, not all: for them it is a bound up to that margin.

``--spacing-scan`` plans each map with one ring spacing after another (2r down to 1.4r) and prints
T / area bound and the coverage for each beside the default (``spacing="auto"``), and the corridor
case of a ring that collapses to a line (200 x 2 at r = 0.999, one and two robots).

The paper's Table 2 (its own map, which differs from the reconstruction) gives
T = 1584, max C_i = 314.2 at r = 15 and T = 881, max C_i = 175.6 at r = 30.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from functools import partial
from pathlib import Path

import numpy as np
import shapely

from areas import QUAD_SEGS, SMALL_MAPS, builtin_map, coverable_region, free_parts, free_space, random_area
from planners import plan_boustrophedon, plan_sweep

PAPER = {15.0: (1584.0, 314.2), 30.0: (881.0, 175.6)}
#: The README's claims that ``--check`` tests.
TARGET_GEOMEAN, TARGET_RADIUS, MIN_COVERAGE = 1.25, 15.0, 0.9995


def complete_sweep_bound(area, r: float) -> dict:
    """A lower bound on the tour length of any complete sweep of ``area`` by a disc of radius ``r``.

    A wall point touched by the disc centred at a point ``e`` of a straight stretch of the C-space
    edge (the offset of a wall segment) is at distance r from the whole free space and is reached
    from ``e`` alone, so a complete sweep passes through every point of those stretches: its path
    contains them, so it is at least their length ``E``. (Round stretches, about convex corners,
    reach one corner point from any of their points and need not be driven.) Those stretches sweep
    at most ``S``, the ground within r of them. Every other piece of the path begins on them or at
    the start of a part's tour and sweeps at most 2r of new ground per unit length, so

        T >= E + (|coverable - S| - n pi r^2) / (2r),     n the parts of the free space.

    Returns ``{"edge": E, "rest": the second term, "bound": their sum, "area_bound": ...}``.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> b = complete_sweep_bound(box(0, 0, 100, 60), 10.0)  # edge 80 x 40; the core 60 x 20 is left
    >>> round(b["edge"], 6), round(b["rest"], 6), round(b["bound"], 3), round(b["area_bound"], 3)
    (240.0, 44.292037, 284.292, 279.975)
    """
    free = free_space(area, r)
    cov = coverable_region(area, r)
    walls = area.boundary
    segs = []
    for ring in shapely.get_parts(shapely.boundary(free)):
        c = shapely.get_coordinates(ring)
        segs.append(np.hstack([c[:-1], c[1:]]))
    segs = np.vstack(segs) if segs else np.zeros((0, 4))
    mid = 0.5 * (segs[:, :2] + segs[:, 2:])
    # offsets of wall segments lie at r from the walls; chords of the round stretches, at r cos(pi / 4q)
    straight = shapely.distance(shapely.points(mid), walls) >= r * (1 - 1e-6)
    lines = shapely.linestrings(segs[straight].reshape(-1, 2, 2))
    edge = float(shapely.length(lines).sum())
    reach = shapely.union_all(shapely.buffer(lines, r, quad_segs=QUAD_SEGS)) if len(lines) else shapely.Polygon()
    n = len(free_parts(free))
    rest = max(float(shapely.difference(cov, reach).area) - n * math.pi * r * r, 0.0) / (2 * r)
    area_bound = (cov.area - math.pi * r * r) / (2 * r)
    return {"edge": edge, "rest": rest, "bound": max(edge + rest, area_bound), "area_bound": area_bound}


def _coverage(plan, area, r):
    cov = coverable_region(area, r)
    return plan.swept_area(quad_segs=16).intersection(cov).area / cov.area


def _area(name: str, r: float):
    """A built-in map, or ``random:SEED``: the procedural floor plan of that seed for sweep radius r."""
    if name.startswith("random:"):
        return random_area(int(name.split(":", 1)[1]), sweep_radius=r)
    return builtin_map(name)


def run(maps, k, radii, planners):
    rows = []
    for name in maps:
        for r in radii:
            area = _area(name, r)
            for label, fn in planners.items():
                t0, c0 = time.perf_counter(), time.process_time()
                try:
                    plan = fn(area, k, r)
                except ValueError as exc:
                    rows.append({"map": name, "radius": r, "planner": label, "error": str(exc)[:80]})
                    continue
                dt, cpu = time.perf_counter() - t0, time.process_time() - c0
                bound = plan.diagnostics["area_bound_tour"]
                edge = free_space(area, r).boundary.length
                comb = complete_sweep_bound(area, r)["bound"]
                rows.append({
                    "map": name, "radius": r, "planner": label, "T": plan.tour_length,
                    "max_C": plan.makespan, "T_over_k": plan.tour_length / k,
                    "T_over_bound": plan.tour_length / bound, "coverage": _coverage(plan, area, r),
                    "T_over_both": plan.tour_length / max(bound, edge),
                    "T_over_comb": plan.tour_length / comb, "complete_bound": comb,
                    "repairs": plan.diagnostics["repairs"],
                    "seconds": dt, "cpu_seconds": cpu,
                })
    return rows


SCAN = (2.0, 1.9, 1.8, 1.75, 1.7, 1.65, 1.6, 1.5, 1.4)


def spacing_scan(maps, k, radii) -> None:
    """T / area bound (coverage) with one ring spacing per map, beside spacing="auto"."""
    from shapely.geometry import box

    print("map              r    auto          " + " ".join(f"{f:>13g}r" for f in SCAN))
    for name in maps:
        area = builtin_map(name)
        for r in radii:
            cells = []
            for spacing in ("auto", *(f * r for f in SCAN)):
                try:
                    plan = plan_sweep(area, k, r, spacing=spacing)
                except ValueError:
                    cells.append(f"{'-':>14s}")
                    continue
                d = plan.diagnostics
                cells.append(f"{d['tour_over_bound']:.4f} ({100 * d['coverage']:.2f})")
            print(f"{name:16s} {r:>4g} " + " ".join(cells), flush=True)
    for k_c in (1, 2):
        plan = plan_sweep(box(0, 0, 200, 2), k_c, 0.999)
        print(f"corridor 200 x 2, r = 0.999, k = {k_c}: T = {plan.tour_length:.3f}, makespan = {plan.makespan:.3f}, "
              f"coverage {100 * plan.diagnostics['coverage']:.2f} %")


def geometric_mean(values) -> float:
    values = list(values)
    return math.exp(sum(math.log(x) for x in values) / len(values))


def check(rows) -> list[str]:
    """The README's claims that do not hold for these rows (empty when all do)."""
    failed = []
    ratios = [row["T_over_bound"] for row in rows
              if row.get("radius") == TARGET_RADIUS and row["planner"] == "contour" and "T" in row]
    if not ratios:
        failed.append(f"no contour plan at r = {TARGET_RADIUS:g} to check")
    elif geometric_mean(ratios) > TARGET_GEOMEAN:
        failed.append(f"geometric mean T / area bound {geometric_mean(ratios):.4f} > {TARGET_GEOMEAN}")
    for row in rows:
        if "T" not in row:
            continue
        where = f"{row['map']} r = {row['radius']:g} {row['planner']}"
        if row["coverage"] < MIN_COVERAGE:
            failed.append(f"{where}: coverage {row['coverage']:.5f} < {MIN_COVERAGE}")
        if row["repairs"]:
            failed.append(f"{where}: geometry repairs {row['repairs']}")
    # the hybrid keeps the paper's layout where it is shorter, so its tour is never the longer one
    paper = {(row["map"], row["radius"]): row["T"] for row in rows if row["planner"] == "contour" and "T" in row}
    for row in rows:
        key = (row["map"], row["radius"])
        if row["planner"] == "hybrid" and "T" in row and key in paper and row["T"] > paper[key] * (1 + 1e-12):
            failed.append(f"{key[0]} r = {key[1]:g}: hybrid T {row['T']:.1f} > the paper's {paper[key]:.1f}")
    return failed


PLANNERS = {"contour": plan_sweep, "hybrid": partial(plan_sweep, method="hybrid"),
            "boustrophedon": plan_boustrophedon}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", type=int, default=5)
    ap.add_argument("--radius", type=float, nargs="+", default=[15.0, 30.0])
    ap.add_argument("--maps", nargs="+", default=list(SMALL_MAPS) + ["warehouse"],
                    help="built-in map names, or random:SEED for a procedural floor plan")
    ap.add_argument("--json", type=Path)
    ap.add_argument("--check", action="store_true", help="exit 1 unless the README's claims hold")
    ap.add_argument("--spacing-scan", action="store_true", help="one ring spacing after another, and the corridor")
    ap.add_argument("--planners", nargs="+", choices=sorted(PLANNERS), default=["contour", "hybrid", "boustrophedon"])
    args = ap.parse_args(argv)
    if args.spacing_scan:
        spacing_scan(args.maps, args.robots, args.radius)
        return 0
    planners = {name: PLANNERS[name] for name in args.planners}
    rows = run(args.maps, args.robots, args.radius, planners)
    print(f"# planner quality, k = {args.robots}; {time.strftime('%Y-%m-%d')}, {platform.machine()}, "
          f"{platform.python_implementation()} {platform.python_version()}")
    print(f"{'map':16s} {'r':>4} {'planner':13s} {'T':>8} {'max C_i':>8} {'T/k':>8} {'T/bound':>8} "
          f"{'T/both':>7} {'T/comb':>7} {'coverage':>9} {'time s':>7} {'cpu s':>7}")
    for row in rows:
        if "error" in row:
            print(f"{row['map']:16s} {row['radius']:>4g} {row['planner']:13s} error: {row['error']}")
            continue
        print(f"{row['map']:16s} {row['radius']:>4g} {row['planner']:13s} {row['T']:>8.1f} {row['max_C']:>8.1f} "
              f"{row['T_over_k']:>8.1f} {row['T_over_bound']:>8.3f} {row['T_over_both']:>7.3f} "
              f"{row['T_over_comb']:>7.3f} "
              f"{100 * row['coverage']:>8.3f}% "
              f"{row['seconds']:>7.3f} {row['cpu_seconds']:>7.3f}")
    for r in args.radius:
        for label in planners:
            for key, what in (("T_over_bound", "T/area bound"), ("T_over_both", "T/max(area bound, C-space edge)"),
                              ("T_over_comb", "T/complete-sweep bound")):
                ratios = [row[key] for row in rows if row.get("radius") == r and row["planner"] == label and "T" in row]
                if ratios:
                    gm = geometric_mean(ratios)
                    print(f"geometric mean {what}, r = {r:g}, {label}: {gm:.3f} over {len(ratios)} maps")
    if "contour" in planners and "hybrid" in planners:
        by = {(row["map"], row["radius"], row["planner"]): row for row in rows if "T" in row}
        for r in args.radius:
            pairs = [(by[(m, r, "hybrid")], by[(m, r, "contour")]) for m in args.maps
                     if (m, r, "hybrid") in by and (m, r, "contour") in by]
            if pairs:
                print(f"hybrid / contour, r = {r:g}: T " + ", ".join(
                    f"{h['map']} {h['T'] / c['T']:.4f}" for h, c in pairs)
                    + f"; CPU time {geometric_mean(h['cpu_seconds'] / c['cpu_seconds'] for h, c in pairs):.2f}x "
                      f"(geometric mean)")
    for r, (t_paper, c_paper) in PAPER.items():
        if r in args.radius and "kurabayashi1996" in args.maps:
            area = builtin_map("kurabayashi1996")
            bound = (coverable_region(area, r).area - math.pi * r * r) / (2 * r)
            print(f"paper Table 2, r = {r:g}: T = {t_paper:g}, max C_i = {c_paper:g} "
                  f"(T / bound of the reconstruction {t_paper / bound:.3f}; its map differs)")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    if args.check:
        failed = check(rows)
        for line in failed:
            print(f"CHECK FAILED: {line}")
        print("check: the README's claims hold" if not failed else f"check: {len(failed)} claims fail")
        return 1 if failed else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
