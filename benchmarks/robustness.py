"""Robustness: what robot failures do to the planned team, with and without online re-planning.

    python benchmarks/robustness.py [--maps kurabayashi1996 office] [--robots 5] [--radius 15]
        [--seeds 3] [--max-time 300] [--processes 2] [--json FILE] [--png FILE] [--mixed R1 R2 ...]

For each map and seed, every team starts from the same random positions (``starts="random"``).
First the no-failure runs: the planned team, the boustrophedon team and the five reactive graze
teams; the best reactive team is the one with the smallest median time to 99 % (ties and teams
that never get there: the highest mean final coverage). Then 1 and 2 robots, drawn from the seed
(the same robots for every team), fail at 25 % of the planned team's own planned time for that
seed, for the planned team with ``replan="on_failure"`` and with ``replan="never"``, the
boustrophedon team (which re-plans too) and the best reactive team.

Prints a markdown table: per map and team, the median time to 99 % over the seeds (``never``
when no run got there; ``(n/N)`` when only n of N did) and the mean final coverage, for 0, 1
and 2 failures, and the planned teams' ratio of their one-failure to their no-failure time.
The issue's targets are checked below the table.

Then delays: one robot, drawn from the seed, stands still from 25 % of the planned time for
``--pause-fraction`` (default 50 %) of it, for the planned team with ``replan="on_failure"``
(which keeps to its plan under a pause) and with ``replan="on_failure_or_delay"`` (re-plans when
a robot falls more than ``delay_threshold``, by default a quarter of the planned time, behind its
schedule; ``--delay-thresholds S ...`` adds a row per fixed threshold in seconds), and the best reactive
team: the median time to 99 %, its ratio to the planned team's no-pause time, and the re-plans.

``--png FILE``: coverage over time with one failure (one panel per map, seed 0), the failure time
marked, for every team of the failure table and the planned team without a failure.

``--mixed R1 R2 ...`` (a team of different sweep radii, one per robot; ``--robots`` is then their
number): only the planned team, without a failure and with one robot (drawn from the seed) failing
at 25 % of its planned time, with ``replan="on_failure"`` (:func:`planners.replan` for a mixed team:
the failed robot's unswept ground planned afresh at the survivors' radii) and ``"never"``; per map
the median time to 99 %, the mean final coverage and the ratio of the one-failure to the no-failure
time. Then, off the environment, per map: ``plan_sweep``'s CPU seconds for the team (no starts) and
the CPU seconds and planned makespan of ``replan`` with each robot in turn failing at a quarter of
its path (the others where they are then), against three quarters of the plan's longest time.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from baselines.harness import RunSpec, run_many

GRAZE = ("random_walk", "bounce", "spiral", "wall_follow", "potential_field")
FAILURE_FRACTION = 0.25


def _t99(rec):
    return rec["time_to"].get("0.99") if rec["status"] == "ok" else None


def _median_t(recs):
    ts = [_t99(r) for r in recs]
    done = [t for t in ts if t is not None]
    return (statistics.median(done) if len(done) == len(ts) and done else None), len(done), len(ts)


def _cov(recs):
    vals = [r["coverage"] for r in recs if r["status"] == "ok"]
    return statistics.fmean(vals) if vals else None


def _fmt_t(recs):
    med, n, total = _median_t(recs)
    if med is not None:
        return f"{med:.1f}"
    if n:
        return f"{statistics.median([_t99(r) for r in recs if _t99(r) is not None]):.1f} ({n}/{total})"
    return "never"


def plot(rows: dict, maps: list[str], path: Path, robots: int, radius: float) -> None:
    """Coverage over time on seed 0 with one failure (the failure time marked), one panel per map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from areas.palette import robot_color

    fig, axes = plt.subplots(1, len(maps), figsize=(6.2 * len(maps), 4.2), squeeze=False)
    for ax, m in zip(axes.flat, maps, strict=False):
        labels = [label for mm, label in rows if mm == m]
        curves = [("planned, no failure", next((r for r in rows[(m, labels[0])][0] if r["seed"] == 0), None))]
        curves += [(label, next((r for r in rows[(m, label)].get(1, []) if r["seed"] == 0), None))
                   for label in labels]
        t_fail, t_end = None, 0.0
        for j, (label, rec) in enumerate(curves):
            if rec is None or rec["status"] != "ok":
                continue
            c = np.asarray(rec["coverage_curve"], float)
            ax.plot(c[:, 0], 100 * c[:, 1], color="0.35" if j == 0 else robot_color(j - 1),
                    ls="--" if j == 0 else "-", lw=2 if "planned" in label else 1.3, label=label)
            t_fail = t_fail or next(iter((rec.get("failed") or {}).values()), None)
            t_end = max(t_end, rec["completion_time"] or c[-1, 0])
        if t_fail is not None:
            ax.axvline(t_fail, color="#b22", ls=":", lw=1.2, label=f"a robot fails ({t_fail:g} s)")
        ax.axhline(99, color="0.6", ls=":", lw=0.8)
        ax.set_xlim(0, 1.05 * t_end)
        ax.set_ylim(0, 101)
        ax.set_xlabel("simulated time (s)")
        ax.set_ylabel("coverage of the coverable area (%)")
        ax.set_title(f"{m}: {robots} robots, r = {radius:g}, one failure at 25 % of the planned time (seed 0)",
                     fontsize=9)
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def mixed(args) -> int:
    """The planned team of different sweep radii: no failure, and one failure with and without re-planning."""
    t0 = time.perf_counter()
    radii = tuple(float(r) for r in args.mixed)
    k = len(radii)

    def spec(m, seed, failures=(), **policy_kwargs):
        return RunSpec("planned", m, k, min(radii), seed, args.max_time, failures=failures, radii=radii,
                       policy_kwargs=policy_kwargs)

    seeds = range(args.seeds)
    base = run_many([spec(m, s) for m in args.maps for s in seeds], processes=args.processes, progress=False)
    specs, keys = [], []
    for rec in base:
        if rec["status"] != "ok":
            continue
        t_fail = round(FAILURE_FRACTION * rec["planned_time"], 1)
        for label, mode in (("re-plan", "on_failure"), ("never", "never")):
            specs.append(spec(rec["map"], rec["seed"], failures=((1, t_fail),), replan=mode))
            keys.append((rec["map"], label))
    failed_runs = run_many(specs, processes=args.processes, progress=False)
    print(f"a mixed team (radii {' '.join(f'{r:g}' for r in radii)}), one robot failing at {FAILURE_FRACTION:.0%} "
          f"of the planned time, seeds 0..{args.seeds - 1}, max time {args.max_time:g} s, random starts\n")
    print("| map | planned team | T99 (s) | cov (%) | T99 1 fail / 0 fail | replans |")
    print("|---|---|---|---|---|---|")
    for m in args.maps:
        zero = [r for r in base if r["map"] == m]
        t_zero, _, _ = _median_t(zero)
        print(f"| {m} | no failure | {_fmt_t(zero)} | {100 * (_cov(zero) or 0):.2f} | — | — |")
        for label in ("re-plan", "never"):
            recs = [r for r, key in zip(failed_runs, keys, strict=True) if key == (m, label)]
            t1, _, _ = _median_t(recs)
            replans = [r.get("replans") for r in recs if r["status"] == "ok"]
            print(f"| {m} | 1 failure, {label} | {_fmt_t(recs)} | {100 * (_cov(recs) or 0):.2f} | "
                  f"{f'{t1 / t_zero:.2f}' if t1 and t_zero else '—'} | "
                  f"{statistics.median(replans) if replans else '—'} |")
    from areas import load_area
    from planners import plan_sweep, replan

    print("\n| map | plan_sweep CPU (s) | replan CPU (s), median (min-max) | replan makespan / (0.75 x planned), "
          "median (max) |")
    print("|---|---|---|---|")
    for m in args.maps:
        area = load_area(m)
        c = time.process_time()
        plan = plan_sweep(area, k, None, radii=list(radii))
        plan_cpu = time.process_time() - c
        progress = [0.25 * p.length for p in plan.paths]
        at = [p.interpolate(d).coords[0] for p, d in zip(plan.paths, progress, strict=True)]
        rest = max(t * 0.75 for t in plan.times)
        cpu, ratio = [], []
        for f in range(k):
            c = time.process_time()
            new = replan(plan, progress, [i for i in range(k) if i != f], at)
            cpu.append(time.process_time() - c)
            ratio.append(max(new.times) / rest)
        print(f"| {m} | {plan_cpu:.1f} | {statistics.median(cpu):.1f} ({min(cpu):.1f}-{max(cpu):.1f}) | "
              f"{statistics.median(ratio):.2f} ({max(ratio):.2f}) |")
    bad = [r for r in [*base, *failed_runs] if r["status"] != "ok"]
    for r in bad:
        print(f"failed run: {r['policy']} {r['map']} seed {r['seed']}: {r.get('error')}")
    print(f"\n{len(base) + len(failed_runs)} runs in {time.perf_counter() - t0:.0f} s wall (the machine was shared)")
    if args.json:
        args.json.write_text(json.dumps([{kk: v for kk, v in r.items() if kk not in ("trajectory", "area_wkt")}
                                         for r in [*base, *failed_runs]], indent=1))
    return 1 if bad else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=["kurabayashi1996", "office"])
    ap.add_argument("--robots", type=int, default=5)
    ap.add_argument("--radius", type=float, default=15.0)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--max-time", type=float, default=300.0)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--pause-fraction", type=float, default=0.5,
                    help="the pause's length, as a fraction of the planned time")
    ap.add_argument("--delay-thresholds", type=float, nargs="*", default=[2.0],
                    help="fixed delay thresholds (s) for extra on_failure_or_delay rows in the pause table")
    ap.add_argument("--json", type=Path, default=None, help="write every record here")
    ap.add_argument("--png", type=Path, default=None, help="plot coverage over time with one failure here")
    ap.add_argument("--mixed", type=float, nargs="+", default=None, metavar="R",
                    help="a team of these sweep radii (one per robot): the planned team's failure table only")
    args = ap.parse_args(argv)
    if args.mixed is not None:
        return mixed(args)
    if args.robots < 3:
        ap.error("--robots must be >= 3 (two of them fail)")
    t0 = time.perf_counter()
    seeds = range(args.seeds)

    def spec(policy, m, seed, failures=(), pauses=(), **policy_kwargs):
        return RunSpec(policy, m, args.robots, args.radius, seed, args.max_time, failures=failures,
                       pauses=pauses, policy_kwargs=policy_kwargs)

    base_specs = [spec(p, m, s) for m in args.maps for p in ("planned", "boustrophedon", *GRAZE) for s in seeds]
    base = run_many(base_specs, processes=args.processes, progress=False)
    records = list(base)
    rows: dict[tuple, dict[int, list]] = {}  # (map, team) -> {failures: records}
    fail_specs, fail_keys = [], []
    best = {}
    for m in args.maps:
        of = {p: [r for r in base if r["map"] == m and r["policy"] == p] for p in ("planned", "boustrophedon", *GRAZE)}

        def rank(p, of=of):
            med, n, _ = _median_t(of[p])
            return (med if med is not None else float("inf"), -n, -(_cov(of[p]) or 0.0))

        best[m] = min(GRAZE, key=rank)
        teams = {"planned (re-plan)": ("planned", {"replan": "on_failure"}),
                 "planned (never)": ("planned", {"replan": "never"}),
                 "boustrophedon": ("boustrophedon", {}),
                 f"best reactive: {best[m]}": (best[m], {})}
        for label, (pol, kw) in teams.items():
            rows[(m, label)] = {0: of[pol]}  # with no failure the two planned teams are the same run
            for n_fail in (1, 2):
                for s in seeds:
                    planned0 = next(r for r in of["planned"] if r["seed"] == s)
                    if planned0["status"] != "ok":
                        continue
                    t_fail = round(FAILURE_FRACTION * planned0["planned_time"], 1)
                    fail_specs.append(spec(pol, m, s, failures=((n_fail, t_fail),), **kw))
                    fail_keys.append((m, label, n_fail))
    pause_rows: dict[tuple, list] = {}  # (map, team) -> records with one pause
    for m in args.maps:
        teams = {"planned (on_failure)": ("planned", {"replan": "on_failure"}),
                 "planned (on_failure_or_delay)": ("planned", {"replan": "on_failure_or_delay"}),
                 **{f"planned (on_failure_or_delay, {th:g} s)": ("planned", {"replan": "on_failure_or_delay",
                                                                               "delay_threshold": th})
                    for th in args.delay_thresholds},
                 f"best reactive: {best[m]}": (best[m], {})}
        for label, (pol, kw) in teams.items():
            pause_rows[(m, label)] = []
            for s in seeds:
                planned0 = next(r for r in base if r["map"] == m and r["policy"] == "planned" and r["seed"] == s)
                if planned0["status"] != "ok":
                    continue
                t_pause = round(FAILURE_FRACTION * planned0["planned_time"], 1)
                length = round(args.pause_fraction * planned0["planned_time"], 1)
                fail_specs.append(spec(pol, m, s, pauses=((1, t_pause, length),), **kw))
                fail_keys.append((m, label, "pause"))
    for key, rec in zip(fail_keys, run_many(fail_specs, processes=args.processes, progress=False), strict=True):
        if key[2] == "pause":
            pause_rows[key[:2]].append(rec)
        else:
            rows[key[:2]].setdefault(key[2], []).append(rec)
        rec["team"] = key[1]
        records.append(rec)

    print(f"robot failures at {FAILURE_FRACTION:.0%} of the planned time: {args.robots} robots, r = {args.radius:g}, "
          f"seeds 0..{args.seeds - 1}, max time {args.max_time:g} s, random starts (the same for every team)\n")
    print("| map | team | T99 0 fail (s) | T99 1 fail | T99 2 fail | cov 0 (%) | cov 1 | cov 2 | T99 1/0 | replans 1 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    checks = []
    for (m, label), by in rows.items():
        t0_, _, _ = _median_t(by[0])
        t1_, _, _ = _median_t(by.get(1, []))
        ratio = f"{t1_ / t0_:.2f}" if t0_ and t1_ else "—"
        replans = [r.get("replans") for r in by.get(1, []) if r["status"] == "ok"]
        print(f"| {m} | {label} | {_fmt_t(by[0])} | {_fmt_t(by.get(1, []))} | {_fmt_t(by.get(2, []))} | "
              + " | ".join("—" if _cov(by.get(n, [])) is None else f"{100 * _cov(by.get(n, [])):.2f}"
                           for n in (0, 1, 2))
              + f" | {ratio} | {statistics.median(replans) if replans else '—'} |")
    for m in args.maps:
        re_, never = rows[(m, "planned (re-plan)")], rows[(m, "planned (never)")]
        t0_, _, _ = _median_t(re_[0])
        t1_, n1, tot1 = _median_t(re_.get(1, []))
        t2_, n2, tot2 = _median_t(re_.get(2, []))
        checks.append(f"{m}: re-planning reaches 99 % in {n1}/{tot1} runs with 1 failure, {n2}/{tot2} with 2")
        if t0_ and t1_:
            checks.append(f"{m}: re-planning, T99 with 1 failure / without = {t1_ / t0_:.2f} (target <= 1.35)")
        stalled = [r["coverage"] for n in (1, 2) for r in never.get(n, []) if r["status"] == "ok"]
        checks.append(f"{m}: replan='never' stays below 99 % in {sum(c < 0.99 for c in stalled)}/{len(stalled)} "
                      f"failure runs (max coverage {100 * max(stalled):.2f} %)" if stalled else f"{m}: no never runs")
        rivals = [(label, _median_t(by.get(1, []))[0]) for (mm, label), by in rows.items()
                  if mm == m and "planned" not in label]
        beaten = [label for label, t in rivals if t is None or (t1_ is not None and t1_ < t)]
        checks.append(f"{m}: planned with re-planning and 1 failure beats {len(beaten)}/{len(rivals)} other teams "
                      f"with 1 failure ({', '.join(beaten)})")
    print()
    for line in checks:
        print(f"- {line}")
    print(f"\none robot pauses at {FAILURE_FRACTION:.0%} of the planned time for {args.pause_fraction:.0%} of it "
          "(drawn from the seed, the same robot for every team)\n")
    print("| map | team | T99 pause (s) | T99 / planned team's T99 without pause | cov (%) | replans |")
    print("|---|---|---|---|---|---|")
    for (m, label), recs in pause_rows.items():
        t0_, _, _ = _median_t(rows[(m, "planned (re-plan)")][0])
        tp, _, _ = _median_t(recs)
        replans = [r.get("replans") for r in recs if r["status"] == "ok"]
        cov = _cov(recs)
        print(f"| {m} | {label} | {_fmt_t(recs)} | {f'{tp / t0_:.2f}' if tp and t0_ else '—'} | "
              f"{'—' if cov is None else f'{100 * cov:.2f}'} | {statistics.median(replans) if replans else '—'} |")
    failed = [r for r in records if r["status"] != "ok"]
    for r in failed:
        print(f"failed run: {r['policy']} {r['map']} seed {r['seed']}: {r.get('error')}")
    print(f"\n{len(records)} runs in {time.perf_counter() - t0:.0f} s wall (the machine was shared)")
    if args.png:
        plot(rows, args.maps, args.png, args.robots, args.radius)
    if args.json:
        args.json.write_text(json.dumps([{k: v for k, v in r.items() if k not in ("trajectory", "area_wkt")}
                                         for r in records], indent=1))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
