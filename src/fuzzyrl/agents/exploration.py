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
  made even when nothing ties.
* **ε-greedy**: ``u`` decides explore (``u < ε``) or exploit; exploring draws a second ``u``
  and takes action ``floor(u · n_actions)``; exploiting is greedy as above;
* **Boltzmann**: ``p(a) ∝ exp((Q(s,a) − max Q(s)) / T)``; one ``u``, and the first action
  whose cumulative probability exceeds ``u``.

ε and T are schedules over the agent's step counter (rising or falling temperature).

The rules are written once, compiled (:func:`_rule`, :func:`_probability`,
:func:`_expected`), given the next uniforms of the stream; the compiled loops of
:mod:`fuzzyrl.agents.compiled.tabular` read them from blocks (``u[pa], u[pa + 1]``), a compiled loop over a
Generator draws them as the rule reads them (:func:`_draw_choice`), and a call from Python
(:meth:`Exploration.select`, a learner's per-step loop) draws them one ``rng.random()`` at a
time, only as many as the rule reads (:func:`select_from`), so any
:data:`~fuzzyrl.policies.RandomStream` (a Generator, a
:class:`~fuzzyrl.training.streams.ScriptedStream`) works.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numba import njit

from fuzzyrl.agents.schedules import Schedule, as_schedule
from fuzzyrl.errors import ConfigError
from fuzzyrl.policies import RandomStream, greedy_action  # noqa: F401 - re-exported
from fuzzyrl.runtime_args import runtime_int

GREEDY, EPSILON_GREEDY, BOLTZMANN = 0, 1, 2
#: how the greedy rule breaks ties (see the module docstring)
TIE_BREAKS: tuple[str, ...] = ("uniform", "random_start")
UNIFORM, RANDOM_START = 0, 1  # their codes
#: the most uniforms one choice reads (ε-greedy: explore or not, then the action or the tie)
CHOICE_DRAWS = 2


@njit(cache=True)
def _tied(q: Any, s: int, best: float, n_ties: int, u: float) -> int:
    """The ``floor(u · n_ties)``-th action of row ``s`` whose value is ``best``."""
    pick = int(u * n_ties)
    if pick > n_ties - 1:
        pick = n_ties - 1
    n = q.shape[1]
    for a in range(n):
        if q[s, a] == best:
            if pick == 0:
                return a
            pick -= 1
    return n - 1


@njit(cache=True)
def _random_start(q: Any, s: int, u: float) -> int:
    """The thesis's max search: from action ``floor(u · n)``, cyclically, the first strict maximum."""
    n = q.shape[1]
    start = int(u * n)
    if start > n - 1:
        start = n - 1
    best_a = start
    best = q[s, start]
    for k in range(1, n):
        a = (start + k) % n
        if q[s, a] > best:
            best_a = a
            best = q[s, a]
    return best_a


@njit(cache=True)
def _explore(u: float, n: int) -> int:
    a = int(u * n)
    return a if a < n else n - 1


@njit(cache=True, inline="always")
def row_best(q: Any, s: int) -> float:
    """``max_a q[s, a]`` (the first of equal maxima: the value is the same)."""
    best = q[s, 0]
    for a in range(1, q.shape[1]):
        if q[s, a] > best:
            best = q[s, a]
    return best


@njit(cache=True)
def _boltzmann(q: Any, s: int, temp: float, u: float) -> int:
    """Boltzmann's pick for ``u``: the first action whose cumulative weight exceeds ``u`` times the total."""
    n = q.shape[1]
    best = row_best(q, s)
    total = 0.0
    for a in range(n):
        total += math.exp((q[s, a] - best) / temp)
    x = u * total
    acc = 0.0
    for a in range(n - 1):
        acc += math.exp((q[s, a] - best) / temp)
        if x < acc:
            return a
    return n - 1


@njit(cache=True, inline="always")
def _rule(q: Any, s: int, expl: int, param: float, u0: float, u1: float, tie: int) -> tuple[int, int]:
    """The exploration policy ``expl`` (``param``: ε or T now; ``tie``: ``UNIFORM`` or
    ``RANDOM_START``) at row ``s`` given the next two uniforms ``u0, u1`` of the agent's
    stream; returns ``(action, how many of them it read)`` (the module docstring's order)."""
    n_a = q.shape[1]
    if expl == BOLTZMANN:
        return _boltzmann(q, s, param, u0), 1
    used = 0
    if expl == EPSILON_GREEDY:
        if u0 < param:
            return _explore(u1, n_a), 2
        used = 1
        u0 = u1
    if tie == RANDOM_START:
        return _random_start(q, s, u0), used + 1
    a = 0
    best = q[s, 0]
    n_ties = 1
    for j in range(1, n_a):
        v = q[s, j]
        if v > best:
            best = v
            a = j
            n_ties = 1
        elif v == best:
            n_ties += 1
    if n_ties > 1:
        return _tied(q, s, best, runtime_int(n_ties), u0), used + 1
    return a, used


@njit(cache=True, inline="always")
def _choose_tie(q: Any, s: int, expl: int, param: float, u: Any, pa: int, tie: int) -> tuple[int, int]:
    """:func:`_rule` reading the uniforms ``u[pa], u[pa + 1]`` of a block (two must be
    there); returns ``(action, next pa)``."""
    a, used = _rule(q, s, expl, param, u[pa], u[pa + 1], tie)
    return a, pa + used


@njit(cache=True, inline="always")
def choose_in_block(q: Any, s: int, expl: int, param: float, u: Any, pa: int) -> tuple[int, int]:
    """:func:`_choose_tie` with the uniform tie-break."""
    return _choose_tie(q, s, expl, param, u, pa, UNIFORM)


_UNREAD = 0.0
"""What the rule is given for a uniform not drawn yet: a value in ``[0, 1)``, so every index
the rule computes from it is in range (a NaN made ``floor(u · n)`` an out-of-range index);
the result of such a call is never used, only its count of uniforms read."""


@njit(cache=True)
def _draw_choice(q: Any, s: int, expl: int, param: float, rng: Any, tie: int) -> int:
    """:func:`_rule` drawing from the Generator ``rng`` only the uniforms it reads (greedy reads
    none when one action is best; the exploring rules always read the first)."""
    if expl == GREEDY:
        a, used = _rule(q, s, expl, param, _UNREAD, _UNREAD, tie)
        if used == 0:
            return a
    u0 = rng.random()
    a, used = _rule(q, s, expl, param, u0, _UNREAD, tie)
    if used > 1:
        a, used = _rule(q, s, expl, param, u0, rng.random(), tie)
    return a


@njit(cache=True)
def _probe(q: Any, s: int, expl: int, param: float, u: Any, tie: int) -> tuple[int, int]:
    return _rule(q, s, expl, param, u[0], u[1], tie)


_NO_DRAWS = np.full(CHOICE_DRAWS, _UNREAD)


def select_from(q: np.ndarray, s: int, expl: int, param: float, tie: int, rng: RandomStream) -> int:
    """:func:`_choose_tie` called from Python, drawing from ``rng`` one ``random()`` at a time and
    only the uniforms the rule reads: the rule is run on the draws so far (:data:`_UNREAD`
    beyond them) and, when it read past them, run again with one more draw (it has no side
    effects; whether it reads a uniform depends only on the ones before it)."""
    buf = _NO_DRAWS.copy()
    n = 0
    while True:
        a, used = _probe(q, s, expl, param, buf, tie)
        if used <= n:
            return int(a)
        buf[n] = rng.random()
        n += 1


@njit(cache=True, inline="always")
def _probability(q: Any, s: int, a: int, expl: int, param: float, tie: int, best: float, n_ties: int) -> float:
    """π(a|s) of ε-greedy (``param`` ε) or greedy (``param`` 0); ``best`` and ``n_ties``: the
    row's maximum and how many actions reach it.  Random start: ``1/n`` per start whose
    cyclic search ends on ``a``."""
    n = q.shape[1]
    p = param / n
    if q[s, a] != best:
        return p
    if tie == UNIFORM:
        return p + (1.0 - param) / n_ties
    share = 0.0
    for start in range(n):
        b = start
        while q[s, b] != best:
            b = (b + 1) % n
        if b == a:
            share += 1.0 / n
    return p + (1.0 - param) * share


@njit(cache=True, inline="always")
def _max_ties(q: Any, s: int) -> tuple[float, int]:
    n = q.shape[1]
    best = row_best(q, s)
    n_ties = 0
    for a in range(n):
        if q[s, a] == best:
            n_ties += 1
    return best, n_ties


@njit(cache=True, inline="always")
def _expected(q: Any, s: int, expl: int, param: float, tie: int) -> float:
    """Σ_a π(a|s) Q(s,a) for the exploration policy (``param``: ε or T, 0 for greedy)."""
    n = q.shape[1]
    best, n_ties = _max_ties(q, s)
    if expl == BOLTZMANN:
        total = 0.0
        acc = 0.0
        for a in range(n):
            w = math.exp((q[s, a] - best) / param)
            total += w
            acc += w * q[s, a]
        return acc / total
    eps = param if expl == EPSILON_GREEDY else 0.0
    out = 0.0
    for a in range(n):
        out += _probability(q, s, a, expl, eps, tie, best, n_ties) * q[s, a]
    return out


@njit(cache=True)
def _probabilities(q: Any, expl: int, param: float, tie: int) -> Any:
    """π(·|s) of row 0 of ``q``."""
    n = q.shape[1]
    out = np.empty(n)
    best, n_ties = _max_ties(q, 0)
    if expl == BOLTZMANN:
        total = 0.0
        for a in range(n):
            out[a] = math.exp((q[0, a] - best) / param)
            total += out[a]
        return out / total
    eps = param if expl == EPSILON_GREEDY else 0.0
    for a in range(n):
        out[a] = _probability(q, 0, a, expl, eps, tie, best, n_ties)
    return out


def _as_row(q_row: Any) -> np.ndarray:
    return np.ascontiguousarray(q_row, dtype=np.float64).reshape(1, -1)


def greedy_action_random_start(q_row: Any, rng: RandomStream) -> int:
    """The thesis's greedy rule: the max search starts at a random action and keeps the first
    strict maximum met going round (one draw always; see the module docstring)."""
    return select_from(_as_row(q_row), 0, GREEDY, 0.0, RANDOM_START, rng)


def greedy_probabilities(q_row: np.ndarray, tie_break: str = "uniform") -> np.ndarray:
    """The greedy policy's action probabilities: uniform over the tied maxima, or, for the
    thesis's rule, the share of start actions whose cyclic search ends on each of them."""
    return _probabilities(_as_row(q_row), GREEDY, 0.0, TIE_BREAKS.index(tie_break))


def _check_tie_break(value: Any, where: str) -> str:
    if value not in TIE_BREAKS:
        raise ConfigError(f"{where}: tie_break={value!r} is not one of {', '.join(TIE_BREAKS)}")
    return str(value)


class Exploration(Protocol):
    code: int

    @property
    def tie(self) -> int:
        """The tie-break's code (``UNIFORM``, ``RANDOM_START``)."""
        ...

    @property
    def compiled(self) -> bool:
        """Whether loops that know only the uniform tie-break (fuzzy Q-learning's, Dyna's)
        implement this strategy; the tabular learners' loops implement every strategy."""
        ...

    def param(self, t: int) -> float:
        """ε or T at step ``t`` (0 for greedy)."""
        ...

    def select(self, q_row: Any, t: int, rng: RandomStream) -> int: ...

    def probabilities(self, q_row: np.ndarray, t: int) -> np.ndarray: ...

    def params(self) -> np.ndarray: ...

    def to_dict(self) -> dict[str, Any]: ...


class _Rule:
    """``select`` and ``probabilities`` of a strategy, through the compiled rules."""

    code: int
    tie: int

    def param(self, t: int) -> float:
        return 0.0

    def select(self, q_row: Any, t: int, rng: RandomStream) -> int:
        return select_from(_as_row(q_row), 0, self.code, self.param(t), self.tie, rng)

    def probabilities(self, q_row: np.ndarray, t: int) -> np.ndarray:
        return _probabilities(_as_row(q_row), self.code, self.param(t), self.tie)


def _tie_dict(tie_break: str) -> dict[str, Any]:
    return {} if tie_break == "uniform" else {"tie_break": tie_break}


@dataclass(frozen=True)
class Greedy(_Rule):
    """Always the greedy action; ``tie_break`` ``"uniform"`` (ties at random) or
    ``"random_start"`` (the thesis's max search from a random element)."""

    tie_break: str = "uniform"
    code = GREEDY

    def __post_init__(self) -> None:
        _check_tie_break(self.tie_break, "Greedy")

    @property
    def compiled(self) -> bool:
        return self.tie_break == "uniform"

    @property
    def tie(self) -> int:  # type: ignore[override]
        return TIE_BREAKS.index(self.tie_break)

    def params(self) -> np.ndarray:
        return np.zeros(5)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "greedy", **_tie_dict(self.tie_break)}


@dataclass(frozen=True)
class EpsilonGreedy(_Rule):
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

    @property
    def tie(self) -> int:  # type: ignore[override]
        return TIE_BREAKS.index(self.tie_break)

    def param(self, t: int) -> float:
        return self.epsilon.value(t)

    def params(self) -> np.ndarray:
        return np.concatenate([[float(self.epsilon.code)], self.epsilon.params()])

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "epsilon_greedy", "epsilon": self.epsilon.to_dict(), **_tie_dict(self.tie_break)}


@dataclass(frozen=True)
class Boltzmann(_Rule):
    """Softmax over Q with temperature T (a float or schedule, T > 0)."""

    temperature: Schedule
    code = BOLTZMANN
    tie = UNIFORM
    compiled = True

    def __init__(self, temperature: float | Schedule = 1.0) -> None:
        sched = as_schedule(temperature, "temperature", "Boltzmann")
        sched.check_within("temperature", 0.0, None, "Boltzmann", low_open=True)
        object.__setattr__(self, "temperature", sched)

    def param(self, t: int) -> float:
        return self.temperature.value(t)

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
