"""The learned MAPPO team beside the planned and reactive teams, on built-in maps it never saw.

Train first (the README's figures, 2026-12-17, x86_64, 2 cores, loaded: load average 8-13)::

    python examples/torchrl_mappo.py --envs 2 --robots 5 --dt 0.25 --max-cycles 160 --frames-per-batch 960 \\
        --minibatch 320 --epochs 4 --minutes 50 --checkpoint-every 2 --save mappo.pt --curve curve.json --png curve.png

(stage 3, continued from the committed actor with the finishing reward terms, one run per actor form side by
side: ``--init benchmarks/results/torchrl_mappo.pt --critic-warmup 3 --envs 1 --robots 5 --dt 0.25 --max-cycles 240
--frames-per-batch 960 --minibatch 320 --epochs 4 --collision-weight 0.002 --team-ratio 0.5 --scarcity-cap 10
--milestone-bonus 0.05 --time-penalty 0.0002 --minutes 78 --checkpoint-every 2`` with ``--frame-stack 1`` and
``--frame-stack 2``; stage 4, the committed actor, continued from stage 3's with ``--critic-warmup 3 --collector lean
--envs 4 --robots 5 --dt 0.25 --frames-per-batch 960 --minibatch 320 --epochs 4 --collision-weight 0.002
--team-ratio 0.5 --scarcity-cap 10 --milestone-bonus 0.05 --max-cycles 480 --coverage-goal 0.9 --time-penalty 0.001
--gamma 0.995 --clip separate --map-size 150 300 --checkpoint-every 3 --val-maps 6``), then the other teams'
records (once: ``python -m baselines.compare --map cross l_room
kurabayashi1996 office --robots 5 --seeds 2 --policies random_walk bounce spiral wall_follow potential_field planned
--json ref.json``; or leave ``--reference`` off to run them here too), and score it::

    python benchmarks/torchrl_mappo.py --model mappo.pt --curve curve.json --png docs/torchrl_mappo_curve.png \\
        --maps cross l_room kurabayashi1996 office --seeds 2 --max-time 300 --reference ref.json \\
        --out benchmarks/results/torchrl_mappo.md

The harness runs every team with the same seeds and random starts (``sweep-compare``'s
records); this script writes the table, each map's time to 90 % of the learned team against
every reactive team's, and the learning curve's PNG from the training's JSON.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import platform
import time
from pathlib import Path

from baselines.compare import format_table, summarise
from baselines.harness import run_many
from baselines.spec import RunSpec

ROOT = Path(__file__).resolve().parents[1]
REACTIVE = ("random_walk", "bounce", "spiral", "wall_follow", "potential_field")


def t90_lines(rows: list[dict]) -> list[str]:
    """Per map: the learned team's mean time to 90 % and the best reactive team's; who is faster."""
    out = []
    for m in dict.fromkeys(r["map"] for r in rows):
        by = {r["policy"]: r for r in rows if r["map"] == m}
        if "torchrl" not in by:
            continue
        mine = by.get("torchrl", {}).get("time_to_90", (None,))[0]
        reactive = {p: by[p]["time_to_90"][0] for p in REACTIVE if p in by}
        known = {p: t for p, t in reactive.items() if t is not None}
        best = min(known, key=known.get) if known else None
        if mine is None or by["torchrl"]["time_to_90"][2] < by["torchrl"]["runs"]:
            verdict = "the learned team does not reach 90 % in every run"
        elif best is None or mine < known[best]:
            # a reactive team that never reached 90 % is slower than one that always does
            verdict = "the learned team is faster than every reactive team"
        else:
            verdict = f"the best reactive team ({best}, {known[best]:.1f} s) is faster"
        t = "—" if mine is None else f"{mine:.1f} s"
        out.append(f"- {m}: learned team {t} to 90 %; {verdict}")
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--model", type=Path, default=None, help="the learned actor (none: the other teams only)")
    p.add_argument("--curve", type=Path, default=None, help="the training's --curve JSON")
    p.add_argument("--png", type=Path, default=None, help="write the learning curve here")
    p.add_argument("--maps", nargs="+", default=["cross", "l_room", "kurabayashi1996", "office"])
    p.add_argument("--robots", type=int, default=5)
    p.add_argument("--seeds", type=int, default=2)
    p.add_argument("--max-time", type=float, default=150.0)
    p.add_argument("--processes", type=int, default=2)
    p.add_argument("--dt", type=float, default=0.1,
                   help="the step of every team's runs (s); give the learned team's training dt to score it there")
    p.add_argument("--out", type=Path, default=None, help="markdown results")
    p.add_argument("--reference", type=Path, default=None,
                   help="records (sweep-compare --json) of the planned and reactive teams on the same maps, seeds "
                        "and --max-time: only the learned team runs, and its starts are checked against theirs")
    p.add_argument("--json", type=Path, default=None, help="write every record here (a --reference for later)")
    args = p.parse_args(argv)
    env_kwargs = {} if args.dt == 0.1 else {"dt": args.dt}
    policies = ["planned", *REACTIVE, "torchrl"] if args.model else ["planned", *REACTIVE]
    reference = []
    if args.reference:
        reference = [r for r in json.loads(args.reference.read_text())
                     if r["policy"] in policies and r["map"] in args.maps and r["seed"] < args.seeds
                     and r["n_robots"] == args.robots and r["starts"] == "random"]
        have = {(r["map"], r["policy"], r["seed"]) for r in reference}
        missing = [(m, pol, s) for m in args.maps for pol in policies[:-1] for s in range(args.seeds)
                   if (m, pol, s) not in have]
        if missing:
            p.error(f"--reference lacks the runs {missing}")
        # a record's step is its simulated time over its steps
        other = sorted({round(r["sim_time"] / r["steps"], 9) for r in reference if r["steps"]} - {round(args.dt, 9)})
        if other:
            p.error(f"--reference holds runs at dt {other}, not --dt {args.dt:g}: make them with sweep-compare --dt")
        policies = ["torchrl"]
    specs = [RunSpec(pol, m, args.robots, 15.0, s, args.max_time, env_kwargs=env_kwargs,
                     policy_kwargs={"model": str(args.model)} if pol == "torchrl" else {})
             for m in args.maps for pol in policies for s in range(args.seeds)]
    t0 = time.perf_counter()
    records = run_many(specs, processes=args.processes, progress=False)
    wall = time.perf_counter() - t0
    for r in records:  # the same seed gives every team the same random starts
        same = [x for x in reference if (x["map"], x["seed"]) == (r["map"], r["seed"])]
        if any(x["start_positions"] != r["start_positions"] for x in same):
            raise SystemExit(f"{r['map']} seed {r['seed']}: the learned team's starts differ from the reference's")
    order = {pol: i for i, pol in enumerate(["planned", *REACTIVE, "torchrl"])}
    records = sorted(reference + records, key=lambda r: (args.maps.index(r["map"]), order[r["policy"]], r["seed"]))
    if args.json:
        args.json.write_text(json.dumps(records, indent=1, default=lambda o: None if o != o else str(o)))
    rows = summarise(records)
    table = format_table(rows, 0.99)
    lines = t90_lines(rows)
    print(table)
    print("\n".join(lines))
    meta = {}
    if args.curve:
        data = json.loads(args.curve.read_text())
        curve = data["curve"]
        meta = {"frames": curve[-1]["frames"], "minutes": curve[-1]["minutes"], "env_kwargs": data["env_kwargs"]}
        if "cpu_minutes" in curve[-1]:  # the last stage's own CPU (the lean collector's: all of it)
            meta["cpu_minutes_last_stage"] = curve[-1]["cpu_minutes"]
        meta.update({k: data[k] for k in ("map_size", "map_repeats") if data.get(k) is not None})
        if args.png:
            spec = importlib.util.spec_from_file_location("torchrl_mappo", ROOT / "examples" / "torchrl_mappo.py")
            mod = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(mod)
            kw = data["env_kwargs"]
            mod.plot_curve(curve, args.png, title=f"MAPPO, {kw['n_robots']} robots on procedural maps "
                                                  f"(dt = {kw['dt']} s, {kw['max_cycles']}-step episodes)")
    if args.out:
        args.out.write_text(
            f"# The learned MAPPO team on unseen built-in maps\n\n"
            f"{time.strftime('%Y-%m-%d')}, {platform.machine()}, loaded machine; "
            f"`python benchmarks/torchrl_mappo.py" + (f" --model {args.model.name}" if args.model else "")
            + f" --maps {' '.join(args.maps)} "
            f"--seeds {args.seeds} --max-time {args.max_time:g}"
            + (f" --dt {args.dt:g}" if env_kwargs else "")
            + (f" --reference {args.reference.name}" if args.reference else "")
            + f"` ({len(specs)} runs in {wall:.0f} s wall; every team at dt = {args.dt:g} s"
            + (f"; the other teams' {len(reference)} records from the reference run" if reference else "") + ").\n"
            f"Training: {json.dumps(meta)}\n\n```\n{table}\n```\n\n" + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
