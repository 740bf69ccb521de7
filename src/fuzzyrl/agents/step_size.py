"""Step sizes α for tabular updates.

* :class:`ConstantStepSize` (or a :class:`~fuzzyrl.agents.schedules.Schedule` over time):
  ``α_t``;
* :class:`VisitCountStepSize`: ``α = 1 / n(s, a)^power`` where ``n(s, a)`` counts the
  updates of the pair, this one included.  ``power = 1`` is the sample average, the setting
  of Costello's thesis (Costello 2007 §3.3) and of Poole's GridWorld.

``make_step_size`` accepts a float, a schedule (or a schedule table such as
``{kind = "linear", start = 0.5, end = 0.05, duration = 10000}``), ``"1/n"`` or a step-size
object; a boolean is refused.  :func:`_step_size` (compiled) is the one formula: the TD
updates of :mod:`fuzzyrl.agents.compiled.tabular` and :meth:`value` both call it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from fuzzyrl.agents.schedules import SCHEDULE_KINDS, Schedule, _sched, as_schedule, schedule_from_dict
from fuzzyrl.errors import ConfigError
from fuzzyrl.validation import check_range

SCHEDULED, VISIT_COUNT = 0, 1


@njit(cache=True, inline="always")
def _step_size(kind: float, a0: float, a1: float, a2: float, a3: float, t: int, n_sa: int) -> float:
    """α at step ``t`` for the ``n_sa``-th update of the pair: ``1 / n_sa^a1`` when ``kind`` is
    ``VISIT_COUNT``, else the schedule ``[a0 (its kind), a1, a2, a3]`` at ``t``."""
    if kind == VISIT_COUNT:
        return 1.0 / math.pow(n_sa, a1)
    return _sched(int(a0), a1, a2, a3, t)


@dataclass(frozen=True)
class ConstantStepSize:
    """α from a schedule over the step counter (a constant when given a float)."""

    schedule: Schedule
    code = SCHEDULED

    def value(self, t: int, n_sa: int) -> float:
        p = self.params()
        return float(_step_size(float(SCHEDULED), p[0], p[1], p[2], p[3], int(t), int(n_sa)))

    def params(self) -> np.ndarray:
        return np.concatenate([[float(self.schedule.code)], self.schedule.params()])

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "scheduled", "schedule": self.schedule.to_dict()}


@dataclass(frozen=True)
class VisitCountStepSize:
    """``α = 1 / n(s,a)^power``, ``0.5 < power ≤ 1`` keeps the Robbins–Monro conditions."""

    power: float = 1.0
    code = VISIT_COUNT

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "power", check_range("power", self.power, 0.0, 1.0, low_inclusive=False, where="VisitCountStepSize")
        )

    def value(self, t: int, n_sa: int) -> float:
        return float(_step_size(float(VISIT_COUNT), 0.0, self.power, 0.0, 0.0, int(t), int(n_sa)))

    def params(self) -> np.ndarray:
        return np.array([0.0, self.power, 0.0, 0.0, 0.0])

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "visit_count", "power": self.power}


StepSize = ConstantStepSize | VisitCountStepSize


def make_step_size(alpha: Any, where: str) -> StepSize:
    """Turn the user's ``alpha`` into a step-size object, checking ``0 < α ≤ 1``."""
    if isinstance(alpha, ConstantStepSize | VisitCountStepSize):
        step: StepSize = alpha
    elif isinstance(alpha, str):
        if alpha.replace(" ", "") not in ("1/n", "1/n(s,a)"):
            raise ConfigError(f"{where}: alpha={alpha!r} is not understood; use a float in (0, 1], a schedule or '1/n'")
        step = VisitCountStepSize()
    elif isinstance(alpha, dict):
        step = step_size_from_dict(alpha, where)
    else:
        sched = as_schedule(alpha, "alpha", where)
        sched.check_within("alpha", 0.0, 1.0, where, low_open=True)
        step = ConstantStepSize(sched)
    return step


def step_size_from_dict(data: dict[str, Any], where: str) -> StepSize:
    """A step size from a table: ``{kind = "visit_count", power = ...}``, what
    :meth:`ConstantStepSize.to_dict` writes (``kind = "scheduled"``), or a schedule table
    itself (``{kind = "linear", start = ..., end = ..., duration = ...}``, ``"constant"``,
    ``"exponential"``)."""
    kind = data.get("kind")
    if kind == "visit_count":
        extra = set(data) - {"kind", "power"}
        if extra:
            raise ConfigError(f"{where}: a visit_count step size takes only 'power', not {sorted(extra)}")
        return VisitCountStepSize(data.get("power", 1.0))
    if kind == "scheduled":
        sched = schedule_from_dict(data.get("schedule", {}), where)
    elif kind in SCHEDULE_KINDS:
        sched = schedule_from_dict(data, where)
    else:
        kinds = ", ".join(repr(k) for k in ("visit_count", "scheduled", *SCHEDULE_KINDS))
        raise ConfigError(f"{where}: alpha = {data!r} is not a step size; kinds are {kinds}")
    sched.check_within("alpha", 0.0, 1.0, where, low_open=True)
    return ConstantStepSize(sched)
