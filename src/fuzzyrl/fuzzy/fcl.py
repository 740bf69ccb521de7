"""Fuzzy Control Language (IEC 61131-7) reader and writer.

Supported: ``FUNCTION_BLOCK`` (several per file), ``VAR_INPUT`` / ``VAR_OUTPUT``
(``name : REAL;``), ``FUZZIFY`` / ``DEFUZZIFY`` with ``TERM``, ``RANGE := (lo .. hi);``
(``RANGE (lo .. hi)`` too), ``METHOD``, ``DEFAULT``, and ``RULEBLOCK`` with ``AND``,
``OR``, ``ACT``, ``ACCU`` and ``RULE n : IF ... THEN ... [WITH w];``.  Comments
``(* *)``, ``/* */`` and ``//``; keywords are case-insensitive.

``TERM`` forms: points ``(x1, y1) (x2, y2) ...`` and a bare number (a singleton), from the
standard; ``trian a b c``, ``trape a b c d``, ``gauss mean sigma``, ``gbell a b c``,
``sigm slope centre``, ``singleton v`` as in jFuzzyLogic; and the fuzzyrl extension
``linear c0 c1 ... cn`` for first-order Sugeno conclusions.

Methods: ``COG`` centroid, ``COA`` bisector, ``MM`` / ``MOM`` mean of maximum, ``LM``
smallest (left-most) and ``RM`` largest (right-most) of maximum — these make a
:class:`~fuzzyrl.fuzzy.systems.MamdaniSystem`; ``COGS`` (centre of gravity for
singletons) makes a :class:`~fuzzyrl.fuzzy.systems.SugenoSystem`; the fuzzyrl extension
``CA`` makes a :class:`~fuzzyrl.fuzzy.systems.CenterAverageSystem` (Zhai et al. 2009 eq. 3).  All
outputs of a block must use the same family of method.  ``ACCU`` ``MAX``, ``SUM``,
``BSUM``, ``NSUM``; ``ACT`` ``MIN``, ``PROD``; ``AND`` ``MIN``, ``PROD``, ``BDIF``; ``OR``
``MAX``, ``ASUM``, ``BSUM``.  Several RULEBLOCKs are merged when their operators agree.

``DEFAULT := NC`` ("no change") would make inference stateful; it is read as the range
midpoint.  ``ACCU`` may also stand inside a ``DEFUZZIFY`` block, where jFuzzyLogic writes it
(all outputs' and the rule blocks' must agree).  A missing ``RANGE`` is taken from the terms'
extent.  The fuzzyrl extension
``RESOLUTION := n;`` in a DEFUZZIFY block sets a Mamdani system's universe size; it is
written only when it differs from the default 201, so ordinary files stay standard.

Conventions of IEC 61131-7 for files from other tools: an ``AND`` algorithm alone implies its
De Morgan partner for ``OR`` and back (MIN↔MAX, PROD↔ASUM, BDIF↔BSUM, as jFuzzyLogic reads
them); ``x : REAL RANGE := (a .. b);`` in ``VAR_INPUT``/``VAR_OUTPUT`` is the variable's range
(a different ``RANGE`` in its FUZZIFY/DEFUZZIFY block is an error); constructs fuzzyrl does
not read (``VAR`` and ``OPTION`` blocks, cosine/dsigm/pi/s/z shapes, non-REAL variables, and
hedges in rules) are refused by name.

Everything :func:`read_fcl` rejects — bad syntax, unknown variables or terms, ranges with
min >= max, bad parameters — raises :class:`FCLSyntaxError` with the line, column and
what was expected; read from a file, the message starts ``path:line:column:``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy._lexer import FuzzySyntaxError, Token, TokenStream, tokenize
from fuzzyrl.fuzzy.rules import Rule, parse_rule_body, walk
from fuzzyrl.fuzzy.systems import (
    CenterAverageSystem,
    FuzzySystem,
    MamdaniSystem,
    SugenoSystem,
)
from fuzzyrl.fuzzy.variables import LinguisticVariable, Term

__all__ = ["FCLSyntaxError", "parse_fcl", "read_fcl", "write_fcl"]

DEFAULT_RESOLUTION = 201
#: The largest FCL text read (bytes of a file, characters of a string).
MAX_FCL_BYTES = 4 * 2**20


class FCLSyntaxError(FuzzySyntaxError):
    """An FCL file that cannot be read: ``line``, ``column`` and ``expected`` say why."""


_SHAPE_WORDS = {"TRIAN": ("triangle", 3), "TRAPE": ("trapezoid", 4), "GAUSS": ("gaussian", 2),
                "GBELL": ("bell", 3), "SIGM": ("sigmoid", 2), "SINGLETON": ("singleton", 1)}
_METHODS = {"COG": "centroid", "COA": "bisector", "MM": "mom", "MOM": "mom", "LM": "som",
            "RM": "lom", "COGS": "cogs", "CA": "ca"}
_AND = {"MIN": "min", "PROD": "prod", "BDIF": "bdif"}
_OR = {"MAX": "max", "ASUM": "asum", "BSUM": "bsum"}
_ACT = {"MIN": "min", "PROD": "prod"}
_ACCU = {"MAX": "max", "SUM": "sum", "BSUM": "bsum", "NSUM": "nsum"}
#: an AND algorithm's De Morgan partner for OR and back (IEC 61131-7, as jFuzzyLogic reads it)
_DE_MORGAN = {"min": "max", "max": "min", "prod": "asum", "asum": "prod", "bdif": "bsum", "bsum": "bdif"}
#: constructs of IEC 61131-7 or jFuzzyLogic that fuzzyrl does not read, named in the error
_UNSUPPORTED = {
    "VAR": "a VAR block (local variables)", "OPTION": "an OPTION block",
    "VAR_IN_OUT": "a VAR_IN_OUT block", "COSINE": "the cosine membership function",
    "DSIGM": "the difference-of-sigmoids membership function (dsigm)",
    "PISHAPE": "the pi-shaped membership function", "ZSHAPE": "the z-shaped membership function",
    "SSHAPE": "the s-shaped membership function", "FUNCTION": "a function term",
}  # fmt: skip  (hedges in rules are refused by fuzzyrl.fuzzy.rules)


@dataclass
class _VarBlock:
    name: str
    tok: Token
    terms: list[tuple[Term, Token]] = field(default_factory=list)
    range: tuple[float, float] | None = None
    method: str | None = None
    default: float | None = None
    resolution: int | None = None
    accu: str | None = None  # ACCU inside DEFUZZIFY, as jFuzzyLogic writes it


@dataclass
class _RuleBlock:
    tok: Token
    ops: dict[str, str] = field(default_factory=dict)
    rules: list[Rule] = field(default_factory=list)
    rule_toks: list[Token] = field(default_factory=list)


class _Parser:
    def __init__(self, text: str) -> None:
        self.ts = TokenStream(tokenize(text, FCLSyntaxError), FCLSyntaxError)
        #: ``x : REAL RANGE := (lo .. hi);`` of VAR_INPUT/VAR_OUTPUT, per variable
        self.decl_ranges: dict[str, tuple[tuple[float, float], Token]] = {}

    def unsupported(self, where: str) -> FuzzySyntaxError:
        """An error for a construct fuzzyrl knows of but does not read, or the usual
        'expected ...' error for anything else at the current token."""
        tok = self.ts.peek()
        word = tok.text.upper() if tok.kind == "ident" else ""
        if word in _UNSUPPORTED:
            return self.err(f"{_UNSUPPORTED[word]} is not supported by fuzzyrl's FCL reader", tok, where)
        return self.ts.fail(where)

    def err(self, msg: str, tok: Token, expected: str = "") -> FCLSyntaxError:
        return FCLSyntaxError(msg, tok.line, tok.column, expected)

    def file(self) -> dict[str, FuzzySystem]:
        out: dict[str, FuzzySystem] = {}
        ts = self.ts
        if ts.peek().kind == "eof":
            raise ts.fail("FUNCTION_BLOCK")
        while ts.peek().kind != "eof":
            tok = ts.peek()
            system = self.function_block()
            if system.name in out:
                raise self.err(f"function block {system.name!r} is defined twice", tok)
            out[system.name] = system
        return out

    def function_block(self) -> FuzzySystem:
        ts = self.ts
        ts.word("FUNCTION_BLOCK")
        name_tok = ts.ident("a function block name")
        inputs: dict[str, Token] = {}
        outputs: dict[str, Token] = {}
        fuzz: dict[str, _VarBlock] = {}
        defuzz: dict[str, _VarBlock] = {}
        blocks: list[_RuleBlock] = []
        while not ts.is_word("END_FUNCTION_BLOCK"):
            if ts.is_word("VAR_INPUT", "VAR_OUTPUT"):
                kind = ts.next().text.upper()
                self.var_decls(inputs if kind == "VAR_INPUT" else outputs, inputs, outputs)
            elif ts.is_word("FUZZIFY", "DEFUZZIFY"):
                is_in = ts.peek().text.upper() == "FUZZIFY"
                blk = self.var_block(is_in)
                decl, table = (inputs, fuzz) if is_in else (outputs, defuzz)
                if blk.name not in decl:
                    kind = "VAR_INPUT" if is_in else "VAR_OUTPUT"
                    raise self.err(f"{blk.name!r} is not declared in {kind}", blk.tok,
                                   f"a variable declared in {kind}")
                if blk.name in table:
                    raise self.err(f"{blk.name!r} is fuzzified twice", blk.tok)
                table[blk.name] = blk
            elif ts.is_word("RULEBLOCK"):
                blocks.append(self.rule_block())
            else:
                raise self.unsupported("VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK or "
                                       "END_FUNCTION_BLOCK")
        end = ts.next()
        return self.build(name_tok, inputs, outputs, fuzz, defuzz, blocks, end)

    def var_decls(self, into: dict[str, Token], inputs: dict[str, Token],
                  outputs: dict[str, Token]) -> None:
        ts = self.ts
        while not ts.is_word("END_VAR"):
            tok = ts.ident("a variable name or END_VAR")
            if tok.text in inputs or tok.text in outputs:
                raise self.err(f"variable {tok.text!r} is declared twice", tok)
            ts.op(":")
            type_tok = ts.ident("a type (REAL)")
            if type_tok.text.upper() != "REAL":
                raise self.err(f"variable type {type_tok.text!r} is not supported; fuzzyrl reads REAL "
                               "variables", type_tok, "REAL")
            if ts.is_word("RANGE"):
                ts.next()
                self.decl_ranges[tok.text] = (self.range_body(), tok)
            ts.op(";")
            into[tok.text] = tok
        ts.next()

    def range_body(self) -> tuple[float, float]:
        ts = self.ts
        if ts.is_op(":="):
            ts.next()
        start = ts.op("(")
        lo = ts.number("the range minimum")
        ts.op("..")
        hi = ts.number("the range maximum")
        ts.op(")")
        if lo >= hi:
            raise self.err(f"range min {lo!r} must be < max {hi!r}", start, "min < max")
        return lo, hi

    def var_block(self, is_in: bool) -> _VarBlock:
        ts = self.ts
        ts.next()
        tok = ts.ident("a variable name")
        blk = _VarBlock(tok.text, tok)
        end = "END_FUZZIFY" if is_in else "END_DEFUZZIFY"
        allowed = "TERM, RANGE or " + end
        if not is_in:
            allowed = "TERM, METHOD, DEFAULT, ACCU, RANGE or " + end
        while not ts.is_word(end):
            if ts.is_word("TERM"):
                ts.next()
                blk.terms.append(self.term())
            elif ts.is_word("RANGE"):
                ts.next()
                blk.range = self.range_body()
                ts.op(";")
            elif not is_in and ts.is_word("METHOD"):
                ts.next()
                ts.op(":")
                m = ts.ident("a method (COG, COGS, COA, LM, RM, MM, CA)")
                if m.text.upper() not in _METHODS:
                    raise self.err(f"unknown METHOD {m.text!r}", m,
                                   "COG, COGS, COA, LM, RM, MM or CA")
                blk.method = _METHODS[m.text.upper()]
                ts.op(";")
            elif not is_in and ts.is_word("DEFAULT"):
                ts.next()
                ts.op(":=")
                if ts.is_word("NC"):
                    ts.next()
                    blk.default = None
                else:
                    blk.default = ts.number("a number or NC")
                ts.op(";")
            elif not is_in and ts.is_word("ACCU"):  # jFuzzyLogic's place for it
                ts.next()
                ts.op(":")
                v = ts.ident("an ACCU method")
                if v.text.upper() not in _ACCU:
                    raise self.err(f"unknown ACCU method {v.text!r}", v, ", ".join(_ACCU))
                blk.accu = _ACCU[v.text.upper()]
                ts.op(";")
            elif not is_in and ts.is_word("RESOLUTION"):
                ts.next()
                ts.op(":=")
                rt = ts.peek()
                r = ts.number("a resolution (integer >= 2)")
                if r != int(r) or not 2 <= r <= 1_000_000:
                    raise self.err(f"resolution {rt.text} must be an integer in [2, 1000000]",
                                   rt, "an integer >= 2")
                blk.resolution = int(r)
                ts.op(";")
            else:
                raise self.unsupported(allowed)
        ts.next()
        return blk

    def term(self) -> tuple[Term, Token]:
        ts = self.ts
        tok = ts.ident("a term name")
        ts.op(":=")
        shape_tok = ts.peek()
        params: list[float] = []
        if ts.is_op("("):
            shape = "points"
            while ts.is_op("("):
                ts.next()
                params.append(ts.number("a point's x"))
                ts.op(",")
                params.append(ts.number("a point's membership degree"))
                ts.op(")")
        elif shape_tok.kind == "number":
            shape = "singleton"
            params.append(ts.number())
        elif ts.is_word("LINEAR"):
            ts.next()
            shape = "linear"
            while ts.peek().kind == "number":
                params.append(ts.number())
        elif ts.is_word(*_SHAPE_WORDS):
            word = ts.next().text.upper()
            shape, n = _SHAPE_WORDS[word]
            for k in range(n):
                params.append(ts.number(f"parameter {k + 1} of {word.lower()}"))
            if shape == "sigmoid":
                params = [params[1], params[0]]
        else:
            raise self.unsupported("points '(x, y) ...', a number, trian, trape, gauss, gbell, sigm, "
                                   "singleton or linear")
        ts.op(";")
        try:
            return Term(tok.text, shape, tuple(params)), tok
        except ConfigError as exc:
            raise self.err(str(exc), shape_tok, "valid term parameters") from None

    def rule_block(self) -> _RuleBlock:
        ts = self.ts
        tok = ts.next()
        if ts.peek().kind == "ident" and not ts.is_word("AND", "OR", "ACT", "ACCU", "RULE",
                                                        "END_RULEBLOCK"):
            ts.next()
        blk = _RuleBlock(tok)
        tables = {"AND": _AND, "OR": _OR, "ACT": _ACT, "ACCU": _ACCU}
        while not ts.is_word("END_RULEBLOCK"):
            if ts.is_word(*tables):
                key = ts.next().text.upper()
                ts.op(":")
                v = ts.ident(f"an {key} method")
                if v.text.upper() not in tables[key]:
                    raise self.err(f"unknown {key} method {v.text!r}", v,
                                   ", ".join(tables[key]))  # e.g. PROBOR, NIPMIN, HAMACHER
                blk.ops[key] = tables[key][v.text.upper()]
                ts.op(";")
            elif ts.is_word("RULE"):
                blk.rule_toks.append(ts.next())
                if ts.peek().kind in ("number", "ident") and not ts.is_word("IF"):
                    ts.next()
                ts.op(":")
                blk.rules.append(parse_rule_body(ts))
                ts.op(";")
            else:
                raise self.unsupported("AND, OR, ACT, ACCU, RULE or END_RULEBLOCK")
        ts.next()
        return blk

    # ------------------------------------------------------------------ semantic build

    def build(self, name_tok: Token, inputs: dict[str, Token], outputs: dict[str, Token],
              fuzz: dict[str, _VarBlock], defuzz: dict[str, _VarBlock],
              blocks: list[_RuleBlock], end: Token) -> FuzzySystem:
        for decl, table, word in ((inputs, fuzz, "FUZZIFY"), (outputs, defuzz, "DEFUZZIFY")):
            for n, tok in decl.items():
                if n not in table:
                    raise self.err(f"variable {n!r} has no {word} block", tok, f"{word} {n}")
        if not inputs:
            raise self.err("function block has no VAR_INPUT variable", name_tok, "VAR_INPUT")
        if not outputs:
            raise self.err("function block has no VAR_OUTPUT variable", name_tok, "VAR_OUTPUT")
        methods = {b.method or "centroid" for b in defuzz.values()}
        family = {"cogs"} if "cogs" in methods else {"ca"} if "ca" in methods else set()
        first = next(iter(defuzz.values()))
        if family and methods != family or len(methods) > 1:
            raise self.err(f"outputs use different METHODs {sorted(methods)}; fuzzyrl needs "
                           "one method per function block", first.tok, "one METHOD")
        ops: dict[str, str] = {}
        rules: list[Rule] = []
        for b in blocks:
            for k, v in b.ops.items():
                if ops.setdefault(k, v) != v:
                    raise self.err(f"RULEBLOCKs disagree on {k} ({ops[k]} vs {v})", b.tok,
                                   f"{k} : {ops[k].upper()}")
            rules.extend(b.rules)
        for d in defuzz.values():  # ACCU in a DEFUZZIFY block (jFuzzyLogic) counts as the rule blocks' ACCU
            if d.accu is not None and ops.setdefault("ACCU", d.accu) != d.accu:
                agreed = ops["ACCU"].upper()
                raise self.err(f"DEFUZZIFY {d.name}: ACCU {d.accu.upper()} disagrees with ACCU {agreed} elsewhere; "
                               "fuzzyrl applies one ACCU to every output", d.tok, f"ACCU : {agreed}")
        if "AND" in ops and "OR" not in ops:  # IEC 61131-7: AND and OR go pair-wise (De Morgan)
            ops["OR"] = _DE_MORGAN[ops["AND"]]
        elif "OR" in ops and "AND" not in ops:
            ops["AND"] = _DE_MORGAN[ops["OR"]]
        rtok = blocks[0].tok if blocks else end
        ins = tuple(self.variable(fuzz[n], False) for n in inputs)
        outs = tuple(self.variable(defuzz[n], True) for n in outputs)
        self.check_rules(blocks, {v.name: v for v in ins}, {v.name: v for v in outs})
        try:
            method = methods.pop()
            common: dict[str, Any] = {"inputs": ins, "outputs": outs, "rules": tuple(rules),
                                      "name": name_tok.text}
            if "AND" in ops:
                common["and_method"] = ops["AND"]
            if "OR" in ops:
                common["or_method"] = ops["OR"]
            if method == "cogs":
                accu = ops.get("ACCU", "sum")
                return SugenoSystem(**common, aggregation="max" if accu == "max" else "sum")
            if method == "ca":
                return CenterAverageSystem(**common)
            res = {b.resolution for b in defuzz.values() if b.resolution is not None}
            if len(res) > 1:
                raise ConfigError(f"outputs use different RESOLUTIONs {sorted(res)}")
            return MamdaniSystem(**common, implication=ops.get("ACT", "min"),
                                 aggregation=ops.get("ACCU", "max"), defuzzification=method,
                                 resolution=res.pop() if res else DEFAULT_RESOLUTION)
        except ConfigError as exc:
            raise self.err(str(exc), rtok, "a consistent definition") from None

    def check_rules(self, blocks: list[_RuleBlock], ins: dict[str, LinguisticVariable],
                    outs: dict[str, LinguisticVariable]) -> None:
        for b in blocks:
            for rule, tok in zip(b.rules, b.rule_toks, strict=True):
                props = [(p.variable, p.term, ins, "input") for p in walk(rule.antecedent)]
                props += [(v, t, outs, "output") for v, t in rule.consequents]
                for var, term, table, kind in props:
                    if var not in table:
                        raise self.err(f"rule '{rule}': {var!r} is not an {kind} variable",
                                       tok, f"one of {', '.join(table)}")
                    if term not in table[var].term_names:
                        raise self.err(f"rule '{rule}': {kind} {var!r} has no term {term!r}",
                                       tok, f"one of {', '.join(table[var].term_names)}")

    def variable(self, blk: _VarBlock, output: bool) -> LinguisticVariable:
        if not blk.terms:
            raise self.err(f"variable {blk.name!r} has no TERM", blk.tok, "TERM")
        declared = self.decl_ranges.get(blk.name)
        if declared is not None and blk.range is not None and declared[0] != blk.range:
            raise self.err(f"variable {blk.name!r} has RANGE {declared[0]} where it is declared and "
                           f"{blk.range} in its {'DEFUZZIFY' if output else 'FUZZIFY'} block; give one",
                           declared[1], "one RANGE")
        rng = blk.range or (declared[0] if declared else None) or _extent([t for t, _ in blk.terms])
        if rng is None:
            raise self.err(f"variable {blk.name!r} needs a RANGE (its terms do not span one)",
                           blk.tok, "RANGE := (min .. max);")
        try:
            return LinguisticVariable(blk.name, rng[0], rng[1], tuple(t for t, _ in blk.terms),
                                      blk.default if output else None)
        except ConfigError as exc:
            raise self.err(str(exc), blk.tok, "a valid variable") from None


def _extent(terms: list[Term]) -> tuple[float, float] | None:
    xs: list[float] = []
    for t in terms:
        p = t.params
        if t.shape == "points":
            xs.extend(p[0::2])
        elif t.shape in ("triangle", "trapezoid", "singleton"):
            xs.extend(p)
        elif t.shape == "gaussian":
            xs.extend((p[0] - 4 * p[1], p[0] + 4 * p[1]))
        elif t.shape == "bell":
            xs.extend((p[2] - 3 * p[0], p[2] + 3 * p[0]))
        elif t.shape == "sigmoid":
            xs.append(p[0])
    if not xs or min(xs) >= max(xs):
        return None
    return min(xs), max(xs)


def read_fcl(source: str | os.PathLike[str], *,
             out_of_range: str = "clip") -> FuzzySystem | dict[str, FuzzySystem]:
    """Read FCL from a path or from the text itself.

    Returns the system, or a mapping name -> system when the file holds several function
    blocks.  ``out_of_range`` (``"clip"`` or ``"raise"``, not part of FCL) is applied to
    every system read.  Raises :class:`FCLSyntaxError` for anything it cannot read; read
    from a file, its message starts ``path:line:column:``.
    """
    text, name = _source_text(source)
    return parse_fcl(text, source=name, out_of_range=out_of_range)


def parse_fcl(text: str, *, source: str | None = None,
              out_of_range: str = "clip") -> FuzzySystem | dict[str, FuzzySystem]:
    """Read FCL ``text`` (never a path: nothing is opened); ``source`` names where the text
    came from in error messages (``source:line:column: ...``).  See :func:`read_fcl`."""
    if len(text) > MAX_FCL_BYTES:
        exc = FCLSyntaxError(f"the text is {len(text):,} characters, more than the limit of "
                             f"{MAX_FCL_BYTES:,} (MAX_FCL_BYTES)", 1, 1, "a smaller file")
        raise exc if source is None else exc.at(source)
    try:
        try:
            systems = _Parser(text).file()
        except RecursionError:
            raise FCLSyntaxError("expressions are nested too deeply", 1, 1,
                                 "fewer nested parentheses or NOTs") from None
        if out_of_range != "clip":
            from dataclasses import replace

            try:
                systems = {k: replace(s, out_of_range=out_of_range) for k, s in systems.items()}
            except ConfigError as exc:
                raise FCLSyntaxError(str(exc), 1, 1, "out_of_range 'clip' or 'raise'") from None
    except FuzzySyntaxError as exc:
        if source is None:
            raise
        raise exc.at(source) from None
    if len(systems) == 1:
        return next(iter(systems.values()))
    return systems


def _source_text(source: str | os.PathLike[str]) -> tuple[str, str | None]:
    if isinstance(source, os.PathLike):
        return _read_path(Path(source)), os.fspath(source)
    if isinstance(source, str):
        one_line = "\n" not in source and "FUNCTION_BLOCK" not in source.upper()
        if one_line and source.strip():
            if os.path.exists(source) or source.lower().endswith(".fcl"):
                return _read_path(Path(source)), source
        return source, None
    raise FCLSyntaxError(f"source {source!r} is neither a path nor FCL text", 1, 1,
                         "a path or FCL text")


def _read_path(path: Path) -> str:
    """The text of an FCL file: a regular file (not a FIFO or device, which are refused
    before reading) of at most :data:`MAX_FCL_BYTES` bytes of UTF-8."""
    from fuzzyrl.errors import SaveFileError
    from fuzzyrl.persistence.savefile import read_regular_file

    try:
        return read_regular_file(path, MAX_FCL_BYTES, "FCL file").decode("utf-8")
    except SaveFileError as exc:
        reason = str(exc).removeprefix(f"{path}: ")
        raise FCLSyntaxError(f"cannot read {str(path)!r}: {reason} (MAX_FCL_BYTES)" if "limit" in reason
                             else f"cannot read {str(path)!r}: {reason}", 1, 1, "a readable FCL file",
                             str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FCLSyntaxError(f"cannot read {str(path)!r}: {exc}", 1, 1, "a readable FCL file",
                             str(path)) from None


# ----------------------------------------------------------------------------- writer


def _num(v: float) -> str:
    return repr(float(v))


def _term_text(t: Term) -> str:
    p = t.params
    if t.shape == "points":
        return " ".join(f"({_num(x)}, {_num(y)})" for x, y in zip(p[0::2], p[1::2], strict=True))
    if t.shape == "singleton":
        return _num(p[0])
    if t.shape == "linear":
        return "linear " + " ".join(map(_num, p))
    if t.shape == "sigmoid":
        return f"sigm {_num(p[1])} {_num(p[0])}"
    word = {"triangle": "trian", "trapezoid": "trape", "gaussian": "gauss", "bell": "gbell"}
    return word[t.shape] + " " + " ".join(map(_num, p))


_METHOD_OUT = {"centroid": "COG", "bisector": "COA", "mom": "MM", "som": "LM", "lom": "RM"}


def write_fcl(system: FuzzySystem | dict[str, FuzzySystem]) -> str:
    """FCL text for ``system`` (or for several, one function block each).

    ``read_fcl(write_fcl(s)) == s`` for every system with ``out_of_range="clip"``.
    """
    if isinstance(system, dict):
        return "\n".join(write_fcl(s) for s in system.values())
    if not isinstance(system, FuzzySystem):
        raise ConfigError(f"write_fcl needs a fuzzy system, got {type(system).__name__}")
    lines = [f"FUNCTION_BLOCK {system.name}", "", "VAR_INPUT"]
    lines += [f"    {v.name} : REAL;" for v in system.inputs]
    lines += ["END_VAR", "", "VAR_OUTPUT"]
    lines += [f"    {v.name} : REAL;" for v in system.outputs]
    lines += ["END_VAR", ""]
    for v in system.inputs:
        lines.append(f"FUZZIFY {v.name}")
        lines += [f"    TERM {t.name} := {_term_text(t)};" for t in v.terms]
        lines += [f"    RANGE := ({_num(v.low)} .. {_num(v.high)});", "END_FUZZIFY", ""]
    if isinstance(system, MamdaniSystem):
        method = _METHOD_OUT[system.defuzzification]
    elif isinstance(system, SugenoSystem):
        method = "COGS"
    else:
        method = "CA"
    for v in system.outputs:
        lines.append(f"DEFUZZIFY {v.name}")
        lines += [f"    TERM {t.name} := {_term_text(t)};" for t in v.terms]
        lines.append(f"    METHOD : {method};")
        lines.append(f"    DEFAULT := {_num(v.default or 0.0)};")
        lines.append(f"    RANGE := ({_num(v.low)} .. {_num(v.high)});")
        if isinstance(system, MamdaniSystem) and system.resolution != DEFAULT_RESOLUTION:
            lines.append(f"    RESOLUTION := {system.resolution};")
        lines += ["END_DEFUZZIFY", ""]
    lines += ["RULEBLOCK rules", f"    AND : {system.and_method.upper()};",
              f"    OR : {system.or_method.upper()};"]
    if isinstance(system, MamdaniSystem):
        lines.append(f"    ACT : {system.implication.upper()};")
        lines.append(f"    ACCU : {system.aggregation.upper()};")
    elif isinstance(system, SugenoSystem):
        lines.append(f"    ACCU : {'MAX' if system.aggregation == 'max' else 'SUM'};")
    lines += [f"    RULE {i + 1} : {r};" for i, r in enumerate(system.rules)]
    lines += ["END_RULEBLOCK", "", "END_FUNCTION_BLOCK", ""]
    return "\n".join(lines)
