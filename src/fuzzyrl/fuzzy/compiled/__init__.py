"""A fuzzy system compiled for evaluation: :func:`compile_system` and :class:`CompiledSystem`.

A system compiles once (cached on the frozen definition) into two flat arrays — one of
ints, one of floats — that the kernels of :mod:`fuzzyrl.fuzzy.compiled.interpreter` read: input terms
(shape code and parameters), each rule's antecedent as a postfix program (push a term's
membership, NOT, AND, OR), rule weights, the consequents, and per output either the sampled
consequent sets (Mamdani) or the conclusion coefficients (Sugeno / center average).

:class:`CompiledSystem` is the public face of those arrays: evaluation of single samples
and batches, the rules' firing strengths (what fuzzy Q-learning needs), and, for a system
evaluated many times, a kernel specialised on its rule table
(:mod:`fuzzyrl.fuzzy.compiled.specialised`, the same numbers bit for bit).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy import membership
from fuzzyrl.fuzzy.compiled.interpreter import (
    AND,
    F_COEF,
    F_DEFAULTS,
    F_HI,
    F_LO,
    F_PARAMS,
    F_UHI,
    F_ULO,
    F_UMF,
    F_WEIGHTS,
    H_AGG,
    H_AND,
    H_CLIP,
    H_DEFUZZ,
    H_IMPL,
    H_KIND,
    H_NCONS,
    H_NIN,
    H_NOUT,
    H_NRULES,
    H_NTIN,
    H_NTOUT,
    H_OR,
    H_RES,
    H_STACK,
    HEADER,
    NOT,
    O_COUT,
    O_CRULE,
    O_CTERM,
    O_OUTTERM,
    O_PROG,
    O_PROGOFF,
    O_TCODE,
    O_TLEN,
    O_TOFF,
    O_TVAR,
    OR,
    PUSH,
    SHAPE_CODES,
    fire_strengths,
    run_batch,
    run_batch_parallel,
    run_range,
)
from fuzzyrl.fuzzy.rules import And, Expr, Is, Not, Or
from fuzzyrl.fuzzy.systems import (
    AGGREGATIONS,
    AND_METHODS,
    DEFUZZIFICATION,
    IMPLICATIONS,
    OR_METHODS,
    CenterAverageSystem,
    FuzzySystem,
    MamdaniSystem,
    SugenoSystem,
)
from fuzzyrl.runtime_args import runtime_int

__all__ = ["CompiledSystem", "compile_system"]

#: Batches of at least this many samples left to the interpreter (a system kept on it:
#: ``auto_specialise`` off, more than :data:`SPECIALISE_MAX_RULES` rules, or ``reference``) run
#: on all cores (Numba ``prange``) in chunks; smaller ones on one core: the parallel kernel's
#: own compile (5–10 s on an empty cache) pays only for batches this large.
PARALLEL_MIN = 200_000
#: A specialised Mamdani system's batches of at least this many samples run on threads, one
#: contiguous range per core (no compile of its own: the kernels release the GIL).
THREADS_MIN = 4096
#: Fast by default: a system's first samples are evaluated by the interpreter kernels (compiled
#: once for every system, cached on disk); once this many have been evaluated, the kernel
#: specialised on its rule table is compiled and used from then on.  The count is the price of
#: that compile: 2–6 s once per machine and system (measured on two cores for the kick
#: reproduction's rewards, Numba then caches it on disk), while the interpreter does these
#: samples in 0.1–0.3 s, so a program that evaluates a system a few times pays no compile and
#: one that evaluates it at length pays at most about one compile's worth of slower calls.  A
#: specialised kernel already in the disk cache (compiled for an equal definition, in this or
#: an earlier process) is loaded at the first call instead.
SPECIALISE_AFTER = 200_000
#: Systems with more rules than this are left to the interpreter unless ``specialise()`` is
#: called: the generated source grows with the rule table, and so does its compile time.
SPECIALISE_MAX_RULES = 512
PARALLEL_CHUNK = 2048

_NO_STRENGTHS = np.empty((0, 0))
_POOL: list[ThreadPoolExecutor] = []
os.register_at_fork(after_in_child=_POOL.clear)  # a forked child has none of the pool's threads


def _run_special(kernel: Callable[..., Any], xt: np.ndarray, ints: np.ndarray, floats: np.ndarray,
                 wt: np.ndarray, yt: np.ndarray, threads: bool) -> None:
    """``kernel`` over all samples; with ``threads`` (a Mamdani system's large batch: its
    defuzzification is the work) in one contiguous range per core on threads (the kernels
    release the GIL; the ranges are disjoint, so the numbers do not depend on the split)."""
    n = yt.shape[1]
    cores = os.cpu_count() or 1
    if not threads or cores < 2 or n < THREADS_MIN:
        kernel(xt, ints, floats, wt, yt, 0, n)
        return
    if not _POOL:
        _POOL.append(ThreadPoolExecutor(cores, thread_name_prefix="fuzzyrl-infer"))
    bounds = [n * i // cores for i in range(cores + 1)]
    list(_POOL[0].map(lambda i: kernel(xt, ints, floats, wt, yt, bounds[i], bounds[i + 1]), range(cores)))
_NUMBER = (float, int)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _run_one(I: np.ndarray, F: np.ndarray, x: np.ndarray,  # noqa: E741, N803
             w: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """One sample ``x`` (checked, not clipped): the outputs, and the strengths into ``w``."""
    X = x.reshape((1, x.shape[0]))  # noqa: N806
    W = w.reshape((1, w.shape[0]))  # noqa: N806
    Y = np.empty((1, I[H_NOUT]))  # noqa: N806
    run_range(X, I, F, W, Y, runtime_int(0), runtime_int(1))
    return Y[0]


class CompiledSystem:
    """A fuzzy system compiled for evaluation (returned by :func:`compile_system`).

    * ``comp(inputs)`` is ``infer(system, inputs)``: a mapping input name -> number gives
      output name -> float; arrays (broadcast together) give arrays of their shape;
      ``return_strengths=True`` also returns the rules' firing strengths.
    * ``comp.evaluate(X)`` evaluates a batch given as an ``(n, n_inputs)`` array (columns
      in ``input_names`` order) into an ``(n, n_outputs)`` array with the kernel
      specialised on this system's rule table (compiled on first use);
      ``strengths=True`` also returns the ``(n, n_rules)`` strengths.
    * ``comp.strengths(x, out)`` writes the rules' firing strengths (rule weights applied)
      at one input vector ``x``, clipped to the input ranges, into ``out``.

    Inputs outside their range are clipped, or refused when the system says
    ``out_of_range="raise"``; NaN is always refused.  Compiled callers use ``ints`` and
    ``floats`` with :func:`fuzzyrl.fuzzy.compiled.interpreter.fire_strengths` (scratch arrays of
    ``n_terms`` and ``stack_depth`` floats) or :func:`~fuzzyrl.fuzzy.compiled.interpreter.run_batch`.
    """

    def __init__(self, ints: np.ndarray, floats: np.ndarray, input_names: tuple[str, ...],
                 output_names: tuple[str, ...], lo: np.ndarray, hi: np.ndarray, clip: bool) -> None:
        self.ints = ints
        self.floats = floats
        self.input_names = input_names
        self.output_names = output_names
        self.lo = lo
        self.hi = hi
        self.clip = clip
        self.n_inputs = len(input_names)
        self.n_outputs = len(output_names)
        self.n_rules = int(ints[H_NRULES])
        self.n_terms = max(int(ints[H_NTIN]), 1)
        self.stack_depth = max(int(ints[H_STACK]), 1)
        self._lo = lo.tolist()
        self._hi = hi.tolist()
        self._special: dict[bool, tuple[Callable[..., Any], ...]] = {}
        #: Whether plain calls switch to the specialised kernel by themselves (see
        #: :data:`SPECIALISE_AFTER`); ``False`` keeps the interpreter unless ``specialise()``.
        self.auto_specialise = self.n_rules <= SPECIALISE_MAX_RULES
        self._seen = 0
        self._mamdani = int(ints[H_KIND]) == 0
        self._on_disk: dict[bool, bool] = {}
        #: Once specialised and called with one point: ``single_call(inputs)`` evaluates one
        #: sample given as Python floats into a dict, with the checks of ``infer`` (anything
        #: else goes the general way); see :func:`fuzzyrl.fuzzy.compiled.specialised.single_call`.
        #: ``None`` before.
        self.single_call: Callable[[Mapping[str, Any]], dict[str, float]] | None = None

    # ------------------------------------------------------------------ specialised kernels
    def specialise(self, strengths: bool = False) -> CompiledSystem:
        """Compile the batch kernel specialised on the rule table now (``evaluate`` does it on
        first use); afterwards ``comp(inputs)`` and ``infer`` use it for batches too, and the
        first one-point call compiles its one-point twin (:attr:`single_call`)."""
        if strengths not in self._special:
            from fuzzyrl.fuzzy.compiled.specialised import specialised_kernels

            kernels = specialised_kernels(self.ints, self.floats, strengths)
            w = np.empty((self.n_rules, 0)) if strengths else _NO_STRENGTHS
            kernels[0](np.empty((self.n_inputs, 0)), self.ints, self.floats, w, np.empty((self.n_outputs, 0)), 0, 0)
            self._special[strengths] = kernels  # the batch kernel compiled (or loaded) by an empty call
        return self

    def _one_point_call(self) -> Callable[[Mapping[str, Any]], dict[str, float]]:
        """:attr:`single_call`, made (and its one-point kernel compiled) at the first one-point
        call after specialising: a program that only evaluates batches never compiles it."""
        if self.single_call is None:
            from fuzzyrl.fuzzy.compiled.specialised import single_call

            self.single_call = single_call(self._special[False][1], self.input_names, self.output_names, self._lo,
                                           self._hi, self.clip, self._infer)  # fmt: skip
        return self.single_call

    def _use_special(self, strengths: bool, n: int) -> tuple[Callable[..., Any], ...] | None:
        """The specialised kernels for ``n`` more samples, compiled or loaded here when that pays
        (see :data:`SPECIALISE_AFTER`); ``None``: evaluate them by the interpreter."""
        kernels = self._special.get(strengths)
        if kernels is not None or not self.auto_specialise:
            return kernels
        self._seen += n
        if self._seen < SPECIALISE_AFTER and not self._in_disk_cache(strengths):
            return None
        return self.specialise(strengths)._special[strengths]

    def _in_disk_cache(self, strengths: bool) -> bool:
        """Whether Numba's disk cache holds this system's specialised kernels (checked once)."""
        known = self._on_disk.get(strengths)
        if known is None:
            from fuzzyrl.fuzzy.compiled.specialised import in_disk_cache

            known = self._on_disk[strengths] = in_disk_cache(self.ints, self.floats, strengths)
        return known

    @property
    def specialised(self) -> bool:
        """Whether a kernel specialised on the rule table has been compiled."""
        return bool(self._special)

    def _run(self, X: np.ndarray, W: np.ndarray | None, Y: np.ndarray, specialise: bool) -> None:  # noqa: N803
        """Evaluate checked samples ``X`` into ``Y`` (and the strengths into ``W`` if given)."""
        want = W is not None
        if specialise:
            self.specialise(want)
        kernels = self._special.get(want)
        n = X.shape[0]
        if kernels is not None:  # they take variables by rows: transpose in and out
            xt, yt = np.ascontiguousarray(X.T), np.empty((self.n_outputs, n))
            wt = np.empty((self.n_rules, n)) if W is not None else _NO_STRENGTHS
            _run_special(kernels[0], xt, self.ints, self.floats, wt, yt, self._mamdani)
            Y[:] = yt.T
            if W is not None:
                W[:] = wt.T
            return
        self._interpret(X, W, Y)

    def _interpret(self, X: np.ndarray, W: np.ndarray | None, Y: np.ndarray) -> None:  # noqa: N803
        """:meth:`_run` by the interpreter kernels (all cores for large batches)."""
        n = X.shape[0]
        w = W if W is not None else np.empty((n, self.n_rules))
        if n >= PARALLEL_MIN:
            run_batch_parallel(X, self.ints, self.floats, w, Y, PARALLEL_CHUNK)
        else:
            run_batch(X, self.ints, self.floats, w, Y)

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, X: ArrayLike, *, strengths: bool = False) -> Any:  # noqa: N803
        """Outputs ``(n, n_outputs)`` of the batch ``X`` ``(n, n_inputs)``, by the specialised
        kernel; with ``strengths=True`` the pair ``(outputs, strengths (n, n_rules))``."""
        try:
            arr = np.ascontiguousarray(X, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"evaluate: X must be an array of numbers: {exc}") from None
        if arr.ndim != 2 or arr.shape[1] != self.n_inputs:
            raise ConfigError(f"evaluate: X has shape {arr.shape}; expected (n, {self.n_inputs}) with columns "
                              f"{', '.join(self.input_names)}")
        self.check(arr)
        Y = np.empty((arr.shape[0], self.n_outputs))  # noqa: N806
        W = np.empty((arr.shape[0], self.n_rules)) if strengths else None  # noqa: N806
        self._run(arr, W, Y, specialise=True)
        return (Y, W) if strengths else Y

    def strengths(self, x: ArrayLike, out: np.ndarray | None = None) -> np.ndarray:
        """The rules' firing strengths at the input vector ``x`` (clipped to the ranges)."""
        xc = np.clip(np.asarray(x, dtype=np.float64), self.lo, self.hi)
        w = np.empty(self.n_rules) if out is None else out
        special = self._use_special(True, 1) if xc.shape == (self.n_inputs,) else None
        if special is not None:  # outputs then strengths, flat
            w[:] = special[1](*xc.tolist())[self.n_outputs:]
            return w
        fire_strengths(xc, self.ints, self.floats, np.empty(self.n_terms), np.empty(self.stack_depth), w)
        return w

    def __call__(self, inputs: Mapping[str, ArrayLike], *, return_strengths: bool = False) -> Any:
        """``infer(system, inputs, return_strengths=...)``; see :func:`fuzzyrl.fuzzy.infer`."""
        return self.infer(inputs, return_strengths)

    def infer(self, inputs: Mapping[str, ArrayLike], return_strengths: bool = False) -> Any:
        """The same as calling the object (``comp(inputs)``)."""
        if self.single_call is not None and not return_strengths:
            return self.single_call(inputs)
        return self._infer(inputs, return_strengths)

    def reference(self, inputs: Mapping[str, ArrayLike], return_strengths: bool = False) -> Any:
        """``infer`` by the interpreter kernels only, never the specialised ones (the reference
        the specialised kernels are tested against; the same checks and refusals)."""
        return self._infer(inputs, return_strengths, reference=True)

    def _infer(self, inputs: Mapping[str, ArrayLike], return_strengths: bool, reference: bool = False) -> Any:
        """The general path: numbers of any type, arrays, and every refusal."""
        try:
            vals: list[Any] = [inputs[n] for n in self.input_names]
        except KeyError:
            raise self._missing(inputs) from None
        if len(inputs) != self.n_inputs:
            raise self._missing(inputs)
        for v in vals:  # the common single call: Python floats only, no conversion
            if type(v) is not float:
                break
        else:
            return self._call_one(vals, return_strengths, reference)
        if all(isinstance(v, _NUMBER) for v in vals):
            return self._call_one([float(v) for v in vals], return_strengths, reference)
        return self._call_arrays(vals, return_strengths, reference)

    def _call_one(self, x: list[float], return_strengths: bool, reference: bool) -> Any:
        for i, v in enumerate(x):
            if v != v or (not self.clip and not self._lo[i] <= v <= self._hi[i]):
                self._refuse(i, v)
        special = None if reference else self._use_special(return_strengths, 1)
        if special is not None and not return_strengths:
            return self._one_point_call()(dict(zip(self.input_names, x, strict=True)))
        if special is not None:  # the kernel returns the outputs then the strengths, flat
            got = special[1](*x)
            flat = got if isinstance(got, tuple) else (got,)
            one = dict(zip(self.output_names, flat[:self.n_outputs], strict=True))
            return (one, np.array(flat[self.n_outputs:], dtype=np.float64)) if return_strengths else one
        w = np.empty(self.n_rules)
        y = _run_one(self.ints, self.floats, np.array(x), w).tolist()
        out = dict(zip(self.output_names, y, strict=True))
        return (out, w) if return_strengths else out

    def _call_arrays(self, vals: list[Any], return_strengths: bool, reference: bool) -> Any:
        try:
            arrs = np.broadcast_arrays(*[np.asarray(v, dtype=np.float64) for v in vals])
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"inputs must be numbers or arrays that broadcast: {exc}") from None
        shape = arrs[0].shape
        if shape == ():  # 0-d arrays (an observation's entry, say): one sample
            return self._call_one([float(a) for a in arrs], return_strengths, reference)
        n = arrs[0].size
        special = None if reference or not n else self._use_special(return_strengths, n)
        if special is not None:  # laid out by variable (rows), as the specialised kernels take them
            xt = np.empty((self.n_inputs, n))
            for i, a in enumerate(arrs):
                xt[i] = a.ravel()
            self.check(xt.T)
            yt = np.empty((self.n_outputs, n))
            wt = np.empty((self.n_rules, n)) if return_strengths else _NO_STRENGTHS
            _run_special(special[0], xt, self.ints, self.floats, wt, yt, self._mamdani)
            Y = yt.T  # noqa: N806
            W = np.ascontiguousarray(wt.T) if return_strengths else None  # noqa: N806
        else:
            X = (np.stack([a.ravel() for a in arrs], axis=1) if n  # noqa: N806
                 else np.empty((0, self.n_inputs)))
            self.check(X)
            W = np.empty((n, self.n_rules)) if return_strengths else None  # noqa: N806
            Y = np.empty((n, self.n_outputs))  # noqa: N806
            self._interpret(X, W, Y)
        out = {name: np.ascontiguousarray(Y[:, j]).reshape(shape) for j, name in enumerate(self.output_names)}
        return (out, W.reshape(shape + (self.n_rules,))) if W is not None else out

    # ------------------------------------------------------------------ checks
    def check(self, X: np.ndarray) -> None:  # noqa: N803
        """Refuse NaN, and values outside the ranges unless the system clips them."""
        nan = np.isnan(X)
        if nan.any():
            self._refuse(int(np.nonzero(nan.any(axis=0))[0][0]), math.nan)
        if not self.clip:
            bad = (X < self.lo) | (X > self.hi)
            if bad.any():
                col = int(np.nonzero(bad.any(axis=0))[0][0])
                self._refuse(col, float(X[bad[:, col], col][0]))

    def _refuse(self, col: int, v: float) -> None:
        name = self.input_names[col]
        if v != v:
            raise ConfigError(f"input {name!r} is NaN")
        raise ConfigError(
            f"input {name!r}={v!r} is outside its range "
            f"[{self._lo[col]!r}, {self._hi[col]!r}] (out_of_range='raise')"
        )

    def _missing(self, inputs: Mapping[str, Any]) -> ConfigError:
        missing = [n for n in self.input_names if n not in inputs]
        extra = [n for n in inputs if n not in self.input_names]
        parts = []
        if missing:
            parts.append(f"missing {', '.join(map(repr, missing))}")
        if extra:
            parts.append(f"unknown {', '.join(map(repr, extra))}")
        return ConfigError(f"inputs: {'; '.join(parts)}; the system's inputs are "
                           f"{', '.join(self.input_names)}")

    def __repr__(self) -> str:
        return (f"CompiledSystem(inputs={self.input_names}, outputs={self.output_names}, "
                f"n_rules={self.n_rules}, specialised={self.specialised})")


