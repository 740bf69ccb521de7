"""Fuzzy system definitions: Mamdani, Takagi–Sugeno and the center-average system.

All three share the five blocks of Zhai et al. 2009 §II (rule base, database, decision-making
unit, fuzzifier, defuzzifier) and differ in the last two steps:

* :class:`MamdaniSystem` — each rule's firing strength qualifies (``implication``) its
  consequent fuzzy set, the sets are aggregated (``aggregation``) and defuzzified
  (``defuzzification``) over a sampled universe of ``resolution`` points per output.
* :class:`SugenoSystem` — Takagi & Sugeno (1985): output terms are constants
  (``singleton``, zero-order) or ``linear`` functions of the inputs (first-order); the
  output is the firing-strength-weighted average of the rules' values (eq. 10 of Cherroun & Boumehraz 2012).
* :class:`CenterAverageSystem` — Zhai et al. 2009 eq. 3: product inference and the center-average
  defuzzifier ``r(x) = Σ_l r̄_l Π_i μ_{A_i^l}(x_i) / Σ_l Π_i μ_{A_i^l}(x_i)``, where r̄_l is
  where the consequent set B_l peaks (:func:`fuzzyrl.fuzzy.membership.peak`).

Operators (IEC 61131-7 names in brackets): ``and_method`` ``min`` [MIN], ``prod`` [PROD],
``bdif`` [BDIF, ``max(0, a + b - 1)``]; ``or_method`` ``max`` [MAX], ``asum`` [ASUM,
``a + b - ab``], ``bsum`` [BSUM, ``min(1, a + b)``]; NOT is ``1 - a``.  A rule's weight
multiplies its firing strength.

When no rule fires for an output (all strengths 0, e.g. an input the rule base leaves
uncovered) the output is its variable's ``default`` (the range midpoint unless given).
Inputs outside their range are clipped to it (``out_of_range="clip"``, the default) or
refused with a :class:`~fuzzyrl.errors.ConfigError` (``"raise"``); NaN is always refused.

A definition is frozen and validated at construction; errors name the offending rule,
variable or term.

Sizes are bounded as products, so a small file cannot ask for unbounded work or memory
(each limit is named in its error): at most :data:`MAX_VARIABLES` variables,
:data:`MAX_TERMS` terms per variable (:mod:`fuzzyrl.fuzzy.variables`), :data:`MAX_RULES`
rules, :data:`MAX_RULE_CELLS` for rules × (inputs + outputs) (the compiled rule tables) and,
for a Mamdani system, :data:`MAX_MAMDANI_SAMPLES` for ``resolution`` × the output terms
(the sampled consequent sets, 8 bytes each, kept for every call).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy.rules import Rule, parse_rule, walk
from fuzzyrl.fuzzy.variables import LinguisticVariable, check_name
from fuzzyrl.validation import check_choice, check_int

__all__ = [
    "MAX_MAMDANI_SAMPLES",
    "MAX_RULES",
    "MAX_RULE_CELLS",
    "MAX_VARIABLES",
    "AND_METHODS",
    "CenterAverageSystem",
    "DEFUZZIFICATION",
    "FuzzySystem",
    "MamdaniSystem",
    "OR_METHODS",
    "SugenoSystem",
]

AND_METHODS = ("min", "prod", "bdif")
OR_METHODS = ("max", "asum", "bsum")
IMPLICATIONS = ("min", "prod")
AGGREGATIONS = ("max", "sum", "bsum", "nsum")
DEFUZZIFICATION = ("centroid", "bisector", "mom", "som", "lom")
OUT_OF_RANGE = ("clip", "raise")

#: The most input and output variables of one system, together.
MAX_VARIABLES = 64
#: The most rules of one system.
MAX_RULES = 100_000
#: The most rules × (inputs + outputs) of one system (the compiled rule tables' cells).
MAX_RULE_CELLS = 2_000_000
#: The most ``resolution`` × output terms of a Mamdani system (sampled membership values).
MAX_MAMDANI_SAMPLES = 2_000_000


def _as_rule(r: Any, i: int) -> Rule:
    if isinstance(r, Rule):
        return r
    if isinstance(r, str):
        return parse_rule(r)
    raise ConfigError(f"rule #{i + 1} is {r!r}; expected a Rule or rule text")


@dataclass(frozen=True)
class FuzzySystem:
    """Fields and validation common to every system (not used directly)."""

    inputs: tuple[LinguisticVariable, ...]
    outputs: tuple[LinguisticVariable, ...]
    rules: tuple[Rule, ...]
    name: str = "fis"
    and_method: str = "min"
    or_method: str = "max"
    out_of_range: str = "clip"
    _compiled: Any = field(init=False, repr=False, compare=False, hash=False, default=None)

    kind: ClassVar[str] = "base"

    def __post_init__(self) -> None:
        check_name("system", self.name)
        inputs, outputs = tuple(self.inputs), tuple(self.outputs)
        rules = tuple(_as_rule(r, i) for i, r in enumerate(self.rules))
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "outputs", outputs)
        object.__setattr__(self, "rules", rules)
        where = f"system {self.name!r}"
        if not inputs:
            raise ConfigError(f"{where}: needs at least one input variable")
        if not outputs:
            raise ConfigError(f"{where}: needs at least one output variable")
        n_vars = len(inputs) + len(outputs)
        if n_vars > MAX_VARIABLES:
            raise ConfigError(f"{where}: has {n_vars} variables, more than the limit of "
                              f"{MAX_VARIABLES} (MAX_VARIABLES)")
        if len(rules) > MAX_RULES:
            raise ConfigError(f"{where}: has {len(rules):,} rules, more than the limit of "
                              f"{MAX_RULES:,} (MAX_RULES)")
        if len(rules) * n_vars > MAX_RULE_CELLS:
            raise ConfigError(f"{where}: {len(rules):,} rules × {n_vars} variables = "
                              f"{len(rules) * n_vars:,}, more than the limit of {MAX_RULE_CELLS:,} "
                              "(MAX_RULE_CELLS)")
        seen: set[str] = set()
        for v in inputs + outputs:
            if not isinstance(v, LinguisticVariable):
                raise ConfigError(f"{where}: {v!r} is not a LinguisticVariable")
            if v.name in seen:
                raise ConfigError(f"{where}: variable {v.name!r} is defined twice")
            seen.add(v.name)
        check_choice("and_method", self.and_method, AND_METHODS, where)
        check_choice("or_method", self.or_method, OR_METHODS, where)
        check_choice("out_of_range", self.out_of_range, OUT_OF_RANGE, where)
        ins = {v.name: v for v in inputs}
        outs = {v.name: v for v in outputs}
        for i, rule in enumerate(rules):
            rw = f"{where}, rule #{i + 1} '{rule}'"
            for p in walk(rule.antecedent):
                if p.variable not in ins:
                    kind = "an output" if p.variable in outs else "not a variable"
                    raise ConfigError(f"{rw}: {p.variable!r} in the IF part is {kind}; "
                                      f"inputs are {', '.join(ins)}")
                if p.term not in ins[p.variable].term_names:
                    raise ConfigError(f"{rw}: input {p.variable!r} has no term {p.term!r}; "
                                      f"it has {', '.join(ins[p.variable].term_names)}")
            for var, term in rule.consequents:
                if var not in outs:
                    kind = "an input" if var in ins else "not a variable"
                    raise ConfigError(f"{rw}: {var!r} in the THEN part is {kind}; "
                                      f"outputs are {', '.join(outs)}")
                if term not in outs[var].term_names:
                    raise ConfigError(f"{rw}: output {var!r} has no term {term!r}; "
                                      f"it has {', '.join(outs[var].term_names)}")
        self._check_outputs(where)

    def _check_outputs(self, where: str) -> None:
        for v in self.outputs:
            for t in v.terms:
                if t.shape in ("linear", "singleton"):
                    raise ConfigError(
                        f"{where}: output {v.name!r} term {t.name!r} is a {t.shape} "
                        "(a Sugeno conclusion); use SugenoSystem"
                    )

    @property
    def input_names(self) -> tuple[str, ...]:
        """Input variable names in order."""
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Output variable names in order."""
        return tuple(v.name for v in self.outputs)

    def variable(self, name: str) -> LinguisticVariable:
        """The input or output variable called ``name``."""
        for v in self.inputs + self.outputs:
            if v.name == name:
                return v
        raise ConfigError(f"system {self.name!r} has no variable {name!r}")

    def rules_text(self) -> str:
        """The rule base as text, one numbered rule a line."""
        return "\n".join(f"{i + 1:>3}: {r}" for i, r in enumerate(self.rules))


