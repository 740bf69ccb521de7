"""Dyna-Q/Dyna-Q+'s arithmetic (:mod:`fuzzyrl.agents.dyna`), compiled, and the compiled Dyna loop.

The only implementation of a Dyna step: :func:`observe` (the Q-learning update of
:func:`fuzzyrl.agents.compiled.tabular.q_learning_td`, the tabular learners' Q-learning update, then :func:`record`,
the model's entry) and :func:`plan` (the planning updates).  The per-step path calls them
from Python through :func:`update` (any Gymnasium env, ``update()``, callbacks); :func:`run_dyna`
is :func:`fuzzyrl.agents.compiled.tabular.tabular_kernel`'s loop for Dyna on the built-in tabular worlds:
after each real step it records the transition in the table model and makes ``n_planning``
planning updates, and it steps worlds that change
(:class:`~fuzzyrl.envs.tabular.ChangingLayouts`, such as the changing mazes: one table set
per layout, a step clock, the layout switch deferred while the robot stands on a cell the
next layout walls off).  It reuses ``fast``'s action selection and outcome draws, and draws
from the two generators in the order the per-step path does (see :mod:`fuzzyrl.agents.dyna`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit
from numba.core import types
from numba.extending import overload

from fuzzyrl.agents.compiled.tabular import (
    P_GAMMA,
    ST_AT_END,
    ST_EP_LEN,
    ST_N_EP,
    ST_PENDING,
    ST_STATE,
    ST_T,
    _draw_outcome,
    _draw_start,
    _select,
    q_learning_td,
    row_max,
    unpack_parameters,
)
from fuzzyrl.envs.tabular import ChangingLayouts, TabularEnv

# Indices of the model counters vector: pairs in the planning list, real steps recorded.
CT_PAIRS, CT_MODEL_STEPS = 0, 1
# Indices of the world clock vector: the layout in force, the env's total steps.
CL_LAYOUT, CL_TOTAL = 0, 1


@dataclass(frozen=True)
class WorldArrays:
    """A tabular world's tables stacked over its layouts (one layout for a fixed world)."""

    n_out: np.ndarray  # int64[L, S, A]
    next_state: np.ndarray  # int64[L, S, A, K]
    cum_prob: np.ndarray  # float64[L, S, A, K]
    reward: np.ndarray  # float64[L, S, A, K]
    terminal: np.ndarray  # bool[L, S, A, K]
    init_states: np.ndarray  # int64[L, M] (padded with the first start state)
    init_cum: np.ndarray  # float64[L, M] (padded with 1.0, never reached)
    change_steps: np.ndarray  # int64[L - 1]
    walled: np.ndarray  # bool[L, S]


def world_arrays(env: TabularEnv) -> WorldArrays:
    """Stack the tables of ``env``'s layouts (a :class:`ChangingLayouts` world's, or a fixed world's one)."""
    if isinstance(env, ChangingLayouts):
        tables, changes, walled = env.layout_tables, np.asarray(env.change_steps, np.int64), env.walled
    else:
        tables, changes = (env.tables,), np.zeros(0, np.int64)
        walled = np.zeros((1, env.tables.n_states), dtype=np.bool_)
    k_max = max(t.next_state.shape[2] for t in tables)
    m_max = max(len(t.init_states) for t in tables)

    def stack(name: str, fill: Any) -> np.ndarray:
        out = []
        for t in tables:
            a = getattr(t, name)
            pad = [(0, 0)] * (a.ndim - 1) + [(0, (k_max if a.ndim == 3 else m_max) - a.shape[-1])]
            out.append(np.pad(a, pad, constant_values=fill if fill is not None else a.flat[0]))
        return np.ascontiguousarray(np.stack(out))

    return WorldArrays(
        np.ascontiguousarray(np.stack([t.n_out for t in tables])),
        stack("next_state", 0), stack("cum_prob", 1.0), stack("reward", 0.0), stack("terminal", False),
        stack("init_states", None), stack("init_cum", 1.0), changes, np.ascontiguousarray(walled),
    )  # fmt: skip


def _uniform(src: Any, i: int) -> float:
    """The ``i``-th planning uniform of a call: ``src.random()`` from a NumPy generator (the
    agent's own stream), or ``src[i]`` from an array drawn beforehand (a scripted stream)."""
    return float(src.random()) if isinstance(src, np.random.Generator) else float(src[i])


@overload(_uniform, inline="always")
def _uniform_compiled(src: Any, i: Any) -> Any:
    # the implementations' parameters must read as this function's, annotations included
    def from_generator(src: Any, i: Any) -> Any:
        return src.random()

    def from_array(src: Any, i: Any) -> Any:
        return src[i]

    return from_generator if isinstance(src, types.NumPyRandomGeneratorType) else from_array


