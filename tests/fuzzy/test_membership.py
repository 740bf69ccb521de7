"""Membership functions: range, shape, and the compiled kernel agrees with the NumPy ones."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy import LinguisticVariable, SugenoSystem, Term, infer, membership

finite = st.floats(-100, 100, allow_nan=False)


@st.composite
def shapes(draw: st.DrawFn) -> tuple[str, tuple[float, ...]]:
    shape = draw(st.sampled_from(sorted(membership.SHAPES)))
    if shape in ("triangle", "trapezoid"):
        n = 3 if shape == "triangle" else 4
        return shape, tuple(sorted(draw(st.lists(finite, min_size=n, max_size=n))))
    if shape == "gaussian":
        return shape, (draw(finite), draw(st.floats(0.01, 50)))
    if shape == "bell":
        return shape, (draw(st.floats(0.01, 50)), draw(st.floats(0.1, 5)), draw(finite))
    if shape == "sigmoid":
        return shape, (draw(finite), draw(st.floats(-20, 20)))
    if shape == "singleton":
        return shape, (draw(finite),)
    k = draw(st.integers(1, 6))
    xs = sorted(draw(st.lists(finite, min_size=k, max_size=k, unique=True)))
    ys = draw(st.lists(st.floats(0, 1), min_size=k, max_size=k))
    return shape, tuple(v for pair in zip(xs, ys, strict=True) for v in pair)


@settings(max_examples=300, deadline=None)
@given(shapes(), st.lists(st.floats(-200, 200), min_size=1, max_size=20))
def test_values_in_unit_interval_and_shape_preserved(sp: tuple[str, tuple[float, ...]],
                                                     xs: list[float]) -> None:
    shape, params = sp
    membership.check_params(shape, params)
    x = np.array(xs).reshape(-1, 1)
    y = membership.evaluate(shape, params, x)
    assert y.shape == x.shape and y.dtype == np.float64
    assert np.all((y >= 0) & (y <= 1))
    scalar = membership.evaluate(shape, params, xs[0])
    assert scalar.shape == ()


@settings(max_examples=150, deadline=None)
@given(shapes(), st.lists(st.floats(-150, 150), min_size=1, max_size=10))
def test_compiled_kernel_matches_numpy(sp: tuple[str, tuple[float, ...]], xs: list[float]) -> None:
    shape, params = sp
    x = LinguisticVariable("x", -150, 150, (Term("t", shape, params),))
    y = LinguisticVariable("y", 0, 1, (Term("one", "singleton", (1.0,)),))
    system = SugenoSystem((x,), (y,), ("IF x IS t THEN y IS one",))
    _, w = infer(system, {"x": np.array(xs)}, return_strengths=True)
    np.testing.assert_allclose(w[:, 0], membership.evaluate(shape, params, xs), atol=1e-12)


def test_known_values() -> None:
    assert membership.triangle(0.25, 0, 0.5, 1) == pytest.approx(0.5)
    assert membership.trapezoid([0.5, 1.5, 2.5], 0, 1, 2, 4).tolist() == [0.5, 1.0, 0.75]
    assert membership.gaussian(1.0, 0.0, 1.0) == pytest.approx(np.exp(-0.5))
    assert membership.bell(2.0, 1.0, 1.0, 1.0) == pytest.approx(0.5)
    assert membership.sigmoid(0.0, 0.0, 3.0) == pytest.approx(0.5)
    assert membership.singleton([1.0, 2.0], 2.0).tolist() == [0.0, 1.0]
    assert membership.points([-1, 0.5, 2], 0, 0, 1, 1).tolist() == [0.0, 0.5, 1.0]
    # shoulders: degenerate triangle is 1 at the vertical edge
    assert membership.triangle(0.0, 0, 0, 1) == 1.0
    assert membership.peak("trapezoid", (0, 1, 3, 4), 0, 4) == 2.0
    assert membership.peak("sigmoid", (0.0, 5.0), -1, 1) == pytest.approx(1.0)


@pytest.mark.parametrize("shape,params,match", [
    ("triangle", (1, 0, 2), "non-decreasing"),
    ("gaussian", (0, 0), "sigma"),
    ("trapezoid", (0, 1, 2), "takes 4"),
    ("points", (0, 0, 1), "pairs"),
    ("points", (0, 0, 1, 2), r"\[0, 1\]"),
    ("blob", (1,), "unknown membership shape"),
    ("triangle", (0, float("nan"), 1), "finite"),
])
def test_bad_params_are_named(shape: str, params: tuple[float, ...], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        Term("t", shape, params)


def _golden() -> tuple[np.ndarray, dict[str, np.ndarray]]:
    import json
    from pathlib import Path

    data = json.loads((Path(__file__).parent / "data" / "membership_golden.json").read_text())
    xs = np.array([float.fromhex(v) for v in data["x"]])
    return xs, {k: np.array([float.fromhex(v) for v in vals]) for k, vals in data["values"].items()}


def test_every_path_gives_the_golden_degrees_bit_for_bit() -> None:
    """The array functions, the kernels' :func:`membership.mu` and the one-sample functions
    run as plain Python give the degrees recorded from the compiled kernel, to the bit (the
    array ``points`` used ``np.interp`` before, 1.1e-16 off at some x)."""
    from fuzzyrl.fuzzy.compiled.interpreter import SHAPE_CODES

    xs, golden = _golden()
    for key, want in golden.items():
        shape, text = key.split(" ", 1)
        params = tuple(float(v) for v in text.strip("(),").split(",") if v.strip())
        F = np.array(params)  # noqa: N806
        got = {
            "array": membership.evaluate(shape, params, xs),
            "kernel": np.array([membership.mu(SHAPE_CODES[shape], F, 0, len(params), float(x)) for x in xs]),
            "python": np.array([membership.mu.py_func(SHAPE_CODES[shape], F, 0, len(params), float(x)) for x in xs]),
        }
        for path, y in got.items():
            assert np.array_equal(y.view(np.uint64), want.view(np.uint64)), (key, path, np.abs(y - want).max())
