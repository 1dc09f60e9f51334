"""The step's speed work changes no result: three 300-step episodes give, bit for bit, the
observations, rewards, infos, coverage and metrics they gave before it (recorded at d71384c).

The recorded values are the sha256 of every observation, reward, termination, truncation and
info of the episode, the team's covered area (float.hex) and the final metrics (floats as
float.hex). They hold on this platform's numba, GEOS and pymunk (the versions pinned by the
project's environment); a change of those may change the last bits, and then the values are
recorded anew from the commit before the change, never from the changed code.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest

import sweep_env

STEPS = 300


def _hex(value):
    """Floats (also inside lists, tuples and dicts) as float.hex, the rest as repr."""
    if isinstance(value, float):
        return value.hex()
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_hex(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ",".join(f"{k}:{_hex(v)}" for k, v in sorted(value.items())) + "}"
    return repr(value)


def _episode(kw, seed):
    """Digest of an episode driven by a bouncing walk (turns away after a contact)."""
    env = sweep_env.parallel_env(**kw)
    k = env.unwrapped.n_robots
    rng = np.random.default_rng(seed)
    heading = rng.uniform(-math.pi, math.pi, k)
    h = hashlib.sha256()
    obs, infos = env.reset(seed=seed)
    for t in range(STEPS):
        if not env.agents:
            break
        for i, a in enumerate(env.possible_agents):
            if a in infos and infos[a]["collided"]:
                heading[i] += rng.uniform(1.5, 3.0)
        heading += rng.normal(0.0, 0.1, k)
        speed = 0.6 + 0.4 * np.cos(0.05 * t + np.arange(k))
        act = np.stack([speed * np.cos(heading), speed * np.sin(heading)], axis=1).astype(np.float32)
        obs, rew, term, trunc, infos = env.step({a: act[i] for i, a in enumerate(env.possible_agents)
                                                 if a in env.agents})
        for a in sorted(obs):
            h.update(obs[a].tobytes())
            h.update(_hex(float(rew[a])).encode())
            h.update(bytes([term[a], trunc[a]]))
            h.update(_hex(infos[a]).encode())
        h.update(env.unwrapped.state().tobytes())
    u = env.unwrapped
    return h.hexdigest(), u.coverage_tracker.covered_area.hex(), _hex(u.metrics()), u.coverage_tracker


# (constructor arguments, seed) -> (digest, covered area, metrics), recorded at d71384c
CASES = {
    "team_of_5": (dict(area="kurabayashi1996", n_robots=5, coverage_goal=1.0, max_cycles=10**9), 3),
    "office_overlap_failure_noise": (
        dict(area="office", n_robots=3, coverage_goal=1.0, max_cycles=10**9, overlap_weight=0.5, team_ratio=0.3,
             failures={"robot_1": 17.0}, position_noise=1.0, info_metrics="flat"), 4),
    "mixed_unicycle_cross": (
        dict(area="cross", n_robots=3, coverage_goal=1.0, max_cycles=10**9, kinematics="unicycle",
             sweep_radius=[15.0, 10.0, 12.0], max_speed=[20.0, 15.0, 10.0],
             obs_blocks=("position", "velocity", "heading", "neighbors", "rays", "patch", "ability")), 5),
}

RECORDED = {
    'mixed_unicycle_cross': (
        '381e35f6e621acd6e152eae43c8f50054bad4719c17601382e2141c499b9bde6',
        '0x1.3e08c685d2f1ep+12',
        ('{blocked_distance:0x1.1645360dc8ab3p-1,collisions:0,completion_time:None,contact_time:0x1.599999'
         '999999ap+1,coverable_area:0x1.168d572340b27p+14,coverage:0x1.24491e2b618d2p-2,covered_area:0x1.3'
         'e08c685d2f1ep+12,failures:{},overlap_area:0x0.0p+0,overlap_ratio:0x1.0000000000000p-51,path_leng'
         'ths:[0x1.57e7d8360ca67p+7,0x1.200411434b88fp+7,0x1.63289ab6c5fe4p+6],repairs:{},resweep_area:0x1'
         '.83a9eb5cf9b40p+12,robot_radii:[0x1.2000000000000p+3,0x1.8000000000000p+2,0x1.cccccccccccccp+2],'
         'speeds:[0x1.4000000000000p+4,0x1.e000000000000p+3,0x1.4000000000000p+3],sweep_radii:[0x1.e000000'
         '000000p+3,0x1.4000000000000p+3,0x1.8000000000000p+3],time:0x1.e000000000000p+4,wall_contacts:19}'),
    ),
    'office_overlap_failure_noise': (
        '82db7dac7932883af30c337cac5f6628ea9bf8dd4ddf0ac5164625ef81ea2eb6',
        '0x1.dc7891f2b585cp+13',
        ('{blocked_distance:0x1.482f648ac02eap+0,collisions:1,completion_time:None,contact_time:0x1.2ccccc'
         'ccccccep+2,coverable_area:0x1.b3d96ff1b9a14p+15,coverage:0x1.17dc05ec9935dp-2,covered_area:0x1.d'
         'c7891f2b585cp+13,failures:{robot_1:0x1.1000000000000p+4},overlap_area:0x1.e680cc3a7bf6bp+10,over'
         'lap_ratio:0x1.05649deb60ba0p-3,path_lengths:[0x1.74dd95c67664bp+8,0x1.7debaa8e3c210p+7,0x1.4ae2e'
         '574b10dbp+8],repairs:{},resweep_area:0x1.4683e976f1a2ep+13,robot_radii:[0x1.2000000000000p+3,0x1'
         '.2000000000000p+3,0x1.2000000000000p+3],speeds:[0x1.4000000000000p+4,0x1.4000000000000p+4,0x1.40'
         '00000000000p+4],sweep_radii:[0x1.e000000000000p+3,0x1.e000000000000p+3,0x1.e000000000000p+3],tim'
         'e:0x1.e000000000000p+4,wall_contacts:32}'),
    ),
    'team_of_5': (
        'a3e759879dcd13deec26384bfa37c2af2881a393212937d2019c1aa5c703ce84',
        '0x1.c8ac8aeac3141p+14',
        ('{blocked_distance:0x1.c174468eef242p+1,collisions:1,completion_time:None,contact_time:0x1.800000'
         '0000001p+2,coverable_area:0x1.2bbb05b74a8c6p+15,coverage:0x1.860ba347eafbcp-1,covered_area:0x1.c'
         '8ac8aeac3141p+14,failures:{},overlap_area:0x1.7a91e16364ba6p+13,overlap_ratio:0x1.e4381e83e0604p'
         '-2,path_lengths:[0x1.743fca1e9e00ep+8,0x1.56b0b7c9a317dp+8,0x1.49ec18bd28285p+8,0x1.5811f9128622'
         'fp+8,0x1.76cda9bedeed7p+8],repairs:{},resweep_area:0x1.68477ddff5636p+13,robot_radii:[0x1.200000'
         '0000000p+3,0x1.2000000000000p+3,0x1.2000000000000p+3,0x1.2000000000000p+3,0x1.2000000000000p+3],'
         'speeds:[0x1.4000000000000p+4,0x1.4000000000000p+4,0x1.4000000000000p+4,0x1.4000000000000p+4,0x1.'
         '4000000000000p+4],sweep_radii:[0x1.e000000000000p+3,0x1.e000000000000p+3,0x1.e000000000000p+3,0x'
         '1.e000000000000p+3,0x1.e000000000000p+3],time:0x1.e000000000000p+4,wall_contacts:39}'),
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_episode_is_what_it_was(name):
    kw, seed = CASES[name]
    digest, covered, metrics, tracker = _episode(kw, seed)
    want = RECORDED[name]
    assert covered == want[1]
    assert metrics == want[2]
    assert digest == want[0]


def test_the_episodes_take_the_paths_they_check():
    # the recorded episodes fold the per-robot sets (more than 64 steps), cut capsules at walls
    # and unite with the compiled kernel: a regression in any of those would show
    cuts = 0
    for name in ("team_of_5", "office_overlap_failure_noise"):
        kw, seed = CASES[name]
        tracker = _episode(kw, seed)[3]
        assert tracker.reach_tests > 0
        cuts += tracker.reach_cuts
    assert cuts > 0
