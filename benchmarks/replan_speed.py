"""Speed and quality of planners.replan against plan_sweep's own time, on the same map.

kurabayashi1996 and office, 5 robots, r = 15: one and two robots fail at 25 % of the planned
time (every choice of the failed robots: 5 single failures, 10 pairs); the survivors stand where
their paths had brought them. Reported, per map and number of failures:

- ``plan_s``: plan_sweep's CPU time (``time.process_time``, median of ``--repeats``);
- ``first_s``: replan's CPU time as online, the first re-plan after plan_sweep: on a plan fresh from
  plan_sweep for each call (its router as plan_sweep left it, so that no call profits from
  another's caches); the fastest of ``--repeats`` calls (the least disturbed by a loaded machine),
  median over the choices. Who pays what: with the paths' own starts (this scenario) plan_sweep
  leaves its router unbuilt (it builds it only when starts or links round obstacles need it), so the
  first re-plan builds it and the router's sightline tables (:mod:`planners.sightlines`, built on a
  router's first visibility query; on office, loaded machine, 12-15 ms and 7-19 ms of CPU), and both
  count in ``first_s``, none in ``plan_s``; from random starts plan_sweep builds the router (not the
  tables);
- ``cold_s``: the same with no router on the plan (a plan read back from JSON): replan builds one;
- ``obst_s``: the first re-plan with the failed robots' bodies as obstacles (discs of radius
  ``BODY`` = 2 x 0.6 r x 1.05 round where they stopped, as the planned policy passes them): it builds a
  router for the free space without them;
- ``cut_s``: the first re-plan without the waits that keep the survivors apart (a plan without
  ``diagnostics["conflicts"]``): the cut alone; ``first_s - cut_s`` is :func:`planners.resolve_conflicts`'s;
- ``ratio``: first_s / plan_s (the target is below 0.2), ``cold``: cold_s / plan_s, ``obst``:
  obst_s / plan_s, and ``cut``: cut_s / plan_s;
- ``makespan``: the re-plan's makespan over the no-failure makespan, median and worst over the
  choices, and ``finish``: (25 % of the planned time + the re-plan's makespan) over the no-failure
  makespan: when the team finishes, relative to no failure (the length cost: time = length).

Times are CPU seconds of this process (``time.process_time``), so that the load other processes put on a
shared machine does not count; plan_sweep and replan run interleaved in one process.

``--replans out.json`` writes every re-plan itself (per map and choice of failed robots: its makespan and
waits, exactly, as ``repr`` of the floats), so that two commits can be checked to give the same re-plans
(``cmp`` the two files): a change that only makes replan faster must not change them.

Run: ``python benchmarks/replan_speed.py [--repeats 3] [--json out.json] [--replans replans.json]``
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import statistics
import time

from timing import median_time  # benchmarks/timing.py (scripts run from this folder)

from areas import builtin_map
from planners import plan_sweep, replan

MAPS = ("kurabayashi1996", "office")
K, R, AT = 5, 15.0, 0.25
BODY = 2 * 0.6 * R * 1.05


def scenario(plan, failed):
    t = AT * plan.makespan
    progress = [min(t, p.length) for p in plan.paths]
    at = [p.interpolate(d).coords[0] for p, d in zip(plan.paths, progress, strict=True)]
    alive = [i for i in range(plan.n_robots) if i not in failed]
    return progress, alive, at


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="timed repeats of each call (median)")
    ap.add_argument("--json", help="write the rows to this file")
    ap.add_argument("--replans", help="write every re-plan's makespan and waits (exact) to this file")
    args = ap.parse_args(argv)
    rows, replans = [], []
    print(f"{K} robots, r = {R:g}, failures at {AT:.0%} of the planned time; median CPU seconds")
    print(f"{'map':16s} {'fail':>4s} {'plan_s':>7s} {'first_s':>7s} {'cold_s':>7s} {'obst_s':>7s} {'ratio':>6s} "
          f"{'cold':>6s} {'obst':>6s} {'cut_s':>6s} {'cut':>6s} {'makespan med/max':>17s} {'finish med/max':>15s}")
    for name in MAPS:
        area = builtin_map(name)
        plan_s, plan = median_time(lambda area=area: plan_sweep(area, K, R), args.repeats, time.process_time)
        cold_plan = dataclasses.replace(plan, router=None)
        for n_fail in (1, 2):
            cold, first, obst, spans, finish, cut = [], [], [], [], [], []
            for failed in itertools.combinations(range(K), n_fail):
                progress, alive, at = scenario(plan, failed)
                c, new = median_time(lambda q=cold_plan, p=progress, a=alive, x=at: replan(q, p, a, x), args.repeats,
                                   time.process_time)
                runs = []
                for _ in range(args.repeats):
                    fresh = plan_sweep(area, K, R)  # the same plan (deterministic), its router as plan_sweep left it
                    t0 = time.process_time()
                    replan(fresh, progress, alive, at)
                    runs.append(time.process_time() - t0)
                first.append(min(runs))
                fresh = plan_sweep(area, K, R)
                bodies = [(*at[i], BODY) for i in failed]
                t0 = time.process_time()
                replan(fresh, progress, alive, at, obstacles=bodies)
                obst.append(time.process_time() - t0)
                fresh = plan_sweep(area, K, R)
                bare = dataclasses.replace(fresh, diagnostics={k: v for k, v in fresh.diagnostics.items()
                                                               if k != "conflicts"})
                t0 = time.process_time()
                replan(bare, progress, alive, at)
                cut.append(time.process_time() - t0)
                cold.append(c)
                replans.append({"map": name, "failed": list(failed), "makespan": repr(new.makespan),
                                "waits": [[repr(float(x)) for x in w] for w in new.waits]})
                spans.append(new.makespan / plan.makespan)
                finish.append((AT * plan.makespan + new.makespan) / plan.makespan)
            row = {
                "map": name, "failures": n_fail, "choices": len(cold), "plan_s": plan_s,
                "replan_first_s": statistics.median(first), "replan_cold_s": statistics.median(cold),
                "ratio": statistics.median(first) / plan_s, "ratio_worst": max(first) / plan_s,
                "ratio_cold": statistics.median(cold) / plan_s,
                "replan_obstacles_s": statistics.median(obst), "ratio_obstacles": statistics.median(obst) / plan_s,
                "replan_cut_s": statistics.median(cut), "ratio_cut": statistics.median(cut) / plan_s,
                "makespan_ratio_median": statistics.median(spans), "makespan_ratio_max": max(spans),
                "finish_ratio_median": statistics.median(finish), "finish_ratio_max": max(finish),
                "no_failure_makespan": plan.makespan,
            }
            rows.append(row)
            print(f"{name:16s} {n_fail:4d} {plan_s:7.3f} {row['replan_first_s']:7.3f} {row['replan_cold_s']:7.3f} "
                  f"{row['replan_obstacles_s']:7.3f} {row['ratio']:6.3f} {row['ratio_cold']:6.3f} "
                  f"{row['ratio_obstacles']:6.3f} {row['replan_cut_s']:6.3f} {row['ratio_cut']:6.3f} "
                  f"{row['makespan_ratio_median']:8.3f}/{row['makespan_ratio_max']:.3f} "
                  f"{row['finish_ratio_median']:7.3f}/{row['finish_ratio_max']:.3f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    if args.replans:
        with open(args.replans, "w") as fh:
            json.dump(replans, fh, indent=1)


if __name__ == "__main__":
    main()
