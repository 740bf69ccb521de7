"""Many runs of a linear learning automaton on a Bernoulli bandit in one compiled call.

:func:`automata_batch` trains one :class:`~fuzzyrl.agents.automata.LinearRewardPenalty` (or
L_RI, ``b = 0``) per seed on its own stationary
:class:`~fuzzyrl.envs.bandits.BernoulliBandit`, as ``learn(steps)`` would with that seed: the
env is reset with the seed's env seed, its step uniforms and the agent's choice uniforms are
drawn as blocks from the two generators (the same doubles, in the same order, as one
``random()`` per step), and a Numba kernel runs the pulls calling the learner's own compiled
choice and update (:func:`~fuzzyrl.agents.automata.index_above`,
:func:`~fuzzyrl.agents.automata.reinforce`: eq. 4.8), so every run's probability vector,
actions and rewards are the per-step run's.  Runs are independent: the
kernel spreads them over the cores.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from fuzzyrl.agents.automata import LinearRewardPenalty, index_above, reinforce
from fuzzyrl.envs.bandits import BernoulliBandit
from fuzzyrl.validation import check_int

__all__ = ["AutomataRuns", "automata_batch"]


@dataclass
class AutomataRuns:
    """The runs of :func:`automata_batch`, one row per seed: ``p`` (final probabilities),
    ``actions`` and ``rewards`` (per pull)."""

    seeds: list[int]
    p: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray


@numba.njit(cache=True, nogil=True, parallel=True)
def _runs(p: Any, probs: Any, a: float, b: float, agent_u: Any, env_u: Any, actions: Any,
          rewards: Any) -> None:  # pragma: no cover - compiled
    n_runs = p.shape[0]
    steps = agent_u.shape[1]
    for k in numba.prange(n_runs):
        for t in range(steps):
            arm = index_above(p[k], agent_u[k, t])
            r = 1.0 if env_u[k, t] < probs[arm] else 0.0  # the first outcome is the success
            actions[k, t] = arm
            rewards[k, t] = r
            reinforce(p[k], arm, r, a, b)


def automata_batch(probs: Sequence[float], seeds: Sequence[int], steps: int, a: float = 0.05, b: float = 0.05,
                   p_init: Any = None) -> AutomataRuns:
    """Train an L_RP automaton (``b = 0``: L_RI) with parameters ``a``, ``b``, ``p_init`` for
    ``steps`` pulls on ``BernoulliBandit(probs)``, once per seed; the numbers of
    ``LinearRewardPenalty(BernoulliBandit(probs), a, b, p_init, seed=s).learn(steps)``."""
    seeds = list(seeds)
    steps = check_int("steps", steps, 1, where="automata_batch")
    agents = [LinearRewardPenalty(BernoulliBandit(probs), a=a, b=b, p_init=p_init, seed=s) for s in seeds]
    n = agents[0].n_actions
    p = np.array([ag.p for ag in agents], dtype=np.float64).reshape(len(seeds), n)
    agent_u = np.empty((len(seeds), steps))
    env_u = np.empty((len(seeds), steps))
    for k, ag in enumerate(agents):
        ag.env.reset(seed=ag.seeds.env_seed)  # learn()'s first reset (it draws the start)
        ag.env.np_random.random(out=env_u[k])
        ag.rng.random(out=agent_u[k])  # type: ignore[call-arg]
    actions = np.empty((len(seeds), steps), dtype=np.int64)
    rewards = np.empty((len(seeds), steps))
    _runs(p, np.asarray(agents[0].env.probs, dtype=np.float64), float(agents[0].a), float(agents[0].b), agent_u, env_u,
          actions, rewards)
    return AutomataRuns(seeds, p, actions, rewards)
