"""Finite MDPs as transition tables, and the Gymnasium env that steps through them.

A built-in discrete world is described once, as arrays (:class:`TransitionTables`): for each
state ``s`` and action ``a`` a short list of outcomes ``(probability, next state, reward,
terminated)``.  The same arrays drive the single Gymnasium env (:class:`TabularEnv`), the
model ``P[s][a]`` that planners read, and the compiled learner-in-the-loop trainer in
:mod:`fuzzyrl.agents.compiled.tabular`.

Random draws follow one rule on every path, so that a compiled run and a per-step run with
the same seed give the same numbers:

* every step draws exactly one ``u = rng.random()`` from the env's generator, and the
  outcome is the first ``k`` with ``u < cumulative_probability[k]``;
* every reset draws one ``u`` the same way over the start-state distribution.

This is the rule of Gymnasium's toy-text envs (``categorical_sample``), so a fuzzyrl world and
its Gymnasium counterpart fed the same seed follow the same trajectory.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from gymnasium import spaces

from fuzzyrl.envs.actions import discrete_action
from fuzzyrl.envs.window import WindowedEnv
from fuzzyrl.errors import ConfigError

Outcome = tuple[float, int, float, bool]


@dataclass(frozen=True, eq=False)
class TransitionTables:
    """The arrays of a finite MDP with at most ``K`` outcomes per state–action pair.

    Attributes:
        n_out: ``int64[S, A]``, how many outcomes ``(s, a)`` has (1..K).
        next_state: ``int64[S, A, K]``, the next state of each outcome.
        prob: ``float64[S, A, K]``, the outcome probabilities (0 past ``n_out``).
        cum_prob: ``float64[S, A, K]``, their running sums; the last used one is exactly 1.
        reward: ``float64[S, A, K]``, the reward of each outcome.
        terminal: ``bool[S, A, K]``, whether the outcome ends the episode.
        init_states: ``int64[M]``, the states an episode can start in.
        init_cum: ``float64[M]``, the running sum of their probabilities.
    """

    n_out: np.ndarray
    next_state: np.ndarray
    prob: np.ndarray
    cum_prob: np.ndarray
    reward: np.ndarray
    terminal: np.ndarray
    init_states: np.ndarray
    init_cum: np.ndarray

    @property
    def n_states(self) -> int:
        return int(self.n_out.shape[0])

    @property
    def n_actions(self) -> int:
        return int(self.n_out.shape[1])

    @classmethod
    def from_outcomes(
        cls, outcomes: Sequence[Sequence[Sequence[Outcome]]], initial: Sequence[float] | np.ndarray
    ) -> TransitionTables:
        """Build the tables from ``outcomes[s][a] = [(p, s', r, terminated), ...]``.

        ``initial`` is the start-state distribution over all ``S`` states.  Probabilities of
        each list must sum to 1 (within 1e-9); the last cumulative value is set to exactly 1.
        """
        n_s = len(outcomes)
        if n_s == 0:
            raise ConfigError("a tabular MDP needs at least one state; got outcomes=[]")
        n_a = len(outcomes[0])
        k_max = max(len(outcomes[s][a]) for s in range(n_s) for a in range(n_a))
        n_out = np.zeros((n_s, n_a), dtype=np.int64)
        nxt = np.zeros((n_s, n_a, k_max), dtype=np.int64)
        prob = np.zeros((n_s, n_a, k_max))
        rew = np.zeros((n_s, n_a, k_max))
        term = np.zeros((n_s, n_a, k_max), dtype=np.bool_)
        for s in range(n_s):
            if len(outcomes[s]) != n_a:
                raise ConfigError(f"state {s} has {len(outcomes[s])} actions, state 0 has {n_a}")
            for a in range(n_a):
                outs = outcomes[s][a]
                if not outs:
                    raise ConfigError(f"state {s}, action {a} has no outcome")
                total = sum(o[0] for o in outs)
                if abs(total - 1.0) > 1e-9:
                    raise ConfigError(f"state {s}, action {a}: outcome probabilities sum to {total}, not 1")
                n_out[s, a] = len(outs)
                for k, (p, s2, r, t) in enumerate(outs):
                    if not 0 <= s2 < n_s:
                        raise ConfigError(f"state {s}, action {a}: next state {s2} is not in [0, {n_s})")
                    prob[s, a, k], nxt[s, a, k], rew[s, a, k], term[s, a, k] = p, s2, r, t
        cum = np.cumsum(prob, axis=2)
        for s in range(n_s):
            for a in range(n_a):
                cum[s, a, n_out[s, a] - 1 :] = 1.0
        init = np.asarray(initial, dtype=np.float64)
        if init.shape != (n_s,) or np.any(init < 0) or abs(init.sum() - 1.0) > 1e-9:
            raise ConfigError(
                f"initial distribution must be {n_s} non-negative numbers summing to 1; got {init!r}"
            )
        init_states = np.flatnonzero(init > 0).astype(np.int64)
        init_cum = np.cumsum(init[init_states])
        init_cum[-1] = 1.0
        return cls(n_out, nxt, prob, cum, rew, term, init_states, init_cum)

    def to_P(self) -> dict[int, dict[int, list[Outcome]]]:
        """The model in Gymnasium's toy-text form: ``P[s][a] = [(p, s', r, terminated), ...]``."""
        out: dict[int, dict[int, list[Outcome]]] = {}
        for s in range(self.n_states):
            out[s] = {}
            for a in range(self.n_actions):
                out[s][a] = [
                    (
                        float(self.prob[s, a, k]),
                        int(self.next_state[s, a, k]),
                        float(self.reward[s, a, k]),
                        bool(self.terminal[s, a, k]),
                    )
                    for k in range(int(self.n_out[s, a]))
                ]
        return out

    def expected(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dense model arrays for planners: ``T[s, a, s']``, ``R[s, a]`` (expected reward),
        and ``D[s, a, s']`` the probability mass that ends the episode."""
        n_s, n_a = self.n_states, self.n_actions
        trans = np.zeros((n_s, n_a, n_s))
        done = np.zeros((n_s, n_a, n_s))
        exp_r = (self.prob * self.reward).sum(axis=2)
        for s in range(n_s):
            for a in range(n_a):
                for k in range(int(self.n_out[s, a])):
                    s2 = self.next_state[s, a, k]
                    trans[s, a, s2] += self.prob[s, a, k]
                    if self.terminal[s, a, k]:
                        done[s, a, s2] += self.prob[s, a, k]
        return trans, exp_r, done


