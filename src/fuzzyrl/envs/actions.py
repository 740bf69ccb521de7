"""Actions are checked at the env boundary: a world refuses what its action space does not contain.

Every world's ``step`` (and the PettingZoo soccer env's, per agent) passes its action through
one of these before the action reaches a table, a kernel or the match:

* :func:`discrete_action` — a ``Discrete(n, start)`` action is an integer (a Python ``int``,
  a NumPy integer or a 0-d integer array, as :meth:`gymnasium.spaces.Discrete.contains`
  takes it) in ``[start, start + n)``; a float (even ``1.0``), ``None``, a string, a NumPy
  bool or an out-of-range integer is an :class:`~fuzzyrl.errors.ActionError`.  The common
  case costs one type test and one comparison.
* :func:`box_action` — a ``Box`` action is numbers of the space's size (a scalar for a
  one-element space), every one finite: NaN, ±inf, ``None`` and strings are refused.  With
  ``clip`` (the robot worlds, whose kinematics clip the steering angle and the speed,
  Cherroun & Boumehraz 2012 §II) a finite value outside the bounds is clipped to them, as
  Gymnasium's continuous control worlds do; without it, it is refused.
* :func:`need_reset` — the error of a ``step()`` before the first ``reset()``
  (:class:`gymnasium.error.ResetNeeded`, what Gymnasium's ``OrderEnforcing`` raises).

Messages name the world, the action and the space.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium.error import ResetNeeded

from fuzzyrl.errors import ActionError

__all__ = ["box_action", "discrete_action", "need_reset"]


def _show(action: Any) -> str:
    text = repr(action)
    return text if len(text) <= 60 else text[:57] + "..."


def discrete_action(where: str, action: Any, n: int, start: int = 0) -> int:
    """``action`` as an ``int`` when ``Discrete(n, start)`` holds it; an ActionError naming
    ``where`` (the world), the action and the space otherwise."""
    if type(action) is int:  # the common case first
        if start <= action < start + n:
            return action
    elif isinstance(action, int | np.integer) or (
        isinstance(action, np.ndarray) and action.shape == () and action.dtype.kind in "iu"
    ):
        a = int(action)
        if start <= a < start + n:
            return a
    space = f"Discrete({n})" if start == 0 else f"Discrete({n}, start={start})"
    what = "" if isinstance(action, int | np.integer | np.ndarray) else f" (a {type(action).__name__}, not an integer)"
    raise ActionError(f"{where}.step: action {_show(action)}{what} is not in the action space {space}")


def box_action(where: str, action: Any, space: Any, clip: bool = False) -> list[float]:
    """``action``'s values (flat, as floats) when it is finite numbers of the space's size (a
    scalar for a one-element space) within ``[space.low, space.high]`` — or, with ``clip``,
    clipped to them; an ActionError naming ``where``, the action and the space otherwise.
    (Plain floats: for the few values of a robot's command this is several times faster
    than NumPy's element-wise functions.)"""
    values: list[Any] | None
    try:
        if isinstance(action, np.ndarray) and action.dtype.kind in "fiu":
            values = action.ravel().tolist()
        elif isinstance(action, float | int | np.floating | np.integer) and not isinstance(action, bool | np.bool_):
            values = [float(action)]
        elif action is None or isinstance(action, str | bytes | dict | bool | np.bool_):
            values = None
        else:
            values = np.asarray(action, dtype=np.float64).ravel().tolist()
    except (TypeError, ValueError, OverflowError):
        values = None
    low, high = space.low.ravel().tolist(), space.high.ravel().tolist()
    if values is None or len(values) != len(low):
        raise ActionError(f"{where}.step: action {_show(action)} is not {len(low)} number(s) of the "
                          f"action space {space}")  # fmt: skip
    out = []
    for v, lo, hi in zip(values, low, high, strict=True):
        v = float(v)
        if not math.isfinite(v):
            raise ActionError(f"{where}.step: action {_show(action)} is not finite; the action space is {space}")
        if not lo <= v <= hi:
            if not clip:
                raise ActionError(f"{where}.step: action {_show(action)} is outside the action space {space}")
            v = lo if v < lo else hi
        out.append(v)
    return out


def need_reset(where: str) -> ResetNeeded:
    """The error of a ``step()`` before the first ``reset()``."""
    return ResetNeeded(f"{where}.step: call reset() before step()")