@dataclass(frozen=True)
class MamdaniSystem(FuzzySystem):
    """Mamdani & Assilian (1975) inference over a sampled output universe.

    ``implication`` is ``min`` (clip) or ``prod`` (scale); ``aggregation`` is ``max``,
    ``sum`` (plain sum), ``bsum`` (``min(1, Σ)``) or ``nsum`` (``Σ / max(1, max_x Σ)``);
    ``defuzzification`` is ``centroid``, ``bisector``, ``mom``, ``som`` or ``lom``.

    The universe of each output is ``linspace(low, high, resolution)``; consequent sets
    are the piecewise-linear interpolants of their samples.  With ``min`` implication the
    aggregate is also evaluated where each set crosses its activation level, so clipped
    plateaus are exact and the centroid is the exact centre of gravity of the piecewise
    linear aggregate — the same construction as scikit-fuzzy's ``ControlSystem``.
    """

    implication: str = "min"
    aggregation: str = "max"
    defuzzification: str = "centroid"
    resolution: int = 201

    kind: ClassVar[str] = "mamdani"

    def __post_init__(self) -> None:
        super().__post_init__()
        where = f"system {self.name!r}"
        check_choice("implication", self.implication, IMPLICATIONS, where)
        check_choice("aggregation", self.aggregation, AGGREGATIONS, where)
        check_choice("defuzzification", self.defuzzification, DEFUZZIFICATION, where)
        object.__setattr__(self, "resolution",
                           check_int("resolution", self.resolution, 2, 1_000_000, where))
        n_terms = sum(len(v.terms) for v in self.outputs)
        if self.resolution * n_terms > MAX_MAMDANI_SAMPLES:
            raise ConfigError(f"{where}: resolution {self.resolution:,} × {n_terms} output terms = "
                              f"{self.resolution * n_terms:,} samples, more than the limit of "
                              f"{MAX_MAMDANI_SAMPLES:,} (MAX_MAMDANI_SAMPLES); lower the RESOLUTION "
                              "or use fewer output terms")


