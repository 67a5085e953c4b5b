"""Argument checks shared by the Python API: a clear ``ValueError`` instead of the extension's
``OverflowError`` or a silent truncation."""

from __future__ import annotations

import math
import numbers


def whole_number(value, name: str, minimum: int, maximum: int = 2**64 - 1) -> int:
    """``value`` as an int if it is a whole number in ``[minimum, maximum]``, else ValueError."""
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not math.isfinite(value)
        or value != int(value)
    ):
        raise ValueError(f"{name}: {value!r} is not a whole number")
    if not minimum <= int(value) <= maximum:
        raise ValueError(f"{name}: {value!r} is outside the allowed range [{minimum}, {maximum}]")
    return int(value)


def seed_value(seed, name: str = "seed", count: int = 1) -> int:
    """``seed`` as an int if it is an integer (Python or numpy) that seeds ``count`` envs
    ``seed + i`` within the core's unsigned 64-bit seeds, else ValueError (rather than wrapping
    round to a seed already in use)."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise ValueError(f"{name}: {seed!r} must be one integer")
    top = 2**64 - count
    if not 0 <= int(seed) <= top:
        what = "" if count == 1 else f" (env i gets {name} + i, {count} envs)"
        raise ValueError(f"{name}: {seed!r} is outside the allowed range [0, {top}]{what}")
    return int(seed)
