"""First-run (cold start) time of the environment: numba compiling the step's kernels.

Runs a fresh Python process with ``NUMBA_CACHE_DIR`` set to a new, empty temporary
directory (nothing compiled yet: what a fresh install, a CI run or a worker on a
fresh node pays), then the same again with that directory filled (warm: the
kernels load from the cache). Each child process times ``import sweep_env``,
``reset``, the first ``step``, the first three steps and the total, in wall time
and in the process's CPU time (on a shared machine the CPU time is the steadier
figure), and how many kernel signatures numba compiled. Optionally (``--main-job``)
it also times the README's main job (``sweep-compare --plots out --json
out/runs.json``: 21 runs on 2 worker processes) cold and warm alternately, each
cold run in a fresh cache directory of its own, and counts the kernels the cold runs
compiled (the index files numba saved there; 0 when the prebuilt kernels of
:mod:`sweep_env.kernel_cache` serve every one). ``SWEEP_ENV_PREBUILT=0`` in the
environment switches the prebuilt kernels off (numba compiles on first use).

With ``--against DIR`` (another checkout, e.g. a worktree at an older commit) the
same children run from that tree too, interleaved with this one's round by round,
so that both see the same load; ``--no-helper`` adds this tree with
``SWEEP_ENV_BACKGROUND_COMPILE=0`` (no helper process compiling the union meanwhile,
:mod:`sweep_env.warmup`). The CPU times include the helper processes'.

Run: ``python benchmarks/cold_start.py [--repeats N] [--main-job] [--opt LEVEL] [--against DIR] [--no-helper]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

#: The child's program: one reset and three steps of the default environment.
CHILD = r"""
import json, resource, time
def cpu():  # this process and the helper processes it waited for (sweep_env.warmup)
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + r.ru_utime + r.ru_stime
w0, c0 = time.perf_counter(), cpu()
from numba.core import event
compiled = []
class _Count(event.Listener):
    def on_start(self, ev):
        pass
    def on_end(self, ev):
        compiled.append(ev.data["dispatcher"].py_func.__qualname__)
event.register("numba:compile", _Count())
import sweep_env
w1, c1 = time.perf_counter(), cpu()
env = sweep_env.parallel_env(area="kurabayashi1996", n_robots=5)
env.reset(seed=0)
w2, c2 = time.perf_counter(), cpu()
actions = {a: env.action_space(a).sample() for a in env.agents}
env.step(actions)
w3, c3 = time.perf_counter(), cpu()
env.step(actions)
env.step(actions)
w4, c4 = time.perf_counter(), cpu()
print(json.dumps({
    "wall": {"import": w1 - w0, "reset": w2 - w1, "first step": w3 - w2, "first 3 steps": w4 - w2,
             "total": w4 - w0},
    "cpu": {"import": c1 - c0, "reset": c2 - c1, "first step": c3 - c2, "first 3 steps": c4 - c2,
            "total": c4 - c0},
    "compiled": len(compiled),
}))
"""

COLUMNS = ("import", "reset", "first step", "first 3 steps", "total")


HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def measure(cache_dir: str, extra_env: dict | None = None, tree: str = HERE) -> dict:
    """Run :data:`CHILD` in a fresh process whose numba cache is ``cache_dir``, importing
    the packages of the checkout ``tree``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir, "PYTHONPATH": tree, **(extra_env or {})}
    out = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True,
                         cwd=tree)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main_job(cache_dir: str, out_dir: str) -> float:
    """Wall seconds of the README's main job with numba's cache in ``cache_dir``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir, "MPLBACKEND": "Agg", "PYTHONPATH": HERE}
    cmd = [sys.executable, "-m", "baselines.compare", "--plots", out_dir, "--json", os.path.join(out_dir, "runs.json")]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, capture_output=True, text=True, check=True, cwd=HERE)
    return time.perf_counter() - t0


def _table(title: str, rows: list[tuple[str, dict]]) -> None:
    print(title)
    print(f"{'':32s}" + "".join(f"{c:>15s}" for c in COLUMNS) + f"{'compiled':>10s}")
    for label, r in rows:
        for clock in ("wall", "cpu"):
            cells = "".join(f"{r[clock][c]:15.2f}" for c in COLUMNS)
            print(f"{label + ' ' + clock:32s}{cells}{r['compiled']:10d}")


def _median(rows: list[dict]) -> dict:
    return {
        clock: {c: float(np.median([r[clock][c] for r in rows])) for c in COLUMNS} for clock in ("wall", "cpu")
    } | {"compiled": int(np.median([r["compiled"] for r in rows]))}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1, help="cold/warm pairs (medians are printed)")
    parser.add_argument("--main-job", action="store_true", help="also time the README's main job cold and warm")
    parser.add_argument("--opt", default=None, help="run the children with this NUMBA_OPT (default: numba's)")
    parser.add_argument("--against", default=None, metavar="DIR",
                        help="also run the children from this checkout, interleaved (the 'before')")
    parser.add_argument("--no-helper", action="store_true",
                        help="also run this tree without the helper process (SWEEP_ENV_BACKGROUND_COMPILE=0)")
    args = parser.parse_args(argv)
    extra = {} if args.opt is None else {"NUMBA_OPT": args.opt}
    variants = [("", HERE, extra)]
    if args.against:
        variants.insert(0, ("before ", os.path.abspath(args.against), extra))
    if args.no_helper:
        variants.append(("no helper ", HERE, {**extra, "SWEEP_ENV_BACKGROUND_COMPILE": "0"}))
    cold = {v[0]: [] for v in variants}
    warm = {v[0]: [] for v in variants}
    loads = []
    for _ in range(args.repeats):
        for label, tree, env in variants:
            with tempfile.TemporaryDirectory(prefix="numba-cold-") as cache:
                loads.append(os.getloadavg()[0])
                cold[label].append(measure(cache, env, tree))
                warm[label].append(measure(cache, env, tree))
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load average (1 min) during the runs "
          f"{min(loads):.1f}-{max(loads):.1f}; seconds, median of {args.repeats}")
    rows = []
    for label, _, _ in variants:
        rows += [(label + "cold", _median(cold[label])), (label + "warm", _median(warm[label]))]
    _table("== import sweep_env, reset and first steps (5 robots, kurabayashi1996)", rows)
    if args.main_job:
        # Cold and warm alternately, each cold run in a fresh cache directory of its own;
        # what the cold run compiled is what numba saved there (its index files).
        t_cold, t_warm, n_saved = [], [], []
        for _ in range(args.repeats):
            with tempfile.TemporaryDirectory(prefix="numba-cold-") as cache, \
                    tempfile.TemporaryDirectory(prefix="sweep-out-") as out:
                t_cold.append(main_job(cache, out))
                n_saved.append(sum(name.endswith(".nbi") for _, _, files in os.walk(cache) for name in files))
                t_warm.append(main_job(cache, out))
        c, w = float(np.median(t_cold)), float(np.median(t_warm))
        print(f"\n== main job (sweep-compare --plots out --json out/runs.json), median of {args.repeats}: "
              f"cold {c:.1f} s, warm {w:.1f} s, cold / warm {c / w:.2f} (runs: cold "
              f"{', '.join(f'{x:.1f}' for x in t_cold)}; warm {', '.join(f'{x:.1f}' for x in t_warm)}); "
              f"kernels the cold runs compiled and cached: {', '.join(map(str, n_saved))}; load average now "
              f"{os.getloadavg()[0]:.1f}")

if __name__ == "__main__":
    main()
