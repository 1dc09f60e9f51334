"""Same seed and actions give bit-identical episodes (thousands of steps)."""

from __future__ import annotations

import hashlib
import math

import numpy as np

import sweep_env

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
