"""The environment with the RL clients researchers bring: TorchRL (and SuperSuit), unmodified.

The infos are tensor-friendly (``info_metrics="flat"`` or False: the same keys every
step, numbers and fixed-shape arrays), every observation block is bounded, and
``sweep_env.torchrl_env`` gives a ready ``PettingZooWrapper``: specs check, rollouts
run through episode ends, batched copies run, a MAPPO loop learns and its actor is
scored by the harness. Tiny maps and short episodes keep it fast.
"""

from __future__ import annotations

import importlib.util
import json
import math
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from sweep_env import SweepEnv
from sweep_env.sweep import FLAT_METRICS

ROOT = Path(__file__).resolve().parents[1]
TINY = {"area": "cross", "n_robots": 2, "max_cycles": 3, "robot_sets": False}


def _random_episode_infos(env, seed=0):
    """Every step's infos (reset's first) of one episode with random actions."""
    _, infos = env.reset(seed=seed)
    out = [infos]
    rng = np.random.default_rng(seed)
    while env.agents:
        *_, infos = env.step({a: rng.uniform(-1, 1, 2) for a in env.agents})
        out.append(infos)
    return out


def _signature(info):
    return {k: np.shape(v) for k, v in info.items()}


# ------------------------------------------------------------------ infos
@pytest.mark.parametrize("form", ["flat", False])
def test_tensor_friendly_infos_have_the_same_keys_and_shapes_every_step(form):
    env = SweepEnv(**TINY, info_metrics=form)
    steps = _random_episode_infos(env)
    first = _signature(steps[0]["robot_0"])
    for infos in steps:
        for info in infos.values():
            assert _signature(info) == first
            for v in info.values():
                assert isinstance(v, (bool, float, tuple, np.ndarray)), type(v)
    assert ("metric_coverage" in first) == (form == "flat")


def test_flat_metrics_are_nan_until_the_last_step_then_equal_metrics():
    env = SweepEnv(**TINY, info_metrics="flat")
    steps = _random_episode_infos(env)
    for infos in steps[:-1]:
        assert all(math.isnan(infos["robot_0"][f"metric_{k}"]) for k in FLAT_METRICS)
        assert np.isnan(infos["robot_0"]["metric_path_lengths"]).all()
    last, m = steps[-1]["robot_1"], env.metrics()
    assert last["metric_coverage"] == m["coverage"] and last["metric_time"] == m["time"]
    assert math.isnan(last["metric_completion_time"])  # the goal was not reached in 3 steps
    assert math.isnan(last["metric_overlap_area"])  # robot_sets=False: None in metrics()
    assert last["metric_failures"] == 0.0 and last["metric_repairs"] == float(sum(m["repairs"].values()))
    np.testing.assert_array_equal(last["metric_path_lengths"], np.float32(m["path_lengths"]))
    assert "metrics" not in last


def test_default_infos_keep_the_nested_metrics_of_the_last_step():
    env = SweepEnv(**TINY)
    steps = _random_episode_infos(env)
    assert all("metrics" not in i["robot_0"] for i in steps[:-1])
    assert steps[-1]["robot_0"]["metrics"] == env.metrics()


def test_flat_metrics_count_failures():
    env = SweepEnv(area="cross", n_robots=2, max_cycles=5, info_metrics="flat", failures={"robot_1": 0.1})
    steps = _random_episode_infos(env)
    assert steps[-1]["robot_0"]["metric_failures"] == 1.0
    assert "robot_1" not in steps[-1]


@pytest.mark.parametrize("bad", ["nested", 1, None])
def test_info_metrics_is_checked(bad):
    with pytest.raises(ValueError, match="info_metrics"):
        SweepEnv(**TINY, info_metrics=bad)


def test_every_observation_block_is_bounded():
    env = SweepEnv(**TINY)
    space = env.observation_space("robot_0")
    assert np.isfinite(space.low).all() and np.isfinite(space.high).all()
    assert np.isfinite(env.state_space.low).all() and np.isfinite(env.state_space.high).all()


