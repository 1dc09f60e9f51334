"""Per-step CPU time of the planned team's policy (``PlannedSweepPolicy.act``), 5 and 50 robots.

At every step the policy's safety net updates a floor per pair of robots
(:meth:`baselines.planned.PlannedSweepPolicy._update_floors`) and reads each robot's floors; at
50 robots that is 1225 pairs per step. Reported per team size: the CPU milliseconds
(``time.process_time``) of ``act`` per step and of ``_update_floors`` alone, medians over blocks of
steps; planning (``reset``) is not timed. ``--trace out.txt`` writes every step's actions as
``repr`` of the floats, so that two commits can be checked to give the same episode (``cmp``).

Run: ``python benchmarks/safety_net_step.py [--robots 5 50] [--steps 200] [--trace out.txt]``
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import sweep_env
from baselines.planned import PlannedSweepPolicy


def measure(robots: int, steps: int, block: int, area: str, seed: int = 0, trace=None) -> dict:
    env = sweep_env.parallel_env(area=area, n_robots=robots, max_cycles=10**6)
    obs, _ = env.reset(seed=seed)
    policy = PlannedSweepPolicy()
    fresh = policy.reset(env, seed)
    if fresh is not None:
        obs = fresh
    floors_cpu = []
    update = policy._update_floors

    def timed(*args):
        t = time.process_time()
        update(*args)
        floors_cpu.append(time.process_time() - t)

    policy._update_floors = timed
    acts = []
    for _ in range(steps):
        t = time.process_time()
        actions = policy.act(obs)
        acts.append(time.process_time() - t)
        if trace is not None:
            trace.write(repr([actions[a].tolist() for a in sorted(actions)]) + "\n")
        obs, *_ = env.step(actions)
        if not env.agents:
            break
    env.close()

    def med(v):
        return 1e3 * statistics.median(statistics.fmean(v[i:i + block]) for i in range(0, len(v), block))

    return {"robots": robots, "steps": len(acts), "act_ms": med(acts), "floors_ms": med(floors_cpu),
            "give_way": policy.give_way_events}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--robots", type=int, nargs="+", default=[5, 50])
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--block", type=int, default=20, help="steps per block of the median")
    p.add_argument("--map", default="kurabayashi1996")
    p.add_argument("--trace", help="write every step's actions here")
    args = p.parse_args(argv)
    for name in ("steps", "block"):
        if getattr(args, name) < 1:
            p.error(f"--{name} must be >= 1, got {getattr(args, name)}")
    if min(args.robots) < 1:
        p.error(f"--robots must be >= 1, got {args.robots}")
    trace = open(args.trace, "w") if args.trace else None
    print(f"{time.strftime('%Y-%m-%d')}, {platform.machine()}, loaded machine; map {args.map}, random starts "
          f"(seed 0), {args.steps} steps; CPU ms per step, median of {args.block}-step blocks")
    print(f"{'robots':>6s} {'steps':>6s} {'act_ms':>8s} {'floors_ms':>9s} {'give_way':>8s}")
    for k in args.robots:
        r = measure(k, args.steps, args.block, args.map, trace=trace)
        print(f"{r['robots']:6d} {r['steps']:6d} {r['act_ms']:8.3f} {r['floors_ms']:9.3f} {r['give_way']:8d}",
              flush=True)
    if trace is not None:
        trace.close()


if __name__ == "__main__":
    main()
