"""sweep-plan: plan a cooperative sweep from the command line.

    sweep-plan MAP --robots K --radius R [--out plan.json] [--png plan.png]

MAP is a built-in map name (``sweep-plan --list``) or a WKT/GeoJSON file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from areas import load_area, map_names

from .boustrophedon import plan_boustrophedon
from .pipeline import plan_sweep


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sweep-plan", description=__doc__.split("\n\n")[0])
    p.add_argument("map", nargs="?", help="built-in map name or WKT/GeoJSON file")
    p.add_argument("--robots", "-k", type=int, default=5, help="number of robots (default 5)")
    p.add_argument("--radius", "-r", type=float, default=15.0, help="sweep radius in map units (default 15)")
    p.add_argument("--planner", choices=["contour", "boustrophedon"], default="contour",
                   help="contour-parallel (the paper's) or direction-parallel (default contour)")
    p.add_argument("--speed", type=float, default=None, help="balance time: robot speed (units/s)")
    p.add_argument("--turn-rate", type=float, default=None, help="with --speed: turn rate in rad/s")
    p.add_argument("--out", type=Path, help="write the plan as JSON here")
    p.add_argument("--png", type=Path, help="write a figure of the plan here")
    p.add_argument("--list", action="store_true", help="list the built-in maps and exit")
    return p


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.list:
        print("\n".join(map_names()))
        return 0
    if args.map is None:
        _parser().error("give a MAP (a built-in name or a WKT/GeoJSON file); --list shows the names")
    if args.turn_rate is not None and args.speed is None:
        _parser().error("--turn-rate needs --speed")
    try:
        area = load_area(args.map)
        planner = plan_sweep if args.planner == "contour" else plan_boustrophedon
        plan = planner(area, args.robots, args.radius,
                       **({"speed": args.speed, "turn_rate": args.turn_rate} if args.speed else {}))
    except (TypeError, ValueError) as exc:
        print(f"sweep-plan: error: {exc}", file=sys.stderr)
        return 2
    d = plan.diagnostics
    print(f"map {args.map}: {args.robots} robots, radius {args.radius:g}, planner {args.planner}")
    print(f"tour length T = {plan.tour_length:.1f}   area bound = {d['area_bound_tour']:.1f}   "
          f"T / bound = {plan.tour_length / d['area_bound_tour']:.3f}")
    print(f"coverage of the coverable area: {100 * d['coverage']:.3f} %   planning time {d['timings']['total']:.3f} s")
    print(f"{'robot':>5} {'C_i':>9} {'L1 sweep':>9} {'L2 move':>9} {'turn rad':>9}")
    for i, (c, a, b, t) in enumerate(zip(plan.costs, plan.sweep_lengths, plan.deadhead_lengths, plan.turning,
                                         strict=True)):
        print(f"{i:>5} {c:>9.1f} {a:>9.1f} {b:>9.1f} {t:>9.2f}")
    print(f"max C_i = {plan.makespan:.1f}   T / k = {plan.tour_length / args.robots:.1f}")
    for path in (args.out, args.png):
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
