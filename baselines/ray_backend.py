"""The Ray backend of the comparison harness: episodes spread over a Ray cluster.

:func:`run_many_ray` runs each :class:`~baselines.spec.RunSpec` as one Ray task
(one CPU each) and returns the records in the order of the specs, the same
records as the local process pool gives for the same seeds (an episode depends on
its spec only); a run that fails becomes a failed record, as in the pool. It joins
a running cluster when given an ``address`` and otherwise starts a local Ray; a Ray
that is already initialised is used as it is. The cluster's nodes need coopsweep
installed (``pip install coopsweep[ray]``, which brings Ray Client for ``ray://``).

Addresses (:func:`connect_ray`):

- ``"HOST:PORT"``: the cluster's GCS (``ray start --head --port=PORT``, 6379 by default);
- ``"ray://HOST:PORT"``: Ray Client (the head's client server, port 10001 by default);
- ``"auto"``: the cluster that ``RAY_ADDRESS`` or the last ``ray start`` on this machine names.

The address is checked before Ray is asked to join it: a port that nothing listens
on fails within ``connect_timeout`` seconds with a ``ConnectionError`` that says so,
instead of Ray's retries for minutes. As in Ray, a ``RAY_ADDRESS`` in the environment
takes precedence over the address given.

Used through ``run_many(specs, backend="ray", address=...)`` or
``sweep-compare --backend ray --address ADDR``.

Examples
--------
>>> connect_ray("127.0.0.1:1", connect_timeout=0.5)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ConnectionError: no Ray cluster at 127.0.0.1:1: ...
"""

from __future__ import annotations

import importlib.util
import os
import socket
from collections.abc import Iterable
from dataclasses import asdict
from urllib.parse import urlsplit

from .episode import run_recorded
from .progress import RunProgress
from .records import failed_record
from .registry import registered_factories
from .spec import RunSpec

__all__ = ["connect_ray", "run_many_ray"]

#: Seconds to wait for a cluster's port to answer before giving up.
CONNECT_TIMEOUT = 5.0

_GCS_PORT = 6379
_CLIENT_PORT = 10001


def _host_port(address: str, default_port: int) -> tuple[str, int]:
    """(host, port) of ``"HOST[:PORT]"`` (IPv6 hosts in brackets)."""
    try:
        parts = urlsplit(f"//{address}")
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if not host:
        raise ValueError(f"cannot read a host and port in the Ray address {address!r}: use HOST:PORT, "
                         "ray://HOST:PORT or 'auto'")
    return host, default_port if port is None else port


