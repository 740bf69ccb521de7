"""The compiled TD arithmetic of the tabular learners, and their learner-in-the-loop trainer.

One implementation: :func:`td_learn` (the TD updates of Q-learning, Sarsa, Expected Sarsa and
R-learning, with :func:`~fuzzyrl.agents.step_size._step_size` and the schedules of
:func:`~fuzzyrl.agents.schedules._sched`) and the selection rules of
:mod:`fuzzyrl.agents.exploration`.  Python calls them through :func:`update_step`,
:func:`bootstrap_value`, :func:`apply_target` (``TabularAgent.update``), :func:`choose_step`
and :func:`learn_step` (the step-compiled loop of :mod:`fuzzyrl.training.loops`); the loop of
:func:`tabular_kernel` calls the same pieces while stepping a
:class:`~fuzzyrl.envs.tabular.TransitionTables` world (compiled per algorithm, determinism of
the world and tie-break).  Uniforms come in the documented order from the env's and the
agent's generators (blocks of doubles, :class:`~fuzzyrl.training.streams.UniformBlock`), so a
seed gives the same numbers on every loop.

The loop also emulates Gymnasium's ``TimeLimit`` (``max_episode_steps``): truncation
bootstraps from the next state and resets, as the per-step loops do; it can stop at an
episode's end and leave the reset to the env's wrappers (``stop_at``).
"""

from __future__ import annotations

import functools
import threading
from typing import Any

import numba
import numpy as np
from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker, TimeLimit
from numba import njit

from fuzzyrl.agents.exploration import (  # noqa: F401 - the compiled rules, re-exported for the other loops
    GREEDY,
    UNIFORM,
    _boltzmann,
    _choose_tie,
    _draw_choice,
    _expected,
    _explore,
    _tied,
    choose_in_block,
    row_best,
)
from fuzzyrl.agents.schedules import CONSTANT, EXPONENTIAL, LINEAR, _sched
from fuzzyrl.agents.step_size import _step_size
from fuzzyrl.envs.tabular import TabularEnv
from fuzzyrl.runtime_args import runtime_int

Q_LEARNING, SARSA, EXPECTED_SARSA, R_LEARNING = 0, 1, 2, 3

# Indices of the int64 loop-state vector shared with Python (``ST_AT_END``: the loop stopped
# at an episode's end and left the reset to Python).
ST_STATE, ST_PENDING, ST_EP_LEN, ST_T, ST_N_EP, ST_AT_END = 0, 1, 2, 3, 4, 5

#: The most uniforms one step of a :func:`tabular_kernel` loop takes from the env's stream (the step's
#: outcome and a reset) and from the agent's (Sarsa: a tie-broken ε-greedy choice at the
#: next state after one at an episode's start).
ENV_DRAWS, AGENT_DRAWS = 2, 4
#: Uniforms drawn per block (per stream) by the compiled loops.
BLOCK = 1 << 16
#: Steps' worth of uniforms in the first block of a loop that refills with
#: :meth:`~fuzzyrl.training.streams.UniformBlock.refill` (``learn`` for one episode draws little).
FIRST_STEPS = 256


@njit(cache=True)
def _schedule(p: Any, t: int) -> float:
    """Evaluate the schedule packed as ``p = [kind, a, b, c, _]`` at step ``t``."""
    return _sched(int(p[0]), p[1], p[2], p[3], t)


@njit(cache=True)
def row_max(q: Any, s: int) -> float:
    """``max_a q[s, a]`` (:func:`~fuzzyrl.agents.exploration.row_best`, callable from Python)."""
    return row_best(q, s)


@njit(cache=True)
def _outcome_sa(cum: Any, s: int, a: int, n: int, u: float) -> int:
    """The first ``k < n`` with ``u < cum[s, a, k]`` (the rule of :mod:`fuzzyrl.envs.tabular`;
    indexed in place: a view would cost a reference)."""
    k = 0
    while k < n - 1 and u >= cum[s, a, k]:
        k += 1
    return k


@njit(cache=True)
def _select(q: Any, s: int, expl: int, ep: Any, t: int, rng: Any) -> int:
    """The exploration policy's action (uniform tie-break), drawing from the Generator ``rng``:
    :func:`~fuzzyrl.agents.exploration.choose_in_block` with the schedule ``ep`` at ``t``."""
    return _draw_choice(q, s, expl, _schedule(ep, t) if expl != GREEDY else 0.0, rng, runtime_int(UNIFORM))


