"""The policy registry: every team policy the harness can run, by name.

- The built-in policies (:data:`POLICIES`): the two planned teams and the five reactive graze teams.
- The learned ones (:data:`LEARNED`): ``"random_actions"``, and ``"sb3"`` (a trained
  Stable-Baselines3 model, :class:`~baselines.learned.SB3Policy`) when stable-baselines3 is installed,
  and ``"torchrl"`` (a trained TorchRL actor, :class:`~baselines.torchrl_policy.TorchRLPolicy`) when TorchRL is.
- Policies registered at run time with :func:`register_policy` (e.g. a trained RL policy of your own).

This module is all a worker process needs to build a policy from its name. A policy
registered in the parent process reaches the harness's worker processes under every
start method (``fork``, ``spawn``, ``forkserver``): the harness sends the registered
factories along with the runs (:func:`registered_factories`), so a factory must be
picklable (a module-level class or function) or given as an importable
``"module:attr"`` path.

Examples
--------
>>> make_policy("bounce").name
'bounce'
>>> register_policy("my_bounce", "baselines.graze:RandomBounce")
>>> make_policy("my_bounce").name
'bounce'
>>> unregister_policy("my_bounce")
>>> make_policy("my_bounce")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ValueError: unknown policy 'my_bounce': use one of planned, boustrophedon, ...
"""

from __future__ import annotations

import importlib
import importlib.util
import pickle
from collections.abc import Callable, Iterable

from .graze import PotentialFieldGraze, RandomBounce, RandomWalk, SpiralBounce, WallFollow
from .learned import RandomActions, SB3Policy
from .planned import BoustrophedonPolicy, PlannedSweepPolicy

__all__ = [
    "LEARNED",
    "POLICIES",
    "adopt",
    "is_known",
    "make_policy",
    "policy_names",
    "register_policy",
    "registered_factories",
    "unregister_policy",
]

_BUILT_IN: dict[str, Callable] = {
    "planned": PlannedSweepPolicy,
    "boustrophedon": BoustrophedonPolicy,
    "random_walk": RandomWalk,
    "bounce": RandomBounce,
    "spiral": SpiralBounce,
    "wall_follow": WallFollow,
    "potential_field": PotentialFieldGraze,
}
_LEARNED: dict[str, Callable] = {"random_actions": RandomActions}
if importlib.util.find_spec("stable_baselines3") is not None:
    _LEARNED["sb3"] = SB3Policy
if importlib.util.find_spec("torchrl") is not None:
    # a path, so that the registry imports no torch until the policy is made
    _LEARNED["torchrl"] = "baselines.torchrl_policy:TorchRLPolicy"

#: The built-in team policies, in the order of the comparison table.
POLICIES: tuple[str, ...] = tuple(_BUILT_IN)
#: The learned policies and their reference (``"sb3"``/``"torchrl"`` only when their library is installed).
LEARNED: tuple[str, ...] = tuple(_LEARNED)

# Policies registered at run time: name -> a factory, or the "module:attr" path of one.
_registered: dict[str, Callable | str] = {}


def _check_name(name) -> str:
    if not isinstance(name, str) or not name:
        raise ValueError(f"policy name must be a non-empty string, got {name!r}")
    return name


def register_policy(name: str, factory: Callable | str) -> None:
    """Make ``factory(**policy_kwargs)`` available to the harness under ``name``.

    Parameters
    ----------
    name : str
        The policy's name in run specs and records. A built-in name cannot be taken;
        registering a name again replaces its factory.
    factory : callable or str
        A callable returning a fresh :class:`~baselines.policy.Policy`, or its importable
        path ``"module:attr"``. To run in worker processes under ``spawn`` or
        ``forkserver``, a callable must pickle (a module-level class or function).

    Raises
    ------
    ValueError
        For an empty or built-in name, or a path that is not ``"module:attr"``.
    TypeError
        If ``factory`` is neither callable nor a path.
    """
    _check_name(name)
    if name in _BUILT_IN or name in _LEARNED:
        raise ValueError(f"{name!r} is a built-in policy: register yours under another name")
    if isinstance(factory, str):
        module, _, attr = factory.partition(":")
        if not module or not attr:
            raise ValueError(f"a factory path must be 'module:attr' (e.g. 'mypkg.policies:MyPolicy'), got {factory!r}")
    elif not callable(factory):
        raise TypeError(f"factory must be callable or a 'module:attr' path, got {type(factory).__name__}")
    _registered[name] = factory


def unregister_policy(name: str) -> None:
    """Forget a policy registered with :func:`register_policy`.

    Raises
    ------
    ValueError
        If ``name`` was not registered (built-in policies cannot be removed).
    """
    if name not in _registered:
        raise ValueError(f"no policy {name!r} was registered (registered: {sorted(_registered) or 'none'})")
    del _registered[name]


def policy_names() -> tuple[str, ...]:
    """Every name :func:`make_policy` accepts now: built-in, learned, registered."""
    return (*POLICIES, *LEARNED, *_registered)


def is_known(name: str) -> bool:
    """True if :func:`make_policy` knows ``name``."""
    return name in _BUILT_IN or name in _LEARNED or name in _registered


def _resolve(factory: Callable | str) -> Callable:
    if not isinstance(factory, str):
        return factory
    module, _, attr = factory.partition(":")
    try:
        obj = importlib.import_module(module)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"cannot import the policy factory {factory!r}: {exc}") from exc
    return obj


def make_policy(name: str, **kwargs):
    """A fresh policy by name (see :func:`policy_names`), built with ``kwargs``.

    Raises
    ------
    ValueError
        For an unknown name (the message lists the known ones).
    """
    factory = _BUILT_IN.get(name) or _LEARNED.get(name) or _registered.get(name)
    if factory is None:
        hint = {"sb3": "; the sb3 policy needs stable-baselines3: pip install 'coopsweep[rl]'",
                "torchrl": "; the torchrl policy needs TorchRL: pip install 'coopsweep[torchrl]'"}.get(name, "")
        raise ValueError(f"unknown policy {name!r}: use one of {', '.join(policy_names())}{hint}")
    return _resolve(factory)(**kwargs)


def registered_factories(names: Iterable[str] | None = None, *, portable: bool = False) -> dict[str, Callable | str]:
    """The registered (not built-in) policies among ``names`` (default all), to send to worker processes.

    With ``portable=True``, check that each factory pickles, as a worker process under
    ``spawn`` or ``forkserver`` needs, and raise a ``ValueError`` that names the policy if not.
    """
    wanted = _registered if names is None else {n: _registered[n] for n in dict.fromkeys(names) if n in _registered}
    out = dict(wanted)
    if portable:
        for name, factory in out.items():
            try:
                pickle.dumps(factory)
            except (pickle.PicklingError, AttributeError, TypeError) as exc:
                raise ValueError(
                    f"policy {name!r} was registered with a factory that cannot be sent to worker processes "
                    f"({exc}): define it at module level, register it as a 'module:attr' path, or run with "
                    "processes=1"
                ) from None
    return out


def adopt(factories: dict[str, Callable | str]) -> None:
    """Register, in a worker process, the policies that the parent sent (see :func:`registered_factories`)."""
    for name, factory in factories.items():
        if _registered.get(name) is not factory:
            register_policy(name, factory)
