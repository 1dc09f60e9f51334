"""_pair_conflicts' time bounds (``since``, ``until``) give the very numbers of the unbounded search.

resolve_conflicts relies on it: its earliest-conflict search looks at each pair only up to the
earliest start so far, and must pick the same conflicts (so the same waits) as a full search.
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from planners.schedule import RobotSchedule, _pair_conflicts

_point = st.tuples(st.floats(0, 30), st.floats(0, 30))


@st.composite
def _pair(draw):
    paths = [draw(st.lists(_point, min_size=1, max_size=6)) for _ in range(2)]
    speeds = [draw(st.floats(0.5, 3.0)) for _ in range(2)]
    waits = [[(draw(st.floats(0, 60)), draw(st.floats(0.1, 10)))] if draw(st.booleans()) else [] for _ in range(2)]
    a, b = (RobotSchedule.drive(p, v, waits=w) for p, v, w in zip(paths, speeds, waits, strict=True))
    horizon = max(a.end_time, b.end_time)
    since = draw(st.one_of(st.just(0.0), st.floats(0.0, horizon * 1.2 + 1.0)))
    until = draw(st.floats(0.0, horizon * 1.2 + 1.0))
    return a, b, draw(st.floats(0.5, 8.0)), horizon, since, until


@settings(max_examples=300, deadline=None)
@given(_pair())
def test_until_finds_the_same_starts(case):
    a, b, reach, horizon, since, until = case
    full = _pair_conflicts(a, b, reach, (0, 1), horizon, since)
    cut = _pair_conflicts(a, b, reach, (0, 1), horizon, since, until=until)
    # every conflict that starts before until, with its exact start; all but the last found are whole
    want = [c for c in full if c.start < until]
    got = [c for c in cut if c.start < until]
    assert [c.start for c in got] == [c.start for c in want]
    assert got[:-1] == want[:-1]
    assert all(c in full or c is cut[-1] for c in cut)  # only the last may be cut short
