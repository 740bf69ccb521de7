"""fuzzylite's language (FLL): read and write the systems fuzzyrl can evaluate.

FLL is the text format of fuzzylite and pyfuzzylite (Rada-Vilela, *fuzzylite: a fuzzy logic
control library*, https://fuzzylite.com; the format is ``FllImporter`` / ``FllExporter``):
one ``key: value`` per line under ``Engine:``, ``InputVariable:``, ``OutputVariable:`` and
``RuleBlock:``; ``#`` starts a comment.  :func:`read_fll` / :func:`parse_fll` read it,
:func:`write_fll` writes it; ``parse_fll(write_fll(s)) == s`` for every system FLL can hold.

What maps (fuzzylite's names left, fuzzyrl's right):

* terms — ``Triangle a b c`` → triangle, ``Trapezoid a b c d`` → trapezoid, ``Gaussian mean sd``
  → gaussian, ``Bell center width slope`` → bell ``(width, slope, center)``, ``Sigmoid
  inflection slope`` → sigmoid, ``Discrete x1 y1 ...`` → points (both constant beyond the end
  points), ``Ramp start end`` → points ``(start, 0), (end, 1)``; on a Takagi–Sugeno output
  ``Constant v`` → singleton and ``Linear c1 ... cn k`` → linear ``(k, c1, ..., cn)``.  A height
  other than 1 is refused.
* ``conjunction`` ``Minimum`` / ``AlgebraicProduct`` / ``BoundedDifference`` → ``and_method``
  min / prod / bdif; ``disjunction`` ``Maximum`` / ``AlgebraicSum`` / ``BoundedSum`` →
  ``or_method`` max / asum / bsum (``none`` → min / max); ``implication`` ``Minimum`` /
  ``AlgebraicProduct`` → min / prod; ``activation`` ``General`` only.
* ``defuzzifier`` ``Centroid`` / ``Bisector`` / ``MeanOfMaximum`` / ``SmallestOfMaximum`` /
  ``LargestOfMaximum`` with a resolution (fuzzylite's 1000 when none is given) → :class:`MamdaniSystem` (``aggregation``
  ``Maximum`` / ``UnboundedSum`` / ``BoundedSum`` → max / sum / bsum); ``WeightedAverage``
  (``Automatic`` or ``TakagiSugeno``) → :class:`SugenoSystem` (``aggregation`` ``none`` or
  ``UnboundedSum`` → sum, ``Maximum`` → max, as fuzzylite 8 groups the activations of one term).

Differences to know: fuzzyrl clips inputs to their range (fuzzylite's ``lock-range: true``;
:func:`write_fll` writes that, and a file's ``lock-range: false`` is read as clipping too); an
output's ``default: nan`` (fuzzylite's "no rule fired" answer) is read as fuzzyrl's default,
the range's midpoint; fuzzylite's ``Centroid`` integrates by the midpoint rule over
``resolution`` rectangles while fuzzyrl's Mamdani centroid is exact over the piecewise-linear
sampled sets, so Mamdani outputs agree to the quadrature's error, not to the last digit
(Takagi–Sugeno outputs agree exactly).  Everything else — hedges, other terms or operators,
several rule blocks or conflicting output settings, ``lock-previous``, ``enabled: false``,
Tsukamoto, ``WeightedSum`` — is an :class:`FLLSyntaxError` naming the line.
:class:`CenterAverageSystem` has no FLL counterpart (write it as FCL).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy._lexer import FuzzySyntaxError
from fuzzyrl.fuzzy.rules import And, Expr, Is, Not, Rule, parse_rule
from fuzzyrl.fuzzy.systems import CenterAverageSystem, FuzzySystem, MamdaniSystem, SugenoSystem
from fuzzyrl.fuzzy.variables import LinguisticVariable, Term

__all__ = ["FLLSyntaxError", "parse_fll", "read_fll", "write_fll"]

#: fuzzylite's resolution of an integral defuzzifier whose line names none (``Centroid``)
FUZZYLITE_RESOLUTION = 1000
#: the largest FLL text read (characters), as for FCL: a bound before any parsing
MAX_FLL_CHARS = 4_000_000


class FLLSyntaxError(FuzzySyntaxError):
    """An FLL text that cannot be read: ``line`` says where, the message what is allowed."""


_AND = {"Minimum": "min", "AlgebraicProduct": "prod", "BoundedDifference": "bdif", "none": "min"}
_OR = {"Maximum": "max", "AlgebraicSum": "asum", "BoundedSum": "bsum", "none": "max"}
_IMPL = {"Minimum": "min", "AlgebraicProduct": "prod"}
_MAMDANI_AGG = {"Maximum": "max", "UnboundedSum": "sum", "BoundedSum": "bsum"}
_SUGENO_AGG = {"none": "sum", "UnboundedSum": "sum", "Maximum": "max"}
_INTEGRAL = {"Centroid": "centroid", "Bisector": "bisector", "MeanOfMaximum": "mom",
             "SmallestOfMaximum": "som", "LargestOfMaximum": "lom"}  # fmt: skip
_SECTIONS = ("Engine", "InputVariable", "OutputVariable", "RuleBlock")
_KEYS = {
    "Engine": {"description"},
    "InputVariable": {"description", "enabled", "range", "lock-range", "term"},
    "OutputVariable": {"description", "enabled", "range", "lock-range", "aggregation", "defuzzifier",
                       "default", "lock-previous", "term"},
    "RuleBlock": {"description", "enabled", "conjunction", "disjunction", "implication", "activation", "rule"},
}  # fmt: skip
_TERMS = ("Triangle", "Trapezoid", "Gaussian", "Bell", "Sigmoid", "Discrete", "Ramp", "Constant", "Linear")


class _Section:
    def __init__(self, kind: str, name: str, line: int) -> None:
        self.kind, self.name, self.line = kind, name, line
        self.entries: list[tuple[str, str, int]] = []

    def last(self, key: str) -> tuple[str, int] | None:
        found = [(v, n) for k, v, n in self.entries if k == key]
        return found[-1] if found else None


def _fail(message: str, line: int, expected: str = "") -> FLLSyntaxError:
    return FLLSyntaxError(message, line, 1, expected)


def _number(text: str, line: int, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise _fail(f"{what} {text!r} is not a number", line, "a number") from None


def _sections(text: str) -> list[_Section]:
    out: list[_Section] = []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        key, colon, value = line.partition(":")
        key, value = key.strip(), value.strip()
        if not colon:
            raise _fail(f"{line!r} is not 'key: value'", n, "'key: value'")
        if key in _SECTIONS:
            if key != "Engine" and not value:
                raise _fail(f"{key} has no name", n, "a name")
            out.append(_Section(key, value, n))
            continue
        if not out:
            raise _fail(f"{key!r} comes before any Engine, InputVariable, OutputVariable or RuleBlock", n,
                        "'Engine: name'")  # fmt: skip
        sec = out[-1]
        if key not in _KEYS[sec.kind]:
            raise _fail(f"{sec.kind} {sec.name!r}: {key!r} is not read by fuzzyrl; it reads "
                        f"{', '.join(sorted(_KEYS[sec.kind]))}", n)  # fmt: skip
        sec.entries.append((key, value, n))
    return out


def _check_common(sec: _Section) -> None:
    enabled = sec.last("enabled")
    if enabled is not None and enabled[0] != "true":
        raise _fail(f"{sec.kind} {sec.name!r}: 'enabled: {enabled[0]}' is refused (fuzzyrl evaluates every part)",
                    enabled[1], "enabled: true")  # fmt: skip


def _range(sec: _Section) -> tuple[float, float]:
    got = sec.last("range")
    if got is None:
        raise _fail(f"{sec.kind} {sec.name!r} has no 'range: min max'", sec.line, "range: min max")
    parts = got[0].split()
    if len(parts) != 2:
        raise _fail(f"{sec.kind} {sec.name!r}: range {got[0]!r} must be two numbers", got[1], "range: min max")
    return _number(parts[0], got[1], "range"), _number(parts[1], got[1], "range")


def _term(value: str, line: int, output_sugeno: bool, n_inputs: int) -> Term:
    parts = value.split()
    if len(parts) < 2:
        raise _fail(f"term {value!r} needs a name and a type", line, "term: name Type parameters")
    name, kind, raw = parts[0], parts[1], parts[2:]
    if kind not in _TERMS:
        raise _fail(f"term {name!r}: type {kind!r} is not read by fuzzyrl; it reads {', '.join(_TERMS)}", line)
    p = [_number(x, line, f"term {name!r} parameter") for x in raw]
    sugeno_only = kind in ("Constant", "Linear")
    if sugeno_only != output_sugeno:
        where = "a WeightedAverage output" if output_sugeno else "an input or a Mamdani output"
        raise _fail(f"term {name!r}: {kind} on {where} is not read by fuzzyrl", line)
    count = {"Triangle": 3, "Trapezoid": 4, "Gaussian": 2, "Bell": 3, "Sigmoid": 2, "Ramp": 2, "Constant": 1}
    if kind in count:
        n = count[kind]
        if len(p) not in (n, n + 1) or (kind == "Constant" and len(p) != 1):
            raise _fail(f"term {name!r}: {kind} takes {n} parameters (and an optional height), got {len(p)}", line)
        if len(p) == n + 1:
            if p[-1] != 1.0:
                raise _fail(f"term {name!r}: height {p[-1]!r} is refused (fuzzyrl's terms reach 1)", line)
            p = p[:-1]
    elif kind == "Discrete":
        if len(p) % 2:
            if p[-1] != 1.0:
                raise _fail(f"term {name!r}: height {p[-1]!r} is refused (fuzzyrl's terms reach 1)", line)
            p = p[:-1]
    elif len(p) != n_inputs + 1:  # Linear
        raise _fail(f"term {name!r}: Linear needs {n_inputs + 1} coefficients (one per input, then the "
                    f"constant), got {len(p)}", line)  # fmt: skip
    shape, params = {
        "Triangle": lambda: ("triangle", p), "Trapezoid": lambda: ("trapezoid", p),
        "Gaussian": lambda: ("gaussian", p), "Bell": lambda: ("bell", [p[1], p[2], p[0]]),
        "Sigmoid": lambda: ("sigmoid", p), "Discrete": lambda: ("points", p),
        "Ramp": lambda: ("points", [p[0], 0.0, p[1], 1.0] if p[0] < p[1] else [p[1], 1.0, p[0], 0.0]),
        "Constant": lambda: ("singleton", p), "Linear": lambda: ("linear", [p[-1], *p[:-1]]),
    }[kind]()  # fmt: skip
    if kind == "Ramp" and p[0] == p[1]:
        raise _fail(f"term {name!r}: Ramp with start == end ({p[0]!r}) is refused", line)
    try:
        return Term(name, shape, tuple(params))
    except ConfigError as exc:
        raise _fail(str(exc), line) from None


def _variable(sec: _Section, output_sugeno: bool, n_inputs: int) -> LinguisticVariable:
    _check_common(sec)
    low, high = _range(sec)
    terms = [_term(v, n, output_sugeno, n_inputs) for k, v, n in sec.entries if k == "term"]
    default: float | None = None
    got = sec.last("default")
    if got is not None:
        d = _number(got[0], got[1], "default")
        default = d if math.isfinite(d) else None
    try:
        return LinguisticVariable(sec.name, low, high, tuple(terms), default)
    except ConfigError as exc:
        raise _fail(str(exc), sec.line) from None


def _one_setting(outputs: list[_Section], key: str, default: str) -> tuple[str, int]:
    """The value of ``key`` shared by every output (fuzzyrl's settings are per system)."""
    values = [(o.last(key) or (default, o.line)) for o in outputs]
    first = values[0]
    for v, n in values[1:]:
        if v != first[0]:
            raise _fail(f"OutputVariable: {key} {v!r} differs from {first[0]!r} (line {first[1]}); fuzzyrl "
                        "applies one setting to every output", n)  # fmt: skip
    return first


def _rule(text: str, line: int) -> Rule:
    try:
        return parse_rule(text)
    except FuzzySyntaxError as exc:
        raise FLLSyntaxError(f"rule {text!r}: {exc.reason}", line, 1, exc.expected) from None
    except ConfigError as exc:
        raise _fail(f"rule {text!r}: {exc}", line) from None


def parse_fll(text: str, *, source: str | None = None, out_of_range: str = "clip") -> FuzzySystem:
    """Read FLL ``text`` (never a path: nothing is opened); ``source`` names where the text came
    from in error messages.  See the module docstring for what is read."""
    try:
        return _parse(text, out_of_range)
    except FuzzySyntaxError as exc:
        if source is None:
            raise
        raise exc.at(source) from None


def _parse(text: str, out_of_range: str) -> FuzzySystem:
    if not isinstance(text, str):
        raise _fail(f"FLL text must be a string, got {type(text).__name__}", 1)
    if len(text) > MAX_FLL_CHARS:
        raise _fail(f"the text holds {len(text):,} characters, over the limit of {MAX_FLL_CHARS:,}", 1)
    secs = _sections(text)
    engines = [s for s in secs if s.kind == "Engine"]
    inputs = [s for s in secs if s.kind == "InputVariable"]
    outputs = [s for s in secs if s.kind == "OutputVariable"]
    blocks = [s for s in secs if s.kind == "RuleBlock"]
    if len(engines) > 1:
        raise _fail("a second Engine: fuzzyrl reads one engine a file", engines[1].line)
    if len(blocks) > 1:
        raise _fail("a second RuleBlock: fuzzyrl reads one rule block (merge the rules into one)", blocks[1].line)
    if not inputs or not outputs:
        raise _fail("an engine needs at least one InputVariable and one OutputVariable", 1)
    for o in outputs:
        _check_common(o)
        prev = o.last("lock-previous")
        if prev is not None and prev[0] != "false":
            raise _fail(f"OutputVariable {o.name!r}: lock-previous: {prev[0]} is refused (fuzzyrl's outputs keep "
                        "no state)", prev[1])  # fmt: skip
    defuzz, dline = _one_setting(outputs, "defuzzifier", "none")
    dparts = defuzz.split()
    kind = dparts[0] if dparts else "none"
    agg, aline = _one_setting(outputs, "aggregation", "none")
    sugeno = kind == "WeightedAverage"
    if not sugeno and kind not in _INTEGRAL:
        raise _fail(f"defuzzifier {defuzz!r} is not read by fuzzyrl; it reads {', '.join(_INTEGRAL)} (Mamdani) "
                    "and WeightedAverage (Takagi-Sugeno)", dline)  # fmt: skip
    if sugeno:
        if len(dparts) > 2 or (len(dparts) == 2 and dparts[1] not in ("Automatic", "TakagiSugeno")):
            raise _fail(f"defuzzifier {defuzz!r}: fuzzyrl reads WeightedAverage Automatic or TakagiSugeno", dline)
        for o in outputs:
            lock = o.last("lock-range")
            if lock is not None and lock[0] != "false":
                raise _fail(f"OutputVariable {o.name!r}: lock-range: {lock[0]} is refused on a Takagi-Sugeno "
                            "output (fuzzyrl does not clamp outputs)", lock[1])  # fmt: skip
    ins = [_variable(s, False, 0) for s in inputs]
    outs = [_variable(s, sugeno, len(ins)) for s in outputs]
    settings: dict[str, Any] = {}
    rules: list[Rule] = []
    name = (engines[0].name if engines and engines[0].name else "fis") or "fis"
    if blocks:
        b = blocks[0]
        _check_common(b)
        for key, table, field in (("conjunction", _AND, "and_method"), ("disjunction", _OR, "or_method")):
            got = b.last(key)
            if got is not None:
                if got[0] not in table:
                    raise _fail(f"{key} {got[0]!r} is not read by fuzzyrl; it reads {', '.join(table)}", got[1])
                settings[field] = table[got[0]]
        act = b.last("activation")
        if act is not None and act[0] not in ("General", "none"):
            raise _fail(f"activation {act[0]!r} is refused; fuzzyrl fires every rule (General)", act[1])
        impl = b.last("implication")
        if not sugeno and impl is not None and impl[0] != "none":
            if impl[0] not in _IMPL:
                raise _fail(f"implication {impl[0]!r} is not read by fuzzyrl; it reads {', '.join(_IMPL)}", impl[1])
            settings["implication"] = _IMPL[impl[0]]
        rules = [_rule(v, n) for k, v, n in b.entries if k == "rule"]
    if sugeno:
        if agg not in _SUGENO_AGG:
            raise _fail(f"aggregation {agg!r} with WeightedAverage is not read by fuzzyrl; it reads "
                        f"{', '.join(_SUGENO_AGG)}", aline)  # fmt: skip
        settings["aggregation"] = _SUGENO_AGG[agg]
        cls: type[FuzzySystem] = SugenoSystem
    else:
        if agg not in _MAMDANI_AGG:
            raise _fail(f"aggregation {agg!r} is not read by fuzzyrl; it reads {', '.join(_MAMDANI_AGG)}", aline)
        settings["aggregation"] = _MAMDANI_AGG[agg]
        settings["defuzzification"] = _INTEGRAL[kind]
        if len(dparts) > 2:
            raise _fail(f"defuzzifier {defuzz!r}: expected '{kind} resolution'", dline)
        settings["resolution"] = FUZZYLITE_RESOLUTION  # what fuzzylite takes when the file names none
        if len(dparts) == 2:
            res = _number(dparts[1], dline, "resolution")
            if not res.is_integer() or not 2 <= res <= 1_000_000:
                raise _fail(f"resolution {dparts[1]!r} must be a whole number in [2, 1000000]", dline)
            settings["resolution"] = int(res)
        cls = MamdaniSystem
    try:
        return cls(tuple(ins), tuple(outs), tuple(rules), name=name, out_of_range=out_of_range, **settings)
    except ConfigError as exc:
        raise _fail(str(exc), blocks[0].line if blocks else 1) from None


def read_fll(source: str | os.PathLike[str], *, out_of_range: str = "clip") -> FuzzySystem:
    """Read FLL from a path (``str`` ending in ``.fll`` or an existing file, or a ``PathLike``)
    or from the text itself; an error's message starts ``path:line:column:`` for a file."""
    path: Path | None = None
    if isinstance(source, os.PathLike):
        path = Path(source)
    elif isinstance(source, str) and "\n" not in source and (source.lower().endswith(".fll") or os.path.isfile(source)):
        path = Path(source)
    if path is None:
        if not isinstance(source, str):
            raise _fail(f"source {source!r} is neither a path nor FLL text", 1)
        return parse_fll(source, out_of_range=out_of_range)
    try:
        if path.stat().st_size > MAX_FLL_CHARS * 4:
            raise _fail(f"the file is {path.stat().st_size:,} bytes, over the limit", 1).at(str(path))
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise FLLSyntaxError(f"cannot read {str(path)!r}: {exc}", 1, 1, "a readable FLL file", str(path)) from None
    return parse_fll(text, source=str(path), out_of_range=out_of_range)


# ----------------------------------------------------------------------------- writer


def _num(v: float) -> str:
    return repr(float(v))


def _term_text(t: Term, where: str) -> str:
    p = t.params
    if t.shape == "triangle":
        return "Triangle " + " ".join(map(_num, p))
    if t.shape == "trapezoid":
        return "Trapezoid " + " ".join(map(_num, p))
    if t.shape == "gaussian":
        return "Gaussian " + " ".join(map(_num, p))
    if t.shape == "bell":
        return f"Bell {_num(p[2])} {_num(p[0])} {_num(p[1])}"
    if t.shape == "sigmoid":
        return f"Sigmoid {_num(p[0])} {_num(p[1])}"
    if t.shape == "points":
        return "Discrete " + " ".join(map(_num, p))
    if t.shape == "singleton" and where == "sugeno":
        return f"Constant {_num(p[0])}"
    if t.shape == "linear":
        return "Linear " + " ".join(map(_num, (*p[1:], p[0])))
    raise ConfigError(f"term {t.name!r}: a {t.shape} term has no FLL counterpart here (fuzzylite's Constant "
                      "is a Takagi-Sugeno conclusion, not a singleton set)")  # fmt: skip


def _expr_text(e: Expr, top: bool = True) -> str:
    if isinstance(e, Is):
        return f"{e.variable} is {e.term}"
    if isinstance(e, Not):
        if not isinstance(e.operand, Is):
            raise ConfigError(f"'{e}': FLL negates a single proposition only ('x is not t')")
        return f"{e.operand.variable} is not {e.operand.term}"
    op = "and" if isinstance(e, And) else "or"
    text = f"{_expr_text(e.left, False)} {op} {_expr_text(e.right, False)}"
    return text if top else f"({text})"


def _rule_text(r: Rule) -> str:
    cons = " and ".join(f"{v} is {t}" for v, t in r.consequents)
    text = f"if {_expr_text(r.antecedent)} then {cons}"
    return text if r.weight == 1.0 else f"{text} with {_num(r.weight)}"


_AND_OUT = {v: k for k, v in _AND.items() if k != "none"}
_OR_OUT = {v: k for k, v in _OR.items() if k != "none"}
_IMPL_OUT = {v: k for k, v in _IMPL.items()}
_AGG_OUT = {v: k for k, v in _MAMDANI_AGG.items()}
_DEFUZZ_OUT = {v: k for k, v in _INTEGRAL.items()}


def write_fll(system: FuzzySystem) -> str:
    """FLL text for ``system`` (a Mamdani or Takagi–Sugeno system; see the module docstring).
    ``parse_fll(write_fll(s)) == s`` for every such system with ``out_of_range="clip"``."""
    if isinstance(system, CenterAverageSystem) or not isinstance(system, MamdaniSystem | SugenoSystem):
        raise ConfigError(f"write_fll: {type(system).__name__} has no FLL counterpart; write it with write_fcl")
    if system.aggregation == "nsum":
        raise ConfigError("write_fll: aggregation 'nsum' (normalised over the universe) has no FLL counterpart")
    sugeno = isinstance(system, SugenoSystem)
    lines = [f"Engine: {system.name}"]
    for v in system.inputs:
        lines += [f"InputVariable: {v.name}", "  enabled: true", f"  range: {_num(v.low)} {_num(v.high)}",
                  "  lock-range: true"]  # fmt: skip
        lines += [f"  term: {t.name} {_term_text(t, 'input')}" for t in v.terms]
    for v in system.outputs:
        lines += [f"OutputVariable: {v.name}", "  enabled: true", f"  range: {_num(v.low)} {_num(v.high)}",
                  "  lock-range: false"]  # fmt: skip
        if sugeno:
            lines += [f"  aggregation: {'Maximum' if system.aggregation == 'max' else 'none'}",
                      "  defuzzifier: WeightedAverage TakagiSugeno"]  # fmt: skip
        else:
            assert isinstance(system, MamdaniSystem)
            lines += [f"  aggregation: {_AGG_OUT[system.aggregation]}",
                      f"  defuzzifier: {_DEFUZZ_OUT[system.defuzzification]} {system.resolution}"]  # fmt: skip
        lines += [f"  default: {_num(v.default or 0.0)}", "  lock-previous: false"]
        lines += [f"  term: {t.name} {_term_text(t, 'sugeno' if sugeno else 'mamdani')}" for t in v.terms]
    implication = _IMPL_OUT[system.implication] if isinstance(system, MamdaniSystem) else "none"
    lines += ["RuleBlock: rules", "  enabled: true", f"  conjunction: {_AND_OUT[system.and_method]}",
              f"  disjunction: {_OR_OUT[system.or_method]}", f"  implication: {implication}",
              "  activation: General"]  # fmt: skip
    lines += [f"  rule: {_rule_text(r)}" for r in system.rules]
    return "\n".join(lines) + "\n"


def read_system_file(path: str | os.PathLike[str]) -> FuzzySystem | dict[str, FuzzySystem]:
    """Read a rule-base file by its extension: ``.fll`` as FLL (:func:`read_fll`), anything
    else as FCL (:func:`fuzzyrl.fuzzy.fcl.read_fcl`)."""
    from fuzzyrl.fuzzy.fcl import read_fcl

    p = Path(path)
    return read_fll(p) if p.suffix.lower() == ".fll" else read_fcl(p)
