"""Prebuilt compiled kernels shipped with the package, keyed on the kernels' source content.

Compiling the step's numba kernels takes about 30 CPU seconds, and numba's own
on-disk cache does not help a fresh install: its index is keyed on the source
files' modification times, so a fresh clone, a new virtual environment or a worker
on a fresh node misses it and compiles everything again. This module ships the
compiled kernels with the package instead, in one compressed file
(:data:`PREBUILT`), built by ``python -m sweep_env.build_cache``:

- the kernels are compiled for a portable target (``NUMBA_CPU_NAME=generic``: the
  x86-64 baseline every such machine runs, no host-specific instructions), so the
  file serves every machine with the same platform triple, Python minor version and
  numba version;
- the file is keyed on the content (SHA-256) of the kernels' source files
  (:data:`SOURCES`, whose kernels call only each other's), never on their times: any edit to
  them makes the whole file stale until it is rebuilt (``tests/test_kernel_cache.py``
  checks that the shipped file matches the sources).

Every kernel's dispatcher gets a :class:`PrebuiltCache` (:func:`adopt`, at the end of
each kernel module): it asks numba's usual cache first (which holds what this
machine compiled for itself), then the prebuilt file. Only when both miss does
numba compile, and then into its usual cache as before; each such compile is
counted (:func:`stats`) and the first one in a process is logged with the reason
the prebuilt file did not serve it (a warning on the ``sweep_env`` logger), never
silently. Results never depend on the route: the same source compiles to the same
arithmetic (``tests/test_kernel_cache.py`` compares coverage bit for bit).

Examples
--------
>>> from sweep_env import kernel_cache
>>> sorted(kernel_cache.stats())
['compiled', 'loaded_prebuilt', 'prebuilt_status']
>>> len(kernel_cache.source_stamp())
64
"""

from __future__ import annotations

import atexit
import hashlib
import logging
import os
import pickle
import sys
import zlib

import numba
from numba.core import serialize
from numba.core.caching import FunctionCache
from numba.core.dispatcher import Dispatcher

__all__ = ["PREBUILT", "SOURCES", "PrebuiltCache", "adopt", "prebuilt_status", "source_stamp", "stats"]

_HERE = os.path.dirname(os.path.abspath(__file__))
#: The prebuilt kernels shipped with the package (package data).
PREBUILT = os.path.join(_HERE, "prebuilt_kernels.bin")
#: The kernels' source files: they import each other only, so their content decides
#: the compiled code (with numba's and Python's versions).
SOURCES = ("rings.py", "clipper.py", "kernels.py", "coverage_map.py")
#: Set by ``python -m sweep_env.build_cache`` in the processes that build the file:
#: a directory where each process leaves what it compiled.
BUILD_ENV = "SWEEP_ENV_KERNEL_CACHE_BUILD"
#: ``SWEEP_ENV_PREBUILT=0`` switches the prebuilt kernels off (numba compiles on first use, as without them).
SWITCH_ENV = "SWEEP_ENV_PREBUILT"
#: Format of :data:`PREBUILT`; bump when the layout changes.
_FORMAT = 1

_log = logging.getLogger("sweep_env")
_STATS = {"loaded_prebuilt": 0, "compiled": 0}
_PREBUILT: dict | None = None  # the file's entries, read at the first miss of numba's cache
_STATUS: str | None = None  # "ok" or why the file does not serve this process
_WARNED = False
_BUILT: dict = {}  # build mode: what this process compiled


def source_stamp() -> str:
    """SHA-256 (hex) of the kernel sources' content, numba's version and Python's minor
    version: the key :data:`PREBUILT` must carry to be used."""
    h = hashlib.sha256()
    h.update(f"numba {numba.__version__} python {sys.version_info[0]}.{sys.version_info[1]}\n".encode())
    for name in SOURCES:
        with open(os.path.join(_HERE, name), "rb") as f:
            h.update(name.encode() + b"\n" + f.read())
    return h.hexdigest()


def _triple() -> str:
    from numba.core.registry import cpu_target

    return cpu_target.target_context.codegen().magic_tuple()[0]


def _read_prebuilt() -> tuple[dict, str]:
    """The prebuilt entries and ``"ok"``, or ``{}`` and why they cannot serve."""
    if os.environ.get(BUILD_ENV):
        return {}, "building it"
    if os.environ.get(SWITCH_ENV, "1") == "0":
        return {}, f"switched off ({SWITCH_ENV}=0)"
    try:
        with open(PREBUILT, "rb") as f:
            head = pickle.loads(zlib.decompress(f.read()))
    except FileNotFoundError:
        return {}, f"{PREBUILT} is missing (python -m sweep_env.build_cache builds it)"
    except Exception as exc:  # a damaged or foreign file
        return {}, f"{PREBUILT} cannot be read ({type(exc).__name__}: {exc})"
    if not isinstance(head, dict) or head.get("format") != _FORMAT:
        return {}, f"{PREBUILT} has another format (rebuild it: python -m sweep_env.build_cache)"
    if head["stamp"] != source_stamp():
        return {}, (f"it was built for other kernel sources or numba {head['numba']} / Python {head['python']} "
                    f"(rebuild it: python -m sweep_env.build_cache)")
    if head["magic"][0] != _triple():
        return {}, f"it was built for {head['magic'][0]}, not {_triple()}"
    return head["entries"], "ok"


