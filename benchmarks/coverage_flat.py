"""Cost per step of exact coverage: tiled geometry against one growing union.

A sweeping-like motion (5 robots driving straight, turning a little, turning back
at the walls) on the ``warehouse`` map is swept step by step (a) by
:class:`sweep_env.coverage.TiledCoverage` and (b) by the naive way, one team
polygon ``U = U | capsule`` for every capsule. Both see the same capsules, each
cut to the components of ``capsule & area`` that meet its segment (a disc does
not sweep through a wall; the naive way cuts them outside the timed union); the
script checks that they agree on the covered area and prints the median cost of
a step early and late in the episode, and how many capsules the tracker tested
exactly for reaching through a wall. ``--quick`` runs a CI-sized version.
Run: ``python benchmarks/coverage_flat.py [--quick]``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import shapely

from areas import builtin_map
from sweep_env.coverage import TiledCoverage, capsules


def motion(area, n, steps, seed=0, step_len=2.0, clearance=9.5):
    """Positions (steps+1, n, 2) and directions (steps, n) of a bounce walk inside area."""
    rng = np.random.default_rng(seed)
    free = shapely.buffer(area, -clearance, quad_segs=8)
    shapely.prepare(free)
    x0, y0, x1, y1 = free.bounds
    p = np.empty((n, 2))
    for i in range(n):
        while True:
            q = rng.uniform([x0, y0], [x1, y1])
            if shapely.contains_xy(free, *q):
                p[i] = q
                break
    h = rng.uniform(-math.pi, math.pi, n)
    pos, dirs = [p.copy()], []
    for _ in range(steps):
        h += rng.normal(0, 0.05, n)
        q = p + step_len * np.stack([np.cos(h), np.sin(h)], axis=1)
        ok = shapely.contains_xy(free, q[:, 0], q[:, 1])
        h = np.where(ok, h, h + rng.uniform(1.5, 3.0, n))
        q = np.where(ok[:, None], q, p)
        dirs.append(np.where(ok, np.arctan2(q[:, 1] - p[:, 1], q[:, 0] - p[:, 0]),
                             dirs[-1] if dirs else h))
        p = q
        pos.append(p.copy())
    return np.stack(pos), np.stack(dirs)


def reached(capsule, a, b, ground):
    """The components of ``capsule & ground`` that meet the segment ``a -> b``."""
    seg = shapely.LineString([a, b]) if np.any(a != b) else shapely.Point(a)
    parts = shapely.get_parts(shapely.intersection(capsule, ground))
    return shapely.union_all([p for p in parts if p.geom_type == "Polygon" and p.intersects(seg)])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="CI-sized run")
    args = parser.parse_args(argv)
    steps, early, late = (1200, (100, 300), (1000, 1200)) if args.quick else (
        5000, (100, 1000), (4000, 5000))
    area = builtin_map("warehouse")
    r, k = 15.0, 5
    pos, dirs = motion(area, k, steps)

    cov = TiledCoverage(area, n_robots=k, radius=r)
    tiled = np.empty(steps)
    for t in range(steps):
        t0 = time.perf_counter()
        cov.add(pos[t], pos[t + 1], dirs[t], with_overlap=False)
        tiled[t] = time.perf_counter() - t0

    coverable = cov.coverable
    ground = shapely.union(area, coverable)
    team = shapely.Polygon()
    naive = np.empty(steps)
    for t in range(steps):
        caps = [reached(c, a, b, ground) for c, a, b in zip(capsules(pos[t], pos[t + 1], dirs[t], r),
                                                            pos[t], pos[t + 1], strict=True)]
        t0 = time.perf_counter()
        for c in caps:
            team = shapely.union(team, c)
        naive[t] = time.perf_counter() - t0
    naive_area = shapely.intersection(team, coverable).area
    print(f"warehouse, {k} robots, {steps} steps: covered {cov.covered_area:.3f} (tiled) vs "
          f"{naive_area:.3f} (one union), relative difference "
          f"{abs(cov.covered_area - naive_area) / naive_area:.1e}; capsules tested for reaching through a "
          f"wall {cov.reach_tests}, cut {cov.reach_cuts}")
    for name, times in (("tiled", tiled), ("one growing union", naive)):
        e = np.median(times[early[0]:early[1]]) * 1e3
        lt = np.median(times[late[0]:late[1]]) * 1e3
        print(f"{name:18s} median step {e:7.3f} ms (steps {early[0]}-{early[1]}) "
              f"{lt:7.3f} ms (steps {late[0]}-{late[1]})  ratio {lt / e:5.2f}")


if __name__ == "__main__":
    main()
