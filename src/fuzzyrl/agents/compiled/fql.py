"""Fuzzy Q-learning compiled on the robot worlds: rule firing, action choice, the TD update
and the robot's step in one Numba kernel (:func:`fql_run`).

:class:`~fuzzyrl.agents.fuzzy_q_learning.FuzzyQLearning` hands ``learn()`` to
:func:`fast_chunk` when its env is a robot world (``RobotGoalSeeking``,
``RobotWallFollowing``, ``RobotObstacleAvoidance``, alone or behind ``TimeLimit``,
Gymnasium's order and passive checkers and :class:`~fuzzyrl.envs.robot.GoalSeekingBlend`, or
an env that forwards its steps unchanged to one — see :class:`RobotWorld`).  The kernel runs
the per-step path's arithmetic in the same order (the reductions are the sequential
:func:`weighted_sum` and :func:`total` the per-step path calls too; the robot's step is
:mod:`fuzzyrl.envs.robot.compiled`, which the Python env calls) and reads the agent's
uniforms from a block of its generator (:class:`~fuzzyrl.training.streams.UniformBlock`: the
same doubles, in the same order, as the per-step ``rng.random()`` calls), so for the same
seed both paths give the same episode returns and q-values bit for bit (tested).  Resets
(the env's start draws) stay in Python: the kernel returns at every episode's end.

:class:`GreedyController` is the learned controller as a policy ``obs -> action``;
:func:`greedy_rollout` runs it for an episode in the same kernel (no learning, no draws).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker, TimeLimit
from numba import njit

from fuzzyrl.agents.compiled.tabular import FIRST_STEPS, SCHEDULE_KINDS, _sched
from fuzzyrl.agents.exploration import BOLTZMANN, EPSILON_GREEDY
from fuzzyrl.envs.robot import compiled as rk
from fuzzyrl.envs.robot.base import RobotEnv
from fuzzyrl.envs.robot.goal_seeking import RobotGoalSeeking
from fuzzyrl.envs.robot.obstacle_avoidance import GoalSeekingBlend, RobotObstacleAvoidance
from fuzzyrl.envs.robot.wall_following import RobotWallFollowing
from fuzzyrl.errors import ConfigError, NonFiniteError
from fuzzyrl.fuzzy import compile_system
from fuzzyrl.fuzzy.compiled.interpreter import (
    H_CLIP,
    H_KIND,
    H_NOUT,
    H_NRULES,
    H_NTIN,
    H_STACK,
    fire_strengths,
    run_range,
)
from fuzzyrl.runtime_args import runtime_int
from fuzzyrl.training.callbacks import BaseCallback, CallbackList
from fuzzyrl.training.streams import UniformBlock

__all__ = ["GreedyController", "RobotWorld", "action", "choose", "fast_chunk", "fql_run", "greedy_rollout", "strengths",
           "td_update", "total", "weighted_sum", "weights"]

KINDS: dict[type, int] = {RobotGoalSeeking: rk.GOAL, RobotWallFollowing: rk.WALL, RobotObstacleAvoidance: rk.OBSTACLE}
#: uniforms per block (the kernel returns to have it refilled when a step might need more)
BLOCK = 1 << 15
# kernel statuses
DONE, EPISODE_END, NEED_DRAWS, NON_FINITE = 0, 1, 2, 3
# blend vector: on, near, far, the goal share f, contact events with f = 1, credit (1: weight updates by 1 − f)
BL_ON, BL_NEAR, BL_FAR, BL_SHARE, BL_BLIND, BL_CREDIT, BL_SIZE = 0, 1, 2, 3, 4, 5, 6
#: the info key of GoalSeekingBlend's learned share, the one credit the kernel computes
LEARNED_SHARE = "learned_share"


# ---------------------------------------------------------------------- the shared reductions
@njit(cache=True, nogil=True)
def weighted_sum(w: np.ndarray, x: np.ndarray) -> float:  # pragma: no cover - compiled
    """``Σ_i w_i x_i``, summed in index order (the per-step path and the kernel both use it)."""
    s = 0.0
    for i in range(w.shape[0]):
        s += w[i] * x[i]
    return s


@njit(cache=True, nogil=True)
def total(w: np.ndarray) -> float:  # pragma: no cover - compiled
    """``Σ_i w_i`` in index order."""
    s = 0.0
    for i in range(w.shape[0]):
        s += w[i]
    return s


# ---------------------------------------------------------------------- kernel pieces
@njit(cache=True, nogil=True, inline="always")
def strengths(obs: Any, inputs: Any, lo: Any, hi: Any, I: Any, F: Any, x: Any, mu: Any,  # noqa: E741, N803
               stack: Any, raw: Any) -> None:  # pragma: no cover - compiled
    """The raw firing strengths of every rule at the observation ``obs`` (its entries
    ``inputs``, clipped to the inputs' ranges) into ``raw``: the fuzzy engine's kernel."""
    for i in range(inputs.shape[0]):
        x[i] = min(max(obs[inputs[i]], lo[i]), hi[i])
    fire_strengths(x, I, F, mu, stack, raw)


@njit(cache=True, nogil=True, inline="always")
def weights(raw: Any, conc: Any, w: Any) -> None:  # pragma: no cover - compiled
    """Per output, the strengths of the rules concluding it, normalized (eq. 10's w_i)."""
    for o in range(conc.shape[0]):
        for i in range(raw.shape[0]):
            w[o, i] = raw[i] * conc[o, i]
        tot = total(w[o])
        if tot > 0.0:
            for i in range(raw.shape[0]):
                w[o, i] = w[o, i] / tot


@njit(cache=True, nogil=True, inline="always")
def _best(Q: Any, o: int, i: int, n: int) -> int:  # noqa: N803  # pragma: no cover - compiled
    b = 0
    for j in range(1, n):
        if Q[o, i, j] > Q[o, i, b]:
            b = j
    return b


@njit(cache=True, nogil=True, inline="always")
def _select(Q: Any, o: int, i: int, n: int, expl: int, param: float, u: Any,  # noqa: N803
            pos: int) -> tuple[int, int]:  # pragma: no cover - compiled
    """``Exploration.select`` on row ``Q[o, i, :n]`` with the uniforms at ``u[pos:]``."""
    if expl == BOLTZMANN:
        best = Q[o, i, 0]
        for j in range(1, n):
            if Q[o, i, j] > best:
                best = Q[o, i, j]
        tot = 0.0
        for j in range(n):
            tot += math.exp((Q[o, i, j] - best) / param)
        x = u[pos] * tot
        acc = 0.0
        for j in range(n - 1):
            acc += math.exp((Q[o, i, j] - best) / param)
            if x < acc:
                return j, pos + 1
        return n - 1, pos + 1
    if expl == EPSILON_GREEDY:
        pos += 1
        if u[pos - 1] < param:
            a = int(u[pos] * n)
            return (a if a < n else n - 1), pos + 1
    best = Q[o, i, 0]
    first = 0
    ties = 1
    for j in range(1, n):
        v = Q[o, i, j]
        if v > best:
            best, first, ties = v, j, 1
        elif v == best:
            ties += 1
    if ties == 1:
        return first, pos
    pick = min(int(u[pos] * ties), ties - 1)
    for j in range(n):
        if Q[o, i, j] == best:
            if pick == 0:
                return j, pos + 1
            pick -= 1
    return n - 1, pos + 1


@njit(cache=True, nogil=True, inline="always")
def choose(w: Any, Q: Any, ncand: Any, learning: bool, expl: Any, t: int, u: Any, pos: int,  # noqa: N803
           c: Any) -> int:  # pragma: no cover - compiled
    """Each rule's candidate per output into ``c`` (Table II step 4): 0 where the output has one
    candidate or the rule does not fire (``w[o, i] = 0``), else ``Exploration.select`` at step
    ``t`` on the rule's q row with the uniforms at ``u[pos:]`` (``learning``) or the best
    (lowest index among ties); returns the position after the uniforms used."""
    param = _sched(int(expl[0]), expl[1], expl[2], expl[3], t)
    for o in range(w.shape[0]):
        n = ncand[o]
        for i in range(w.shape[1]):
            if n == 1 or not w[o, i] > 0.0:
                c[o, i] = 0
            elif learning:
                j, pos = _select(Q, o, i, n, int(expl[5]), param, u, pos)
                c[o, i] = j
            else:
                c[o, i] = _best(Q, o, i, n)
    return pos


@njit(cache=True, nogil=True, inline="always")
def action(w: Any, A: Any, c: Any, defaults: Any, act: Any) -> None:  # noqa: N803  # pragma: no cover - compiled
    """Eq. 10 per output into ``act``: ``Σ_i w_i a[i, c_i]`` in index order, the output's
    default when no rule concluding it fires."""
    for o in range(w.shape[0]):
        fired = False
        s = 0.0
        for i in range(w.shape[1]):
            fired = fired or w[o, i] != 0.0
            s += w[o, i] * A[o, i, c[o, i]]
        act[o] = s if fired else defaults[o]


@njit(cache=True, nogil=True, inline="always")
def td_update(Q: Any, ncand: Any, w: Any, c: Any, w_next: Any, terminal: bool, r: float, gamma: float,  # noqa: N803
              alpha: float, credit: float, tds: Any) -> int:  # pragma: no cover - compiled
    """Table II steps 9-11 per output, in order: ``V(s') = Σ_i w'_i max_j q[i, j]`` (0 when
    ``terminal``), ``δ = r + γ V(s') − Σ_i w_i q[i, c_i]`` into ``tds``, ``q[i, c_i] += α δ κ w_i``.
    Returns the first output whose ``δ`` is not finite (its q and the later outputs' left
    unchanged), or −1."""
    for o in range(w.shape[0]):
        n = ncand[o]
        v_next = 0.0
        if not terminal:
            for i in range(w.shape[1]):
                best = Q[o, i, 0]
                for j in range(1, n):
                    if Q[o, i, j] > best:
                        best = Q[o, i, j]
                v_next += w_next[o, i] * best
        q_sa = 0.0
        for i in range(w.shape[1]):
            q_sa += w[o, i] * Q[o, i, c[o, i]]
        td = r + gamma * v_next - q_sa
        tds[o] = td
        if not math.isfinite(td):
            return o
        step = alpha * td * credit
        for i in range(w.shape[1]):
            Q[o, i, c[o, i]] = Q[o, i, c[o, i]] + step * w[o, i]
    return -1


@njit(cache=True, nogil=True)
def fql_run(n_steps: int, learning: bool, I: Any, F: Any, lo: Any, hi: Any, inputs: Any,  # noqa: E741, N803
            conc: Any, A: Any, Q: Any, ncand: Any, defaults: Any, expl: Any, alpha: Any, gamma: float,  # noqa: N803
            u: Any, upos: Any, draws: int, task: Any, st: Any, pose: Any, path: Any, seg: Any, circ: Any,
            offsets: Any, blend: Any, gI: Any, gF: Any, obs: Any, loop: Any, ret: Any,  # noqa: N803
            trace: Any, resets: bool, env_u: Any, env_upos: Any, ep_rets: Any, ep_lens: Any,
            max_eps: int) -> int:  # pragma: no cover - compiled
    """Up to ``n_steps`` steps of fuzzy Q-learning (``learning``) or of the greedy controller
    from the observation ``obs``; returns ``EPISODE_END`` when an episode ended (terminated or
    truncated: its last observation is in ``obs``), ``NEED_DRAWS`` when fewer than ``draws``
    uniforms are left in ``u`` (a step may take that many), ``NON_FINITE`` when a TD error is
    not finite (:func:`td_update`), else ``DONE``.

    ``loop`` (int64): ``[t, episode length, TimeLimit's elapsed steps, its limit (-1: none),
    steps done]``; ``ret[0]`` the episode's return; ``trace`` (rows ≥ steps, or empty) gets the
    distances after each step.

    With ``resets`` (a scenario of one start box, no callback) an episode's end is recorded in
    ``ep_rets``/``ep_lens`` (``loop[5]`` of them) and the env reset here from its uniforms
    ``env_u`` at ``env_upos[0]`` (:func:`~fuzzyrl.envs.robot.compiled.reset_one_box`), until
    ``max_eps`` episodes (−1: no limit) or the buffers are full, or the uniforms run short:
    then ``EPISODE_END`` hands the last reset to Python."""
    m = raw_len = conc.shape[1]
    n_out = conc.shape[0]
    kind = int(task[rk.TK_KIND])
    x = np.empty(inputs.shape[0])
    mu = np.empty(max(I[H_NTIN], 1))
    stack = np.empty(max(I[H_STACK], 1))
    raw = np.empty(raw_len)
    w = np.empty((n_out, m))
    w2 = np.empty((n_out, m))
    c = np.zeros((n_out, m), dtype=np.int64)
    act = np.empty(max(n_out, 2))
    tds = np.empty(n_out)
    scratch = np.empty(2 * offsets.shape[0] + 3)
    gx = np.empty((1, 2))
    gw = np.empty((1, max(gI[H_NRULES], 1)))
    gy = np.empty((1, max(gI[H_NOUT], 1)))
    pos = upos[0]
    strengths(obs, inputs, lo, hi, I, F, x, mu, stack, raw)
    status = DONE
    k = 0
    while k < n_steps:
        if learning and pos + draws > u.shape[0]:
            status = NEED_DRAWS
            break
        t = loop[0]
        # the agent: weights, choices, action (eqs. 10)
        weights(raw, conc, w)
        pos = choose(w, Q, ncand, learning, expl, t, u, pos, c)
        action(w, A, c, defaults, act)
        steer = act[0]
        speed = task[rk.TK_MAX_SPEED] if kind == rk.GOAL else act[1]
        if blend[BL_ON] != 0.0:  # GoalSeekingBlend.action
            gx[0, 0] = st[rk.ST_EPOS]
            gx[0, 1] = st[rk.ST_EANG]
            run_range(gx, gI, gF, gw, gy, runtime_int(0), runtime_int(1))
            goal = gy[0, 0]
            span = blend[BL_FAR] - blend[BL_NEAR]
            mu0 = min(max((st[rk.ST_D0] - blend[BL_NEAR]) / span, 0.0), 1.0)
            side_d = st[rk.ST_D0 + 2] if goal > 0.0 else st[rk.ST_D0 + 1]
            side = min(max((side_d - blend[BL_NEAR]) / span, 0.0), 1.0)
            wt = min(abs(goal) / task[rk.TK_MAX_STEER], 1.0)
            f = mu0 * (1.0 - wt + wt * side)
            blend[BL_SHARE] = f
            steer, speed = f * goal + (1.0 - f) * steer, f * task[rk.TK_MAX_SPEED] + (1.0 - f) * speed
        events = st[rk.ST_COLLISIONS]
        r, term = rk.robot_step(task, st, pose, path, steer, speed, seg, circ, offsets, scratch, obs)
        if blend[BL_ON] != 0.0 and st[rk.ST_COLLISIONS] > events and blend[BL_SHARE] >= 1.0:
            blend[BL_BLIND] += 1.0
        credit = 1.0 - blend[BL_SHARE] if blend[BL_ON] != 0.0 and blend[BL_CREDIT] != 0.0 else 1.0
        trunc = False
        if loop[3] >= 0:
            loop[2] += 1
            trunc = loop[2] >= loop[3]
        if trace.shape[0] > k:
            for j in range(3):
                trace[k, j] = st[rk.ST_D0 + j]
        strengths(obs, inputs, lo, hi, I, F, x, mu, stack, raw)
        if learning:  # Table II steps 9-11
            weights(raw, conc, w2)
            if td_update(Q, ncand, w, c, w2, term, r, gamma, _sched(int(alpha[0]), alpha[1], alpha[2], alpha[3], t),
                         credit, tds) >= 0:
                status = NON_FINITE  # as the per-step path: refused at this step, before it counts
                break
            loop[0] = t + 1
        ret[0] += r
        loop[1] += 1
        k += 1
        if term or trunc:
            status = EPISODE_END
            if not resets:
                break
            ne = loop[5]
            ep_rets[ne] = ret[0]
            ep_lens[ne] = loop[1]
            loop[5] = ne + 1
            if ne + 1 == max_eps or ne + 1 == ep_rets.shape[0]:
                break
            epos = rk.reset_one_box(task, st, pose, path, seg, circ, offsets, scratch, env_u, env_upos[0], obs)
            if epos < 0:
                break
            env_upos[0] = epos
            status = DONE
            loop[1] = 0
            loop[2] = 0
            ret[0] = 0.0
            strengths(obs, inputs, lo, hi, I, F, x, mu, stack, raw)
    upos[0] = pos
    loop[4] = k
    return status


# ---------------------------------------------------------------------- the world
class RobotWorld:
    """What the kernel needs to step a robot env through its wrappers.

    Accepted: the robot envs of :data:`KINDS` (exactly those classes, no render mode), wrapped
    by at most one ``TimeLimit``, one ``GoalSeekingBlend`` (its goal system clipping its inputs,
    Sugeno or center average) and Gymnasium's ``OrderEnforcing`` / ``PassiveEnvChecker``; the
    innermost env may instead be any env with a ``robot_env`` attribute naming the robot env
    its ``step`` forwards to unchanged (it may change at every reset, like the reproduction's
    cycle of wall shapes)."""

    def __init__(self, env: Any) -> None:
        self.limit: TimeLimit | None = None
        self.blend_wrapper: GoalSeekingBlend | None = None
        self.reason: str | None = None
        self._constants: dict[int, tuple[np.ndarray, ...]] = {}
        e = env
        while hasattr(e, "env") and not isinstance(e, RobotEnv):
            if isinstance(e, TimeLimit) and self.limit is None:
                self.limit = e
            elif type(e) is GoalSeekingBlend and self.blend_wrapper is None:
                self.blend_wrapper = e
            elif not isinstance(e, OrderEnforcing | PassiveEnvChecker):
                self.reason = f"the wrapper {type(e).__name__} is not one the compiled loop emulates"
                return
            e = e.env
        self.core = e
        if self.blend_wrapper is not None:
            comp = compile_system(self.blend_wrapper.goal_system)
            if comp.ints[H_KIND] != 1 or comp.ints[H_CLIP] != 1:
                self.reason = "GoalSeekingBlend's goal system is not a clipping Sugeno/center-average system"
                return
            self.goal_ints, self.goal_floats = comp.ints, comp.floats
            self.goal_output = comp.output_names.index(self.blend_wrapper.output)
            if self.goal_output != 0:
                self.reason = "GoalSeekingBlend's goal output is not the system's first"
                return
        self._blend_arrays()
        self.reason = self.robot_refusal(self.robot())

    def robot(self) -> Any:
        """The robot env stepped now."""
        return self.core if isinstance(self.core, RobotEnv) else getattr(self.core, "robot_env", None)

    def robot_refusal(self, robot: Any) -> str | None:
        if type(robot) not in KINDS:
            return (f"the env {type(self.core).__name__} is not one of the robot worlds {[k.__name__ for k in KINDS]} "
                    "(nor forwards to one through a robot_env attribute)")
        if robot.render_mode is not None:
            return f"render_mode={robot.render_mode!r} draws every step (the per-step path does)"
        if self.blend_wrapper is not None and type(robot) is not RobotObstacleAvoidance:
            return "GoalSeekingBlend is emulated on RobotObstacleAvoidance only"
        return None

    def constants(self, robot: Any) -> tuple[np.ndarray, ...]:
        """``(task vector, pose, path, segments, circles, ray offsets)`` of ``robot`` (cached)."""
        key = id(robot)
        if key not in self._constants:
            self._constants[key] = (rk.task_vector(robot, KINDS[type(robot)]), *rk.episode_arrays(robot))
        return self._constants[key]

    def _blend_arrays(self) -> None:
        self.blend = np.zeros(BL_SIZE)
        self.goal_arrays: tuple[np.ndarray, np.ndarray] = (np.zeros(16, dtype=np.int64), np.zeros(1))
        b = self.blend_wrapper
        if b is not None:
            self.blend[BL_ON], self.blend[BL_NEAR], self.blend[BL_FAR] = 1.0, b.near, b.far
            self.goal_arrays = (self.goal_ints, self.goal_floats)


def _episode_watcher(cb: BaseCallback | None) -> bool:
    """Whether ``cb`` only watches episodes (``on_step`` and ``_on_step`` not overridden)."""
    if cb is None:
        return True
    if isinstance(cb, CallbackList):
        return all(_episode_watcher(c) for c in cb.callbacks)
    kind = type(cb)
    return kind.on_step is BaseCallback.on_step and kind._on_step is BaseCallback._on_step


_AGENT_METHODS = ("strengths", "_weights", "_choose", "_act_raw", "_update_raw", "_credit_of")


def refusal(agent: Any, cb: BaseCallback | None, base: type) -> str | None:
    """Why :func:`fast_chunk` cannot run ``agent`` (``base``: the class whose arithmetic the
    kernel is), or None."""
    if any(getattr(type(agent), n) is not getattr(base, n) for n in _AGENT_METHODS):
        return f"{type(agent).__name__} overrides the per-step arithmetic"
    if not isinstance(agent.rng, np.random.Generator):
        return "the agent's random stream is scripted (verification mode runs per step)"
    if not agent.exploration.compiled:
        return f"the exploration {agent.exploration.to_dict()} runs per step only"
    kinds = [agent.exploration.params()[0], float(agent.alpha.code)]
    if not all(k in SCHEDULE_KINDS for k in kinds):
        return "a schedule the compiled loop does not evaluate"
    if agent.credit not in (None, LEARNED_SHARE):
        return f"credit={agent.credit!r}: the compiled loop computes only {LEARNED_SHARE!r} (GoalSeekingBlend's)"
    if not _episode_watcher(cb):
        return "a callback that watches every step runs on the per-step path (one that only overrides " \
               "on_episode_end runs compiled)"
    world = RobotWorld(agent.env)
    return world.reason


class _Packed:
    """The agent's arrays in the kernel's layout: its q and candidate tables themselves (the
    agent's ``q[o]`` and ``a[o]`` are views of them), the schedules packed."""

    def __init__(self, agent: Any) -> None:
        fis = agent.fis
        self.I, self.F, self.lo, self.hi = fis.ints, fis.floats, np.asarray(fis.lo, float), np.asarray(fis.hi, float)
        self.inputs = np.ascontiguousarray(agent.inputs, dtype=np.int64)
        self.conc = agent.concludes.astype(np.float64)
        self.ncand, self.A, self.Q = agent.tables.ncand, agent.tables.A, agent.tables.Q
        self.defaults = np.array([0.0 if v.default is None else float(v.default) for v in agent.system.outputs])
        ex = agent.exploration
        self.expl = np.zeros(6)
        self.expl[:5] = ex.params()
        self.expl[5] = ex.code
        self.alpha = np.zeros(5)
        self.alpha[0] = agent.alpha.code
        self.alpha[1:] = agent.alpha.params()
        self.gamma = float(agent.gamma)
        self.credit = float(agent.credit == LEARNED_SHARE)
        self.draws = 2 * self.conc.shape[1] * int(np.sum(self.ncand > 1))

    def store(self, agent: Any) -> None:
        """Nothing to copy back: the kernel wrote the agent's own q table."""


class Tables:
    """Per output ``o``, the candidates ``A[o, :, :N_o]`` and their qualities ``Q[o, :, :N_o]``
    in one padded array each (the kernels' layout); ``a[o]`` and ``q[o]`` are views."""

    def __init__(self, a: list[np.ndarray], q: list[np.ndarray]) -> None:
        self.ncand = np.array([x.shape[1] for x in a], dtype=np.int64)
        shape = (len(a), a[0].shape[0], int(self.ncand.max()))
        self.A, self.Q = np.zeros(shape), np.zeros(shape)
        for o, n in enumerate(self.ncand):
            self.A[o, :, :n] = a[o]
            self.Q[o, :, :n] = q[o]
        self.a = [self.A[o, :, :n] for o, n in enumerate(self.ncand)]
        self.q = [self.Q[o, :, :n] for o, n in enumerate(self.ncand)]


def _run(pk: _Packed, world: RobotWorld, robot: Any, n: int, learning: bool, obs: np.ndarray, loop: np.ndarray,
         ret: np.ndarray, u: np.ndarray, upos: np.ndarray, trace: np.ndarray, resets: _Resets | None = None) -> int:
    """One kernel call on ``robot``'s current episode; its state is read before and written back after."""
    task, pose, path, seg, circ, offsets = world.constants(robot)
    st = rk.read_state(robot)
    blend = world.blend
    blend[BL_CREDIT] = pk.credit
    g_i, g_f = world.goal_arrays
    limit = world.limit
    loop[2] = 0 if limit is None else limit._elapsed_steps
    loop[3] = -1 if limit is None else limit._max_episode_steps
    if world.blend_wrapper is not None:
        blend[BL_SHARE] = world.blend_wrapper.last_share
        blend[BL_BLIND] = world.blend_wrapper.full_control_collisions
    rs = resets if resets is not None else _NO_RESETS
    try:
        status = fql_run(n, learning, pk.I, pk.F, pk.lo, pk.hi, pk.inputs, pk.conc, pk.A, pk.Q, pk.ncand,
                         pk.defaults, pk.expl, pk.alpha, pk.gamma, u, upos, pk.draws, task, st, pose, path,
                         seg, circ, offsets, blend, g_i, g_f, obs, loop, ret, trace, rs.on, rs.u, rs.upos,
                         rs.rets, rs.lens, rs.max_eps)
    finally:
        rk.write_state(robot, st)
        if limit is not None:
            limit._elapsed_steps = int(loop[2])  # type: ignore[assignment]
        if world.blend_wrapper is not None:
            world.blend_wrapper.last_share = float(blend[BL_SHARE])
            world.blend_wrapper.full_control_collisions = int(blend[BL_BLIND])
    return int(status)


class _Resets:
    """The kernel's resets: the env's uniforms and the episodes ended inside the kernel."""

    def __init__(self, robot: Any | None, on: bool, size: int = 4096) -> None:
        self.on = on
        self.block = UniformBlock(robot.np_random, 3 * rk.RESET_ATTEMPTS * 8) if on and robot is not None else None
        self.u = np.zeros(1) if self.block is None else self.block.buf
        self.upos = np.zeros(1, dtype=np.int64)
        self.rets = np.zeros(size)
        self.lens = np.zeros(size, dtype=np.int64)
        self.max_eps = -1

    def draw(self) -> None:
        """Uniforms of the env's generator for the next kernel call (Python resets between calls)."""
        if self.block is not None:
            self.block.draw(self.u.size)
            self.upos[0] = 0

    def settle(self) -> None:
        """Leave the env's generator after the uniforms the kernel used."""
        if self.block is not None:
            self.block.settle(int(self.upos[0]))


_NO_RESETS = _Resets(None, False, 1)


def fast_chunk(agent: Any, cb: BaseCallback | None, fast_path: bool | None, base: type) -> Any:
    """The chunk function ``(n_steps, max_episodes) -> go on`` of ``agent.learn`` on the
    compiled path, or None for the per-step path (``fast_path=None``: compiled when it
    applies; ``True``: insist, a ConfigError says why not; ``False``: per step)."""
    if fast_path is False:
        return None
    reason = refusal(agent, cb, base)
    if reason is not None:
        if fast_path:
            raise ConfigError(f"{type(agent).__name__}.learn: fast_path=True is not possible: {reason}")
        return None
    world = RobotWorld(agent.env)
    return lambda n, max_eps: _learn(agent, world, cb, n, max_eps)


def _learn(agent: Any, world: RobotWorld, cb: BaseCallback | None, n_steps: int, max_episodes: int) -> bool:
    """``FuzzyQLearning._learn_steps`` on the compiled path (the same numbers)."""
    pk = _Packed(agent)
    cap = max(BLOCK, pk.draws, 1)
    block = UniformBlock(agent.rng, max(min(BLOCK, pk.draws * n_steps, pk.draws * FIRST_STEPS), pk.draws, 1))
    u = block.draw(block.buf.size)
    upos = np.zeros(1, dtype=np.int64)
    loop = np.zeros(6, dtype=np.int64)
    ret = np.zeros(1)
    none = np.empty((0, 3))
    episodes, done = 0, 0
    robot = world.robot()
    # resets inside the kernel: a robot env itself (not a forwarding env), one start box, no callback
    rs = _Resets(robot, cb is None and world.core is robot and len(robot.world.starts) == 1)
    try:
        while done < n_steps and episodes != max_episodes:
            robot = world.robot()
            reason = world.robot_refusal(robot)
            if reason is not None:
                raise ConfigError(f"{type(agent).__name__}.learn: the env now steps {type(robot).__name__}: {reason}")
            obs = np.array(agent._obs, dtype=np.float64)
            loop[0], loop[1], ret[0] = agent.num_timesteps, agent._ep_len, agent._ep_return
            loop[5] = 0
            rs.max_eps = -1 if max_episodes < 0 else max_episodes - episodes
            rs.draw()
            try:
                status = _run(pk, world, robot, n_steps - done, True, obs, loop, ret, u, upos, none, rs)
            finally:
                agent.num_timesteps, agent._ep_len, agent._ep_return = int(loop[0]), int(loop[1]), float(ret[0])
                agent._obs = obs
                done += int(loop[4])
                rs.settle()
            if cb is not None:
                cb.num_timesteps = agent.num_timesteps
                cb.n_calls += int(loop[4])
            ended = int(loop[5])
            if ended:  # episodes ended and reset inside the kernel (the last one maybe not reset)
                agent.episode_returns.extend(rs.rets[:ended].tolist())
                agent.episode_lengths.extend(rs.lens[:ended].tolist())
                episodes += ended
            if status == NON_FINITE:
                raise NonFiniteError(f"step {agent.num_timesteps + 1:,}: fuzzy Q-learning's TD error is not finite: "
                                     "the rewards' scale overflows the float range")
            if status == NEED_DRAWS:
                u = block.refill(int(upos[0]), cap)
                upos[0] = 0
            elif status == EPISODE_END:
                if not ended:
                    episodes += 1
                    agent.episode_returns.append(agent._ep_return)
                    agent.episode_lengths.append(agent._ep_len)
                    if cb is not None:
                        cb.on_episode_end(agent._ep_return, agent._ep_len)
                agent._reset_env()
    finally:
        block.settle(int(upos[0]))
        pk.store(agent)
    return True


# ---------------------------------------------------------------------- the greedy controller
class GreedyController:
    """``agent``'s greedy controller as a policy: ``policy(obs)`` is ``agent.predict(obs)[0]``;
    :func:`greedy_rollout` runs it compiled."""

    def __init__(self, agent: Any) -> None:
        self.agent = agent

    def __call__(self, obs: Any) -> Any:
        return self.agent.predict(obs)[0]


def greedy_rollout(agent: Any, env: Any, obs: Any, max_steps: int, base: type) -> tuple[float, int, np.ndarray] | None:
    """Run ``agent``'s greedy controller (``predict(obs)[0]``) on ``env`` (just reset, at
    ``obs``) for at most ``max_steps`` steps or until the episode ends: ``(return, steps,
    distances after each step)``, the env left as the per-step loop leaves it; None when the
    compiled loop cannot run it (``base``: the class whose arithmetic the kernel is)."""
    world = RobotWorld(env)
    if world.reason is not None or any(getattr(type(agent), n) is not getattr(base, n) for n in _AGENT_METHODS):
        return None
    pk = _Packed(agent)
    trace = np.zeros((max_steps, 3))
    loop = np.zeros(6, dtype=np.int64)
    ret = np.zeros(1)
    _run(pk, world, world.robot(), max_steps, False, np.array(obs, dtype=np.float64), loop, ret, np.zeros(1),
         np.zeros(1, dtype=np.int64), trace)
    return float(ret[0]), int(loop[4]), trace[: int(loop[4])]

