"""PettingZoo API conformance, arguments, spaces, reset options and the rollout example."""

from __future__ import annotations

import importlib.util
import math
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, render_test
from pettingzoo.test.state_test import state_test
from shapely.geometry import box

import sweep_env
from sweep_env import sweep_v0
from sweep_env.observations import OBS_BLOCKS

ROOT = Path(__file__).resolve().parents[1]
HAS_RENDER = importlib.util.find_spec("sweep_env.render") is not None
HAS_PROCGEN = importlib.util.find_spec("sweep_env.procgen") is not None

pytestmark = pytest.mark.filterwarnings("ignore:.*observation space value is.*infinity")


def test_parallel_api():
    parallel_api_test(sweep_env.parallel_env(max_cycles=40), num_cycles=60)


def test_aec_api():
    api_test(sweep_env.env(max_cycles=40), num_cycles=40)


def test_max_cycles():
    max_cycles_test(sweep_v0)


@pytest.mark.filterwarnings("ignore:.*state space value is.*infinity")
def test_state():
    state_test(sweep_env.env(max_cycles=10), sweep_env.parallel_env(max_cycles=10))
    env = sweep_env.parallel_env(n_robots=3)
    env.reset(seed=0)
    s = env.state()
    assert env.state_space.contains(s)
    obs = env.unwrapped._obs
    assert np.array_equal(s, obs.reshape(-1))


@pytest.mark.skipif(not HAS_RENDER, reason="sweep_env.render is not available")
def test_render():
    render_test(lambda render_mode=None: sweep_env.env(render_mode=render_mode, max_cycles=5))
    env = sweep_env.parallel_env(render_mode="rgb_array", n_robots=2)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    env.close()


def test_package_names_are_the_constructors():
    assert callable(sweep_env.env) and callable(sweep_env.parallel_env)
    assert sweep_env.SweepEnv is sweep_v0.SweepEnv


def test_registry():
    import pettingzoo

    if not hasattr(pettingzoo, "register"):
        pytest.skip("this PettingZoo has no registry")
    par = pettingzoo.make("parallel", sweep_v0.ENV_ID, n_robots=2)
    assert isinstance(par, sweep_env.SweepEnv) and par.possible_agents == ["robot_0", "robot_1"]
    aec = pettingzoo.make("aec", sweep_v0.ENV_ID, n_robots=2)
    assert aec.unwrapped.possible_agents == ["robot_0", "robot_1"]


def test_metadata_and_cached_spaces():
    env = sweep_env.parallel_env(n_robots=3)
    assert env.metadata["name"] == "sweep_v0"
    assert env.metadata["is_parallelizable"] is True
    assert set(env.metadata["render_modes"]) == {"human", "rgb_array"}
    assert env.possible_agents == ["robot_0", "robot_1", "robot_2"]
    for a in env.possible_agents:
        assert env.observation_space(a) is env.observation_space(a)
        assert env.action_space(a) is env.action_space(a)
        assert env.action_space(a).dtype == np.float32
        assert env.observation_space(a).dtype == np.float32
    layout = env.unwrapped.observation_layout
    assert list(layout) == list(OBS_BLOCKS)
    # 2 + 2 + 2 + 3*2 + 16 + 81 = 109, blocks tile the vector without gaps
    assert env.observation_space("robot_0").shape == (109,)
    stops = [(s.start, s.stop) for s in layout.values()]
    assert stops[0][0] == 0 and stops[-1][1] == 109
    assert all(a[1] == b[0] for a, b in zip(stops[:-1], stops[1:], strict=True))


def test_pickle_roundtrip():
    env = sweep_env.parallel_env(n_robots=2, sweep_radius=10.0, max_cycles=7)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.sweep_radius == 10.0 and clone.max_cycles == 7
    a, _ = env.reset(seed=3)
    b, _ = clone.reset(seed=3)
    assert all(np.array_equal(a[k], b[k]) for k in a)


