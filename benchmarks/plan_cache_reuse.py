"""How often the harness plans: the planned and boustrophedon teams over seeds, with each kind of starts.

    python benchmarks/plan_cache_reuse.py [--map kurabayashi1996] [--robots 5] [--radius 15] [--seeds 3]

Runs both planned teams for each seed in one process (``run_many(..., processes=1)``, short episodes: the
episodes are not the point) and prints the plan cache's hits and misses (:mod:`baselines.plan_cache`): a miss
is a plan made, a hit a plan reused. With path starts or depot starts the planner's inputs are the same for
every seed; with random starts they differ per seed.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

from baselines.harness import RunSpec, run_many
from baselines.plan_cache import cache_info, clear_plans


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--map", default="kurabayashi1996")
    ap.add_argument("--robots", type=int, default=5)
    ap.add_argument("--radius", type=float, default=15.0)
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"# plan cache reuse, {args.map} k = {args.robots} r = {args.radius:g}, seeds 0-{args.seeds - 1}; "
          f"{time.strftime('%Y-%m-%d %H:%M')}, {platform.machine()}, load {os.getloadavg()[0]:.1f}")
    print(f"{'starts':8s} {'runs':>5} {'plans made':>10} {'reused':>7} {'wall s':>7}")
    for starts in ("planned", "depot", "random"):
        clear_plans()
        specs = [RunSpec(p, args.map, args.robots, args.radius, seed=s, max_time=5.0, starts=starts)
                 for p in ("planned", "boustrophedon") for s in range(args.seeds)]
        t = time.perf_counter()
        recs = run_many(specs, processes=1, progress=False)
        info = cache_info()
        ok = sum(r["status"] == "ok" for r in recs)
        print(f"{starts:8s} {ok:>5d} {info['misses']:>10d} {info['hits']:>7d} {time.perf_counter() - t:>7.1f}")


if __name__ == "__main__":
    main()