# --------------------------------------------------------------- SuperSuit
@pytest.mark.parametrize("form", [True, "flat"])
def test_supersuit_normalize_obs_and_vec_env_across_episode_ends(form):
    ss = pytest.importorskip("supersuit")
    env = SweepEnv(**TINY, info_metrics=form)
    env = ss.normalize_obs_v0(env, env_min=0.0, env_max=1.0)
    obs, _ = env.reset(seed=0)
    assert 0.0 <= obs["robot_0"].min() and obs["robot_0"].max() <= 1.0
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    obs, _ = vec.reset(seed=0)
    ends = 0
    for _ in range(10):  # three episode ends of 3 steps each
        obs, rew, term, trunc, infos = vec.step(np.zeros((vec.num_envs, 2), dtype=np.float32))
        assert obs.shape == (2, env.observation_space("robot_0").shape[0])
        assert (0.0 <= obs).all() and (obs <= 1.0).all()
        ends += int(np.all(trunc))
    assert ends == 3


# ------------------------------------------------------------------ TorchRL
torchrl = pytest.importorskip("torchrl")
import torch  # noqa: E402
from torchrl.envs import ParallelEnv, SerialEnv  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

from sweep_env import torchrl_env  # noqa: E402


def test_check_env_specs():
    env = torchrl_env(**TINY, seed=0)
    check_env_specs(env)
    assert env.observation_spec["robot", "observation"].shape == (2, env.observation_spec["state"].shape[-1] // 2)
    assert env.full_action_spec["robot", "action"].shape == (2, 2)


def test_rollout_through_episode_ends_auto_resets():
    env = torchrl_env(**TINY, seed=0)
    td = env.rollout(12, break_when_any_done=False)
    done = td["next", "done"].squeeze(-1)
    assert done.tolist() == [False, False, True] * 4
    cov = td["next", "robot", "info", "metric_coverage"]
    assert torch.isnan(cov[~done]).all() and (cov[done] > 0).all() and (cov[done] <= 1).all()
    # the reset after an episode end starts a new episode: the first observation differs from the last
    spec = env.observation_spec["robot", "observation"]
    assert spec.is_in(td["next", "robot", "observation"][0])
    assert td["next", "state"].shape == (12, spec.shape[-1] * 2)
    assert td["next", "robot", "info", "metric_path_lengths"].shape == (12, 2, 2)


@pytest.mark.parametrize("batched", [SerialEnv, ParallelEnv])
def test_two_copies_batched(batched):
    make = [partial(torchrl_env, seed=s, **TINY) for s in (0, 1)]
    env = batched(2, make) if batched is SerialEnv else batched(2, make, mp_start_method="fork")
    try:
        td = env.rollout(7, break_when_any_done=False)
        assert td["next", "robot", "observation"].shape[:3] == (2, 7, 2)
        assert td["next", "done"].squeeze(-1).sum(-1).tolist() == [2, 2]
        # two seeds: two different episodes
        assert not torch.equal(td["robot", "observation"][0, 0], td["robot", "observation"][1, 0])
    finally:
        env.close()


def test_failed_robots_are_masked():
    env = torchrl_env(area="cross", n_robots=3, max_cycles=4, failures={"robot_1": 0.15}, use_mask=True, seed=0)
    check_env_specs(env)
    td = env.rollout(8, break_when_any_done=False)
    mask = td["next", "robot", "mask"]
    # robot_1 fails in step 2 and is masked from then to the episode's end; every agent
    # leaves the PettingZoo env at the end (PettingZoo's convention), so the last step masks all
    assert mask[:4].tolist() == [[True, True, True], [True, False, True], [True, False, True], [False] * 3]
    assert torch.equal(mask[4:], mask[:4])
    assert td["next", "done"].squeeze(-1).tolist() == [False, False, False, True] * 2


def test_helper_refuses_what_the_wrapper_cannot_take():
    with pytest.raises(ValueError, match="use_mask=True"):
        torchrl_env(**TINY, failures={"robot_1": 0.1})
    with pytest.raises(ValueError, match="flat"):
        torchrl_env(**TINY, info_metrics=True)
    with pytest.raises(TypeError, match="use_mask"):
        torchrl_env(**TINY, use_mask="yes")


def _example():
    spec = importlib.util.spec_from_file_location("torchrl_mappo", ROOT / "examples" / "torchrl_mappo.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("flags, message", [
    (["--map-repeats", "0"], "--map-repeats must be at least 1"),
    (["--map-repeats", "-1"], "--map-repeats must be at least 1"),
    (["--map-size", "170", "150"], "--map-size LO HI needs"),
    (["--map-size", "-5", "3"], "--map-size LO HI needs"),
    (["--map-size", "0", "3"], "--map-size LO HI needs"),
    (["--map-size", "5", "inf"], "--map-size LO HI needs"),
    (["--val-map-size", "170", "150"], "--val-map-size LO HI needs"),
    (["--val-map-size", "nan", "150"], "--val-map-size LO HI needs"),
    (["--val-maps", "-1"], "--val-maps must be >= 0"),
    (["--coverage-goal", "0"], "--coverage-goal must be a fraction"),
    (["--coverage-goal", "1.5"], "--coverage-goal must be a fraction"),
    (["--coverage-goal", "nan"], "--coverage-goal must be a fraction"),
])
def test_mappo_flags_are_checked_before_any_work(flags, message, capsys, monkeypatch):
    mappo = _example()

    def no_work(*args, **kwargs):
        raise AssertionError("work started before the flags were checked")

    monkeypatch.setattr(mappo, "train", no_work)
    monkeypatch.setattr(mappo, "validate", no_work)
    with pytest.raises(SystemExit) as exc:
        mappo.main(["--frames", "240", *flags])
    assert exc.value.code == 2  # argparse's usage error
    assert message in capsys.readouterr().err


