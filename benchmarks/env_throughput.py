"""Throughput of the sweeping environment, side by side with PettingZoo's MPE.

Prints, in one run on this machine:

1. ``env.step`` steps/s with 5 robots on ``kurabayashi1996`` (physics, exact coverage
   and observations included), by default and with ``robot_sets=False`` (no per-robot
   swept sets: the team's coverage only), next to MPE ``simple_spread`` with 5 agents
   (package ``mpe2``; skipped with a note if it is not installed) and next to bare
   pymunk stepping of the same bodies and walls (the floor), all interleaved run by
   run so that the machine's load affects each alike; in wall time and in CPU time,
   and how many unions the compiled kernel did;
2. flat cost: median step time over steps 4000-5000 against steps 100-1000 of one
   long episode on the large ``warehouse`` map (robots keep reaching new ground);
3. scale: steps/s for 1, 5, 20 and 50 robots on ``warehouse``;
4. memory over a 20,000-step episode (resident set size and Python heap);
5. where a step's time goes: team coverage, folding the per-robot swept sets,
   observations, physics and the rest (API dicts, rewards), and what
   ``metrics()`` costs at the end of the episode.

Figures are medians of repeated runs. ``--quick`` runs CI-sized versions. ``--against
DIR`` runs only part 1's headline (``env.step`` and MPE, wall and CPU) in fresh
processes, alternating between another checkout (the "before", e.g. a worktree at an
older commit) and this one, so that both see the same load (``--no-prebuilt`` adds this
tree with the kernels compiled for this machine instead of the prebuilt generic ones,
:mod:`sweep_env.kernel_cache`).
Run: ``python benchmarks/env_throughput.py [--quick] [--against DIR]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
import tracemalloc

import numpy as np

import sweep_env
from sweep_env.physics import PhysicsWorld


class BounceWalk:
    """Sweeping-like scripted motion: drive straight, turn a little, turn away on contact."""

    def __init__(self, n, seed=0):
        self.rng = np.random.default_rng(seed)
        self.heading = self.rng.uniform(-math.pi, math.pi, n)

    def actions(self, agents, infos):
        for i, a in enumerate(agents):
            if infos and infos[a]["collided"]:
                self.heading[i] += self.rng.uniform(1.5, 3.0)
        self.heading += self.rng.normal(0.0, 0.05, len(self.heading))
        # one float32 array for all robots, a row each: the same commands as one small
        # array per robot, for less of the policy's time in the CPU steps/s (which, unlike
        # the wall times and MPE's loop, time the whole loop: a CPU clock read costs microseconds here)
        rows = np.empty((len(self.heading), 2))
        np.cos(self.heading, out=rows[:, 0])
        np.sin(self.heading, out=rows[:, 1])
        rows = rows.astype(np.float32)
        return dict(zip(agents, rows, strict=True))


def step_times(env, steps, seed=0, cpu=None):
    """Per-step wall times (s) of ``steps`` steps of a BounceWalk episode (and, into
    the list ``cpu``, the CPU time of the process over the whole loop)."""
    _, infos = env.reset(seed=seed)
    policy = BounceWalk(env.unwrapped.n_robots, seed)
    out = np.empty(steps)
    c0 = time.process_time()
    for t in range(steps):
        act = policy.actions(env.possible_agents, infos)
        t0 = time.perf_counter()
        _, _, _, _, infos = env.step(act)
        out[t] = time.perf_counter() - t0
        if not env.agents:
            out = out[: t + 1]
            break
    if cpu is not None:
        cpu.append(time.process_time() - c0)
    return out


def sweep_rate(steps, repeats, n_robots=5, area="kurabayashi1996", seed0=0, cpu=None, compiled_union=True,
               **kwargs):
    rates = []
    for r in range(repeats):
        env = sweep_env.parallel_env(area=area, n_robots=n_robots, coverage_goal=1.0,
                                     max_cycles=10**9, **kwargs)
        env.unwrapped.coverage_tracker.compiled_union = compiled_union
        times = step_times(env, steps, seed=seed0 + r, cpu=cpu)
        if cpu is not None:
            cpu[-1] = len(times) / cpu[-1]  # steps per CPU second
        rates.append(len(times) / times.sum())
    return float(np.median(rates))


def union_paths(steps, seed=0):
    """Unions done by the compiled kernel and by GEOS in one BounceWalk episode."""
    env = sweep_env.parallel_env(area="kurabayashi1996", n_robots=5, coverage_goal=1.0, max_cycles=10**9)
    cov = env.unwrapped._cov
    count = {"geos": 0}
    geos = cov._geos_unite

    def counted(*args):
        count["geos"] += 1
        return geos(*args)

    cov._geos_unite = counted
    from sweep_env import kernels

    total = {"n": 0}
    unite = kernels.unite_pieces

    def pieces(*args):
        out = unite(*args)
        total["n"] += int(np.sum(out[0] != 2))
        return out

    import sweep_env.coverage as coverage_module

    coverage_module.unite_pieces = pieces
    try:
        step_times(env, steps, seed=seed)
    finally:
        coverage_module.unite_pieces = unite
    return total["n"], count["geos"]


def against(before: str, steps: int, reps: int, quick: bool, no_prebuilt: bool = False) -> None:
    """``env.step`` and MPE rates of ``before``'s tree and this one (and, with
    ``no_prebuilt``, this one with ``SWEEP_ENV_PREBUILT=0``: kernels compiled for this
    machine's CPU instead of the prebuilt generic ones), run by run alternately. Every
    variant runs once untimed first, so that no timed run includes a compile."""
    import subprocess
    import sys
    import tempfile

    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    # This tree's variants get numba caches of their own: numba's cache is asked before
    # the prebuilt kernels, so one holding kernels compiled here would serve "now" too.
    caches = [tempfile.TemporaryDirectory(prefix="numba-tp-") for _ in range(2)]
    variants = [("before", before, {}), ("now", here, {"NUMBA_CACHE_DIR": caches[0].name})]
    if no_prebuilt:
        variants.append(("now, kernels compiled here", here,
                         {"SWEEP_ENV_PREBUILT": "0", "NUMBA_CACHE_DIR": caches[1].name}))
    runs = {label: [] for label, _, _ in variants}
    for r in range(-1, reps):
        for label, tree, extra in variants:
            cmd = [sys.executable, os.path.abspath(__file__), "--child", str(max(r, 0))]
            out = subprocess.run(cmd + (["--quick"] if quick else []), cwd=tree,
                                 env={**os.environ, "PYTHONPATH": tree, **extra}, capture_output=True, text=True,
                                 check=True)
            if r >= 0:
                runs[label].append(json.loads(out.stdout.strip().splitlines()[-1]))
    for c in caches:
        c.cleanup()
    print(f"== env.step, 5 robots on kurabayashi1996, against MPE simple_spread (N=5) in the same process; "
          f"median of {reps} runs of {steps} steps each, alternating; load average now "
          f"{os.getloadavg()[0]:.1f}")
    print(f"{'':28s} {'steps/s':>9s} {'MPE':>7s} {'/ MPE':>6s} {'CPU steps/s':>12s} {'MPE CPU':>8s} {'/ MPE':>6s}")
    for label, _, _ in variants:
        a = np.array(runs[label], dtype=float)
        if np.isnan(a[:, 2]).any():
            print(f"{label:28s} {np.median(a[:, 0]):9.0f}  (MPE not installed: pip install mpe2)")
            continue
        print(f"{label:28s} {np.median(a[:, 0]):9.0f} {np.median(a[:, 2]):7.0f} {np.median(a[:, 0] / a[:, 2]):6.2f} "
              f"{np.median(a[:, 1]):12.0f} {np.median(a[:, 3]):8.0f} {np.median(a[:, 1] / a[:, 3]):6.2f}")


def _simple_spread():
    """PettingZoo's MPE simple_spread from mpe2 (v4 in mpe2 >= 1.2, v3 before), or None."""
    try:
        from mpe2 import simple_spread_v4 as simple_spread
    except ImportError:
        try:
            from mpe2 import simple_spread_v3 as simple_spread
        except ImportError:
            return None
    return simple_spread


