"""Exploration strategies: how a behaviour's evaluation function picks an action from Q.

Every random draw goes through ``rng.random()`` (a :class:`numpy.random.Generator` or any
object with that method, such as :class:`~fuzzyrl.training.streams.ScriptedStream`), in this
fixed order, on every path (per-step Python, compiled, batched):

* **greedy** with ties: the tied maxima are counted; only when there are two or more is one
  ``u`` drawn and the ``floor(u · n_ties)``-th tied action (in index order) taken, so ties are
  broken uniformly at random (``tie_break="uniform"``, the default);
* **greedy, the thesis's rule** (``tie_break="random_start"``, Costello 2007 §3.3.2: "which
  element to start from when performing the sort that maximizes over Q-values"): one ``u``
  is drawn at *every* greedy choice, the search starts at action ``floor(u · n_actions)``,
  runs through the actions cyclically and keeps the first strict maximum.  Tied maxima are
  then not equally likely (the one after a run of lower values is favoured), and a draw is
  made even when nothing ties.  It runs on the per-step path only (``compiled`` is False).
* **ε-greedy**: ``u`` decides explore (``u < ε``) or exploit; exploring draws a second ``u``
  and takes action ``floor(u · n_actions)``; exploiting is greedy as above;
* **Boltzmann**: ``p(a) ∝ exp((Q(s,a) − max Q(s)) / T)``; one ``u``, and the first action
  whose cumulative probability exceeds ``u``.

ε and T are schedules over the agent's step counter (rising or falling temperature).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from fuzzyrl.agents.schedules import Schedule, as_schedule
from fuzzyrl.errors import ConfigError
from fuzzyrl.policies import RandomStream, greedy_action

GREEDY, EPSILON_GREEDY, BOLTZMANN = 0, 1, 2
#: how the greedy rule breaks ties (see the module docstring)
TIE_BREAKS: tuple[str, ...] = ("uniform", "random_start")


def greedy_action_random_start(q_row: Any, rng: RandomStream) -> int:
    """The thesis's greedy rule: the max search starts at a random action and keeps the first
    strict maximum met going round (one draw always; see the module docstring)."""
    n = len(q_row)
    start = min(int(rng.random() * n), n - 1)
    best_a, best = start, q_row[start]
    for k in range(1, n):
        a = (start + k) % n
        if q_row[a] > best:
            best_a, best = a, q_row[a]
    return best_a


def greedy_probabilities(q_row: np.ndarray, tie_break: str = "uniform") -> np.ndarray:
    """The greedy policy's action probabilities: uniform over the tied maxima, or, for the
    thesis's rule, the share of start actions whose cyclic search ends on each of them."""
    q = np.asarray(q_row, dtype=np.float64)
    best = q == q.max()
    if tie_break == "uniform":
        return best / best.sum()
    n = len(q)
    out = np.zeros(n)
    for start in range(n):
        a = start
        while not best[a]:
            a = (a + 1) % n
        out[a] += 1.0 / n
    return out


def _check_tie_break(value: Any, where: str) -> str:
    if value not in TIE_BREAKS:
        raise ConfigError(f"{where}: tie_break={value!r} is not one of {', '.join(TIE_BREAKS)}")
    return str(value)


def _greedy_rule(tie_break: str) -> Callable[[Any, RandomStream], int]:
    return greedy_action if tie_break == "uniform" else greedy_action_random_start


class Exploration(Protocol):
    code: int

    @property
    def compiled(self) -> bool:
        """Whether the compiled loops implement this strategy (else learn() runs per step)."""
        ...

    def select(self, q_row: Any, t: int, rng: RandomStream) -> int: ...

    def probabilities(self, q_row: np.ndarray, t: int) -> np.ndarray: ...

    def params(self) -> np.ndarray: ...

    def to_dict(self) -> dict[str, Any]: ...


def _tie_dict(tie_break: str) -> dict[str, Any]:
    return {} if tie_break == "uniform" else {"tie_break": tie_break}


@dataclass(frozen=True)
class Greedy:
    """Always the greedy action; ``tie_break`` ``"uniform"`` (ties at random) or
    ``"random_start"`` (the thesis's max search from a random element)."""

    tie_break: str = "uniform"
    code = GREEDY

    def __post_init__(self) -> None:
        _check_tie_break(self.tie_break, "Greedy")

    @property
    def compiled(self) -> bool:
        return self.tie_break == "uniform"

    def select(self, q_row: Any, t: int, rng: RandomStream) -> int:
        return _greedy_rule(self.tie_break)(q_row, rng)

    def probabilities(self, q_row: np.ndarray, t: int) -> np.ndarray:
        return greedy_probabilities(q_row, self.tie_break)

    def params(self) -> np.ndarray:
        return np.zeros(5)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "greedy", **_tie_dict(self.tie_break)}


