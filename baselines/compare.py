"""sweep-compare: score planned and reactive sweeping teams side by side.

    python -m baselines.compare [--map NAME|FILE ...] [--robots K ...] [--radius R ...]
        [--seeds N] [--policies NAME ...] [--max-time S] [--json FILE] [--csv FILE]
        [--plots DIR] [--gif] [--processes P] [--backend {local,ray} [--address ADDR]]
        [--sb3-model FILE] [--torchrl-model FILE] [--starts {random,depot,planned} [--depot X Y]]
        [--fail WHO@T ...] [--pause WHO@T+D ...] [--action-noise S] [--position-noise S]
        [--max-speed V] [--dt S] [--speeds F ...] [--radii R ...]

Scenario (recorded in every record): ``--starts`` says where every team starts
(``random``: the seed's random positions, the default; ``depot``: packed around
``--depot X Y``, by default the point of the robots' free space nearest the
area's lower-left corner; ``planned``: the starts of the contour-parallel plan's
paths, the paper's setting). ``--fail 1@20`` makes one robot, drawn from the
seed (the same one for every policy), fail at t = 20 s; ``--fail robot_2@20``
names it; several may be given (``--fail 1@20 robot_0@45``). ``--pause
robot_1@10+5`` (or ``1@10+5``) holds a robot still for 5 s from t = 10 s.
``--action-noise S`` and ``--position-noise S`` are the environment's noises.
``--max-speed V`` (map units/s; default 4/3 of the sweep radius per second) and
``--dt S`` (default 0.1 s) set the robots' speed and the step, e.g. for a map in metres.

A mixed team: ``--speeds 1 1 0.5`` gives each robot its speed as a factor of the
max speed (``--max-speed``, or the environment's default: 20 units/s for r = 15),
``--radii 15 15 10`` each robot its sweep
radius (then ``--radius`` is not given: the team is named by its smallest radius).
Both need one value per robot and a single ``--robots`` value; every team (planned
and reactive) drives the same robots, and every record carries the abilities.

Prints one table per map with mean ± std over seeds: final coverage, time to
the coverage goal (and to 90 %), overlap ratio, collisions, contact time, the
longest path, the planned time (planned policies) and wall time.

What can be checked before the runs is checked first (maps, radii, robots that
fit, policies, seeds, output paths), with an error and exit status 2. A run that
fails is kept as a failed record (``"status": "failed"`` and its ``"error"``),
marked in the table and listed below it; the other runs are kept and written,
and the exit status is 1.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import shapely
from shapely import wkt

import sweep_env
from areas import free_space, load_area
from areas.checks import check_output_dir, check_output_file
from areas.palette import robot_color
from planners.pipeline import METHODS

from .episode import run_episode
from .harness import run_many
from .records import RECORD_KEYS, is_failed
from .registry import POLICIES, is_known, policy_names
from .spec import RunSpec
from .starts import START_SETTINGS, depot_starts, packing_capacity

__all__ = ["failure_lines", "format_table", "main", "parse_failure", "parse_pause", "scenario_line", "speedups",
           "summarise"]

#: Exit codes: every run finished; a run failed or an output could not be written; nothing ran (bad input).
EXIT_OK, EXIT_RUN_FAILED, EXIT_USAGE = 0, 1, 2


def _stats(values):
    vals = [v for v in values if v is not None]
    if not vals:
        return None, None, 0
    a = np.asarray(vals, float)
    return float(a.mean()), float(a.std()), len(vals)


def summarise(records: list[dict]) -> list[dict]:
    """Group records by (map, n_robots, radius, team, policy): means, stds and counts over the runs that finished.

    Each row has ``runs`` (all runs of the group), ``failed`` (how many of them failed) and,
    for each metric, ``(mean, std, count)`` over the runs that finished.
    """
    groups: dict[tuple, list[dict]] = {}
    for r in records:
        groups.setdefault((r["map"], r["n_robots"], r["radius"], r.get("team", ""), r["policy"]), []).append(r)
    rows = []
    for (m, k, rad, team, pol), rs in groups.items():
        ok = [r for r in rs if not is_failed(r)]
        row = {"map": m, "n_robots": k, "radius": rad, "team": team, "policy": pol, "runs": len(rs),
               "failed": len(rs) - len(ok)}
        for key in ("coverage", "completion_time", "overlap_ratio", "collisions", "contact_time",
                    "path_length_max", "planned_time", "wall_time"):
            row[key] = _stats([r[key] for r in ok])
        row["time_to_90"] = _stats([r["time_to"].get("0.9") for r in ok])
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


def format_table(rows: list[dict], goal: float) -> str:
    """A text table per map of the summarised rows.

    When a run failed, a ``failed`` column gives each group's failed runs out of its runs
    (the metrics are over the runs that finished; a group with none shows ``—``).
    """
    any_failed = any(r.get("failed") for r in rows)
    out = []
    for m in dict.fromkeys(r["map"] for r in rows):
        mrows = [r for r in rows if r["map"] == m]
        out.append(f"\n== {m} ==")
        head = (f"{'policy':16s} {'k':>2} {'r':>4} {'coverage %':>12} {f'T {goal:.0%} s':>13} {'T 90% s':>12} "
                f"{'overlap':>11} {'collisions':>11} {'contact s':>10} {'max path':>12} {'planned s':>9} "
                f"{'wall s':>7}" + (f" {'failed':>7}" if any_failed else ""))
        out.append(head)
        out.append("-" * len(head))
        for r in mrows:
            finished = r["runs"] - r.get("failed", 0)
            done = r["completion_time"][2]
            t_goal = _fmt(r["completion_time"])
            if finished and done < finished:
                t_goal = f"{t_goal} ({done}/{finished})" if done else f"never ({finished})"
            line = (
                f"{r['policy']:16s} {r['n_robots']:>2} {r['radius']:>4g} {_fmt(r['coverage'], '{:.2f}', True):>12} "
                f"{t_goal:>13} {_fmt(r['time_to_90']):>12} {_fmt(r['overlap_ratio'], '{:.2f}'):>11} "
                f"{_fmt(r['collisions'], '{:.1f}'):>11} {_fmt(r['contact_time']):>10} "
                f"{_fmt(r['path_length_max'], '{:.0f}'):>12} {_fmt(r['planned_time']):>9} "
                f"{_fmt(r['wall_time'], '{:.2f}'):>7}"
            )
            if any_failed:
                failed = f"{r['failed']}/{r['runs']}" if r.get("failed") else ""
                line += f" {failed:>7}"
            out.append(line)
    return "\n".join(out)


def failure_lines(records: list[dict]) -> list[str]:
    """One line per failed run: which run, and its error."""
    return [f"{r['map']} k={r['n_robots']} r={r['radius']:g} {r['policy']} seed {r['seed']}: {r['error']}"
            for r in records if is_failed(r)]


def speedups(rows: list[dict], reference: str = "planned", goal: float = 0.99,
             max_time: float | None = None) -> list[str]:
    """How much sooner the reference policy reaches the coverage goal (and 90 %) than each other policy.

    A policy that never reached the goal within the time limit gets a lower bound
    (``> max_time / t_ref``). Failed runs are left out; a group with none finished is skipped.
    """
    def group(r):
        return r["map"], r["n_robots"], r["radius"], r.get("team", "")

    lines = []
    for key in dict.fromkeys(group(r) for r in rows):
        ref = next((r for r in rows if group(r) == key and r["policy"] == reference), None)
        if ref is None or ref["completion_time"][0] is None:
            continue
        t_ref = ref["completion_time"][0]
        for r in rows:
            if group(r) != key or r["policy"] == reference:
                continue
            finished = r["runs"] - r.get("failed", 0)
            if not finished:
                continue
            t, n_done = r["completion_time"][0], r["completion_time"][2]
            if t is not None and n_done == finished:
                ratio = f"{t / t_ref:.1f}x"
            elif max_time:
                ratio = f"more than {max_time / t_ref:.1f}x ({n_done}/{finished} runs reached it)"
            else:
                ratio = f"? ({n_done}/{finished} runs reached it)"
            t90 = r["time_to_90"][0]
            r90 = f"{t90 / ref['time_to_90'][0]:.1f}x" if t90 is not None and ref["time_to_90"][0] else "—"
            lines.append(f"{key[0]} k={key[1]} r={key[2]:g}: {reference} reaches {goal:.0%} {ratio} sooner than "
                         f"{r['policy']} (90 %: {r90})")
    return lines


#: Record keys written to --csv beside RECORD_KEYS (and the first-reach times of 50, 90 and 99 %).
CSV_EXTRA_KEYS = ("error", "failed", "wall_contacts", "overlap_area", "resweep_area", "blocked_distance", "sim_time",
                  "plan_seconds")
_CSV_TIMES = ("0.5", "0.9", "0.99")


def scenario_line(spec: RunSpec) -> str:
    """One line saying where the teams started and what went wrong on purpose (the runs' shared scenario)."""
    parts = [f"starts: {spec.starts}" + (f" at ({spec.depot[0]:g}, {spec.depot[1]:g})" if spec.depot else "")]
    if spec.failures:
        parts.append("failures: " + ", ".join(f"{w}@{t:g}" for w, t in spec.failures))
    if spec.pauses:
        parts.append("pauses: " + ", ".join(f"{w}@{t:g}+{d:g}" for w, t, d in spec.pauses))
    if spec.action_noise:
        parts.append(f"action noise {spec.action_noise:g}")
    if spec.position_noise:
        parts.append(f"position noise {spec.position_noise:g}")
    for key, label in (("max_speed", "max speed {:g} units/s"), ("dt", "dt {:g} s")):
        if key in spec.env_kwargs:
            parts.append(label.format(spec.env_kwargs[key]))
    if spec.speeds is not None:
        parts.append("speeds " + ", ".join(f"{v:g}" for v in spec.max_speeds) + " units/s")
    if spec.radii is not None:
        parts.append("sweep radii " + ", ".join(f"{v:g}" for v in spec.radii))
    return "scenario: " + "; ".join(parts)


def _write_csv(path: Path, records: list[dict]):
    keys = list(RECORD_KEYS) + list(CSV_EXTRA_KEYS)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys + [f"time_to_{m}" for m in _CSV_TIMES])
        w.writeheader()
        for r in records:
            row = {k: r.get(k) for k in keys}
            for key in ("repairs", "start_positions", "failures", "pauses", "failed", "speeds", "sweep_radii",
                        "robot_radii"):
                row[key] = json.dumps(r.get(key), sort_keys=True)
            row.update({f"time_to_{m}": r["time_to"].get(m) for m in _CSV_TIMES})
            w.writerow(row)