def mpe_cpu_rate(steps):
    """MPE steps per CPU second (one run)."""
    spread = _simple_spread()
    if spread is None:
        return None
    env = spread.parallel_env(N=5, max_cycles=10**9, continuous_actions=True)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    acts = [{a: rng.uniform(0, 1, 5).astype(np.float32) for a in env.agents} for _ in range(64)]
    c0 = time.process_time()
    for t in range(steps):
        env.step(acts[t % 64])
    return steps / (time.process_time() - c0)


def mpe_rate(steps, repeats):
    spread = _simple_spread()
    if spread is None:
        return None
    rates = []
    for r in range(repeats):
        env = spread.parallel_env(N=5, max_cycles=10**9, continuous_actions=True)
        env.reset(seed=r)
        rng = np.random.default_rng(r)
        acts = [{a: rng.uniform(0, 1, 5).astype(np.float32) for a in env.agents}
                for _ in range(64)]
        t0 = time.perf_counter()
        for t in range(steps):
            env.step(acts[t % 64])
        rates.append(steps / (time.perf_counter() - t0))
    return float(np.median(rates))


def pymunk_rate(steps, repeats):
    """Bare pymunk: the env's own world (same walls, bodies, substeps), velocities set."""
    rates = []
    base = sweep_env.parallel_env(n_robots=5)
    for r in range(repeats):
        base.reset(seed=r)
        u = base.unwrapped
        world = PhysicsWorld(u.area, robot_radius=u.robot_radius, max_speed=u.max_speed, dt=u.dt)
        world.place(u.positions, u.headings)
        policy = BounceWalk(5, r)
        vel = []
        for _ in range(64):
            a = policy.actions(base.possible_agents, None)
            vel.append(np.array([a[k] for k in base.possible_agents]) * u.max_speed)
        t0 = time.perf_counter()
        for t in range(steps):
            world.step_omni(vel[t % 64])
        rates.append(steps / (time.perf_counter() - t0))
    return float(np.median(rates))