def _probe(host: str, port: int, timeout: float, shown: str) -> None:
    """Raise a ConnectionError unless something accepts TCP connections at host:port within ``timeout``."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return
    except OSError as exc:
        reason = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
    raise ConnectionError(
        f"no Ray cluster at {shown}: {host}:{port} did not answer within {timeout:g} s ({reason}); "
        "start one there (`ray start --head`), give the address it printed, or leave the address out "
        "for a local Ray"
    )


def connect_ray(address: str | None = None, *, num_cpus: int | None = None,
                connect_timeout: float = CONNECT_TIMEOUT):
    """Initialise Ray for the harness, on the cluster at ``address`` or a local Ray of its own; return ``ray``.

    Parameters
    ----------
    address : str, optional
        ``"HOST:PORT"``, ``"ray://HOST:PORT"`` or ``"auto"`` (see the module's notes); None
        starts a new local Ray (never a cluster that ``RAY_ADDRESS`` names).
    num_cpus : int, optional
        CPUs of a local Ray started here (default: all).
    connect_timeout : float
        Seconds to wait for the cluster's port.

    Raises
    ------
    ImportError
        Without Ray, or for a ``ray://`` address without Ray Client (``pip install 'coopsweep[ray]'``).
    ConnectionError
        If no cluster answers at the address.
    ValueError
        For an address that is not a string of one of the forms above.
    """
    if address is not None and (not isinstance(address, str) or not address.strip()):
        raise ValueError(f"address must be a Ray address such as 'auto', 'HOST:6379' or 'ray://HOST:10001', "
                         f"got {address!r}")
    try:
        import ray
    except ImportError as exc:
        raise ImportError("the Ray backend needs Ray: pip install 'coopsweep[ray]'") from exc
    if ray.is_initialized():
        return ray
    if address is None:
        # "local": a new Ray of our own, never a cluster that RAY_ADDRESS or an earlier `ray start` names
        ray.init(address="local", num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
        return ray
    target = os.environ.get("RAY_ADDRESS") or address  # Ray's own precedence
    shown = address if target == address else f"{target} (from RAY_ADDRESS)"
    if target.startswith("ray://"):
        if importlib.util.find_spec("grpc") is None:
            raise ImportError(f"the Ray address {shown} needs Ray Client, which needs grpcio: "
                              "pip install 'coopsweep[ray]' (or 'ray[client]')")
        host, port = _host_port(target[len("ray://"):], _CLIENT_PORT)
        _probe(host, port, connect_timeout, shown)
    elif target != "auto":
        if "://" in target:
            raise ValueError(f"unknown scheme in the Ray address {shown}: use HOST:PORT, ray://HOST:PORT or 'auto'")
        host, port = _host_port(target, _GCS_PORT)
        _probe(host, port, connect_timeout, shown)
    try:
        ray.init(address=target, log_to_driver=False)
    except ConnectionError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ConnectionError(
            f"could not join a Ray cluster at {shown}: {first} Start one with `ray start --head` or give its "
            "address; leave the address out for a local Ray"
        ) from None
    return ray


def run_many_ray(specs: Iterable[RunSpec], *, address: str | None = None, progress: bool = True,
                 num_cpus: int | None = None, connect_timeout: float = CONNECT_TIMEOUT) -> list[dict]:
    """Run episodes as Ray tasks; records come back in the order of ``specs``.

    Parameters
    ----------
    specs : iterable of RunSpec
    address : str, optional
        Ray cluster address (see :func:`connect_ray`); None starts a local Ray (unless one is running).
    progress : bool
        Draw the harness's progress bar on stderr.
    num_cpus : int, optional
        CPUs of a local Ray started here (default: all).
    connect_timeout : float
        Seconds to wait for the cluster's port.

    Returns
    -------
    list of dict
        One record per spec (see :mod:`baselines.records`); a run that failed, or whose Ray
        worker died, gives a failed record.

    Examples
    --------
    >>> recs = run_many_ray([RunSpec("bounce", "cross", 2, seed=0, max_time=2.0)],
    ...                     progress=False, num_cpus=1)  # doctest: +SKIP
    >>> recs[0]["policy"], recs[0]["status"]  # doctest: +SKIP
    ('bounce', 'ok')
    """
    specs = list(specs)
    for s in specs:
        if not isinstance(s, RunSpec):
            raise TypeError(f"run_many_ray takes RunSpec objects, got {type(s).__name__}")
    ray = connect_ray(address, num_cpus=num_cpus, connect_timeout=connect_timeout)
    if not specs:
        return []
    # Ray pickles with cloudpickle: the registered factories travel with the tasks, whatever they are
    factories = ray.put(registered_factories(s.policy for s in specs))
    task = ray.remote(num_cpus=1)(run_recorded)
    refs = [task.remote(asdict(s), factories) for s in specs]
    index = {ref: i for i, ref in enumerate(refs)}
    out: list[dict | None] = [None] * len(refs)
    with RunProgress(len(refs), enabled=progress) as bar:
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                i = index[ref]
                try:
                    out[i] = ray.get(ref)
                except Exception as exc:  # noqa: BLE001 - a dead worker loses its run only
                    out[i] = failed_record(specs[i], exc, 0.0)
                bar.tick(out[i])
    return out  # type: ignore[return-value]
