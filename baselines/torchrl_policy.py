"""Learned team policies from TorchRL: a trained actor as a harness :class:`~baselines.policy.Policy`.

A parameter-shared actor (one network for every robot, as trained by
``examples/torchrl_mappo.py``) reads each robot's observation under
``("robot", "observation")``, as :func:`sweep_env.torchrl_env` names it, and writes
its action under ``("robot", "action")``. :class:`TorchRLPolicy` puts the live
robots' observations in one TensorDict, runs the actor on it (its mean action
by default) and hands the actions to the harness, so that a learned team is
scored with the same metrics, seeds and starts as the baselines::

    sweep-compare --map cross l_room --policies planned bounce torchrl --torchrl-model mappo.pt

:mod:`baselines.registry` knows :class:`TorchRLPolicy` as ``"torchrl"`` when TorchRL is
installed (``pip install 'coopsweep[torchrl]'``). A saved model (:func:`save_actor`) is
a small file of the network's sizes and weights; :func:`make_actor` builds the same
actor again, so loading runs no pickled code.

A model trained with the optional ``coverage_map`` observation block (its saved
``env_kwargs["obs_blocks"]`` name it) is scored in an environment without it, as the
harness builds them: the policy appends each robot's block itself
(:meth:`sweep_env.SweepEnv.coverage_map_rows`, the same values the environment would
observe; the block is the last one of an observation).

A model trained on stacked frames (``frame_stack=K`` in :func:`save_actor`: the example's
``--frame-stack``, TorchRL's ``CatFrames`` on ``("robot", "observation")``) reads each robot's
last ``K`` observations, oldest first, the first one repeated at an episode's start; the
policy keeps them itself between :meth:`TorchRLPolicy.reset` and the episode's steps.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

from areas.checks import check_bool, check_int
from sweep_env.coverage_map import coverage_map_size

__all__ = ["FORMAT", "TorchRLPolicy", "load_actor", "make_actor", "save_actor"]

#: The ``format`` tag of a file written by :func:`save_actor`.
FORMAT = "coopsweep-torchrl-actor/1"
_OBS = ("robot", "observation")
_ACT = ("robot", "action")


def _mlp(obs_dim: int, hidden: int, depth: int):
    import torch
    from tensordict.nn import NormalParamExtractor

    layers, width = [], obs_dim
    for _ in range(depth):
        layers += [torch.nn.Linear(width, hidden), torch.nn.Tanh()]
        width = hidden
    # loc and a softplus scale per action component: one network shared by every robot
    layers += [torch.nn.Linear(width, 4), NormalParamExtractor()]
    return torch.nn.Sequential(*layers)


def make_actor(obs_dim: int, hidden: int = 256, depth: int = 2):
    """A parameter-shared TanhNormal actor on ``("robot", "observation")``.

    Parameters
    ----------
    obs_dim : int
        Length of one robot's observation vector.
    hidden, depth : int
        Width and number of the hidden layers (tanh).

    Returns
    -------
    torchrl.modules.ProbabilisticActor
        Writes ``("robot", "loc")``, ``("robot", "scale")``, ``("robot", "action")`` in
        [-1, 1] and, when sampling, ``("robot", "action_log_prob")``. The MLP acts on
        the last axis, so any number of robots (live ones only, say) can come in.

    Examples
    --------
    >>> import torch
    >>> from tensordict import TensorDict
    >>> actor = make_actor(5, hidden=8)
    >>> td = actor(TensorDict({("robot", "observation"): torch.zeros(3, 5)}, batch_size=[3]))
    >>> td["robot", "action"].shape, bool(td["robot", "action"].abs().max() <= 1)
    (torch.Size([3, 2]), True)
    """
    check_int(obs_dim, "obs_dim", minimum=1)
    check_int(hidden, "hidden", minimum=1)
    check_int(depth, "depth", minimum=1)
    from tensordict.nn import TensorDictModule
    from torchrl.modules import ProbabilisticActor, TanhNormal

    net = TensorDictModule(_mlp(obs_dim, hidden, depth), in_keys=[_OBS],
                           out_keys=[("robot", "loc"), ("robot", "scale")])
    return ProbabilisticActor(
        net, in_keys=[("robot", "loc"), ("robot", "scale")], out_keys=[_ACT],
        distribution_class=TanhNormal, distribution_kwargs={"low": -1.0, "high": 1.0},
        return_log_prob=True, log_prob_key=("robot", "action_log_prob"),
    )


def save_actor(path: str | PathLike, actor, *, obs_dim: int, hidden: int, depth: int, frame_stack: int = 1,
               **meta) -> Path:
    """Write an actor made by :func:`make_actor` (its sizes and weights, plus ``meta``) to ``path``.

    ``obs_dim`` is the actor's input, ``frame_stack`` robot observations of
    ``obs_dim // frame_stack`` each (1: no stacking). ``meta`` (e.g. the training
    environment's options, the frames trained) is kept as is; it must be plain data
    (numbers, strings, lists, dicts).
    """
    import torch

    check_int(frame_stack, "frame_stack", minimum=1)
    if obs_dim % frame_stack:
        raise ValueError(f"obs_dim {obs_dim} is not frame_stack ({frame_stack}) observations of one length")
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    torch.save({"format": FORMAT, "obs_dim": int(obs_dim), "hidden": int(hidden), "depth": int(depth),
                "frame_stack": int(frame_stack), "state_dict": actor.state_dict(), "meta": dict(meta)}, tmp)
    tmp.replace(path)  # a checkpoint is never half written
    return path


def load_actor(path: str | PathLike):
    """Read a file written by :func:`save_actor`: ``(actor, info)``, ``info`` its sizes and ``meta``.

    Raises
    ------
    ValueError
        If there is no such file or it is not a saved actor.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"no TorchRL model file at {str(path)!r}: pass the path that save_actor() wrote")
    import torch

    try:
        blob = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many kinds for a file that is not its own
        raise ValueError(f"{str(path)!r} is not a saved TorchRL actor ({type(exc).__name__}: {exc})") from None
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise ValueError(f"{str(path)!r} is not a saved TorchRL actor (no format {FORMAT!r}): "
                         "write it with save_actor()")
    actor = make_actor(blob["obs_dim"], blob["hidden"], blob["depth"])
    actor.load_state_dict(blob["state_dict"])
    info = {k: blob[k] for k in ("obs_dim", "hidden", "depth")}
    info["frame_stack"] = int(blob.get("frame_stack", 1))  # files from before stacking hold one frame
    info["meta"] = blob.get("meta", {})
    return actor, info


