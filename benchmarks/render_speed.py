"""Speed of the renderer: microseconds per add_sweeps and milliseconds per frame.

Five robots on ``kurabayashi1996`` (sweep radius 15), moving 2 map units per step
(e.g. 40 units/s at dt = 0.05) either on a random walk or in straight lanes.
``add_sweeps`` is timed over a whole episode, so the batched rasterisation is
included in its figure; ``render`` is timed on the swept state at the end.

Run::

    SDL_VIDEODRIVER=dummy python benchmarks/render_speed.py [--steps 5000] [--width 640]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

from areas import builtin_map  # noqa: E402
from sweep_env.render import Renderer  # noqa: E402

N_ROBOTS = 5
RADIUS = 15.0
STEP = 2.0


def random_walk(steps: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(30.0, 170.0, (N_ROBOTS, 2))
    head = rng.uniform(0.0, 2.0 * np.pi, N_ROBOTS)
    out = np.empty((steps, 2, N_ROBOTS, 2))
    for k in range(steps):
        head += rng.normal(0.0, 0.2, N_ROBOTS)
        new = np.clip(pos + STEP * np.c_[np.cos(head), np.sin(head)], 16.0, 184.0)
        out[k, 0], out[k, 1] = pos, new
        pos = new
    return out


def lanes(steps: int):
    """Back and forth along horizontal lanes, like a boustrophedon sweep."""
    y = np.linspace(20.0, 180.0, N_ROBOTS)
    s = (np.arange(steps + 1) * STEP) % 320.0
    x = 16.0 + np.where(s < 160.0, s, 320.0 - s)
    out = np.empty((steps, 2, N_ROBOTS, 2))
    out[:, 0, :, 0] = x[:-1, None]
    out[:, 1, :, 0] = x[1:, None]
    out[:, :, :, 1] = y
    return out


def time_add_sweeps(renderer: Renderer, motion: np.ndarray) -> float:
    renderer.reset()
    t0 = time.perf_counter()
    for a, b in motion:
        renderer.add_sweeps(a, b)
    renderer.layers()  # rasterise what is still buffered
    return (time.perf_counter() - t0) / len(motion) * 1e6


def time_render(renderer: Renderer, positions: np.ndarray, frames: int) -> float:
    heads = np.zeros(N_ROBOTS)
    renderer.render(positions, heads, 8.0, "warm-up")
    t0 = time.perf_counter()
    for k in range(frames):
        renderer.render(positions, heads, 8.0, f"frame {k}")
    return (time.perf_counter() - t0) / frames * 1e3


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args(argv)

    area = builtin_map("kurabayashi1996")
    renderer = Renderer(area, sweep_radius=RADIUS, n_robots=N_ROBOTS, width_px=args.width)
    walk = random_walk(args.steps)
    lane = lanes(args.steps)
    results = {
        "map": "kurabayashi1996",
        "n_robots": N_ROBOTS,
        "frame": [renderer.height, renderer.width],
        "block_px": renderer.block,
        "steps": args.steps,
        "add_sweeps_us_random_walk": time_add_sweeps(renderer, walk),
        "add_sweeps_us_lanes": time_add_sweeps(renderer, lane),
    }
    results["render_ms"] = time_render(renderer, lane[-1, 1], args.frames)
    human = Renderer(area, sweep_radius=RADIUS, n_robots=N_ROBOTS, width_px=args.width,
                     render_mode="human", fps=1e6)
    time_add_sweeps(human, lane)
    results["render_ms_human"] = time_render(human, lane[-1, 1], args.frames)
    human.close()
    renderer.close()

    print(f"kurabayashi1996, {N_ROBOTS} robots, frame {renderer.width}x{renderer.height} "
          f"(swept layers in {renderer.block}x{renderer.block} blocks), {args.steps} steps")
    print(f"  add_sweeps, random walk : {results['add_sweeps_us_random_walk']:8.1f} us/step")
    print(f"  add_sweeps, lanes       : {results['add_sweeps_us_lanes']:8.1f} us/step")
    print(f"  render rgb_array        : {results['render_ms']:8.2f} ms/frame")
    print(f"  render human (headless) : {results['render_ms_human']:8.2f} ms/frame")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    return results


if __name__ == "__main__":
    main()
