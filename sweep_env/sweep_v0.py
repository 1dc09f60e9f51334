"""Version 0 of the sweeping environment (PettingZoo's versioned-module convention).

Examples
--------
>>> from sweep_env import sweep_v0
>>> env = sweep_v0.parallel_env(n_robots=2)
>>> env.metadata["name"]
'sweep_v0'
"""

from __future__ import annotations

import pettingzoo
from pettingzoo.utils import parallel_to_aec, wrappers

from sweep_env.sweep import SweepEnv

__all__ = ["ENV_ID", "SweepEnv", "env", "parallel_env", "raw_env"]

#: Id under which the environment is registered with PettingZoo's registry.
ENV_ID = "coopsweep/sweep-v0"


def parallel_env(**kwargs) -> SweepEnv:
    """The environment in PettingZoo's parallel API; keyword arguments as :class:`SweepEnv`.

    Examples
    --------
    >>> env = parallel_env(n_robots=3, max_cycles=10)
    >>> env.possible_agents
    ['robot_0', 'robot_1', 'robot_2']
    """
    return SweepEnv(**kwargs)


def raw_env(**kwargs):
    """The AEC form without wrappers (``parallel_to_aec`` of :func:`parallel_env`)."""
    return parallel_to_aec(parallel_env(**kwargs))


def env(**kwargs):
    """The AEC form with PettingZoo's order-enforcing wrapper.

    Examples
    --------
    >>> aec = env(n_robots=2)
    >>> aec.reset(seed=0)
    >>> aec.agent_selection
    'robot_0'
    """
    return wrappers.OrderEnforcingWrapper(raw_env(**kwargs))


def _register() -> None:
    """Register both API forms with PettingZoo's registry (PettingZoo >= 1.28 has one).

    A PettingZoo without the registry, one that refuses the id, or the id already
    taken by another entry point is an ``ImportError``: the README promises
    ``pettingzoo.make("parallel", ENV_ID)``. Registering again (a reload) is harmless.
    """
    try:
        register = pettingzoo.register
        registries = {"parallel": pettingzoo.parallel_registry, "aec": pettingzoo.aec_registry}
    except AttributeError as exc:
        raise ImportError(
            f"pettingzoo {getattr(pettingzoo, '__version__', '?')} has no environment registry: "
            "sweep_env needs pettingzoo>=1.28 (pip install -U 'pettingzoo>=1.28')"
        ) from exc
    for kind, entry in (("parallel", "parallel_env"), ("aec", "env")):
        entry_point = f"sweep_env.sweep_v0:{entry}"
        taken = registries[kind].get(ENV_ID)
        if taken is None:
            register(kind, ENV_ID, entry_point=entry_point)
        elif taken.entry_point != entry_point:  # the same id made by someone else's code
            raise ImportError(
                f"PettingZoo's {kind} registry already has {ENV_ID!r} for {taken.entry_point!r}, not "
                f"{entry_point!r}: remove the other registration"
            )


_register()
