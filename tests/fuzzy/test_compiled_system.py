"""The compiled system's public interface, and the kernels specialised on a rule table
give the interpreter's numbers bit for bit."""

from __future__ import annotations

import functools
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fcl import systems

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy import (
    CenterAverageSystem,
    CompiledSystem,
    LinguisticVariable,
    compile_system,
    infer,
    interpreter,
    load_builtin,
    membership,
)
from fuzzyrl.fuzzy.compiled import PARALLEL_MIN
from fuzzyrl.fuzzy.compiled.interpreter import run_batch, run_batch_parallel


def _interpreted(comp: CompiledSystem, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    W = np.empty((X.shape[0], comp.n_rules))
    Y = np.empty((X.shape[0], comp.n_outputs))
    run_batch(X, comp.ints, comp.floats, W, Y)
    return Y, W


def _samples(system, rng: np.random.Generator, n: int) -> np.ndarray:
    """Inputs spread over (and a little beyond) each range, plus every term parameter that
    lies in the range (the corners of the piecewise shapes)."""
    cols = []
    for v in system.inputs:
        width = v.high - v.low
        corners = [p for t in v.terms for p in t.params if v.low <= p <= v.high]
        x = rng.uniform(v.low - 0.1 * width, v.high + 0.1 * width, n)
        x[: len(corners)] = corners[:n]
        cols.append(x)
    return np.stack(cols, axis=1)


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def _check_specialised(system, strengths: bool, seed: int) -> None:
    comp = CompiledSystem(**{f: getattr(compile_system(system), f) for f in
                             ("ints", "floats", "input_names", "output_names", "lo", "hi", "clip")})
    X = _samples(system, np.random.default_rng(seed), 300)
    Y0, W0 = _interpreted(comp, X)
    got = comp.evaluate(X, strengths=strengths)
    Y1, W1 = got if strengths else (got, W0)
    assert _same(Y1, Y0)
    assert _same(W1, W0)
    for x, y0, w0 in zip(X[:40].tolist(), Y0, W0, strict=False):
        out = comp(dict(zip(comp.input_names, x, strict=True)), return_strengths=strengths)
        one, w = out if strengths else (out, w0)
        assert _same(np.array(list(one.values())), y0)
        assert _same(np.asarray(w), w0)


# Each example compiles a kernel (a second or more), so the default run tries a few.
@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems(), st.booleans(), st.integers(0, 2**32 - 1))
def test_specialised_kernels_equal_the_interpreter_bit_for_bit(system, strengths, seed) -> None:
    _check_specialised(system, strengths, seed)


@pytest.mark.parametrize("name", ["robot_goal_seeking", "kick_reward"])
def test_builtin_systems_specialised_equal_interpreted(name: str) -> None:
    system = load_builtin(name)
    comp = compile_system(system)
    X = _samples(system, np.random.default_rng(1), 300)
    Y0, W0 = _interpreted(comp, X)
    Y, W = comp.evaluate(X, strengths=True)
    assert _same(Y, Y0) and _same(W, W0)
    x = X[3].tolist()
    out, w = infer(system, dict(zip(comp.input_names, x, strict=True)), return_strengths=True)
    assert _same(np.array(list(out.values())), Y0[3]) and _same(w, W0[3])
    assert _same(comp.strengths(X[3]), W0[3])


def _tri_system(**kw) -> CenterAverageSystem:
    lmh = ("L", "M", "H")
    a, b, r = (LinguisticVariable.uniform(n, 0.0, 1.0, lmh) for n in ("a", "b", "r"))
    rules = tuple(f"IF a IS {x} AND b IS {y} THEN r IS {lmh[(i + j) // 2]}"
                  for i, x in enumerate(lmh) for j, y in enumerate(lmh))
    return CenterAverageSystem((a, b), (r,), rules, **kw)


def test_specialised_batch_equals_interpreted() -> None:
    system = _tri_system()
    comp = compile_system(system)
    X = _samples(system, np.random.default_rng(2), 4096 + 123)
    assert _same(comp.evaluate(X), _interpreted(comp, X)[0])


def test_parallel_interpreter_equals_the_serial_one() -> None:
    """A batch of ``PARALLEL_MIN`` samples or more left to the interpreter runs on all cores."""
    system = _tri_system()
    comp = compile_system(system)
    X = _samples(system, np.random.default_rng(3), PARALLEL_MIN + 123)
    got, w = comp.reference({"a": X[:, 0], "b": X[:, 1]}, return_strengths=True)
    assert run_batch_parallel.signatures and not comp.specialised
    Y, W = _interpreted(comp, X)
    assert _same(got["r"], Y[:, 0]) and _same(w, W)


def test_bad_input_is_refused_the_same_way_on_every_path() -> None:
    comp = compile_system(_tri_system(out_of_range="raise"))
    for specialised in (False, True):
        if specialised:
            comp.specialise()
        with pytest.raises(ConfigError, match=r"input 'b'=1.5 is outside its range \[0.0, 1.0\]"):
            comp({"a": 0.5, "b": 1.5})
        with pytest.raises(ConfigError, match="input 'a' is NaN"):
            comp({"a": float("nan"), "b": 0.5})
        with pytest.raises(ConfigError, match="missing 'b'"):
            comp({"a": 0.5})
    with pytest.raises(ConfigError, match="input 'b'=-2.0 is outside"):
        comp.evaluate(np.array([[0.5, 0.5], [0.1, -2.0]]))
    with pytest.raises(ConfigError, match=r"X has shape \(4,\); expected \(n, 2\) with columns a, b"):
        comp.evaluate(np.zeros(4))


