"""Run policies in the sweep environment and score them with the same metrics.

:func:`run_many` spreads many runs over worker processes (or Ray tasks) and returns
one record per run (see :mod:`baselines.records`), a failed record for a run that
raised, so that one failing run does not lose the others. The pieces it is made of
live in modules of their own, and are re-exported here:

- :class:`~baselines.spec.RunSpec`: one run, plain values only (it pickles to workers);
- :func:`~baselines.episode.run_episode`: play one episode and score it;
- :mod:`baselines.registry`: the policies by name (:data:`POLICIES`, :func:`register_policy`,
  :func:`make_policy`);
- :data:`RECORD_KEYS`: the keys every record carries (the ``--json`` contract).

Examples
--------
>>> recs = run_many([RunSpec("planned", "cross", 2, 15.0, seed=s, max_time=30.0) for s in (0, 1)],
...                 processes=1, progress=False)
>>> [(r["seed"], r["status"], r["coverage"] >= 0.99) for r in recs]
[(0, 'ok', True), (1, 'ok', True)]
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict

from sweep_env.warmup import warm_up

from .episode import run_episode, run_recorded
from .progress import RunProgress
from .ray_backend import run_many_ray
from .records import MILESTONES, RECORD_KEYS, failed_record
from .registry import LEARNED, POLICIES, make_policy, register_policy, registered_factories, unregister_policy
from .spec import RunSpec

__all__ = [
    "LEARNED",
    "MILESTONES",
    "POLICIES",
    "RECORD_KEYS",
    "RunSpec",
    "make_policy",
    "register_policy",
    "run_episode",
    "run_many",
    "unregister_policy",
]

_START_METHODS = ("fork", "spawn", "forkserver")


def run_many(specs: Iterable[RunSpec], *, processes: int | None = None, progress: bool = True,
             backend: str = "local", address: str | None = None, start_method: str | None = None) -> list[dict]:
    """Run many episodes; records come back in the order of ``specs``.

    Parameters
    ----------
    specs : iterable of RunSpec
    processes : int, optional
        Worker processes (default: one per core, at most one per run); 1 runs in this process.
    progress : bool
        Draw a progress bar on stderr.
    backend : {"local", "ray"}
        A local process pool, or one Ray task per run (:func:`baselines.ray_backend.run_many_ray`,
        on the cluster at ``address`` or on a local Ray); the records are the same.
    address : str, optional
        With ``backend="ray"``: the cluster's address.
    start_method : {"fork", "spawn", "forkserver"}, optional
        How the pool starts its workers (default: the platform's). Policies registered with
        :func:`register_policy` reach the workers under every method.

    Returns
    -------
    list of dict
        One record per spec; a run that raised gives a record with ``"status": "failed"`` and
        its ``"error"`` (see :func:`baselines.records.failed_record`). A worker process that dies
        (killed, out of memory) fails the runs the pool still held, with ``BrokenProcessPool``.

    Raises
    ------
    ValueError
        For an unknown backend or start method, an address without the Ray backend, or a
        registered policy whose factory cannot be sent to worker processes.
    """
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be 'local' or 'ray', got {backend!r}")
    if address is not None and backend != "ray":
        raise ValueError("address is for the Ray backend: pass backend='ray' with it")
    if start_method is not None and start_method not in _START_METHODS:
        raise ValueError(f"start_method must be one of {_START_METHODS} or None, got {start_method!r}")
    specs = list(specs)
    for s in specs:
        if not isinstance(s, RunSpec):
            raise TypeError(f"run_many takes RunSpec objects, got {type(s).__name__}")
    if backend == "ray":
        return run_many_ray(specs, address=address, progress=progress)
    n = len(specs)
    if processes is None:
        processes = min(os.cpu_count() or 1, n) or 1
    out: list[dict | None] = [None] * n
    with RunProgress(n, enabled=progress) as bar:
        if processes <= 1 or n <= 1:
            for i, s in enumerate(specs):
                out[i] = run_recorded(s)
                bar.tick(out[i])
        else:
            factories = registered_factories((s.policy for s in specs), portable=True)
            # compile the step's kernels once here: forked workers inherit them, spawned ones load
            # them from numba's on-disk cache instead of compiling them side by side
            warm_up()
            context = multiprocessing.get_context(start_method) if start_method else None
            with ProcessPoolExecutor(max_workers=processes, mp_context=context) as pool:
                futures = {pool.submit(run_recorded, asdict(s), factories): i for i, s in enumerate(specs)}
                for fut in as_completed(futures):
                    i = futures[fut]
                    try:
                        out[i] = fut.result()
                    except Exception as exc:  # noqa: BLE001 - a worker that died loses its run only
                        out[i] = failed_record(specs[i], exc, 0.0)
                    bar.tick(out[i])
    return out  # type: ignore[return-value]
