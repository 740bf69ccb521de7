"""Policy evaluation and policy iteration: dynamic programming on a known model.

RL survey §4.3: the value ``e(s)`` of a state under an action map μ is "the cumulative
reinforcement collected by the agent provided it starts from state s and follows the action
map μ thereafter"; the optimal action map maximizes the value of every state.  Howard's
(1960) policy iteration alternates

* **evaluation** — solve the linear system ``V = r_μ + γ P_μ V`` exactly
  (``(I − γ P_μ) V = r_μ``, outcomes that end the episode do not bootstrap), and
* **improvement** — ``μ(s) ← argmax_a Q(s, a)``, keeping the current action when it is
  within ``atol`` of the best (so ties do not make it cycle),

until the policy is stable.  The model may be anything
:func:`~fuzzyrl.planning.value_iteration.outcome_arrays` reads.  :func:`value_loss` measures
how much a learned Q-table's greedy policy loses against the optimum, ``V*(s) − V^π(s)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.errors import ConfigError
from fuzzyrl.planning.value_iteration import backup, bellman_terms, outcome_arrays, value_iteration
from fuzzyrl.validation import check_int, check_range


def _policy_array(policy: Any, n_states: int, n_actions: int, where: str) -> np.ndarray:
    pi = np.asarray(policy)
    if pi.shape != (n_states,) or not np.issubdtype(pi.dtype, np.integer):
        raise ConfigError(f"{where}: policy must be {n_states} action indices (one per state); got {pi!r:.80}")
    bad = np.flatnonzero((pi < 0) | (pi >= n_actions))
    if bad.size:
        raise ConfigError(f"{where}: policy[{int(bad[0])}] = {int(pi[bad[0]])} is not an action in [0, {n_actions})")
    return pi.astype(np.int64)


def policy_evaluation(model: Any, policy: Any, gamma: float) -> np.ndarray:
    """``V^μ[S]`` of the deterministic ``policy`` (an action index per state), solved exactly.

    ``gamma = 1`` works when the policy ends every episode from every state; otherwise the
    system is singular and a ConfigError says so.
    """
    g = check_range("gamma", gamma, 0.0, 1.0, where="policy_evaluation")
    prob, nxt, rew, term = outcome_arrays(model)
    n_s, n_a = prob.shape[:2]
    pi = _policy_array(policy, n_s, n_a, "policy_evaluation")
    rows = np.arange(n_s)
    p, s2, r, t = prob[rows, pi], nxt[rows, pi], rew[rows, pi], term[rows, pi]  # [S, K]
    transition = np.zeros((n_s, n_s))
    np.add.at(transition, (np.repeat(rows, p.shape[1]), s2.ravel()), (p * ~t).ravel())
    system = np.eye(n_s) - g * transition
    try:
        return np.linalg.solve(system, (p * r).sum(axis=1))
    except np.linalg.LinAlgError:
        raise ConfigError(
            f"policy_evaluation: with gamma={g:g} the policy's values are unbounded (it never ends "
            "the episode from some state); use gamma < 1"
        ) from None


def q_from_values(model: Any, v: np.ndarray, gamma: float) -> np.ndarray:
    """``Q[S, A] = Σ_k p_k [r_k + γ (1 − terminal_k) V(s'_k)]``: one backup of ``v``."""
    prob, nxt, rew, term = outcome_arrays(model)
    return backup(*bellman_terms(prob, rew, term), nxt, v, gamma)


def policy_iteration(
    model: Any, gamma: float, max_iterations: int = 1000, atol: float = 1e-9
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Howard's policy iteration (module docstring): ``(V*, Q*, policy)``.

    Starts from action 0 everywhere; a discount below 1 is needed unless that and every
    later policy end the episode from every state.
    """
    g = check_range("gamma", gamma, 0.0, 1.0, where="policy_iteration")
    n_iter = check_int("max_iterations", max_iterations, 1, where="policy_iteration")
    tol = check_range("atol", atol, 0.0, None, where="policy_iteration")
    prob = outcome_arrays(model)[0]
    pi = np.zeros(prob.shape[0], dtype=np.int64)
    for _ in range(n_iter):
        v = policy_evaluation(model, pi, g)
        q = q_from_values(model, v, g)
        best = q.max(axis=1)
        keep = q[np.arange(len(pi)), pi] >= best - tol
        new = np.where(keep, pi, q.argmax(axis=1))
        if np.array_equal(new, pi):
            return v, q, pi
        pi = new
    raise ConfigError(f"policy_iteration: the policy still changed after max_iterations={n_iter} improvements")


def greedy_actions(q: np.ndarray) -> np.ndarray:
    """The deterministic greedy policy of a Q-table: the lowest index among tied maxima."""
    arr = np.asarray(q, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] == 0:
        raise ConfigError(f"greedy_actions: Q must be a [states, actions] array; got shape {arr.shape}")
    return np.asarray(arr.argmax(axis=1), dtype=np.int64)


def value_loss(model: Any, q: np.ndarray, gamma: float, v_star: np.ndarray | None = None) -> np.ndarray:
    """``V*(s) − V^π(s)`` per state, π the greedy policy of ``q`` (lowest index among ties).

    ``V*`` comes from value iteration unless given.  Zero where the greedy action is optimal
    from ``s`` on; positive where following the learned policy loses return.
    """
    pi = greedy_actions(q)
    if v_star is None:
        v_star = value_iteration(model, gamma)[0]
    return np.asarray(v_star - policy_evaluation(model, pi, gamma))
