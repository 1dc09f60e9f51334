"""CPU per collected step: TorchRL's ``Collector`` on the ``PettingZooWrapper`` against ``LeanCollector``.

Both collect the same batches (``tests/test_torchrl.py`` checks them key by key) from one
environment copy in this process with the same actor (a fresh ``make_actor``, sampling).
Blocks of ``--frames`` steps alternate between the two (``--blocks`` of each, the first
pair dropped as warm-up), and each block's ``time.process_time`` per step is kept; the
medians and their ratio are printed. On a loaded machine process time still counts only
this process's own work.

Measured for the README (2026-12-17, x86_64, 2 cores, loaded)::

    python benchmarks/torchrl_collect.py --frames 240 --blocks 5
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]


def _example():
    spec = importlib.util.spec_from_file_location("torchrl_mappo", ROOT / "examples" / "torchrl_mappo.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--frames", type=int, default=240, help="steps per block")
    p.add_argument("--blocks", type=int, default=5, help="blocks of each collector (the first pair is warm-up)")
    p.add_argument("--area", default="random")
    p.add_argument("--robots", type=int, default=5)
    p.add_argument("--dt", type=float, default=0.25)
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    from torchrl.collectors import Collector

    from baselines.torchrl_policy import make_actor
    from sweep_env import torchrl_env
    from sweep_env.observations import OBS_BLOCKS

    mappo = _example()
    kw = {"area": args.area, "n_robots": args.robots, "dt": args.dt, "max_cycles": 240, "robot_sets": False,
          "obs_blocks": [*OBS_BLOCKS, "coverage_map"], "coverage_grid": 8}
    env = torchrl_env(seed=0, **kw)
    torch.manual_seed(0)
    actor = make_actor(env.observation_spec["robot", "observation"].shape[-1])
    total = args.frames * args.blocks
    wrapped = iter(Collector(env, actor, frames_per_batch=args.frames, total_frames=total))
    lean = iter(mappo.LeanCollector(1, kw, 0, actor, args.frames, total))
    ms = {"torchrl": [], "lean": []}
    for _ in range(args.blocks):
        for name, it in (("torchrl", wrapped), ("lean", lean)):
            t = time.process_time()
            next(it)
            ms[name].append(1000.0 * (time.process_time() - t) / args.frames)
    med = {k: statistics.median(v[1:]) for k, v in ms.items()}
    print(f"{args.robots} robots, dt {args.dt:g}, area {args.area!r}, {args.blocks - 1} blocks of {args.frames} "
          f"steps each after warm-up: CPU ms per step, median  Collector+PettingZooWrapper {med['torchrl']:.2f}  "
          f"LeanCollector {med['lean']:.2f}  ratio {med['torchrl'] / med['lean']:.2f}")
    return {"median_ms": med, "blocks_ms": ms}


if __name__ == "__main__":
    main()
