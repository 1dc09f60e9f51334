"""The harness's plan cache (baselines.plan_cache): one plan per (map, robots, radius, starts) in a process."""

from __future__ import annotations

import numpy as np
from shapely.geometry import box

import sweep_env
from baselines.plan_cache import cache_info, cached_plan, clear_plans
from baselines.planned import PlannedSweepPolicy
from planners import CostModel, plan_sweep

AREA = box(0, 0, 120, 80)


def test_same_inputs_share_one_plan_and_any_change_plans_again():
    clear_plans()
    a = cached_plan(plan_sweep, AREA, 2, 10.0, starts=np.array([[5.0, 5.0], [100.0, 60.0]]))
    assert cached_plan(plan_sweep, AREA, 2, 10.0, starts=[[5.0, 5.0], [100.0, 60.0]]) is a
    others = [
        cached_plan(plan_sweep, AREA, 2, 10.0, starts=[[5.0, 5.0], [100.0, 60.5]]),
        cached_plan(plan_sweep, AREA, 2, 10.0),
        cached_plan(plan_sweep, AREA, 3, 10.0, starts=[[5.0, 5.0], [100.0, 60.0], [60.0, 40.0]]),
        cached_plan(plan_sweep, AREA, 2, 12.0, starts=[[5.0, 5.0], [100.0, 60.0]]),
        cached_plan(plan_sweep, box(0, 0, 120, 81), 2, 10.0, starts=[[5.0, 5.0], [100.0, 60.0]]),
        cached_plan(plan_sweep, AREA, 2, 10.0, starts=[[5.0, 5.0], [100.0, 60.0]], cost_model=CostModel.time(2.0, 1.0)),
    ]
    assert all(o is not a for o in others)
    assert len({id(o) for o in others}) == len(others)
    assert cache_info() == {"hits": 1, "misses": 7, "size": 7}
    # the cached plan is the planner's own
    fresh = plan_sweep(AREA, 2, 10.0, starts=[[5.0, 5.0], [100.0, 60.0]])
    assert fresh.tour_length == a.tour_length and fresh.costs == a.costs


def test_planned_team_reuses_the_plan_across_seeds_only_where_the_starts_are_the_same():
    env = sweep_env.parallel_env(area="cross", n_robots=2, sweep_radius=15.0)
    clear_plans()
    placed = PlannedSweepPolicy(place_robots=True)
    plans = []
    for seed in (0, 1, 2):
        env.reset(seed=seed)
        placed.reset(env, seed)
        plans.append(placed.first_plan)
    # the path-start plan does not depend on the seed: planned once, reused twice
    assert plans[0] is plans[1] is plans[2]
    assert cache_info()["hits"] == 2
    clear_plans()
    roaming = PlannedSweepPolicy()
    firsts = []
    for seed in (0, 1, 0):
        env.reset(seed=seed)
        roaming.reset(env, seed)
        firsts.append(roaming.first_plan)
    # random starts differ per seed: a new plan, except for the seed seen before
    assert firsts[0] is not firsts[1] and firsts[2] is firsts[0]
    assert firsts[0].starts != firsts[1].starts
