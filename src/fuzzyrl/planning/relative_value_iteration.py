"""Relative value iteration: the optimal average reward (gain) of a known model.

The average-reward criterion of R-learning (Zhai et al. 2009 eqs. 5–6; Schwartz 1993; Mahadevan
1996) ranks policies by their gain ``ρ^μ = lim (1/N) E[Σ_{t<N} r_t]``.  For a unichain
model (every stationary policy has one recurrent class) the optimal gain ρ* and a bias
``h`` solve the average-reward optimality equation

    ρ* + h(s) = max_a Σ_k p_k [ r_k + h(s'_k) ].

White's (1963) relative value iteration sweeps ``T h = max_a Σ p [r + h(s')]`` and pins
``h(reference) = 0``.  To be safe on periodic chains it sweeps the aperiodic transform
``T_τ h = (1 − τ) h + τ T h`` (Puterman 1994 §8.5.5; the gain and optimal policies are
unchanged, ``τ = 1`` is the plain sweep).  After each sweep

    min_s (T h − h)(s) ≤ ρ* ≤ max_s (T h − h)(s),

so it stops when that span is below ``theta`` and returns the midpoint as ρ*.
:func:`policy_gain` gives the gain of one deterministic policy from its chain's stationary
distribution (to check a learned policy against ρ*).

An outcome that ends the episode restarts it from the model's start distribution (the
continuing view a learner that keeps learning across episodes has), which needs a model
with start states (:class:`~fuzzyrl.envs.tabular.TransitionTables` or an env holding them).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.envs.tabular import TransitionTables
from fuzzyrl.errors import ConfigError
from fuzzyrl.planning.value_iteration import backup, bellman_terms, outcome_arrays
from fuzzyrl.validation import check_int, check_range


def _start_distribution(model: Any, n_states: int) -> np.ndarray:
    inner = getattr(model, "unwrapped", model)
    tables = model if isinstance(model, TransitionTables) else getattr(inner, "tables", None)
    if not isinstance(tables, TransitionTables):
        raise ConfigError(
            "relative_value_iteration: the model has outcomes that end the episode, and no start "
            "distribution to restart from; give TransitionTables or an env with .tables"
        )
    start = np.zeros(n_states)
    start[tables.init_states] = np.diff(np.concatenate([[0.0], tables.init_cum]))
    return start


def relative_value_iteration(
    model: Any,
    reference_state: int = 0,
    aperiodicity: float = 0.5,
    theta: float = 1e-10,
    max_iterations: int = 1_000_000,
) -> tuple[float, np.ndarray, np.ndarray]:
    """``(gain ρ*, bias h[S], Q[S, A])`` of a unichain ``model`` (module docstring).

    ``h`` has ``h(reference_state) = 0``; ``Q(s, a) = Σ p [r + h(s')] − ρ*`` so that
    ``max_a Q = h`` and the greedy policy of ``Q`` is gain-optimal.  ``aperiodicity`` is τ
    in (0, 1].  A ConfigError says when the span has not fallen below ``theta`` after
    ``max_iterations`` sweeps (a multichain model may have no single gain).
    """
    where = "relative_value_iteration"
    prob, nxt, rew, term = outcome_arrays(model)
    n_s = prob.shape[0]
    ref = check_int("reference_state", reference_state, 0, n_s - 1, where=where)
    tau = check_range("aperiodicity", aperiodicity, 0.0, 1.0, low_inclusive=False, where=where)
    tol = check_range("theta", theta, 0.0, None, low_inclusive=False, where=where)
    n_iter = check_int("max_iterations", max_iterations, 1, where=where)
    exp_r, cont = bellman_terms(prob, rew, term)
    ends = (prob * term).sum(axis=2)  # [S, A] mass that restarts
    start = _start_distribution(model, n_s) if ends.any() else np.zeros(n_s)

    def restarting_backup(h: np.ndarray) -> np.ndarray:
        return backup(exp_r, cont, nxt, h, 1.0) + ends * (start @ h)

    h = np.zeros(n_s)
    span = np.inf
    for _ in range(n_iter):
        diff = restarting_backup(h).max(axis=1) - h
        low, high = float(diff.min()), float(diff.max())
        span = high - low
        if span < tol:
            gain = 0.5 * (low + high)
            return gain, h - h[ref], restarting_backup(h - h[ref]) - gain
        h = h + tau * diff
        h = h - h[ref]
    raise ConfigError(
        f"{where}: not converged after max_iterations={n_iter} sweeps (span of T h − h still "
        f"{span:.3g} >= theta={tol:g}); the model may be multichain (no single gain)"
    )


def policy_gain(model: Any, policy: Any, tol: float = 1e-13, max_iterations: int = 1_000_000) -> float:
    """The average reward per step of the deterministic ``policy`` (an action per state), from
    the model's start distribution (uniform over the states if it has none): ``Σ_s d(s)
    r(s, μ(s))`` with ``d`` the long-run distribution of its chain, found by iterating
    ``d ← (d + d P_μ) / 2`` from the start (episodes that end restart as in
    :func:`relative_value_iteration`).  States the start never reaches do not count."""
    prob, nxt, rew, term = outcome_arrays(model)
    n_s, n_a = prob.shape[:2]
    pi = np.asarray(policy)
    if pi.shape != (n_s,) or not np.issubdtype(pi.dtype, np.integer) or pi.min() < 0 or pi.max() >= n_a:
        raise ConfigError(f"policy_gain: policy must be {n_s} action indices in [0, {n_a})")
    rows = np.arange(n_s)
    p, s2, t = prob[rows, pi], nxt[rows, pi], term[rows, pi]
    ends = (p * t).sum(axis=1)
    try:
        start = _start_distribution(model, n_s)
    except ConfigError:
        if ends.any():
            raise
        start = np.full(n_s, 1.0 / n_s)
    flow = p * ~t
    d = start
    for _ in range(max_iterations):
        step = np.bincount(s2.ravel(), weights=(d[:, None] * flow).ravel(), minlength=n_s) + (d @ ends) * start
        new = 0.5 * (d + step)
        if float(np.abs(new - d).sum()) < tol:
            return float(new @ (p * rew[rows, pi]).sum(axis=1))
        d = new
    raise ConfigError(f"policy_gain: the state distribution has not settled after max_iterations={max_iterations}")