def _write_json(path: Path, records: list[dict]):
    # the trajectories and the areas are plot data: left out
    slim = [{k: v for k, v in r.items() if k not in ("trajectory", "area_wkt")} for r in records]
    text = json.dumps(slim, indent=1)
    with open(path, "w") as fh:
        fh.write(text)


def _plots(plot_dir: Path, records: list[dict], goal: float) -> list[Path]:
    """Coverage over time per group (mean over seeds, failure times marked) and each policy's first-seed
    trajectories."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    finished = [r for r in records if not is_failed(r)]
    written = []
    for key in dict.fromkeys((r["map"], r["n_robots"], r["radius"]) for r in finished):
        group = [r for r in finished if (r["map"], r["n_robots"], r["radius"]) == key]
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
        # the failures of the scenario (the same times for every team; the robots are drawn per seed)
        for j, t_fail in enumerate(sorted({t for r in group for t in (r.get("failures") or {}).values()})):
            ax.axvline(t_fail, color="#b22", ls="--", lw=1, label="robot failure" if j == 0 else None)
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
        # trajectories of each policy on the map (first seed), like the paper's Fig. 11; each record
        # carries its own area ("random" draws one per seed)
        trajs = [r for r in group if "trajectory" in r]
        if trajs:
            n = len(trajs)
            cols = min(n, 4)
            rows_ = math.ceil(n / cols)
            fig, axes = plt.subplots(rows_, cols, figsize=(3.4 * cols, 3.4 * rows_), squeeze=False)
            for ax, r in zip(axes.flat, trajs, strict=False):
                area = wkt.loads(r["area_wkt"])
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
    p.add_argument("--map", nargs="+", default=["kurabayashi1996"],
                   help="built-in map names, WKT/GeoJSON files, or 'random' (a procedural area per seed)")
    p.add_argument("--robots", type=int, nargs="+", default=[5])
    p.add_argument("--radius", type=float, nargs="+", default=None, help="sweep radii to compare (default 15)")
    p.add_argument("--seeds", type=int, default=3, help="number of seeds (0 .. N-1)")
    p.add_argument("--policies", nargs="+", default=list(POLICIES), help=f"from {', '.join(policy_names())}")
    p.add_argument("--max-time", type=float, default=300.0, help="simulated seconds per episode (default 300)")
    p.add_argument("--json", type=Path, help="write one record per run here")
    p.add_argument("--csv", type=Path, help="write one row per run here")
    p.add_argument("--plots", type=Path, help="write coverage-over-time and trajectory plots here")
    p.add_argument("--gif", action="store_true", help="with --plots: a GIF of each policy's first episode")
    p.add_argument("--processes", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local process pool (default) or Ray tasks")
    p.add_argument("--address", default=None,
                   help="with --backend ray: the cluster, HOST:PORT, ray://HOST:PORT or auto (default: a local Ray)")
    p.add_argument("--sb3-model", default=None, help="saved Stable-Baselines3 model for the sb3 policy")
    p.add_argument("--torchrl-model", default=None,
                   help="saved TorchRL actor (baselines.torchrl_policy.save_actor) for the torchrl policy")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--plan-method", choices=METHODS, default=None,
                   help="the planned team's path layout (plan_sweep(method=...)): kurabayashi1996 (the paper's, "
                        "default) or hybrid (headland rings and interior lanes)")
    p.add_argument("--starts", choices=START_SETTINGS, default="random",
                   help="where every team starts: the seed's random positions (default), packed at a depot, or "
                        "at the planned team's path starts")
    p.add_argument("--depot", type=float, nargs=2, metavar=("X", "Y"), default=None,
                   help="with --starts depot: the point to pack the robots around")
    p.add_argument("--fail", action="extend", nargs="+", default=[], metavar="WHO@T",
                   help="robot failures: N@T (N robots drawn from the seed) or robot_I@T (that robot), T in seconds")
    p.add_argument("--pause", action="extend", nargs="+", default=[], metavar="WHO@T+D",
                   help="robot pauses: WHO@T+D holds the robot(s) still for D s from T s (WHO as for --fail)")
    p.add_argument("--action-noise", type=float, default=0.0, metavar="S",
                   help="std of the Gaussian on the commanded velocity, relative to max speed (default 0)")
    p.add_argument("--position-noise", type=float, default=0.0, metavar="S",
                   help="std of the observed position, in map units (default 0)")
    p.add_argument("--max-speed", type=float, default=None, metavar="V",
                   help="robot speed limit in map units/s (default 4/3 of the sweep radius per second: 20 for "
                        "r = 15, 0.4 m/s for r = 0.3 m)")
    p.add_argument("--dt", type=float, default=None, metavar="S", help="the step in seconds (default 0.1)")
    p.add_argument("--speeds", type=float, nargs="+", default=None, metavar="F",
                   help="a mixed team: each robot's speed as a factor of the max speed (--max-speed, or 4/3 of "
                        "the largest sweep radius per second), one per robot")
    p.add_argument("--radii", type=float, nargs="+", default=None, metavar="R",
                   help="a mixed team: each robot's sweep radius, one per robot (instead of --radius)")
    return p


def _who(text: str, flag: str, item: str):
    if text.isdigit():
        return int(text)
    if text.startswith("robot_") and text[len("robot_"):].isdigit():
        return text
    raise ValueError(f"{flag} {item!r}: who must be a number of robots (1) or a robot name (robot_2), got {text!r}")


def _seconds(text: str, flag: str, item: str, what: str) -> float:
    try:
        t = float(text)
    except ValueError:
        raise ValueError(f"{flag} {item!r}: the {what} must be a number of seconds, got {text!r}") from None
    if not math.isfinite(t) or t < 0 or (what == "duration" and t == 0):
        raise ValueError(f"{flag} {item!r}: the {what} must be a finite number of seconds "
                         f"{'> 0' if what == 'duration' else '>= 0'}, got {text!r}")
    return t


def parse_failure(item: str) -> tuple:
    """``"1@20"`` -> ``(1, 20.0)``; ``"robot_2@20"`` -> ``("robot_2", 20.0)`` (``--fail``).

    >>> parse_failure("robot_2@20.5"), parse_failure("2@0")
    (('robot_2', 20.5), (2, 0.0))
    """
    who, at, t = item.partition("@")
    if not at or not who or not t:
        raise ValueError(f"--fail {item!r}: give WHO@T, e.g. 1@20 (one robot drawn from the seed at 20 s) or "
                         "robot_2@20")
    return (_who(who, "--fail", item), _seconds(t, "--fail", item, "time"))


def parse_pause(item: str) -> tuple:
    """``"robot_1@10+5"`` -> ``("robot_1", 10.0, 5.0)`` (``--pause``).

    >>> parse_pause("robot_1@10+5"), parse_pause("1@2.5+0.5")
    (('robot_1', 10.0, 5.0), (1, 2.5, 0.5))
    """
    who, at, rest = item.partition("@")
    t, plus, d = rest.partition("+")
    if not at or not who or not plus or not t or not d:
        raise ValueError(f"--pause {item!r}: give WHO@T+D, e.g. robot_1@10+5 (robot_1 stands still 5 s from 10 s)")
    return (_who(who, "--pause", item), _seconds(t, "--pause", item, "time"),
            _seconds(d, "--pause", item, "duration"))


def _check_team(args) -> None:
    """--speeds and --radii: finite numbers > 0, one per robot of the single --robots value;
    --radii replaces --radius (which then becomes the team's smallest radius)."""
    for flag, values in (("--speeds", args.speeds), ("--radii", args.radii)):
        if values is None:
            continue
        if len(args.robots) != 1:
            raise ValueError(f"{flag} gives one value per robot: give a single --robots value, got {args.robots}")
        if len(values) != args.robots[0]:
            raise ValueError(f"{flag} has {len(values)} values for --robots {args.robots[0]}: give one per robot")
        for v in values:
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{flag} must be finite numbers > 0, got {v:g}")
    if args.radii is not None:
        if args.radius is not None:
            raise ValueError("give --radius (one radius for every robot) or --radii (one per robot), not both")
        args.radius = [min(args.radii)]
    elif args.radius is None:
        args.radius = [15.0]


def _team(args) -> dict:
    """The RunSpec fields of the mixed team (empty for a uniform one)."""
    return {"speeds": None if args.speeds is None else tuple(args.speeds),
            "radii": None if args.radii is None else tuple(args.radii)}


def _check_numbers(args) -> None:
    """The numbers' own ranges."""
    for k in args.robots:
        if k < 1:
            raise ValueError(f"--robots must be >= 1, got {k}")
    _check_team(args)
    for r in args.radius:
        if not (math.isfinite(r) and r > 0):
            raise ValueError(f"--radius must be a finite number > 0, got {r:g}")
    if not (math.isfinite(args.max_time) and args.max_time > 0):
        raise ValueError(f"--max-time must be a finite number of seconds > 0, got {args.max_time:g}")
    for flag, v in (("--action-noise", args.action_noise), ("--position-noise", args.position_noise)):
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"{flag} must be a finite number >= 0, got {v:g}")
    for flag, v in (("--max-speed", args.max_speed), ("--dt", args.dt)):
        if v is not None and not (math.isfinite(v) and v > 0):
            raise ValueError(f"{flag} must be a finite number > 0, got {v:g}")
    if args.depot is not None:
        if args.starts != "depot":
            raise ValueError("--depot needs --starts depot")
        if not all(math.isfinite(v) for v in args.depot):
            raise ValueError(f"--depot must be a finite point X Y, got {args.depot}")
    if args.processes is not None and args.processes < 1:
        raise ValueError(f"--processes must be >= 1, got {args.processes}")


