"""planners: the off-line cooperative sweeping planner of Kurabayashi et al. (ICRA 1996).

>>> from areas import builtin_map
>>> from planners import plan_sweep
>>> plan = plan_sweep(builtin_map("kurabayashi1996"), n_robots=5, radius=15.0)
>>> len(plan.paths)
5
"""

from .boustrophedon import plan_boustrophedon
from .conflicts import resolve_conflicts
from .mixed import plan_mixed
from .pipeline import plan_sweep
from .plan import CostModel, Plan, Tour
from .replanning import replan

__all__ = ["CostModel", "Plan", "Tour", "plan_boustrophedon", "plan_mixed", "plan_sweep", "replan", "resolve_conflicts"]
