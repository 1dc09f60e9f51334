"""CPU time of the layout search and its waits (``resolve_conflicts(..., layout=True)``), before vs after.

    python benchmarks/conflicts_speed.py [--repeats 3] [--against /path/to/other/checkout] [--cases ...]

Each case plans once without the resolution (``plan_sweep(..., avoid_conflicts=False)``) and times
``resolve_conflicts`` on it with ``time.process_time`` (CPU time of this process: the machine's load
adds little to it). With ``--against`` every repeat runs this very script's cases in a subprocess on the
other checkout (``PYTHONPATH``) and here, interleaved, so both see the same load; the medians and
their ratio are printed, with the result (makespan, conflicts left, layouts evaluated) of each side, so
that a speed-up that changes the plan shows.

Cases: ``pillar5`` (pillar_hall, 5 robots, r = 15, bodies kept 10 apart, from the paths' starts),
``kura30`` (kurabayashi1996, 5 robots, r = 30, bodies 18: a conflict no layout frees),
``pillar5_random`` (pillar_hall, 5 robots, the harness's random starts of seed 0, bodies 10).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

CASES = ("pillar5", "kura30", "pillar5_random")


def _case(name: str):
    """``(plan, robot_radius, approach)`` of a case, planned without the resolution."""
    import numpy as np

    from areas import builtin_map
    from planners import plan_sweep

    if name == "pillar5":
        return plan_sweep(builtin_map("pillar_hall"), 5, 15.0, start_clearance=9.0, avoid_conflicts=False), 10.0, None
    if name == "kura30":
        return plan_sweep(builtin_map("kurabayashi1996"), 5, 30.0, avoid_conflicts=False), 18.0, None
    if name == "pillar5_random":
        from baselines.episode import _make_env
        from baselines.spec import RunSpec

        env = _make_env(RunSpec("planned", "pillar_hall", 5, 15.0, seed=0, max_time=900.0))
        env.reset(seed=0)
        starts = np.asarray(env.unwrapped.positions, float)
        from planners.starts import enter_free_space

        area = env.unwrapped.area
        plan = plan_sweep(area, 5, 15.0, starts=starts, start_clearance=9.0, robot_radius=10.0,
                          avoid_conflicts=False)
        # the approach plan_sweep gives resolve_conflicts: the starts lie outside the r = 15 free
        # space (clearance 9), so each robot's way goes through its entry (a builtin map: no local frame)
        entries = enter_free_space(area, 15.0, starts, plan.router, clearance=9.0)
        return plan, 10.0, entries.approach(plan.router, np.arange(5))
    raise ValueError(f"unknown case {name!r}; choose from {CASES}")


def run_here(cases) -> list[dict]:
    from planners.conflicts import resolve_conflicts

    out = []
    for name in cases:
        plan, radius, approach = _case(name)
        kw = {} if approach is None else {"approach": approach}
        t = time.process_time()
        solved = resolve_conflicts(plan, radius, layout=True, **kw)
        cpu = time.process_time() - t
        info = solved.diagnostics["conflicts"]
        out.append({"case": name, "cpu": cpu, "makespan": solved.makespan, "left": info["left"],
                    "evaluations": info.get("layout_evaluations")})
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--against", help="another checkout of the project, timed interleaved with this one")
    p.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    p.add_argument("--json-here", action="store_true", help=argparse.SUPPRESS)  # one run, JSON on stdout
    args = p.parse_args(argv)
    if args.json_here:
        print(json.dumps(run_here(args.cases)))
        return 0
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    sides = {"this": here} if not args.against else {"before": os.path.abspath(args.against), "this": here}
    runs: dict[str, list[list[dict]]] = {s: [] for s in sides}
    for _ in range(args.repeats):
        for side, root in sides.items():
            env = {**os.environ, "PYTHONPATH": root}
            res = subprocess.run([sys.executable, os.path.abspath(__file__), "--json-here", "--cases", *args.cases],
                                 env=env, cwd=root, capture_output=True, text=True, check=True)
            runs[side].append(json.loads(res.stdout.strip().splitlines()[-1]))
    print("| case | " + " | ".join(f"{s} CPU s (median of {args.repeats})" for s in sides)
          + (" | this / before |" if len(sides) == 2 else " |") + " result (makespan, left, layouts) |")
    print("|---|" + "---|" * len(sides) + ("---|" if len(sides) == 2 else "") + "---|")
    for n, name in enumerate(args.cases):
        med = {s: statistics.median(r[n]["cpu"] for r in runs[s]) for s in sides}
        ratio = f" {med['this'] / med['before']:.2f} |" if len(sides) == 2 else ""
        result = "; ".join(f"{s}: {runs[s][0][n]['makespan']:.1f}, {runs[s][0][n]['left']}, "
                           f"{runs[s][0][n]['evaluations']}" for s in sides)
        print(f"| {name} | " + " | ".join(f"{med[s]:.2f}" for s in sides) + f" |{ratio} {result} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
