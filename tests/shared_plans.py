"""Plans of the built-in maps that several test modules read, made once per test session.

``plan_sweep`` is deterministic (``tests/test_planner.py`` checks it, also across processes) and no test
changes a plan it reads, so a plan made once serves every test that asks for the same map, team and
radius. Call these outside any ``monkeypatch`` of the planner: a patched plan must not be kept.
"""

from __future__ import annotations

import functools

from areas import builtin_map
from planners import Plan, plan_sweep


@functools.cache
def builtin_plan(name: str, k: int, r: float, method: str = "kurabayashi1996") -> Plan:
    """``plan_sweep(builtin_map(name), k, r, method=method)``, made once."""
    return plan_sweep(builtin_map(name), k, r, method=method)
