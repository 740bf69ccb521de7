"""The compiled learner-in-the-loop trainer for the built-in tabular worlds.

:func:`run_tabular` steps a :class:`~fuzzyrl.envs.tabular.TransitionTables` world and a
tabular TD learner (Q-learning, Sarsa, Expected Sarsa) together in one Numba-compiled loop.
It draws random numbers from the same two generators, in the same order, as the per-step
Python path (``TabularEnv.step`` / ``reset`` and :mod:`fuzzyrl.agents.exploration`), so for
the same seed both paths give the same Q-table bit for bit (tested).

The loop also emulates Gymnasium's ``TimeLimit`` (``max_episode_steps``): truncation
bootstraps from the next state and resets, exactly as ``learn()`` does on the generic path.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker, TimeLimit
from numba import njit

from fuzzyrl.agents.schedules import CONSTANT, EXPONENTIAL, LINEAR
from fuzzyrl.envs.tabular import TabularEnv

Q_LEARNING, SARSA, EXPECTED_SARSA, R_LEARNING = 0, 1, 2, 3

# Indices of the int64 loop-state vector shared with Python.
ST_STATE, ST_PENDING, ST_EP_LEN, ST_T, ST_N_EP = 0, 1, 2, 3, 4

#: The most uniforms one step of :func:`run_tabular` takes from the env's stream (the step's
#: outcome and a reset) and from the agent's (Sarsa: a tie-broken ε-greedy choice at the
#: next state after one at an episode's start).
ENV_DRAWS, AGENT_DRAWS = 2, 4
#: Uniforms drawn per block (per stream) by the compiled loops.
BLOCK = 1 << 16


@njit(cache=True)
def _schedule(p: Any, t: int) -> float:
    """Evaluate the schedule packed as ``p = [kind, a, b, c, _]`` at step ``t``."""
    kind = int(p[0])
    if kind == CONSTANT:
        return p[1]
    if kind == LINEAR:
        frac = t / p[3]
        if frac > 1.0:
            frac = 1.0
        return p[1] + (p[2] - p[1]) * frac
    if kind == EXPONENTIAL:
        return p[2] + (p[1] - p[2]) * math.pow(p[3], float(t))  # a float exponent: libm pow, as Python
    return np.nan


@njit(cache=True)
def row_max(q: Any, s: int) -> float:
    """``max_a q[s, a]``."""
    best = q[s, 0]
    for j in range(1, q.shape[1]):
        if q[s, j] > best:
            best = q[s, j]
    return best


# The decision pieces below take their uniforms as arguments, so the same arithmetic serves
# the loops that call a Generator (Dyna) and the ones that read blocks of doubles.


@njit(cache=True)
def _argmax_ties(q: Any, s: int) -> tuple[int, float, int]:
    """``(first argmax, max, number of tied maxima)`` of row ``s``."""
    best = q[s, 0]
    first = 0
    n_ties = 1
    for a in range(1, q.shape[1]):
        v = q[s, a]
        if v > best:
            best = v
            first = a
            n_ties = 1
        elif v == best:
            n_ties += 1
    return first, best, n_ties


@njit(cache=True)
def _tied(q: Any, s: int, best: float, n_ties: int, u: float) -> int:
    """The ``floor(u · n_ties)``-th action of row ``s`` whose value is ``best``."""
    pick = int(u * n_ties)
    if pick > n_ties - 1:
        pick = n_ties - 1
    n = q.shape[1]
    for a in range(n):
        if q[s, a] == best:
            if pick == 0:
                return a
            pick -= 1
    return n - 1


@njit(cache=True)
def _explore(u: float, n: int) -> int:
    a = int(u * n)
    return a if a < n else n - 1


@njit(cache=True)
def _boltzmann(q: Any, s: int, temp: float, u: float) -> int:
    """Boltzmann's pick for ``u``: the same arithmetic, in the same order, as exploration.py."""
    n = q.shape[1]
    best = q[s, 0]
    for a in range(1, n):
        if q[s, a] > best:
            best = q[s, a]
    total = 0.0
    for a in range(n):
        total += math.exp((q[s, a] - best) / temp)
    x = u * total
    acc = 0.0
    for a in range(n - 1):
        acc += math.exp((q[s, a] - best) / temp)
        if x < acc:
            return a
    return n - 1


@njit(cache=True)
def _outcome(cum: Any, n: int, u: float) -> int:
    """The first ``k < n`` with ``u < cum[k]`` (the rule of :mod:`fuzzyrl.envs.tabular`)."""
    k = 0
    while k < n - 1 and u >= cum[k]:
        k += 1
    return k


