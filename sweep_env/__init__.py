"""sweep_env: a PettingZoo environment for cooperative sweeping by mobile robots.

``sweep_env.maps`` needs shapely only; the environment itself (pymunk, gymnasium,
pettingzoo) is imported lazily on first use of :func:`env`, :func:`parallel_env`
or :class:`SweepEnv`, so that planners and tools can load maps without physics.
"""
