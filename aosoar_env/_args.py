"""Argument checks shared by the Python API: a clear ``ValueError`` instead of the extension's
``OverflowError`` or a silent truncation."""

from __future__ import annotations

import fnmatch
import math
import numbers
import os
import warnings

from .errors import AOSoarError


def whole_number(value, name: str, minimum: int, maximum: int = 2**64 - 1) -> int:
    """``value`` as an int if it is a whole number in ``[minimum, maximum]``, else ValueError."""
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not math.isfinite(value)
        or value != int(value)
    ):
        raise AOSoarError(f"{name}: {value!r} is not a whole number")
    if not minimum <= int(value) <= maximum:
        raise AOSoarError(f"{name}: {value!r} is outside the allowed range [{minimum}, {maximum}]")
    return int(value)


def flag(value, name: str) -> bool:
    """``value`` if it is a bool (or numpy's), else AOSoarError: ``bool("no")`` is True."""
    import numpy as np

    if not isinstance(value, (bool, np.bool_)):
        raise AOSoarError(f"{name}: {value!r} must be True or False")
    return bool(value)


def optional_number(value, name: str) -> float | None:
    """``value`` as a float if it is a real number (None stays None), else AOSoarError: a string
    such as ``"5"`` or a bool is refused, not converted."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise AOSoarError(f"{name}: {value!r} must be a number")
    return float(value)


def seed_value(seed, name: str = "seed", count: int = 1) -> int:
    """``seed`` as an int if it is an integer (Python or numpy) that seeds ``count`` envs
    ``seed + i`` within the core's unsigned 64-bit seeds, else ValueError (rather than wrapping
    round to a seed already in use)."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise AOSoarError(f"{name}: {seed!r} must be one integer")
    top = 2**64 - count
    if not 0 <= int(seed) <= top:
        what = "" if count == 1 else f" (env i gets {name} + i, {count} envs)"
        raise AOSoarError(f"{name}: {seed!r} is outside the allowed range [0, {top}]{what}")
    return int(seed)


# The TOML files a configuration folder may hold (a copy of ``configs/``); ``tasks/`` is a folder.
# The crates' own files come from the core; the baselines read ``aosearch.toml`` and training
# settings ``train_*.toml`` (``aosoar_baselines``, which this package never imports).
BASELINE_FILES = ("aosearch.toml", "train_*.toml")


def config_files() -> tuple[str, ...]:
    """The names (and ``fnmatch`` patterns) of the TOML files a configuration folder may hold."""
    from . import _core

    return (*_core.CONFIG_FILES, *BASELINE_FILES)


def config_folder(config) -> str | None:
    """``config`` as a path (None stays None), with a warning for any TOML file or folder in it
    that no part of AOSoar reads (``aicraft.toml``, ``task/``: the built-in aircraft or task would
    fly without a word)."""
    if config is None:
        return None
    path = os.fspath(config)
    if os.path.isdir(path):
        files = config_files()

        def known(f):
            return any(fnmatch.fnmatchcase(f, pattern) for pattern in files)

        def unread(f):
            sub = os.path.join(path, f)
            if os.path.isdir(sub):
                # A configuration folder of its own inside (configs/chain) is meant.
                nested = any(
                    os.path.isfile(os.path.join(sub, c)) for c in os.listdir(sub) if known(c)
                )
                return f != "tasks" and not f.startswith(".") and not nested
            return f.endswith(".toml") and not known(f)

        unknown = sorted(f for f in os.listdir(path) if unread(f))
        if unknown:
            warnings.warn(
                f"config {path}: {', '.join(unknown)} not read (a configuration folder's files are"
                f" {', '.join(files)} and tasks/*.toml)",
                stacklevel=3,
            )
    return path


def wind_argument(wind):
    """A ``wind`` argument as the core takes it: None (the task's wind), ``"model"``, a path to
    a TOML file with a ``wind`` (as a task has), or a dict ``{"fields": [...], "placement": ...}``
    (see ``docs/wind.md``) whose paths become strings and whose arrays become float64."""
    import numpy as np

    if wind is None or isinstance(wind, str):
        return wind
    if isinstance(wind, os.PathLike):
        return os.fspath(wind)
    if not isinstance(wind, dict):
        raise AOSoarError(
            f"wind: {wind!r} is not None, 'model', a path to a TOML file or a dict with 'fields'"
        )
    out = dict(wind)
    fields = out.get("fields")
    if isinstance(fields, (list, tuple)):
        out["fields"] = []
        for f in fields:
            if isinstance(f, dict):
                f = dict(f)
                if isinstance(f.get("path"), os.PathLike):
                    f["path"] = os.fspath(f["path"])
                for k in ("x", "z", "u", "w"):
                    if k in f:
                        f[k] = np.ascontiguousarray(f[k], dtype=np.float64)
            out["fields"].append(f)
    return out
