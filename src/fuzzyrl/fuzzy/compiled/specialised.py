"""Kernels specialised on one system's rule table, generated as source and compiled by Numba.

The interpreter of :mod:`fuzzyrl.fuzzy.compiled.interpreter` reads a system's flat arrays at run time
(shape codes, postfix programs, consequent lists).  :func:`specialised_kernels` writes the
same computation out for one system instead: one line per input term used (a call of its
shape's one-sample function of :mod:`fuzzyrl.fuzzy.membership`, inlined, with the parameters
as literals), one per rule (its antecedent as nested T-norm /
S-norm expressions), the weighted average unrolled over the consequents.  The arithmetic is
the interpreter's, operation for operation and in the same order, so both give the same
numbers bit for bit (tested); the compiler can then fold the constants, drop the dispatch
and keep everything in registers.  Mamdani outputs defuzzify with the interpreter's own
:func:`~fuzzyrl.fuzzy.compiled.interpreter._mamdani_output` (one implementation); only their rule firing
is specialised.

The generated source is written as a module into a cache directory (:func:`cache_dir`) and
imported from there, so Numba caches its compiled kernels on disk like the package's own:
the first use of a system on a machine compiles (a second or more), later processes load.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import sys
import threading
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numba
import numpy as np

from fuzzyrl.fuzzy import membership
from fuzzyrl.fuzzy.compiled import interpreter as k


def _lit(v: float) -> str:
    return f"({float(v)!r})"


def _membership(code: int, p: list[float], x: str, m: str, f_off: int, n_params: int) -> list[str]:
    """The line setting ``m`` to the membership of ``x``: a call of the shape's one-sample
    function of :mod:`fuzzyrl.fuzzy.membership` (inlined) with the parameters as literals."""
    shape = list(membership.SCALAR)[code]
    if code == membership.POINTS:  # the points are read from the system's float array
        return [f"{m} = points_at({x}, F[{f_off}:{f_off + n_params}])"]
    return [f"{m} = {shape}_at({x}, {', '.join(_lit(v) for v in p)})"]


def _tnorm(code: int, a: str, b: str) -> str:
    return (f"min({a}, {b})", f"{a} * {b}", f"max(0.0, {a} + {b} - 1.0)")[code]


def _snorm(code: int, a: str, b: str) -> str:
    return (f"max({a}, {b})", f"{a} + {b} - {a} * {b}", f"min(1.0, {a} + {b})")[code]


class _Source:
    """The body of the per-sample loop, built from a system's flat arrays."""

    def __init__(self, ints: np.ndarray, floats: np.ndarray, single: bool, strengths: bool) -> None:
        self.I = [int(v) for v in ints]  # noqa: E741
        self.F = [float(v) for v in floats]
        self.lines: list[str] = []
        self.single = single  # one sample from arguments a0, a1, ... into y0, y1, ...
        self.strengths = strengths

    def inp(self, i: int) -> str:
        return f"a{i}" if self.single else f"X{i}[s]"

    def out(self, o: int) -> str:
        return f"y{o}" if self.single else f"Y{o}[s]"

    def sec(self, slot: int, i: int) -> int:
        return self.I[self.I[slot] + i]

    def emit(self, *lines: str) -> None:
        self.lines.extend(lines)

    def inputs(self) -> None:
        I, F = self.I, self.F  # noqa: E741, N806
        for i in range(I[k.H_NIN]):
            self.emit(f"x{i} = min(max({self.inp(i)}, {_lit(F[I[k.F_LO] + i])}), {_lit(F[I[k.F_HI] + i])})")

    def rules(self) -> None:
        I, F = self.I, self.F  # noqa: E741, N806
        used: set[int] = set()
        programs: list[list[tuple[int, int]]] = []
        for r in range(I[k.H_NRULES]):
            ops = [(self.sec(k.O_PROG, 2 * j), self.sec(k.O_PROG, 2 * j + 1))
                   for j in range(self.sec(k.O_PROGOFF, r), self.sec(k.O_PROGOFF, r + 1))]
            used.update(arg for op, arg in ops if op == k.PUSH)
            programs.append(ops)
        for j in sorted(used):
            off = I[k.F_PARAMS] + self.sec(k.O_TOFF, j)
            n = self.sec(k.O_TLEN, j)
            self.emit(*_membership(self.sec(k.O_TCODE, j), F[off:off + n], f"x{self.sec(k.O_TVAR, j)}",
                                   f"m{j}", off, n))
        for r, ops in enumerate(programs):
            stack: list[str] = []
            for n_op, (op, arg) in enumerate(ops):
                if op == k.PUSH:
                    stack.append(f"m{arg}")
                    continue
                tmp = f"r{r}_{n_op}"
                if op == k.NOT:
                    self.emit(f"{tmp} = 1.0 - {stack.pop()}")
                else:
                    b, a = stack.pop(), stack.pop()
                    expr = _tnorm(I[k.H_AND], a, b) if op == k.AND else _snorm(I[k.H_OR], a, b)
                    self.emit(f"{tmp} = {expr}")
                stack.append(tmp)
            self.emit(f"w{r} = {stack[0]} * {_lit(F[I[k.F_WEIGHTS] + r])}")

    def conclusion(self, t: int) -> str:
        I, F = self.I, self.F  # noqa: E741, N806
        ncoef = I[k.H_NIN] + 1
        base = I[k.F_COEF] + t * ncoef
        z = _lit(F[base])
        for i in range(I[k.H_NIN]):
            z = f"({z} + {_lit(F[base + 1 + i])} * x{i})"
        return z

    def sugeno(self) -> None:
        I, F = self.I, self.F  # noqa: E741, N806
        ncons = I[k.H_NCONS]
        for o in range(I[k.H_NOUT]):
            self.emit("num = 0.0", "den = 0.0")
            if I[k.H_AGG] == 0:
                for c in range(ncons):
                    if self.sec(k.O_COUT, c) == o:
                        w = f"w{self.sec(k.O_CRULE, c)}"
                        self.accumulate(w, self.conclusion(self.sec(k.O_CTERM, c)))
            else:
                terms = range(self.sec(k.O_OUTTERM, o), self.sec(k.O_OUTTERM, o + 1))
                self.emit(*(f"d{t} = 0.0" for t in terms))
                for c in range(ncons):
                    if self.sec(k.O_COUT, c) == o:
                        t = self.sec(k.O_CTERM, c)
                        self.emit(f"d{t} = max(d{t}, w{self.sec(k.O_CRULE, c)})")
                for t in terms:
                    self.accumulate(f"d{t}", self.conclusion(t))
            # the division always done (by 1.0 when nothing fired), then selected: no branch
            self.emit(f"{self.out(o)} = num / (den if den > 0.0 else 1.0) if den > 0.0 "
                      f"else {_lit(F[I[k.F_DEFAULTS] + o])}")

    def accumulate(self, w: str, z: str) -> None:
        # The interpreter skips w <= 0; adding 0.0 instead leaves num and den bit for bit the
        # same (they start at +0.0 and never become -0.0), and needs no branch.
        self.emit(f"num += {w} * {z} if {w} > 0.0 else 0.0", f"den += {w} if {w} > 0.0 else 0.0")

    def mamdani(self) -> None:
        self.emit(*(f"wv[{r}] = w{r}" for r in range(self.I[k.H_NRULES])))
        for o in range(self.I[k.H_NOUT]):
            self.emit(f"{self.out(o)} = _mamdani_output({o}, wv, I, F, levels, terms, xs, ys, cuts)")


