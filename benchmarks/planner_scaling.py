"""Planning time against problem size area / r^2, up to the 1200 x 800 warehouse and traced ROS floor maps.

    python benchmarks/planner_scaling.py [--repeats 3] [--quick] [--serial] [--cases NAME[:R] ...]
    python benchmarks/planner_scaling.py --against DIR [DIR ...] [--repeats 3] [--cases NAME ...]
        [--conflicts on|off|both]

Prints, for each case, the median wall time of ``plan_sweep`` (5 robots on the built-in maps, 3 on the ROS
floors at r = 0.25 m), the tour's T / area bound, and the time of each step: the self time (time not spent in
another timed step) of the pipeline's functions, summed over the spacing candidates (which run in threads, so
the steps can add up to more than the wall time unless ``--serial``):

    offsets    contour rings (:func:`planners.contours.contour_rings`)
    sweep      the discs the paths sweep and what they leave (buffer, union, difference)
    medial     paths on the leftovers (:func:`planners.medial.leftover_paths`)
    graph      the path graph (:func:`planners.graph.build_graph`)
    links      links between its components (:func:`planners.postman.component_links`)
    shortcuts  straight moves the duplicated paths may take, and the candidates' greedy tour estimate
    matching   the odd-vertex matching and the Eulerian multigraph
    spiral     spiral cuts
    euler      the Euler tour and the check of the cut tour's coverage
    router     the free-space router (built on first use)
    split      the min-max cut among the robots and the robots' paths
    conflicts  the waits that keep the robots' bodies apart (``avoid_conflicts``, planners.conflicts)

With ``--against DIR`` (a checkout of older code, e.g. ``git worktree add --detach /tmp/before main``; several
may be given) each case is planned by the older code and by this tree in turn, in fresh processes, alternating,
and the medians of both are printed with their ratio, as wall time and as the CPU time of the planning process
(on a shared machine whose CPU share is throttled the wall time mostly measures the wait), and whether T is the
same to 1e-9.
``--conflicts off`` times the tour and the split alone (``avoid_conflicts=False``), ``on`` the default plan with
its waits, ``both`` each in turn (default).

Last, the exponent b of a least-squares fit log(seconds) = a + b log(area / r^2) over the cases: b <= 1 is
planning time growing no faster than linearly in the problem size.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from areas import builtin_map, load_area

#: (name, radius, robots); ``floor WxH`` is the synthetic ROS map of a W x H m floor at 5 cm pixels traced exactly,
#: ``floor WxH smooth`` the same simplified within one pixel (``load_area(..., smooth=True)``).
CASES = [
    ("kurabayashi1996", 30.0, 5),
    ("kurabayashi1996", 15.0, 5),
    ("kurabayashi1996", 10.0, 5),
    ("kurabayashi1996", 7.5, 5),
    ("office", 15.0, 5),
    ("pillar_hall", 10.0, 5),
    ("warehouse", 25.0, 5),
    ("warehouse", 15.0, 5),
    ("floor 12x8 smooth", 0.25, 3),
    ("floor 16x10 smooth", 0.25, 3),
    ("floor 12x8", 0.25, 3),
    ("floor 16x10", 0.25, 3),
]
QUICK = [c for c in CASES if (c[0] == "kurabayashi1996" and c[1] >= 10) or c[0] in ("floor 12x8", "floor 12x8 smooth")]

#: step name -> (module, function) whose self time counts as that step.
STEPS = {
    "offsets": [("planners.pipeline", "contour_rings")],
    "sweep": [("planners.pipeline", "_swept"), ("planners.pipeline", "_union"), ("planners.pipeline", "_difference")],
    "medial": [("planners.pipeline", "leftover_paths")],
    "graph": [("planners.pipeline", "build_graph")],
    "links": [("planners.pipeline", "component_links")],
    "shortcuts": [("planners.pipeline", "shortcut_edges"), ("planners.pipeline", "postman_length_estimate")],
    "matching": [("planners.pipeline", "eulerian_multigraph")],
    "spiral": [("planners.pipeline", "spiral_cuts")],
    "euler": [("planners.pipeline", "euler_tour"), ("planners.pipeline", "unswept_area")],
    "router": [("planners.pipeline", "FreeSpaceRouter")],
    "split": [("planners.pipeline", "split_tour"), ("planners.pipeline", "robot_path")],
    "conflicts": [("planners.pipeline", "resolve_conflicts")],
}


class _StepClock:
    """Self time per step: each timed call pauses the one it is called from (per thread)."""

    def __init__(self):
        self.totals: dict[str, float] = {}
        self._local = threading.local()
        self._lock = threading.Lock()
        self._saved = []

    def _wrap(self, step: str, fn):
        clock = self

        def timed(*args, **kwargs):
            stack = getattr(clock._local, "stack", None)
            if stack is None:
                stack = clock._local.stack = []
            now = time.perf_counter()
            if stack:
                clock._add(stack[-1][0], now - stack[-1][1])
            stack.append([step, now])
            try:
                return fn(*args, **kwargs)
            finally:
                end = time.perf_counter()
                name, since = stack.pop()
                clock._add(name, end - since)
                if stack:
                    stack[-1][1] = end

        return timed

    def _add(self, step: str, dt: float):
        with self._lock:
            self.totals[step] = self.totals.get(step, 0.0) + dt

    def install(self):
        import importlib

        for step, targets in STEPS.items():
            for mod_name, attr in targets:
                mod = importlib.import_module(mod_name)
                fn = getattr(mod, attr)
                self._saved.append((mod, attr, fn))
                setattr(mod, attr, self._wrap(step, fn))

    def uninstall(self):
        for mod, attr, fn in reversed(self._saved):
            setattr(mod, attr, fn)
        self._saved.clear()


def _area(name: str, tmp: Path):
    if not name.startswith("floor "):
        return builtin_map(name)
    from areas.rosmap import synthetic_floor_map

    size, *rest = name.split()[1:]
    w, h = (float(x) for x in size.split("x"))
    yaml_path = tmp / f"floor_{size}.yaml"
    if not yaml_path.exists():
        synthetic_floor_map(yaml_path, width=w, height=h, specks=int(0.3 * w * h))
    return load_area(yaml_path, smooth="smooth" in rest)


def fit_exponent(sizes, seconds) -> tuple[float, float]:
    """Least-squares ``log(seconds) = a + b log(sizes)``: returns ``(b, a)``.

    Examples
    --------
    >>> b, a = fit_exponent([10, 100, 1000], [0.01, 0.1, 1.0])
    >>> round(b, 9), round(a, 9)
    (1.0, -6.907755279)
    """
    b, a = np.polyfit(np.log(sizes), np.log(seconds), 1)
    return float(b), float(a)


_CHILD = """
import sys, time
sys.path.insert(0, sys.argv[1])
sys.path.insert(1, sys.argv[2])
import planners
assert planners.__file__.startswith(sys.argv[1]), planners.__file__
from planner_scaling import _area
from pathlib import Path
from planners import plan_sweep
area = _area(sys.argv[3], Path(sys.argv[6]))
ac = sys.argv[7] == "on"
plan_sweep(area, int(sys.argv[5]), float(sys.argv[4]), avoid_conflicts=ac)  # warm: imports, caches
t, c = time.perf_counter(), time.process_time()
plan = plan_sweep(area, int(sys.argv[5]), float(sys.argv[4]), avoid_conflicts=ac)
print(time.perf_counter() - t, time.process_time() - c, repr(plan.tour_length))
"""


def _child_run(code_dir: Path, case, tmp: Path, conflicts: str = "on"):
    import subprocess
    import sys

    name, r, k = case
    out = subprocess.run([sys.executable, "-c", _CHILD, str(code_dir), str(Path(__file__).parent), name, str(r),
                          str(k), str(tmp), conflicts], capture_output=True, text=True, check=True).stdout.split()
    return float(out[0]), float(out[1]), float(out[2])


def against(befores, cases, reps: int, conflicts: str = "both") -> list:
    """Interleaved medians of each case by each older checkout and this tree, in fresh processes;
    returns ``[(case, mode, cpu_before, cpu_after), ...]`` (the first checkout) for the fit."""
    here = Path(__file__).resolve().parents[1]
    befores = [Path(b).resolve() for b in ([befores] if isinstance(befores, (str, Path)) else befores)]
    modes = ["off", "on"] if conflicts == "both" else [conflicts]
    print(f"# plan_sweep before ({', '.join(map(str, befores))}) and after ({here}); "
          f"{time.strftime('%Y-%m-%d %H:%M')}, {platform.machine()}, load {os.getloadavg()[0]:.1f}; median of "
          f"{reps}, alternating; avoid_conflicts off = tour + split, on = with the waits")
    print(f"{'map':20s} {'r':>5} {'waits':>5} {'before':>8} {'wall before':>11} {'after':>7} {'ratio':>6} "
          f"{'cpu before':>10} {'after':>7} {'ratio':>6}  same T")
    rows = {b: [] for b in befores}
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            for mode in modes:
                runs = {k: [] for k in [*befores, here]}
                for _ in range(reps):
                    for tree in runs:
                        runs[tree].append(_child_run(tree, case, Path(tmp), mode))
                wa = statistics.median(x[0] for x in runs[here])
                ca = statistics.median(x[1] for x in runs[here])
                for b in befores:
                    wb = statistics.median(x[0] for x in runs[b])
                    cb = statistics.median(x[1] for x in runs[b])
                    same = all(abs(x[2] - y[2]) <= 1e-9 for x, y in zip(runs[b], runs[here], strict=True))
                    print(f"{case[0]:20s} {case[1]:>5g} {mode:>5} {b.name[-8:]:>8} {wb:>11.3f} {wa:>7.3f} "
                          f"{wb / wa:>6.2f} {cb:>10.3f} {ca:>7.3f} {cb / ca:>6.2f}  {'yes' if same else 'NO'}",
                          flush=True)
                    rows[b].append((case, mode, cb, ca))
    for b in befores:
        for mode in modes:
            pts = [(c[0], c[1], cb, ca) for c, m, cb, ca in rows[b] if m == mode]
            if len(pts) >= 2:
                sizes = [_size(name, r) for name, r, _, _ in pts]
                b_before, _ = fit_exponent(sizes, [p[2] for p in pts])
                b_after, _ = fit_exponent(sizes, [p[3] for p in pts])
                print(f"# {b.name}, avoid_conflicts {mode}: exponent of CPU seconds vs area / r^2 over {len(pts)} "
                      f"cases: before {b_before:.2f}, after {b_after:.2f}")
    return rows[befores[0]]


def _size(name: str, r: float) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        return _area(name, Path(tmp)).area / r**2


def _matches(case, pattern: str) -> bool:
    """``NAME`` (a prefix of the map's name) or ``NAME:R`` (and that radius) picks a case.

    Examples
    --------
    >>> _matches(("kurabayashi1996", 15.0, 5), "kura"), _matches(("kurabayashi1996", 15.0, 5), "kura:30")
    (True, False)
    """
    name, _, r = pattern.partition(":")
    return case[0].startswith(name) and (not r or float(r) == case[1])


def main(argv=None):
    from planners import plan_sweep

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="one repeat, small cases only")
    ap.add_argument("--serial", action="store_true", help="build the spacing candidates one after another")
    ap.add_argument("--cases", nargs="*", help="only the cases whose name starts with one of these (NAME:R: and "
                    "whose radius is R)")
    ap.add_argument("--against", type=Path, nargs="+", metavar="DIR",
                    help="checkouts of older code to time side by side (each in turn, alternating with this tree)")
    ap.add_argument("--conflicts", choices=["on", "off", "both"], default="both",
                    help="with --against: time plans with their waits (on), the tour + split alone (off), or both")
    args = ap.parse_args(argv)
    cases = QUICK if args.quick else CASES
    if args.cases:
        cases = [c for c in cases if any(_matches(c, p) for p in args.cases)]
    reps = 1 if args.quick else args.repeats
    if args.against is not None:
        against(args.against, cases, reps, args.conflicts)
        return
    if args.serial:
        os.cpu_count = lambda: 1  # the pipeline builds as many candidates at once as there are cores
    steps = list(STEPS)
    print(f"# plan_sweep scaling; {time.strftime('%Y-%m-%d %H:%M')}, {platform.machine()}, "
          f"Python {platform.python_version()}, load {os.getloadavg()[0]:.1f}; median of {reps}"
          + (", candidates serial" if args.serial else ""))
    print(f"{'map':20s} {'r':>5} {'k':>2} {'verts':>6} {'area/r^2':>9} {'seconds':>8} {'T/bound':>8}  "
          + " ".join(f"{s:>9s}" for s in steps))
    sizes, medians = [], []
    clock = _StepClock()
    clock.install()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for name, r, k in cases:
                area = _area(name, Path(tmp))
                times, per_step, plan = [], {s: [] for s in steps}, None
                for _ in range(reps):
                    clock.totals = {}
                    t0 = time.perf_counter()
                    plan = plan_sweep(area, k, r)
                    times.append(time.perf_counter() - t0)
                    for s in steps:
                        per_step[s].append(clock.totals.get(s, 0.0))
                d = plan.diagnostics
                size = area.area / r**2
                verts = sum(len(ring.coords) for ring in [area.exterior, *area.interiors])
                sizes.append(size)
                medians.append(statistics.median(times))
                print(f"{name:20s} {r:>5g} {k:>2d} {verts:>6d} {size:>9.0f} {medians[-1]:>8.3f} "
                      f"{d['tour_over_bound']:>8.3f}  "
                      + " ".join(f"{statistics.median(per_step[s]):>9.3f}" for s in steps), flush=True)
    finally:
        clock.uninstall()
    if len(sizes) >= 2:
        b, a = fit_exponent(sizes, medians)
        print(f"# fit over {len(sizes)} cases: seconds ~ {math.exp(a):.3g} * (area / r^2)^{b:.2f}")
        built = [i for i, c in enumerate(cases) if not c[0].startswith("floor ")]
        if 2 <= len(built) < len(sizes):
            b2, a2 = fit_exponent([sizes[i] for i in built], [medians[i] for i in built])
            print(f"# fit over the {len(built)} built-in map cases: exponent {b2:.2f}")


if __name__ == "__main__":
    main()
