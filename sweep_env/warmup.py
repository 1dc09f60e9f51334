"""Compile (or load from numba's on-disk cache) every kernel a step uses, once per process.

The step's kernels normally ship prebuilt (:mod:`sweep_env.kernel_cache`): a fresh
install loads them and compiles nothing. Where the prebuilt file does not serve (other
numba or Python version, another platform, edited kernel sources), the first step of
the first episode pays numba's compilation of the step's kernels, and later processes
load them from numba's cache. Two things cut that first wait:

- :func:`compile_union_in_background`: the compiled union
  (:func:`sweep_env.kernels.unite_pieces`) is more than half of all compilation. When
  it is neither prebuilt nor in the cache, the first :class:`~sweep_env.coverage.TiledCoverage` of a
  process starts a helper process that compiles it into the cache while this process
  builds the environment and compiles the other kernels (a machine has two cores or
  more); the first union waits for the helper (:func:`wait_for_union`) and loads it
  from the cache (only while a core is idle: otherwise the helper's extra work costs
  more than it overlaps). Nothing else changes: the same compiled code runs either way. The
  helpers of processes started together take turns on a lock file beside the cache,
  so the union is compiled once, not side by side (the second loads it). Set
  ``SWEEP_ENV_BACKGROUND_COMPILE=0`` to compile everything in the process itself.
- :func:`warm_up` does all the work up front, so that a harness can do it once in the
  parent before it starts worker processes: forked workers inherit the compiled
  code, and spawned ones load it from the cache instead of compiling it side by side.

Examples
--------
>>> seconds = warm_up()
>>> warm_up() == 0.0  # the second call in a process does nothing
True
>>> wait_for_union()  # nothing to wait for any more
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np

__all__ = ["compile_union_in_background", "union_signature", "wait_for_union", "warm_up"]

_DONE = False
#: The helper process compiling the union, and the process that started it.
_HELPER: subprocess.Popen | None = None
_HELPER_PID = -1
#: Seconds the first union waits for the helper at most (a cold compile on a loaded
#: machine takes minutes).
_HELPER_TIMEOUT = 900.0


def union_signature():
    """The argument types of the step's one call signature of
    :func:`sweep_env.kernels.unite_pieces` (as :meth:`TiledCoverage._unite_pieces
    <sweep_env.coverage.TiledCoverage>` calls it), for compiling it ahead of the call."""
    import numba

    xy = np.zeros((1, 2))  # float64 (n, 2)
    f = np.zeros(1)
    i = np.zeros(1, dtype=np.int64)
    args = (xy, xy, f, i, xy, i, i, f, f, 1.0, f, np.zeros((1, 4)), i, 1.0, 1.0,  # pieces, radius, arc, boxes
            xy, i, i, np.zeros((1, 4)), i, i, 0, 0,  # the ring store and its counts
            f, i, np.zeros(1, dtype=bool))  # tile areas, versions, stale flags
    return tuple(numba.typeof(a) for a in args)


def _idle_core() -> bool:
    """Whether a core is left idle for the helper: it compiles some helpers of the
    union that this process compiles too, and starts Python and numba, so on a machine
    with no idle core it costs more than it overlaps (2026-12-17, 2 cores: at load 2-4
    23.7 s to the first steps with it, 21.4 s without; at load 0.8-1.2 16.0 s with it,
    21.1 s without)."""
    n = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # not available here: count the cores only
        load = 0.0
    return n >= 2 and load <= n - 0.75


def _lock_path() -> str | None:
    from .kernels import unite_pieces

    try:
        return os.path.join(unite_pieces._cache._cache_path, "unite_pieces.compile-lock")
    except AttributeError:  # no on-disk cache
        return None


def _union_ready() -> bool:
    """Whether this process has the union already, or the prebuilt kernels
    (:mod:`sweep_env.kernel_cache`) or numba's cache hold it (numba loads it at the first
    call; a stale entry is compiled then, which is slower, not wrong)."""
    from .kernels import unite_pieces

    if unite_pieces.signatures:
        return True
    in_prebuilt = getattr(unite_pieces._cache, "in_prebuilt", None)  # sweep_env.kernel_cache
    if in_prebuilt is not None and in_prebuilt(union_signature()):
        return True
    try:
        return os.path.exists(unite_pieces._cache._cache_file._index_path)
    except AttributeError:
        return True  # no cache to fill: nothing to gain from a helper


def compile_union_in_background() -> bool:
    """Start a helper process that compiles the union into numba's cache, unless this
    process has it, the cache holds it, a helper runs already, no core is idle (the
    1-minute load average above the cores less 0.75), or it is switched off
    (``SWEEP_ENV_BACKGROUND_COMPILE=0``, or numba's JIT disabled). Returns whether one
    was started. Never raises: without a helper the first union compiles in place."""
    global _HELPER, _HELPER_PID
    import numba

    if os.environ.get("SWEEP_ENV_BACKGROUND_COMPILE", "1") == "0" or numba.config.DISABLE_JIT:
        return False
    if (_HELPER is not None and _HELPER_PID == os.getpid()) or not _idle_core() or _union_ready():
        return False
    lock = _lock_path()
    if lock is None:
        return False
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ)
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    try:
        _HELPER = subprocess.Popen([sys.executable, "-c", "from sweep_env.warmup import _compile_union; "
                                    f"_compile_union({lock!r})"], env=env, stdin=subprocess.DEVNULL,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:
        return False
    _HELPER_PID = os.getpid()
    return True


def wait_for_union() -> None:
    """Wait for the helper process started by :func:`compile_union_in_background`
    (if any, in this process)."""
    global _HELPER
    helper, _HELPER = _HELPER, None
    if helper is not None and _HELPER_PID == os.getpid():
        try:
            helper.wait(timeout=_HELPER_TIMEOUT)
        except subprocess.TimeoutExpired:
            # Stuck (e.g. waiting on another process's lock for ever): the first union
            # compiles in this process instead.
            helper.kill()
        except OSError:
            pass


def _compile_union(lock: str) -> None:
    """The helper process: compile the union into the cache (or load it, if another
    helper compiled it meanwhile), holding the lock file."""
    from .kernels import unite_pieces

    try:
        import fcntl
    except ImportError:  # not POSIX: no lock, the helpers may compile side by side
        fcntl = None
    os.makedirs(os.path.dirname(lock), exist_ok=True)
    with open(lock, "a") as fh:
        if fcntl is not None:
            fcntl.flock(fh, fcntl.LOCK_EX)  # released when the file closes, or the process dies
        unite_pieces.compile(union_signature())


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
    wait_for_union()
    _DONE = True
    return time.perf_counter() - t0
