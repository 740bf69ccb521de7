"""Value iteration: the dynamic-programming baseline when the world's model is known.

The survey (§4.3) describes it as backing up state values: each state's value is
replaced by the best, over actions, of the immediate reinforcement plus the value of the
resulting state, until nothing changes.  This is Bellman's (1957) optimality equation

    Q(s, a) = Σ_k p_k [ r_k + γ (1 − terminal_k) V(s'_k) ],    V(s) = max_a Q(s, a),

solved by synchronous sweeps from ``V = 0``.  Outcomes that end the episode do not
bootstrap.  The model may be :class:`~fuzzyrl.envs.tabular.TransitionTables`, an env with
``.tables`` (Gymnasium wrappers are looked through), or any env or dict in Gymnasium's
toy-text form ``P[s][a] = [(p, s', r, terminated), ...]``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.envs.tabular import TransitionTables
from fuzzyrl.errors import ConfigError
from fuzzyrl.validation import check_int, check_range

#: padded outcome arrays ``(prob, next_state, reward, terminal)``, each ``[S, A, K]``.
OutcomeArrays = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _from_P(P: Any) -> OutcomeArrays:  # noqa: N803 - Gymnasium's name
    """Pad a toy-text model ``P[s][a]`` into outcome arrays, checking its shape."""
    try:
        n_s = len(P)
        n_a = len(P[0])
        k_max = max(len(P[s][a]) for s in range(n_s) for a in range(n_a))
    except (KeyError, IndexError, TypeError) as exc:
        raise ConfigError(
            "value_iteration: the model P must map every state 0..S-1 to every action 0..A-1; "
            f"looking it up failed with {exc!r}"
        ) from None
    prob = np.zeros((n_s, n_a, k_max))
    nxt = np.zeros((n_s, n_a, k_max), dtype=np.int64)
    rew = np.zeros((n_s, n_a, k_max))
    term = np.zeros((n_s, n_a, k_max), dtype=np.bool_)
    for s in range(n_s):
        if len(P[s]) != n_a:
            raise ConfigError(
                f"value_iteration: state {s} has {len(P[s])} actions, state 0 has {n_a}"
            )
        for a in range(n_a):
            for k, (p, s2, r, t) in enumerate(P[s][a]):
                if not 0 <= int(s2) < n_s:
                    raise ConfigError(
                        f"value_iteration: P[{s}][{a}] leads to state {s2}, not in [0, {n_s})"
                    )
                prob[s, a, k], nxt[s, a, k], rew[s, a, k], term[s, a, k] = p, s2, r, t
    return prob, nxt, rew, term


def outcome_arrays(model: Any) -> OutcomeArrays:
    """``(prob, next_state, reward, terminal)`` arrays ``[S, A, K]`` of ``model`` (see the
    module docstring for what ``model`` may be)."""
    if isinstance(model, TransitionTables):
        return model.prob, model.next_state, model.reward, model.terminal
    inner = getattr(model, "unwrapped", model)
    tables = getattr(inner, "tables", None)
    if isinstance(tables, TransitionTables):
        return outcome_arrays(tables)
    if isinstance(model, dict):
        return _from_P(model)
    if hasattr(inner, "P"):
        return _from_P(inner.P)
    raise ConfigError(
        f"value_iteration: model of type {type(model).__name__} is not TransitionTables, an env "
        "with .tables or .P, nor a dict P[s][a] = [(p, s', r, terminated), ...]"
    )


def bellman_terms(prob: np.ndarray, rew: np.ndarray, term: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(r̄[S, A], c[S, A, K])`` of outcome arrays: the expected reward and the probability
    mass of each outcome that bootstraps (outcomes that end the episode do not)."""
    return (prob * rew).sum(axis=2), prob * ~term


def backup(exp_r: np.ndarray, cont: np.ndarray, nxt: np.ndarray | None, v: np.ndarray, gamma: float) -> np.ndarray:
    """One Bellman backup of the values ``v``: ``Q[S, A] = r̄ + γ Σ_k c_k v(s'_k)`` with the
    outcomes' next states ``nxt[S, A, K]``, or, ``nxt=None``, ``c[S, A, S]`` over every next
    state (a dense model).  The one backup of value iteration, policy iteration's
    improvement step, relative value iteration (``γ = 1``) and the multiple-model learner."""
    ahead = cont @ v if nxt is None else (cont * v[nxt]).sum(axis=2)
    return np.asarray(exp_r + gamma * ahead)


def value_iteration(
    model: Any, gamma: float, theta: float = 1e-10, max_iterations: int = 100_000
) -> tuple[np.ndarray, np.ndarray]:
    """The optimal values ``V[S]`` and action values ``Q[S, A]`` of ``model``.

    Sweeps the Bellman optimality backup (module docstring; RL survey §4.3) until the largest
    change of ``V`` in a sweep is below ``theta``.  ``gamma`` may be 1 for tasks where every
    policy worth following ends (e.g. CliffWorld); if the sweeps have not converged after
    ``max_iterations`` a ConfigError says so (e.g. ``gamma=1`` on a continuing task).
    The returned ``V`` is ``Q.max(axis=1)``; both satisfy the Bellman equation to within
    about ``gamma * theta``.
    """
    g = check_range("gamma", gamma, 0.0, 1.0, where="value_iteration")
    tol = check_range("theta", theta, 0.0, None, low_inclusive=False, where="value_iteration")
    n_iter = check_int("max_iterations", max_iterations, 1, where="value_iteration")
    prob, nxt, rew, term = outcome_arrays(model)
    exp_r, cont = bellman_terms(prob, rew, term)
    v = np.zeros(prob.shape[0])
    delta = np.inf
    for _ in range(n_iter):
        v_new = backup(exp_r, cont, nxt, v, g).max(axis=1)
        delta = float(np.max(np.abs(v_new - v)))
        v = v_new
        if delta < tol:
            q = backup(exp_r, cont, nxt, v, g)
            return q.max(axis=1), q  # one more backup, so that V = max_a Q exactly
    raise ConfigError(
        f"value_iteration: not converged after max_iterations={n_iter} sweeps (last change "
        f"{delta:.3g} >= theta={tol:g}); with gamma={g:g} the values may be unbounded "
        "(a continuing task needs gamma < 1)"
    )


def greedy_policy(q: np.ndarray, atol: float = 1e-6) -> list[set[int]]:
    """For each state, the set of actions whose value is within ``atol`` of the best."""
    arr = np.asarray(q, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] == 0:
        raise ConfigError(
            f"greedy_policy: Q must be a [states, actions] array; got shape {arr.shape}"
        )
    tol = check_range("atol", atol, 0.0, None, where="greedy_policy")
    best = arr.max(axis=1, keepdims=True)
    return [set(np.flatnonzero(row).tolist()) for row in arr >= best - tol]
