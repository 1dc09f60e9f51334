"""Plan a cooperative sweep of a floor plan and draw it (the paper's Fig. 11).

    python examples/plan_and_plot.py [--map kurabayashi1996|FILE] [--robots 5] [--radius 15] [--png plan.png]

Prints the work area, the coverable area and the share of it swept, the tour length
T, each robot's cost C_i (sweeping and moving parts), the makespan beside T / k and
the area bound, then saves the figure.
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")

from areas import load_area  # noqa: E402
from planners import plan_sweep  # noqa: E402
from planners.plot import plot_plan  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", default="kurabayashi1996", help="built-in map name or WKT/GeoJSON file")
    ap.add_argument("--robots", type=int, default=5)
    ap.add_argument("--radius", type=float, default=15.0)
    ap.add_argument("--png", default="plan.png")
    args = ap.parse_args(argv)

    area = load_area(args.map)
    plan = plan_sweep(area, args.robots, args.radius)
    d = plan.diagnostics
    bound = d["area_bound_tour"]
    print(f"work area {d['work_area']:.1f}, coverable {d['coverable_area']:.1f}, "
          f"covered {100 * d['coverage']:.3f} % of the coverable area")
    print(f"T = {plan.tour_length:.1f} (area bound {bound:.1f}, ratio {plan.tour_length / bound:.3f})")
    for i, (c, l1, l2) in enumerate(zip(plan.costs, plan.sweep_lengths, plan.deadhead_lengths, strict=True)):
        print(f"robot {i}: C = {c:.1f} = sweep {l1:.1f} + move {l2:.1f}")
    print(f"max C_i = {plan.makespan:.1f}, T / k = {plan.tour_length / args.robots:.1f}")
    fig = plot_plan(plan, area)
    fig.savefig(args.png, dpi=120, bbox_inches="tight")
    print(f"wrote {args.png}")
    return plan


if __name__ == "__main__":
    main()