@njit(cache=True)
def observe(q: Any, visits: Any, model_next: Any, model_reward: Any, model_terminal: Any, last_tried: Any,
            pairs: Any, counters: Any, s: int, a: int, r: float, s2: int, term: bool, p: Any, plan_untried: bool,
            t: int) -> None:  # fmt: skip
    """Direct RL and model learning for the real transition ``(s, a, r, s2, term)`` at step
    ``t``: the Q-learning update of :func:`fuzzyrl.agents.compiled.tabular.q_learning_td` (parameters ``p``,
    ``fast.P_*``), then :func:`record`."""
    q_learning_td(q, visits, s, a, r, s2, term, t, p)
    record(model_next, model_reward, model_terminal, last_tried, pairs, counters, s, a, r, s2, term, plan_untried)


@njit(cache=True)
def record(model_next: Any, model_reward: Any, model_terminal: Any, last_tried: Any, pairs: Any,
           counters: Any, s: int, a: int, r: float, s2: int, term: bool, plan_untried: bool) -> None:  # fmt: skip
    """Put the real transition ``(s, a) → (s2, r, term)`` in the model (see ``dyna.py``)."""
    k = counters[CT_MODEL_STEPS] + 1
    counters[CT_MODEL_STEPS] = k
    n_a = model_next.shape[1]
    if model_next[s, a] < 0:
        n = counters[CT_PAIRS]
        if plan_untried:
            for b in range(n_a):
                pairs[n] = s * n_a + b
                n += 1
                model_next[s, b] = s
                model_reward[s, b] = 0.0
                model_terminal[s, b] = False
        else:
            pairs[n] = s * n_a + a
            n += 1
        counters[CT_PAIRS] = n
    model_next[s, a] = s2
    model_reward[s, a] = r
    model_terminal[s, a] = term
    last_tried[s, a] = k


@njit(cache=True)
def plan(q: Any, visits: Any, model_next: Any, model_reward: Any, model_terminal: Any, last_tried: Any,
         pairs: Any, counters: Any, n_planning: int, kappa: float, p: Any, t: int, src: Any) -> None:  # fmt: skip
    """``n_planning`` Q-learning updates (:func:`fuzzyrl.agents.compiled.tabular.q_learning_td`, at step ``t``) on
    modelled pairs drawn uniformly, one uniform each from ``src`` (a NumPy generator, or an
    array of ``n_planning`` uniforms), with the reward plus the bonus ``kappa * sqrt(tau)``."""
    n_pairs = counters[CT_PAIRS]
    if n_pairs == 0:
        return
    n_a = q.shape[1]
    now = counters[CT_MODEL_STEPS]
    for j in range(n_planning):
        i = int(_uniform(src, j) * n_pairs)
        if i > n_pairs - 1:
            i = n_pairs - 1
        pair = pairs[i]
        s = pair // n_a
        a = pair - s * n_a
        r = model_reward[s, a] + kappa * math.sqrt(float(now - last_tried[s, a]))
        q_learning_td(q, visits, s, a, r, model_next[s, a], model_terminal[s, a], t, p)


@njit(cache=True)
def update(q: Any, visits: Any, model_next: Any, model_reward: Any, model_terminal: Any, last_tried: Any,
           pairs: Any, counters: Any, s: int, a: int, r: float, s2: int, term: bool, p: Any, plan_untried: bool,
           t: int, n_planning: int, kappa: float, src: Any) -> float:  # fmt: skip
    """One real step of the per-step path (``DynaQ.update``, ``learn`` on any env):
    :func:`observe`, then :func:`plan` with ``n_planning`` updates; returns the TD error of
    the real transition (before its update)."""
    td = (r if term else r + p[P_GAMMA] * row_max(q, s2)) - q[s, a]
    observe(q, visits, model_next, model_reward, model_terminal, last_tried, pairs, counters, s, a, r, s2, term, p,
            plan_untried, t)  # fmt: skip
    plan(q, visits, model_next, model_reward, model_terminal, last_tried, pairs, counters, n_planning, kappa, p, t, src)
    return td


#: Indices of the chunk vector of :func:`run_dyna`: real steps done, episodes ended, planning
#: updates still owed to the last real step, and that step's counter.
CH_STEPS, CH_EPISODES, CH_PLAN_LEFT, CH_PLAN_T = 0, 1, 2, 3
#: the most work (real steps plus planning updates) one call of :func:`run_dyna` does before
#: it returns to Python: ~10⁶ updates take tens of milliseconds, so Ctrl-C (SIGINT) and the
#: like are handled within a second even when ``n_planning`` is 10⁹.
WORK_PER_CALL = 1 << 20