@njit(cache=True)
def _outcome_sa(cum: Any, s: int, a: int, n: int, u: float) -> int:
    """:func:`_outcome` over ``cum[s, a]`` (indexed in place: a view would cost a reference)."""
    k = 0
    while k < n - 1 and u >= cum[s, a, k]:
        k += 1
    return k


@njit(cache=True)
def _greedy(q: Any, s: int, rng: Any) -> int:
    first, best, n_ties = _argmax_ties(q, s)
    return first if n_ties == 1 else _tied(q, s, best, n_ties, rng.random())


@njit(cache=True)
def _select(q: Any, s: int, expl: int, ep: Any, t: int, rng: Any) -> int:
    """The exploration policy's action, drawing from the generator ``rng``."""
    if expl == 1:  # epsilon-greedy
        if rng.random() < _schedule(ep, t):
            return _explore(rng.random(), q.shape[1])
        return _greedy(q, s, rng)
    if expl == 2:
        return _boltzmann(q, s, _schedule(ep, t), rng.random())
    return _greedy(q, s, rng)


@njit(cache=True)
def expected_value(q: Any, s: int, expl: int, ep: Any, t: int) -> float:
    """Σ_a π(a|s) Q(s,a) for the exploration policy (greedy share split over ties)."""
    n = q.shape[1]
    best = q[s, 0]
    for a in range(1, n):
        if q[s, a] > best:
            best = q[s, a]
    if expl == 2:
        temp = _schedule(ep, t)
        total = 0.0
        acc = 0.0
        for a in range(n):
            w = math.exp((q[s, a] - best) / temp)
            total += w
            acc += w * q[s, a]
        return acc / total
    eps = _schedule(ep, t) if expl == 1 else 0.0
    n_ties = 0
    for a in range(n):
        if q[s, a] == best:
            n_ties += 1
    out = 0.0
    for a in range(n):
        p = eps / n
        if q[s, a] == best:
            p += (1.0 - eps) / n_ties
        out += p * q[s, a]
    return out


@njit(cache=True)
def _draw_outcome(cum: Any, s: int, a: int, n: int, rng: Any) -> int:
    return _outcome_sa(cum, s, a, n, rng.random())


@njit(cache=True)
def _draw_start(cum: Any, rng: Any) -> int:
    return _start_outcome(cum, rng.random())


@njit(cache=True)
def _start_outcome(cum: Any, u: float) -> int:
    """:func:`_outcome` over a start distribution, by bisection: start distributions can be
    long (the whole state space), outcome lists are short."""
    n = cum.shape[0]
    k = np.searchsorted(cum, u, side="right")
    return int(k) if k < n - 1 else n - 1


