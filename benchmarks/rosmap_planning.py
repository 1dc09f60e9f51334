"""Loading and planning on ROS occupancy-grid maps of building floors (5 cm pixels).

    python benchmarks/rosmap_planning.py [--sizes 12x8 20x12 40x25] [--robots 3] [--radius 0.25]
                                         [--repeats 3] [--smooth] [--quick] [--png FILE]
    python benchmarks/rosmap_planning.py --frames

For each floor size, writes :func:`areas.rosmap.synthetic_floor_map` (rooms, corridor,
doorways, a pillared hall, tables, ragged walls, noise specks, an unexplored room) as
PGM + YAML, then times ``load_area(yaml)`` (median of ``--repeats``) and one
``plan_sweep(area, k, r)``, and prints a table: map, pixels, load s, plan s, T / area bound,
coverage of the coverable area, and the planner's step timings. ``--smooth`` adds a row per
size with ``smooth=True``. Also times tracing a 1000 x 1000 map with 1 % noise pixels.
``--png`` draws the first map: its image with the traced polygon, and the plan over the image.

``--frames`` measures what the local frame and the relative defaults change (issue 12, large
coordinates, units and scale): the issue's 20 x 10 m room (r = 0.3 m, 3 robots) planned at the
origin and at (5e5, 4e6) (T and coverage); the planned team on it in the environment at 20 m/s
(6.7 r per step) with and without the follower's corner tolerance; and the 12 x 8 m floor at
its default speed, at the origin and at a UTM-like origin (coverage, completion and planned time).
"""

from __future__ import annotations

import argparse
import platform
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import median_time  # benchmarks/timing.py (scripts run from this folder)

from areas import load_area
from areas.raster import free_faces
from areas.rosmap import read_rosmap, synthetic_floor_map
from planners import plan_sweep


def _figure(png: Path, yaml_path: Path, area, plan, plan_s: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from planners.plot import plot_plan

    m = read_rosmap(yaml_path)
    image = np.where(m.cells == 0, 1.0, np.where(m.cells < 0, 0.8, 0.0))
    fig, (left, right) = plt.subplots(1, 2, figsize=(14, 4.8))
    left.imshow(image, cmap="gray", vmin=0, vmax=1, extent=m.extent, interpolation="nearest")
    for ring in [area.exterior, *area.interiors]:
        left.plot(*ring.xy, color="#d62728", lw=0.8)
    left.set_title(f"{yaml_path.name}: {m.cells.shape[1]} x {m.cells.shape[0]} px at {m.resolution:g} m, "
                   f"free space traced ({len(area.interiors)} holes)", fontsize=9)
    left.set_aspect("equal")
    right.imshow(image, cmap="gray", vmin=0, vmax=1, extent=m.extent, interpolation="nearest", alpha=0.5)
    d = plan.diagnostics
    plot_plan(plan, area, ax=right, show_swept=False,
              title=f"{plan.n_robots} robots, r = {plan.radius:g} m: planned in {plan_s:.1f} s, "
                    f"coverage {100 * d['coverage']:.2f} %, T / bound {d['tour_over_bound']:.3f}")
    right.title.set_fontsize(9)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=130, bbox_inches="tight")
    print(f"wrote {png}")