def env_options(args) -> dict:
    """The environment's keyword arguments the command line sets (``--max-speed``, ``--dt``).

    >>> env_options(_parser().parse_args(["--max-speed", "2", "--dt", "0.05"]))
    {'max_speed': 2.0, 'dt': 0.05}
    >>> env_options(_parser().parse_args([]))
    {}
    """
    return {k: v for k, v in (("max_speed", args.max_speed), ("dt", args.dt)) if v is not None}


def _check_runs(maps: list[str], robots: list[int], radii: list[float], seeds: int, starts: str = "random",
                depot=None, env_kwargs: dict | None = None, team: dict | None = None) -> float:
    """Check that every map loads, that a sweeping disc fits in it, and that the robots can be placed
    for every seed, as the runs will place them (packed at the depot with ``starts="depot"``);
    return the environment's coverage goal. ``team``: a mixed team's ``speeds`` (factors) and
    ``radii`` (one per robot, in place of ``radii``'s single value), as RunSpec takes them.

    Raises ``ValueError`` naming the map, the robots and the radius.
    """
    team = team or {}
    goal = None
    for m in maps:
        area = None if m == "random" else load_area(m)
        for r in radii:
            widest = max(team.get("radii") or (r,))  # every robot's disc must fit
            if area is not None and free_space(area, widest).is_empty:
                largest = shapely.maximum_inscribed_circle(area, 1e-3 * widest).length
                flag = "--radii" if team.get("radii") else "--radius"
                raise ValueError(f"{flag} {widest:g} is too large for the map {m}: no disc of that radius fits in it "
                                 f"(the largest has a radius of about {largest:.4g})")
            for k in robots:
                env = None
                try:
                    kw = RunSpec("planned", n_robots=k, radius=r, env_kwargs=dict(env_kwargs or {}),
                                 **team).env_team_kwargs()
                    env = sweep_env.parallel_env(area=m if area is None else area, n_robots=k,
                                                 **{**(env_kwargs or {}), **kw})
                    for seed in range(seeds):  # the placement each run starts from
                        env.reset(seed=seed)
                        if starts == "depot" and (seed == 0 or area is None):
                            depot_starts(env.unwrapped, depot)
                except ValueError as exc:
                    if env is not None and isinstance(exc, sweep_env.PlacementError):
                        raise ValueError(_placement_message(m, k, r, env.unwrapped, team)) from None
                    raise ValueError(f"the map {m} with --robots {k} --radius {r:g}: {exc}") from None
                finally:
                    if env is not None:
                        goal = env.unwrapped.coverage_goal
                        env.close()
    return goal


