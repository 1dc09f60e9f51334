"""Compile (or load from numba's on-disk cache) every kernel a step uses, once per process.

The first step of the first episode in a fresh install pays numba's compilation of
the step's kernels; later processes load them from the cache beside the sources.
:func:`warm_up` does that work up front, so that a harness can do it once in the
parent before it starts worker processes: forked workers inherit the compiled
code, and spawned ones load it from the cache instead of compiling it side by side.

Examples
--------
>>> seconds = warm_up()
>>> warm_up() == 0.0  # the second call in a process does nothing
True
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["warm_up"]

_DONE = False


def warm_up() -> float:
    """Run a tiny episode so that every compiled kernel of the step is ready; return the seconds it took.

    Idempotent within a process: later calls return 0.0 at once.
    """
    global _DONE
    if _DONE:
        return 0.0
    t0 = time.perf_counter()
    from shapely.geometry import Polygon

    from .sweep import SweepEnv

    # A room with an obstacle, so that tiles with static parts, wall contacts and
    # every observation block take their compiled paths.
    area = Polygon([(0, 0), (120, 0), (120, 80), (0, 80)], holes=[[(50, 30), (70, 30), (70, 50), (50, 50)]])
    env = SweepEnv(area=area, n_robots=2, sweep_radius=10.0, max_cycles=12)
    env.reset(seed=0)
    # Out and back again: the way back sweeps covered ground, which certifies raster
    # cells (a kernel of its own that random actions may not reach).
    out_and_back = [np.array([1.0, 0.2], dtype=np.float32)] * 4 + [np.array([-1.0, -0.2], dtype=np.float32)] * 4
    for step in range(12):
        if not env.agents:
            break
        if step < len(out_and_back):
            env.step({a: out_and_back[step] for a in env.agents})
        else:
            env.step({a: env.action_space(a).sample() for a in env.agents})
    env.metrics()
    env.close()
    _DONE = True
    return time.perf_counter() - t0