def test_validate_ends_an_episode_whose_robots_end_differently():
    """A failed robot ends terminated, the others truncated: validate's loop still ends, a miss."""
    from baselines.torchrl_policy import make_actor

    mappo = _example()
    kw = {"n_robots": 2, "dt": 0.25, "obs_blocks": ["position", "velocity", "heading"],
          "failures": {"robot_1": 0.3}}
    dim = SweepEnv(area="cross", **kw).observation_space("robot_0").shape[0]
    torch.manual_seed(0)
    res = mappo.validate(make_actor(dim, 8, 1), kw, n_maps=2, max_steps=4)
    assert res["val_missed"] == 2
    assert res["val_times"] == [4 * 0.25, 4 * 0.25]


def test_mappo_loop_learns_and_the_harness_scores_its_actor(tmp_path):
    from baselines.episode import RunSpec, run_episode
    from baselines.torchrl_policy import TorchRLPolicy, load_actor, make_actor

    mappo = _example()
    model = tmp_path / "mappo.pt"
    out = mappo.main(["--frames", "240", "--frames-per-batch", "120", "--minibatch", "60", "--epochs", "1",
                      "--max-cycles", "20", "--robots", "2", "--area", "cross", "--hidden", "16", "--save", str(model),
                      "--curve", str(tmp_path / "curve.json"), "--png", str(tmp_path / "curve.png"), "--quiet"])
    assert out["frames"] == 240 and len(out["curve"]) == 2
    assert [p["episodes"] for p in out["curve"]] == [6, 6]  # 120 frames = 6 episodes of 20 steps
    assert all(0 < p["coverage"] <= 1 for p in out["curve"])
    assert json.loads((tmp_path / "curve.json").read_text())["curve"] == out["curve"]
    assert (tmp_path / "curve.png").stat().st_size > 0
    actor, info = load_actor(model)
    assert info["meta"]["frames"] == 240 and info["hidden"] == 16
    # the loop changed the weights (a fresh actor of the same seed differs from the trained one)
    torch.manual_seed(0)
    fresh = make_actor(info["obs_dim"], 16, 2)
    assert any(not torch.equal(a, b) for a, b in zip(fresh.parameters(), actor.parameters(), strict=True))
    rec = run_episode(RunSpec("torchrl", "l_room", n_robots=3, seed=0, max_time=3.0,
                              policy_kwargs={"model": str(model)}))
    assert rec["status"] == "ok" and rec["policy"] == "torchrl" and 0 < rec["coverage"] < 1
    # deterministic: the same seed gives the same record
    again = run_episode(RunSpec("torchrl", "l_room", n_robots=3, seed=0, max_time=3.0,
                                policy_kwargs={"model": str(model)}))
    assert again["coverage"] == rec["coverage"] and again["path_length_max"] == rec["path_length_max"]
    # an actor object works as well as its file
    assert TorchRLPolicy(actor).act({"robot_0": np.zeros(info["obs_dim"], np.float32)})["robot_0"].shape == (2,)