def flat_cost(total, early, late, repeats):
    ratios, e_med, l_med = [], [], []
    for r in range(repeats):
        env = sweep_env.parallel_env(area="warehouse", n_robots=5, coverage_goal=1.0,
                                     max_cycles=10**9)
        times = step_times(env, total, seed=r)
        e = np.median(times[early[0]:early[1]])
        lt = np.median(times[late[0]:late[1]])
        e_med.append(e)
        l_med.append(lt)
        ratios.append(lt / e)
    return float(np.median(e_med)), float(np.median(l_med)), float(np.median(ratios))


def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def memory(steps, checkpoints):
    env = sweep_env.parallel_env(area="warehouse", n_robots=5, coverage_goal=1.0,
                                 max_cycles=10**9)
    _, infos = env.reset(seed=0)
    policy = BounceWalk(5, 0)
    tracemalloc.start()
    rows = []
    for t in range(1, steps + 1):
        _, _, _, _, infos = env.step(policy.actions(env.possible_agents, infos))
        if t in checkpoints:
            cur, _ = tracemalloc.get_traced_memory()
            rows.append((t, rss_mb(), cur / 2**20, env.unwrapped.coverage))
    tracemalloc.stop()
    return rows


def breakdown(steps, repeats, area="kurabayashi1996"):
    """Median microseconds per step of each part of ``env.step`` (5 robots)."""
    rows = []
    for r in range(repeats):
        env = sweep_env.parallel_env(area=area, n_robots=5, coverage_goal=1.0, max_cycles=10**9)
        _, infos = env.reset(seed=r)
        u = env.unwrapped
        acc = dict.fromkeys(("coverage", "fold", "observations", "physics"), 0.0)

        def timed(obj, name, key, acc=acc):
            f = getattr(obj, name)

            def g(*args, **kwargs):
                t0 = time.perf_counter()
                out = f(*args, **kwargs)
                acc[key] += time.perf_counter() - t0
                return out

            setattr(obj, name, g)  # an instance attribute shadows the method

        timed(u._cov, "add", "coverage")
        timed(u._cov, "_fold", "fold")
        timed(u, "_observe", "observations")
        timed(u._physics, "step_omni", "physics")
        policy = BounceWalk(5, r)
        total, done = 0.0, 0
        while done < steps and env.agents:  # an episode may reach full coverage
            act = policy.actions(env.possible_agents, infos)
            t0 = time.perf_counter()
            _, _, _, _, infos = env.step(act)
            total += time.perf_counter() - t0
            done += 1
        u._metrics_cache = None  # time a fresh computation
        t0 = time.perf_counter()
        u.metrics()
        end = time.perf_counter() - t0
        acc["coverage"] -= acc["fold"]  # the fold runs inside add()
        rest = total - acc["coverage"] - acc["fold"] - acc["observations"] - acc["physics"]
        rows.append({**{k: v / done * 1e6 for k, v in acc.items()}, "rest": rest / done * 1e6,
                     "total": total / done * 1e6, "metrics_ms": end * 1e3})
    return {k: float(np.median([row[k] for row in rows])) for k in rows[0]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="CI-sized runs")
    parser.add_argument("--against", default=None, metavar="DIR",
                        help="only env.step against MPE, this tree and DIR's alternately in fresh processes")
    parser.add_argument("--no-prebuilt", action="store_true",
                        help="with --against, also this tree with SWEEP_ENV_PREBUILT=0 (kernels compiled here)")
    parser.add_argument("--child", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    q = args.quick
    steps, reps = (300, 3) if q else (2000, 5)
    if args.child is not None:  # one run of --against, in the tree on PYTHONPATH
        cpu, mpe_cpu = [], mpe_cpu_rate(steps)
        wall = sweep_rate(steps, 1, seed0=args.child, cpu=cpu)
        print(json.dumps([wall, cpu[0], mpe_rate(steps, 1), mpe_cpu]))
        return
    if args.against is not None:
        against(os.path.abspath(args.against), steps, reps, q, args.no_prebuilt)
        return

    print(f"== throughput, 5 robots on kurabayashi1996 (median of {reps} runs of {steps} steps)")
    rows = {"env": [], "lean": [], "geos": [], "mpe": [], "pymunk": []}
    cpu = {"env": [], "lean": [], "geos": [], "mpe": []}
    for r in range(reps):  # interleaved: each run of each sees the same load
        rows["env"].append(sweep_rate(steps, 1, seed0=r, cpu=cpu["env"]))
        rows["lean"].append(sweep_rate(steps, 1, seed0=r, cpu=cpu["lean"], robot_sets=False))
        rows["geos"].append(sweep_rate(steps, 1, seed0=r, cpu=cpu["geos"], compiled_union=False))
        rows["mpe"].append(mpe_rate(steps, 1))
        cpu["mpe"].append(mpe_cpu_rate(steps))
        rows["pymunk"].append(pymunk_rate(steps, 1))
    have_mpe = rows["mpe"][0] is not None
    labels = {"env": "sweep_v0 env.step", "lean": "  ... robot_sets=False",
              "geos": "  ... compiled_union=False (GEOS)", "mpe": "MPE simple_spread (N=5)"}
    print(f"{'':38s} {'steps/s':>9s} {'/ MPE':>6s} {'CPU steps/s':>12s} {'/ MPE':>6s}")
    for key in ("env", "lean", "geos", "mpe"):
        if key == "mpe" and not have_mpe:
            print("MPE simple_spread (N=5)                not installed (pip install mpe2)")
            continue
        wall = float(np.median(rows[key]))
        c = float(np.median(cpu[key]))
        if have_mpe:
            # medians of per-run ratios (each pair of runs saw the same load)
            rw = np.median(np.array(rows[key]) / np.array(rows["mpe"]))
            rc = np.median(np.array(cpu[key]) / np.array(cpu["mpe"]))
            print(f"{labels[key]:38s} {wall:9.0f} {rw:6.2f} {c:12.0f} {rc:6.2f}")
        else:
            print(f"{labels[key]:38s} {wall:9.0f} {'':6s} {c:12.0f}")
    # what the compiled union buys: the share of a step's time it saves (per-run pairs)
    saved = 1.0 - np.array(rows["geos"]) / np.array(rows["env"])  # 1 - t_kernel / t_geos
    print(f"compiled union saves {100 * np.median(saved):.1f} % of a step (median over runs; "
          f"runs {', '.join(f'{100 * x:.1f}' for x in saved)} %)")
    phy_r = float(np.median(rows["pymunk"]))
    env_r = float(np.median(rows["env"]))
    print(f"bare pymunk, same bodies               {phy_r:9.0f}   sweep_v0 / pymunk = {env_r / phy_r:.3f}")
    n_union, n_geos = union_paths(steps)
    print(f"unions in one episode: {n_union}, of which GEOS did {n_geos} (where the compiled kernel gave up)")

    b = breakdown(steps, reps)
    print(f"\n== one step, 5 robots on kurabayashi1996 (us per step, median of {reps} runs)")
    for key in ("coverage", "fold", "observations", "physics", "rest", "total"):
        label = {"coverage": "team coverage", "fold": "per-robot sets (batched fold)"}.get(key, key)
        print(f"{label:30s} {b[key]:8.0f}")
    print(f"{'metrics() after the episode':30s} {b['metrics_ms']:8.1f} ms")

    total, early, late = (1200, (100, 300), (1000, 1200)) if q else (5000, (100, 1000), (4000, 5000))
    e, lt, ratio = flat_cost(total, early, late, 1 if q else 3)
    print(f"\n== flat cost, warehouse, 5 robots: median step {e * 1e3:.3f} ms over steps "
          f"{early[0]}-{early[1]}, {lt * 1e3:.3f} ms over {late[0]}-{late[1]}: ratio {ratio:.2f}")

    print("\n== scale, warehouse")
    for k in (1, 5, 20, 50):
        r = sweep_rate(100 if q else 400, 1 if q else 3, n_robots=k, area="warehouse")
        print(f"{k:3d} robots  {r:8.0f} steps/s  {r * k:9.0f} robot-steps/s")

    n = 2000 if q else 20000
    marks = {n // 10, n // 4, n // 2, n}
    print(f"\n== memory over a {n}-step episode (warehouse, 5 robots)")
    print("   step   RSS MB   traced heap MB   coverage")
    for t, rss, heap, cov in memory(n, marks):
        print(f"{t:7d} {rss:8.1f} {heap:16.2f} {cov:10.3f}")


if __name__ == "__main__":
    main()