def _placement_message(m: str, k: int, r: float, sim, team: dict) -> str:
    """What to change when the environment cannot place ``k`` robots on map ``m`` (sweep-compare's flags)."""
    rr = float(np.max(sim.robot_radii))
    fit = packing_capacity(sim.body_free_space, rr)
    radius = "--radii" if team.get("radii") else f"--radius {r:g}"
    return (f"the map {m} has no room for --robots {k} with {radius}: could not place {k} robots of radius "
            f"{rr:g} (by default 0.6 x the sweep radius) at random without overlap in the free space of a body "
            f"(about {fit} fit even packed in a hexagonal grid). Use fewer robots (--robots {max(fit // 2, 1)} "
            f"places at random easily), {'smaller --radii' if team.get('radii') else 'a smaller --radius'} (the "
            "bodies shrink with it) or a larger map")


def _check_paths(args) -> None:
    for flag, path in (("--json", args.json), ("--csv", args.csv)):
        if path is not None:
            check_output_file(path, flag)
    if args.json is not None and args.csv is not None and os.path.abspath(args.json) == os.path.abspath(args.csv):
        raise ValueError("--json and --csv name the same file: give two")
    if args.plots is not None:
        check_output_dir(args.plots, "--plots")


def _error(message: str) -> None:
    print(f"sweep-compare: error: {message}", file=sys.stderr)