_HEAD = """
def kernel(X, I, F, W, Y, start, stop):
{scratch}{columns}    for s in range(start, stop):
"""
_SCRATCH = "wv, levels, terms, xs, ys, cuts = _mamdani_scratch(I)"


@numba.njit(cache=True, nogil=True)
def _mamdani_scratch(I: np.ndarray) -> tuple[np.ndarray, ...]:  # noqa: E741, N803  # pragma: no cover
    """The scratch arrays of :func:`interpreter._mamdani_output` (as :func:`interpreter.run_range`)."""
    npair_max = max(I[k.H_NCONS], I[k.H_NTOUT], 1)
    res = max(I[k.H_RES], 1)
    cap = res + (res - 1) * npair_max if I[k.H_IMPL] == 0 else res
    return (np.empty(max(I[k.H_NRULES], 1)), np.empty(npair_max), np.empty(npair_max, dtype=np.int64),
            np.empty(cap), np.empty(cap), np.empty(npair_max))


def _body(ints: np.ndarray, floats: np.ndarray, single: bool, strengths: bool) -> _Source:
    src = _Source(ints, floats, single, strengths)
    src.inputs()
    src.rules()
    if strengths and not single:
        src.emit(*(f"W{r}[s] = w{r}" for r in range(src.I[k.H_NRULES])))
    if src.I[k.H_KIND] == 1:
        src.sugeno()
    else:
        src.mamdani()
    return src