def test_torchrl_policy_checks_its_model(tmp_path):
    from baselines.torchrl_policy import TorchRLPolicy, make_actor, save_actor

    with pytest.raises(ValueError, match="no TorchRL model file"):
        TorchRLPolicy(tmp_path / "missing.pt")
    (tmp_path / "junk.pt").write_text("not a model")
    with pytest.raises(ValueError, match="not a saved TorchRL actor"):
        TorchRLPolicy(tmp_path / "junk.pt")
    torch.save({"weights": 1}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="format"):
        TorchRLPolicy(tmp_path / "other.pt")
    with pytest.raises(TypeError, match="TensorDict module"):
        TorchRLPolicy(torch.nn.Linear(3, 2))
    save_actor(tmp_path / "small.pt", make_actor(7, 8, 1), obs_dim=7, hidden=8, depth=1)
    policy = TorchRLPolicy(tmp_path / "small.pt")
    env = SweepEnv(**TINY)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"expects \(7,\)"):
        policy.reset(env, seed=0)


def test_sweep_compare_scores_a_torchrl_model(tmp_path, capsys):
    from baselines.compare import main
    from baselines.torchrl_policy import make_actor, save_actor

    env = SweepEnv(**TINY)
    dim = env.observation_space("robot_0").shape[0]
    torch.manual_seed(0)
    save_actor(tmp_path / "m.pt", make_actor(dim, 16, 1), obs_dim=dim, hidden=16, depth=1)
    js = tmp_path / "runs.json"
    code = main(["--map", "cross", "--robots", "2", "--seeds", "1", "--max-time", "2", "--processes", "1",
                 "--policies", "torchrl", "bounce", "--torchrl-model", str(tmp_path / "m.pt"), "--json", str(js),
                 "--quiet"])
    assert code == 0
    recs = json.loads(js.read_text())
    assert [r["policy"] for r in recs] == ["torchrl", "bounce"] and all(r["status"] == "ok" for r in recs)
    assert "torchrl" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["--map", "cross", "--policies", "torchrl"])
    assert "--torchrl-model" in capsys.readouterr().err


def test_torchrl_policy_adds_the_coverage_map_block_a_model_was_trained_with(tmp_path):
    from baselines.torchrl_policy import TorchRLPolicy, make_actor, save_actor
    from sweep_env.observations import OBS_BLOCKS

    blocks = [*OBS_BLOCKS, "coverage_map"]
    with_block = SweepEnv(**TINY, obs_blocks=blocks, coverage_grid=3)
    plain = SweepEnv(**TINY)
    dim = with_block.observation_space("robot_0").shape[0]
    assert dim == plain.observation_space("robot_0").shape[0] + 11
    torch.manual_seed(0)
    save_actor(tmp_path / "m.pt", make_actor(dim, 16, 1), obs_dim=dim, hidden=16, depth=1,
               env_kwargs={"obs_blocks": blocks, "coverage_grid": 3})
    policy = TorchRLPolicy(tmp_path / "m.pt")
    obs_b, _ = with_block.reset(seed=2)
    obs_p, _ = plain.reset(seed=2)
    for _ in range(3):
        policy.reset(with_block)
        act_b = policy.act(obs_b)
        policy.reset(plain)  # the harness's environment: the policy appends the block
        act_p = policy.act(obs_p)
        for a in act_b:
            np.testing.assert_array_equal(act_b[a], act_p[a])
        obs_b, *_ = with_block.step(act_b)
        obs_p, *_ = plain.step(act_p)
    # a model of another size is still refused
    save_actor(tmp_path / "w.pt", make_actor(dim + 1, 16, 1), obs_dim=dim + 1, hidden=16, depth=1,
               env_kwargs={"obs_blocks": blocks, "coverage_grid": 3})
    with pytest.raises(ValueError, match="expects"):
        TorchRLPolicy(tmp_path / "w.pt").reset(plain)


