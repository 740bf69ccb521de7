"""The Numba kernels that evaluate a compiled fuzzy system (see :mod:`fuzzyrl.fuzzy.compiled`).

A system compiles to two flat arrays, ``I`` (int64) and ``F`` (float64), laid out by the
``H_*`` (header), ``O_*`` (offsets of int sections) and ``F_*`` (offsets of float sections)
indices below.  The kernels interpret them: fuzzify (:func:`fuzzyrl.fuzzy.membership.mu`, the
shapes' one-sample functions), run each rule's antecedent as a postfix program
(:func:`fire_strengths`), then take the weighted average (Sugeno, center average) or
aggregate and defuzzify over the sampled universe (Mamdani).  The public kernels
(:func:`fire_strengths`, :func:`run_batch`, :func:`run_batch_parallel`, :func:`run_range`)
can be called from other compiled code; the layout is private to this package.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from fuzzyrl.fuzzy import membership
from fuzzyrl.fuzzy.membership import mu as _mf
from fuzzyrl.runtime_args import runtime_int

#: Kernel code of each membership shape: its position in ``membership.SHAPES``.
SHAPE_CODES: dict[str, int] = {name: i for i, name in enumerate(membership.SHAPES)}

# postfix opcodes
PUSH, NOT, AND, OR = 0, 1, 2, 3

# header layout of the int array
(H_KIND, H_NIN, H_NRULES, H_NOUT, H_AND, H_OR, H_CLIP, H_IMPL, H_AGG, H_DEFUZZ, H_RES,
 H_NCONS, H_NTIN, H_NTOUT, H_STACK,
 O_TCODE, O_TVAR, O_TOFF, O_TLEN, O_PROG, O_PROGOFF, O_CRULE, O_COUT, O_CTERM, O_OUTTERM,
 F_LO, F_HI, F_PARAMS, F_WEIGHTS, F_DEFAULTS, F_COEF, F_UMF, F_ULO, F_UHI, HEADER) = range(35)


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tnorm(code: int, a: float, b: float) -> float:  # pragma: no cover - compiled
    if code == 0:
        return min(a, b)
    if code == 1:
        return a * b
    return max(0.0, a + b - 1.0)


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _snorm(code: int, a: float, b: float) -> float:  # pragma: no cover - compiled
    if code == 0:
        return max(a, b)
    if code == 1:
        return a + b - a * b
    return min(1.0, a + b)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def fire_strengths(x: np.ndarray, I: np.ndarray, F: np.ndarray, mu: np.ndarray,  # noqa: E741, N803
          stack: np.ndarray, w: np.ndarray) -> None:  # pragma: no cover - compiled
    """Write the firing strengths of every rule at the (clipped) input ``x`` into ``w``.

    ``I``/``F`` are a :class:`~fuzzyrl.fuzzy.compiled.CompiledSystem`'s ``ints``/``floats``;
    ``mu`` (``n_terms`` floats) and ``stack`` (``stack_depth`` floats) are scratch space.
    Callable from other compiled code."""
    ntin = I[H_NTIN]
    ot = I[O_TCODE]
    ov = I[O_TVAR]
    oo = I[O_TOFF]
    ol = I[O_TLEN]
    pbase = I[F_PARAMS]
    for j in range(ntin):
        mu[j] = _mf(I[ot + j], F, pbase + I[oo + j], I[ol + j], x[I[ov + j]])
    andc = I[H_AND]
    orc = I[H_OR]
    prog = I[O_PROG]
    poff = I[O_PROGOFF]
    wbase = I[F_WEIGHTS]
    for r in range(I[H_NRULES]):
        sp = 0
        for k in range(I[poff + r], I[poff + r + 1]):
            op = I[prog + 2 * k]
            if op == PUSH:
                stack[sp] = mu[I[prog + 2 * k + 1]]
                sp += 1
            elif op == NOT:
                stack[sp - 1] = 1.0 - stack[sp - 1]
            elif op == AND:
                sp -= 1
                stack[sp - 1] = _tnorm(andc, stack[sp - 1], stack[sp])
            else:
                sp -= 1
                stack[sp - 1] = _snorm(orc, stack[sp - 1], stack[sp])
        w[r] = stack[0] * F[wbase + r]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _sugeno(x: np.ndarray, w: np.ndarray, I: np.ndarray, F: np.ndarray,  # noqa: E741, N803
            dmax: np.ndarray, y: np.ndarray) -> None:  # pragma: no cover - compiled
    nin = I[H_NIN]
    ncoef = nin + 1
    cbase = I[F_COEF]
    ncons = I[H_NCONS]
    for o in range(I[H_NOUT]):
        num = 0.0
        den = 0.0
        if I[H_AGG] == 0:
            for c in range(ncons):
                if I[I[O_COUT] + c] != o:
                    continue
                wr = w[I[I[O_CRULE] + c]]
                if wr <= 0.0:
                    continue
                t = I[I[O_CTERM] + c]
                z = F[cbase + t * ncoef]
                for i in range(nin):
                    z += F[cbase + t * ncoef + 1 + i] * x[i]
                num += wr * z
                den += wr
        else:
            t0 = I[I[O_OUTTERM] + o]
            t1 = I[I[O_OUTTERM] + o + 1]
            for t in range(t0, t1):
                dmax[t] = 0.0
            for c in range(ncons):
                if I[I[O_COUT] + c] == o:
                    t = I[I[O_CTERM] + c]
                    dmax[t] = max(dmax[t], w[I[I[O_CRULE] + c]])
            for t in range(t0, t1):
                if dmax[t] > 0.0:
                    z = F[cbase + t * ncoef]
                    for i in range(nin):
                        z += F[cbase + t * ncoef + 1 + i] * x[i]
                    num += dmax[t] * z
                    den += dmax[t]
        y[o] = num / den if den > 0.0 else F[I[F_DEFAULTS] + o]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _agg_point(t1: float, k: int, levels: np.ndarray, terms: np.ndarray, npairs: int,
               umf: np.ndarray, res: int, impl: int, agg: int) -> float:  # pragma: no cover
    """Aggregate at fraction ``t1`` of grid segment ``k`` (``t1 = 0`` is the grid point)."""
    acc = 0.0
    for q in range(npairs):
        row = terms[q] * res
        m = umf[row + k]
        if t1 > 0.0:
            m = m + (umf[row + k + 1] - m) * t1
        v = min(levels[q], m) if impl == 0 else levels[q] * m
        if agg == 0:
            acc = max(acc, v)
        else:
            acc += v
    if agg == 2:
        acc = min(acc, 1.0)
    return acc


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _mamdani_output(o: int, w: np.ndarray, I: np.ndarray, F: np.ndarray,  # noqa: E741, N803
                    levels: np.ndarray, terms: np.ndarray, xs: np.ndarray, ys: np.ndarray,
                    cuts: np.ndarray) -> float:  # pragma: no cover - compiled
    """Output ``o`` of a Mamdani system whose rules fired with strengths ``w``.

    The aggregate is the piecewise-linear function through its values at the grid points of
    the sampled universe and, with ``min`` implication, at the points inside a grid segment
    where a consequent set crosses its activation level (where the clipped set has a corner);
    it is defuzzified exactly (:func:`_defuzz`).  The grid values are computed set by set
    (loops over the grid that vectorize), then one streaming pass over the segments adds the
    crossing points where they occur: no array of points is materialised.  ``xs`` (flags of
    the segments holding crossings), ``ys`` (grid values), ``levels``/``terms`` (the fired
    pairs) and ``cuts`` are scratch."""
    res = I[H_RES]
    impl = I[H_IMPL]
    agg = I[H_AGG]
    ncons = I[H_NCONS]
    default = F[I[F_DEFAULTS] + o]
    umf = F[I[F_UMF]:]
    # the (activation level, term) pairs of this output
    npairs = 0
    if agg == 0:
        t0 = I[I[O_OUTTERM] + o]
        t1 = I[I[O_OUTTERM] + o + 1]
        for t in range(t0, t1):
            lev = -1.0
            for c in range(ncons):
                if I[I[O_COUT] + c] == o and I[I[O_CTERM] + c] == t:
                    lev = max(lev, w[I[I[O_CRULE] + c]])
            if lev > 0.0:
                levels[npairs] = lev
                terms[npairs] = t
                npairs += 1
    else:
        for c in range(ncons):
            if I[I[O_COUT] + c] == o:
                lev = w[I[I[O_CRULE] + c]]
                if lev > 0.0:
                    levels[npairs] = lev
                    terms[npairs] = I[I[O_CTERM] + c]
                    npairs += 1
    if npairs == 0:
        return default
    # the aggregate at the grid points, and which segments hold level crossings
    for k in range(res):
        ys[k] = 0.0
        xs[k] = 0.0
    for q in range(npairs):
        u = umf[terms[q] * res:(terms[q] + 1) * res]
        lev = levels[q]
        if impl == 0:
            if agg == 0:
                for k in range(res):
                    ys[k] = max(ys[k], min(lev, u[k]))
            else:
                for k in range(res):
                    ys[k] += min(lev, u[k])
            for k in range(res - 1):  # a select, not a conditional store: the loop vectorizes
                xs[k] = 1.0 if (u[k] - lev) * (u[k + 1] - lev) < 0.0 else xs[k]
        elif agg == 0:
            for k in range(res):
                ys[k] = max(ys[k], lev * u[k])
        else:
            for k in range(res):
                ys[k] += lev * u[k]
    if agg == 2:
        for k in range(res):
            ys[k] = min(ys[k], 1.0)
    lo = F[I[F_ULO] + o]
    hi = F[I[F_UHI] + o]
    return _defuzz(I[H_DEFUZZ], lo, hi, res, xs, ys, levels, terms, runtime_int(npairs), umf, impl, agg, cuts, default)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _cuts(k: int, levels: np.ndarray, terms: np.ndarray, npairs: int, umf: np.ndarray, res: int,
          cuts: np.ndarray) -> int:  # pragma: no cover - compiled
    """The fractions of grid segment ``k`` where a set crosses its activation level, sorted
    into ``cuts``; returns how many."""
    nc = 0
    for q in range(npairs):
        row = terms[q] * res
        y1 = umf[row + k]
        y2 = umf[row + k + 1]
        lev = levels[q]
        if (y1 - lev) * (y2 - lev) < 0.0:
            f = (lev - y1) / (y2 - y1)
            j = nc
            while j > 0 and cuts[j - 1] > f:
                cuts[j] = cuts[j - 1]
                j -= 1
            cuts[j] = f
            nc += 1
    return nc


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _defuzz(code: int, lo: float, hi: float, res: int, flags: np.ndarray, ys: np.ndarray,
            levels: np.ndarray, terms: np.ndarray, npairs: int, umf: np.ndarray, impl: int, agg: int,
            cuts: np.ndarray, default: float) -> float:  # pragma: no cover - compiled
    """Defuzzify the piecewise-linear aggregate (see :func:`_mamdani_output`), streaming over
    its points in order: grid point ``k`` at ``lo + k h`` (the last at ``hi``) with value
    ``ys[k]``, then, where ``flags[k]``, the level crossings inside segment ``k``.

    Centroid and bisector integrate the linear pieces exactly (trapezoids and their first
    moments; the bisector solves the quadratic inside the piece where half the area is
    reached); mean, smallest and largest of maxima take the points within ``1e-12`` (relative)
    of the top value."""
    h = (hi - lo) / (res - 1)
    if code >= 2:  # mom, som, lom: two passes, the top value then the points reaching it
        top = 0.0
        for k in range(res):
            top = max(top, ys[k])
            if k < res - 1 and flags[k] != 0.0:
                nc = _cuts(k, levels, terms, npairs, umf, res, cuts)
                for j in range(nc):
                    top = max(top, _agg_point(cuts[j], k, levels, terms, npairs, umf, res, impl, agg))
        if top <= 0.0:
            return default
        tol = 1e-12 * top
        first = math.nan
        last = math.nan
        total = 0.0
        cnt = 0
        for k in range(res):
            xk = lo + k * h if k < res - 1 else hi
            if ys[k] >= top - tol:
                if cnt == 0:
                    first = xk
                last = xk
                total += xk
                cnt += 1
            if k < res - 1 and flags[k] != 0.0:
                nc = _cuts(k, levels, terms, npairs, umf, res, cuts)
                for j in range(nc):
                    if _agg_point(cuts[j], k, levels, terms, npairs, umf, res, impl, agg) >= top - tol:
                        x = xk + cuts[j] * h
                        if cnt == 0:
                            first = x
                        last = x
                        total += x
                        cnt += 1
        if code == 3:
            return first
        if code == 4:
            return last
        return total / cnt
    # centroid, bisector: the area and first moment of every linear piece, in order
    area = 0.0
    moment = 0.0
    x1 = lo + 0 * h  # the grid's first point, as lo + k h
    y1 = ys[0]
    for k in range(res - 1):
        if flags[k] != 0.0:
            xk = x1
            nc = _cuts(k, levels, terms, npairs, umf, res, cuts)
            for j in range(nc):
                x2 = xk + cuts[j] * h
                y2 = _agg_point(cuts[j], k, levels, terms, npairs, umf, res, impl, agg)
                dx = x2 - x1
                area += 0.5 * dx * (y1 + y2)
                moment += dx * (y1 * (2.0 * x1 + x2) + y2 * (x1 + 2.0 * x2)) / 6.0
                x1 = x2
                y1 = y2
        x2 = lo + (k + 1) * h if k + 1 < res - 1 else hi
        y2 = ys[k + 1]
        dx = x2 - x1
        area += 0.5 * dx * (y1 + y2)
        moment += dx * (y1 * (2.0 * x1 + x2) + y2 * (x1 + 2.0 * x2)) / 6.0
        x1 = x2
        y1 = y2
    if area <= 0.0:
        return default
    if code == 0:
        return moment / area
    half = 0.5 * area
    acc = 0.0
    x1 = lo + 0 * h  # the grid's first point, as lo + k h
    y1 = ys[0]
    for k in range(res - 1):
        nc = _cuts(k, levels, terms, npairs, umf, res, cuts) if flags[k] != 0.0 else 0
        xk = x1
        for j in range(nc + 1):
            if j < nc:
                x2 = xk + cuts[j] * h
                y2 = _agg_point(cuts[j], k, levels, terms, npairs, umf, res, impl, agg)
            else:
                x2 = lo + (k + 1) * h if k + 1 < res - 1 else hi
                y2 = ys[k + 1]
            dx = x2 - x1
            seg = 0.5 * dx * (y1 + y2)
            if acc + seg >= half and seg > 0.0:
                need = half - acc
                # area over [0, t] of the linear piece: y1 t + (y2 - y1) t^2 / (2 dx)
                a = 0.5 * (y2 - y1) / dx
                if abs(a) < 1e-300:
                    return x1 + need / y1
                disc = max(y1 * y1 + 4.0 * a * need, 0.0)
                return x1 + (-y1 + math.sqrt(disc)) / (2.0 * a)
            acc += seg
            x1 = x2
            y1 = y2
    return hi


@numba.njit(cache=True, nogil=True, error_model="numpy")
def run_batch(X: np.ndarray, I: np.ndarray, F: np.ndarray,  # noqa: E741, N803
              W: np.ndarray, Y: np.ndarray) -> None:  # pragma: no cover - compiled
    """Evaluate the samples ``X[s]`` (already checked) into ``W[s]`` (rule strengths) and
    ``Y[s]`` (outputs), on one core."""
    run_range(X, I, F, W, Y, runtime_int(0), X.shape[0])


@numba.njit(cache=True, nogil=True, error_model="numpy", parallel=True)
def run_batch_parallel(X: np.ndarray, I: np.ndarray, F: np.ndarray,  # noqa: E741, N803
                       W: np.ndarray, Y: np.ndarray, chunk: int) -> None:  # pragma: no cover
    """:func:`run_batch` on all cores, in chunks of ``chunk`` samples."""
    n = X.shape[0]
    nchunks = (n + chunk - 1) // chunk
    for c in numba.prange(nchunks):
        run_range(X, I, F, W, Y, c * chunk, min(n, (c + 1) * chunk))


@numba.njit(cache=True, nogil=True, error_model="numpy")
def run_range(X: np.ndarray, I: np.ndarray, F: np.ndarray,  # noqa: E741, N803
              W: np.ndarray, Y: np.ndarray, start: int, stop: int) -> None:  # pragma: no cover
    nin = I[H_NIN]
    nout = I[H_NOUT]
    mu = np.empty(max(I[H_NTIN], 1))
    stack = np.empty(max(I[H_STACK], 1))
    x = np.empty(nin)
    lo = F[I[F_LO]:I[F_LO] + nin]
    hi = F[I[F_HI]:I[F_HI] + nin]
    npair_max = max(I[H_NCONS], I[H_NTOUT], 1)
    dmax = np.empty(max(I[H_NTOUT], 1))
    levels = np.empty(npair_max)
    terms = np.empty(npair_max, dtype=np.int64)
    res = max(I[H_RES], 1)
    cap = res + (res - 1) * npair_max if I[H_IMPL] == 0 else res
    xs = np.empty(cap)
    ys = np.empty(cap)
    cuts = np.empty(npair_max)
    for s in range(start, stop):
        for i in range(nin):
            x[i] = min(max(X[s, i], lo[i]), hi[i])
        fire_strengths(x, I, F, mu, stack, W[s])
        if I[H_KIND] == 1:
            _sugeno(x, W[s], I, F, dmax, Y[s])
        else:
            for o in range(nout):
                Y[s, o] = _mamdani_output(o, W[s], I, F, levels, terms, xs, ys, cuts)
