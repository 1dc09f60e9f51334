"""Argument checks shared by every layer: numbers, integers, flags and fractions.

One definition of how a bad argument is reported, so that the environment, the
planners, the procedural maps, the renderer and the harness all say the same
thing: what the argument is called, what was given, and what is allowed.

Examples
--------
>>> check_number(2, "radius")
2.0
>>> check_number(0.0, "weight", minimum=0.0)
0.0
>>> check_number(-1, "radius")
Traceback (most recent call last):
...
ValueError: radius must be a finite number > 0, got -1
>>> check_int(3, "n_robots", minimum=1)
3
>>> check_fraction(0.5, "team_ratio", allow_zero=True)
0.5
"""

from __future__ import annotations

import math
import os
import tempfile
from numbers import Real
from pathlib import Path

import numpy as np

__all__ = ["check_bool", "check_fraction", "check_int", "check_number", "check_output_dir", "check_output_file"]


def check_number(value, name: str, *, minimum: float | None = None, maximum: float | None = None,
                 positive: bool | None = None) -> float:
    """A finite real number, as float.

    Parameters
    ----------
    value
        What the caller gave.
    name : str
        The argument's name, for the message.
    minimum, maximum : float, optional
        Inclusive bounds.
    positive : bool, optional
        Require ``value > 0``. The default is True unless ``minimum`` is given
        (pass ``positive=False`` with no bounds for any finite number).

    Raises
    ------
    TypeError
        If ``value`` is not a real number (``bool`` is not a number here).
    ValueError
        If it is not finite or out of bounds.
    """
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}")
    v = float(value)
    if positive is None:
        positive = minimum is None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if positive and not v > 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    if minimum is not None and v < minimum:
        raise ValueError(f"{name} must be >= {minimum:g}, got {value!r}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be <= {maximum:g}, got {value!r}")
    return v


def check_int(value, name: str, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """An integer (Python or numpy), as int, within inclusive bounds.

    Raises
    ------
    TypeError
        If ``value`` is not an integer (``bool`` and ``2.0`` are not).
    ValueError
        If it is out of bounds.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {value!r}")
    return int(value)


def check_fraction(value, name: str, *, allow_zero: bool = False) -> float:
    """A fraction in (0, 1], or [0, 1] with ``allow_zero``."""
    v = check_number(value, name, minimum=0.0)
    if v > 1.0 or (v == 0.0 and not allow_zero):
        span = "[0, 1]" if allow_zero else "(0, 1]"
        raise ValueError(f"{name} must be a fraction in {span}, got {value!r}")
    return v


def check_bool(value, name: str) -> bool:
    """True or False (not 0/1, not a string)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_output_file(path, flag: str) -> None:
    """Fail early (``ValueError``) if ``path`` cannot be written; its missing folders are made.

    For the command lines, before any work: a directory, a file that cannot be opened
    for writing, a device that refuses a byte (``/dev/full``) or a folder that cannot be
    made is reported with the option's name. An existing file's contents are kept.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{flag} {path} is a directory: give a file name")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{flag} {path}: cannot create its folder {path.parent} ({exc.strerror or exc})") from None
    try:
        if path.is_file():
            with open(path, "ab"):
                pass  # write access, contents kept
        elif path.exists():
            # a device or pipe: one byte without blocking (/dev/full refuses it, /dev/null takes it)
            fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
            try:
                os.write(fd, b"\n")
            finally:
                os.close(fd)
        else:
            with tempfile.NamedTemporaryFile(dir=path.parent, prefix=".coopsweep-"):
                pass
    except OSError as exc:
        raise ValueError(f"{flag} {path} is not writable ({exc.strerror or exc})") from None


def check_output_dir(path, flag: str) -> None:
    """Fail early (``ValueError``) unless ``path`` is, or can be made, a folder that files can be written to."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{flag} {path} exists and is not a directory: give a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise ValueError(f"{flag} {path} is not a folder files can be written to ({exc.strerror or exc})") from None