@njit(cache=True)
def expected_value(q: Any, s: int, expl: int, ep: Any, t: int) -> float:
    """Σ_a π(a|s) Q(s,a) for the exploration policy (uniform tie-break)."""
    return _expected(q, s, expl, _schedule(ep, t) if expl != GREEDY else 0.0, UNIFORM)


@njit(cache=True)
def _draw_outcome(cum: Any, s: int, a: int, n: int, rng: Any) -> int:
    return _outcome_sa(cum, s, a, n, rng.random())


@njit(cache=True)
def _draw_start(cum: Any, rng: Any) -> int:
    return _start_outcome(cum, rng.random())


@njit(cache=True)
def _start_outcome(cum: Any, u: float) -> int:
    """:func:`_outcome_sa`'s rule over a start distribution, by bisection: start distributions can be
    long (the whole state space), outcome lists are short."""
    n = cum.shape[0]
    k = np.searchsorted(cum, u, side="right")
    return int(k) if k < n - 1 else n - 1


# Packed parameters of the per-step kernels (``P``): the exploration schedule, the step size
# (``P_ALPHA_KIND``: 1 for 1/n^power, else a schedule), R-learning's ρ schedule, γ, ρ, the
# return of the episode in progress (the trainer's) and the tie-break (``exploration.UNIFORM``…).
P_EXPL, P_ALPHA_KIND, P_ALPHA, P_RHO_STEP, P_GAMMA, P_RHO, P_RETURN, P_TIE, P_SIZE = 0, 4, 5, 9, 13, 14, 15, 16, 17


def pack_parameters(expl_params: Any, alpha_kind: int, alpha_params: Any, rho_params: Any, gamma: float,
                    rho: float, tie: int = UNIFORM) -> np.ndarray:  # fmt: skip
    """The ``P`` vector the compiled loops read (schedules as ``[kind, a, b, c]``)."""
    p = np.zeros(P_SIZE)
    p[P_TIE] = tie
    p[P_EXPL:P_EXPL + 4] = expl_params[:4]
    p[P_ALPHA_KIND] = alpha_kind
    p[P_ALPHA:P_ALPHA + 4] = alpha_params[:4]
    p[P_RHO_STEP:P_RHO_STEP + 4] = rho_params[:4]
    p[P_GAMMA] = gamma
    p[P_RHO] = rho
    return p


@njit(cache=True)
def unpack_parameters(p: Any) -> tuple[float, ...]:
    """``p`` as a tuple of floats, read once: the loops keep their parameters in registers
    (read from the array, they would be reloaded after every store to the Q-table, which
    the compiler cannot tell apart from them)."""
    return (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], p[14], p[15],
            p[16])


@njit(cache=True, inline="always")
def _alpha(visits: Any, s: int, a: int, t: int, p: Any) -> float:
    """Count the update of ``(s, a)`` and return its step size (``p``: ``P_*``, unpacked)."""
    n_sa = visits[s, a] + 1
    visits[s, a] = n_sa
    return _step_size(p[P_ALPHA_KIND], p[P_ALPHA], p[P_ALPHA + 1], p[P_ALPHA + 2], p[P_ALPHA + 3], t, n_sa)


@njit(cache=True, inline="always")
def _next_value(alg: int, expl: int, q: Any, s2: int, a2: int, param: float, tie: int) -> float:
    """B(s', a'): ``max_a' Q(s', a')`` (Q-learning, R-learning), ``Q(s', a')`` (Sarsa) or
    ``Σ π(a'|s') Q(s', a')`` (Expected Sarsa, ``param``: ε or T now)."""
    if alg == SARSA:
        return q[s2, a2]
    if alg == EXPECTED_SARSA:
        return _expected(q, s2, expl, param, tie)
    return row_best(q, s2)


@njit(cache=True, inline="always")
def _move_toward(q: Any, visits: Any, s: int, a: int, target: float, t: int, p: Any) -> float:
    """``Q(s,a) ← Q(s,a) + α [target − Q(s,a)]``, the update counted in ``visits`` (``p``:
    ``P_*``, unpacked); returns the TD error."""
    alpha = _alpha(visits, s, a, t, p)
    td = target - q[s, a]
    q[s, a] += alpha * td
    return td


