"""CPU time of the first re-plan with and without the waits pass's memo, interleaved in one process.

The scenario of ``replan_speed.py`` (5 robots, r = 15, one and two robots fail at 25 % of the planned
time, every choice: 15 per map). Each re-plan runs on a fresh plan from plan_sweep, once with the memo
(:meth:`planners.conflicts._Robot.drive` keeps schedules per waits, ``_Robot.conflicts`` keeps pair
checks) and once with both bypassed (every schedule driven and every pair checked afresh, as before
the memo), alternating; the fastest of ``--repeats`` per choice, summed over the choices. The re-plans
must be the same both ways (the script checks it).

Run (from this folder): ``PYTHONPATH=.. python replan_waits_memo.py [--repeats 3]``
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np
from replan_speed import MAPS, K, R, scenario

from areas import builtin_map
from planners import conflicts as cm
from planners import plan_sweep, replan

MEMO = (cm._Robot.drive, cm._Robot.conflicts)


def fresh_drive(self, waits):
    return cm._delayed(self.route.drive(self.speed, waits), self.late)


def fresh_conflicts(self, sched, other, *args, until=np.inf):
    return cm._pair_conflicts(sched, other, *args, until=until)


def timed(area, progress, alive, at, memo: bool):
    cm._Robot.drive, cm._Robot.conflicts = MEMO if memo else (fresh_drive, fresh_conflicts)
    plan = plan_sweep(area, K, R)
    t0 = time.process_time()
    new = replan(plan, progress, alive, at)
    return time.process_time() - t0, new


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"{'map':16s} {'fail':>4s} {'fresh_s':>8s} {'memo_s':>8s} {'memo/fresh':>10s}")
    for name in MAPS:
        area = builtin_map(name)
        plan = plan_sweep(area, K, R)
        for n_fail in (1, 2):
            tot = {True: 0.0, False: 0.0}
            for failed in itertools.combinations(range(K), n_fail):
                progress, alive, at = scenario(plan, failed)
                best, out = {True: np.inf, False: np.inf}, {}
                for _ in range(args.repeats):
                    for memo in (False, True):
                        t, out[memo] = timed(area, progress, alive, at, memo)
                        best[memo] = min(best[memo], t)
                assert out[True].waits == out[False].waits and out[True].makespan == out[False].makespan
                for memo in best:
                    tot[memo] += best[memo]
            print(f"{name:16s} {n_fail:4d} {tot[False]:8.3f} {tot[True]:8.3f} {tot[True] / tot[False]:10.3f}")
    cm._Robot.drive, cm._Robot.conflicts = MEMO


if __name__ == "__main__":
    main()
