"""sweep_env: a PettingZoo environment for cooperative sweeping by mobile robots.

The core is :class:`sweep_env.sweep.SweepEnv` (its class docstring is the spec
sheet); :mod:`sweep_env.sweep_v0` is the versioned entry point, as in PettingZoo's
own environments. :func:`sweep_env.torchrl_env` gives it as a ready TorchRL
environment (TorchRL imported only then). Work areas come from :mod:`areas` (``areas.load_area``,
``areas.map_names``), which this package uses and never the other way round.

Importing this package registers the environment with PettingZoo's registry as
``coopsweep/sweep-v0`` (both forms; a PettingZoo without a registry is an
``ImportError``).

Examples
--------
>>> import pettingzoo
>>> import sweep_env
>>> env = pettingzoo.make("parallel", "coopsweep/sweep-v0", n_robots=3)
>>> env.possible_agents
['robot_0', 'robot_1', 'robot_2']
>>> aec = pettingzoo.make("aec", "coopsweep/sweep-v0", n_robots=3)
>>> aec.reset(seed=0)
>>> aec.agent_selection
'robot_0'
"""

from sweep_env.errors import PlacementError
from sweep_env.sweep import SweepEnv
from sweep_env.sweep_v0 import env, parallel_env, raw_env
from sweep_env.torchrl_env import torchrl_env

__all__ = ["PlacementError", "SweepEnv", "env", "parallel_env", "raw_env", "torchrl_env"]
