"""PettingZoo API conformance, arguments, spaces, reset options and the rollout example."""

from __future__ import annotations

import importlib.util
import math
import os
import pickle
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, render_test
from pettingzoo.test.state_test import state_test
from shapely.geometry import box

import sweep_env
from sweep_env import sweep_v0
from sweep_env.observations import OBS_BLOCKS, VELOCITY_BOUND
from sweep_env.physics import MAX_SUBSTEPS

ROOT = Path(__file__).resolve().parents[1]

# PettingZoo's checks warn about unbounded spaces: every block is bounded, so such a warning fails.
pytestmark = pytest.mark.filterwarnings("error:.*space value is.*infinity")


def test_parallel_api():
    parallel_api_test(sweep_env.parallel_env(max_cycles=40), num_cycles=60)


def test_aec_api():
    api_test(sweep_env.env(max_cycles=40), num_cycles=40)


def test_max_cycles():
    max_cycles_test(sweep_v0)


def test_state():
    state_test(sweep_env.env(max_cycles=10), sweep_env.parallel_env(max_cycles=10))
    env = sweep_env.parallel_env(n_robots=3)
    env.reset(seed=0)
    s = env.state()
    assert env.state_space.contains(s)
    obs = env.unwrapped._obs
    assert np.array_equal(s, obs.reshape(-1))


def test_spaces_are_bounded_and_the_velocity_block_clipped():
    env = sweep_env.parallel_env(n_robots=2)
    for space in (env.observation_space("robot_0"), env.state_space):
        assert np.isfinite(space.low).all() and np.isfinite(space.high).all()
    vel = env.unwrapped.observation_layout["velocity"]
    space = env.observation_space("robot_0")
    assert space.low[vel].tolist() == [-VELOCITY_BOUND] * 2 and space.high[vel].tolist() == [VELOCITY_BOUND] * 2
    env.reset(seed=0, options={"start_positions": {"robot_0": (40.0, 40.0), "robot_1": (160.0, 40.0)}})
    obs, *_ = env.step({"robot_0": np.array([1.0, 0.0], np.float32), "robot_1": np.array([0.0, 0.6], np.float32)})
    assert obs["robot_0"][vel] == pytest.approx([1.0, 0.0], abs=1e-6)  # achieved / max_speed
    assert obs["robot_1"][vel] == pytest.approx([0.0, 0.6], abs=1e-6)
    # A robot shoved faster than twice max_speed (no contact in a test does it reliably,
    # so the achieved velocity is set directly) reads the bound, inside the space.
    u = env.unwrapped
    u._vel = np.array([[10.0 * u.max_speed, -3.0 * u.max_speed], [0.5 * u.max_speed, 0.0]])
    seen = u._observe()
    assert seen[0, vel].tolist() == [VELOCITY_BOUND, -VELOCITY_BOUND]
    assert seen[1, vel].tolist() == [0.5, 0.0]
    assert all(space.contains(row) for row in seen)


def test_render():
    pytest.importorskip("pygame")
    render_test(lambda render_mode=None: sweep_env.env(render_mode=render_mode, max_cycles=5))
    env = sweep_env.parallel_env(render_mode="rgb_array", n_robots=2)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    env.close()


def test_package_names_are_the_constructors():
    assert callable(sweep_env.env) and callable(sweep_env.parallel_env)
    assert sweep_env.SweepEnv is sweep_v0.SweepEnv


def test_human_mode_draws_in_reset_and_step(monkeypatch):
    pygame = pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    kw = dict(n_robots=2, max_cycles=3, dt=0.01)  # render_fps = 100: the window paces quickly
    human = sweep_env.parallel_env(render_mode="human", **kw)
    frames = sweep_env.parallel_env(render_mode="rgb_array", **kw)
    assert human.metadata["render_fps"] == pytest.approx(100.0)
    drawn = []
    real_render = human.render
    monkeypatch.setattr(human, "render", lambda: drawn.append(real_render()))

    def window():
        return np.transpose(pygame.surfarray.array3d(pygame.display.get_surface()), (1, 0, 2))

    human.reset(seed=4)
    frames.reset(seed=4)
    assert drawn == [None]  # reset() drew the first frame, without a render() call by the user
    assert np.array_equal(window(), frames.render())
    for a, b in zip(human.possible_agents, frames.possible_agents, strict=True):
        human.action_space(a).seed(1)
        frames.action_space(b).seed(1)
    while human.agents:
        human.step({a: human.action_space(a).sample() for a in human.agents})
        frames.step({a: frames.action_space(a).sample() for a in frames.agents})
        assert np.array_equal(window(), frames.render())  # step() drew the new state
    assert drawn == [None] * 4
    human.close()
    frames.close()


