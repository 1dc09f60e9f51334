"""Figures of plans in the style of the paper's Fig. 11: the area, obstacles, each robot's path.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> from areas import builtin_map
>>> from planners import plan_sweep
>>> area = builtin_map("cross")
>>> fig = plot_plan(plan_sweep(area, 3, 15.0), area)
>>> len(fig.axes)
1
"""

from __future__ import annotations

import numpy as np
from shapely.geometry import MultiPolygon, Polygon

from areas.palette import robot_color

__all__ = ["plot_plan"]


def _fill(ax, geom, **kw):
    polys = geom.geoms if isinstance(geom, MultiPolygon) else [geom]
    for p in polys:
        if isinstance(p, Polygon) and not p.is_empty:
            ax.fill(*p.exterior.xy, **kw)


def plot_plan(plan, area, *, ax=None, show_swept: bool = True, title: str | None = None):
    """Draw a plan over its work area.

    Parameters
    ----------
    plan : Plan
    area : Polygon
        The work area (holes are drawn as obstacles).
    ax : matplotlib Axes, optional
    show_swept : bool
        Shade what each robot's disc sweeps, in its colour.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 6 * _aspect(area)))
    else:
        fig = ax.figure
    _fill(ax, Polygon(area.exterior), facecolor="#f4f4f4", edgecolor="#333333", lw=1.5)
    for hole in area.interiors:
        ax.fill(*hole.xy, facecolor="#777777", edgecolor="#333333", hatch="///", lw=1)
    for i, path in enumerate(plan.paths):
        color = robot_color(i)
        if path.is_empty:
            continue
        if show_swept:
            swept = path.buffer(plan.radius, quad_segs=8) if path.length > 0 else None
            if swept is not None:
                _fill(ax, swept, facecolor=color, alpha=0.10, lw=0)
        xy = np.asarray(path.coords)
        ax.plot(xy[:, 0], xy[:, 1], color=color, lw=1.6, label=f"robot {i}: C={plan.costs[i]:.1f}")
        ax.plot(*xy[0], marker="o", color=color, ms=6)
        ax.plot(*xy[-1], marker="s", color=color, ms=5)
    ax.set_aspect("equal")
    ax.set_title(title or f"{plan.n_robots} robots, r = {plan.radius:g}: T = {plan.tour_length:.1f}, "
                 f"max C = {plan.makespan:.1f}", fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    return fig


def _aspect(area) -> float:
    minx, miny, maxx, maxy = area.bounds
    return float(np.clip((maxy - miny) / max(maxx - minx, 1e-9), 0.4, 2.0)) * 0.85