def test_init_widens_a_saved_actor_to_a_longer_observation_acting_the_same(tmp_path):
    from tensordict import TensorDict
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from baselines.torchrl_policy import make_actor, save_actor

    mappo = _example()
    torch.manual_seed(1)
    old = make_actor(7, 16, 2)
    save_actor(tmp_path / "old.pt", old, obs_dim=7, hidden=16, depth=2, frames=100, minutes=1.0,
               curve=[{"frames": 100, "coverage": 0.5}])
    new = make_actor(10, 16, 2)
    mappo.widen_from(new, tmp_path / "old.pt", 10)
    x = torch.rand(4, 10)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        a = old(TensorDict({("robot", "observation"): x[:, :7]}, [4]))["robot", "action"]
        b = new(TensorDict({("robot", "observation"): x}, [4]))["robot", "action"]
    assert torch.equal(a, b)
    with pytest.raises(SystemExit, match="--hidden"):
        mappo.widen_from(make_actor(10, 8, 2), tmp_path / "old.pt", 10)
    with pytest.raises(SystemExit, match="does not fit"):
        mappo.widen_from(make_actor(5, 16, 2), tmp_path / "old.pt", 5)


def test_init_widens_a_saved_actor_to_stacked_frames_acting_on_the_newest(tmp_path):
    from tensordict import TensorDict
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from baselines.torchrl_policy import load_actor, make_actor, save_actor

    mappo = _example()
    torch.manual_seed(1)
    old = make_actor(7, 16, 2)
    save_actor(tmp_path / "old.pt", old, obs_dim=7, hidden=16, depth=2)
    new = make_actor(20, 16, 2)  # two frames of 10 (the old 7 inputs and 3 new ones)
    mappo.widen_from(new, tmp_path / "old.pt", 20, frame_stack=2)
    x = torch.rand(4, 20)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        a = old(TensorDict({("robot", "observation"): x[:, 10:17]}, [4]))["robot", "action"]
        b = new(TensorDict({("robot", "observation"): x}, [4]))["robot", "action"]
    assert torch.equal(a, b)
    save_actor(tmp_path / "new.pt", new, obs_dim=20, hidden=16, depth=2, frame_stack=2)
    assert load_actor(tmp_path / "new.pt")[1]["frame_stack"] == 2
    with pytest.raises(SystemExit, match="frame-stacked"):
        mappo.widen_from(make_actor(40, 16, 2), tmp_path / "new.pt", 40, frame_stack=2)
    with pytest.raises(ValueError, match="frame_stack"):
        save_actor(tmp_path / "odd.pt", make_actor(7, 16, 2), obs_dim=7, hidden=16, depth=2, frame_stack=2)