@njit(cache=True, nogil=True)
def run_tabular(
    n_steps: int,
    algorithm: int,
    q: Any,
    visits: Any,
    n_out: Any,
    next_state: Any,
    cum_prob: Any,
    reward: Any,
    terminal: Any,
    init_states: Any,
    init_cum: Any,
    expl: int,
    expl_params: Any,
    alpha_kind: int,
    alpha_params: Any,
    rho_params: Any,
    gamma: float,
    max_episode_steps: int,
    loop: Any,
    fstate: Any,
    env_u: Any,
    agent_u: Any,
    upos: Any,
    out_returns: Any,
    out_lengths: Any,
    max_episodes: int,
) -> int:
    """Run ``n_steps`` steps, or until ``max_episodes`` episodes end (``-1``: no limit), or
    until a block of uniforms runs low; returns how many episodes ended (their returns and
    lengths are written to ``out_returns``/``out_lengths`` from index 0).  ``loop``
    (``ST_*``) and ``fstate`` (``[episode return so far, ρ]``) carry the state between
    calls.  ``rho_params`` is R-learning's ρ step-size schedule (unused by the others).

    The env's and the agent's uniforms are read from ``env_u`` and ``agent_u``, from the
    positions ``upos = [env, agent]`` on (updated on return): the doubles their generators
    would have returned one ``random()`` call at a time (see :class:`UniformBlock`).  A step
    starts only while ``ENV_DRAWS`` and ``AGENT_DRAWS`` uniforms are left."""
    s = loop[ST_STATE]
    pending = loop[ST_PENDING]
    ep_len = loop[ST_EP_LEN]
    t = loop[ST_T]
    n_done = 0
    ret = fstate[0]
    rho = fstate[1]
    pe = upos[0]
    pa = upos[1]
    end_e = env_u.shape[0] - ENV_DRAWS
    end_a = agent_u.shape[0] - AGENT_DRAWS
    n_a = q.shape[1]
    for _ in range(n_steps):
        if n_done == max_episodes or pe > end_e or pa > end_a:
            break
        # The choice of _select, written out here and below: a helper taking the Q-table
        # that the compiler does not inline costs four atomic reference counts per call,
        # more than the rest of a step.  The rare branches (ties, Boltzmann) do call one.
        if pending >= 0:
            a = pending
        elif expl == 2:
            a = _boltzmann(q, s, _schedule(expl_params, t), agent_u[pa])
            pa += 1
        elif expl == 1 and agent_u[pa] < _schedule(expl_params, t):
            a = _explore(agent_u[pa + 1], n_a)
            pa += 2
        else:
            pa += expl  # ε-greedy's exploit draw; none for greedy
            a, best, n_ties = _argmax_ties(q, s)
            if n_ties > 1:
                a = _tied(q, s, best, n_ties, agent_u[pa])
                pa += 1
        k = _outcome_sa(cum_prob, s, a, n_out[s, a], env_u[pe])
        pe += 1
        s2 = next_state[s, a, k]
        r = reward[s, a, k]
        term = terminal[s, a, k]
        ep_len += 1
        trunc = max_episode_steps > 0 and ep_len >= max_episode_steps
        a2 = -1
        if algorithm == SARSA and not term:
            if expl == 2:
                a2 = _boltzmann(q, s2, _schedule(expl_params, t + 1), agent_u[pa])
                pa += 1
            elif expl == 1 and agent_u[pa] < _schedule(expl_params, t + 1):
                a2 = _explore(agent_u[pa + 1], n_a)
                pa += 2
            else:
                pa += expl
                a2, best, n_ties = _argmax_ties(q, s2)
                if n_ties > 1:
                    a2 = _tied(q, s2, best, n_ties, agent_u[pa])
                    pa += 1
        n_sa = visits[s, a] + 1
        visits[s, a] = n_sa
        if alpha_kind == 1:
            alpha = 1.0 / math.pow(n_sa, alpha_params[1])
        else:
            alpha = _schedule(alpha_params, t)
        if algorithm == R_LEARNING:
            greedy = q[s, a] == row_max(q, s)
            m2 = 0.0 if term else row_max(q, s2)
            target = r - rho + m2
            q[s, a] += alpha * (target - q[s, a])
            if greedy:
                rho += _schedule(rho_params, t) * (r + m2 - row_max(q, s) - rho)
        else:
            if term:
                target = r
            elif algorithm == Q_LEARNING:
                target = r + gamma * row_max(q, s2)
            elif algorithm == SARSA:
                target = r + gamma * q[s2, a2]
            else:
                target = r + gamma * expected_value(q, s2, expl, expl_params, t)
            q[s, a] += alpha * (target - q[s, a])
        t += 1
        ret += r
        if term or trunc:
            out_returns[n_done] = ret
            out_lengths[n_done] = ep_len
            n_done += 1
            ret = 0.0
            ep_len = 0
            s = init_states[_start_outcome(init_cum, env_u[pe])]
            pe += 1
            pending = -1
        else:
            s = s2
            pending = a2
    loop[ST_STATE] = s
    loop[ST_PENDING] = pending
    loop[ST_EP_LEN] = ep_len
    loop[ST_T] = t
    loop[ST_N_EP] += n_done
    fstate[0] = ret
    fstate[1] = rho
    upos[0] = pe
    upos[1] = pa
    return n_done


_PASSTHROUGH = (OrderEnforcing, PassiveEnvChecker)


def compiled_world(
    env: Any, own_dynamics: tuple[type, ...] = ()
) -> tuple[TabularEnv, TimeLimit | None] | None:
    """``(unwrapped, time_limit)`` when ``env`` is a built-in tabular world wrapped only by
    wrappers that do not change its data (TimeLimit, OrderEnforcing, PassiveEnvChecker);
    ``None`` otherwise (the generic per-step path is used).  ``own_dynamics`` names
    TabularEnv subclasses with their own ``step``/``reset`` that a caller's kernel emulates
    (the changing mazes of :mod:`fuzzyrl.agents.dyna_fast`)."""
    limit: TimeLimit | None = None
    e = env
    while not isinstance(e, TabularEnv):
        if isinstance(e, TimeLimit) and limit is None:
            limit = e
        elif not isinstance(e, _PASSTHROUGH):
            return None
        inner = getattr(e, "env", None)
        if inner is None:
            return None
        e = inner
    if isinstance(e, own_dynamics):
        return e, limit
    if type(e).step is not TabularEnv.step or type(e).reset is not TabularEnv.reset:
        return None  # a subclass with its own dynamics is not described by its tables alone
    return e, limit