class _Packer:
    def __init__(self) -> None:
        self.ints: list[int] = [0] * HEADER
        self.floats: list[float] = []

    def add_ints(self, slot: int, values: list[int]) -> None:
        self.ints[slot] = len(self.ints)
        self.ints.extend(int(v) for v in values)

    def add_floats(self, slot: int, values: Any) -> None:
        self.ints[slot] = len(self.floats)
        self.floats.extend(float(v) for v in np.ravel(np.asarray(values, dtype=np.float64)))


def _program(e: Expr, var_index: dict[str, int], term_base: list[int],
             system: FuzzySystem, out: list[int]) -> None:
    if isinstance(e, Is):
        vi = var_index[e.variable]
        ti = term_base[vi] + system.inputs[vi].term_index(e.term)
        out.extend((PUSH, ti))
    elif isinstance(e, Not):
        _program(e.operand, var_index, term_base, system, out)
        out.extend((NOT, 0))
    elif isinstance(e, And | Or):
        _program(e.left, var_index, term_base, system, out)
        _program(e.right, var_index, term_base, system, out)
        out.extend((AND if isinstance(e, And) else OR, 0))


def _stack_depth(e: Expr) -> int:
    if isinstance(e, Is):
        return 1
    if isinstance(e, Not):
        return _stack_depth(e.operand)
    return max(_stack_depth(e.left), _stack_depth(e.right) + 1)


