"""Linguistic variables and their terms (the fuzzy system's *database*, Zhai et al. 2009 §II).

A :class:`Term` is a named membership function (:mod:`fuzzyrl.fuzzy.membership`); a
:class:`LinguisticVariable` is a name, a range ``[low, high]`` with ``low < high`` and an
ordered tuple of terms.  Both are frozen dataclasses, validated at construction, so a
definition can be shared freely and compared with ``==``.

Takagi–Sugeno outputs use two extra term shapes that are not membership functions:
``singleton`` (a constant, zero-order) and ``linear`` with parameters
``(c0, c1, ..., cn)`` meaning ``c0 + c1 x1 + ... + cn xn`` over the system's inputs in
order (first-order).

Every number of a variable (its range, its default, its terms' parameters) lies within
±:data:`MAX_MAGNITUDE` (1e100).  Inference multiplies and sums such numbers over at most
10⁶ universe points and a bounded number of rules; with this bound no product or sum can
overflow a float, so a system that is accepted never yields NaN or infinity from its own
arithmetic (a range of ±1e308 would make every Mamdani output NaN).  A variable has at
most :data:`MAX_TERMS` (1000) terms.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy import membership

__all__ = ["KEYWORDS", "MAX_MAGNITUDE", "MAX_TERMS", "LinguisticVariable", "Term", "check_name"]

#: The largest magnitude of any number in a variable (range, default, term parameter).
MAX_MAGNITUDE = 1e100
#: The most terms of one variable.
MAX_TERMS = 1000

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

#: Words that cannot be variable or term names (they are FCL / rule-text keywords).
KEYWORDS = frozenset(
    """IF THEN IS AND OR NOT WITH RULE RULEBLOCK END_RULEBLOCK FUNCTION_BLOCK
    END_FUNCTION_BLOCK VAR_INPUT VAR_OUTPUT END_VAR FUZZIFY END_FUZZIFY DEFUZZIFY
    END_DEFUZZIFY TERM METHOD DEFAULT RANGE ACT ACCU REAL NC""".split()
)


def check_name(kind: str, name: Any, where: str = "") -> str:
    """Return ``name`` if it is an identifier and not a keyword, else raise ConfigError."""
    pre = f"{where}: " if where else ""
    if not isinstance(name, str) or not _NAME.match(name):
        raise ConfigError(
            f"{pre}{kind} name {name!r} must be an identifier ([A-Za-z_][A-Za-z0-9_]*)"
        )
    if name.upper() in KEYWORDS:
        raise ConfigError(f"{pre}{kind} name {name!r} is a reserved word")
    return name


@dataclass(frozen=True)
class Term:
    """A linguistic term: ``name`` with membership function ``shape(x, *params)``."""

    name: str
    shape: str
    params: tuple[float, ...]

    def __post_init__(self) -> None:
        check_name("term", self.name)
        where = f"term {self.name!r}"
        if self.shape == "linear":
            p = tuple(float(v) for v in self.params)
            if not p or not all(math.isfinite(v) for v in p):
                raise ConfigError(f"{where}: linear coefficients {self.params!r} must be finite")
        else:
            p = membership.check_params(self.shape, self.params, where)
        big = [v for v in p if abs(v) > MAX_MAGNITUDE]
        if big:
            raise ConfigError(f"{where}: parameter {big[0]!r} is outside ±{MAX_MAGNITUDE:g} "
                              "(larger numbers overflow the inference arithmetic)")
        object.__setattr__(self, "params", p)

    def __call__(self, x: ArrayLike) -> np.ndarray:
        """Membership degree of ``x`` (not defined for ``linear`` Sugeno terms)."""
        if self.shape == "linear":
            raise ConfigError(f"term {self.name!r} is a linear Sugeno output, not a fuzzy set")
        return membership.evaluate(self.shape, self.params, x)


@dataclass(frozen=True)
class LinguisticVariable:
    """A linguistic variable: ``name``, range ``[low, high]``, ``terms`` and an output default.

    ``default`` is what an *output* takes when no rule fires (IEC 61131-7 ``DEFAULT``);
    when not given it is the midpoint of the range.  Inputs ignore it.
    """

    name: str
    low: float
    high: float
    terms: tuple[Term, ...]
    default: float | None = None
    _index: dict[str, int] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        check_name("variable", self.name)
        where = f"variable {self.name!r}"
        try:
            low, high = float(self.low), float(self.high)
        except (TypeError, ValueError):
            raise ConfigError(
                f"{where}: range ({self.low!r}, {self.high!r}) is not numeric"
            ) from None
        if not (math.isfinite(low) and math.isfinite(high)):
            raise ConfigError(f"{where}: range ({low!r}, {high!r}) must be finite")
        if low >= high:
            raise ConfigError(f"{where}: range min {low!r} must be < max {high!r}")
        if max(abs(low), abs(high)) > MAX_MAGNITUDE:
            raise ConfigError(f"{where}: range ({low!r}, {high!r}) is outside ±{MAX_MAGNITUDE:g} "
                              "(larger numbers overflow the inference arithmetic)")
        terms = tuple(self.terms)
        if not terms:
            raise ConfigError(f"{where}: needs at least one term")
        if len(terms) > MAX_TERMS:
            raise ConfigError(f"{where}: has {len(terms):,} terms, more than the limit of {MAX_TERMS} (MAX_TERMS)")
        index: dict[str, int] = {}
        for i, t in enumerate(terms):
            if not isinstance(t, Term):
                raise ConfigError(f"{where}: term #{i} is {t!r}, not a Term")
            if t.name in index:
                raise ConfigError(f"{where}: term {t.name!r} is defined twice")
            index[t.name] = i
        default = 0.5 * (low + high) if self.default is None else self.default
        try:
            default = float(default)
        except (TypeError, ValueError):
            raise ConfigError(f"{where}: default {self.default!r} is not a number") from None
        if not math.isfinite(default) or abs(default) > MAX_MAGNITUDE:
            raise ConfigError(f"{where}: default {default!r} must be finite and within ±{MAX_MAGNITUDE:g}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)
        object.__setattr__(self, "terms", terms)
        object.__setattr__(self, "default", default)
        object.__setattr__(self, "_index", index)

    @property
    def term_names(self) -> tuple[str, ...]:
        """The term names in order."""
        return tuple(t.name for t in self.terms)

    def term(self, name: str) -> Term:
        """The term called ``name``; ConfigError listing the known terms otherwise."""
        i = self._index.get(name)
        if i is None:
            raise ConfigError(
                f"variable {self.name!r} has no term {name!r}; it has {', '.join(self.term_names)}"
            )
        return self.terms[i]

    def term_index(self, name: str) -> int:
        """Position of term ``name`` in :attr:`terms`."""
        self.term(name)
        return self._index[name]

    def universe(self, resolution: int) -> np.ndarray:
        """``resolution`` evenly spaced samples of ``[low, high]``."""
        return np.linspace(self.low, self.high, resolution)

    def fuzzify(self, x: ArrayLike) -> dict[str, np.ndarray]:
        """Membership of ``x`` in every term, as a mapping term name -> degrees."""
        return {t.name: t(x) for t in self.terms}

    @classmethod
    def uniform(
        cls,
        name: str,
        low: float,
        high: float,
        labels: Sequence[str] | Iterable[str],
        default: float | None = None,
    ) -> LinguisticVariable:
        """Evenly spaced triangles over ``[low, high]``, half-triangles at the two ends.

        With labels ``(S, M, B)`` on ``[0, 1]``: S peaks at 0, M at 0.5, B at 1, each
        reaching 0 at its neighbours' peaks (a strong fuzzy partition: degrees sum to 1).
        """
        names = list(labels)
        if len(names) < 2:
            raise ConfigError(f"variable {name!r}: uniform() needs at least two labels")
        peaks = np.linspace(float(low), float(high), len(names))
        step = float(peaks[1] - peaks[0])
        terms = tuple(
            Term(n, "triangle", (float(p) - step if i else float(p), float(p),
                                 float(p) + step if i < len(names) - 1 else float(p)))
            for i, (n, p) in enumerate(zip(names, peaks, strict=True))
        )
        return cls(name, low, high, terms, default)