class TorchRLPolicy:
    """A parameter-shared TorchRL actor driving every robot of the team.

    Parameters
    ----------
    model : TensorDictModule or str or path-like
        An actor that reads ``("robot", "observation")`` and writes ``("robot", "action")``
        (e.g. from :func:`make_actor`), or the path of one saved by :func:`save_actor`.
    deterministic : bool
        The distribution's mode (True) or a sample (seeded by :meth:`reset`).
    name : str
        Label of the policy in the harness records.
    threads : int or None
        torch's intra-op threads, set when the policy is made (default 1; None leaves them). A
        small MLP gains nothing from more, and on a loaded machine idle threads spin: one step of
        five robots took 342 ms with 2 threads and 21 ms with 1 (load average 13 on 2 cores).

    Examples
    --------
    >>> import sweep_env
    >>> env = sweep_env.parallel_env(area="cross", n_robots=2, max_cycles=3)
    >>> obs, _ = env.reset(seed=0)
    >>> dim = env.observation_space("robot_0").shape[0]
    >>> policy = TorchRLPolicy(make_actor(dim, hidden=8))
    >>> policy.reset(env, seed=0)
    >>> actions = policy.act(obs)
    >>> sorted(actions), actions["robot_0"].shape
    (['robot_0', 'robot_1'], (2,))
    """

    def __init__(self, model, deterministic: bool = True, name: str = "torchrl", threads: int | None = 1):
        self.deterministic = check_bool(deterministic, "deterministic")
        if threads is not None:
            import torch

            torch.set_num_threads(check_int(threads, "threads", minimum=1))
        self.info = None
        if isinstance(model, (str, PathLike)):
            model, self.info = load_actor(model)
        from tensordict.nn import TensorDictModuleBase

        if not isinstance(model, TensorDictModuleBase):
            raise TypeError(
                f"model must be a TensorDict module (e.g. make_actor()) or the path of a saved one, "
                f"got {type(model).__name__}"
            )
        self.model = model.eval()
        self.name = name
        self.frame_stack = 1 if self.info is None else self.info["frame_stack"]
        # one robot observation's length (the model reads frame_stack of them)
        self.obs_dim = None if self.info is None else self.info["obs_dim"] // self.frame_stack
        self._frames: dict = {}
        trained = {} if self.info is None else self.info["meta"].get("env_kwargs", {})
        self._map_grid = (int(trained.get("coverage_grid", 8)) if "coverage_map" in trained.get("obs_blocks", ())
                          else None)
        self._env = None  # set by reset() when the policy adds the coverage_map block itself

    def reset(self, env, seed: int | None = None) -> dict | None:
        """Check the robots' observation size against the model's; the robots stay where the env put them."""
        shape = env.observation_space(env.possible_agents[0]).shape
        base = getattr(env, "unwrapped", env)
        self._env = None
        self._frames = {}  # a new episode: no past frames
        if (self._map_grid is not None and "coverage_map" not in base.observation_layout
                and shape[0] + coverage_map_size(self._map_grid) == self.obs_dim):
            self._env = base  # the harness's env lacks the block the model was trained with: add it
            self._rows = {a: i for i, a in enumerate(base.possible_agents)}
            shape = (self.obs_dim,)
        if self.obs_dim is not None and shape != (self.obs_dim,):
            raise ValueError(
                f"the robots' observations have shape {shape} but the model expects ({self.obs_dim},): build the "
                "environment with the observation options (obs_blocks, n_rays, patch_size, n_neighbors) the model "
                "was trained with"
            )
        if seed is not None:
            import torch

            torch.manual_seed(seed)  # sampled actions repeat for the same seed
        return None

    def act(self, observations: dict) -> dict:
        """One batched forward pass for all live robots."""
        if not observations:
            return {}
        import torch
        from tensordict import TensorDict
        from torchrl.envs.utils import ExplorationType, set_exploration_type

        agents = list(observations)
        rows = np.stack([np.asarray(observations[a], dtype=np.float32) for a in agents])
        if self._env is not None:
            extra = self._env.coverage_map_rows(self._map_grid)[[self._rows[a] for a in agents]]
            rows = np.concatenate([rows, extra], axis=1)
        if self.frame_stack > 1:
            rows = np.concatenate([self._stack(a, row) for a, row in zip(agents, rows, strict=True)]).reshape(
                len(agents), -1)
        batch = torch.as_tensor(rows)
        mode = ExplorationType.DETERMINISTIC if self.deterministic else ExplorationType.RANDOM
        with torch.no_grad(), set_exploration_type(mode):
            td = self.model(TensorDict({_OBS: batch}, batch_size=[len(agents)]))
        actions = td[_ACT].numpy().astype(np.float32).reshape(len(agents), -1)
        return {a: actions[i] for i, a in enumerate(agents)}

    def _stack(self, agent, row: np.ndarray) -> np.ndarray:
        """The agent's last ``frame_stack`` observations, oldest first (CatFrames' "same" padding at the start)."""
        past = self._frames.get(agent)
        past = [row] * self.frame_stack if past is None else [*past[1:], row]
        self._frames[agent] = past
        return np.concatenate(past)

    @property
    def planned_time(self) -> float | None:
        return None
