"""Tiny, safe expressions for config files: how an observation becomes a fuzzy input.

``"obs[0]"``, ``"abs(obs[2] - obs[3])"``, ``"info['distance'] / 10"``, ``"obs[1] ** 2"``: a
restricted arithmetic language, checked when the config is read (:func:`compile_expression`):

* ``obs`` (a scalar observation), ``obs[i]``, ``obs[i, j]`` (integer constants), and
  ``info['key']``, ``info['key'][i]``;
* numbers with ``|x| ≤ 1e9`` (:data:`MAX_CONSTANT`); strings only as ``info`` keys;
* ``+ - * / // %``, unary ``-``/``+``, and ``**`` with a constant exponent ``|p| ≤ 8``
  (:data:`MAX_EXPONENT`), so ``9**9**9`` is refused instead of hanging every step;
* the functions ``abs``, ``min``, ``max``, ``float`` (positional arguments only);
* at most :data:`MAX_NODES` syntax nodes and :data:`MAX_LENGTH` characters.

Anything else (attributes, other names, string arithmetic such as ``'x' * 10**10``, slices,
comparisons, lambdas...) is a :class:`~fuzzyrl.errors.ConfigError` when the file is read, so
a config file cannot run arbitrary code or allocate without bound.  At run time a missing
``obs[100]`` or ``info['nope']``, or a value that is not a finite number, is a ConfigError
naming the expression and what the observation or info holds (the first step shows it).
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from fuzzyrl.errors import ConfigError
from fuzzyrl.validation import as_finite_float

MAX_CONSTANT = 1e9
MAX_EXPONENT = 8
MAX_NODES = 200
MAX_LENGTH = 500
MAX_KEY = 64

_FUNCS: dict[str, Callable[..., Any]] = {"abs": abs, "min": min, "max": max, "float": float}
_BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.FloorDiv, ast.Mod, ast.Pow)
_UNARY = (ast.USub, ast.UAdd)
_ALLOWED = "obs[i], info['key'], numbers, + - * / // % ** (constant exponent), abs/min/max/float"


def _number(node: ast.AST) -> float | None:
    """The value of a numeric constant, signs included (``-3``), else ``None``."""
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, _UNARY):
        inner = _number(node.operand)
        return None if inner is None else (-inner if isinstance(node.op, ast.USub) else inner)
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float) and not isinstance(node.value, bool):
        return float(node.value)
    return None


class _Checker:
    def __init__(self) -> None:
        self.nodes = 0

    def fail(self, message: str) -> ConfigError:
        return ConfigError(f"{message}; allowed: {_ALLOWED}")

    def expr(self, node: ast.AST) -> None:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise ConfigError(f"the expression has more than {MAX_NODES} parts")
        if isinstance(node, ast.Constant):
            value = _number(node)
            if value is None:
                raise self.fail(f"the constant {node.value!r:.40} is not a number")
            if not math.isfinite(value) or abs(value) > MAX_CONSTANT:
                raise ConfigError(f"the constant {node.value!r:.40} is outside ±{MAX_CONSTANT:g}")
        elif isinstance(node, ast.BinOp) and isinstance(node.op, _BINOPS):
            self.expr(node.left)
            if isinstance(node.op, ast.Pow):
                p = _number(node.right)
                if p is None:
                    raise ConfigError("the exponent of ** must be a number (e.g. x ** 2)")
                if abs(p) > MAX_EXPONENT:
                    raise ConfigError(f"the exponent {p:g} is outside ±{MAX_EXPONENT}")
            self.expr(node.right)
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, _UNARY):
            self.expr(node.operand)
        elif isinstance(node, ast.Call):
            if not (isinstance(node.func, ast.Name) and node.func.id in _FUNCS) or node.keywords:
                raise self.fail("only abs, min, max and float may be called, with positional arguments")
            if not node.args or any(isinstance(a, ast.Starred) for a in node.args):
                raise self.fail(f"{node.func.id}() needs plain arguments")
            for a in node.args:
                self.expr(a)
        elif isinstance(node, ast.Subscript):
            self.subscript(node)
        elif isinstance(node, ast.Name) and node.id == "obs":
            pass  # a scalar observation (Discrete spaces) is used as it is
        elif isinstance(node, ast.Name):
            raise self.fail(f"the name {node.id!r} must be indexed or is unknown (obs, obs[0], info['key'])")
        else:
            raise self.fail(f"{type(node).__name__} is not allowed")

    def subscript(self, node: ast.Subscript) -> None:
        self.nodes += 1
        base, index = node.value, node.slice
        if isinstance(base, ast.Name) and base.id == "obs":
            self.indices(index)
        elif isinstance(base, ast.Name) and base.id == "info":
            if not (isinstance(index, ast.Constant) and isinstance(index.value, str) and len(index.value) <= MAX_KEY):
                raise self.fail(f"info is indexed by a key string of at most {MAX_KEY} characters")
        elif isinstance(base, ast.Subscript) and isinstance(base.value, ast.Name) and base.value.id == "info":
            self.subscript(base)
            self.indices(index)
        else:
            raise self.fail("only obs and info may be indexed")

    def indices(self, index: ast.AST) -> None:
        parts = index.elts if isinstance(index, ast.Tuple) else [index]
        for part in parts:
            value = _number(part)
            if value is None or value != int(value) or abs(value) > MAX_CONSTANT:
                raise self.fail("an index is an integer constant (obs[0], obs[1, 2])")


def check_expression(text: str) -> ast.Expression:
    """Parse and check ``text`` (see the module docstring); a ConfigError says what is wrong."""
    if not isinstance(text, str):
        raise ConfigError(f"{text!r:.40} is not an expression string")
    if len(text) > MAX_LENGTH:
        raise ConfigError(f"the expression is longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ConfigError(f"not a valid expression ({exc.msg})") from None
    except (ValueError, RecursionError, MemoryError):
        raise ConfigError("not a valid expression") from None
    _Checker().expr(tree.body)
    return tree


class _FloatConstants(ast.NodeTransformer):
    """Integer constants become floats (indices stay integers), so arithmetic is float
    arithmetic: ``(9**8)**8...`` overflows at once instead of growing a huge integer."""

    def visit_Subscript(self, node: ast.Subscript) -> ast.AST:
        node.value = self.visit(node.value)
        return node

    def visit_Constant(self, node: ast.Constant) -> ast.AST:
        if type(node.value) is int:
            return ast.copy_location(ast.Constant(float(node.value)), node)
        return node


def compile_expression(text: str) -> Callable[[Any, Any], Any]:
    """Compile ``text`` into ``f(obs, info) -> float``; see the module docstring."""
    tree = ast.fix_missing_locations(_FloatConstants().visit(check_expression(text)))
    code = compile(tree, "<reward.inputs>", "eval")

    def evaluate(obs: Any, info: Any = None) -> Any:
        scope = {"obs": obs, "info": {} if info is None else info, **_FUNCS}
        try:
            value = eval(code, {"__builtins__": {}}, scope)  # noqa: S307  (a checked tree: see above)
        except (IndexError, KeyError, TypeError, ValueError, ZeroDivisionError, OverflowError) as exc:
            raise ConfigError(f"{text!r}: {_explain(exc, obs, info)}") from None
        return as_finite_float(f"{text!r} (at obs = {_short(obs)})", value)

    return evaluate


def _short(value: Any) -> str:
    text = np.array2string(value, threshold=8) if isinstance(value, np.ndarray) else repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _explain(exc: Exception, obs: Any, info: Any) -> str:
    if isinstance(exc, KeyError):
        keys = ", ".join(map(repr, sorted(map(str, info)))) if isinstance(info, dict) else "none"
        return f"info has no key {exc.args[0]!r} (its keys: {keys})"
    if isinstance(exc, IndexError):
        shape = np.shape(obs)
        return f"an index is out of range for the observation of shape {shape} ({exc})"
    return f"{type(exc).__name__}: {exc} (obs = {_short(obs)})"
