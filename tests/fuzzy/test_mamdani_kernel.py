"""The streaming Mamdani kernel gives the numbers of the point-list computation it replaced
(every point of the aggregate written out, then defuzzified: ``mamdani_oracle``), bit for
bit, over random systems, inputs and all defuzzifiers; the specialised kernels too."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mamdani_oracle import mamdani_output
from test_fcl import systems

from fuzzyrl.fuzzy import CompiledSystem, LinguisticVariable, MamdaniSystem, compile_system, infer
from fuzzyrl.fuzzy.compiled import PARALLEL_MIN, SPECIALISE_AFTER
from fuzzyrl.fuzzy.kernels import H_NCONS, H_NTOUT, H_RES, run_batch


def _oracle(comp: CompiledSystem, W: np.ndarray) -> np.ndarray:
    I, F = comp.ints, comp.floats  # noqa: E741, N806
    npair = max(I[H_NCONS], I[H_NTOUT], 1)
    cap = I[H_RES] + (I[H_RES] - 1) * npair
    out = np.empty((W.shape[0], comp.n_outputs))
    for s in range(W.shape[0]):
        for o in range(comp.n_outputs):
            out[s, o] = mamdani_output(o, W[s], I, F, np.empty(npair), np.empty(npair, dtype=np.int64),
                                       np.empty(cap), np.empty(cap), np.empty(npair))
    return out


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all((a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b))))


def _check(system: MamdaniSystem, X: np.ndarray) -> None:
    comp = compile_system(system)
    W = np.empty((X.shape[0], comp.n_rules))
    Y = np.empty((X.shape[0], comp.n_outputs))
    run_batch(X, comp.ints, comp.floats, W, Y)
    want = _oracle(comp, W)
    assert _same(Y, want), np.abs(Y - want).max()


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(systems().filter(lambda s: isinstance(s, MamdaniSystem)), st.integers(0, 2**32 - 1))
def test_streaming_mamdani_equals_the_point_list_bit_for_bit(system, seed) -> None:
    rng = np.random.default_rng(seed)
    X = np.stack([rng.uniform(v.low - 1.0, v.high + 1.0, 25) for v in system.inputs], axis=1)
    _check(system, X)


def test_every_defuzzifier_on_a_nine_rule_system() -> None:
    """2 inputs, 9 rules, 5 output sets that overlap: many level crossings per sample."""
    names = ("NB", "NS", "Z", "PS", "PB")
    a, b = (LinguisticVariable.uniform(n, 0.0, 1.0, ("L", "M", "H")) for n in ("a", "b"))
    r = LinguisticVariable.uniform("r", -1.0, 1.0, names)
    rules = tuple(f"IF a IS {x} AND b IS {y} THEN r IS {names[i + j]}"
                  for i, x in enumerate(("L", "M", "H")) for j, y in enumerate(("L", "M", "H")))
    X = np.random.default_rng(3).uniform(-0.1, 1.1, (400, 2))
    for impl in ("min", "prod"):
        for agg in ("max", "sum", "bsum", "nsum"):
            for defuzz in ("centroid", "bisector", "mom", "som", "lom"):
                system = MamdaniSystem((a, b), (r,), rules, implication=impl, aggregation=agg,
                                       defuzzification=defuzz, resolution=101)
                _check(system, X)
                if agg != "max" or impl != "min":  # each specialised kernel compiles: a few
                    continue
                comp = compile_system(system)
                assert _same(comp.evaluate(X), comp.reference({"a": X[:, 0], "b": X[:, 1]})["r"][:, None])


def test_a_large_mamdani_batch_on_threads_equals_the_reference() -> None:
    """Plain ``infer`` runs a large Mamdani batch in one range per core on threads."""
    a, b = (LinguisticVariable.uniform(n, 0.0, 1.0, ("L", "M", "H")) for n in ("a", "b"))
    r = LinguisticVariable.uniform("r", 0.0, 1.0, ("L", "M", "H"))
    rules = tuple(f"IF a IS {x} AND b IS {y} THEN r IS {('L', 'M', 'H')[(i + j) // 2]}"
                  for i, x in enumerate(("L", "M", "H")) for j, y in enumerate(("L", "M", "H")))
    system = MamdaniSystem((a, b), (r,), rules, resolution=101)
    X = np.random.default_rng(4).uniform(0.0, 1.0, (2, max(PARALLEL_MIN, SPECIALISE_AFTER) + 7))
    got = infer(system, {"a": X[0], "b": X[1]})["r"]
    assert compile_system(system).specialised
    assert _same(got, compile_system(system).reference({"a": X[0], "b": X[1]})["r"])
