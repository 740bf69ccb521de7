"""Small checks that raise :class:`~fuzzyrl.errors.ConfigError` with an actionable message.

Each check names the parameter, where it came from (``where``) and what is allowed, and is
meant to run at construction time, never inside a hot loop.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fuzzyrl.errors import ConfigError


def _prefix(where: str | None) -> str:
    return f"{where}: " if where else ""


def as_finite_float(name: str, value: Any, where: str | None = None) -> float:
    """Return ``value`` as a finite float or raise naming ``name`` (a bool is not a number:
    ``alpha = true`` in a TOML file is refused, not read as 1.0)."""
    if isinstance(value, bool | np.bool_):
        raise ConfigError(f"{_prefix(where)}{name}={value!r} is a boolean; expected a finite float")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{_prefix(where)}{name}={value!r} is not a number; expected a finite float") from None
    if not math.isfinite(out):
        raise ConfigError(f"{_prefix(where)}{name}={value!r} is not finite; expected a finite float")
    return out


def check_range(
    name: str,
    value: Any,
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
    where: str | None = None,
) -> float:
    """Return ``value`` as a float inside the given interval, or raise a ConfigError."""
    out = as_finite_float(name, value, where)
    ok = True
    if low is not None:
        ok = ok and (out >= low if low_inclusive else out > low)
    if high is not None:
        ok = ok and (out <= high if high_inclusive else out < high)
    if not ok:
        lo = "-inf" if low is None else repr(low)
        hi = "inf" if high is None else repr(high)
        lb = "[" if low_inclusive and low is not None else "("
        hb = "]" if high_inclusive and high is not None else ")"
        raise ConfigError(f"{_prefix(where)}{name}={value!r} is outside the allowed range {lb}{lo}, {hi}{hb}")
    return out


def check_int(name: str, value: Any, low: int | None = None, high: int | None = None, where: str | None = None) -> int:
    """Return ``value`` as an int inside ``[low, high]``, refusing bools, floats with a fraction."""
    if isinstance(value, bool) or not _is_integral(value):
        raise ConfigError(f"{_prefix(where)}{name}={value!r} is not an integer")
    out = int(value)
    if (low is not None and out < low) or (high is not None and out > high):
        lo = "-inf" if low is None else str(low)
        hi = "inf" if high is None else str(high)
        raise ConfigError(f"{_prefix(where)}{name}={value!r} is outside the allowed range [{lo}, {hi}]")
    return out


def _is_integral(value: Any) -> bool:
    try:
        return int(value) == value
    except (TypeError, ValueError, OverflowError):
        return False


def check_choice(name: str, value: Any, allowed: tuple[str, ...] | list[str], where: str | None = None) -> str:
    """Return ``value`` if it is one of ``allowed``, else raise listing the choices."""
    if value not in allowed:
        raise ConfigError(
            f"{_prefix(where)}{name}={value!r} is not allowed; choose one of {', '.join(map(repr, allowed))}"
        )
    return str(value)