def test_infos_and_readonly_properties():
    env = sweep_env.parallel_env(n_robots=2)
    obs, infos = env.reset(seed=1)
    u = env.unwrapped
    assert u.positions.shape == (2, 2) and u.headings.shape == (2,)
    for i, a in enumerate(env.agents):
        assert infos[a]["position"] == tuple(u.positions[i])
    actions = {a: np.array([0.5, 0.0], dtype=np.float32) for a in env.agents}
    obs, rew, term, trunc, infos = env.step(actions)
    for i, a in enumerate(env.possible_agents):
        assert set(infos[a]) >= {"position", "heading", "new_area", "collided"}
        assert infos[a]["position"] == tuple(u.positions[i])
        assert env.observation_space(a).contains(obs[a])
    assert u.bounds == (0.0, 0.0, 200.0, 200.0)
    assert u.robot_radius == pytest.approx(0.6 * 15.0)
    assert u.kinematics == "omni" and u.dt == 0.1 and u.max_speed == 20.0
    with pytest.raises(AttributeError):
        u.positions = np.zeros((2, 2))
    # the position block is the centre mapped from the bounds to [-1, 1]
    pos = obs["robot_0"][u.observation_layout["position"]]
    assert np.allclose(pos, u.positions[0] / 100.0 - 1.0, atol=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "exc", "words"),
    [
        ({"n_robots": 0}, ValueError, "n_robots"),
        ({"n_robots": 2.5}, TypeError, "n_robots"),
        ({"sweep_radius": -1.0}, ValueError, "sweep_radius"),
        ({"sweep_radius": float("nan")}, ValueError, "sweep_radius"),
        ({"robot_radius": 20.0}, ValueError, "robot_radius"),
        ({"max_speed": 0.0}, ValueError, "max_speed"),
        ({"dt": "0.1"}, TypeError, "dt"),
        ({"max_cycles": 0}, ValueError, "max_cycles"),
        ({"coverage_goal": 1.5}, ValueError, "coverage_goal"),
        ({"kinematics": "tank"}, ValueError, "kinematics"),
        ({"team_ratio": 2.0}, ValueError, "team_ratio"),
        ({"overlap_weight": -1.0}, ValueError, "overlap_weight"),
        ({"obs_blocks": ("position", "sonar")}, ValueError, "sonar"),
        ({"obs_blocks": ()}, ValueError, "obs_blocks"),
        ({"n_rays": -1}, ValueError, "n_rays"),
        ({"patch_size": 0}, ValueError, "patch_size"),
        ({"render_mode": "ascii"}, ValueError, "render_mode"),
        ({"robot_sets": "no"}, TypeError, "robot_sets"),
        ({"area": "atlantis"}, ValueError, "unknown map"),
        ({"area": 42}, TypeError, "work area"),
        ({"area": box(0, 0, 20, 20), "sweep_radius": 15.0}, ValueError, "sweep_radius"),
    ],
)
def test_bad_arguments(kwargs, exc, words):
    with pytest.raises(exc, match=words):
        sweep_env.parallel_env(**kwargs)


def test_bad_actions():
    env = sweep_env.parallel_env(n_robots=2)
    env.reset(seed=0)
    good = np.zeros(2, dtype=np.float32)
    with pytest.raises(ValueError, match="robot_1"):
        env.step({"robot_0": good, "robot_1": np.array([np.nan, 0.0])})
    with pytest.raises(ValueError, match="robot_0"):
        env.step({"robot_0": np.array([np.inf, 0.0]), "robot_1": good})
    with pytest.raises(ValueError, match="missing"):
        env.step({"robot_0": good})
    with pytest.raises(ValueError, match="shape"):
        env.step({"robot_0": np.zeros(3), "robot_1": good})


def test_out_of_box_actions_are_clipped_and_norm_capped():
    env = sweep_env.parallel_env(n_robots=1, area=box(0, 0, 300, 300))
    env.reset(seed=0, options={"start_positions": {"robot_0": (150.0, 150.0)}})
    _, _, _, _, infos = env.step({"robot_0": np.array([5.0, 5.0], dtype=np.float32)})
    x, y = infos["robot_0"]["position"]
    # clipped to (1, 1), then the norm capped at 1: max_speed*dt = 2 along the diagonal
    assert math.hypot(x - 150.0, y - 150.0) == pytest.approx(2.0, rel=1e-9)
    assert x - 150.0 == pytest.approx(y - 150.0, rel=1e-9)
    assert env.unwrapped.headings[0] == pytest.approx(math.pi / 4)