def _write_outputs(args, records: list[dict], goal: float) -> bool:
    """Write --json, --csv and --plots; False if one of them could not be written."""
    ok = True
    for flag, path, write in (("--json", args.json, _write_json), ("--csv", args.csv, _write_csv)):
        if path is None:
            continue
        try:
            write(path, records)
            print(f"wrote {path}")
        except OSError as exc:
            _error(f"could not write {flag} {path} ({exc.strerror or exc})")
            ok = False
    if args.plots:
        try:
            for p in _plots(args.plots, records, goal):
                print(f"wrote {p}")
        except OSError as exc:
            _error(f"could not write the plots in {args.plots} ({exc.strerror or exc})")
            ok = False
    return ok


def _write_gifs(args, policy_kwargs: dict, scenario: dict) -> bool:
    """A GIF of each policy's first episode (first map, team and radius); False if one failed."""
    from sweep_env.render import write_video

    ok = True
    for pol in args.policies:
        s = RunSpec(pol, args.map[0], args.robots[0], args.radius[0], 0, min(args.max_time, 120.0),
                    env_kwargs=env_options(args), policy_kwargs=policy_kwargs.get(pol, {}), **scenario)
        path = args.plots / f"episode_{pol}.gif"
        try:
            frames: list = []
            run_episode(s, frames=frames, frame_every=10)
            write_video(frames, path, fps=10)
            print(f"wrote {path}")
        except Exception as exc:  # noqa: BLE001 - one policy's GIF does not lose the others
            _error(f"could not record {path}: {type(exc).__name__}: {exc}")
            ok = False
    return ok


