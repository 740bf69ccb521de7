"""The streaming Mamdani kernel against golden values: every implication, aggregation and
defuzzifier on a 2-input, 9-rule system with two outputs (five overlapping triangles; a
gaussian, a bell, a sigmoid, a point list and a trapezoid), recorded from the point-list
computation the kernel replaced (every point of the aggregate written out, then
defuzzified); the interpreter and the specialised kernels give the same numbers.  The
outside reference is scikit-fuzzy (``test_crosscheck``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from fuzzyrl.fuzzy import LinguisticVariable, MamdaniSystem, Term, compile_system, infer
from fuzzyrl.fuzzy.compiled import SPECIALISE_AFTER, THREADS_MIN
from fuzzyrl.fuzzy.compiled.interpreter import run_batch

GOLDEN = json.loads((Path(__file__).parent / "data" / "mamdani_golden.json").read_text())


def _unhex(rows: list[list[str]]) -> np.ndarray:
    return np.array([[float.fromhex(v) for v in row] for row in rows])


def _golden_system(impl: str, agg: str, defuzz: str) -> MamdaniSystem:
    names = ("NB", "NS", "Z", "PS", "PB")
    a, b = (LinguisticVariable.uniform(n, 0.0, 1.0, ("L", "M", "H")) for n in ("a", "b"))
    r = LinguisticVariable.uniform("r", -1.0, 1.0, names)
    s = LinguisticVariable("s", 0.0, 1.0, (
        Term("G", "gaussian", (0.3, 0.1)), Term("B", "bell", (0.15, 2.0, 0.6)), Term("S", "sigmoid", (0.8, 25.0)),
        Term("P", "points", (0.0, 0.0, 0.2, 1.0, 0.45, 0.0)), Term("T", "trapezoid", (0.05, 0.4, 0.55, 0.9))))
    s_names = ("G", "B", "S", "P", "T")
    rules = tuple(f"IF a IS {x} AND b IS {y} THEN r IS {names[i + j]}, s IS {s_names[(2 * i + j) % 5]}"
                  for i, x in enumerate(("L", "M", "H")) for j, y in enumerate(("L", "M", "H")))
    return MamdaniSystem((a, b), (r, s), rules, implication=impl, aggregation=agg, defuzzification=defuzz,
                         resolution=101)


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all((a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b))))


def test_every_defuzzifier_gives_the_golden_values() -> None:
    X = _unhex(GOLDEN["X"])  # noqa: N806
    for case, rows in GOLDEN["cases"].items():
        system = _golden_system(*case.split())
        comp = compile_system(system)
        W = np.empty((X.shape[0], comp.n_rules))  # noqa: N806
        Y = np.empty((X.shape[0], comp.n_outputs))  # noqa: N806
        run_batch(X, comp.ints, comp.floats, W, Y)
        want = _unhex(rows)
        # r to the bit; s within 1e-15: its point-list set was sampled with np.interp when the
        # values were recorded, by the one piecewise-linear formula now (2.2e-16 apart at most)
        assert _same(Y[:, 0], want[:, 0]), (case, np.abs(Y[:, 0] - want[:, 0]).max())
        assert np.abs(Y[:, 1] - want[:, 1]).max() <= 1e-15, case
        want = Y
        ref = comp.reference({"a": X[:, 0], "b": X[:, 1]})
        assert np.abs(np.stack([ref["r"], ref["s"]], axis=1) - want).max() < 1e-9, case  # the interpreter
        if case.startswith("min max"):  # each specialised kernel compiles: a few
            assert _same(comp.evaluate(X), want), case


def test_a_large_mamdani_batch_on_threads_equals_the_reference() -> None:
    """Plain ``infer`` runs a large Mamdani batch in one range per core on threads."""
    a, b = (LinguisticVariable.uniform(n, 0.0, 1.0, ("L", "M", "H")) for n in ("a", "b"))
    r = LinguisticVariable.uniform("r", 0.0, 1.0, ("L", "M", "H"))
    rules = tuple(f"IF a IS {x} AND b IS {y} THEN r IS {('L', 'M', 'H')[(i + j) // 2]}"
                  for i, x in enumerate(("L", "M", "H")) for j, y in enumerate(("L", "M", "H")))
    system = MamdaniSystem((a, b), (r,), rules, resolution=101)
    X = np.random.default_rng(4).uniform(0.0, 1.0, (2, max(THREADS_MIN, SPECIALISE_AFTER) + 7))
    got = infer(system, {"a": X[0], "b": X[1]})["r"]
    assert compile_system(system).specialised
    assert _same(got, compile_system(system).reference({"a": X[0], "b": X[1]})["r"])