@njit(cache=True, inline="always")
def q_learning_td(q: Any, visits: Any, s: int, a: int, r: float, s2: int, term: bool, t: int, p: Any) -> float:
    """Q-learning's update, ``Q ← Q + α [r + γ·max_a' Q(s', a') − Q]`` (terminal: the target is
    ``r``; :func:`_move_toward`); returns the TD error.  The loops that only do Q-learning
    (Dyna's, the robot's Table 1 episodes) call it in place of :func:`td_learn`."""
    return _move_toward(q, visits, s, a, r if term else r + p[P_GAMMA] * row_best(q, s2), t, p)


@njit(cache=True, inline="always")
def _sarsa_td(q: Any, visits: Any, s: int, a: int, r: float, s2: int, a2: int, term: bool, t: int, p: Any) -> float:
    """Sarsa's update, target ``r + γ·Q(s', a')`` (terminal: ``r``); the TD error."""
    return _move_toward(q, visits, s, a, r if term else r + p[P_GAMMA] * q[s2, a2], t, p)


@njit(cache=True, inline="always")
def _expected_sarsa_td(q: Any, visits: Any, s: int, a: int, r: float, s2: int, term: bool, t: int, p: Any,
                       expl: int, param: float) -> float:  # fmt: skip
    """Expected Sarsa's update, target ``r + γ·Σ_a' π(a'|s') Q(s', a')`` (:func:`_expected`,
    ``param``: ε or T now; terminal: ``r``); the TD error."""
    return _move_toward(q, visits, s, a, r if term else r + p[P_GAMMA] * _expected(q, s2, expl, param, int(p[P_TIE])),
                        t, p)  # fmt: skip


@njit(cache=True, inline="always")
def _r_learning_td(q: Any, visits: Any, s: int, a: int, r: float, s2: int, term: bool, t: int, p: Any,
                   rho: float) -> tuple[float, float]:  # fmt: skip
    """R-learning's pair: ``R ← R + α [r − ρ + max R(s') − R]`` and, after a greedy action,
    ``ρ ← ρ + β [r + max R(s') − max R(s) − ρ]``; returns ``(ρ, TD error)``."""
    alpha = _alpha(visits, s, a, t, p)
    greedy = q[s, a] == row_best(q, s)
    m2 = 0.0 if term else row_best(q, s2)
    td = r - rho + m2 - q[s, a]
    q[s, a] += alpha * td
    if greedy:
        rho_step = _sched(int(p[P_RHO_STEP]), p[P_RHO_STEP + 1], p[P_RHO_STEP + 2], p[P_RHO_STEP + 3], t)
        rho += rho_step * (r + m2 - row_best(q, s) - rho)
    return rho, td


@njit(cache=True, inline="always")
def td_learn(alg: int, expl: int, q: Any, visits: Any, s: int, a: int, r: float, s2: int, a2: int, term: bool,
           t: int, p: Any, rho: float, param: float) -> tuple[float, float]:  # fmt: skip
    """One TD update of ``q[s, a]`` with the parameters ``p`` (``P_*``, unpacked) and the
    exploration schedule's value ``param`` at ``t``:
    ``Q ← Q + α [r + γ·B(s', a') − Q]`` (terminal: ``B = 0``) with Q-learning's, Sarsa's or
    Expected Sarsa's ``B`` (:func:`q_learning_td`, :func:`_sarsa_td`, :func:`_expected_sarsa_td`),
    or R-learning's pair (:func:`_r_learning_td`); returns ``(ρ, TD error)``.  The loop of
    :func:`tabular_kernel` makes the same choice among these pieces itself (see there)."""
    if alg == R_LEARNING:
        return _r_learning_td(q, visits, s, a, r, s2, term, t, p, rho)
    if alg == Q_LEARNING:
        return rho, q_learning_td(q, visits, s, a, r, s2, term, t, p)
    if alg == EXPECTED_SARSA:
        return rho, _expected_sarsa_td(q, visits, s, a, r, s2, term, t, p, expl, param)
    return rho, _sarsa_td(q, visits, s, a, r, s2, a2, term, t, p)


