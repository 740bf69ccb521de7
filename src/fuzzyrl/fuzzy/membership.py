"""Membership functions: pure, vectorized, one signature ``f(x, *params) -> ndarray``.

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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyrl.errors import ConfigError

FloatArray = NDArray[np.float64]

__all__ = [
    "SHAPES",
    "bell",
    "check_params",
    "evaluate",
    "gaussian",
    "peak",
    "points",
    "sigmoid",
    "singleton",
    "trapezoid",
    "triangle",
]


def _arr(x: ArrayLike) -> FloatArray:
    return np.asarray(x, dtype=np.float64)


def trapezoid(x: ArrayLike, a: float, b: float, c: float, d: float) -> FloatArray:
    """Trapezoid: 0 up to ``a``, rising to 1 at ``b``, 1 on ``[b, c]``, falling to 0 at ``d``."""
    xa = _arr(x)
    y = np.zeros_like(xa)
    y[(xa >= b) & (xa <= c)] = 1.0
    if b > a:
        m = (xa > a) & (xa < b)
        y[m] = (xa[m] - a) / (b - a)
    if d > c:
        m = (xa > c) & (xa < d)
        y[m] = (d - xa[m]) / (d - c)
    return y


def triangle(x: ArrayLike, a: float, b: float, c: float) -> FloatArray:
    """Triangle: 0 at ``a``, peak 1 at ``b``, 0 at ``c`` (a trapezoid with ``b == c``)."""
    return trapezoid(x, a, b, b, c)


def gaussian(x: ArrayLike, mean: float, sigma: float) -> FloatArray:
    """Gaussian bell ``exp(-(x - mean)^2 / (2 sigma^2))``."""
    xa = _arr(x)
    return np.exp(-((xa - mean) ** 2) / (2.0 * sigma * sigma))


def bell(x: ArrayLike, a: float, b: float, c: float) -> FloatArray:
    """Generalized bell ``1 / (1 + |(x - c) / a|^(2 b))`` (width a, slope b, centre c)."""
    xa = _arr(x)
    return 1.0 / (1.0 + np.abs((xa - c) / a) ** (2.0 * b))


def sigmoid(x: ArrayLike, c: float, slope: float) -> FloatArray:
    """Sigmoid ``1 / (1 + exp(-slope (x - c)))``; a negative slope opens to the left."""
    xa = _arr(x)
    z = np.clip(-slope * (xa - c), -700.0, 700.0)
    return 1.0 / (1.0 + np.exp(z))


def singleton(x: ArrayLike, v: float) -> FloatArray:
    """Singleton at ``v``: 1 where ``x == v`` exactly, else 0."""
    xa = _arr(x)
    return (xa == v).astype(np.float64)


def points(x: ArrayLike, *params: float) -> FloatArray:
    """Piecewise linear through ``(x1, y1), ..., (xn, yn)``, constant outside ``[x1, xn]``."""
    xa = _arr(x)
    xs = np.asarray(params[0::2], dtype=np.float64)
    ys = np.asarray(params[1::2], dtype=np.float64)
    # interpolation can round a hair outside [0, 1] (e.g. -2.8e-17): clip, as the kernel does
    return np.asarray(np.clip(np.interp(xa, xs, ys), 0.0, 1.0), dtype=np.float64)


SHAPES: dict[str, Callable[..., FloatArray]] = {
    "triangle": triangle,
    "trapezoid": trapezoid,
    "gaussian": gaussian,
    "bell": bell,
    "sigmoid": sigmoid,
    "singleton": singleton,
    "points": points,
}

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
