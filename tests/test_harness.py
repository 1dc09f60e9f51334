"""The harness around the runs: the policy registry across worker processes, failed runs, repairs, sweep-compare's
checks before the work, and its outputs."""

from __future__ import annotations

import json
import multiprocessing
import os

import numpy as np
import pytest

from baselines import registry
from baselines.compare import main as compare_main
from baselines.harness import RECORD_KEYS, RunSpec, run_episode, run_many
from baselines.records import failed_record
from planners.mixed import ALL_LAYOUTS

# office at r = 26: the free space splits into 6 parts, so one robot cannot plan; bounce runs all the same
SPLIT = {"map": "office", "n_robots": 1, "radius": 26.0}


class Still:
    """A custom policy (module level, so that it pickles to spawned workers): every robot stands still."""

    name = "still"
    planned_time = None

    def __init__(self, speed: float = 0.0):
        self.speed = speed

    def reset(self, env, seed=None):
        return None

    def act(self, obs):
        return {a: np.full(2, self.speed, np.float32) for a in obs}


@pytest.fixture
def registered():
    """Register policies for one test; every name is forgotten after it."""
    names = []

    def register(name, factory):
        registry.register_policy(name, factory)
        names.append(name)
        return name

    yield register
    for name in names:
        registry.unregister_policy(name)
    assert not set(names) & set(registry.policy_names())


# -- the registry ----------------------------------------------------------------------------------------------

def test_registry_knows_the_built_in_and_learned_policies():
    assert registry.POLICIES == ("planned", "boustrophedon", "random_walk", "bounce", "spiral", "wall_follow",
                                 "potential_field")
    assert "random_actions" in registry.LEARNED
    for name in (*registry.POLICIES, "random_actions"):
        assert registry.is_known(name)
        assert hasattr(registry.make_policy(name), "act")


def test_register_and_unregister(registered):
    registered("still", Still)
    registered("still_by_path", "test_harness:Still")
    assert registry.make_policy("still", speed=0.5).speed == 0.5
    assert isinstance(registry.make_policy("still_by_path"), Still)
    assert {"still", "still_by_path"} <= set(registry.policy_names())


def test_registry_rejects_bad_input(registered):
    with pytest.raises(ValueError, match="built-in policy"):
        registry.register_policy("planned", Still)
    with pytest.raises(ValueError, match="non-empty string"):
        registry.register_policy("", Still)
    with pytest.raises(ValueError, match="'module:attr'"):
        registry.register_policy("x", "no_colon_here")
    with pytest.raises(TypeError, match="callable"):
        registry.register_policy("x", 42)
    with pytest.raises(ValueError, match="no policy 'never' was registered"):
        registry.unregister_policy("never")
    registered("missing", "no_such_module_here:Policy")
    with pytest.raises(ValueError, match="cannot import the policy factory"):
        registry.make_policy("missing")


@pytest.mark.parametrize("start_method", ["fork", "spawn", "forkserver"])
def test_registered_policies_reach_workers_under_every_start_method(registered, start_method):
    if start_method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"{start_method} is not available on this platform")
    registered("still", Still)
    registered("still_by_path", "test_harness:Still")
    specs = [RunSpec("still", "cross", 2, 15.0, seed=0, max_time=1.0, policy_kwargs={"speed": 0.5}),
             RunSpec("still_by_path", "cross", 2, 15.0, seed=1, max_time=1.0),
             RunSpec("bounce", "cross", 2, 15.0, seed=0, max_time=1.0)]
    here = run_many(specs, processes=1, progress=False)
    there = run_many(specs, processes=2, progress=False, start_method=start_method)
    for a, b in zip(here, there, strict=True):
        assert b["status"] == "ok", b.get("error")
        for key in RECORD_KEYS:
            if key != "wall_time":
                assert a[key] == b[key], (a["policy"], key)
    assert there[0]["path_length_max"] > 0 and there[1]["path_length_max"] == 0.0


def test_an_unpicklable_factory_is_refused_before_the_pool(registered):
    class Local(Still):
        pass

    registered("local", Local)
    specs = [RunSpec("local", "cross", 2, 15.0, seed=s, max_time=1.0) for s in (0, 1)]
    with pytest.raises(ValueError, match="cannot be sent to worker processes"):
        run_many(specs, processes=2, progress=False, start_method="spawn")
    # in this process it runs
    assert all(r["status"] == "ok" for r in run_many(specs, processes=1, progress=False))


def test_run_many_checks_its_arguments():
    with pytest.raises(ValueError, match="start_method"):
        run_many([], start_method="thread")
    with pytest.raises(TypeError, match="RunSpec"):
        run_many([{"policy": "bounce"}])