@njit(cache=True, inline="always")
def _param(expl: int, p: Any, t: int) -> float:
    """The exploration schedule's value (ε or T) at step ``t`` (``p`` unpacked); 0 for greedy."""
    if expl == GREEDY:
        return 0.0
    return _sched(int(p[P_EXPL]), p[P_EXPL + 1], p[P_EXPL + 2], p[P_EXPL + 3], t)


class _Cache:
    """Compiled loops keyed by their configuration, built once per process (thread-safe)."""

    def __init__(self, build: Any) -> None:
        self.build = build
        self.items: dict[tuple[Any, ...], Any] = {}
        self.lock = threading.Lock()

    def get(self, *key: Any) -> Any:
        item = self.items.get(key)
        if item is None:
            with self.lock:
                item = self.items.get(key)
                if item is None:
                    item = self.items[key] = self.build(*key)
        return item


def tabular_kernel(algorithm: int, deterministic: bool, exploration: int, tie: int = UNIFORM) -> Any:
    """The compiled learner-in-the-loop trainer for one algorithm (``Q_LEARNING``…) on a
    deterministic world (one outcome per pair, one start state) or not, one exploration
    (``exploration.GREEDY``, ``EPSILON_GREEDY``, ``BOLTZMANN``) and one tie-break
    (``exploration.UNIFORM`` or ``RANDOM_START``, ``p[P_TIE]``).  These are compile-time
    constants of the loop, so the other configurations' branches are not in it: with them
    as arguments the loop ran about 30% slower, and with the exploration as an argument the
    call to the Boltzmann rule (which can raise) stays in every loop and keeps Numba from
    pruning a reference count of the Q-table around each choice (about 15%).  Each is
    compiled once per machine (Numba's disk cache) and loaded once per process.  See
    :func:`_make_kernel` for the arguments."""
    return _KERNELS.get(int(algorithm), bool(deterministic), int(exploration), int(tie))


