"""Fuzzy IF-THEN rules (the *rule base*, Zhai et al. 2009 §II): an antecedent tree and consequents.

Text form (the same as an FCL ``RULE`` body, IEC 61131-7 §5.5)::

    IF distance IS near AND (angle IS zero OR angle IS NOT big) THEN reward IS high WITH 0.5

Precedence: ``NOT`` binds tighter than ``AND``, which binds tighter than ``OR``; both are
left-associative.  Several consequents are separated by ``,`` (``AND`` is accepted too).
``WITH w`` (``0 <= w <= 1``, default 1) scales the rule's firing strength.
``str(rule)`` prints the canonical text, and ``Rule.parse(str(rule)) == rule``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy._lexer import FuzzySyntaxError, Token, TokenStream, tokenize
from fuzzyrl.fuzzy.variables import check_name

__all__ = ["And", "Expr", "Is", "Not", "Or", "Rule", "RuleSyntaxError", "parse_rule"]


class RuleSyntaxError(FuzzySyntaxError, ConfigError):
    """Rule text that does not parse (line and column within the text)."""


@dataclass(frozen=True)
class Is:
    """The proposition ``variable IS term``."""

    variable: str
    term: str

    def __str__(self) -> str:
        return f"{self.variable} IS {self.term}"


@dataclass(frozen=True)
class Not:
    """Negation (complement, ``1 - mu``)."""

    operand: Expr

    def __str__(self) -> str:
        if isinstance(self.operand, Is):
            return f"{self.operand.variable} IS NOT {self.operand.term}"
        return f"NOT {_wrap(self.operand, 3)}"


@dataclass(frozen=True)
class And:
    """Conjunction, evaluated with the system's T-norm."""

    left: Expr
    right: Expr

    def __str__(self) -> str:
        return f"{_wrap(self.left, 2)} AND {_wrap(self.right, 3)}"


@dataclass(frozen=True)
class Or:
    """Disjunction, evaluated with the system's S-norm."""

    left: Expr
    right: Expr

    def __str__(self) -> str:
        return f"{_wrap(self.left, 1)} OR {_wrap(self.right, 2)}"


Expr = Is | Not | And | Or

_PREC = {Or: 1, And: 2, Not: 3, Is: 4}


def _wrap(e: Expr, min_prec: int) -> str:
    return str(e) if _PREC[type(e)] >= min_prec else f"({e})"


def walk(e: Expr) -> Iterator[Is]:
    """Every proposition in the antecedent ``e``, left to right."""
    if isinstance(e, Is):
        yield e
    elif isinstance(e, Not):
        yield from walk(e.operand)
    else:
        yield from walk(e.left)
        yield from walk(e.right)


@dataclass(frozen=True)
class Rule:
    """``IF antecedent THEN var1 IS term1, ... WITH weight``."""

    antecedent: Expr
    consequents: tuple[tuple[str, str], ...]
    weight: float = 1.0

    def __post_init__(self) -> None:
        cons = tuple((str(v), str(t)) for v, t in self.consequents)
        if not cons:
            raise ConfigError(f"rule '{self.antecedent}' has no consequent")
        for v, t in cons:
            check_name("variable", v, "rule consequent")
            check_name("term", t, "rule consequent")
        for p in walk(self.antecedent):
            check_name("variable", p.variable, "rule antecedent")
            check_name("term", p.term, "rule antecedent")
        try:
            w = float(self.weight)
        except (TypeError, ValueError):
            raise ConfigError(f"rule weight {self.weight!r} is not a number") from None
        if not (math.isfinite(w) and 0.0 <= w <= 1.0):
            raise ConfigError(f"rule weight {self.weight!r} must lie in [0, 1]")
        object.__setattr__(self, "consequents", cons)
        object.__setattr__(self, "weight", w)

    def __str__(self) -> str:
        cons = ", ".join(f"{v} IS {t}" for v, t in self.consequents)
        text = f"IF {self.antecedent} THEN {cons}"
        return text if self.weight == 1.0 else f"{text} WITH {self.weight!r}"

    @classmethod
    def parse(cls, text: str) -> Rule:
        """Parse rule text; raises :class:`RuleSyntaxError` with line, column, expectation."""
        return parse_rule(text)


