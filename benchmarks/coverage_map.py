"""Step cost of the optional ``coverage_map`` observation block (sweep_env.coverage_map).

Two environments, the default blocks and the default blocks plus ``coverage_map``, step
the same random actions from the same seed side by side (interleaved in blocks of
steps, so that the machine's load falls on both alike); the figure is the CPU time
(``time.process_time``) per step, median over the blocks, and the ratio with / without.

    python benchmarks/coverage_map.py --maps cross office kurabayashi1996 --steps 600
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from sweep_env import SweepEnv
from sweep_env.observations import OBS_BLOCKS


def measure(area: str, steps: int, block: int, robots: int, grid: int, seed: int = 0) -> dict:
    envs = {"without": SweepEnv(area=area, n_robots=robots, max_cycles=10**6, robot_sets=False),
            "with": SweepEnv(area=area, n_robots=robots, max_cycles=10**6, robot_sets=False,
                             obs_blocks=(*OBS_BLOCKS, "coverage_map"), coverage_grid=grid)}
    for env in envs.values():
        env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, size=(steps, robots, 2)).astype(np.float32)
    agents = envs["with"].possible_agents
    times = {name: [] for name in envs}
    for b in range(0, steps, block):
        for name, env in envs.items():
            t = time.process_time()
            for s in range(b, min(steps, b + block)):
                env.step({a: actions[s, i] for i, a in enumerate(agents)})
            times[name].append((time.process_time() - t) / (min(steps, b + block) - b))
    if not np.isclose(envs["with"].coverage, envs["without"].coverage):
        # the block changes no dynamics: the two episodes must sweep the same
        raise RuntimeError(f"{area}: coverage {envs['with'].coverage!r} with the coverage_map block and "
                           f"{envs['without'].coverage!r} without it after the same actions: the block changed "
                           "the dynamics, so the timings compare different episodes")
    med = {name: float(np.median(v)) * 1e3 for name, v in times.items()}
    return {"map": area, **med, "ratio": med["with"] / med["without"], "coverage": envs["with"].coverage}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--maps", nargs="+", default=["cross", "office", "kurabayashi1996"])
    p.add_argument("--steps", type=int, default=600)
    p.add_argument("--block", type=int, default=50, help="steps per interleaved block")
    p.add_argument("--robots", type=int, default=5)
    p.add_argument("--grid", type=int, default=8)
    args = p.parse_args(argv)
    for name in ("steps", "block", "robots", "grid"):
        if getattr(args, name) < 1:
            p.error(f"--{name} must be >= 1, got {getattr(args, name)}")
    # compile once outside the timing
    measure(args.maps[0], 10, 5, args.robots, args.grid)
    print(f"{time.strftime('%Y-%m-%d')}, {platform.machine()}, loaded machine; {args.robots} robots, random actions, "
          f"{args.steps} steps, coverage_grid {args.grid}; CPU ms per step, median of {args.block}-step blocks")
    print(f"{'map':18s} {'without':>8s} {'with':>8s} {'ratio':>6s} {'coverage':>9s}")
    for m in args.maps:
        r = measure(m, args.steps, args.block, args.robots, args.grid)
        print(f"{m:18s} {r['without']:8.3f} {r['with']:8.3f} {r['ratio']:6.3f} {r['coverage']:9.3f}")


if __name__ == "__main__":
    main()
