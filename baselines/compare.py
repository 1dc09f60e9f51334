"""sweep-compare: score planned and reactive sweeping teams side by side.

    python -m baselines.compare [--map NAME|FILE ...] [--robots K ...] [--radius R ...]
        [--seeds N] [--policies NAME ...] [--max-time S] [--json FILE] [--csv FILE]
        [--plots DIR] [--gif] [--processes P] [--backend {local,ray} [--address ADDR]]
        [--sb3-model FILE]

Prints one table per map with mean ± std over seeds: final coverage, time to
the coverage goal (and to 90 %), overlap ratio, collisions, contact time, the
longest path, the planned time (planned policies) and wall time.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from . import learned  # noqa: F401  (registers the learned policies: "sb3" when stable-baselines3 is installed)
from .harness import _EXTRA, POLICIES, RECORD_KEYS, RunSpec, run_episode, run_many

__all__ = ["format_table", "main", "summarise"]


def _stats(values):
    vals = [v for v in values if v is not None]
    if not vals:
        return None, None, 0
    a = np.asarray(vals, float)
    return float(a.mean()), float(a.std()), len(vals)


def summarise(records: list[dict]) -> list[dict]:
    """Group records by (map, n_robots, radius, policy): means, stds and counts."""
    groups: dict[tuple, list[dict]] = {}
    for r in records:
        groups.setdefault((r["map"], r["n_robots"], r["radius"], r["policy"]), []).append(r)
    rows = []
    for (m, k, rad, pol), rs in groups.items():
        row = {"map": m, "n_robots": k, "radius": rad, "policy": pol, "runs": len(rs)}
        for key in ("coverage", "completion_time", "overlap_ratio", "collisions", "contact_time",
                    "path_length_max", "planned_time", "wall_time"):
            row[key] = _stats([r[key] for r in rs])
        row["time_to_90"] = _stats([r["time_to"].get("0.9") for r in rs])
        rows.append(row)
    return rows


def _fmt(stat, fmt="{:.1f}", pct=False):
    mean, std, n = stat
    if mean is None:
        return "—"
    if pct:
        mean, std = 100 * mean, 100 * std
    s = fmt.format(mean)
    return s + (f"±{fmt.format(std)}" if n > 1 else "")


def format_table(rows: list[dict], goal: float, runs_per_group: dict | None = None) -> str:
    """A text table per map of the summarised rows."""
    out = []
    for m in dict.fromkeys(r["map"] for r in rows):
        mrows = [r for r in rows if r["map"] == m]
        out.append(f"\n== {m} ==")
        head = (f"{'policy':16s} {'k':>2} {'r':>4} {'coverage %':>12} {f'T {goal:.0%} s':>13} {'T 90% s':>12} "
                f"{'overlap':>11} {'collisions':>11} {'contact s':>10} {'max path':>12} {'planned s':>9} "
                f"{'wall s':>7}")
        out.append(head)
        out.append("-" * len(head))
        for r in mrows:
            done = r["completion_time"][2]
            t_goal = _fmt(r["completion_time"])
            if done < r["runs"]:
                t_goal = f"{t_goal} ({done}/{r['runs']})" if done else f"never ({r['runs']})"
            out.append(
                f"{r['policy']:16s} {r['n_robots']:>2} {r['radius']:>4g} {_fmt(r['coverage'], '{:.2f}', True):>12} "
                f"{t_goal:>13} {_fmt(r['time_to_90']):>12} {_fmt(r['overlap_ratio'], '{:.2f}'):>11} "
                f"{_fmt(r['collisions'], '{:.1f}'):>11} {_fmt(r['contact_time']):>10} "
                f"{_fmt(r['path_length_max'], '{:.0f}'):>12} {_fmt(r['planned_time']):>9} "
                f"{_fmt(r['wall_time'], '{:.2f}'):>7}"
            )
    return "\n".join(out)


def speedups(rows: list[dict], reference: str = "planned", goal: float = 0.99,
             max_time: float | None = None) -> list[str]:
    """How much sooner the reference policy reaches the coverage goal (and 90 %) than each other policy.

    A policy that never reached the goal within the time limit gets a lower bound
    (``> max_time / t_ref``).
    """
    lines = []
    for key in dict.fromkeys((r["map"], r["n_robots"], r["radius"]) for r in rows):
        ref = next((r for r in rows if (r["map"], r["n_robots"], r["radius"]) == key and r["policy"] == reference),
                   None)
        if ref is None or ref["completion_time"][0] is None:
            continue
        t_ref = ref["completion_time"][0]
        for r in rows:
            if (r["map"], r["n_robots"], r["radius"]) != key or r["policy"] == reference:
                continue
            t, n_done = r["completion_time"][0], r["completion_time"][2]
            if t is not None and n_done == r["runs"]:
                ratio = f"{t / t_ref:.1f}x"
            elif max_time:
                ratio = f"more than {max_time / t_ref:.1f}x ({n_done}/{r['runs']} runs reached it)"
            else:
                ratio = f"? ({n_done}/{r['runs']} runs reached it)"
            t90 = r["time_to_90"][0]
            r90 = f"{t90 / ref['time_to_90'][0]:.1f}x" if t90 is not None and ref["time_to_90"][0] else "—"
            lines.append(f"{key[0]} k={key[1]} r={key[2]:g}: {reference} reaches {goal:.0%} {ratio} sooner than "
                         f"{r['policy']} (90 %: {r90})")
    return lines


def _write_csv(path: Path, records: list[dict]):
    with open(path, "w", newline="") as fh:
        keys = list(RECORD_KEYS) + ["wall_contacts", "overlap_area", "resweep_area", "blocked_distance",
                                    "sim_time", "plan_seconds"]
        w = csv.DictWriter(fh, fieldnames=keys + [f"time_to_{m}" for m in ("0.5", "0.9", "0.99")])
        w.writeheader()
        for r in records:
            row = {k: r.get(k) for k in keys}
            row.update({f"time_to_{m}": r["time_to"].get(m) for m in ("0.5", "0.9", "0.99")})
            w.writerow(row)


def _plots(plot_dir: Path, records: list[dict], specs: list[RunSpec], goal: float):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from areas import load_area
    from areas.palette import robot_color

    plot_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for key in dict.fromkeys((r["map"], r["n_robots"], r["radius"]) for r in records):
        group = [r for r in records if (r["map"], r["n_robots"], r["radius"]) == key]
        stem = f"{Path(str(key[0])).stem}_k{key[1]}_r{key[2]:g}"
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for j, pol in enumerate(dict.fromkeys(r["policy"] for r in group)):
            rs = [r for r in group if r["policy"] == pol]
            t_end = max(r["coverage_curve"][-1][0] for r in rs)
            grid = np.linspace(0, t_end, 300)
            curves = []
            for r in rs:
                c = np.asarray(r["coverage_curve"], float)
                curves.append(np.interp(grid, c[:, 0], c[:, 1]))
            mean = np.mean(curves, axis=0)
            ax.plot(grid, 100 * mean, color=robot_color(j), lw=2 if "planned" in pol else 1.4,
                    label=pol)
        ax.axhline(100 * goal, color="0.5", ls=":", lw=1)
        # show the race, not the long tail: up to a little after the slowest policy reached the goal
        ends = [r["completion_time"] or r["coverage_curve"][-1][0] for r in group]
        ax.set_xlim(0, min(max(ends) * 1.1, max(r["coverage_curve"][-1][0] for r in group)))
        ax.set_xlabel("simulated time (s)")
        ax.set_ylabel("coverage of the coverable area (%)")
        ax.set_ylim(0, 101)
        ax.set_title(f"{key[0]}: {key[1]} robots, r = {key[2]:g} (mean over seeds)")
        ax.legend(fontsize=8, loc="lower right")
        fig.tight_layout()
        p = plot_dir / f"coverage_{stem}.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)
        # trajectories of each policy on the map (first seed), like the paper's Fig. 11
        area = load_area(key[0])
        trajs = [r for r in group if "trajectory" in r]
        if trajs:
            n = len(trajs)
            cols = min(n, 4)
            rows_ = math.ceil(n / cols)
            fig, axes = plt.subplots(rows_, cols, figsize=(3.4 * cols, 3.4 * rows_), squeeze=False)
            for ax, r in zip(axes.flat, trajs, strict=False):
                ax.fill(*area.exterior.xy, facecolor="#f4f4f4", edgecolor="#333", lw=1)
                for h in area.interiors:
                    ax.fill(*h.xy, facecolor="#777", edgecolor="#333", lw=0.8)
                tr = np.asarray(r["trajectory"], float)
                for i in range(tr.shape[1]):
                    ax.plot(tr[:, i, 0], tr[:, i, 1], color=robot_color(i), lw=0.8)
                ax.set_title(f"{r['policy']}: {100 * r['coverage']:.1f} %", fontsize=9)
                ax.set_aspect("equal")
                ax.set_xticks([])
                ax.set_yticks([])
            for ax in list(axes.flat)[n:]:
                ax.axis("off")
            fig.tight_layout()
            p = plot_dir / f"trajectories_{stem}.png"
            fig.savefig(p, dpi=110)
            plt.close(fig)
            written.append(p)
    return written


def _parser():
    p = argparse.ArgumentParser(prog="sweep-compare", description=__doc__.split("\n\n")[0])
    p.add_argument("--map", nargs="+", default=["kurabayashi1996"], help="built-in map names or WKT/GeoJSON files")
    p.add_argument("--robots", type=int, nargs="+", default=[5])
    p.add_argument("--radius", type=float, nargs="+", default=[15.0])
    p.add_argument("--seeds", type=int, default=3, help="number of seeds (0 .. N-1)")
    p.add_argument("--policies", nargs="+", default=list(POLICIES), help=f"from {', '.join(POLICIES)}")
    p.add_argument("--max-time", type=float, default=300.0, help="simulated seconds per episode (default 300)")
    p.add_argument("--json", type=Path, help="write one record per run here")
    p.add_argument("--csv", type=Path, help="write one row per run here")
    p.add_argument("--plots", type=Path, help="write coverage-over-time and trajectory plots here")
    p.add_argument("--gif", action="store_true", help="with --plots: a GIF of each policy's first episode")
    p.add_argument("--processes", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local process pool (default) or Ray tasks")
    p.add_argument("--address", default=None, help="with --backend ray: the cluster address (default: a local Ray)")
    p.add_argument("--sb3-model", default=None, help="saved Stable-Baselines3 model for the sb3 policy")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.seeds < 1:
        _parser().error("--seeds must be >= 1")
    if args.gif and not args.plots:
        _parser().error("--gif needs --plots DIR")
    known = (*POLICIES, *_EXTRA)
    unknown = [p for p in args.policies if p not in known]
    if unknown:
        _parser().error(f"unknown policies {unknown}; choose from {', '.join(known)}")
    if args.address and args.backend != "ray":
        _parser().error("--address needs --backend ray")
    if "sb3" in args.policies and not args.sb3_model:
        _parser().error("the sb3 policy needs --sb3-model FILE")
    policy_kwargs = {"sb3": {"model": args.sb3_model}} if args.sb3_model else {}
    try:
        from areas import load_area

        for m in args.map:
            if m != "random":
                load_area(m)
        specs = [
            RunSpec(pol, m, k, r, seed, args.max_time, policy_kwargs=policy_kwargs.get(pol, {}),
                    record_trajectory=bool(args.plots) and seed == 0)
            for m in args.map for k in args.robots for r in args.radius for pol in args.policies
            for seed in range(args.seeds)
        ]
    except (TypeError, ValueError) as exc:
        print(f"sweep-compare: error: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    records = run_many(specs, processes=args.processes, progress=not args.quiet and sys.stderr.isatty(),
                       backend=args.backend, address=args.address)
    import sweep_env

    goal = sweep_env.parallel_env(n_robots=1).unwrapped.coverage_goal
    rows = summarise(records)
    print(format_table(rows, goal))
    print()
    for line in speedups(rows, goal=goal, max_time=args.max_time):
        print(line)
    print(f"\n{len(records)} runs in {time.perf_counter() - t0:.1f} s wall")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        slim = [{k: v for k, v in r.items() if k != "trajectory"} for r in records]
        args.json.write_text(json.dumps(slim, indent=1))
        print(f"wrote {args.json}")
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        _write_csv(args.csv, records)
        print(f"wrote {args.csv}")
    if args.plots:
        for p in _plots(args.plots, records, specs, goal):
            print(f"wrote {p}")
        if args.gif:
            from sweep_env.render import write_video

            for pol in args.policies:
                s = RunSpec(pol, args.map[0], args.robots[0], args.radius[0], 0, min(args.max_time, 120.0),
                            policy_kwargs=policy_kwargs.get(pol, {}))
                frames: list = []
                run_episode(s, frames=frames, frame_every=10)
                path = args.plots / f"episode_{pol}.gif"
                write_video(frames, path, fps=10)
                print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
