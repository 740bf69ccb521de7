"""Fuzzy inference speed, side by side in one run: fuzzyrl, pyfuzzylite, hand-written NumPy.

System: 2 inputs on [0, 1], 3 triangular sets each (L, M, H), 9 rules ``IF a IS x AND b IS
y THEN r IS ...``; center average / Takagi–Sugeno with constant conclusions 0, 0.5, 1
(Zhai et al. 2009, eq. 3): product AND, weighted average.  Batch of 10^5 random inputs.

* pyfuzzylite 8's array path (``engine.process()`` on arrays of inputs), the same system
  (``Constant`` conclusions, ``AlgebraicProduct``, ``WeightedAverage``);
* a hand-written NumPy batch of the same formula;
* fuzzyrl through the plain call ``infer(s, {"a": xs, "b": ys})`` (fast by default: the kernel
  specialised on the rule table once a system has been used), ``compile_system(s).evaluate(X)``
  (the same kernel, ``(n, 2)`` in), and ``compile_system(s).reference(...)`` (the interpreter);
* single calls, Python floats in and a dict out: ``infer(s, {"a": x, "b": y})``;
* the first-call latency in fresh processes, with an empty and a warm kernel cache;
* Mamdani (min AND, min implication, max aggregation, centroid) against pyfuzzylite's
  Mamdani with ``Centroid`` at the same resolution (201 points).

The script checks that everything gives the same numbers: center average to 1e-12;
Mamdani within the discretisation (pyfuzzylite integrates by the midpoint rule over 201
points, fuzzyrl takes the exact centroid of the piecewise-linear sampled aggregate).
pyfuzzylite is a benchmark-only dependency: ``pip install --no-deps pyfuzzylite`` (its
metadata asks for NumPy < 2 but it runs on NumPy 2); its rows are skipped without it.

Run: ``PYTHONPATH=src python benchmarks/bench_fuzzy.py [--runs 3] [--quick]``
"""

from __future__ import annotations

import argparse
import functools
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from common import Table, print_tables, ratio_range, verdict

from fuzzyrl.fuzzy import CenterAverageSystem, LinguisticVariable, MamdaniSystem, compile_system, infer

