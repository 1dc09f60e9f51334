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


def median_time(fn, repeats: int):
    """``(median seconds over repeats, fn's last result)`` of calling ``fn()`` ``repeats`` times."""
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out