def prebuilt_status() -> str:
    """``"ok"`` when :data:`PREBUILT` serves this process, otherwise why not."""
    _ensure_read()
    return _STATUS


def _ensure_read() -> None:
    global _PREBUILT, _STATUS
    if _PREBUILT is None:
        _PREBUILT, _STATUS = _read_prebuilt()


def stats() -> dict:
    """Kernel signatures this process loaded from :data:`PREBUILT` and compiled itself,
    and :func:`prebuilt_status` (read lazily: ``None`` until a kernel was first needed)."""
    return {**_STATS, "prebuilt_status": _STATUS}


class PrebuiltCache(FunctionCache):
    """numba's per-function cache, backed by :data:`PREBUILT` where it misses."""

    def _prebuilt_key(self, sig, codegen):
        # numba's own index key without the codegen's CPU (the prebuilt code is generic).
        return (self._impl.filename_base, sig, self._index_key(sig, codegen)[2])

    def in_prebuilt(self, sig) -> bool:
        """Whether :data:`PREBUILT` serves ``sig`` (a tuple of numba types) in this process."""
        from numba.core.registry import cpu_target

        _ensure_read()
        return self._prebuilt_key(tuple(sig), cpu_target.target_context.codegen()) in _PREBUILT

    def load_overload(self, sig, target_context):
        data = super().load_overload(sig, target_context)
        if data is not None:
            return data
        _ensure_read()
        blob = _PREBUILT.get(self._prebuilt_key(sig, target_context.codegen()))
        if blob is None:
            return None
        try:
            data = self._impl.rebuild(target_context, pickle.loads(blob))
        except Exception as exc:  # counted as a compile by save_overload, and logged
            _log.warning("sweep_env: a prebuilt kernel (%s) could not be loaded (%s: %s): compiling it",
                         self._name, type(exc).__name__, exc)
            return None
        _STATS["loaded_prebuilt"] += 1
        return data

    def save_overload(self, sig, data):
        global _WARNED
        _STATS["compiled"] += 1
        if os.environ.get(BUILD_ENV):
            if self._impl.check_cachable(data):
                _BUILT[self._prebuilt_key(sig, data.codegen)] = serialize.dumps(self._impl.reduce(data))
        elif not _WARNED:
            _WARNED = True
            _ensure_read()
            why = "its signature is not among the prebuilt ones" if _STATUS == "ok" else _STATUS
            _log.warning("sweep_env: compiling numba kernels (%s, %s): the prebuilt kernels do not serve it: %s. "
                         "This takes up to a minute once; numba caches the result on disk.",
                         self._name, sig, why)
        super().save_overload(sig, data)


def adopt(namespace: dict) -> None:
    """Give every cached numba dispatcher in ``namespace`` (a kernel module's
    ``globals()``) a :class:`PrebuiltCache`; call it at the end of the module, before
    any kernel is compiled."""
    for obj in list(namespace.values()):
        if isinstance(obj, Dispatcher) and obj._cache.__class__ is FunctionCache:
            obj._cache = PrebuiltCache(obj.py_func)


def _write_built() -> None:
    """Build mode: leave this process's compiled kernels in the build directory."""
    out = os.environ.get(BUILD_ENV)
    if out and _BUILT:
        with open(os.path.join(out, f"part-{os.getpid()}.pkl"), "wb") as f:
            f.write(serialize.dumps({"magic": _magic(), "entries": _BUILT}))


def _magic() -> tuple:
    from numba.core.registry import cpu_target

    return cpu_target.target_context.codegen().magic_tuple()


def write_prebuilt(parts_dir: str, path: str = PREBUILT) -> dict:
    """Merge the build processes' parts in ``parts_dir`` into ``path``; return its head
    (without the entries) and the number of entries."""
    entries, magic = {}, None
    for name in sorted(os.listdir(parts_dir)):
        if name.startswith("part-"):
            with open(os.path.join(parts_dir, name), "rb") as f:
                part = pickle.load(f)
            if magic is not None and part["magic"] != magic:
                raise RuntimeError(f"build processes compiled for different targets: {magic} and {part['magic']}")
            magic = part["magic"]
            for key, blob in part["entries"].items():
                entries.setdefault(key, blob)
    if magic is None:
        raise RuntimeError(f"no build process left any compiled kernel in {parts_dir}")
    head = {"format": _FORMAT, "stamp": source_stamp(), "numba": numba.__version__,
            "python": f"{sys.version_info[0]}.{sys.version_info[1]}", "magic": magic}
    blob = zlib.compress(serialize.dumps({**head, "entries": entries}), 9)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(blob)
    os.replace(tmp, path)
    return {**head, "n_entries": len(entries), "bytes": len(blob)}


if os.environ.get(BUILD_ENV):
    atexit.register(_write_built)
