"""The Ray backend of the comparison harness: episodes spread over a Ray cluster.

:func:`run_many_ray` runs each :class:`~baselines.harness.RunSpec` as one Ray task
(one CPU each) and returns the records in the order of the specs, the same
records as the local process pool gives for the same seeds (an episode depends on
its spec only). It joins a running cluster when given an ``address``
(``"auto"``, ``"ray://HOST:10001"``) and otherwise starts a local Ray; a Ray
that is already initialised is used as it is. The cluster's nodes need coopsweep
installed (``pip install coopsweep[ray]``).

Used through ``run_many(specs, backend="ray", address=...)`` or
``sweep-compare --backend ray --address ADDR``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict

__all__ = ["run_many_ray"]


def _remote_runner(ray):
    @ray.remote(num_cpus=1)
    def run_spec(spec_dict: dict) -> dict:
        from baselines import learned  # noqa: F401  (registers the learned policies in this worker)
        from baselines.harness import RunSpec, run_episode

        return run_episode(RunSpec(**spec_dict))

    return run_spec


def run_many_ray(specs: Iterable, *, address: str | None = None, progress: bool = True,
                 num_cpus: int | None = None) -> list[dict]:
    """Run episodes as Ray tasks; records come back in the order of ``specs``.

    Parameters
    ----------
    specs : iterable of RunSpec
    address : str, optional
        Ray cluster address; None starts a local Ray (unless one is running).
    progress : bool
        Draw the harness's progress bar on stderr.
    num_cpus : int, optional
        CPUs of a local Ray started here (default: all).

    Returns
    -------
    list of dict
        One record per spec (see :func:`baselines.harness.run_episode`).

    Examples
    --------
    >>> from baselines.harness import RunSpec
    >>> recs = run_many_ray([RunSpec("bounce", "cross", 2, seed=0, max_time=2.0)],
    ...                     progress=False, num_cpus=1)  # doctest: +SKIP
    >>> recs[0]["policy"]  # doctest: +SKIP
    'bounce'
    """
    from .harness import RunSpec, _Progress

    specs = list(specs)
    for s in specs:
        if not isinstance(s, RunSpec):
            raise TypeError(f"run_many_ray takes RunSpec objects, got {type(s).__name__}")
    if address is not None and (not isinstance(address, str) or not address):
        raise ValueError(f"address must be a Ray address such as 'auto' or 'ray://HOST:10001', got {address!r}")
    try:
        import ray
    except ImportError as exc:
        raise ImportError("the Ray backend needs Ray: pip install 'coopsweep[ray]'") from exc
    if not specs:
        return []
    if not ray.is_initialized():
        if address is not None:
            ray.init(address=address)
        else:
            # "local": a new Ray of our own, never a cluster that RAY_ADDRESS or an earlier `ray start` names
            ray.init(address="local", num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    run_spec = _remote_runner(ray)
    refs = [run_spec.remote(asdict(s)) for s in specs]
    index = {ref: i for i, ref in enumerate(refs)}
    out: list[dict | None] = [None] * len(refs)
    bar = _Progress(len(refs), enabled=progress)
    pending = list(refs)
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        for ref in done:
            out[index[ref]] = ray.get(ref)
            bar.tick(out[index[ref]])
    bar.close()
    return out  # type: ignore[return-value]
