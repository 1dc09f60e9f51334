"""Build the prebuilt kernels shipped with the package (:mod:`sweep_env.kernel_cache`).

``python -m sweep_env.build_cache`` runs a workload of short episodes (every
observation block, with and without per-robot sets, mixed radii, failures, unicycle
kinematics, the large warehouse map) in a fresh process that compiles every kernel
signature it meets for the portable target (``NUMBA_CPU_NAME=generic``) into an empty
numba cache, merges what it compiled into :data:`sweep_env.kernel_cache.PREBUILT`,
then checks in another fresh process, with an empty numba cache, that the same
workload compiles nothing. Run it after editing :mod:`sweep_env.rings`,
:mod:`sweep_env.clipper` or :mod:`sweep_env.kernels` (``tests/test_kernel_cache.py``
fails until then). It takes about a minute of CPU.

Examples
--------
>>> from sweep_env.build_cache import WORKLOAD
>>> len(WORKLOAD) >= 5
True
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

__all__ = ["WORKLOAD", "build", "run_workload"]

_BOX = [(0, 0), (120, 0), (120, 80), (0, 80)]
_HOLE = [(50, 30), (70, 30), (70, 50), (50, 50)]

#: Environment settings the workload steps through (keyword arguments of
#: :class:`~sweep_env.sweep.SweepEnv`; ``"room"`` is a 120 x 80 room with an obstacle).
WORKLOAD = (
    {"area": "kurabayashi1996", "n_robots": 5},
    {"area": "kurabayashi1996", "n_robots": 5, "robot_sets": False},
    {"area": "room", "n_robots": 3, "sweep_radius": [10.0, 12.0, 8.0], "kinematics": "unicycle"},
    {"area": "room", "n_robots": 3, "sweep_radius": 10.0, "failures": {"robot_1": 1.0}},
    {"area": "room", "n_robots": 2, "sweep_radius": 10.0, "obs_blocks": ("position", "rays", "patch")},
    {"area": "room", "n_robots": 2, "sweep_radius": 10.0, "obs_blocks": ("position", "coverage_map")},
    {"area": "room", "n_robots": 2, "sweep_radius": 10.0, "obs_blocks": ("position", "coverage_map"),
     "kinematics": "unicycle"},
    {"area": "room", "n_robots": 3, "sweep_radius": 10.0, "overlap_weight": 0.5},
    {"area": "warehouse", "n_robots": 5},
    {"area": "l_room", "n_robots": 4, "sweep_radius": 30.0},
)


def run_workload(steps: int = 40) -> dict:
    """Step every setting of :data:`WORKLOAD` (``steps`` steps out and back, then random
    ones); return :func:`sweep_env.kernel_cache.stats`."""
    import numpy as np
    from shapely.geometry import Polygon

    from . import kernel_cache
    from .sweep import SweepEnv
    from .warmup import warm_up

    warm_up()
    for i, kwargs in enumerate(WORKLOAD):
        kwargs = dict(kwargs)
        if kwargs["area"] == "room":
            kwargs["area"] = Polygon(_BOX, holes=[_HOLE])
        env = SweepEnv(max_cycles=steps, **kwargs)
        env.reset(seed=i)
        rng = np.random.default_rng(i)
        for t in range(steps):
            if not env.agents:
                break
            sign = 1.0 if t < steps // 3 else -1.0 if t < 2 * steps // 3 else None
            env.step({a: (np.array([sign, 0.2 * sign], dtype=np.float32) if sign is not None
                          else rng.uniform(-1, 1, 2).astype(np.float32)) for a in env.agents})
        env.metrics()
        env.close()
    return kernel_cache.stats()


def _child(extra_env: dict, steps: int) -> dict:
    env = {**os.environ, **extra_env, "SWEEP_ENV_BACKGROUND_COMPILE": "0"}
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    code = f"import json; from sweep_env.build_cache import run_workload; print(json.dumps(run_workload({steps})))"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=root)
    if out.returncode != 0:
        raise RuntimeError(f"the workload failed:\n{out.stderr[-4000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def _cpu_with_children() -> float:
    """CPU seconds of this process and of its children that have ended (the build runs in a child)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def build(steps: int = 40, verify: bool = True) -> dict:
    """Compile the workload's kernels for the generic CPU and write
    :data:`~sweep_env.kernel_cache.PREBUILT`; with ``verify``, run the workload again
    with an empty numba cache and report what it loaded and compiled."""
    from . import kernel_cache

    t0 = _cpu_with_children()
    with tempfile.TemporaryDirectory(prefix="sweep-build-") as tmp:
        parts, cache = os.path.join(tmp, "parts"), os.path.join(tmp, "numba")
        os.makedirs(parts)
        _child({"NUMBA_CPU_NAME": "generic", "NUMBA_CPU_FEATURES": "", "NUMBA_CACHE_DIR": cache,
                kernel_cache.BUILD_ENV: parts}, steps)
        head = kernel_cache.write_prebuilt(parts)
    head["build_cpu_s"] = _cpu_with_children() - t0  # this process and the build child (the compiles)
    if verify:
        with tempfile.TemporaryDirectory(prefix="sweep-verify-") as cache:
            head["verify"] = _child({"NUMBA_CACHE_DIR": cache}, steps)
    return head


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=40, help="steps per workload setting")
    parser.add_argument("--no-verify", action="store_true", help="skip the check in a fresh cache")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    head = build(args.steps, verify=not args.no_verify)
    from .kernel_cache import PREBUILT

    print(f"{PREBUILT}: {head['n_entries']} kernel signatures, {os.path.getsize(PREBUILT) / 2**20:.2f} MiB, "
          f"numba {head['numba']}, Python {head['python']}, target {head['magic']}, "
          f"{time.perf_counter() - t0:.0f} s wall, {head['build_cpu_s']:.0f} CPU s to build")
    if "verify" in head:
        v = head["verify"]
        print(f"fresh numba cache, same workload: {v['loaded_prebuilt']} loaded prebuilt, {v['compiled']} compiled "
              f"({v['prebuilt_status']})")
        if v["compiled"]:
            sys.exit(1)


if __name__ == "__main__":
    main()