def _make_kernel(alg: int, det: bool, expl: int, tie: int) -> Any:
    """Build the loop of :func:`tabular_kernel` (closure constants: Numba freezes them and
    caches one entry per configuration)."""
    sarsa = alg == SARSA

    @njit(cache=True, nogil=True)
    def run(
        n_steps: int, q: Any, visits: Any, n_out: Any, next_state: Any, cum_prob: Any, reward: Any,
        terminal: Any, init_states: Any, init_cum: Any, p: Any, max_episode_steps: int, loop: Any,
        env_u: Any, agent_u: Any, upos: Any, out_returns: Any, out_lengths: Any, max_episodes: int, stop_at: int,
    ) -> int:  # fmt: skip
        """Run ``n_steps`` steps, or until
        ``max_episodes`` episodes end (``-1``: no limit), or until a block of uniforms runs
        low; returns how many episodes ended (their returns and lengths are written to
        ``out_returns``/``out_lengths`` from index 0).  ``p`` holds
        the parameters (``P_*``, see :func:`pack_parameters`), ρ included; ``loop`` (``ST_*``)
        and ``p[P_RETURN]`` carry the state between calls.

        The env's and the agent's uniforms are read from ``env_u`` and ``agent_u``, from the
        positions ``upos = [env, agent]`` on (updated on return): the doubles their generators
        would have returned one ``random()`` call at a time (see :class:`UniformBlock`).  A
        step starts only while ``ENV_DRAWS`` and ``AGENT_DRAWS`` uniforms are left; a
        deterministic world's draws are counted, never read.  With ``stop_at ≥ 0`` the loop
        stops at the first episode end from step ``stop_at`` on (or the last of
        ``max_episodes``), before that reset (``loop[ST_AT_END] = 1``): the caller resets
        through the env's wrappers."""
        prm = unpack_parameters(p)
        s = loop[ST_STATE]
        pending = loop[ST_PENDING]
        ep_len = loop[ST_EP_LEN]
        t = loop[ST_T]
        n_done = 0
        ret = p[P_RETURN]
        rho = p[P_RHO]
        pe = upos[0]
        pa = upos[1]
        start = init_states[0]
        done = 0
        stop = False
        while not stop:
            # Steps that fit in what is left of both blocks run without checking them.
            safe = min(n_steps - done, (env_u.shape[0] - pe) // ENV_DRAWS, (agent_u.shape[0] - pa) // AGENT_DRAWS)
            if safe <= 0:
                break
            for _ in range(safe):
                done += 1
                param = _param(expl, prm, t)
                if pending >= 0:
                    a = pending
                else:
                    a, pa = _choose_tie(q, s, expl, param, agent_u, pa, tie)
                if det:
                    k = 0
                else:
                    k = _outcome_sa(cum_prob, s, a, n_out[s, a], env_u[pe])
                pe += 1
                s2 = next_state[s, a, k]
                r = reward[s, a, k]
                term = terminal[s, a, k]
                ep_len += 1
                a2 = -1
                if sarsa and not term:
                    a2, pa = _choose_tie(q, s2, expl, _param(expl, prm, t + 1), agent_u, pa, tie)
                # td_learn's choice, written here: ``alg`` is a constant of this loop, so Numba drops
                # the other algorithms' pieces before inlining (half the compile time of a loop)
                if alg == R_LEARNING:
                    rho = _r_learning_td(q, visits, s, a, r, s2, term, t, prm, rho)[0]
                elif alg == Q_LEARNING:
                    q_learning_td(q, visits, s, a, r, s2, term, t, prm)
                elif alg == EXPECTED_SARSA:
                    _expected_sarsa_td(q, visits, s, a, r, s2, term, t, prm, expl, param)
                else:
                    _sarsa_td(q, visits, s, a, r, s2, a2, term, t, prm)
                t += 1
                ret += r
                if term or (max_episode_steps > 0 and ep_len >= max_episode_steps):
                    out_returns[n_done] = ret
                    out_lengths[n_done] = ep_len
                    n_done += 1
                    ret = 0.0
                    ep_len = 0
                    if stop_at >= 0 and (t >= stop_at or n_done == max_episodes):
                        s = s2
                        pending = -1
                        loop[ST_AT_END] = 1
                        stop = True
                        break
                    s = start if det else init_states[_start_outcome(init_cum, env_u[pe])]
                    pe += 1
                    pending = -1
                    if n_done == max_episodes:
                        stop = True
                        break
                else:
                    s = s2
                    pending = a2
        loop[ST_STATE] = s
        loop[ST_PENDING] = pending
        loop[ST_EP_LEN] = ep_len
        loop[ST_T] = t
        loop[ST_N_EP] += n_done
        p[P_RETURN] = ret
        p[P_RHO] = rho
        upos[0] = pe
        upos[1] = pa
        return n_done

    return run


_KERNELS = _Cache(_make_kernel)


@njit(cache=True, nogil=True)
def choose_step(q: Any, p: Any, u: Any, upos: Any, expl: int, s: int, t: int) -> int:
    """The agent's choice at ``s`` on the per-step path (see :func:`learn_step`)."""
    prm = unpack_parameters(p)
    a, upos[0] = _choose_tie(q, s, expl, _param(expl, prm, t), u, upos[0], int(prm[P_TIE]))
    return a


@njit(cache=True)
def draw_choice(q: Any, p: Any, expl: int, s: int, t: int, rng: Any) -> int:
    """The exploration policy's choice at ``s`` and step ``t`` (``p`` packed; ``expl``
    :data:`~fuzzyrl.agents.exploration.GREEDY` for the greedy one), drawing from the
    Generator ``rng`` only the uniforms the rule reads: the numbers of
    :func:`~fuzzyrl.agents.exploration.select_from`, for compiled loops over a Python-built world."""
    prm = unpack_parameters(p)
    return _draw_choice(q, s, expl, _param(expl, prm, t), rng, int(prm[P_TIE]))


@njit(cache=True, nogil=True)
def learn_step(q: Any, visits: Any, p: Any, u: Any, upos: Any, alg: int, expl: int, s: int, a: int, r: float,
               s2: int, term: bool, end: bool, t: int, next_action: bool) -> int:  # fmt: skip
    """The agent's half of a step on the per-step path, for any env: the TD update of
    ``(s, a, r, s2)`` at step ``t`` (Sarsa's next action chosen first), then the action at
    ``s2`` — Sarsa's, or, when ``next_action``, the one the next step would choose — or -1
    (the episode ended, ``end``, or ``next_action`` is false).  The agent's uniforms are read
    from ``u`` at ``upos[0]`` (at most ``AGENT_DRAWS`` per step), ρ from ``p[P_RHO]``, as in
    :func:`tabular_kernel`'s loop, whose pieces this calls (same numbers).  The
    configuration is an argument here: a branch costs nothing beside a call from Python."""
    prm = unpack_parameters(p)
    tie = int(prm[P_TIE])
    pa = upos[0]
    a2 = -1
    sarsa = alg == SARSA
    if sarsa and not term:
        a2, pa = _choose_tie(q, s2, expl, _param(expl, prm, t + 1), u, pa, tie)
    p[P_RHO] = td_learn(alg, expl, q, visits, s, a, r, s2, a2, term, t, prm, prm[P_RHO], _param(expl, prm, t))[0]
    if not (end or sarsa) and next_action:
        a2, pa = _choose_tie(q, s2, expl, _param(expl, prm, t + 1), u, pa, tie)
    upos[0] = pa
    return -1 if end else a2


@njit(cache=True)
def update_step(q: Any, visits: Any, p: Any, alg: int, expl: int, s: int, a: int, r: float, s2: int, a2: int,
                term: bool, t: int) -> float:  # fmt: skip
    """One TD update called from Python (``TabularAgent.update``): :func:`td_learn` with ρ
    read from and written to ``p[P_RHO]``; returns the TD error.  Draws nothing."""
    prm = unpack_parameters(p)
    p[P_RHO], td = td_learn(alg, expl, q, visits, s, a, r, s2, a2, term, t, prm, prm[P_RHO], _param(expl, prm, t))
    return td


@njit(cache=True)
def bootstrap_value(q: Any, p: Any, alg: int, expl: int, s2: int, a2: int, t: int) -> float:
    """B(s', a') of :func:`_next_value` at step ``t`` (``TabularAgent._bootstrap``)."""
    prm = unpack_parameters(p)
    return _next_value(alg, expl, q, s2, a2, _param(expl, prm, t), int(prm[P_TIE]))


@njit(cache=True)
def apply_target(q: Any, visits: Any, p: Any, s: int, a: int, target: float, t: int) -> float:
    """``Q(s,a) ← Q(s,a) + α [target − Q(s,a)]`` (α counted as in :func:`td_learn`); the TD
    error.  For a learner whose target is computed in Python (its own ``_bootstrap``)."""
    return _move_toward(q, visits, s, a, target, t, unpack_parameters(p))


#: The schedule codes the compiled loops evaluate.
SCHEDULE_KINDS = (float(CONSTANT), float(LINEAR), float(EXPONENTIAL))


def step_entry_points(q: Any, visits: Any, p: Any, u: Any, upos: Any) -> tuple[Any, Any]:
    """:func:`choose_step` and :func:`learn_step` compiled for these arrays' types, called
    without the dispatcher's matching of argument types (most of a call's cost here): the
    caller passes arrays of the same types, and Python ints, floats and bools, every time.
    Looked up once per combination of types (``compile`` takes the compiler's lock and
    normalises the signature: milliseconds, paid by every ``learn`` call before)."""
    return _entry_points(*(numba.typeof(x) for x in (q, visits, p, u, upos)))


@functools.cache
def _entry_points(q_t: Any, v_t: Any, p_t: Any, u_t: Any, pos_t: Any) -> tuple[Any, Any]:
    i64, f64, b1 = numba.int64, numba.float64, numba.boolean
    return (choose_step.compile((q_t, p_t, u_t, pos_t, i64, i64, i64)),
            learn_step.compile((q_t, v_t, p_t, u_t, pos_t, i64, i64, i64, i64, f64, i64, b1, b1, i64, b1)))


_PASSTHROUGH = (OrderEnforcing, PassiveEnvChecker)


def compiled_world(
    env: Any, own_dynamics: tuple[type, ...] = ()
) -> tuple[TabularEnv, TimeLimit | None] | None:
    """``(unwrapped, time_limit)`` when ``env`` is a built-in tabular world wrapped only by
    wrappers that do not change its data (TimeLimit, OrderEnforcing, PassiveEnvChecker);
    ``None`` otherwise (the generic per-step path is used).  ``own_dynamics`` names
    TabularEnv subclasses with their own ``step``/``reset`` that a caller's kernel emulates
    (the changing mazes of :mod:`fuzzyrl.agents.compiled.dyna`)."""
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