def kernel_source(ints: np.ndarray, floats: np.ndarray, strengths: bool) -> str:
    """The Python source of the kernels for one system (``strengths``: also write ``W``)."""
    batch = _body(ints, floats, False, strengths)
    one = _body(ints, floats, True, strengths)
    n_in, n_out, n_rules = (one.I[s] for s in (k.H_NIN, k.H_NOUT, k.H_NRULES))
    values = [f"y{o}" for o in range(n_out)] + ([f"w{r}" for r in range(n_rules)] if strengths else [])
    # one float when that is all there is: boxing a tuple costs as much as the arithmetic
    result = values[0] if len(values) == 1 else "(" + "".join(f"{v}, " for v in values) + ")"
    scratch = f"    {_SCRATCH}\n" if one.I[k.H_KIND] == 0 else ""
    args = "".join(f"a{i}, " for i in range(n_in))
    single = f"\ndef single({args}):\n" + scratch
    single += "".join("    " + line + "\n" for line in one.lines) + f"    return {result}\n"
    columns = "".join(f"    X{i} = X[{i}]\n" for i in range(n_in))
    columns += "".join(f"    Y{o} = Y[{o}]\n" for o in range(n_out))
    if strengths:
        columns += "".join(f"    W{r} = W[{r}]\n" for r in range(n_rules))
    return (_HEAD.format(scratch=scratch, columns=columns) + "".join("        " + line + "\n" for line in batch.lines)
            + single)


_MODULE_HEAD = """# Generated by fuzzyrl.fuzzy.compiled.specialised for one fuzzy system; rewritten when it differs.
# Built against the kernels {kernels}: Numba's cache does not see changes in the functions a
# cached kernel calls, so a change there gives the module a new name (and a fresh compile).
import math

import numba
import numpy as np

from fuzzyrl.fuzzy.compiled.interpreter import _mamdani_output
from fuzzyrl.fuzzy.membership import (bell_at, gaussian_at, points_at, sigmoid_at, singleton_at,
                                     trapezoid_at, triangle_at)
from fuzzyrl.fuzzy.compiled.specialised import _mamdani_scratch

I = np.array({ints}, dtype=np.int64)
F = np.array({floats}, dtype=np.float64)
"""


def module_source(ints: np.ndarray, floats: np.ndarray, strengths: bool, cache: bool) -> str:
    """A module holding the kernels of :func:`kernel_source`, compiled with Numba.  ``I`` and
    ``F`` are its globals too: ``single`` reads them as constants, so a call passes only the
    floats (the batch kernels take them as arguments)."""
    flags = f"cache={cache}, nogil=True, error_model='numpy'"
    code = kernel_source(ints, floats, strengths)
    for name in ("kernel", "single"):
        code = code.replace(f"\ndef {name}(", f"\n\n@numba.njit({flags})\ndef {name}(")
    return _MODULE_HEAD.format(kernels=_kernels_fingerprint(), ints=[int(v) for v in ints],
                               floats=[float(v) for v in floats]) + code