def compile_system(system: FuzzySystem) -> CompiledSystem:
    """Compile ``system`` (cached on the definition; cheap to call again); see
    :class:`CompiledSystem`."""
    cached = system._compiled
    if cached is not None:
        return cached
    pk = _Packer()
    h = pk.ints
    n_in = len(system.inputs)
    h[H_NIN], h[H_NRULES], h[H_NOUT] = n_in, len(system.rules), len(system.outputs)
    h[H_AND] = AND_METHODS.index(system.and_method)
    h[H_OR] = OR_METHODS.index(system.or_method)
    h[H_CLIP] = int(system.out_of_range == "clip")
    var_index = {v.name: i for i, v in enumerate(system.inputs)}
    term_base: list[int] = []
    tcode: list[int] = []
    tvar: list[int] = []
    toff: list[int] = []
    tlen: list[int] = []
    params: list[float] = []
    for vi, v in enumerate(system.inputs):
        term_base.append(len(tcode))
        for t in v.terms:
            tcode.append(SHAPE_CODES[t.shape])
            tvar.append(vi)
            toff.append(len(params))
            tlen.append(len(t.params))
            params.extend(t.params)
    h[H_NTIN] = len(tcode)
    prog: list[int] = []
    progoff = [0]
    for r in system.rules:
        _program(r.antecedent, var_index, term_base, system, prog)
        progoff.append(len(prog) // 2)
    h[H_STACK] = max([_stack_depth(r.antecedent) for r in system.rules], default=1)
    out_index = {v.name: i for i, v in enumerate(system.outputs)}
    out_base = [0]
    for v in system.outputs:
        out_base.append(out_base[-1] + len(v.terms))
    crule: list[int] = []
    cout: list[int] = []
    cterm: list[int] = []
    for ri, r in enumerate(system.rules):
        for var, term in r.consequents:
            oi = out_index[var]
            crule.append(ri)
            cout.append(oi)
            cterm.append(out_base[oi] + system.outputs[oi].term_index(term))
    h[H_NCONS], h[H_NTOUT] = len(crule), out_base[-1]
    for slot, vals in ((O_TCODE, tcode), (O_TVAR, tvar), (O_TOFF, toff), (O_TLEN, tlen),
                       (O_PROG, prog), (O_PROGOFF, progoff), (O_CRULE, crule),
                       (O_COUT, cout), (O_CTERM, cterm), (O_OUTTERM, out_base)):
        pk.add_ints(slot, vals)
    lo = np.array([v.low for v in system.inputs])
    hi = np.array([v.high for v in system.inputs])
    pk.add_floats(F_LO, lo)
    pk.add_floats(F_HI, hi)
    pk.add_floats(F_PARAMS, params)
    pk.add_floats(F_WEIGHTS, [r.weight for r in system.rules])
    pk.add_floats(F_DEFAULTS, [v.default for v in system.outputs])
    _compile_outputs(system, pk, n_in)
    comp = CompiledSystem(
        ints=np.array(pk.ints, dtype=np.int64),
        floats=np.array(pk.floats + [0.0], dtype=np.float64),
        input_names=system.input_names,
        output_names=system.output_names,
        lo=lo,
        hi=hi,
        clip=system.out_of_range == "clip",
    )
    object.__setattr__(system, "_compiled", comp)
    return comp


def _compile_outputs(system: FuzzySystem, pk: _Packer, n_in: int) -> None:
    h = pk.ints
    coef: list[list[float]] = []
    if isinstance(system, MamdaniSystem):
        h[H_KIND] = 0
        h[H_IMPL] = IMPLICATIONS.index(system.implication)
        h[H_AGG] = AGGREGATIONS.index(system.aggregation)
        h[H_DEFUZZ] = DEFUZZIFICATION.index(system.defuzzification)
        res = system.resolution
        h[H_RES] = res
        umf = [t(v.universe(res)) for v in system.outputs for t in v.terms]
        pk.add_floats(F_UMF, np.array(umf))
        pk.add_floats(F_ULO, [v.low for v in system.outputs])
        pk.add_floats(F_UHI, [v.high for v in system.outputs])
        pk.add_floats(F_COEF, [])
        return
    h[H_KIND] = 1
    if isinstance(system, SugenoSystem):
        h[H_AGG] = 1 if system.aggregation == "max" else 0
        for v in system.outputs:
            for t in v.terms:
                row = list(t.params) if t.shape == "linear" else [t.params[0]]
                coef.append(row + [0.0] * (n_in + 1 - len(row)))
    elif isinstance(system, CenterAverageSystem):
        h[H_AGG] = 0
        for v in system.outputs:
            for t in v.terms:
                coef.append([membership.peak(t.shape, t.params, v.low, v.high)] + [0.0] * n_in)
    else:  # pragma: no cover - FuzzySystem itself is abstract
        raise ConfigError(f"cannot evaluate a {type(system).__name__}")
    pk.add_floats(F_COEF, coef)
    for slot in (F_UMF, F_ULO, F_UHI):
        pk.add_floats(slot, [])


