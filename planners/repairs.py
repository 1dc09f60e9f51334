"""Counting repairs: fallbacks that change a result are reported, never silent.

A *repair* is a fallback that gives a different answer from the one the
algorithm meant to compute: an overlay retried on a snapping grid, a geometry
made valid, a buffer that GEOS returned invalid built again in pieces, a spiral
cut left out because GEOS failed on it. The planners count each kind into one
:class:`Repairs` per plan, and ``plan.diagnostics["repairs"]`` holds the
non-zero counters (``{}`` when none happened), so a test can assert that none
did and a user can see that one did.

The spiral-cut rollback (the uncut tour kept when the cuts together leave too
much unswept) is the designed check, not a repair, and is not counted.

Examples
--------
>>> rep = Repairs()
>>> rep.count("union.grid")
>>> rep.count("union.grid")
>>> rep.as_dict()
{'union.grid': 2}
>>> count(None, "union.grid")  # no counter given: nothing to record
>>> Repairs().as_dict()
{}
"""

from __future__ import annotations

import threading

__all__ = ["Repairs", "count"]


class Repairs:
    """Thread-safe counters of repairs by name (the spacing candidates are built in threads).

    Examples
    --------
    >>> rep = Repairs()
    >>> rep.count("buffer.pieces", 3)
    >>> rep.as_dict()
    {'buffer.pieces': 3}
    """

    def __init__(self):
        self._counts: dict[str, int] = {}
        self._lock = threading.Lock()

    def count(self, name: str, n: int = 1) -> None:
        """Add ``n`` repairs of kind ``name``."""
        if n:
            with self._lock:
                self._counts[name] = self._counts.get(name, 0) + int(n)

    def as_dict(self) -> dict[str, int]:
        """The non-zero counters, sorted by name (``{}`` when none happened)."""
        with self._lock:
            return {k: v for k, v in sorted(self._counts.items()) if v}

    def __repr__(self) -> str:
        return f"Repairs({self.as_dict()!r})"


def count(repairs: Repairs | None, name: str, n: int = 1) -> None:
    """``repairs.count(name, n)`` where a counter was given (the geometry helpers take an optional one)."""
    if repairs is not None:
        repairs.count(name, n)
