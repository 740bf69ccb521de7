"""Schedules: a parameter (ε, temperature, step size) as a function of the time step ``t``.

A schedule is a small immutable object: a numeric code and parameters ``a, b, c``, the
declared form that :func:`_sched` (compiled) evaluates.  :meth:`Schedule.value` calls it too,
so a schedule has one formula, read by the per-step and the compiled code alike.  ``t``
counts the environment steps the agent has taken, so a schedule's state is the agent's
step counter: it survives save and load with it.

Kinds:

* :class:`Constant` — ``v``;
* :class:`Linear` — from ``start`` to ``end`` over ``duration`` steps, then ``end``;
* :class:`Exponential` — ``end + (start − end)·decay^t`` (falling when ``start > end``,
  rising when ``start < end``; Zhai et al. 2009 uses a temperature schedule of this kind).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from typing import Any, ClassVar

import numpy as np
from numba import njit

from fuzzyrl.errors import ConfigError
from fuzzyrl.validation import check_int, check_range

CONSTANT, LINEAR, EXPONENTIAL = 0, 1, 2


@njit(cache=True, inline="always")
def _sched(kind: int, a: float, b: float, c: float, t: int) -> float:
    """The schedule of kind ``kind`` with parameters ``a, b, c`` (:meth:`Schedule.params`) at
    step ``t``: ``a``; ``a + (b − a)·min(t/c, 1)``; ``b + (a − b)·c^t``; NaN for another kind."""
    if kind == CONSTANT:
        return a
    if kind == LINEAR:
        frac = t / c
        if frac > 1.0:
            frac = 1.0
        return a + (b - a) * frac
    if kind == EXPONENTIAL:
        return b + (a - b) * math.pow(c, float(t))  # a float exponent: libm pow
    return np.nan


@dataclass(frozen=True)
class Schedule:
    """Base class; see the module docstring."""

    kind: ClassVar[str] = "schedule"
    code: ClassVar[int] = -1

    def value(self, t: int) -> float:
        """The value at step ``t`` (:func:`_sched`, the compiled formula)."""
        return float(_sched(self.code, *self._abc, int(t)))

    @functools.cached_property
    def _abc(self) -> tuple[float, float, float]:
        a, b, c, _ = self.params()
        return float(a), float(b), float(c)

    def params(self) -> np.ndarray:
        """``float64[4]`` parameters ``[a, b, c, 0]`` for the compiled evaluator."""
        raise NotImplementedError

    def bounds(self) -> tuple[float, float]:
        """The smallest and largest value the schedule ever takes."""
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, **asdict(self)}

    def check_within(
        self, name: str, low: float | None, high: float | None, where: str, *, low_open: bool = False
    ) -> Schedule:
        """Raise a ConfigError if any value of the schedule leaves ``[low, high]``."""
        lo, hi = self.bounds()
        for label, v in (("smallest", lo), ("largest", hi)):
            bad = (low is not None and (v <= low if low_open else v < low)) or (high is not None and v > high)
            if bad:
                lb = "(" if low_open else "["
                raise ConfigError(
                    f"{where}: {name} schedule {self!r} reaches {label} value {v!r}, outside the "
                    f"allowed range {lb}{low if low is not None else '-inf'}, "
                    f"{high if high is not None else 'inf'}]"
                )
        return self


@dataclass(frozen=True)
class Constant(Schedule):
    """The same value at every step."""

    v: float
    kind: ClassVar[str] = "constant"
    code: ClassVar[int] = CONSTANT

    def __post_init__(self) -> None:
        object.__setattr__(self, "v", check_range("v", self.v, where="Constant"))

    def params(self) -> np.ndarray:
        return np.array([self.v, 0.0, 0.0, 0.0])

    def bounds(self) -> tuple[float, float]:
        return self.v, self.v


@dataclass(frozen=True)
class Linear(Schedule):
    """``start + (end − start)·min(t/duration, 1)``."""

    start: float
    end: float
    duration: int
    kind: ClassVar[str] = "linear"
    code: ClassVar[int] = LINEAR

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", check_range("start", self.start, where="Linear"))
        object.__setattr__(self, "end", check_range("end", self.end, where="Linear"))
        object.__setattr__(self, "duration", check_int("duration", self.duration, 1, where="Linear"))

    def params(self) -> np.ndarray:
        return np.array([self.start, self.end, float(self.duration), 0.0])

    def bounds(self) -> tuple[float, float]:
        return min(self.start, self.end), max(self.start, self.end)


@dataclass(frozen=True)
class Exponential(Schedule):
    """``end + (start − end)·decay^t`` with ``0 < decay ≤ 1``."""

    start: float
    end: float
    decay: float
    kind: ClassVar[str] = "exponential"
    code: ClassVar[int] = EXPONENTIAL

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", check_range("start", self.start, where="Exponential"))
        object.__setattr__(self, "end", check_range("end", self.end, where="Exponential"))
        object.__setattr__(
            self,
            "decay",
            check_range("decay", self.decay, 0.0, 1.0, low_inclusive=False, where="Exponential"),
        )

    def params(self) -> np.ndarray:
        return np.array([self.start, self.end, self.decay, 0.0])

    def bounds(self) -> tuple[float, float]:
        return min(self.start, self.end), max(self.start, self.end)


_KINDS: dict[str, type[Schedule]] = {c.kind: c for c in (Constant, Linear, Exponential)}
#: the ``kind`` names of the schedules (what a schedule table's ``kind`` may be)
SCHEDULE_KINDS: tuple[str, ...] = tuple(_KINDS)


def schedule_from_dict(data: dict[str, Any], where: str = "schedule") -> Schedule:
    """Rebuild a schedule from :meth:`Schedule.to_dict` output; unknown kinds are refused."""
    if not isinstance(data, dict) or data.get("kind") not in _KINDS:
        raise ConfigError(f"{where}: {data!r} is not a schedule; kinds are {sorted(_KINDS)}")
    cls = _KINDS[data["kind"]]
    fields = {k: v for k, v in data.items() if k != "kind"}
    try:
        return cls(**fields)
    except TypeError as exc:
        raise ConfigError(f"{where}: bad fields for a {data['kind']} schedule: {exc}") from None


def as_schedule(value: float | Schedule, name: str, where: str) -> Schedule:
    """A float becomes a :class:`Constant`; a schedule is returned as it is (one of the kinds
    :func:`_sched` evaluates: a subclass of its own has no compiled form and is refused)."""
    if isinstance(value, Schedule):
        if value.code not in (CONSTANT, LINEAR, EXPONENTIAL) or type(value).value is not Schedule.value:
            raise ConfigError(f"{where}: {name} schedule {value!r} has no compiled form (its own code or "
                              f"value()); schedules are {', '.join(SCHEDULE_KINDS)}")
        return value
    if isinstance(value, dict):
        return schedule_from_dict(value, where)
    return Constant(check_range(name, value, where=where))
