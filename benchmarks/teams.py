"""Teams: mixed teams (speeds and sweep radii) and, in its own part, interference-free plans.

    python benchmarks/teams.py --part mixed [--maps kurabayashi1996 cross] [--seeds 3] [--max-time 300]
        [--no-env] [--no-radii] [--json FILE]
    python benchmarks/teams.py --part interference [--robots 3 5] [--random-maps 20] [--max-time 900]
        [--workers 2] [--only MAP:ROBOTS:SEED:STARTS ...] [--json FILE]
    python benchmarks/teams.py --part depot [--robots 3 5] [--maps ...] [--max-time 900] [--workers 2]
        [--json FILE]

``--part mixed`` (issue 11, "Mixed teams in the planner"):

1. Speeds. ``kurabayashi1996``, 5 robots, r = 15, speeds (1, 1, 1, 0.5, 0.5) times the
   environment's ``max_speed``: the time-balanced cut (``plan_sweep(..., speeds=...)``) against
   the length-balanced cut (the plain plan, every robot at its own speed). Planned times (the
   slowest robot's planned time, seconds), and, when the environment takes per-robot speeds,
   episodes of the planned team (``PlannedSweepPolicy``; the length-balanced team plans without
   the speeds) from the seeds' random starts: median time to 99 % coverage (a run that never
   gets there counts as the latest). Target: the
   time-balanced team finishes at least 15 % sooner.
2. Radii. Radii (15, 15, 10) (and speeds 1, 1, 0.5) on each map: the mixed plan
   (``plan_sweep(..., radii=...)``, regions per radius) against the simple alternative, one tour at
   the smallest radius cut by time among all robots, both as planned time over the capability
   bound ``coverable / sum(2 r_i v_i)``, beside the strips alone (the mixed plan before the band
   layout) and the corner bound (the narrow robots' shortest forest through the corners only
   their disc reaches; no plan can beat it either). Target: the mixed plan within 1.3x the bound.

``--part interference`` (issue 11, "Interference-free timing"): the planned team
(``PlannedSweepPolicy``: ``plan_sweep`` keeps the bodies, radius 9 plus half a step, apart by
waits, and the robots follow the schedule) on every built-in map from the plan's path starts
(the paper's setting, ``sweep-compare``'s default) and from the seed's random starts (seed 0),
and on 20 procedural maps (``area="random"``, seeds 0-19, path starts and random starts), 3 and 5 robots,
r = 15.
Per row: robot-robot contacts (the record's ``collisions``), contact time, the lowest coverage,
completion (99 %) over the planned time (waits included), the conflicts the plan had without
waits, the waits written, the changes of layout kept (``diagnostics["conflicts"]["layout"]``: pieces
reversed, cuts moved, pieces swapped), the largest share the waits (and the layout's moved cuts) add to
the min-max makespan, and the steps in
which the give-way safety net acted. Targets: 0 contacts, completion <= 1.05 x planned,
waits <= 3 % of the makespan.

``--part depot`` (issue 11, a planned team that leaves a depot): the planned team
(``PlannedSweepPolicy``) on every built-in map from the default depot (``starts="depot"``: packed
around the body free space's point nearest the lower-left corner, closer than the plan keeps bodies
apart), seed 0, 3 and 5 robots, r = 15, until done (``--max-time 900``: warehouse's
plans take up to 560 s). Per row: robot-robot contacts, contact time, coverage, time to 99 %, the
planned time, completion / planned, the plan's conflicts left without and with the depot order
(``plan.diagnostics["depot"]``: ``left_before``, ``left``), the robots whose way out changed and
whose pieces are driven backwards, and the safety net's give-way steps. Targets: 0 contacts and
completion <= 1.05 x planned on every map.

Planning times on a loaded 2-core machine; the figures themselves do not depend on the load.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from dataclasses import fields

from areas import coverable_region, load_area
from planners import plan_sweep
from planners.mixed import LAYOUTS, plan_mixed

SPEEDS = (1.0, 1.0, 1.0, 0.5, 0.5)
RADII = (15.0, 15.0, 10.0)
MIXED_MAPS = ("kurabayashi1996", "cross", "l_room", "pillar_hall", "office")


def _planned_speeds(name: str) -> dict:
    area = load_area(name)
    t = time.perf_counter()
    timed = plan_sweep(area, len(SPEEDS), 15.0, speeds=SPEEDS)
    t_timed = time.perf_counter() - t
    plain = plan_sweep(area, len(SPEEDS), 15.0)
    length_balanced = max(c / v for c, v in zip(plain.costs, SPEEDS, strict=True))
    return {"map": name, "time_balanced": max(timed.times), "length_balanced": length_balanced,
            "gain": 1.0 - max(timed.times) / length_balanced, "planning_s": t_timed}


def _env_speeds(name: str, seeds: int, max_time: float) -> dict | None:
    """Episodes of the planned team with and without the speeds, or None if the env has no per-robot speeds."""
    from baselines.harness import RunSpec
    from baselines.planned import PlannedSweepPolicy

    if "speeds" not in {f.name for f in fields(RunSpec)}:
        return None

    def length_only(area, n_robots, radius, **kw):  # no ``speeds`` parameter: the policy plans by length
        return plan_sweep(area, n_robots, radius, **kw)

    class LengthBalanced(PlannedSweepPolicy):
        planner = staticmethod(length_only)

    from baselines.episode import run_episode

    out = {}
    for label, make in (("time_balanced", PlannedSweepPolicy), ("length_balanced", LengthBalanced)):
        t99, planned = [], []
        for seed in range(seeds):
            spec = RunSpec("planned", name, n_robots=len(SPEEDS), radius=15.0, seed=seed, max_time=max_time,
                           speeds=SPEEDS)
            rec = run_episode(spec, policy=make())
            t99.append(rec["time_to"].get("0.99"))
            planned.append(rec.get("planned_time"))
        # a run that never gets to 99 % counts as later than every other
        med = statistics.median([math.inf if t is None else t for t in t99])
        out[label] = {"t99": t99, "median_t99": None if math.isinf(med) else med, "planned": planned}
    a, b = out["time_balanced"]["median_t99"], out["length_balanced"]["median_t99"]
    out["gain"] = None if a is None or b is None else 1.0 - a / b
    return out


def _env_radii(name: str, seeds: int, max_time: float) -> dict:
    """Episodes of the planned team with radii (15, 15, 10), from the plan's path starts and from the seeds'
    random starts: time to 99 % against the capability bound in seconds (every robot at 20 units/s)."""
    from baselines.episode import run_episode
    from baselines.harness import RunSpec

    out = {}
    for starts in ("planned", "random"):
        rows = []
        for seed in range(seeds):
            spec = RunSpec("planned", name, n_robots=len(RADII), radius=min(RADII), radii=RADII, seed=seed,
                           max_time=max_time, starts=starts)
            rec = run_episode(spec)
            bound = coverable_region(load_area(name), min(RADII)).area / sum(
                2 * r * v for r, v in zip(RADII, spec.max_speeds, strict=True))
            rows.append({"seed": seed, "t99": rec["time_to"].get("0.99"), "planned": rec.get("planned_time"),
                         "collisions": rec.get("collisions"), "give_way": rec.get("give_way_events"),
                         "bound_s": bound})
        out[starts] = rows
    return out


def _radii(name: str, speeds) -> dict:
    area = load_area(name)
    v = speeds or (1.0,) * len(RADII)
    t = time.process_time()
    mixed = plan_sweep(area, len(RADII), None, radii=RADII, speeds=speeds)
    t_mixed = time.process_time() - t
    # the strips alone (the mixed plan before the band layout), with the same waits (plan_sweep's default body)
    strips = plan_mixed(area, RADII, speeds=speeds, layouts=LAYOUTS, robot_radius=0.6 * min(RADII))
    small = plan_sweep(area, len(RADII), min(RADII), speeds=v)
    bound = coverable_region(area, min(RADII)).area / sum(2 * r * s for r, s in zip(RADII, v, strict=True))
    return {"map": name, "speeds": list(v), "bound": bound, "mixed": max(mixed.times),
            "mixed_over_bound": max(mixed.times) / bound, "coverage": mixed.diagnostics["coverage"],
            "layout": mixed.diagnostics["layout"], "band_length": mixed.diagnostics["band_length"],
            "corner_bound": mixed.diagnostics["corner_bound"],
            "corner_over_bound": mixed.diagnostics["corner_bound"] / bound,
            "strips": max(strips.times), "strips_over_bound": max(strips.times) / bound,
            "smallest_radius": max(small.times), "smallest_over_bound": max(small.times) / bound,
            "planning_s": t_mixed, "repairs": mixed.diagnostics["repairs"]}


def print_env_radii(env: dict, seeds: int) -> None:
    print(f"\n## Mixed teams in the environment: kurabayashi1996, radii 15 15 10, every robot 20 units/s "
          f"({seeds} seeds)\n")
    print("| starts | seed | time to 99 % (s) | planned (s) | / capability bound | contacts | give-way steps |")
    print("|---|---|---|---|---|---|---|")
    for starts, rows in env.items():
        for r in rows:
            t = "never" if r["t99"] is None else f"{r['t99']:.1f}"
            over = "" if r["t99"] is None else f"{r['t99'] / r['bound_s']:.2f}"
            print(f"| {starts} | {r['seed']} | {t} | {r['planned']:.1f} | {over} | {r['collisions']} | "
                  f"{r['give_way']} |")


def run_mixed(args) -> dict:
    print("## Mixed teams: speeds (kurabayashi1996, 5 robots, r = 15, speeds 1 1 1 0.5 0.5)\n")
    sp = _planned_speeds("kurabayashi1996")
    print("| cut | planned time (s at speed 1) |")
    print("|---|---|")
    print(f"| length-balanced (the plain plan) | {sp['length_balanced']:.1f} |")
    print(f"| time-balanced (`speeds=`) | **{sp['time_balanced']:.1f}** ({100 * sp['gain']:.1f} % sooner) |")
    env = None if args.no_env else _env_speeds("kurabayashi1996", args.seeds, args.max_time)
    if env is None:
        why = "--no-env" if args.no_env else "the environment takes no per-robot speeds here"
        print(f"\n({why}: planned times only)")
    else:
        def fmt(ts):
            return ", ".join("never" if t is None else f"{t:.1f}" for t in ts)

        print(f"\nIn the environment ({args.seeds} seeds, random starts, max_speed 20 x speeds; a run that never "
              f"gets to 99 % counts as the latest): median time to 99 % "
              f"{env['time_balanced']['median_t99']:.1f} s (time-balanced) vs "
              f"{env['length_balanced']['median_t99']:.1f} s (length-balanced); per seed "
              f"{fmt(env['time_balanced']['t99'])} vs {fmt(env['length_balanced']['t99'])}")
        if env["gain"] is not None:
            print(f"time-balanced finishes {100 * env['gain']:.1f} % sooner (target >= 15 %)")
    results = {"speeds": sp, "env": env, "radii": []}
    for speeds in (() if args.no_radii else (None, (1.0, 1.0, 0.5))):
        tag = "1 1 1" if speeds is None else "1 1 0.5"
        print(f"\n## Mixed teams: radii 15 15 10, speeds {tag} (planned time / capability bound)\n")
        print("| map | bound (s) | corner bound / bound | mixed plan (layout) | over bound | coverage % | "
              "strips only | over bound | smallest radius for all | over bound | planning CPU s |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for name in args.maps:
            r = _radii(name, speeds)
            results["radii"].append(r)
            lay = r["layout"] if isinstance(r["layout"], str) else "strips"
            print(f"| {name} | {r['bound']:.1f} | {r['corner_over_bound']:.2f} | {r['mixed']:.1f} ({lay}) | "
                  f"**{r['mixed_over_bound']:.2f}** | {100 * r['coverage']:.2f} | {r['strips']:.1f} | "
                  f"{r['strips_over_bound']:.2f} | {r['smallest_radius']:.1f} | {r['smallest_over_bound']:.2f} | "
                  f"{r['planning_s']:.1f} |")
            sys.stdout.flush()
    if not args.no_env and not args.no_radii:
        results["env_radii"] = env = _env_radii("kurabayashi1996", args.seeds, args.max_time)
        print_env_radii(env, args.seeds)
    k = [r for r in results["radii"] if r["map"] == "kurabayashi1996" and r["speeds"] == [1.0] * 3]
    if k:
        print(f"\ntarget (kurabayashi1996, radii 15 15 10): mixed plan {k[0]['mixed_over_bound']:.2f}x the "
              f"capability bound (target <= 1.3x)")
    return results


# -- interference-free plans (issue 11, "Interference-free timing") ---------------------------------------


def _interference_run(job: tuple) -> dict:
    from baselines.episode import run_episode
    from baselines.planned import PlannedSweepPolicy
    from baselines.spec import RunSpec

    area, k, seed, starts, max_time = job
    policy = PlannedSweepPolicy()
    rec = run_episode(RunSpec("planned", area, n_robots=k, radius=15.0, seed=seed, max_time=max_time,
                              starts=starts), policy=policy)
    info = policy.first_plan.diagnostics.get("conflicts", {})
    before = info.get("makespan_before")
    ratio = None if rec["completion_time"] is None else rec["completion_time"] / rec["planned_time"]
    return {"map": area, "robots": k, "seed": seed, "starts": starts, "coverage": rec["coverage"],
            "contacts": rec["collisions"], "contact_time": rec["contact_time"],
            "completion": rec["completion_time"], "planned": rec["planned_time"], "ratio": ratio,
            "conflicts": info.get("before", 0), "left": info.get("left", 0), "waits": info.get("waits", 0),
            "wait_share": 0.0 if not before else policy.first_plan.makespan / before - 1.0,
            "give_way": rec["give_way_events"], "close_starts": info.get("close_starts", 0),
            "layout": len(info.get("layout") or ()),
            "repairs": rec["repairs"]}


def _interference_row(label: str, runs: list[dict]) -> str:
    ratios = [r["ratio"] for r in runs]
    done = [x for x in ratios if x is not None]
    worst = f"{max(done):.3f}" if len(done) == len(ratios) else f"never ({len(ratios) - len(done)} runs)"
    median = f"{statistics.median(done):.3f}" if done else "-"
    return (f"| {label} | {len(runs)} | {sum(r['contacts'] for r in runs)} | "
            f"{sum(r['contact_time'] for r in runs):.1f} | {100 * min(r['coverage'] for r in runs):.1f} | "
            f"{median} | {worst} | {sum(r['conflicts'] for r in runs)} | {sum(r['waits'] for r in runs)} | "
            f"{sum(r['layout'] for r in runs)} | {100 * max(r['wait_share'] for r in runs):.2f} | "
            f"{sum(r['give_way'] for r in runs)} |")


def run_interference(args) -> dict:
    from concurrent.futures import ProcessPoolExecutor

    from areas import map_names

    groups = []
    for starts in ("planned", "random"):
        for k in args.robots:
            groups += [(f"{name}, {k} robots, {starts} starts", [(name, k, 0, starts, args.max_time)])
                       for name in map_names()]
    for starts, tag in (("planned", "path"), ("random", "random")):
        for k in args.robots:
            groups.append((f"random maps (seeds 0-{args.random_maps - 1}), {k} robots, {tag} starts",
                           [("random", k, seed, starts, args.max_time) for seed in range(args.random_maps)]))
    if args.only:  # the runs named "map:robots:seed:starts" alone (each its own row), e.g. to re-run changed cases
        wanted = []
        for spec in args.only:
            name, k, seed, starts = spec.split(":")
            wanted.append((name, int(k), int(seed), starts, args.max_time))
        groups = [(f"{j[0]} (seed {j[2]}), {j[1]} robots, {j[3]} starts", [j]) for j in wanted]
    jobs = [job for _, js in groups for job in js]
    done = {}
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        # each run's record on stderr as it comes (in order), so that a long run can be followed
        for job, rec in zip(jobs, pool.map(_interference_run, jobs), strict=True):
            done[job] = rec
            print(json.dumps(rec, default=str), file=sys.stderr, flush=True)
    print("## Interference-free plans (r = 15; bodies of radius 9 kept 2 x 10 apart: half a step of margin)\n")
    print("| runs | n | contacts | contact s | min coverage % | median completion / planned | "
          "worst completion / planned | conflicts without waits | waits | layout changes | "
          "max waits / makespan % | give-way steps |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for label, js in groups:
        print(_interference_row(label, [done[j] for j in js]))
    results = list(done.values())
    bad = [r for r in results if r["contacts"] or r["ratio"] is None or r["ratio"] > 1.05 or r["wait_share"] > 0.03]
    print(f"\ntargets (0 contacts, completion <= 1.05 x planned, waits <= 3 % of the makespan): "
          f"{len(results) - len(bad)} of {len(results)} runs meet all three")
    for r in bad:
        ratio = "never" if r["ratio"] is None else f"{r['ratio']:.3f}"
        print(f"- {r['map']}, {r['robots']} robots, seed {r['seed']}, {r['starts']} starts: contacts {r['contacts']}, "
              f"completion / planned {ratio}, waits {100 * r['wait_share']:.2f} %, give-way steps {r['give_way']}")
    return {"interference": results}


# -- leaving a depot (issue 11) -----------------------------------------------------------------------------


def _depot_run(job: tuple) -> dict:
    from baselines.episode import run_episode
    from baselines.planned import PlannedSweepPolicy
    from baselines.spec import RunSpec

    area, k, max_time = job
    policy = PlannedSweepPolicy()
    t = time.process_time()
    rec = run_episode(RunSpec("planned", area, n_robots=k, radius=15.0, seed=0, max_time=max_time, starts="depot"),
                      policy=policy)
    depot = policy.first_plan.diagnostics.get("depot") or {}
    info = policy.first_plan.diagnostics.get("conflicts", {})
    ratio = None if rec["completion_time"] is None else rec["completion_time"] / rec["planned_time"]
    return {"map": area, "robots": k, "coverage": rec["coverage"], "contacts": rec["collisions"],
            "contact_time": rec["contact_time"], "t99": rec["time_to"].get("0.99"),
            "planned": rec["planned_time"], "ratio": ratio,
            "left_before": depot.get("left_before", info.get("left", 0)), "left": info.get("left", 0),
            "rerouted": depot.get("rerouted", []), "reversed": depot.get("reversed", []),
            "order": depot.get("order"), "give_way": rec["give_way_events"], "repairs": rec["repairs"],
            "cpu_s": time.process_time() - t}


def run_depot(args) -> dict:
    from concurrent.futures import ProcessPoolExecutor

    from areas import map_names

    names = [m for m in map_names() if m in args.maps] if args.maps != list(MIXED_MAPS) else map_names()
    jobs = [(name, k, args.max_time) for name in names for k in args.robots]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(_depot_run, jobs))
    print("## The planned team from the depot (default depot, seed 0, r = 15)\n")
    print("| map | robots | contacts | contact s | coverage % | T99 (s) | planned (s) | completion / planned | "
          "conflicts left without / with the depot order | ways out changed | pieces reversed | give-way steps |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        t99 = "never" if r["t99"] is None else f"{r['t99']:.1f}"
        ratio = "never" if r["ratio"] is None else f"{r['ratio']:.3f}"
        print(f"| {r['map']} | {r['robots']} | {r['contacts']} | {r['contact_time']:.1f} | "
              f"{100 * r['coverage']:.1f} | {t99} | {r['planned']:.1f} | {ratio} | {r['left_before']} / {r['left']} | "
              f"{' '.join(map(str, r['rerouted'])) or '-'} | {' '.join(map(str, r['reversed'])) or '-'} | "
              f"{r['give_way']} |")
    bad = [r for r in results if r["contacts"] or r["ratio"] is None or r["ratio"] > 1.05]
    print(f"\ntargets (0 contacts, completion <= 1.05 x planned): {len(results) - len(bad)} of {len(results)} "
          f"runs meet both")
    for r in bad:
        ratio = "never" if r["ratio"] is None else f"{r['ratio']:.3f}"
        print(f"- {r['map']}, {r['robots']} robots: contacts {r['contacts']}, completion / planned {ratio}")
    return {"depot": results}


PARTS = {"mixed": run_mixed, "interference": run_interference, "depot": run_depot}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--part", choices=sorted(PARTS), default="mixed")
    p.add_argument("--maps", nargs="+", default=list(MIXED_MAPS))
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--max-time", type=float, default=300.0)
    p.add_argument("--no-env", action="store_true", help="planned times only (no episodes)")
    p.add_argument("--no-radii", action="store_true", help="the speeds table only")
    p.add_argument("--robots", type=int, nargs="+", default=[3, 5], help="interference: team sizes")
    p.add_argument("--random-maps", type=int, default=20, help="interference: procedural maps (seeds 0..n-1)")
    p.add_argument("--workers", type=int, default=2, help="interference, depot: episodes run side by side")
    p.add_argument("--only", nargs="+", metavar="MAP:ROBOTS:SEED:STARTS",
                   help="interference: only these runs, e.g. random:3:17:random pillar_hall:5:0:planned")
    p.add_argument("--json", help="write the results here")
    args = p.parse_args(argv)
    results = PARTS[args.part](args)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=1, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