def test_stacked_frames_in_training_and_in_the_harness_are_the_same(tmp_path):
    """CatFrames in the example and TorchRLPolicy's own stack: last K observations, oldest first, the first repeated."""
    from tensordict import TensorDict
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from baselines.torchrl_policy import TorchRLPolicy, make_actor, save_actor
    from sweep_env import torchrl_env

    mappo = _example()
    env = mappo.stacked(torchrl_env(**{**TINY, "max_cycles": 4}, seed=0), 3)
    td = env.rollout(9, break_when_any_done=False)
    obs = td["robot", "observation"]  # (9, robots, 3 * d)
    d = obs.shape[-1] // 3
    plain = obs[..., 2 * d:]  # the newest frame: the environment's own observation
    starts = [0, 4, 8]  # episodes of 4 steps, auto-reset
    for t in range(9):
        s = max(u for u in starts if u <= t)
        want = torch.cat([plain[max(s, t - 2)], plain[max(s, t - 1)], plain[t]], dim=-1)
        assert torch.equal(obs[t], want), t
    # the harness policy stacks the same way
    sweep = SweepEnv(**TINY)
    dim = sweep.observation_space("robot_0").shape[0]
    torch.manual_seed(0)
    actor = make_actor(3 * dim, 16, 1)
    save_actor(tmp_path / "s.pt", actor, obs_dim=3 * dim, hidden=16, depth=1, frame_stack=3)
    policy = TorchRLPolicy(tmp_path / "s.pt")
    for episode in range(2):
        o, _ = sweep.reset(seed=episode)
        policy.reset(sweep)
        past = []
        for _ in range(3):
            past = [o] * 3 if not past else [*past[1:], o]
            rows = torch.as_tensor(np.stack([np.concatenate([p[a] for p in past]) for a in sorted(o)]))
            with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
                want = actor(TensorDict({("robot", "observation"): rows}, [len(o)]))["robot", "action"].numpy()
            got = policy.act(o)
            np.testing.assert_array_equal(np.stack([got[a] for a in sorted(o)]), want)
            o, *_ = sweep.step(got)


def test_mappo_with_stacked_frames_and_finishing_rewards_is_scored_by_the_harness(tmp_path):
    from baselines.episode import RunSpec, run_episode
    from baselines.torchrl_policy import load_actor

    mappo = _example()
    model = tmp_path / "fs.pt"
    out = mappo.main(["--frames", "120", "--frames-per-batch", "120", "--minibatch", "60", "--epochs", "1",
                      "--max-cycles", "20", "--robots", "2", "--area", "cross", "--hidden", "16", "--frame-stack", "2",
                      "--scarcity-cap", "10", "--milestone-bonus", "0.1", "--time-penalty", "0.001",
                      "--save", str(model), "--quiet"])
    assert out["frames"] == 120
    _, info = load_actor(model)
    assert info["frame_stack"] == 2 and info["meta"]["env_kwargs"]["scarcity_cap"] == 10
    rec = run_episode(RunSpec("torchrl", "l_room", n_robots=3, seed=0, max_time=2.0,
                              policy_kwargs={"model": str(model)}))
    assert rec["status"] == "ok" and 0 < rec["coverage"] < 1


def test_lean_collector_gives_the_collectors_batch_through_episode_ends():
    """Same seed and (deterministic) actor: LeanCollector's batch equals Collector's on the wrapper, key by key."""
    from torchrl.collectors import Collector
    from torchrl.envs.utils import ExplorationType

    from baselines.torchrl_policy import make_actor
    from sweep_env import torchrl_env

    mappo = _example()
    kw = {"area": "random", "n_robots": 3, "dt": 0.25, "max_cycles": 7, "robot_sets": False,
          "obs_blocks": ["position", "velocity", "heading", "neighbors", "rays", "patch", "coverage_map"],
          "coverage_grid": 4, "time_penalty": 0.001, "scarcity_cap": 5.0}
    env = torchrl_env(seed=3, **kw)
    torch.manual_seed(0)
    actor = make_actor(env.observation_spec["robot", "observation"].shape[-1], 16, 1)
    det = ExplorationType.DETERMINISTIC
    collector = Collector(env, actor, frames_per_batch=20, total_frames=20, exploration_type=det)
    ref = next(iter(collector))
    collector.shutdown()
    lean = mappo.LeanCollector(1, kw, 3, actor, 20, 20, exploration_type=det)
    # the wrapper's first seeded reset is followed by the collector's own, unseeded one
    lean.obs[0] = lean._rows(lean.envs[0].reset()[0])
    got = next(iter(lean))[0]
    assert int(ref["next", "done"].sum()) == 2  # two episode ends (7 steps each) in the 20 frames
    keys = set(got.keys(True, True))
    assert keys <= set(ref.keys(True, True))
    assert {("robot", "observation"), "state", ("robot", "action"), ("robot", "action_log_prob"),
            ("next", "robot", "reward"), ("next", "robot", "terminated"), ("next", "robot", "done"),
            ("next", "state"), ("next", "done"), ("next", "robot", "info", "metric_coverage")} <= keys
    for key in keys:
        a, b = ref[key], got[key]
        assert a.shape == b.shape and a.dtype == b.dtype, key
        assert torch.equal(a.isnan(), b.isnan()) if a.is_floating_point() else True, key
        assert torch.equal(torch.nan_to_num(a), torch.nan_to_num(b)), key