# -- failed runs -----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("processes", [1, 2])
def test_a_failing_run_becomes_a_failed_record(processes):
    specs = [RunSpec("planned", **SPLIT, seed=0, max_time=2.0), RunSpec("bounce", **SPLIT, seed=0, max_time=2.0)]
    failed, ok = run_many(specs, processes=processes, progress=False)
    assert set(RECORD_KEYS) <= set(failed)
    assert failed["status"] == "failed"
    assert failed["error"].startswith("ValueError: ") and "free space splits into 6 parts" in failed["error"]
    assert {k: failed[k] for k in ("policy", "map", "n_robots", "radius", "seed")} == {
        "policy": "planned", "map": "office", "n_robots": 1, "radius": 26.0, "seed": 0}
    for key in ("coverage", "completion_time", "overlap_ratio", "collisions", "path_length_max", "steps"):
        assert failed[key] is None, key
    assert ok["status"] == "ok" and ok["steps"] == 20 and 0 < ok["coverage"] < 1
    with pytest.raises(ValueError, match="free space splits"):
        run_episode(specs[0])  # a single episode still raises


def test_failed_record_names_the_error():
    rec = failed_record(RunSpec("bounce", "cross", 2), RuntimeError("boom"), 1.5)
    assert rec["error"] == "RuntimeError: boom" and rec["wall_time"] == 1.5 and rec["repairs"] == {}
    assert rec["time_to"] == {} and rec["coverage_curve"] == []


# -- repairs ---------------------------------------------------------------------------------------------------

def test_placement_fallback_is_counted():
    # bodies as large as the sweeping disc cannot all stand at the path starts of 4 robots on cross: in the
    # paper's setting (starts="planned") the planned policy re-plans from where they stand, and says so; the
    # other teams start from the same random positions, and say so too
    recs = [run_episode(RunSpec(p, "cross", 4, 15.0, seed=0, max_time=3.0, env_kwargs={"robot_radius": 15.0},
                                starts="planned")) for p in ("planned", "bounce")]
    assert [r["status"] for r in recs] == ["ok", "ok"]
    assert [r["repairs"].get("placement_fallback") for r in recs] == [1, 1]
    assert recs[0]["start_positions"] == recs[1]["start_positions"]
    pol = registry.make_policy("planned", place_robots=True)
    import sweep_env

    env = sweep_env.parallel_env(area="cross", n_robots=4, sweep_radius=15.0, robot_radius=15.0)
    env.reset(seed=0)
    where = np.asarray(env.unwrapped.positions).copy()
    assert pol.reset(env, 0) is not None
    np.testing.assert_array_equal(env.unwrapped.positions, where)  # the robots stand where the seed put them
    np.testing.assert_allclose([p.coords[0] for p in pol.plan.paths], where)  # and the plan starts there
    np.testing.assert_array_equal(recs[0]["start_positions"], where)
    env.close()


def test_no_repairs_on_a_plain_run():
    rec = run_episode(RunSpec("planned", "cross", 2, 15.0, seed=0, max_time=3.0))
    assert rec["repairs"] == {}


# -- sweep-compare: checks before the work ---------------------------------------------------------------------

def _compare(args, tmp_path):
    return compare_main([*args, "--quiet", "--processes", "1"])


def test_compare_keeps_the_runs_that_finished(tmp_path, capsys):
    out, csv = tmp_path / "o.json", tmp_path / "o.csv"
    rc = _compare(["--map", "office", "--radius", "26", "--robots", "1", "--policies", "bounce", "planned",
                   "--seeds", "1", "--max-time", "2", "--json", str(out), "--csv", str(csv)], tmp_path)
    assert rc == 1
    text = capsys.readouterr().out
    assert "1 of 2 runs failed" in text and "office k=1 r=26 planned seed 0: ValueError:" in text
    assert text.splitlines()[0] == "scenario: starts: random"
    assert "failed" in text.splitlines()[3] and "1/1" in text  # the table's column of failed runs
    recs = json.loads(out.read_text())
    assert [(r["policy"], r["status"]) for r in recs] == [("bounce", "ok"), ("planned", "failed")]
    assert "free space splits" in recs[1]["error"]
    rows = csv.read_text().splitlines()
    assert len(rows) == 3 and "status" in rows[0] and ",failed," in rows[2]


