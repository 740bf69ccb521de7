"""``infer(system, inputs)``: pure evaluation of a fuzzy system.

Steps per sample (Zhai et al. 2009 §II): clip the inputs to their ranges; fuzzify; combine the
premise memberships with the T-norm / S-norm into each rule's firing strength, times the
rule's weight; then

* Mamdani: qualify each consequent set (min: clip, prod: scale), aggregate, defuzzify
  over the sampled universe (see :class:`~fuzzyrl.fuzzy.systems.MamdaniSystem`);
* Sugeno / center average: weighted average of the conclusions.

An output none of whose rules fires takes its variable's ``default``.  The system is
compiled once (:mod:`fuzzyrl.fuzzy.compiled`) and evaluated by the kernels of
:mod:`fuzzyrl.fuzzy.compiled.interpreter`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal, overload

import numpy as np
from numpy.typing import ArrayLike

from fuzzyrl.fuzzy.compiled import CompiledSystem, compile_system
from fuzzyrl.fuzzy.systems import FuzzySystem

__all__ = ["CompiledSystem", "compile_system", "infer", "membership_degrees"]


@overload
def infer(system: FuzzySystem, inputs: Mapping[str, ArrayLike], *,
          return_strengths: Literal[False] = False) -> dict[str, Any]: ...
@overload
def infer(system: FuzzySystem, inputs: Mapping[str, ArrayLike], *,
          return_strengths: Literal[True]) -> tuple[dict[str, Any], np.ndarray]: ...


def infer(system: FuzzySystem, inputs: Mapping[str, ArrayLike], *,
          return_strengths: bool = False) -> dict[str, Any] | tuple[dict[str, Any], np.ndarray]:
    """Evaluate ``system`` at ``inputs`` (input name -> number or array).

    Scalars give a mapping output name -> float; arrays (broadcast together, any shape,
    typically ``(n,)``) give output name -> array of that shape.  With
    ``return_strengths=True`` also returns the rules' firing strengths (after the rule
    weights): shape ``(n_rules,)`` for scalars, ``inputs shape + (n_rules,)`` for arrays.
    Pure: the definition is not changed (its compiled form is cached on it).

    Fast by default: a system's first samples are evaluated by the interpreter kernels of
    :mod:`fuzzyrl.fuzzy.compiled.interpreter` (compiled once for all systems); after
    :data:`~fuzzyrl.fuzzy.compiled.SPECIALISE_AFTER` samples (one large batch is enough) a
    kernel specialised on the system's rule table is compiled, cached on disk by Numba, and
    used from then on — at the first call when an earlier run left it in the cache.  The
    numbers are the same bit for bit.  Once specialised, a single call with Python floats goes
    straight to that kernel through a wrapper generated for the system (no NumPy array per
    call, the same checks); other values take the general path.  ``compile_system(system)``
    gives the compiled object (``evaluate`` for ``(n, n_inputs)`` batches, ``reference`` for the
    interpreter alone, ``auto_specialise = False`` to stay with it).
    """
    comp = system._compiled or compile_system(system)
    call = comp.single_call  # set once specialised: floats in, a dict out
    if call is not None and not return_strengths:
        return call(inputs)
    return comp.infer(inputs, return_strengths)


def membership_degrees(system: FuzzySystem,
                       inputs: Mapping[str, ArrayLike]) -> dict[str, dict[str, Any]]:
    """Fuzzified inputs: input name -> term name -> degree (after clipping to the range)."""
    out: dict[str, dict[str, Any]] = {}
    for v in system.inputs:
        x = np.clip(np.asarray(inputs[v.name], dtype=np.float64), v.low, v.high)
        out[v.name] = v.fuzzify(x)
    return out