def test_single_calls_take_ints_and_numpy_scalars() -> None:
    comp = compile_system(_tri_system()).specialise()
    ref = comp({"a": 1.0, "b": 0.25})
    assert comp({"a": 1, "b": np.float32(0.25)}) == ref == infer(_tri_system(), {"a": 1.0, "b": 0.25})
    assert comp({"a": 7.0, "b": 0.25}) == ref  # clipped to the range


def test_kernel_shape_codes_follow_membership_shapes() -> None:
    assert list(interpreter.SHAPE_CODES) == list(membership.SHAPES)
    assert [interpreter.SHAPE_CODES[s] for s in membership.SHAPES] == list(range(len(membership.SHAPES)))
    comp = compile_system(load_builtin("robot_goal_seeking"))
    assert comp.n_terms >= 1 and comp.stack_depth >= 1
    assert repr(comp).startswith("CompiledSystem(inputs=")


def _bits(values) -> np.ndarray:
    return np.asarray(list(values), dtype=np.float64).view(np.uint64)


def _two_output_system(**kw) -> CenterAverageSystem:
    lmh = ("L", "M", "H")
    a, b, r, s = (LinguisticVariable.uniform(n, 0.0, 1.0, lmh) for n in ("a", "b", "r", "s"))
    rules = tuple(f"IF a IS {x} AND b IS {y} THEN r IS {lmh[(i + j) // 2]}, s IS {lmh[2 - j]}"
                  for i, x in enumerate(lmh) for j, y in enumerate(lmh))
    return CenterAverageSystem((a, b), (r, s), rules, and_method="prod", **kw)


_MAKERS = {"one output": lambda: _tri_system(and_method="prod"), "two outputs": _two_output_system}


@functools.cache
def _specialised(name: str) -> tuple[CenterAverageSystem, CompiledSystem]:
    """A definition and its compiled form, specialised and called once with one point (which
    makes its one-point wrapper), cached on the definition."""
    system = _MAKERS[name]()
    comp = compile_system(system).specialise()
    comp({"a": 0.5, "b": 0.5})
    return system, comp


_FLOATS = st.one_of(st.floats(allow_nan=False), st.sampled_from([0.0, -0.0, 0.5, 1.0, 0.25, 1e-300, -1e-300]))


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(sorted(_MAKERS)), _FLOATS, _FLOATS)
def test_single_calls_equal_the_batch_and_the_interpreter_bit_for_bit(name, a, b) -> None:
    """The single-call path (floats in, a dict out: the generated wrapper around the kernel
    compiled for floats) gives the specialised batch kernel's and the interpreter's numbers,
    compared bit for bit (IEEE patterns, so even the sign of a zero counts)."""
    system, comp = _specialised(name)
    assert comp.single_call is not None
    one = infer(system, {"a": a, "b": b})
    assert list(one) == list(comp.output_names) and all(type(v) is float for v in one.values())
    batch = comp.evaluate(np.array([[a, b]]))[0]
    interpreted = _interpreted(comp, np.array([[a, b]]))[0][0]
    fresh = compile_system(_MAKERS[name]()).reference({"a": a, "b": b})  # the interpreter
    assert np.array_equal(_bits(one.values()), _bits(batch))
    assert np.array_equal(_bits(one.values()), _bits(interpreted))
    assert np.array_equal(_bits(one.values()), _bits(fresh.values()))


def test_single_call_path_refuses_and_converts_like_the_general_path() -> None:
    for out_of_range in ("clip", "raise"):
        comp = compile_system(_two_output_system(out_of_range=out_of_range)).specialise()
        general = compile_system(_two_output_system(out_of_range=out_of_range))  # never specialised
        general.auto_specialise = False  # never specialised
        assert comp.single_call is None  # made at the first one-point call, not by specialise()
        assert comp({"a": 0.25, "b": 0.75}) == general({"a": 0.25, "b": 0.75})
        assert comp.single_call is not None and general.single_call is None
        for bad in ({"a": float("nan"), "b": 0.5}, {"a": 0.5}, {"a": 0.5, "b": 0.5, "c": 0.1},
                    {"a": 0.5, "b": 1.5}, {"a": -0.5, "b": float("inf")}, {"a": 0.5, "b": "x"}):
            try:
                want = general(bad)
            except ConfigError as exc:
                with pytest.raises(ConfigError, match=re.escape(str(exc))):
                    comp(bad)
            else:
                assert comp(bad) == want
        for converted in ({"a": 1, "b": np.float32(0.25)}, {"a": np.float64(0.3), "b": True}):
            assert comp(converted) == general(converted) == comp({k: float(v) for k, v in converted.items()})
        arrays = comp({"a": np.array([0.1, 0.9]), "b": 0.5})
        assert set(arrays) == {"r", "s"} and arrays["r"].shape == (2,)
        one, w = comp({"a": 0.3, "b": 0.6}, return_strengths=True)
        assert one == comp({"a": 0.3, "b": 0.6}) and np.array_equal(w, general.strengths([0.3, 0.6]))
