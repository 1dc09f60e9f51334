"""sweep_env: a PettingZoo environment for cooperative sweeping by mobile robots.

``sweep_env.maps`` needs shapely only; the environment itself (pymunk, gymnasium,
pettingzoo) is imported lazily on first use of :func:`env`, :func:`parallel_env`
or :class:`SweepEnv`, so that planners and tools can load maps without physics.

Importing :mod:`sweep_env.sweep_v0` (which those names do) also registers the
environment with PettingZoo's registry as ``coopsweep/sweep-v0``::

    import pettingzoo
    import sweep_env.sweep_v0  # noqa: F401  (registers)
    env = pettingzoo.make("parallel", "coopsweep/sweep-v0", n_robots=3)
"""

__all__ = ["SweepEnv", "env", "parallel_env"]

_LAZY = ("env", "parallel_env", "SweepEnv")


def __getattr__(name):
    if name in _LAZY:
        from sweep_env import sweep_v0

        return getattr(sweep_v0, name)
    raise AttributeError(f"module 'sweep_env' has no attribute {name!r}")