@njit(cache=True, nogil=True)
def run_dyna(
    n_steps: int, q: Any, visits: Any,
    model_next: Any, model_reward: Any, model_terminal: Any, last_tried: Any, pairs: Any, counters: Any,
    n_out: Any, next_state: Any, cum_prob: Any, reward: Any, terminal: Any, init_states: Any, init_cum: Any,
    change_steps: Any, walled: Any, clock: Any,
    expl: int, expl_params: Any, params: Any,
    n_planning: int, kappa: float, plan_untried: bool, max_episode_steps: int,
    loop: Any, ep_return: Any, env_rng: Any, agent_rng: Any, out_returns: Any, out_lengths: Any, max_episodes: int,
    chunk: Any, work_limit: int, stop_at: int,
) -> bool:  # fmt: skip
    """Run ``n_steps`` real steps (or until ``max_episodes`` episodes end; ``-1``: no limit),
    at most ``work_limit`` real steps and planning updates per call: call it again with the
    same ``chunk`` (``CH_*``, zeros at the start) until it returns ``True`` (done).  A step's
    planning may be split across calls; the numbers are those of one long call.
    ``loop``/``ep_return`` are the tabular kernel's, ``counters`` the model's (``CT_*``),
    ``clock`` the world's (``CL_*``), ``params`` the learner's packed parameters (``fast.P_*``);
    episodes are written to ``out_*`` from ``chunk[CH_EPISODES]``.

    Per real step: the choice, the outcome, the Q-learning update and the model's record;
    then its ``n_planning`` updates, after the episode's end is handled (the two touch
    different generators and arrays, so the order is the per-step path's in effect)."""
    p = unpack_parameters(params)
    s = loop[ST_STATE]
    ep_len = loop[ST_EP_LEN]
    t = loop[ST_T]
    lay = clock[CL_LAYOUT]
    total = clock[CL_TOTAL]
    n_layouts = n_out.shape[0]
    steps = chunk[CH_STEPS]
    n_done = chunk[CH_EPISODES]
    left = chunk[CH_PLAN_LEFT]
    plan_t = chunk[CH_PLAN_T]
    n_done_before = n_done
    ret = ep_return[0]
    work = 0
    finished = False
    at_end = loop[ST_AT_END] == 1
    while True:
        if left > 0:
            k = min(left, work_limit - work)
            if k > 0:
                plan(q, visits, model_next, model_reward, model_terminal, last_tried, pairs, counters, k, kappa, p,
                     plan_t, agent_rng)  # fmt: skip
                left -= k
                work += k
            if left > 0:
                break
        if at_end:  # the episode ended from step stop_at on: its reset is the caller's
            finished = True
            break
        if steps >= n_steps or n_done == max_episodes:
            finished = True
            break
        if work >= work_limit:
            break
        a = _select(q, s, expl, expl_params, t, agent_rng)
        k = _draw_outcome(cum_prob[lay], s, a, n_out[lay, s, a], env_rng)
        s2 = next_state[lay, s, a, k]
        r = reward[lay, s, a, k]
        term = terminal[lay, s, a, k]
        total += 1
        while lay < n_layouts - 1 and total >= change_steps[lay] and not walled[lay + 1, s2]:
            lay += 1
        ep_len += 1
        trunc = max_episode_steps > 0 and ep_len >= max_episode_steps
        observe(q, visits, model_next, model_reward, model_terminal, last_tried, pairs, counters, s, a, r, s2, term, p,
                plan_untried, t)  # fmt: skip
        left = n_planning
        plan_t = t
        steps += 1
        work += 1
        t += 1
        ret += r
        if term or trunc:
            out_returns[n_done] = ret
            out_lengths[n_done] = ep_len
            n_done += 1
            ret = 0.0
            ep_len = 0
            if stop_at >= 0 and (t >= stop_at or n_done == max_episodes):
                at_end = True
                s = s2
            else:
                s = init_states[lay, _draw_start(init_cum[lay], env_rng)]
        else:
            s = s2
    loop[ST_AT_END] = 1 if at_end else 0
    loop[ST_STATE] = s
    loop[ST_PENDING] = -1
    loop[ST_EP_LEN] = ep_len
    loop[ST_T] = t
    loop[ST_N_EP] += n_done - n_done_before
    ep_return[0] = ret
    clock[CL_LAYOUT] = lay
    clock[CL_TOTAL] = total
    chunk[CH_STEPS] = steps
    chunk[CH_EPISODES] = n_done
    chunk[CH_PLAN_LEFT] = left
    chunk[CH_PLAN_T] = plan_t
    return finished
