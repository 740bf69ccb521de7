"""Plain ``infer`` is fast by default: the interpreter kernels evaluate a system's first
samples, then the kernel specialised on its rule table takes over (at once when it sits in
the disk cache); the numbers are the interpreter's bit for bit on every path."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from fuzzyrl.fuzzy import CenterAverageSystem, LinguisticVariable, compile_system, infer
from fuzzyrl.fuzzy.compiled import SPECIALISE_AFTER
from fuzzyrl.fuzzy.compiled import specialised as sp


def _system(weight: float) -> CenterAverageSystem:
    """Two inputs, 9 rules; ``weight`` on the first rule makes the definition (and its kernel) new."""
    lmh = ("L", "M", "H")
    a, b, r = (LinguisticVariable.uniform(n, 0.0, 1.0, lmh) for n in ("a", "b", "r"))
    rules = tuple(f"IF a IS {x} AND b IS {y} THEN r IS {lmh[(i + j) // 2]}"
                  + (f" WITH {weight!r}" if i == j == 0 else "")
                  for i, x in enumerate(lmh) for j, y in enumerate(lmh))
    return CenterAverageSystem((a, b), (r,), rules, and_method="prod")


def _bits(x: np.ndarray) -> np.ndarray:
    return np.asarray(x, dtype=np.float64).view(np.uint64)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty kernel cache directory: nothing is specialised on disk yet."""
    monkeypatch.setenv("FUZZYRL_CACHE_DIR", str(tmp_path))
    return tmp_path


def test_single_calls_switch_to_the_specialised_kernel_after_the_threshold(cache) -> None:
    system = _system(0.8125)
    comp = compile_system(system)
    X = np.random.default_rng(0).uniform(-0.2, 1.2, (2, SPECIALISE_AFTER - 3))
    batch = infer(system, {"a": X[0], "b": X[1]})["r"]  # counted with the single calls
    xs = np.random.default_rng(5).uniform(-0.2, 1.2, (200, 2)).tolist()
    before = [infer(system, {"a": a, "b": b})["r"] for a, b in xs[:2]]
    assert not comp.specialised and comp.single_call is None  # the interpreter so far
    after = [infer(system, {"a": a, "b": b})["r"] for a, b in xs[2:]]
    assert comp.specialised and comp.single_call is not None
    ref = [comp.reference({"a": a, "b": b})["r"] for a, b in xs]
    assert np.array_equal(_bits(before + after), _bits(ref))
    assert np.array_equal(_bits(batch), _bits(comp.reference({"a": X[0], "b": X[1]})["r"]))


def test_batches_alone_never_compile_the_one_point_kernel(cache) -> None:
    system = _system(0.9375)
    comp = compile_system(system)
    X = np.random.default_rng(2).uniform(-0.2, 1.2, (2, SPECIALISE_AFTER))
    infer(system, {"a": X[0], "b": X[1]})
    assert comp.specialised and comp.single_call is None
    single = comp._special[False][1]
    assert not single.signatures  # Numba compiled only the batch kernel
    assert infer(system, {"a": 0.25, "b": 0.5}) == comp.reference({"a": 0.25, "b": 0.5})
    assert comp.single_call is not None and single.signatures


def test_a_large_batch_specialises_at_once_with_the_interpreters_numbers(cache) -> None:
    system = _system(0.6875)
    comp = compile_system(system)
    X = np.random.default_rng(1).uniform(-0.2, 1.2, (2, SPECIALISE_AFTER))
    small = infer(system, {"a": X[0, :10], "b": X[1, :10]})["r"]
    assert not comp.specialised
    got, w = infer(system, {"a": X[0], "b": X[1]}, return_strengths=True)
    assert comp.specialised
    ref, wref = comp.reference({"a": X[0], "b": X[1]}, return_strengths=True)
    assert np.array_equal(_bits(got["r"]), _bits(ref["r"])) and np.array_equal(_bits(w), _bits(wref))
    assert np.array_equal(_bits(small), _bits(ref["r"][:10]))
    grid = infer(system, {"a": X[0, :12].reshape(3, 4), "b": 0.5})["r"]  # broadcast, any shape
    assert grid.shape == (3, 4)
    assert np.array_equal(_bits(grid), _bits(comp.reference({"a": X[0, :12].reshape(3, 4), "b": 0.5})["r"]))
    x = np.array([0.3, 0.9])
    assert np.array_equal(_bits(comp.strengths(x)), _bits(comp.reference({"a": 0.3, "b": 0.9}, True)[1]))


def test_a_kernel_in_the_disk_cache_is_used_from_the_first_call(cache) -> None:
    first = compile_system(_system(0.5625)).specialise()
    assert first.specialised
    # forget the loaded module: what remains is the generated file and Numba's cache of it
    for m in [m for m, mod in sys.modules.items() if m.startswith("fuzzyrl_kernel_")
              and str(getattr(mod, "__file__", "")).startswith(str(cache))]:
        del sys.modules[m]
    again = _system(0.5625)  # an equal definition: the same kernel
    comp = compile_system(again)
    assert sp.in_disk_cache(comp.ints, comp.floats, False)
    out = infer(again, {"a": 0.25, "b": 0.75})
    assert comp.specialised
    assert out == comp.reference({"a": 0.25, "b": 0.75})
    other = compile_system(_system(0.4375))  # a different rule weight: a different kernel
    assert not sp.in_disk_cache(other.ints, other.floats, False)
    infer(_system(0.4375), {"a": 0.25, "b": 0.75})
    assert not other.specialised


def test_auto_specialise_off_and_reference_keep_the_interpreter(cache) -> None:
    a, r = LinguisticVariable.uniform("a", 0.0, 1.0, ("L", "H")), LinguisticVariable.uniform("r", 0.0, 1.0, ("L", "H"))
    system = CenterAverageSystem((a,), (r,), ("IF a IS L THEN r IS L", "IF a IS H THEN r IS H"))
    comp = compile_system(system)
    comp.auto_specialise = False
    X = np.linspace(0.0, 1.0, SPECIALISE_AFTER + 1)
    infer(system, {"a": X})
    assert not comp.specialised
    comp.auto_specialise = True
    comp.reference({"a": X})
    assert not comp.specialised
    infer(system, {"a": X})
    assert comp.specialised


def test_a_change_in_the_kernels_gives_the_generated_module_a_new_name(monkeypatch) -> None:
    """Numba's cache of a generated module does not notice a change in the package kernels it
    calls (``_mamdani_output``, say): their fingerprint is part of the generated source."""
    comp = compile_system(_system(0.3125))
    before = sp.module_source(comp.ints, comp.floats, False, cache=True)
    monkeypatch.setattr(sp, "_kernels_fingerprint", lambda: "0" * 16)
    after = sp.module_source(comp.ints, comp.floats, False, cache=True)
    assert before != after and sp._module_name(before) != sp._module_name(after)
