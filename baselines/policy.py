"""One interface for scripted and learned team policies.

A policy is reset on an environment, then maps the live agents' observations
to their actions::

    obs, infos = env.reset(seed=seed)
    fresh = policy.reset(env, seed)         # may re-place the robots and return new observations
    obs = fresh if fresh is not None else obs
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step(policy.act(obs))

Policies act on observations only; a planned policy may also read the map and
its own plan, fixed at reset, and the environment's live agents (``env.agents``):
a robot that failed leaves them (its last observation still comes in the step it
failed), which is how the planned policies notice a failure and re-plan.
:class:`ObservationReader` decodes the blocks of the environment's observation vector by name.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["ObservationReader", "Policy", "TeamPolicy"]


@runtime_checkable
class Policy(Protocol):
    """What the harness needs of a policy."""

    name: str

    def reset(self, env, seed: int | None = None) -> dict | None:
        """Prepare for an episode of ``env`` (a PettingZoo ParallelEnv, already reset).

        Returns new observations if the policy re-placed the robots, else None.
        """

    def act(self, observations: dict) -> dict:
        """Actions for every agent in ``observations``."""

    @property
    def planned_time(self) -> float | None:
        """Planned completion time in seconds (planned policies), else None."""


class ObservationReader:
    """Decode named blocks of the sweep environment's observation vectors.

    Parameters
    ----------
    env : SweepEnv or wrapper
        Provides ``unwrapped.observation_layout`` ({block: slice}) and ``unwrapped.bounds``.

    Examples
    --------
    >>> import sweep_env
    >>> env = sweep_env.parallel_env(n_robots=2)
    >>> obs, _ = env.reset(seed=0)
    >>> reader = ObservationReader(env)
    >>> xy = reader.position(obs["robot_0"])
    >>> bool(np.allclose(xy, env.unwrapped.positions[0], atol=1e-3))
    True
    """

    def __init__(self, env):
        sim = env.unwrapped
        self.layout: dict[str, slice] = dict(sim.observation_layout)
        minx, miny, maxx, maxy = sim.bounds
        self.centre = np.array([(minx + maxx) / 2.0, (miny + maxy) / 2.0])
        self.half = np.array([(maxx - minx) / 2.0, (maxy - miny) / 2.0])
        self.span = 2.0 * self.half
        spec = getattr(sim, "observation_spec", None)
        self.n_rays = spec.n_rays if spec is not None and "rays" in self.layout else 0
        self.ray_range = spec.ray_range if spec is not None else 0.0
        self.ray_base = 2.0 * np.pi * np.arange(self.n_rays) / max(self.n_rays, 1)
        # unicycle robots see rays (and the patch) in their own frame
        self.robot_frame = sim.kinematics == "unicycle"

    def has(self, block: str) -> bool:
        return block in self.layout

    def block(self, obs: np.ndarray, name: str) -> np.ndarray:
        try:
            return np.asarray(obs)[self.layout[name]]
        except KeyError:
            raise KeyError(
                f"the observation has no {name!r} block (has {sorted(self.layout)}); "
                "enable it in the environment's observation options"
            ) from None

    def position(self, obs: np.ndarray) -> np.ndarray:
        """Own position in map units."""
        return self.centre + self.block(obs, "position").astype(float) * self.half

    def heading(self, obs: np.ndarray) -> float:
        c, s = self.block(obs, "heading")[:2]
        return float(np.arctan2(s, c))

    def rays(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Range-sensor rays: (world angles, distances in map units)."""
        d = self.block(obs, "rays").astype(float) * self.ray_range
        return self.ray_base + (self.heading(obs) if self.robot_frame else 0.0), d

    def clearance(self, obs: np.ndarray, direction: float) -> float:
        """Free distance along a world direction: the nearest ray within one ray spacing of it."""
        if not self.n_rays:
            return float("inf")
        ang, d = self.rays(obs)
        diff = np.abs((ang - direction + np.pi) % (2 * np.pi) - np.pi)
        near = diff <= 1.01 * 2 * np.pi / len(d)
        return float(d[near].min()) if near.any() else float(d[np.argmin(diff)])

    def neighbours(self, obs: np.ndarray) -> np.ndarray:
        """World offsets (n, 2) to the nearest robots the observation reports."""
        if not self.has("neighbors"):
            return np.zeros((0, 2))
        nb = self.block(obs, "neighbors").astype(float).reshape(-1, 3)
        return nb[nb[:, 2] > 0.5, :2] * self.span


class TeamPolicy:
    """Base for policies that act per agent with their own state."""

    name = "policy"

    def __init__(self):
        self.env = None
        self.agents: list[str] = []

    def reset(self, env, seed: int | None = None) -> dict | None:
        self.env = env
        self.agents = list(env.possible_agents)
        self.reader = ObservationReader(env)
        self.rng = np.random.default_rng(seed)
        self.sim = env.unwrapped  # the SweepEnv core, for the map and the robots' limits
        return None

    def act(self, observations: dict) -> dict:
        return {a: np.asarray(self.act_one(a, o), dtype=np.float32) for a, o in observations.items()}

    def act_one(self, agent: str, obs: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def planned_time(self) -> float | None:
        return None
