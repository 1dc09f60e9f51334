"""Shared timing helper of the benchmark scripts (they run as ``python benchmarks/NAME.py``).

Examples
--------
>>> seconds, value = median_time(lambda: sum(range(10)), 3)
>>> value, seconds >= 0.0
(45, True)
"""

from __future__ import annotations

import statistics
import time

__all__ = ["median_time"]


def median_time(fn, repeats: int, clock=time.perf_counter):
    """``(median seconds over repeats, fn's last result)`` of calling ``fn()`` ``repeats`` times, timed
    by ``clock`` (wall time by default; ``time.process_time`` for CPU time on a loaded machine)."""
    times, out = [], None
    for _ in range(repeats):
        t0 = clock()
        out = fn()
        times.append(clock() - t0)
    return statistics.median(times), out
