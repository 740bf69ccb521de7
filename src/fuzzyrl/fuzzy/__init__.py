"""Fuzzy inference: membership functions, definitions, ``infer()``, FCL files.

Definitions are immutable (:class:`Term`, :class:`LinguisticVariable`, :class:`Rule`,
:class:`MamdaniSystem`, :class:`SugenoSystem`, :class:`CenterAverageSystem`); evaluation
is the pure function :func:`infer` (:func:`compile_system` gives the compiled object:
batches by a kernel specialised on the rule table, firing strengths); :func:`read_fcl` /
:func:`write_fcl` read and write IEC 61131-7 Fuzzy Control Language, :func:`read_fll` /
:func:`write_fll` fuzzylite's language (FLL); :func:`load_builtin`
loads the rule bases shipped with the package (Zhai et al. 2009 and Cherroun & Boumehraz 2012).  See ``docs/FUZZY.md``.
"""

from __future__ import annotations

from fuzzyrl.fuzzy import membership
from fuzzyrl.fuzzy._lexer import FuzzySyntaxError
from fuzzyrl.fuzzy.compiled import CompiledSystem, compile_system, interpreter
from fuzzyrl.fuzzy.fcl import FCLSyntaxError, read_fcl, write_fcl
from fuzzyrl.fuzzy.fll import FLLSyntaxError, read_fll, write_fll
from fuzzyrl.fuzzy.inference import infer, membership_degrees
from fuzzyrl.fuzzy.library import list_builtin, load_builtin
from fuzzyrl.fuzzy.rules import And, Is, Not, Or, Rule, RuleSyntaxError, parse_rule
from fuzzyrl.fuzzy.systems import (
    CenterAverageSystem,
    FuzzySystem,
    MamdaniSystem,
    SugenoSystem,
)
from fuzzyrl.fuzzy.variables import LinguisticVariable, Term

__all__ = [
    "And",
    "CenterAverageSystem",
    "CompiledSystem",
    "FCLSyntaxError",
    "FLLSyntaxError",
    "FuzzySyntaxError",
    "FuzzySystem",
    "Is",
    "LinguisticVariable",
    "MamdaniSystem",
    "Not",
    "Or",
    "Rule",
    "RuleSyntaxError",
    "SugenoSystem",
    "Term",
    "compile_system",
    "infer",
    "interpreter",
    "list_builtin",
    "load_builtin",
    "membership",
    "membership_degrees",
    "parse_rule",
    "read_fcl",
    "read_fll",
    "write_fcl",
    "write_fll",
]
