"""The kick reproduction's training episodes and greedy test, compiled.

The per-step loop of the reproduction (``agent.learn`` with a recording callback, then the
greedy test on a fresh env) calls, per step, the kick task's compiled step
(:mod:`fuzzyrl.envs.kick.compiled`), the fuzzy system's compiled evaluation
(:func:`fuzzyrl.fuzzy.compiled.interpreter.run_range`, the kernel ``infer`` uses; for these
Takagi–Sugeno systems it gives the specialised kernel's numbers), the learner's compiled
choice and TD update (:mod:`fuzzyrl.agents.compiled.tabular`).  The loops here call the same
pieces, many episodes per call, drawing from the same Generators (the env's and the
agent's) in the same order: the same Q-table, ρ, records and greedy curves (tested), about
two orders of magnitude faster.  The learner serves for its tables: its per-episode lists
(``episode_returns``) are not kept by this loop.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from fuzzyrl.agents.compiled import tabular as tab
from fuzzyrl.agents.exploration import GREEDY, UNIFORM
from fuzzyrl.envs.kick import compiled as kc
from fuzzyrl.envs.kick.env import RoboCupKickEnv, kick_features, kick_outcome_features
from fuzzyrl.errors import ConfigError, NonFiniteError
from fuzzyrl.fuzzy.compiled import compile_system
from fuzzyrl.fuzzy.compiled.interpreter import run_range
from fuzzyrl.rewards import FuzzyRewardWrapper
from fuzzyrl.runtime_args import runtime_int

__all__ = ["CompiledTraining", "compiled_greedy_performance"]

SPARSE, KICK_FEATURES, OUTCOME_FEATURES = 0, 1, 2
_NO_SYSTEM = (np.zeros(1, dtype=np.int64), np.zeros(1), np.zeros((1, 3)), np.zeros((1, 1)), np.zeros((1, 1)))


@njit(cache=True, nogil=True)
def _episodes(P: Any, task: Any, points: Any, g: Any, vxe: Any, vye: Any, st: Any, info: Any, noise: bool,
              kind: int, fI: Any, fF: Any, X: Any, W: Any, Y: Any, starts: Any, q: Any, visits: Any,  # noqa: N803
              p: Any, alg: int, expl: int, t0: int, s0: int, env_rng: Any, agent_rng: Any, n_episodes: int,
              speed: Any, success: Any, rho: Any, maxima: Any) -> tuple[int, int, int]:  # pragma: no cover - compiled
    """``n_episodes`` learning episodes from state ``s0`` (the ball's state in ``st``): per step
    the agent's choice, the kick, the reward (``kind``: the env's, or the fuzzy system
    ``fI, fF`` at the kick or outcome features), the TD update, and at an episode's end the
    records (final speed, success, ρ and the row maxima of the start states ``starts``) and
    the point reset; ``X, W, Y``: one sample's inputs, strengths and outputs.  Returns
    ``(steps, state, steps to a non-finite reward or −1)``."""
    final_action = int(task[kc.T_FINAL])
    s, steps, ep = s0, 0, 0
    while ep < n_episodes:
        t = t0 + steps
        a = tab.draw_choice(q, p, expl, s, t, agent_rng)
        s2, r, term, trunc = kc.step_drawing(P, task, points, g, vxe, vye, st, a, noise, env_rng, info)
        if kind != SPARSE:
            if kind == KICK_FEATURES:
                kc.kick_features(task, info, X[0])
            else:
                kc.outcome_features(info, X[0])
            run_range(X, fI, fF, W, Y, runtime_int(0), runtime_int(1))
            r = Y[0, 0]
            if not math.isfinite(r):
                return steps, s, steps + 1
        tab.update_step(q, visits, p, alg, expl, s, a, r, s2, runtime_int(-1), term, t)
        steps += 1
        if term or trunc:
            speed[ep] = info[kc.I_BALL_SPEED] if a == final_action else 0.0
            success[ep] = info[kc.I_SUCCESS]
            rho[ep] = p[tab.P_RHO]
            for i in range(starts.shape[0]):
                maxima[ep, i] = tab.row_max(q, starts[i])
            ep += 1
            s = kc.reset_point(task, points, g, vxe, vye, st, info, env_rng)
        else:
            s = s2
    return steps, s, -1


@njit(cache=True, nogil=True)
def _greedy_test(P: Any, task: Any, points: Any, g: Any, vxe: Any, vye: Any, st: Any, info: Any, noise: bool,
                 q: Any, p: Any, balls: Any, env_rng: Any, rng: Any, speeds: Any,
                 wins: Any) -> None:  # pragma: no cover - compiled
    """One greedy episode (ties at random from ``rng``) from each still ball of ``balls``: its
    final speed (0 without a final kick) and success."""
    final_action = int(task[kc.T_FINAL])
    for i in range(balls.shape[0]):
        s = kc.place(task, g, vxe, vye, st, balls[i, 0], balls[i, 1], 0.0, 0.0, info)
        while True:
            a = tab.draw_choice(q, p, runtime_int(GREEDY), s, runtime_int(0), rng)
            s, _, term, trunc = kc.step_drawing(P, task, points, g, vxe, vye, st, a, noise, env_rng, info)
            if term or trunc:
                break
        speeds[i] = info[kc.I_BALL_SPEED] if a == final_action else 0.0
        wins[i] = info[kc.I_SUCCESS]


def _world(env: RoboCupKickEnv) -> tuple[Any, ...]:
    if env.start != "point":
        raise ConfigError(f"the compiled kick episodes start on the points, not start={env.start!r}")
    return (env.params.vector(), env.task, env.points, *env.grid.arrays)


def compiled_greedy_performance(table: np.ndarray, repeats: int, seed: int) -> tuple[float, float]:
    """:func:`fuzzyrl.reproductions.kick.greedy_performance` by :func:`_greedy_test`: the same
    env (reset with ``seed``), the same draws, the same two means."""
    env = RoboCupKickEnv()
    env.reset(seed=seed)
    balls = np.ascontiguousarray(np.repeat(env.points, repeats, axis=0))
    speeds, wins = np.empty(balls.shape[0]), np.empty(balls.shape[0])
    p = tab.pack_parameters(np.zeros(4), 0, np.zeros(4), np.zeros(4), 0.0, 0.0, UNIFORM)
    _greedy_test(*_world(env), np.zeros(kc.ST_SIZE), np.zeros(kc.INFO_SIZE), env.noise,  # type: ignore[call-arg]
                 np.ascontiguousarray(table, dtype=np.float64), p, balls, env.np_random,
                 np.random.default_rng(seed), speeds, wins)  # fmt: skip
    return float(np.mean(speeds)), float(np.mean(wins))


class CompiledTraining:
    """``agent.learn(total_episodes=n, callback=KickRecorder)`` for a tabular learner on a
    :class:`RoboCupKickEnv` (point starts), plain or in a :class:`FuzzyRewardWrapper` over
    :data:`kick_features` or :func:`kick_outcome_features` (``mode="replace"``), by
    :func:`_episodes`; the records as the recorder keeps them (``speed``, ``success``, ``rho``,
    ``r_value``)."""

    def __init__(self, agent: Any, base: RoboCupKickEnv) -> None:
        self.agent, self.base, env = agent, base, agent.env
        self.kind, self.system = SPARSE, _NO_SYSTEM
        self.wrapper: FuzzyRewardWrapper | None = None
        if isinstance(env, FuzzyRewardWrapper):
            fn = env.reward_fn
            if env.env is not base or env.mode != "replace" or fn.features not in (kick_features,
                                                                                  kick_outcome_features):
                raise ConfigError("the compiled kick episodes take the kick or outcome features, mode='replace'")
            comp = compile_system(fn.system)
            self.kind = KICK_FEATURES if fn.features is kick_features else OUTCOME_FEATURES
            self.wrapper = env
            self.system = (comp.ints, comp.floats, np.zeros((1, comp.n_inputs)), np.zeros((1, max(comp.n_rules, 1))),
                           np.zeros((1, comp.n_outputs)))
        elif env is not base:
            raise ConfigError("the compiled kick episodes run on the kick env itself or its fuzzy reward")
        self.world = _world(base)
        self.starts = np.ascontiguousarray(base.grid.state(base.points, np.zeros_like(base.points)), dtype=np.int64)
        self.speed: list[float] = []
        self.success: list[float] = []
        self.rho: list[float] = []
        self.r_value: list[float] = []
        self._state = -1

    def learn(self, episodes: int) -> None:
        """``episodes`` more learning episodes (the first call resets the env with the agent's seed)."""
        agent, base = self.agent, self.base
        if self._state < 0:
            obs, _ = agent.env.reset(seed=agent.seeds.env_seed)
            self._state = int(obs)
        st = np.zeros(kc.ST_SIZE)
        st[kc.PX:kc.PY + 1], st[kc.VX:kc.VY + 1], st[kc.KICKS] = base.ball_pos, base.ball_vel, base.kicks
        info = np.zeros(kc.INFO_SIZE)
        speed, success, rho = np.zeros(episodes), np.zeros(episodes), np.zeros(episodes)
        maxima = np.zeros((episodes, self.starts.size))
        p = agent.packed_parameters()
        steps, self._state, bad = _episodes(  # type: ignore[call-arg]
            *self.world, st, info, base.noise, self.kind, *self.system, self.starts, agent.q_table, agent.visits, p,
            agent.algorithm, agent.exploration.code, agent.num_timesteps, self._state, base.np_random, agent.rng,
            episodes, speed, success, rho, maxima)  # fmt: skip
        agent.num_timesteps += steps
        if hasattr(agent, "rho"):
            agent.rho = float(p[tab.P_RHO])
        base.ball_pos, base.ball_vel = st[kc.PX:kc.PY + 1].copy(), st[kc.VX:kc.VY + 1].copy()
        base.kicks, base.done = int(st[kc.KICKS]), bool(st[kc.DONE])
        if self.wrapper is not None:
            self.wrapper.steps += steps + (bad > 0)
        if bad > 0:
            raise NonFiniteError(f"step {self.wrapper.steps if self.wrapper else steps:,}: the fuzzy reward "
                                 f"{self.wrapper.reward_fn.source if self.wrapper else ''!r} is not finite")
        self.speed += speed.tolist()
        self.success += success.tolist()
        self.rho += rho.tolist()
        self.r_value += maxima.mean(axis=1).tolist()