@dataclass(frozen=True)
class SugenoSystem(FuzzySystem):
    """Takagi–Sugeno inference, zero- or first-order, by weighted average.

    Output terms are ``singleton`` constants or ``linear`` coefficients
    ``(c0, c1, ..., cn)`` over the inputs in order.  ``aggregation="sum"`` (default) gives
    the classic per-rule weighted average ``Σ_r w_r z_r / Σ_r w_r``; ``"max"`` first
    combines the rules sharing a conclusion by maximum (FCL ``ACCU : MAX`` with ``COGS``).
    """

    aggregation: str = "sum"

    kind: ClassVar[str] = "sugeno"

    def __post_init__(self) -> None:
        super().__post_init__()
        check_choice("aggregation", self.aggregation, ("sum", "max"), f"system {self.name!r}")

    def _check_outputs(self, where: str) -> None:
        n = len(self.inputs)
        for v in self.outputs:
            for t in v.terms:
                if t.shape not in ("singleton", "linear"):
                    raise ConfigError(f"{where}: Sugeno output {v.name!r} term {t.name!r} is a "
                                      f"{t.shape}; expected singleton or linear")
                if t.shape == "linear" and len(t.params) != n + 1:
                    raise ConfigError(f"{where}: linear term {t.name!r} of {v.name!r} needs "
                                      f"{n + 1} coefficients (c0 and one per input), "
                                      f"got {len(t.params)}")

    @property
    def order(self) -> int:
        """0 when every conclusion is a constant, else 1."""
        return int(any(t.shape == "linear" for v in self.outputs for t in v.terms))


@dataclass(frozen=True)
class CenterAverageSystem(FuzzySystem):
    """Zhai et al. 2009 eq. 3: sum-product inference with the center-average defuzzifier.

    The T-norm defaults to the product (``and_method="prod"``); each consequent set is
    reduced to the point where it peaks, and the output is the strength-weighted average
    of those points over all rules.
    """

    and_method: str = "prod"

    kind: ClassVar[str] = "center_average"

    def _check_outputs(self, where: str) -> None:
        for v in self.outputs:
            for t in v.terms:
                if t.shape == "linear":
                    raise ConfigError(f"{where}: output {v.name!r} term {t.name!r} is linear "
                                      "(a first-order Sugeno conclusion); use SugenoSystem")


def make_system(kind: str, **kwargs: Any) -> FuzzySystem:
    """Build a system by kind name (``mamdani``, ``sugeno``, ``center_average``)."""
    classes: dict[str, type[FuzzySystem]] = {
        "mamdani": MamdaniSystem,
        "sugeno": SugenoSystem,
        "center_average": CenterAverageSystem,
    }
    check_choice("kind", kind, tuple(classes))
    return classes[kind](**kwargs)