def main(argv=None) -> int:
    """Run the comparison; return 0, 1 (a run failed or an output could not be written) or 2 (bad input)."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be >= 1")
    if args.gif and not args.plots:
        parser.error("--gif needs --plots DIR")
    unknown = [p for p in args.policies if not is_known(p)]
    if unknown:
        parser.error(f"unknown policies {unknown}; choose from {', '.join(policy_names())}")
    if args.address and args.backend != "ray":
        parser.error("--address needs --backend ray")
    if "sb3" in args.policies and not args.sb3_model:
        parser.error("the sb3 policy needs --sb3-model FILE")
    if "torchrl" in args.policies and not args.torchrl_model:
        parser.error("the torchrl policy needs --torchrl-model FILE")
    if args.plan_method is not None and "planned" not in args.policies:
        parser.error("--plan-method is the planned team's option: add planned to --policies")
    policy_kwargs = {"sb3": {"model": args.sb3_model}} if args.sb3_model else {}
    if args.torchrl_model:
        policy_kwargs["torchrl"] = {"model": args.torchrl_model}
    if args.plan_method is not None:
        policy_kwargs["planned"] = {"method": args.plan_method}
    # everything that can be checked before the runs: a mistake costs seconds, not the whole comparison
    try:
        _check_numbers(args)
        _check_paths(args)
        failures = tuple(parse_failure(f) for f in args.fail)
        pauses = tuple(parse_pause(p) for p in args.pause)
        goal = _check_runs(args.map, args.robots, args.radius, args.seeds, args.starts, args.depot,
                           env_options(args), _team(args))
        scenario = {"starts": args.starts, "depot": None if args.depot is None else tuple(args.depot),
                    "failures": failures, "pauses": pauses, "action_noise": args.action_noise,
                    "position_noise": args.position_noise, **_team(args)}
        specs = [
            RunSpec(pol, m, k, r, seed, args.max_time, env_kwargs=env_options(args),
                    policy_kwargs=policy_kwargs.get(pol, {}),
                    record_trajectory=bool(args.plots) and seed == 0, **scenario)
            for m in args.map for k in args.robots for r in args.radius for pol in args.policies
            for seed in range(args.seeds)
        ]
    except (TypeError, ValueError) as exc:
        _error(str(exc))
        return EXIT_USAGE
    t0 = time.perf_counter()
    try:
        records = run_many(specs, processes=args.processes, progress=not args.quiet and sys.stderr.isatty(),
                           backend=args.backend, address=args.address)
    except (ConnectionError, ImportError, ValueError) as exc:  # the backend could not start: no run ran
        _error(str(exc))
        return EXIT_USAGE
    rows = summarise(records)
    print(scenario_line(specs[0]))
    print(format_table(rows, goal))
    print()
    for line in speedups(rows, goal=goal, max_time=args.max_time):
        print(line)
    failures = failure_lines(records)
    if failures:
        print(f"\n{len(failures)} of {len(records)} runs failed:")
        for line in failures:
            print(f"  {line}")
    print(f"\n{len(records)} runs in {time.perf_counter() - t0:.1f} s wall")
    ok = _write_outputs(args, records, goal)
    if args.gif:
        ok = _write_gifs(args, policy_kwargs, scenario) and ok
    return EXIT_OK if ok and not failures else EXIT_RUN_FAILED


if __name__ == "__main__":
    sys.exit(main())
