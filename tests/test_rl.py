"""RL extras: the SB3 and RLlib examples with tiny budgets, learned policies in the harness, the Ray backend."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sweep_env
from baselines.harness import RECORD_KEYS, RunSpec, make_policy, run_episode, run_many
from baselines.learned import RandomActions, SB3Policy

ROOT = Path(__file__).resolve().parents[1]


def _run_example(name: str, args: list[str], cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {**os.environ, "MPLBACKEND": "Agg", "SDL_VIDEODRIVER": "dummy"}
    res = subprocess.run([sys.executable, str(ROOT / "examples" / name), *args], cwd=cwd, capture_output=True,
                         text=True, timeout=timeout, env=env)
    assert res.returncode == 0, res.stderr[-3000:]
    return res


# -- random actions (the reference a learned policy must beat) --------------------------------

def test_random_actions_are_seeded_and_inside_the_box():
    env = sweep_env.parallel_env(area="cross", n_robots=3, max_cycles=4)
    obs, _ = env.reset(seed=0)
    p, q = RandomActions(), RandomActions()
    p.reset(env, seed=7)
    q.reset(env, seed=7)
    a, b = p.act(obs), q.act(obs)
    assert sorted(a) == env.possible_agents
    for agent in a:
        assert a[agent].shape == (2,) and a[agent].dtype == np.float32
        assert np.all(np.abs(a[agent]) <= 1.0)
        np.testing.assert_array_equal(a[agent], b[agent])
    with pytest.raises(RuntimeError, match="reset"):
        RandomActions().act(obs)


def test_random_actions_in_the_harness_repeat_per_seed():
    spec = RunSpec("random_actions", "cross", n_robots=2, seed=3, max_time=2.0)
    r1, r2 = run_episode(spec), run_episode(spec)
    assert r1["steps"] == 20 and r1["planned_time"] is None
    assert 0.0 < r1["coverage"] < 1.0
    assert r1["coverage"] == r2["coverage"] and r1["path_length_max"] == r2["path_length_max"]


# -- SB3 -------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """The SB3 example with a tiny budget: its JSON, PNG and saved model."""
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("supersuit")
    d = tmp_path_factory.mktemp("sb3")
    res = _run_example("train_sb3_ppo.py", ["--timesteps", "2000", "--eval-seeds", "2", "--cpus", "0",
                                            "--json", "ppo.json", "--png", "ppo.png", "--save", "ppo.zip"], d)
    return d, res


def test_sb3_example_writes_both_coverages(trained):
    d, res = trained
    out = json.loads((d / "ppo.json").read_text())
    assert "trained" in res.stdout and "random actions" in res.stdout
    assert out["timesteps"] >= 2000
    assert len(out["trained_coverage_per_seed"]) == len(out["random_coverage_per_seed"]) == 2
    assert out["eval_seeds"] == [1000, 1001]
    for key in ("trained_coverage", "random_coverage"):
        assert 0.0 < out[key] <= 1.0
    assert out["trained_coverage"] == pytest.approx(np.mean(out["trained_coverage_per_seed"]))
    # the learning curve has one point per finished training episode, at increasing timesteps
    curve = np.asarray(out["learning_curve"], float)
    assert len(curve) >= 1 and np.all(np.diff(curve[:, 0]) >= 0) and np.all((curve[:, 1] > 0) & (curve[:, 1] <= 1))
    assert (d / "ppo.png").stat().st_size > 0 and (d / "ppo.zip").stat().st_size > 0


def test_sb3_policy_repeats_the_example_evaluation(trained):
    d, _ = trained
    out = json.loads((d / "ppo.json").read_text())
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        import train_sb3_ppo as ex
    finally:
        sys.path.pop(0)
    pol = SB3Policy(d / "ppo.zip")
    spec = RunSpec("sb3", ex.MAP, ex.N_ROBOTS, ex.RADIUS, seed=1000, max_time=ex.ENV_KWARGS["max_cycles"] * 0.1,
                   env_kwargs=dict(ex.ENV_KWARGS))
    rec = run_episode(spec, policy=pol)
    # deterministic actions: the saved model scores exactly what the trained one scored
    assert rec["coverage"] == pytest.approx(out["trained_coverage_per_seed"][0], abs=1e-9)
    assert rec["steps"] == ex.ENV_KWARGS["max_cycles"]


def test_sb3_policy_scored_by_sweep_compare(trained, tmp_path):
    from baselines.compare import main as compare_main

    d, _ = trained
    js = tmp_path / "rec.json"
    rc = compare_main(["--map", "cross", "--robots", "3", "--seeds", "2", "--max-time", "3", "--processes", "1",
                       "--policies", "sb3", "bounce", "--sb3-model", str(d / "ppo.zip"), "--json", str(js),
                       "--quiet"])
    assert rc == 0
    recs = json.loads(js.read_text())
    assert [r["policy"] for r in recs] == ["sb3", "sb3", "bounce", "bounce"]
    for r in recs:
        assert set(RECORD_KEYS) <= set(r)
        assert r["steps"] == 30 and 0.0 < r["coverage"] < 1.0 and r["planned_time"] is None


def test_sb3_policy_rejects_bad_input(trained):
    d, _ = trained
    with pytest.raises(ValueError, match="no SB3 model file"):
        SB3Policy(d / "missing.zip")
    with pytest.raises(ValueError, match="algo must be one of"):
        SB3Policy(d / "ppo.zip", algo="dqnx")
    with pytest.raises(TypeError, match="Stable-Baselines3 model"):
        SB3Policy(42)
    with pytest.raises(TypeError, match="deterministic"):
        SB3Policy(d / "ppo.zip", deterministic="yes")
    pol = make_policy("sb3", model=str(d / "ppo.zip"))
    env = sweep_env.parallel_env(area="cross", n_robots=2, patch_size=5)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="observation options"):
        pol.reset(env, 0)


def test_sweep_compare_asks_for_the_model(capsys):
    pytest.importorskip("stable_baselines3")
    from baselines.compare import main as compare_main

    with pytest.raises(SystemExit):
        compare_main(["--policies", "sb3", "--seeds", "1"])
    assert "--sb3-model" in capsys.readouterr().err


# -- Ray ---------------------------------------------------------------------------------------------

@pytest.fixture
def local_ray():
    """A local Ray for one test, shut down after it: a process forked while Ray runs would hang."""
    ray = pytest.importorskip("ray")
    yield ray
    ray.shutdown()


def test_ray_backend_gives_the_process_pool_records(local_ray, trained):
    d, _ = trained
    specs = [RunSpec(p, "cross", 2, 15.0, seed=s, max_time=4.0) for p in ("planned", "bounce", "potential_field")
             for s in (0, 1)]
    pool = run_many(specs, processes=2, progress=False)  # before Ray starts (fork)
    # a learned policy too (the Ray workers register it on their own); in this process, not a forked
    # one: torch, used here by the tests above, is not fork-safe
    learned = RunSpec("sb3", "cross", 3, 15.0, seed=0, max_time=2.0, policy_kwargs={"model": str(d / "ppo.zip")})
    specs.append(learned)
    pool.append(run_episode(learned))
    assert not local_ray.is_initialized()
    on_ray = run_many(specs, backend="ray", progress=False)  # starts a local Ray
    assert local_ray.is_initialized()
    assert len(pool) == len(on_ray) == len(specs)
    for a, b in zip(pool, on_ray, strict=True):
        assert a["status"] == b["status"] == "ok", (a.get("error"), b.get("error"))
        for key in RECORD_KEYS:
            if key != "wall_time":
                assert a[key] == b[key], (a["policy"], a["seed"], key)
        assert a["coverage_curve"] == b["coverage_curve"]


@pytest.mark.parametrize("start_method", ["spawn", "forkserver"])
def test_learned_policies_run_in_spawned_workers(trained, start_method):
    # the learned policies come from the registry in the worker itself, under the start methods that do not
    # inherit the parent's memory (forkserver is the default on Python 3.14 and macOS, spawn on Windows)
    import multiprocessing

    if start_method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"{start_method} is not available on this platform")
    d, _ = trained
    specs = [RunSpec("random_actions", "cross", 2, 15.0, seed=3, max_time=1.0),
             RunSpec("sb3", "cross", 3, 15.0, seed=0, max_time=1.0, policy_kwargs={"model": str(d / "ppo.zip")})]
    here = [run_episode(s) for s in specs]
    there = run_many(specs, processes=2, progress=False, start_method=start_method)
    for a, b in zip(here, there, strict=True):
        assert b["status"] == "ok", b.get("error")
        for key in RECORD_KEYS:
            if key != "wall_time":
                assert a[key] == b[key], (a["policy"], key)


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def no_ray():
    """Ray importable and not initialised (and shut down after the test, in case it started)."""
    ray = pytest.importorskip("ray")
    if ray.is_initialized():
        ray.shutdown()
    yield ray
    ray.shutdown()


def test_ray_address_with_nothing_listening_fails_fast_and_clearly(no_ray, monkeypatch):
    from baselines.ray_backend import connect_ray

    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    port = _free_port()
    with pytest.raises(ConnectionError, match=rf"no Ray cluster at 127.0.0.1:{port}: .*did not answer within 1 s"):
        connect_ray(f"127.0.0.1:{port}", connect_timeout=1.0)
    with pytest.raises(ConnectionError, match=rf"no Ray cluster at ray://127.0.0.1:{port}"):
        connect_ray(f"ray://127.0.0.1:{port}", connect_timeout=1.0)
    # Ray lets RAY_ADDRESS override the address given; the check follows it and says so
    monkeypatch.setenv("RAY_ADDRESS", f"127.0.0.1:{port}")
    with pytest.raises(ConnectionError, match=r"\(from RAY_ADDRESS\)"):
        connect_ray("auto", connect_timeout=1.0)
    assert not no_ray.is_initialized()


def test_ray_auto_with_no_cluster_is_a_clear_error(no_ray, monkeypatch):
    from ray._private.services import find_gcs_addresses

    from baselines.ray_backend import connect_ray

    if find_gcs_addresses():
        pytest.skip("a Ray cluster runs on this machine: 'auto' would join it")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    with pytest.raises(ConnectionError, match="could not join a Ray cluster at auto: .*ray start --head"):
        connect_ray("auto")


def test_ray_client_address_needs_ray_client(no_ray, monkeypatch):
    import importlib.util

    from baselines.ray_backend import connect_ray

    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "grpc" else find_spec(name, *a))
    with pytest.raises(ImportError, match=r"needs Ray Client.*coopsweep\[ray\]"):
        connect_ray("ray://127.0.0.1:10001")


def test_ray_addresses_are_checked(no_ray):
    from baselines.ray_backend import connect_ray

    for bad in ("", "   ", 42):
        with pytest.raises(ValueError, match="must be a Ray address"):
            connect_ray(bad)
    with pytest.raises(ValueError, match="unknown scheme"):
        connect_ray("http://127.0.0.1:6379")
    with pytest.raises(ValueError, match="cannot read a host and port"):
        connect_ray("127.0.0.1:notaport")


def test_sweep_compare_on_ray_with_no_cluster(no_ray, monkeypatch, tmp_path, capsys):
    from baselines.compare import main as compare_main

    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    port = _free_port()
    js = tmp_path / "rec.json"
    assert compare_main(["--map", "cross", "--robots", "2", "--seeds", "1", "--max-time", "1", "--policies", "bounce",
                         "--backend", "ray", "--address", f"127.0.0.1:{port}", "--json", str(js), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"sweep-compare: error: no Ray cluster at 127.0.0.1:{port}")
    assert not js.exists()


def test_run_many_checks_the_backend():
    with pytest.raises(ValueError, match="backend must be"):
        run_many([], backend="dask")
    with pytest.raises(ValueError, match="address is for the Ray backend"):
        run_many([], address="auto")


def test_sweep_compare_on_ray(local_ray, tmp_path):
    from baselines.compare import main as compare_main

    local_ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    js = tmp_path / "rec.json"
    assert compare_main(["--map", "cross", "--robots", "2", "--seeds", "2", "--max-time", "3", "--policies",
                         "planned", "bounce", "--backend", "ray", "--json", str(js), "--quiet"]) == 0
    recs = json.loads(js.read_text())
    assert [(r["policy"], r["seed"]) for r in recs] == [("planned", 0), ("planned", 1), ("bounce", 0), ("bounce", 1)]
    assert all(r["steps"] == 30 for r in recs)


def test_rllib_example_one_iteration(tmp_path):
    pytest.importorskip("ray.rllib")
    res = _run_example("rllib_ppo.py", ["--iterations", "1", "--batch", "400", "--max-cycles", "50",
                                        "--robots", "2", "--json", "it.json"], tmp_path)
    assert "iteration   1: mean episode return" in res.stdout
    rows = json.loads((tmp_path / "it.json").read_text())
    assert len(rows) == 1
    row = rows[0]
    assert row["env_steps"] >= 400
    assert 0.0 < row["coverage_mean"] < 1.0
    assert math.isfinite(row["episode_return_mean"]) and row["episode_return_mean"] > 0.0