LMH = ("L", "M", "H")
TRI = {"L": (0.0, 0.0, 0.5), "M": (0.0, 0.5, 1.0), "H": (0.5, 1.0, 1.0)}
PEAK = {"L": 0.0, "M": 0.5, "H": 1.0}
RULES = tuple((x, y, LMH[(i + j) // 2]) for i, x in enumerate(LMH) for j, y in enumerate(LMH))
RESOLUTION = 201


def _vars() -> tuple[LinguisticVariable, ...]:
    return tuple(LinguisticVariable.uniform(n, 0.0, 1.0, LMH) for n in ("a", "b", "r"))


def fuzzyrl_systems() -> tuple[CenterAverageSystem, MamdaniSystem]:
    a, b, r = _vars()
    text = tuple(f"IF a IS {x} AND b IS {y} THEN r IS {z}" for x, y, z in RULES)
    return CenterAverageSystem((a, b), (r,), text), MamdaniSystem((a, b), (r,), text, resolution=RESOLUTION)


NAMES5 = ("NB", "NS", "Z", "PS", "PB")
RULES5 = tuple((x, y, NAMES5[i + j]) for i, x in enumerate(LMH) for j, y in enumerate(LMH))
DEFUZZ5 = ("centroid", "bisector", "mom")


def mamdani5(defuzz: str) -> MamdaniSystem:
    """2 inputs, 9 rules, 5 output sets (uniform triangles over [-1, 1]): min/min/max, ``defuzz``."""
    a, b = (LinguisticVariable.uniform(n, 0.0, 1.0, LMH) for n in ("a", "b"))
    r = LinguisticVariable.uniform("r", -1.0, 1.0, NAMES5)
    rules: Any = tuple(f"IF a IS {x} AND b IS {y} THEN r IS {z}" for x, y, z in RULES5)
    return MamdaniSystem((a, b), (r,), rules, defuzzification=defuzz, resolution=RESOLUTION)


def pyfuzzylite_mamdani5(defuzz: str) -> Any:
    """:func:`mamdani5` in pyfuzzylite (Centroid, Bisector, MeanOfMaximum at the same resolution)."""
    import fuzzylite as fl

    system = mamdani5(defuzz)

    def term(t: Any) -> Any:
        return fl.Triangle(t.name, *t.params) if t.shape == "triangle" else fl.Trapezoid(t.name, *t.params)

    ins = [fl.InputVariable(name=v.name, minimum=v.low, maximum=v.high, lock_range=False,
                            terms=[term(t) for t in v.terms]) for v in system.inputs]
    kind: Any = {"centroid": fl.Centroid, "bisector": fl.Bisector, "mom": fl.MeanOfMaximum}[defuzz]
    r = system.outputs[0]
    out = fl.OutputVariable(name="r", minimum=r.low, maximum=r.high, lock_range=False, lock_previous=False,
                            default_value=fl.nan, aggregation=fl.Maximum(), defuzzifier=kind(RESOLUTION),
                            terms=[term(t) for t in r.terms])
    rb = fl.RuleBlock(name="rules", conjunction=fl.Minimum(), disjunction=fl.Maximum(), implication=fl.Minimum(),
                      activation=fl.General())
    engine = fl.Engine(name="bench5", input_variables=ins, output_variables=[out], rule_blocks=[rb])
    rb.rules = [fl.Rule.create(f"if a is {x} and b is {y} then r is {z}", engine) for x, y, z in RULES5]
    return engine


def numpy_batch(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    def tri3(x: np.ndarray) -> np.ndarray:
        return np.stack([np.clip(1 - 2 * x, 0, 1), 1 - np.abs(2 * x - 1), np.clip(2 * x - 1, 0, 1)])

    w = tri3(a)[:, None, :] * tri3(b)[None, :, :]
    peaks = np.array([[PEAK[z] for x2, _, z in RULES if x2 == x] for x in LMH])
    return np.asarray((w * peaks[:, :, None]).sum((0, 1)) / w.sum((0, 1)))


def pyfuzzylite_engine(mamdani: bool) -> Any:
    import fuzzylite as fl

    ins = [fl.InputVariable(name=n, minimum=0.0, maximum=1.0, lock_range=False,
                            terms=[fl.Triangle(t, *TRI[t]) for t in LMH]) for n in ("a", "b")]
    if mamdani:
        out = fl.OutputVariable(name="r", minimum=0.0, maximum=1.0, lock_range=False, lock_previous=False,
                                default_value=fl.nan, aggregation=fl.Maximum(),
                                defuzzifier=fl.Centroid(RESOLUTION), terms=[fl.Triangle(t, *TRI[t]) for t in LMH])
        rb = fl.RuleBlock(name="rules", conjunction=fl.Minimum(), disjunction=fl.Maximum(),
                          implication=fl.Minimum(), activation=fl.General())
    else:
        out = fl.OutputVariable(name="r", minimum=0.0, maximum=1.0, lock_range=False, lock_previous=False,
                                default_value=fl.nan, aggregation=None, defuzzifier=fl.WeightedAverage(),
                                terms=[fl.Constant(t, PEAK[t]) for t in LMH])
        rb = fl.RuleBlock(name="rules", conjunction=fl.AlgebraicProduct(), disjunction=None, implication=None,
                          activation=fl.General())
    engine = fl.Engine(name="bench", input_variables=ins, output_variables=[out], rule_blocks=[rb])
    rb.rules = [fl.Rule.create(f"if a is {x} and b is {y} then r is {z}", engine) for x, y, z in RULES]
    return engine


def pyfuzzylite_batch(engine: Any, X: np.ndarray) -> np.ndarray:  # noqa: N803
    engine.input_variable("a").value = X[:, 0]
    engine.input_variable("b").value = X[:, 1]
    engine.process()
    return np.asarray(engine.output_variable("r").value, dtype=np.float64)


def best_rate(fn: Callable[[], object], n: int, repeats: int) -> float:
    fn()  # warm-up
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = max(best, n / (time.perf_counter() - start))
    return best


def _rate(fn: Callable[[], object], n: int, repeats: int) -> Callable[[], float]:
    return lambda: best_rate(fn, n, repeats)


def single_rate(call: Callable[[dict[str, float]], object], xs: list[list[float]]) -> float:
    def run() -> None:
        for a, b in xs:
            call({"a": a, "b": b})
    return best_rate(run, len(xs), 5)  # best of 5, as the batch rows: the machine is shared


PLAIN = "fuzzyrl CA, infer(system, batch): plain call"
PLAIN_ONE = "fuzzyrl CA, infer(system, one point): plain call"
PLAIN_MAM = "fuzzyrl Mamdani, infer(system, batch): plain call"
NUMPY = "hand-written NumPy CA (batch)"
FL_TS = "pyfuzzylite TS, array path (batch)"
FL_MAM = "pyfuzzylite Mamdani centroid, array path (batch)"


def tables(quick: bool = False, runs: int = 3) -> list[Table]:
    n = 20_000 if quick else 100_000
    rng = np.random.default_rng(0)
    X = rng.uniform(0, 1, (n, 2))  # noqa: N806
    xs = rng.uniform(0, 1, (5_000 if quick else 50_000, 2)).tolist()
    ca, mam = fuzzyrl_systems()
    ref_ca, ref_mam = (compile_system(s) for s in fuzzyrl_systems())  # equal definitions, the interpreter
    comp, comp_mam = compile_system(ca), compile_system(mam)
    cols = {"a": X[:, 0], "b": X[:, 1]}
    ref = numpy_batch(X[:, 0], X[:, 1])
    checks = [f"center average: fuzzyrl (plain, specialised and interpreted) = NumPy "
              f"to {np.abs(infer(ca, cols)['r'] - ref).max():.1e}"]
    assert np.allclose(infer(ca, cols)["r"], ref, rtol=0, atol=1e-12)
    assert np.array_equal(comp.evaluate(X)[:, 0], ref_ca.reference(cols)["r"])
    assert np.array_equal(infer(ca, cols)["r"], ref_ca.reference(cols)["r"])
    assert np.array_equal(infer(mam, cols)["r"], ref_mam.reference(cols)["r"])
    try:
        fl_ca, fl_mam = pyfuzzylite_engine(False), pyfuzzylite_engine(True)
    except ImportError:
        fl_ca = fl_mam = None
        checks.append("pyfuzzylite is not installed (`pip install --no-deps pyfuzzylite`): its rows are skipped")
    if fl_ca is not None:
        diff = np.abs(pyfuzzylite_batch(fl_ca, X) - ref).max()
        assert diff < 1e-12, diff
        mdiff = np.abs(pyfuzzylite_batch(fl_mam, X) - comp_mam.evaluate(X)[:, 0]).max()
        assert mdiff < 2.0 / RESOLUTION, mdiff
        checks.append(f"pyfuzzylite = NumPy to {diff:.1e}; Mamdani centroids differ by at most {mdiff:.1e} "
                      f"(midpoint rule vs exact, {RESOLUTION} points)")
    lines: dict[str, Callable[[], float]] = {
        PLAIN: lambda: best_rate(lambda: infer(ca, cols), n, 5),
        "fuzzyrl CA, evaluate (specialised, batch)": lambda: best_rate(lambda: comp.evaluate(X), n, 5),
        "fuzzyrl CA, reference interpreter (batch)": lambda: best_rate(lambda: ref_ca.reference(cols), n, 5),
        NUMPY: lambda: best_rate(lambda: numpy_batch(X[:, 0], X[:, 1]), n, 5),
        PLAIN_ONE: lambda: single_rate(lambda d: infer(ca, d), xs),
        "fuzzyrl CA, reference interpreter (one point)": lambda: single_rate(ref_ca.reference, xs),
        PLAIN_MAM: lambda: best_rate(lambda: infer(mam, cols), n, 3),
        "fuzzyrl Mamdani, reference interpreter (batch)": lambda: best_rate(lambda: ref_mam.reference(cols), n, 3),
    }
    if fl_ca is not None:
        lines[FL_TS] = lambda: best_rate(lambda: pyfuzzylite_batch(fl_ca, X), n, 3)
        lines[FL_MAM] = lambda: best_rate(lambda: pyfuzzylite_batch(fl_mam, X[: n // 10]), n // 10, 2)
    five: list[tuple[str, str, str]] = []  # (defuzzifier, fuzzyrl row, pyfuzzylite row)
    for d in DEFUZZ5:
        m5 = mamdani5(d)
        got = infer(m5, cols)["r"]
        assert np.abs(got - compile_system(mamdani5(d)).reference(cols)["r"]).max() <= 1e-9, d
        lines[f"fuzzyrl Mamdani 5 sets {d}, infer(system, batch)"] = _rate(functools.partial(infer, m5, cols), n, 3)
        if fl_ca is not None:
            fl5 = pyfuzzylite_mamdani5(d)
            gap = np.abs(pyfuzzylite_batch(fl5, X[: n // 10]) - got[: n // 10]).max()
            assert gap < 4.0 / RESOLUTION, (d, gap)  # over a universe of width 2: two grid steps
            lines[f"pyfuzzylite Mamdani 5 sets {d} (batch)"] = _rate(
                functools.partial(pyfuzzylite_batch, fl5, X[: n // 10]), n // 10, 2)
            five.append((d, f"fuzzyrl Mamdani 5 sets {d}, infer(system, batch)",
                         f"pyfuzzylite Mamdani 5 sets {d} (batch)"))
    results = [{k: fn() for k, fn in lines.items()} for _ in range(1 if quick else runs)]
    best = {k: max(r[k] for r in results) for k in lines}
    rates = Table("fuzzy-rates", "Fuzzy inference: evaluations per second", ("what", "evaluations/s (best run)"))
    for k in lines:
        rates.add(k, best[k])
    rates.notes = ["Checks: " + "; ".join(checks) + "."]
    ratios = Table("fuzzy-ratios", "Fuzzy inference: ratios within each run",
                   ("ratio", f"over {len(results)} run(s)", "target", "verdict"))
    targets = [("infer(system, batch) / hand-written NumPy", PLAIN, NUMPY, 3.0),
               ("evaluate (specialised) / hand-written NumPy", "fuzzyrl CA, evaluate (specialised, batch)", NUMPY, 0.0),
               ("reference interpreter / hand-written NumPy", "fuzzyrl CA, reference interpreter (batch)", NUMPY, 0.0)]
    if fl_ca is not None:
        targets += [("infer(system, batch) / pyfuzzylite TS", PLAIN, FL_TS, 10.0),
                    ("infer(Mamdani, batch) / pyfuzzylite Mamdani", PLAIN_MAM, FL_MAM, 5.0)]
        targets += [(f"infer(Mamdani 5 sets, {d}) / pyfuzzylite", num, den, 5.0) for d, num, den in five]
    for name, num, den, target in targets:
        vals = [r[num] / r[den] for r in results]
        ratios.add(name, ratio_range(vals), f"≥ {target:g}" if target else "", verdict(vals, target) if target else "")
    singles = [r[PLAIN_ONE] for r in results]
    ratios.add("infer(system, one point), calls/s", f"{min(singles):,.0f}–{max(singles):,.0f}", "≥ 300,000",
               verdict(singles, 300_000))
    return [rates, ratios, first_call_table(quick)]


_FIRST_CALL = """
import sys, time
t0 = time.perf_counter()
sys.path.insert(0, {here!r})
from bench_fuzzy import fuzzyrl_systems
from fuzzyrl.fuzzy import compile_system, infer
import numpy as np
ca, mam = fuzzyrl_systems()
t1 = time.perf_counter()
infer(ca, {{"a": 0.3, "b": 0.7}})
t2 = time.perf_counter()
X = np.random.default_rng(0).uniform(0, 1, (2, 100_000))
infer(ca, {{"a": X[0], "b": X[1]}})
t3 = time.perf_counter()
infer(mam, {{"a": X[0], "b": X[1]}})
t4 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2, t4 - t3, compile_system(ca).specialised, compile_system(mam).specialised)
"""


def first_call_table(quick: bool) -> Table:
    """First-call latency in fresh processes: an empty kernel cache (every specialised kernel
    compiled), then the same cache again (loaded)."""
    import os
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    table = Table("fuzzy-first-call", "Fuzzy inference: first-call latency (fresh process, seconds)",
                  ("kernel cache", "import", "first infer, one point", "first batch of 10⁵ (CA)",
                   "first batch of 10⁵ (Mamdani)", "specialised after"))
    code = _FIRST_CALL.format(here=str(Path(__file__).resolve().parent))
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, FUZZYRL_CACHE_DIR=tmp)
        for label in ("empty (compiles)", "warm (loads)"):
            out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
            t = out.stdout.split()
            table.add(label, *(f"{float(v):.2f}" for v in t[:4]), "CA and Mamdani" if t[4:] == ["True", "True"]
                      else f"CA {t[4]}, Mamdani {t[5]}")
    table.notes = ["The package's own kernels come from Numba's cache in both rows (as after the first run "
                   "on a machine); the first row compiles the two systems' specialised kernels, the second "
                   "loads them."]
    return table


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--quick", action="store_true")
    args = p.parse_args()
    print_tables(tables(args.quick, args.runs))


if __name__ == "__main__":
    main()