@dataclass(frozen=True)
class EpsilonGreedy:
    """Explore with probability ε (a float or schedule in [0, 1]), else greedy.

    Costello's "90% exploitation" (Costello 2007) is ``EpsilonGreedy(0.1)``; his learner's max
    search from a random element is ``EpsilonGreedy(0.1, tie_break="random_start")``.
    """

    epsilon: Schedule
    tie_break: str
    code = EPSILON_GREEDY

    def __init__(self, epsilon: float | Schedule = 0.1, tie_break: str = "uniform") -> None:
        sched = as_schedule(epsilon, "epsilon", "EpsilonGreedy")
        sched.check_within("epsilon", 0.0, 1.0, "EpsilonGreedy")
        object.__setattr__(self, "epsilon", sched)
        object.__setattr__(self, "tie_break", _check_tie_break(tie_break, "EpsilonGreedy"))

    @property
    def compiled(self) -> bool:
        return self.tie_break == "uniform"

    def select(self, q_row: Any, t: int, rng: RandomStream) -> int:
        if rng.random() < self.epsilon.value(t):
            n = len(q_row)
            return min(int(rng.random() * n), n - 1)
        return _greedy_rule(self.tie_break)(q_row, rng)

    def probabilities(self, q_row: np.ndarray, t: int) -> np.ndarray:
        eps = self.epsilon.value(t)
        return eps / len(q_row) + (1.0 - eps) * greedy_probabilities(q_row, self.tie_break)

    def params(self) -> np.ndarray:
        return np.concatenate([[float(self.epsilon.code)], self.epsilon.params()])

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "epsilon_greedy", "epsilon": self.epsilon.to_dict(), **_tie_dict(self.tie_break)}


@dataclass(frozen=True)
class Boltzmann:
    """Softmax over Q with temperature T (a float or schedule, T > 0)."""

    temperature: Schedule
    code = BOLTZMANN
    compiled = True

    def __init__(self, temperature: float | Schedule = 1.0) -> None:
        sched = as_schedule(temperature, "temperature", "Boltzmann")
        sched.check_within("temperature", 0.0, None, "Boltzmann", low_open=True)
        object.__setattr__(self, "temperature", sched)

    def probabilities(self, q_row: np.ndarray, t: int) -> np.ndarray:
        temp = self.temperature.value(t)
        q = np.asarray(q_row, dtype=np.float64)
        w = np.exp((q - q.max()) / temp)
        return w / w.sum()

    def select(self, q_row: Any, t: int, rng: RandomStream) -> int:
        temp = self.temperature.value(t)
        n = len(q_row)
        best = max(q_row)
        weights = [math.exp((q_row[a] - best) / temp) for a in range(n)]
        u = rng.random() * sum(weights)
        acc = 0.0
        for a in range(n - 1):
            acc += weights[a]
            if u < acc:
                return a
        return n - 1

    def params(self) -> np.ndarray:
        return np.concatenate([[float(self.temperature.code)], self.temperature.params()])

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "boltzmann", "temperature": self.temperature.to_dict()}


def make_exploration(value: Any, where: str) -> Exploration:
    """Accept an exploration object, a dict from :meth:`to_dict`, ``"greedy"``, or a float ε."""
    if isinstance(value, Greedy | EpsilonGreedy | Boltzmann):
        return value
    if value is None or value == "greedy":
        return Greedy()
    if isinstance(value, dict):
        kind = value.get("kind")
        if kind == "greedy":
            return Greedy(_check_tie_break(value.get("tie_break", "uniform"), where))
        need = {"epsilon_greedy": "epsilon", "boltzmann": "temperature"}.get(str(kind))
        if need is not None and need not in value:
            raise ConfigError(f"{where}: exploration {value!r} has no {need!r}; e.g. {need} = 0.1 or a schedule table")
        if kind == "epsilon_greedy":
            tie = _check_tie_break(value.get("tie_break", "uniform"), where)
            return EpsilonGreedy(as_schedule(value["epsilon"], "epsilon", where), tie)
        if kind == "boltzmann":
            return Boltzmann(as_schedule(value["temperature"], "temperature", where))
        raise ConfigError(f"{where}: exploration kind {kind!r} is unknown; use greedy, epsilon_greedy, boltzmann")
    if isinstance(value, int | float | Schedule) and not isinstance(value, bool):
        return EpsilonGreedy(value)
    raise ConfigError(
        f"{where}: exploration={value!r} is not understood; pass EpsilonGreedy(...), Boltzmann(...), "
        "'greedy' or a float epsilon"
    )