def _size(text: str) -> tuple[float, float]:
    w, h = text.lower().split("x")
    return float(w), float(h)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", nargs="+", default=["12x8", "16x10", "20x12", "40x25"],
                    help="floor sizes in metres, WxH (default 12x8 16x10 20x12 40x25)")
    ap.add_argument("--robots", type=int, default=3)
    ap.add_argument("--radius", type=float, default=0.25)
    ap.add_argument("--repeats", type=int, default=3, help="repeats of the load (the plan runs once)")
    ap.add_argument("--smooth", action="store_true", help="also plan on the smoothed polygon")
    ap.add_argument("--quick", action="store_true", help="the 12 x 8 m floor only, one repeat")
    ap.add_argument("--png", type=Path, help="draw the first map, its polygon and its plan here")
    ap.add_argument("--frames", action="store_true",
                    help="large coordinates and metre-scale speeds instead (see the module docstring)")
    args = ap.parse_args(argv)
    if args.frames:
        return frames()
    sizes = ["12x8"] if args.quick else args.sizes
    reps = 1 if args.quick else args.repeats
    print(f"# ROS map planning, k = {args.robots}, r = {args.radius:g} m, 5 cm pixels; {time.strftime('%Y-%m-%d')}, "
          f"{platform.machine()}, Python {platform.python_version()}; load: median of {reps}, plan: one run")
    print(f"{'map':18s} {'pixels':>9} {'vertices':>8} {'load s':>7} {'plan s':>8} {'T/bound':>8} {'coverage':>9}  "
          "steps (s)")
    with tempfile.TemporaryDirectory() as tmp:
        for text in sizes:
            w, h = _size(text)
            yaml_path = synthetic_floor_map(Path(tmp) / f"floor_{text}.yaml", width=w, height=h,
                                            specks=int(0.3 * w * h))
            for smooth in (False, True) if args.smooth else (False,):
                load_s, area = median_time(lambda p=yaml_path, s=smooth: load_area(p, smooth=s), reps)
                t0 = time.perf_counter()
                plan = plan_sweep(area, args.robots, args.radius)
                plan_s = time.perf_counter() - t0
                d = plan.diagnostics
                steps = ", ".join(f"{k} {v:.2f}" for k, v in d["timings"].items() if k != "total")
                rows, cols = round(h / 0.05), round(w / 0.05)
                name = f"floor {text} m" + (" smooth" if smooth else "")
                vertices = sum(len(r.coords) for r in [area.exterior, *area.interiors])
                print(f"{name:18s} {f'{cols}x{rows}':>9} {vertices:>8} {load_s:>7.3f} {plan_s:>8.2f} "
                      f"{d['tour_over_bound']:>8.3f} {100 * d['coverage']:>8.3f}%  {steps}"
                      + (f"  repairs {d['repairs']}" if d.get("repairs") else ""), flush=True)
                if args.png is not None and text == sizes[0] and not smooth:
                    _figure(args.png, yaml_path, area, plan, plan_s)
    rng = np.random.default_rng(0)
    noisy = rng.random((1000, 1000)) > 0.01
    trace_s, faces = median_time(lambda: free_faces(noisy), reps)
    print(f"# tracing a 1000 x 1000 grid with 1 % noise pixels ({len(faces[0].interiors)} holes): "
          f"{trace_s:.3f} s (median of {reps})")


def frames() -> None:
    """The figures of ``--frames``."""
    import shapely
    from shapely import affinity
    from shapely.geometry import box

    import baselines.planned as planned
    from baselines.episode import run_episode
    from baselines.follow import PathFollower
    from baselines.spec import RunSpec

    print(f"# local frames and metre-scale speeds; {time.strftime('%Y-%m-%d')}, {platform.machine()}, "
          f"Python {platform.python_version()}")
    room = box(0, 0, 20, 10)
    for d in ((0.0, 0.0), (5e5, 4e6), (512345.678, 4012345.678)):
        t0 = time.perf_counter()
        plan = plan_sweep(affinity.translate(room, *d), 3, 0.3)
        print(f"room 20 x 10 m at ({d[0]:.3f}, {d[1]:.3f}), r = 0.3, k = 3: T = {plan.tour_length:.6f}, makespan "
              f"{plan.makespan:.6f}, coverage {100 * plan.diagnostics['coverage']:.4f} %, "
              f"{time.perf_counter() - t0:.2f} s")

    class CutsCorners(PathFollower):  # the follower as it was: a whole step of travel, corners or not
        def __init__(self, *a, corner_tol=None, **k):
            super().__init__(*a, **k)

    with tempfile.TemporaryDirectory() as tmp:
        wkt = Path(tmp) / "room.wkt"
        wkt.write_text(shapely.to_wkt(room))
        kept = planned.PathFollower
        for name, follower in (("corner_tol = 0.1 r", kept), ("no corner tolerance", CutsCorners)):
            planned.PathFollower = follower
            try:
                rec = run_episode(RunSpec("planned", str(wkt), n_robots=3, radius=0.3, seed=0, max_time=120.0,
                                          env_kwargs={"max_speed": 20.0}))
            finally:
                planned.PathFollower = kept
            print(f"room, planned team at 20 m/s, {name}: coverage {100 * rec['coverage']:.2f} %, completion "
                  f"{rec['completion_time']} s, planned {rec['planned_time']:.2f} s")
        for origin in ((0.0, 0.0, 0.0), (500000.0, 4000000.0, 0.0)):
            yaml_path = synthetic_floor_map(Path(tmp) / "floor.yaml", width=12.0, height=8.0, specks=30,
                                            origin=origin)
            rec = run_episode(RunSpec("planned", str(yaml_path), n_robots=3, radius=0.25, seed=0, max_time=400.0))
            print(f"floor 12 x 8 m at ({origin[0]:g}, {origin[1]:g}), r = 0.25, k = 3, default speed "
                  f"(1/3 m/s): coverage {100 * rec['coverage']:.2f} %, completion {rec['completion_time']:.1f} s, "
                  f"planned {rec['planned_time']:.1f} s, collisions {rec['collisions']}")


if __name__ == "__main__":
    main()