def test_registry_makes_both_forms():
    import pettingzoo

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # make() warns when the entry point gives the wrong type
        par = pettingzoo.make("parallel", sweep_v0.ENV_ID, n_robots=2)
        aec = pettingzoo.make("aec", sweep_v0.ENV_ID, n_robots=2)
    assert isinstance(par, sweep_env.SweepEnv) and par.possible_agents == ["robot_0", "robot_1"]
    assert isinstance(aec, pettingzoo.AECEnv)
    assert aec.unwrapped.possible_agents == ["robot_0", "robot_1"]
    assert pettingzoo.spec("parallel", sweep_v0.ENV_ID).entry_point == "sweep_env.sweep_v0:parallel_env"
    assert pettingzoo.spec("aec", sweep_v0.ENV_ID).entry_point == "sweep_env.sweep_v0:env"
    par.reset(seed=0)
    aec.reset(seed=0)
    assert aec.agent_selection == "robot_0"


def test_importing_the_package_registers_it():
    # a fresh interpreter: nothing but `import sweep_env` put the id in the registry
    code = ("import pettingzoo, sweep_env; "
            "env = pettingzoo.make('parallel', 'coopsweep/sweep-v0', n_robots=3, max_cycles=2); "
            "obs, _ = env.reset(seed=0); "
            "print(type(env).__name__, sorted(obs), env.max_cycles)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["SweepEnv", "['robot_0',", "'robot_1',", "'robot_2']", "2"]


def test_a_failed_registration_is_an_import_error(monkeypatch):
    import pettingzoo

    sweep_v0._register()  # again: the same entry points, nothing changes
    assert pettingzoo.spec("parallel", sweep_v0.ENV_ID).entry_point == "sweep_env.sweep_v0:parallel_env"
    monkeypatch.setitem(pettingzoo.aec_registry, sweep_v0.ENV_ID,
                        pettingzoo.EnvSpec(sweep_v0.ENV_ID, entry_point="elsewhere:env"))
    with pytest.raises(ImportError, match="already has 'coopsweep/sweep-v0' for 'elsewhere:env'"):
        sweep_v0._register()
    monkeypatch.delattr(pettingzoo, "register")
    with pytest.raises(ImportError, match=r"pettingzoo>=1\.28"):
        sweep_v0._register()


def test_render_fps_follows_dt():
    slow = sweep_env.parallel_env(n_robots=1, dt=0.25)
    fast = sweep_env.parallel_env(n_robots=1, dt=0.05)
    assert slow.metadata["render_fps"] == 4.0 and fast.metadata["render_fps"] == 20.0
    assert sweep_env.parallel_env(n_robots=1).metadata["render_fps"] == 10.0
    assert sweep_env.SweepEnv.metadata["render_fps"] == 10  # the class default is not changed
    assert slow.metadata is not fast.metadata
    assert sweep_env.env(n_robots=1, dt=0.5).metadata["render_fps"] == 2.0  # the AEC form too


def test_substeps_per_step_are_bounded():
    # dt=1e6 would need 8e6 physics substeps per step: refused at once, with the way out
    with pytest.raises(ValueError, match=rf"8000000 physics substeps.*max_substeps={MAX_SUBSTEPS}.*larger"):
        sweep_env.parallel_env(dt=1e6)
    with pytest.raises(ValueError, match="max_substeps"):
        sweep_env.parallel_env(area="random", max_speed=1e9)  # before any area is drawn
    # 20 units/s for 1 s with robot_radius 9 is 8 substeps of 2.5 units
    with pytest.raises(ValueError, match="needs 8 physics substeps"):
        sweep_env.parallel_env(n_robots=1, dt=1.0, max_substeps=7)
    env = sweep_env.parallel_env(n_robots=1, dt=1.0, max_substeps=8, area=box(0, 0, 300, 300))
    assert env.unwrapped._physics.substeps == 8
    env.reset(seed=0, options={"start_positions": {"robot_0": (100.0, 100.0)}})
    _, _, _, _, infos = env.step({"robot_0": np.array([1.0, 0.0], np.float32)})
    assert infos["robot_0"]["position"] == pytest.approx((120.0, 100.0))
    with pytest.raises(TypeError, match="max_substeps"):
        sweep_env.parallel_env(max_substeps=10.0)


def test_metadata_and_cached_spaces():
    env = sweep_env.parallel_env(n_robots=3)
    assert env.metadata["name"] == "sweep_v0"
    assert env.metadata["render_fps"] == 1.0 / env.unwrapped.dt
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
        assert set(infos[a]) == {"position", "observed_position", "heading", "new_area", "collided", "failed",
                                 "paused"}
        assert infos[a]["observed_position"] == infos[a]["position"]  # no position_noise
        assert infos[a]["failed"] is False and infos[a]["paused"] is False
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
    with pytest.raises(sweep_env.PlacementError, match="could not place 40 robots") as exc:
        env.reset(seed=0)
    assert isinstance(exc.value, ValueError)  # bad input, as every other check's error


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
    if importlib.util.find_spec("pygame") is not None:  # the render extra
        assert gif.exists() and gif.stat().st_size > 0
    else:
        assert "no GIF written" in out.stdout and not gif.exists()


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
