"""Progress of many runs on stderr, with tqdm: one bar shared by the process pool and the Ray backend.

Examples
--------
>>> with RunProgress(2, enabled=False) as bar:
...     bar.tick({"policy": "bounce", "map": "cross", "seed": 0, "status": "ok"})
...     bar.tick({"policy": "planned", "map": "cross", "seed": 0, "status": "failed"})
>>> bar.done, bar.failed
(2, 1)
"""

from __future__ import annotations

import sys

from tqdm import tqdm

__all__ = ["RunProgress"]


class RunProgress:
    """A progress bar over ``total`` runs that names the last run and counts the failed ones.

    Parameters
    ----------
    total : int
        Number of runs.
    enabled : bool
        Draw the bar (on stderr); a disabled bar still counts.
    """

    def __init__(self, total: int, *, enabled: bool = True):
        self.done = 0
        self.failed = 0
        self._bar = tqdm(total=total, disable=not enabled or total <= 0, file=sys.stderr, unit="run",
                         dynamic_ncols=True, leave=True)

    def tick(self, record: dict) -> None:
        """One more run finished, with this record."""
        self.done += 1
        if record.get("status") == "failed":
            self.failed += 1
        last = f"{record['policy']} {record['map']} seed {record['seed']}"
        self._bar.set_postfix_str(last + (f", {self.failed} failed" if self.failed else ""), refresh=False)
        self._bar.update(1)

    def close(self) -> None:
        self._bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