@pytest.mark.parametrize("starts", ["random", "planned"])
def test_compare_many_robots_plan_from_where_they_stand(tmp_path, starts):
    # 50 robots fit on the default map but not at the planned policy's path starts: with random starts the planned
    # team plans from where they stand anyway (no repair); in the paper's setting every team falls back to the
    # random starts, and the records say so
    out = tmp_path / "o.json"
    assert _compare(["--robots", "50", "--policies", "planned", "bounce", "--seeds", "1", "--max-time", "1",
                     "--starts", starts, "--json", str(out)], tmp_path) == 0
    recs = json.loads(out.read_text())
    assert [(r["policy"], r["status"]) for r in recs] == [("planned", "ok"), ("bounce", "ok")]
    expected = {} if starts == "random" else {"placement_fallback": 1}
    assert recs[0]["repairs"] == expected and recs[1]["repairs"] == expected
    assert recs[0]["start_positions"] == recs[1]["start_positions"] and len(recs[0]["start_positions"]) == 50


@pytest.mark.parametrize("args, message", [
    (["--radius", "1000"], "--radius 1000 is too large for the map kurabayashi1996"),
    (["--radius", "0"], "--radius must be a finite number > 0"),
    (["--radius", "nan"], "--radius must be a finite number > 0"),
    (["--robots", "0"], "--robots must be >= 1"),
    (["--map", "cross", "--robots", "60"], "has no room for --robots 60 with --radius 15: could not place 60 robots"),
    (["--map", "nowhere"], "unknown map 'nowhere'"),
    (["--max-time", "-1"], "--max-time must be a finite number"),
])
def test_compare_checks_the_runs_before_the_work(tmp_path, capsys, args, message):
    out = tmp_path / "o.json"
    assert _compare([*args, "--policies", "bounce", "--seeds", "1", "--json", str(out)], tmp_path) == 2
    err = capsys.readouterr().err
    assert err.startswith("sweep-compare: error: ") and message in err
    assert not out.exists()


@pytest.mark.parametrize("flag", ["--json", "--csv"])
def test_compare_checks_the_output_files_before_the_work(tmp_path, capsys, flag):
    blocker = tmp_path / "a_file"
    blocker.write_text("keep me")
    cases = [(tmp_path, "is a directory"), (blocker / "x.out", "cannot create its folder")]
    if os.path.exists("/dev/full"):
        cases.append(("/dev/full", "No space left on device"))
    for path, message in cases:
        assert _compare(["--map", "cross", "--policies", "bounce", "--seeds", "1", flag, str(path)], tmp_path) == 2
        err = capsys.readouterr().err
        assert err.startswith("sweep-compare: error: ") and message in err, err
    existing = tmp_path / "old.json"
    existing.write_text("old")
    assert _compare(["--map", "cross", "--policies", "bounce", "--seeds", "1", "--max-time", "1", flag,
                     str(existing), "--radius", "1000"], tmp_path) == 2
    assert existing.read_text() == "old"  # the check does not touch a file it will overwrite


def test_compare_checks_the_plot_folder(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert _compare(["--map", "cross", "--policies", "bounce", "--seeds", "1", "--plots", str(blocker)],
                    tmp_path) == 2
    assert "is not a directory" in capsys.readouterr().err
    assert _compare(["--map", "cross", "--policies", "bounce", "--seeds", "1", "--plots", str(blocker / "d")],
                    tmp_path) == 2
    assert "--plots" in capsys.readouterr().err


def test_compare_plots_a_random_map(tmp_path):
    plots = tmp_path / "out"
    assert _compare(["--map", "random", "--robots", "2", "--policies", "planned", "bounce", "--seeds", "2",
                     "--max-time", "3", "--plots", str(plots)], tmp_path) == 0
    for name in ("coverage_random_k2_r15.png", "trajectories_random_k2_r15.png"):
        assert (plots / name).stat().st_size > 0


def test_a_record_names_the_planner_that_made_its_plan():
    # the --json of `planned` with and without --plan-method hybrid must be told apart
    runs = {
        "paper": RunSpec("planned", "cross", 2, 15.0, seed=0, max_time=0.5),
        "hybrid": RunSpec("planned", "cross", 2, 15.0, seed=0, max_time=0.5, policy_kwargs={"method": "hybrid"}),
        "lanes": RunSpec("boustrophedon", "cross", 2, 15.0, seed=0, max_time=0.5),
        "mixed": RunSpec("planned", "cross", 3, 10.0, seed=0, max_time=0.5, radii=(15, 15, 10)),
        "reactive": RunSpec("bounce", "cross", 2, 15.0, seed=0, max_time=0.5),
    }
    methods = {name: run_episode(spec)["plan_method"] for name, spec in runs.items()}
    assert methods["paper"] == "kurabayashi1996" and methods["hybrid"] == "hybrid"
    assert methods["lanes"] == "boustrophedon" and methods["reactive"] is None
    assert methods["mixed"].startswith("mixed:") and methods["mixed"].removeprefix("mixed:") in ALL_LAYOUTS
    assert failed_record(runs["paper"], ValueError("x"), 0.0)["plan_method"] is None
