"""The Mamdani output as it was computed before the streaming kernel: every point of the
aggregate (grid points and level crossings) written into arrays, then defuzzified over
them.  Plain Python, a test oracle for :func:`fuzzyrl.fuzzy.kernels._mamdani_output`."""

# ruff: noqa
import math

import numpy as np

from fuzzyrl.fuzzy.kernels import (F_DEFAULTS, F_UHI, F_ULO, F_UMF, H_AGG, H_DEFUZZ, H_IMPL, H_NCONS,
                                   H_RES, O_COUT, O_CRULE, O_CTERM, O_OUTTERM)



def _agg_point(*args):
    from fuzzyrl.fuzzy.kernels import _agg_point as compiled

    return compiled.py_func(*args)


def mamdani_output(o: int, w: np.ndarray, I: np.ndarray, F: np.ndarray,  # noqa: E741, N803
                    levels: np.ndarray, terms: np.ndarray, xs: np.ndarray, ys: np.ndarray,
                    cuts: np.ndarray) -> float:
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
    lo = F[I[F_ULO] + o]
    hi = F[I[F_UHI] + o]
    h = (hi - lo) / (res - 1)
    m = 0
    for k in range(res):
        xk = lo + k * h if k < res - 1 else hi
        xs[m] = xk
        ys[m] = _agg_point(0.0, k, levels, terms, npairs, umf, res, impl, agg)
        m += 1
        if k == res - 1 or impl != 0:
            continue
        # activation-level crossings inside segment k (sorted insertion)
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
        for j in range(nc):
            xs[m] = xk + cuts[j] * h
            ys[m] = _agg_point(cuts[j], k, levels, terms, npairs, umf, res, impl, agg)
            m += 1
    return _defuzz_points(I[H_DEFUZZ], xs, ys, m, default)


def _defuzz_points(code: int, xs: np.ndarray, ys: np.ndarray, m: int,
            default: float) -> float:
    if code >= 2:  # mom, som, lom
        top = 0.0
        for k in range(m):
            top = max(top, ys[k])
        if top <= 0.0:
            return default
        tol = 1e-12 * top
        first = -1
        last = -1
        total = 0.0
        cnt = 0
        for k in range(m):
            if ys[k] >= top - tol:
                if first < 0:
                    first = k
                last = k
                total += xs[k]
                cnt += 1
        if code == 3:
            return xs[first]
        if code == 4:
            return xs[last]
        return total / cnt
    area = 0.0
    moment = 0.0
    for k in range(m - 1):
        dx = xs[k + 1] - xs[k]
        y1 = ys[k]
        y2 = ys[k + 1]
        area += 0.5 * dx * (y1 + y2)
        moment += dx * (y1 * (2.0 * xs[k] + xs[k + 1]) + y2 * (xs[k] + 2.0 * xs[k + 1])) / 6.0
    if area <= 0.0:
        return default
    if code == 0:
        return moment / area
    half = 0.5 * area
    acc = 0.0
    for k in range(m - 1):
        dx = xs[k + 1] - xs[k]
        y1 = ys[k]
        y2 = ys[k + 1]
        seg = 0.5 * dx * (y1 + y2)
        if acc + seg >= half and seg > 0.0:
            need = half - acc
            # area over [0, t] of the linear piece: y1 t + (y2 - y1) t^2 / (2 dx)
            a = 0.5 * (y2 - y1) / dx
            if abs(a) < 1e-300:
                return xs[k] + need / y1
            disc = max(y1 * y1 + 4.0 * a * need, 0.0)
            return xs[k] + (-y1 + math.sqrt(disc)) / (2.0 * a)
        acc += seg
    return xs[m - 1]


