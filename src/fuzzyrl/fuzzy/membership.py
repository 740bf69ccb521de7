"""Membership functions: pure, vectorized, one signature ``f(x, *params) -> ndarray``.

Each shape's formula is written once, as a compiled function of one sample (``triangle_at``,
``trapezoid_at``, ...; :func:`mu` picks one by shape code); the array functions, the
engine's kernels and its specialised kernels all call those.

Each function takes ``x`` (a float or an array of any shape) followed by the shape's
parameters and returns the membership degrees in ``[0, 1]`` as a float64 array of
``x``'s shape.  They keep no state (unlike scikit-fuzzy's control objects, which the
functions' shapes follow: ``skfuzzy.membership.generatemf``).

======================  ==========================  =========================================
shape name              parameters                  model
======================  ==========================  =========================================
``triangle``            ``a <= b <= c``             0 at a, 1 at b, 0 at c, linear between
``trapezoid``           ``a <= b <= c <= d``        0 at a, 1 on [b, c], 0 at d
``gaussian``            ``mean, sigma > 0``         ``exp(-(x - mean)^2 / (2 sigma^2))``
``bell``                ``a > 0, b > 0, c``         ``1 / (1 + |(x - c) / a|^(2b))``
``sigmoid``             ``c, slope``                ``1 / (1 + exp(-slope (x - c)))``
``singleton``           ``v``                       1 where ``x == v``, else 0
``points``              ``x1, y1, ..., xn, yn``     piecewise linear through the points,
                                                    constant beyond the first and last point
                                                    (the FCL convention, IEC 61131-7 §5.4)
======================  ==========================  =========================================

A degenerate triangle or trapezoid (``a == b`` or ``c == d``) is a shoulder: its
membership is 1 at the vertical edge.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyrl.errors import ConfigError

FloatArray = NDArray[np.float64]

__all__ = [
    "SCALAR",
    "SHAPES",
    "bell",
    "check_params",
    "evaluate",
    "gaussian",
    "mu",
    "peak",
    "points",
    "sigmoid",
    "singleton",
    "trapezoid",
    "triangle",
]


# ---------------------------------------------------------------------- one sample
# Each shape's formula is written once, here, for one float ``x``: compiled with Numba, these
# functions are what the array functions below, the kernels of :mod:`fuzzyrl.fuzzy.compiled.interpreter`
# and the specialised kernels of :mod:`fuzzyrl.fuzzy.compiled.specialised` all evaluate.  The regions
# are selected with ``&`` on comparisons and conditional expressions rather than statements,
# so that inlined into a loop over samples they compile to selects and the loop vectorizes.
_scalar = numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")


@_scalar
def trapezoid_at(x: float, a: float, b: float, c: float, d: float) -> float:
    """Trapezoid at one ``x``: 1 on ``[b, c]``, ``(x - a) / (b - a)`` on ``(a, b)``,
    ``(d - x) / (d - c)`` on ``(c, d)``, else 0."""
    rise = (x - a) / (b - a if b > a else 1.0)  # a shoulder (b == a) never takes this branch
    fall = (d - x) / (d - c if d > c else 1.0)
    return 1.0 if (b <= x) & (x <= c) else (rise if (a < x) & (x < b) else (fall if (c < x) & (x < d) else 0.0))


@_scalar
def triangle_at(x: float, a: float, b: float, c: float) -> float:
    """Triangle at one ``x``: the trapezoid with ``b == c``."""
    return trapezoid_at(x, a, b, b, c)


@_scalar
def gaussian_at(x: float, mean: float, sigma: float) -> float:
    """Gaussian at one ``x``: ``exp(-(x - mean)^2 / (2 sigma^2))``."""
    return math.exp(-((x - mean) ** 2) / (2.0 * sigma * sigma))


@_scalar
def bell_at(x: float, a: float, b: float, c: float) -> float:
    """Generalized bell at one ``x``: ``1 / (1 + |(x - c) / a|^(2 b))``."""
    return 1.0 / (1.0 + abs((x - c) / a) ** (2.0 * b))


@_scalar
def sigmoid_at(x: float, c: float, slope: float) -> float:
    """Sigmoid at one ``x``: ``1 / (1 + exp(-slope (x - c)))``, the exponent clipped to
    ``[-700, 700]`` (no overflow)."""
    z = min(max(-slope * (x - c), -700.0), 700.0)
    return 1.0 / (1.0 + math.exp(z))


@_scalar
def singleton_at(x: float, v: float) -> float:
    """Singleton at one ``x``: 1 where ``x == v`` exactly, else 0."""
    return 1.0 if x == v else 0.0


@_scalar
def points_at(x: float, p: np.ndarray) -> float:
    """Piecewise linear at one ``x`` through the points ``p = (x1, y1, ..., xn, yn)``,
    constant outside ``[x1, xn]``; clipped to ``[0, 1]`` (interpolation can round a hair
    outside, e.g. -2.8e-17)."""
    n = p.shape[0] // 2
    if x <= p[0]:
        return p[1]
    if x >= p[2 * n - 2]:
        return p[2 * n - 1]
    for k in range(n - 1):
        x1 = p[2 * k]
        x2 = p[2 * k + 2]
        if x1 <= x < x2:
            y1 = p[2 * k + 1]
            y = y1 + (p[2 * k + 3] - y1) * (x - x1) / (x2 - x1)
            return min(max(y, 0.0), 1.0)
    return p[2 * n - 1]


#: The one-sample function of each shape, in the order of :data:`SHAPES` (its kernel code).
SCALAR: dict[str, Callable[..., float]] = {
    "triangle": triangle_at,
    "trapezoid": trapezoid_at,
    "gaussian": gaussian_at,
    "bell": bell_at,
    "sigmoid": sigmoid_at,
    "singleton": singleton_at,
    "points": points_at,
}
TRIANGLE, TRAPEZOID, GAUSSIAN, BELL, SIGMOID, SINGLETON, POINTS = range(7)


@_scalar
def mu(code: int, F: np.ndarray, o: int, n: int, x: float) -> float:  # noqa: N803
    """The membership of ``x`` in the set of shape ``code`` (its index in :data:`SHAPES`)
    whose ``n`` parameters are ``F[o:o + n]`` (the compiled system's layout)."""
    if code == TRIANGLE:
        return triangle_at(x, F[o], F[o + 1], F[o + 2])
    if code == TRAPEZOID:
        return trapezoid_at(x, F[o], F[o + 1], F[o + 2], F[o + 3])
    if code == GAUSSIAN:
        return gaussian_at(x, F[o], F[o + 1])
    if code == BELL:
        return bell_at(x, F[o], F[o + 1], F[o + 2])
    if code == SIGMOID:
        return sigmoid_at(x, F[o], F[o + 1])
    if code == SINGLETON:
        return singleton_at(x, F[o])
    return points_at(x, F[o:o + n])


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _mu_array(code: int, p: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    for i in range(x.shape[0]):
        out[i] = mu(code, p, 0, p.shape[0], x[i])


# ---------------------------------------------------------------------- arrays
def _apply(shape: str, x: ArrayLike, params: Sequence[float]) -> FloatArray:
    """``shape``'s one-sample function at every element of ``x`` (an array of ``x``'s shape)."""
    xa = np.asarray(x, dtype=np.float64)
    out = np.empty(xa.shape)  # C-contiguous: its flat view is written in place
    _mu_array(_CODES[shape], np.asarray(params, dtype=np.float64), np.ascontiguousarray(xa.reshape(-1)),
              out.reshape(-1))
    return out


def trapezoid(x: ArrayLike, a: float, b: float, c: float, d: float) -> FloatArray:
    """Trapezoid: 0 up to ``a``, rising to 1 at ``b``, 1 on ``[b, c]``, falling to 0 at ``d``."""
    return _apply("trapezoid", x, (a, b, c, d))


def triangle(x: ArrayLike, a: float, b: float, c: float) -> FloatArray:
    """Triangle: 0 at ``a``, peak 1 at ``b``, 0 at ``c`` (a trapezoid with ``b == c``)."""
    return _apply("triangle", x, (a, b, c))


def gaussian(x: ArrayLike, mean: float, sigma: float) -> FloatArray:
    """Gaussian bell ``exp(-(x - mean)^2 / (2 sigma^2))``."""
    return _apply("gaussian", x, (mean, sigma))


def bell(x: ArrayLike, a: float, b: float, c: float) -> FloatArray:
    """Generalized bell ``1 / (1 + |(x - c) / a|^(2 b))`` (width a, slope b, centre c)."""
    return _apply("bell", x, (a, b, c))


def sigmoid(x: ArrayLike, c: float, slope: float) -> FloatArray:
    """Sigmoid ``1 / (1 + exp(-slope (x - c)))``; a negative slope opens to the left."""
    return _apply("sigmoid", x, (c, slope))


def singleton(x: ArrayLike, v: float) -> FloatArray:
    """Singleton at ``v``: 1 where ``x == v`` exactly, else 0."""
    return _apply("singleton", x, (v,))


def points(x: ArrayLike, *params: float) -> FloatArray:
    """Piecewise linear through ``(x1, y1), ..., (xn, yn)``, constant outside ``[x1, xn]``."""
    return _apply("points", x, params)


SHAPES: dict[str, Callable[..., FloatArray]] = {
    "triangle": triangle,
    "trapezoid": trapezoid,
    "gaussian": gaussian,
    "bell": bell,
    "sigmoid": sigmoid,
    "singleton": singleton,
    "points": points,
}
_CODES: dict[str, int] = {name: i for i, name in enumerate(SHAPES)}
if list(SCALAR) != list(SHAPES) or _CODES["points"] != POINTS:  # pragma: no cover - a new shape needs a branch in mu
    raise ImportError(f"membership shapes {list(SHAPES)} and their one-sample functions {list(SCALAR)} differ")

_N_PARAMS: dict[str, int] = {
    "triangle": 3,
    "trapezoid": 4,
    "gaussian": 2,
    "bell": 3,
    "sigmoid": 2,
    "singleton": 1,
}


def check_params(shape: str, params: Sequence[Any], where: str = "") -> tuple[float, ...]:
    """Validate ``params`` for ``shape`` and return them as a tuple of floats.

    Raises :class:`~fuzzyrl.errors.ConfigError` naming ``where`` (e.g. ``"term 'near' of
    variable 'distance'"``) when the shape is unknown, the count is wrong, a value is not
    finite or the ordering the shape needs is violated.
    """
    pre = f"{where}: " if where else ""
    if shape not in SHAPES:
        raise ConfigError(
            f"{pre}unknown membership shape {shape!r}; choose one of {sorted(SHAPES)}"
        )
    try:
        p = tuple(float(v) for v in params)
    except (TypeError, ValueError):
        raise ConfigError(f"{pre}{shape} parameters {params!r} are not numbers") from None
    if not all(math.isfinite(v) for v in p):
        raise ConfigError(f"{pre}{shape} parameters {p!r} must be finite")
    n = _N_PARAMS.get(shape)
    if n is not None and len(p) != n:
        raise ConfigError(f"{pre}{shape} takes {n} parameters, got {len(p)}: {p!r}")
    if shape in ("triangle", "trapezoid") and list(p) != sorted(p):
        raise ConfigError(f"{pre}{shape} parameters {p!r} must be in non-decreasing order")
    if shape == "gaussian" and p[1] <= 0:
        raise ConfigError(f"{pre}gaussian sigma={p[1]!r} must be > 0")
    if shape == "bell" and (p[0] <= 0 or p[1] <= 0):
        raise ConfigError(f"{pre}bell width a={p[0]!r} and slope b={p[1]!r} must be > 0")
    if shape == "points":
        if len(p) < 2 or len(p) % 2:
            raise ConfigError(f"{pre}points need (x, y) pairs, got {len(p)} numbers")
        xs, ys = p[0::2], p[1::2]
        if list(xs) != sorted(xs):
            raise ConfigError(f"{pre}points x values {xs!r} must be non-decreasing")
        if any(y < 0 or y > 1 for y in ys):
            raise ConfigError(f"{pre}points y values {ys!r} must lie in [0, 1]")
    return p


def evaluate(shape: str, params: Sequence[float], x: ArrayLike) -> FloatArray:
    """Evaluate the membership function ``shape`` with ``params`` at ``x``."""
    return SHAPES[shape](x, *params)


def peak(shape: str, params: Sequence[float], low: float, high: float) -> float:
    """Where the function is largest on ``[low, high]`` (mean of the maxima).

    This is ``r̄_l`` of the center-average defuzzifier (Zhai et al. 2009 eq. 3: "the point at which
    the membership function of fuzzy set B achieves its maximum value").  Exact for
    triangle, trapezoid (plateau midpoint), gaussian, bell and singleton; for sigmoid and
    points the mean of the maxima over 10 001 samples of ``[low, high]``.
    """
    p = tuple(params)
    if shape == "triangle":
        return p[1]
    if shape == "trapezoid":
        return 0.5 * (p[1] + p[2])
    if shape == "gaussian":
        return p[0]
    if shape in ("bell",):
        return p[2]
    if shape == "singleton":
        return p[0]
    xs = np.linspace(low, high, 10_001)
    ys = evaluate(shape, p, xs)
    top = ys >= ys.max() - 1e-12
    return float(xs[top].mean())
