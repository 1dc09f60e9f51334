"""Every module's docstring examples run and print what they say (doctest, with ELLIPSIS).

The modules are discovered with :mod:`pkgutil`, so a new module is tested without
being listed here. A module whose examples need an optional extra is skipped when
that extra is missing (``pytest.importorskip``), never silently passed.
"""

from __future__ import annotations

import doctest
import importlib
import os
import pkgutil

import pytest

PACKAGES = ("areas", "planners", "sweep_env", "baselines")

#: Modules whose examples need an optional extra: {module: (import names)}.
EXTRAS = {
    "sweep_env.render": ("pygame", "imageio"),  # the render extra
    "baselines.ray_backend": ("ray",),  # the ray extra
    "sweep_env.torchrl_env": ("torchrl",),  # the torchrl extra
    "baselines.torchrl_policy": ("torchrl",),
    "baselines.benchmarl_task": ("benchmarl",),  # the benchmarl extra
}
#: Modules with no examples, and why; every other module must have some.
NO_EXAMPLES = {
    "baselines": "the package's __init__ only re-exports",
    "baselines.compare": "the sweep-compare command, run end to end in tests/test_baselines.py",
    "planners.cli": "the sweep-plan command, run end to end in tests/test_plan_cli.py",
}
#: Modules whose examples are not in place yet (another engineer's work in progress).
PENDING: dict[str, str] = {}


def _modules() -> list[str]:
    names = []
    for package in PACKAGES:
        pkg = importlib.import_module(package)
        names.append(package)
        names += [info.name for info in pkgutil.iter_modules(pkg.__path__, prefix=f"{package}.")]
    return sorted(names)


MODULES = _modules()


def _param(name):
    if name in PENDING:
        return pytest.param(name, marks=pytest.mark.xfail(strict=False, reason=PENDING[name]))
    return name


def test_every_package_is_found():
    # the discovery itself: each package and its core modules are in the list
    for name in ("areas.checks", "planners.pipeline", "sweep_env.sweep", "sweep_env.sweep_v0",
                 "baselines.harness"):
        assert name in MODULES
    assert set(EXTRAS) | set(NO_EXAMPLES) | set(PENDING) <= set(MODULES)


@pytest.mark.parametrize("name", [_param(name) for name in MODULES])
def test_docstring_examples(name, monkeypatch):
    for extra in EXTRAS.get(name, ()):
        pytest.importorskip(extra)
    monkeypatch.setenv("SDL_VIDEODRIVER", os.environ.get("SDL_VIDEODRIVER", "dummy"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS, report=True, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed (printed above)"
    if name not in NO_EXAMPLES:
        assert result.attempted > 0, f"{name} has no docstring examples: add an Examples section"
