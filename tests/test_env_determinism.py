"""Same seed and actions give bit-identical episodes (thousands of steps), in one process and across processes
(with failures, pauses and noise too: see also tests/test_env_failures.py)."""

from __future__ import annotations

import hashlib
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

import sweep_env

ROOT = Path(__file__).resolve().parents[1]

STEPS = 2000


def _actions(n_robots, steps, seed):
    """A smooth random walk of commands (keeps robots moving onto new ground)."""
    rng = np.random.default_rng(seed)
    heading = rng.uniform(-math.pi, math.pi, n_robots)
    out = np.empty((steps, n_robots, 2), dtype=np.float32)
    for t in range(steps):
        heading += rng.normal(0.0, 0.3, n_robots)
        speed = rng.uniform(0.3, 1.0, n_robots)
        out[t, :, 0] = speed * np.cos(heading)
        out[t, :, 1] = speed * np.sin(heading)
    return out


def _digest(env, actions, seed):
    """Hash of every observation and reward of an episode, plus the final metrics."""
    h = hashlib.sha256()
    obs, _ = env.reset(seed=seed)
    for a in env.possible_agents:
        h.update(obs[a].tobytes())
    for act in actions:
        if not env.agents:
            break
        obs, rew, term, trunc, _ = env.step({a: act[i] for i, a in enumerate(env.possible_agents)})
        for a in env.possible_agents:
            h.update(obs[a].tobytes())
            h.update(np.float64(rew[a]).tobytes())
    return h.hexdigest(), env.unwrapped.metrics()


def test_long_episode_is_bit_identical():
    kw = dict(n_robots=3, max_cycles=STEPS, coverage_goal=1.0, kinematics="unicycle")
    actions = _actions(3, STEPS, seed=11)
    a = _digest(sweep_env.parallel_env(**kw), actions, seed=7)
    b = _digest(sweep_env.parallel_env(**kw), actions, seed=7)
    assert a[0] == b[0]
    assert a[1] == b[1]
    assert a[1]["time"] == STEPS * 0.1  # ran the whole episode
    assert a[1]["collisions"] + a[1]["wall_contacts"] > 0  # contacts happened on the way


def test_reset_with_the_same_seed_replays_and_another_seed_differs():
    env = sweep_env.parallel_env(n_robots=4, max_cycles=300)
    actions = _actions(4, 300, seed=3)
    first = _digest(env, actions, seed=1)
    again = _digest(env, actions, seed=1)
    other = _digest(env, actions, seed=2)
    assert first == again
    assert first[0] != other[0]


# One episode per area kind, random actions from the action spaces seeded like the env:
# prints a digest of every observation, reward, termination and truncation, then the metrics.
_EPISODES = """
import hashlib, sys
import numpy as np
import sweep_env

for kw in (dict(area="kurabayashi1996", n_robots=4, max_cycles=400),
           dict(area="random", n_robots=3, max_cycles=150, kinematics="unicycle"),
           dict(area="office", n_robots=3, max_cycles=200, failures={"robot_1": 5.0}, pauses={"robot_2": (2.0, 3.0)},
                action_noise=0.2, position_noise=2.0)):
    env = sweep_env.parallel_env(**kw)
    h = hashlib.sha256()
    obs, _ = env.reset(seed=21)
    for i, a in enumerate(env.possible_agents):
        env.action_space(a).seed(100 + i)
        h.update(obs[a].tobytes())
    while env.agents:
        obs, rew, term, trunc, infos = env.step({a: env.action_space(a).sample() for a in env.agents})
        for a in sorted(obs):  # a failed robot leaves the agents
            h.update(obs[a].tobytes())
            h.update(np.float64(rew[a]).tobytes())
            h.update(bytes([term[a], trunc[a]]))
            h.update(np.array(infos[a]["observed_position"]).tobytes())
    print(h.hexdigest(), repr(sorted(env.unwrapped.metrics().items())))
"""


def test_deterministic_across_processes():
    # two fresh interpreters with different string-hash seeds: nothing in an episode
    # (physics, coverage, observations, the random area) may depend on the process
    outs = [
        subprocess.run([sys.executable, "-c", _EPISODES], capture_output=True, text=True, check=True, cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": str(ROOT), "PYTHONHASHSEED": str(seed)}).stdout
        for seed in (1, 2)
    ]
    lines = outs[0].splitlines()
    assert len(lines) == 3 and "'time', 40.0" in lines[0] and "'time', 15.0" in lines[1]  # all ran to the end
    assert "'time', 20.0" in lines[2] and "('failures', {'robot_1': 5.0})" in lines[2]  # failure, pause, noise
    assert outs[0] == outs[1]