def draw_index(cum: Sequence[float] | np.ndarray, n: int, rng: Any) -> int:
    """The outcome rule of this module: the first ``k < n`` with ``u < cum[k]`` for one
    ``u = rng.random()`` (drawn even when ``n == 1``, as Gymnasium does; ``n − 1`` when there
    is none).  ``cum`` is non-decreasing (cumulative probabilities): a NumPy array is searched
    by bisection (a start distribution over many states), a list by a scan (a few outcomes)."""
    u = rng.random()
    if isinstance(cum, np.ndarray):
        return min(int(np.searchsorted(cum[:n], u, side="right")), n - 1)
    k = 0
    while k < n - 1 and u >= cum[k]:
        k += 1
    return k


@runtime_checkable
class ChangingLayouts(Protocol):
    """A tabular world whose tables change with its own step clock (the changing mazes).

    ``layout_tables[k]`` are layout ``k``'s tables; layout ``k + 1`` replaces layout ``k`` once
    the clock ``total_steps`` (every ``step()`` since construction, across episodes) reaches
    ``change_steps[k]``, except while the current state is one the next layout walls off
    (``walled[k + 1, s]``: the change waits).  ``layout`` is the one in force;
    ``set_layout(k)`` puts ``k`` in force without touching the clock.  A learner's compiled
    loop that emulates such a world reads these and hands back ``layout`` and ``total_steps``
    (:mod:`fuzzyrl.agents.compiled.dyna`); nothing else about the world is assumed.
    """

    layout_tables: tuple[TransitionTables, ...]
    change_steps: tuple[int, ...]
    walled: np.ndarray
    layout: int
    total_steps: int

    def set_layout(self, k: int) -> None: ...


class TabularEnv(WindowedEnv[int, int]):
    """A Gymnasium env over :class:`TransitionTables`; subclasses build the tables.

    Observations and actions are ``Discrete``.  ``info`` holds ``"prob"``, the probability of
    the outcome that happened (1.0 at reset), as in Gymnasium's toy-text envs.
    """

    metadata: dict[str, Any] = {"render_modes": ["ansi", "rgb_array", "human"], "render_fps": 4}
    info_keys: ClassVar[tuple[str, ...]] = ("prob",)

    def __init__(self, tables: TransitionTables, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                f"{type(self).__name__}: render_mode={render_mode!r} is not supported; "
                f"choose one of {self.metadata['render_modes']} or None"
            )
        self.render_mode = render_mode
        # Discrete is a Space[np.int64]; observations and actions are handed out as ints.
        self.observation_space = spaces.Discrete(tables.n_states)  # type: ignore[assignment]
        self.action_space = spaces.Discrete(tables.n_actions)  # type: ignore[assignment]
        self.s = int(tables.init_states[0])
        self.lastaction: int | None = None
        self._use_tables(tables)

    def _use_tables(self, tables: TransitionTables) -> None:
        """Make ``tables`` the env's dynamics (worlds that change swap them; same sizes)."""
        self.tables = tables
        self._P: dict[int, dict[int, list[Outcome]]] | None = None
        self._rows: dict[int, tuple[list[Any], ...]] = {}  # per state, made at its first step()

    def _row(self, s: int) -> tuple[list[Any], ...]:
        """State ``s``'s rows of the tables as Python lists (indexing them is several times faster
        than NumPy), made when a ``step()`` first leaves ``s``: a compiled loop never needs them,
        and a world of a million states stepped a few times converts a few rows."""
        t = self.tables
        row = (t.n_out[s].tolist(), t.next_state[s].tolist(), t.cum_prob[s].tolist(), t.prob[s].tolist(),
               t.reward[s].tolist(), t.terminal[s].tolist())  # fmt: skip
        self._rows[s] = row
        return row

    @property
    def P(self) -> dict[int, dict[int, list[Outcome]]]:  # noqa: N802 - Gymnasium's name
        """The transition model ``P[s][a] = [(p, s', r, terminated), ...]`` for planners."""
        if self._P is None:
            self._P = self.tables.to_P()
        return self._P

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        t = self.tables
        k = draw_index(t.init_cum, len(t.init_states), self.np_random)
        self.s = int(t.init_states[k])
        self.lastaction = None
        if self.render_mode == "human":
            self.render()
        return self.s, {"prob": 1.0}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        # no reset needed first: the state is defined from construction (``s`` may be set directly)
        a = discrete_action(type(self).__name__, action, self.tables.n_actions)
        s = self.s
        n_out, nxt, cum, prob, rew, term = self._rows.get(s) or self._row(s)
        n = n_out[a]
        k = draw_index(cum[a], n, self.np_random)
        self.s = nxt[a][k]
        self.lastaction = a
        if self.render_mode == "human":  # inline: this is the tabular learners' hot loop
            self.render()
        return self.s, rew[a][k], term[a][k], False, {"prob": prob[a][k]}
