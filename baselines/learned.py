"""Learned team policies: a trained Stable-Baselines3 model as a harness :class:`~baselines.policy.Policy`.

A parameter-shared model (one network for every robot, as trained by
``examples/train_sb3_ppo.py``) maps each robot's observation vector to its
action; :class:`SB3Policy` batches the live robots' observations through it, so
the harness scores a learned team with the same metrics as the baselines::

    sweep-compare --map cross --robots 3 --policies planned sb3 --sb3-model ppo_sweep.zip

:mod:`baselines.registry` knows :class:`SB3Policy` as ``"sb3"`` when stable-baselines3 is
installed (``pip install coopsweep[rl]``); the model is loaded on the policy's
construction, so importing this module stays light.
:class:`RandomActions` (uniform random actions from the action space, ``"random_actions"``)
is the reference a learned policy must beat.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

__all__ = ["ALGORITHMS", "RandomActions", "SB3Policy", "load_sb3_model"]

#: Stable-Baselines3 algorithm names accepted by :func:`load_sb3_model`.
ALGORITHMS = ("ppo", "a2c", "sac", "td3", "ddpg")


def load_sb3_model(path: str | PathLike, algo: str = "ppo"):
    """Load a saved Stable-Baselines3 model on the CPU.

    Parameters
    ----------
    path : str or path-like
        A file written by ``model.save(path)`` (``.zip``; the suffix may be left off).
    algo : str
        The algorithm that wrote it, one of :data:`ALGORITHMS`.

    Returns
    -------
    stable_baselines3.common.base_class.BaseAlgorithm

    Examples
    --------
    >>> load_sb3_model("no_such_model.zip")  # doctest: +SKIP
    Traceback (most recent call last):
    ...
    ValueError: no SB3 model file at 'no_such_model.zip' ...
    """
    if not isinstance(algo, str) or algo.lower() not in ALGORITHMS:
        raise ValueError(f"algo must be one of {ALGORITHMS}, got {algo!r}")
    p = Path(path)
    if not p.is_file() and not p.with_suffix(".zip").is_file() and not Path(f"{p}.zip").is_file():
        raise ValueError(f"no SB3 model file at {str(path)!r}: pass the path that model.save() wrote")
    try:
        import stable_baselines3
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError("SB3Policy needs stable-baselines3: pip install 'coopsweep[rl]'") from exc
    cls = getattr(stable_baselines3, algo.upper())
    return cls.load(str(path), device="cpu")


class SB3Policy:
    """A parameter-shared Stable-Baselines3 model driving every robot of the team.

    Parameters
    ----------
    model : BaseAlgorithm or str or path-like
        A trained model, or the path of a saved one (see :func:`load_sb3_model`).
    deterministic : bool
        Use the policy's mean action (True) or sample from it.
    algo : str
        Algorithm of a saved model (``"ppo"`` by default).
    name : str
        Label of the policy in the harness records.

    Notes
    -----
    The model's observation space must equal each robot's observation space, so the
    environment must be built with the options the model was trained with (map
    size aside: positions and offsets are normalised by the map's bounds).

    Examples
    --------
    >>> from baselines.episode import RunSpec, run_episode
    >>> policy = SB3Policy("ppo_sweep.zip")  # doctest: +SKIP
    >>> run_episode(RunSpec("sb3", "cross", n_robots=3), policy=policy)["coverage"]  # doctest: +SKIP
    0.93...
    """

    def __init__(self, model, deterministic: bool = True, algo: str = "ppo", name: str = "sb3"):
        if not isinstance(deterministic, bool):
            raise TypeError(f"deterministic must be a bool, got {type(deterministic).__name__}")
        if isinstance(model, (str, PathLike)):
            model = load_sb3_model(model, algo)
        if not (hasattr(model, "predict") and hasattr(model, "observation_space")):
            raise TypeError(
                f"model must be a Stable-Baselines3 model or the path of a saved one, got {type(model).__name__}"
            )
        self.model = model
        self.deterministic = deterministic
        self.name = name
        self.agents: list[str] = []

    def reset(self, env, seed: int | None = None) -> dict | None:
        """Check that every robot's spaces match the model's; the robots stay where the env put them."""
        for agent in env.possible_agents:
            obs_space, act_space = env.observation_space(agent), env.action_space(agent)
            if obs_space.shape != self.model.observation_space.shape:
                raise ValueError(
                    f"{agent}'s observations have shape {obs_space.shape} but the model expects "
                    f"{self.model.observation_space.shape}: build the environment with the observation "
                    "options (obs_blocks, n_rays, patch_size, n_neighbors) the model was trained with"
                )
            if act_space.shape != self.model.action_space.shape:
                raise ValueError(
                    f"{agent}'s actions have shape {act_space.shape} but the model gives "
                    f"{self.model.action_space.shape}"
                )
        self.agents = list(env.possible_agents)
        if seed is not None:
            # sampled (non-deterministic) actions repeat for the same seed
            import torch

            torch.manual_seed(seed)
        return None

    def act(self, observations: dict) -> dict:
        """One batched forward pass for all live robots."""
        if not observations:
            return {}
        agents = list(observations)
        batch = np.stack([np.asarray(observations[a], dtype=np.float32) for a in agents])
        actions, _ = self.model.predict(batch, deterministic=self.deterministic)
        actions = np.asarray(actions, dtype=np.float32).reshape(len(agents), -1)
        return {a: actions[i] for i, a in enumerate(agents)}

    @property
    def planned_time(self) -> float | None:
        return None


class RandomActions:
    """Uniform random actions from each robot's action space, seeded at reset.

    Examples
    --------
    >>> import sweep_env
    >>> env = sweep_env.parallel_env(area="cross", n_robots=2, max_cycles=3)
    >>> obs, _ = env.reset(seed=0)
    >>> policy = RandomActions()
    >>> policy.reset(env, seed=0)
    >>> a = policy.act(obs)
    >>> sorted(a), bool(np.all(np.abs(a["robot_0"]) <= 1))
    (['robot_0', 'robot_1'], True)
    """

    name = "random_actions"

    def __init__(self):
        self.rng = np.random.default_rng()
        self.low = self.high = None

    def reset(self, env, seed: int | None = None) -> dict | None:
        space = env.action_space(env.possible_agents[0])
        self.low, self.high = space.low.astype(np.float32), space.high.astype(np.float32)
        self.rng = np.random.default_rng(seed)
        return None

    def act(self, observations: dict) -> dict:
        if self.low is None:
            raise RuntimeError("call reset(env, seed) before act()")
        return {a: self.rng.uniform(self.low, self.high).astype(np.float32) for a in observations}

    @property
    def planned_time(self) -> float | None:
        return None

