"""The sweep environment as a ready TorchRL environment (``pip install 'coopsweep[torchrl]'``).

:func:`torchrl_env` builds a :class:`~sweep_env.sweep.SweepEnv` with tensor-friendly
infos (``info_metrics="flat"``: the same keys every step, each a number or a
fixed-shape array) and wraps it in TorchRL's ``PettingZooWrapper`` with every robot
in one group, ``"robot"``, and the global ``state()`` (``return_state=True``) for a
centralised critic. Use ``PettingZooWrapper(env=...)`` on an environment built here
rather than ``PettingZooEnv(task=...)``, which only knows PettingZoo's own games.
SuperSuit's ``black_death_v3`` is not needed: the robots end their episodes together
(a failed robot leaves early: ``use_mask=True`` masks it out).

TorchRL is imported when the function is called, so ``import sweep_env`` does not
need it.
"""

from __future__ import annotations

from areas.checks import check_bool

__all__ = ["GROUP", "torchrl_env"]

#: The TorchRL group that holds every robot.
GROUP = "robot"


def torchrl_env(*, use_mask: bool = False, return_state: bool = True, seed: int | None = None,
                device="cpu", **env_kwargs):
    """A TorchRL ``PettingZooWrapper`` around a new :class:`~sweep_env.sweep.SweepEnv`.

    Parameters
    ----------
    use_mask : bool
        Add ``("robot", "mask")``: False for a robot that failed (see the environment's
        *Failures*), whose entries are then zeros. Needed when ``failures`` are given
        (the wrapper refuses agents that leave otherwise).
    return_state : bool
        Add ``"state"``: the environment's ``state()``, all robots' observations in
        agent order, for a centralised critic.
    seed : int, optional
        Seed of the first reset; later resets go on drawing from the environment's
        generator (new starts, and new maps with ``area="random"``).
    device : str or torch.device
        Where the tensors live.
    **env_kwargs
        The environment's arguments (see :class:`~sweep_env.sweep.SweepEnv`);
        ``info_metrics`` defaults to ``"flat"``, the form the wrapper can stack.

    Returns
    -------
    torchrl.envs.PettingZooWrapper
        Group ``"robot"`` with ``observation`` (n_robots, obs_dim), ``action``
        (n_robots, 2), ``reward``, ``done``/``terminated``/``truncated`` (n_robots, 1)
        and ``info`` (the environment's infos, ``metric_*`` NaN until an episode's last
        step); the environment is done when every robot is (``done_on_any=False``).

    Raises
    ------
    ValueError
        For nested infos (``info_metrics=True``), or failures without ``use_mask=True``.
    ImportError
        When TorchRL is not installed.

    Examples
    --------
    >>> from sweep_env import torchrl_env
    >>> env = torchrl_env(area="cross", n_robots=2, max_cycles=4, seed=0)
    >>> td = env.rollout(10, break_when_any_done=False)   # through an episode end: auto-reset
    >>> td["next", "robot", "observation"].shape[:2], int(td["next", "done"].sum())
    (torch.Size([10, 2]), 2)
    >>> td["next", "state"].shape == (10, 2 * env.observation_spec["robot", "observation"].shape[-1])
    True
    """
    use_mask = check_bool(use_mask, "use_mask")
    return_state = check_bool(return_state, "return_state")
    env_kwargs.setdefault("info_metrics", "flat")
    if env_kwargs["info_metrics"] is True:
        raise ValueError(
            'info_metrics=True puts a nested dict in the last step\'s infos, which TorchRL cannot stack: '
            'use info_metrics="flat" (the default here) or False'
        )
    if env_kwargs.get("failures") and not use_mask:
        raise ValueError("failed robots leave the agents: pass use_mask=True with failures")
    try:
        from torchrl.envs import PettingZooWrapper
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError("torchrl_env needs TorchRL: pip install 'coopsweep[torchrl]'") from exc
    from sweep_env.sweep import SweepEnv

    env = SweepEnv(**env_kwargs)
    return PettingZooWrapper(
        env=env,
        group_map={GROUP: list(env.possible_agents)},
        return_state=return_state,
        use_mask=use_mask,
        categorical_actions=False,
        seed=seed,
        done_on_any=False,
        device=device,
    )
