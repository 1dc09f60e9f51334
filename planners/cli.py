"""sweep-plan: plan a cooperative sweep from the command line.

    sweep-plan MAP --robots K --radius R [--out plan.json] [--png plan.png] [--nav2 DIR] [--geojson FILE]
    sweep-plan MAP --speeds 1 1 0.5 [--radii 15 15 10]     (a mixed team: one speed and radius per robot)

MAP is a built-in map name (``sweep-plan --list``), a WKT/GeoJSON file, a ROS
map_server ``.yaml`` (with its PGM/PNG image) or a MovingAI ``.map`` grid. It prints
the work area, the coverable area (what a disc of radius R can touch at all), the
share of the coverable area the plan sweeps, the tour length T, the makespan and T
over the area bound. Output files are checked before the planning starts.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from areas import load_area, map_names
from areas.checks import check_output_file

from .boustrophedon import plan_boustrophedon
from .inputs import MAX_AREA_RATIO
from .pipeline import METHODS, plan_sweep


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sweep-plan", description=__doc__.split("\n\n")[0])
    p.add_argument("map", nargs="?",
                   help="built-in map name, WKT/GeoJSON file, ROS map_server .yaml or MovingAI .map file")
    p.add_argument("--robots", "-k", type=int, default=None,
                   help="number of robots (default 5, or as many as --speeds/--radii give)")
    p.add_argument("--radius", "-r", type=float, default=15.0, help="sweep radius in map units (default 15)")
    p.add_argument("--planner", choices=["contour", "boustrophedon"], default="contour",
                   help="contour-parallel (the paper's) or direction-parallel (default contour)")
    p.add_argument("--method", choices=METHODS, default="kurabayashi1996",
                   help="with --planner contour: the paper's rings (kurabayashi1996, default) or hybrid "
                        "(headland rings and lanes, kept where its tour is shorter)")
    p.add_argument("--speed", type=float, default=None, help="balance time: robot speed (units/s)")
    p.add_argument("--turn-rate", type=float, default=None, help="with --speed or --speeds: turn rate in rad/s")
    p.add_argument("--speeds", type=float, nargs="+", metavar="V",
                   help="a mixed team: each robot's speed (units/s); the tour is cut by time")
    p.add_argument("--radii", type=float, nargs="+", metavar="R",
                   help="a mixed team: each robot's sweep radius (one region per radius); replaces --radius")
    p.add_argument("--out", type=Path, help="write the plan as JSON here")
    p.add_argument("--png", type=Path, help="write a figure of the plan here")
    p.add_argument("--max-area-ratio", type=float, default=MAX_AREA_RATIO,
                   help=f"refuse a work area / r^2 above this (default {MAX_AREA_RATIO:g}: about a minute)")
    p.add_argument("--nav2", type=Path, metavar="DIR",
                   help="write one nav_msgs/Path YAML per robot (robot_<i>.yaml) into DIR, for Nav2's FollowPath")
    p.add_argument("--frame-id", default="map", help="with --nav2: the frame of the poses (default map)")
    p.add_argument("--geojson", type=Path, metavar="FILE", help="write the paths and the work area as GeoJSON here")
    g = p.add_argument_group("grid maps (ROS map_server .yaml, MovingAI .map)")
    g.add_argument("--seed-point", type=float, nargs=2, metavar=("X", "Y"),
                   help="keep the free component containing this map point (default: the largest)")
    g.add_argument("--min-feature", type=float, default=None,
                   help="drop specks less than this many pixels across (default 3 for .yaml, 0 for .map)")
    g.add_argument("--inflate", type=float, default=None, help="grow obstacles by this distance in map units")
    g.add_argument("--smooth", action="store_true",
                   help="simplify the free space within one pixel, never leaving the free pixels")
    g.add_argument("--cell-size", type=float, default=None, help="a .map file's cell side in map units (default 1)")
    p.add_argument("--list", action="store_true", help="list the built-in maps and exit")
    return p


def _grid_options(args) -> dict:
    """The grid-map options given on the command line (load_area refuses them for other maps)."""
    given = {"seed_point": None if args.seed_point is None else tuple(args.seed_point),
             "min_feature": args.min_feature, "inflate": args.inflate, "cell_size": args.cell_size,
             "smooth": True if args.smooth else None}
    return {k: v for k, v in given.items() if v is not None}


def _report(plan, args) -> None:
    d = plan.diagnostics
    work, cov = d["work_area"], d["coverable_area"]
    bound = d.get("area_bound_tour")
    radius = f"radii {' '.join(f'{r:g}' for r in plan.radii)}" if plan.radii else f"radius {args.radius:g}"
    print(f"map {args.map}: {args.robots} robots, {radius}, planner {args.planner}")
    print(f"work area {work:.1f}   coverable area {cov:.1f} ({100 * cov / work:.2f} % of the work area)")
    if cov < 0.99 * work:
        print(f"  {work - cov:.1f} of the work area is out of reach of a disc of radius {args.radius:g} "
              f"(corners, and passages at most 2r = {2 * args.radius:g} wide)")
    print(f"covered {100 * d['coverage']:.3f} % of the coverable area ({cov - d['uncovered_area']:.1f} of {cov:.1f})")
    if bound is not None:
        ratio = f"{plan.tour_length / bound:.3f}" if bound > 0 else "n/a"
        print(f"tour length T = {plan.tour_length:.1f}   area bound = {bound:.1f}   T / bound = {ratio}")
    mixed = plan.speeds is not None or plan.radii is not None
    extra = f" {'speed':>6} {'radius':>6} {'time':>9}" if mixed else ""
    print(f"{'robot':>5} {'C_i':>9} {'L1 sweep':>9} {'L2 move':>9} {'turn rad':>9}{extra}")
    speeds = plan.speeds or [1.0] * plan.n_robots
    radii = plan.radii or [plan.radius] * plan.n_robots
    for i, (c, a, b, t) in enumerate(zip(plan.costs, plan.sweep_lengths, plan.deadhead_lengths, plan.turning,
                                         strict=True)):
        more = f" {speeds[i]:>6g} {radii[i]:>6g} {plan.times[i]:>9.1f}" if mixed else ""
        print(f"{i:>5} {c:>9.1f} {a:>9.1f} {b:>9.1f} {t:>9.2f}{more}")
    print(f"makespan max C_i = {plan.makespan:.1f}   T / k = {plan.tour_length / args.robots:.1f}   "
          f"planning time {d['timings']['total']:.3f} s")
    if mixed:
        line = f"planned time max t_i = {max(plan.times):.1f}"
        if d.get("capability_bound"):
            line += (f"   capability bound = {d['capability_bound']:.1f}   "
                     f"time / bound = {d['time_over_bound']:.3f}")
        print(line)
    if d.get("repairs"):
        print(f"geometry repairs: {d['repairs']}")


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.list:
        print("\n".join(map_names()))
        return 0
    if args.map is None:
        parser.error("give a MAP (a built-in name or a WKT/GeoJSON file); --list shows the names")
    if args.turn_rate is not None and args.speed is None and args.speeds is None:
        parser.error("--turn-rate needs --speed or --speeds")
    if args.speed is not None and args.speeds is not None:
        parser.error("give --speed (one for all) or --speeds (one per robot), not both")
    if args.method != "kurabayashi1996" and args.planner != "contour":
        parser.error("--method is an option of --planner contour")
    if args.radii and len(set(args.radii)) > 1 and args.planner != "contour":
        parser.error("different --radii need --planner contour (boustrophedon sweeps with one radius)")
    given = [len(v) for v in (args.speeds, args.radii) if v]
    if args.robots is None:
        args.robots = given[0] if given else 5
    try:
        for path, what in ((args.out, "--out"), (args.png, "--png"), (args.geojson, "--geojson")):
            if path is not None:
                check_output_file(path, what)
        area = load_area(args.map, **_grid_options(args))
        planner = plan_sweep if args.planner == "contour" else plan_boustrophedon
        options = {} if args.speed is None else {"speed": args.speed, "turn_rate": args.turn_rate}
        if args.speeds is not None:
            options = {"speeds": args.speeds, "turn_rate": args.turn_rate}
        if args.radii is not None:
            options["radii"] = args.radii
        if args.planner == "contour":
            options["method"] = args.method
        radius = None if args.radii is not None else args.radius
        plan = planner(area, args.robots, radius, max_area_ratio=args.max_area_ratio, **options)
    except (TypeError, ValueError) as exc:
        print(f"sweep-plan: error: {exc}", file=sys.stderr)
        return 2
    _report(plan, args)
    try:
        if args.out:
            plan.to_json(args.out)
            print(f"wrote {args.out}")
        if args.png:
            import matplotlib

            matplotlib.use("Agg")
            from .plot import plot_plan

            fig = plot_plan(plan, area)
            fig.savefig(args.png, dpi=120, bbox_inches="tight")
            print(f"wrote {args.png}")
        if args.nav2:
            files = plan.to_nav2(args.nav2, frame_id=args.frame_id)
            print(f"wrote {len(files)} Nav2 paths to {args.nav2}")
        if args.geojson:
            plan.to_geojson(args.geojson, area=area)
            print(f"wrote {args.geojson}")
    except (OSError, ValueError) as exc:
        what = getattr(exc, "filename", None) or "the output"
        print(f"sweep-plan: error: cannot write {what}: {getattr(exc, 'strerror', None) or exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