@functools.cache
def _kernels_fingerprint() -> str:
    """A hash of the sources the generated kernels call into (this module, the kernels'
    and the membership functions')."""
    digest = hashlib.sha256()
    for module in (k, membership, sys.modules[__name__]):
        digest.update(Path(str(module.__file__)).read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    """Where generated kernel modules (and Numba's cache of them) go: ``$FUZZYRL_CACHE_DIR``,
    else ``$XDG_CACHE_HOME/fuzzyrl/kernels`` (``~/.cache/fuzzyrl/kernels``)."""
    env = os.environ.get("FUZZYRL_CACHE_DIR")
    if env:
        return Path(env)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "fuzzyrl" / "kernels"


def _module_name(code: str) -> str:
    return f"fuzzyrl_kernel_{hashlib.sha256(code.encode()).hexdigest()[:24]}"


def in_disk_cache(ints: np.ndarray, floats: np.ndarray, strengths: bool) -> bool:
    """Whether the kernels of :func:`specialised_kernels` for this system are loaded already or
    sit compiled in Numba's disk cache (their generated module holds the same source and
    Numba's index of its batch ``kernel`` exists, wherever ``NUMBA_CACHE_DIR`` puts it), so
    that using it costs a load, not a compile.  Importing the module compiles nothing."""
    code = module_source(ints, floats, strengths, cache=True)
    try:
        module = sys.modules.get(_module_name(code))
        if module is None:
            path = cache_dir() / f"{_module_name(code)}.py"
            if not path.is_file() or path.read_text(encoding="utf-8") != code:
                return False
            module = _load(code)
        if module.kernel.signatures:  # compiled in this process
            return True
        return os.path.isfile(module.kernel._cache._cache_file._index_path)  # Numba's own locator
    except (OSError, AttributeError):
        return False


def _load(code: str) -> ModuleType:
    """The module of ``code``, from a file in :func:`cache_dir` so that Numba can cache its
    compiled kernels across processes; the file is checked to hold exactly ``code`` before it
    runs.  Without a writable cache directory the code runs from memory."""
    name = _module_name(code)
    if name in sys.modules:
        return sys.modules[name]
    try:
        directory = cache_dir()
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / f"{name}.py"
        if not path.is_file() or path.read_text(encoding="utf-8") != code:
            tmp = directory / f".{name}.{os.getpid()}.{threading.get_ident()}.tmp"
            tmp.write_text(code, encoding="utf-8")
            os.replace(tmp, path)
        spec = importlib.util.spec_from_file_location(name, path)
        if spec is None or spec.loader is None or path.read_text(encoding="utf-8") != code:
            raise OSError(f"{path} does not hold the generated kernel")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # Numba's cache finds the kernels' module by name
        spec.loader.exec_module(module)
        return module
    except OSError:
        module = ModuleType(name)
        exec(compile(code.replace("cache=True", "cache=False"), name, "exec"), module.__dict__)  # noqa: S102
        return module


def specialised_kernels(ints: np.ndarray, floats: np.ndarray, strengths: bool) -> tuple[Callable[..., Any], ...]:
    """``(kernel, single)`` for one system: ``kernel(X, I, F, W, Y, start, stop)`` evaluates
    samples ``start:stop`` of arrays laid out by variable (``X[i, s]``, ``Y[o, s]``, ``W[r, s]``:
    contiguous rows, so the loop over samples vectorizes; one core: on a shared machine a
    parallel loop was slower); ``single(x0, x1, ...)`` one sample given as floats, already
    checked (not NaN, and in range if the system refuses values outside), returning the outputs
    then (with ``strengths``) the rules' strengths as one flat tuple — or a float when that is all."""
    module = _load(module_source(ints, floats, strengths, cache=True))
    return module.kernel, module.single


def single_call(single: Any, names: tuple[str, ...], outputs: tuple[str, ...], lo: list[float],
                hi: list[float], clip: bool, general: Callable[..., Any]) -> Callable[..., dict[str, float]]:
    """``call(inputs)``: one sample given as a mapping input name -> Python float, evaluated by
    ``single`` (the kernel of :func:`specialised_kernels`, compiled for floats and called by its
    entry point, which skips Numba's type dispatch), returned as a dict output name -> float.

    Generated as Python source for the system's names and ranges, so that a call costs a few
    dict look-ups and comparisons around the kernel: no NumPy array is made.  Anything else —
    a missing or extra name, a value that is not a ``float`` (int, NumPy scalar, array), NaN,
    or a value outside its range when the system refuses those — goes to ``general(inputs,
    False)``, the general path, which converts, evaluates or raises its usual error."""
    entry = single.compile((numba.float64,) * len(names)) if hasattr(single, "compile") else single
    args = [f"a{i}" for i in range(len(names))]
    if clip:  # NaN is the only value refused
        refused = " or ".join(f"{a} != {a}" for a in args)
    else:  # a comparison with NaN is false, so NaN is refused too
        refused = "not (" + " and ".join(f"{lo[i]!r} <= {a} <= {hi[i]!r}" for i, a in enumerate(args)) + ")"
    if len(outputs) == 1:
        result = f"{{{outputs[0]!r}: single({', '.join(args)})}}"
    else:
        result = "{" + ", ".join(f"{o!r}: y[{j}]" for j, o in enumerate(outputs)) + "}"
    code = "\n".join([
        "def call(inputs):",
        "    try:",
        *(f"        {a} = inputs[{n!r}]" for a, n in zip(args, names, strict=True)),
        "    except KeyError:",
        "        return general(inputs, False)",
        f"    if len(inputs) != {len(names)} or " + " or ".join(f"type({a}) is not float" for a in args) + ":",
        "        return general(inputs, False)",
        f"    if {refused}:",
        "        return general(inputs, False)",
        *([f"    return {result}"] if len(outputs) == 1 else
          [f"    y = single({', '.join(args)})", f"    return {result}"]),
        "",
    ])
    namespace: dict[str, Any] = {"single": entry, "general": general}
    exec(compile(code, f"<fuzzyrl single call {'/'.join(names)}>", "exec"), namespace)  # noqa: S102
    call: Callable[..., dict[str, float]] = namespace["call"]
    return call
