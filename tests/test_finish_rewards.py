"""The optional finishing reward terms (scarcity_cap, milestone_bonus, time_penalty): off by default, exact when on."""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test
from shapely.geometry import box

import sweep_env
from sweep_env.rewards import MILESTONES, finish_rewards, milestones_reached, scarcity_factor

SMALL = box(0, 0, 90, 60)  # small enough that a few robots reach every milestone in a short episode


def _episode(steps: int, seed: int = 3, **kw):
    """Rewards, coverages (before and after each step) and new areas of one seeded episode with fixed actions."""
    env = sweep_env.parallel_env(**{"area": SMALL, "n_robots": 3, "max_cycles": steps, **kw})
    env.reset(seed=seed)
    base = env.unwrapped
    rng = np.random.default_rng(seed)
    out, t = [], 0
    while env.agents:
        t += 1
        if t % 12 == 1:  # a new heading now and then: the robots get everywhere
            acts = {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.possible_agents}
        before = base.coverage
        _, rew, _, _, infos = env.step({a: acts[a] for a in env.agents})
        out.append((np.array([rew[a] for a in sorted(rew)]), before, base.coverage,
                    np.array([infos[a]["new_area"] for a in sorted(rew)])))
    return out, base.coverage_tracker.coverable_area


def test_defaults_give_the_plain_rewards_bit_for_bit():
    plain, _ = _episode(60)
    explicit, _ = _episode(60, scarcity_cap=1.0, milestone_bonus=0.0, time_penalty=0.0)
    assert len(plain) == len(explicit)
    for (r0, *_), (r1, *_) in zip(plain, explicit, strict=True):
        assert r0.tobytes() == r1.tobytes()


@pytest.mark.parametrize("team_ratio", [0.0, 0.5])
def test_each_step_pays_the_terms_exactly(team_ratio):
    cap, bonus, penalty = 8.0, 0.25, 0.003
    plain, coverable = _episode(400, team_ratio=team_ratio)
    on, _ = _episode(400, team_ratio=team_ratio, scarcity_cap=cap, milestone_bonus=bonus, time_penalty=penalty)
    assert len(plain) == len(on)  # the terms change no motion
    reached = 0
    for (r0, before, after, new), (r1, before1, after1, new1) in zip(plain, on, strict=True):
        assert (before, after) == (before1, after1) and np.array_equal(new, new1)
        factor = min(cap, 1.0 / (1.0 - before))
        crossed = sum(before < m <= after for m in (0.9, 0.95, 0.99))
        reached += crossed
        extra = (factor - 1.0) * new / coverable + bonus * crossed - penalty
        want = (1 - team_ratio) * extra + team_ratio * extra.mean()
        np.testing.assert_allclose(r1 - r0, want, rtol=0, atol=1e-12)
    # the episode ends at coverage_goal 0.99: every milestone paid once
    assert plain[-1][2] >= 0.99 and reached == 3


def test_the_pure_functions_on_known_values():
    assert scarcity_factor(0.5, 10.0) == 2.0
    assert scarcity_factor(0.99, 10.0) == 10.0
    assert scarcity_factor(1.0, 4.0) == 4.0
    assert scarcity_factor(0.999, 1.0) == 1.0
    assert milestones_reached(0.0, 1.0) == len(MILESTONES) == 3
    assert milestones_reached(0.95, 0.99) == 1  # 0.95 was reached before the step, 0.99 in it
    assert milestones_reached(0.9, 0.9) == 0
    got = finish_rewards(np.array([1.0, 3.0]), 40.0, 0.75, 0.8, scarcity_cap=10.0, time_penalty=0.5)
    assert got.tolist() == [3.0 / 40.0 - 0.5, 9.0 / 40.0 - 0.5]
    assert finish_rewards(np.array([1.0, 3.0]), 40.0, 0.75, 0.8).tolist() == [0.0, 0.0]


@pytest.mark.parametrize("bad, kind", [({"scarcity_cap": 0.5}, ValueError), ({"milestone_bonus": -1.0}, ValueError),
                                       ({"time_penalty": float("nan")}, ValueError),
                                       ({"time_penalty": "0.1"}, TypeError)])
def test_the_options_are_checked(bad, kind):
    with pytest.raises(kind, match=next(iter(bad))):
        sweep_env.parallel_env(area="cross", n_robots=2, **bad)


def test_pettingzoo_parallel_api_with_the_terms_on():
    env = sweep_env.parallel_env(area=SMALL, n_robots=3, max_cycles=80, scarcity_cap=10.0, milestone_bonus=0.1,
                                 time_penalty=0.001, team_ratio=0.5)
    with contextlib.redirect_stdout(io.StringIO()):
        parallel_api_test(env, num_cycles=100)