def test_lean_training_with_the_coverage_goal_validates_and_keeps_checkpoints(tmp_path):
    from baselines.torchrl_policy import load_actor

    mappo = _example()
    model = tmp_path / "lean.pt"
    out = mappo.main(["--frames", "240", "--frames-per-batch", "120", "--minibatch", "60", "--epochs", "1",
                      "--max-cycles", "20", "--robots", "2", "--area", "cross", "--hidden", "16",
                      "--collector", "lean", "--envs", "2", "--clip", "separate", "--coverage-goal", "0.9",
                      "--checkpoint-every", "1", "--val-maps", "1", "--keep-checkpoints", "--save", str(model),
                      "--quiet"])
    assert out["frames"] == 240 and [p["episodes"] for p in out["curve"]] == [6, 6]  # 2 copies x 3 of 20 steps
    assert all(0 < p["coverage"] <= 1 for p in out["curve"])
    # validation: 90 % or 800 steps (200 s at dt 0.25) on one procedural map
    assert all(0 < p["val_t90"] <= 200.0 and p["val_missed"] in (0, 1) for p in out["curve"])
    assert sorted(f.name for f in tmp_path.glob("lean.*.pt")) == ["lean.120.pt", "lean.240.pt"]
    _, info = load_actor(model)
    assert info["meta"]["env_kwargs"]["coverage_goal"] == 0.9
    # --validate: a saved actor on held-out procedural maps of a size, the same figures twice
    argv = ["--validate", str(model), "--val-maps", "1", "--val-map-size", "150", "160", "--quiet"]
    first = mappo.main(argv)["validation"][str(model)]
    assert first == mappo.main(argv)["validation"][str(model)]
    assert len(first["val_times"]) == 1 and 0 < first["val_t90"] <= 200.0
    with pytest.raises(SystemExit, match="frame"):
        mappo.main(["--frames", "20", "--frames-per-batch", "20", "--minibatch", "20", "--collector", "lean",
                    "--frame-stack", "2", "--quiet"])


def test_lean_collector_map_size_draws_procedural_maps_of_that_size():
    from baselines.torchrl_policy import make_actor

    mappo = _example()
    kw = {"area": "random", "n_robots": 2, "max_cycles": 2, "robot_sets": False}
    actor = make_actor(mappo.SweepEnv(**kw).observation_space("robot_0").shape[0], 8, 1)
    lean = mappo.LeanCollector(2, kw, 0, actor, 8, 8, map_size=(150.0, 170.0))
    next(iter(lean))  # 4 steps of 2-step episodes: each copy drew 3 maps
    for env in lean.envs:
        x0, y0, x1, y1 = env.area.bounds
        assert 150.0 <= x1 - x0 <= 170.0 and 150.0 <= y1 - y0 <= 170.0
    assert not lean.envs[0].area.equals(lean.envs[1].area)
    # map_repeats=2: the second episode runs on the first one's map, the third on a new one
    twice = mappo.LeanCollector(1, kw, 0, actor, 2, 6, map_size=(150.0, 170.0), map_repeats=2)
    batches, areas = iter(twice), []
    for _ in range(3):
        areas.append(twice.envs[0].area)
        next(batches)
    assert areas[1].equals(areas[0]) and not areas[2].equals(areas[1])
    with pytest.raises(SystemExit, match="random"):
        mappo.LeanCollector(1, dict(kw, area="cross"), 0, actor, 8, 8, map_size=(150.0, 170.0))
