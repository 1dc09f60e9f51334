"""First-run (cold start) time of the environment: numba compiling the step's kernels.

Runs a fresh Python process with ``NUMBA_CACHE_DIR`` set to a new, empty temporary
directory (nothing compiled yet: what a fresh install, a CI run or a worker on a
fresh node pays), then the same again with that directory filled (warm: the
kernels load from the cache). Each child process times ``import sweep_env``,
``reset``, the first ``step``, the first three steps and the total, in wall time
and in the process's CPU time (on a shared machine the CPU time is the steadier
figure), and how many kernel signatures numba compiled. Optionally (``--main-job``)
it also times the README's main job (``sweep-compare --plots out --json
out/runs.json``: 21 runs on 2 worker processes) cold and warm, each in a fresh
cache directory of its own for the cold run.

Run: ``python benchmarks/cold_start.py [--repeats N] [--main-job] [--opt LEVEL]``.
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


def measure(cache_dir: str, extra_env: dict | None = None) -> dict:
    """Run :data:`CHILD` in a fresh process whose numba cache is ``cache_dir``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir, **(extra_env or {})}
    out = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main_job(cache_dir: str, out_dir: str) -> float:
    """Wall seconds of the README's main job with numba's cache in ``cache_dir``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir, "MPLBACKEND": "Agg"}
    cmd = [sys.executable, "-m", "baselines.compare", "--plots", out_dir, "--json", os.path.join(out_dir, "runs.json")]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0


def _table(title: str, rows: list[tuple[str, dict]]) -> None:
    print(title)
    print(f"{'':22s}" + "".join(f"{c:>15s}" for c in COLUMNS) + f"{'compiled':>10s}")
    for label, r in rows:
        for clock in ("wall", "cpu"):
            cells = "".join(f"{r[clock][c]:15.2f}" for c in COLUMNS)
            print(f"{label + ' ' + clock:22s}{cells}{r['compiled']:10d}")


def _median(rows: list[dict]) -> dict:
    return {
        clock: {c: float(np.median([r[clock][c] for r in rows])) for c in COLUMNS} for clock in ("wall", "cpu")
    } | {"compiled": int(np.median([r["compiled"] for r in rows]))}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1, help="cold/warm pairs (medians are printed)")
    parser.add_argument("--main-job", action="store_true", help="also time the README's main job cold and warm")
    parser.add_argument("--opt", default=None, help="run the children with this NUMBA_OPT (default: numba's)")
    args = parser.parse_args(argv)
    extra = {} if args.opt is None else {"NUMBA_OPT": args.opt}
    cold, warm = [], []
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory(prefix="numba-cold-") as cache:
            cold.append(measure(cache, extra))
            warm.append(measure(cache, extra))
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load average "
          f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}; seconds, median of {args.repeats}")
    _table("== import sweep_env, reset and first steps (5 robots, kurabayashi1996)",
           [("cold", _median(cold)), ("warm", _median(warm))])
    if args.main_job:
        with tempfile.TemporaryDirectory(prefix="numba-cold-") as cache, \
                tempfile.TemporaryDirectory(prefix="sweep-out-") as out:
            t_cold = main_job(cache, out)
            t_warm = main_job(cache, out)
        print(f"\n== main job (sweep-compare --plots out --json out/runs.json): cold {t_cold:.1f} s, "
              f"warm {t_warm:.1f} s, cold / warm {t_cold / t_warm:.2f}")


if __name__ == "__main__":
    main()