def parse_condition(ts: TokenStream) -> Expr:
    """``cond := conj (OR conj)*``."""
    e = _parse_conj(ts)
    while ts.is_word("OR"):
        ts.next()
        e = Or(e, _parse_conj(ts))
    return e


def _parse_conj(ts: TokenStream) -> Expr:
    e = _parse_factor(ts)
    while ts.is_word("AND"):
        ts.next()
        e = And(e, _parse_factor(ts))
    return e


def _parse_factor(ts: TokenStream) -> Expr:
    if ts.is_word("NOT"):
        ts.next()
        return Not(_parse_factor(ts))
    if ts.is_op("("):
        ts.next()
        e = parse_condition(ts)
        ts.op(")")
        return e
    var = ts.ident("a variable name, 'NOT' or '('")
    if var.text.upper() in ("IF", "THEN", "IS", "AND", "OR", "WITH"):
        raise ts.fail("a variable name, 'NOT' or '('", var)
    ts.word("IS")
    negate = False
    if ts.is_word("NOT"):
        ts.next()
        negate = True
    term = ts.ident("a term name")
    if term.text.upper() in ("IF", "THEN", "IS", "AND", "OR", "WITH", "NOT"):
        raise ts.fail("a term name", term)
    _refuse_hedge(ts, term)
    prop = Is(var.text, term.text)
    return Not(prop) if negate else prop


#: the hedges of jFuzzyLogic and the fuzzy-logic literature (term modifiers), refused by name
HEDGES = ("VERY", "SOMEWHAT", "SLIGHTLY", "EXTREMELY", "MORE_OR_LESS", "NEARLY", "ANY", "RATHER", "SELDOM")
_FOLLOWS_TERM = ("AND", "OR", "THEN", "WITH")


def _refuse_hedge(ts: TokenStream, term: Token) -> None:
    """``x IS very hot``: a hedge before a term name is not supported; say so by name."""
    nxt = ts.peek()
    if term.text.upper() in HEDGES and nxt.kind == "ident" and nxt.text.upper() not in _FOLLOWS_TERM:
        raise ts.error(f"'{term.text} {nxt.text}': hedges such as {term.text.upper()} are not supported; "
                       "define a term for the modified set", term.line, term.column, "a term name")


def parse_rule_body(ts: TokenStream) -> Rule:
    """Parse ``IF cond THEN cons {, cons} [WITH w]`` from ``ts`` (no trailing ``;``)."""
    ts.word("IF")
    cond = parse_condition(ts)
    ts.word("THEN")
    cons: list[tuple[str, str]] = []
    while True:
        var = ts.ident("an output variable name")
        ts.word("IS")
        term = ts.ident("a term name")
        _refuse_hedge(ts, term)
        cons.append((var.text, term.text))
        if ts.is_op(",") or ts.is_word("AND"):
            ts.next()
            continue
        break
    weight = 1.0
    if ts.is_word("WITH"):
        ts.next()
        tok = ts.peek()
        weight = ts.number("a weight in [0, 1]")
        if not 0.0 <= weight <= 1.0:
            raise ts.error(f"weight {tok.text} is outside [0, 1]", tok.line, tok.column,
                           "a weight in [0, 1]")
    try:
        return Rule(cond, tuple(cons), weight)
    except ConfigError as exc:
        tok = ts.peek()
        raise ts.error(str(exc), tok.line, tok.column, "a valid rule") from None


def parse_rule(text: str) -> Rule:
    """Parse one rule from ``text`` (a trailing ``;`` is allowed)."""
    ts = TokenStream(tokenize(text, RuleSyntaxError), RuleSyntaxError)
    rule = parse_rule_body(ts)
    if ts.is_op(";"):
        ts.next()
    if ts.peek().kind != "eof":
        raise ts.fail("end of rule ('AND', 'OR', ',' or 'WITH')")
    return rule