def test_reset_options():
    env = sweep_env.parallel_env(n_robots=2)
    starts = {"robot_0": (20.0, 20.0), "robot_1": (180.0, 180.0)}
    _, infos = env.reset(seed=0, options={"start_positions": starts,
                                          "start_headings": {"robot_1": 1.0}})
    assert infos["robot_0"]["position"] == (20.0, 20.0)
    assert infos["robot_1"]["heading"] == 1.0
    with pytest.raises(ValueError, match="outside the robot's free space"):
        env.reset(options={"start_positions": {"robot_0": (2.0, 2.0)}})
    with pytest.raises(ValueError, match="outside the robot's free space"):
        env.reset(options={"start_positions": {"robot_0": (120.0, 75.0)}})  # in the square
    with pytest.raises(ValueError, match="overlap"):
        env.reset(options={"start_positions": {"robot_0": (50.0, 50.0), "robot_1": (55.0, 50.0)}})
    with pytest.raises(ValueError, match="unknown agent"):
        env.reset(options={"start_positions": {"robot_7": (50.0, 50.0)}})
    env.reset(options={"area": box(0, 0, 100, 50)})
    assert env.unwrapped.bounds == (0.0, 0.0, 100.0, 50.0)
    env.reset(seed=1)  # the new area stays
    assert env.unwrapped.bounds == (0.0, 0.0, 100.0, 50.0)


def test_default_starts_are_seeded_feasible_and_apart():
    env = sweep_env.parallel_env(n_robots=8)
    _, a = env.reset(seed=5)
    _, b = env.reset(seed=5)
    _, c = env.reset(seed=6)
    assert a == b and a != c
    pos = env.unwrapped.positions
    import shapely

    assert shapely.contains_xy(env.unwrapped.body_free_space, pos[:, 0], pos[:, 1]).all()
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    assert d[~np.eye(8, dtype=bool)].min() >= 2 * env.unwrapped.robot_radius


def test_too_many_robots_is_a_clear_error():
    env = sweep_env.parallel_env(n_robots=40, area=box(0, 0, 60, 60), sweep_radius=10.0)
    with pytest.raises(ValueError, match="could not place 40 robots"):
        env.reset(seed=0)


@pytest.mark.skipif(not HAS_PROCGEN, reason="sweep_env.procgen is not available")
def test_random_area_changes_with_the_seed():
    env = sweep_env.parallel_env(area="random", n_robots=2, max_cycles=3)
    env.reset(seed=0)
    a = env.unwrapped.area
    env.reset(seed=0)
    assert env.unwrapped.area.equals_exact(a, tolerance=0.0)
    env.reset(seed=1)
    assert not env.unwrapped.area.equals_exact(a, tolerance=0.0)
    while env.agents:
        env.step({ag: env.action_space(ag).sample() for ag in env.agents})


def test_step_after_end_is_an_error():
    env = sweep_env.parallel_env(n_robots=1, max_cycles=1)
    env.reset(seed=0)
    _, _, _, trunc, infos = env.step({"robot_0": np.zeros(2, dtype=np.float32)})
    assert trunc == {"robot_0": True} and "metrics" in infos["robot_0"]
    assert env.agents == []
    with pytest.raises(RuntimeError, match="reset"):
        env.step({"robot_0": np.zeros(2, dtype=np.float32)})


def test_rollout_example(tmp_path):
    gif = tmp_path / "rollout.gif"
    cmd = [sys.executable, str(ROOT / "examples" / "random_rollout.py"), "--steps", "6",
           "--robots", "2", "--gif", str(gif)]
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT,
                         env={"SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg",
                              "PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr
    assert '"coverage"' in out.stdout and '"time": 0.6' in out.stdout
    if HAS_RENDER and importlib.util.find_spec("pygame") is not None:
        assert gif.exists() and gif.stat().st_size > 0


@pytest.mark.parametrize("area", ["kurabayashi1996", "random"])
def test_failed_reset_ends_the_episode_cleanly(area):
    env = sweep_env.parallel_env(area=area, n_robots=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="start_positions"):
        env.reset(seed=0, options={"start_positions": {"robot_0": (50.0, 50.0), "robot_1": (51.0, 50.0)}})
    with pytest.raises(RuntimeError, match="call reset"):
        env.step({a: np.zeros(2, np.float32) for a in env.possible_agents})
    obs, _ = env.reset(seed=0)  # and a good reset works again
    assert sorted(obs) == ["robot_0", "robot_1"]
