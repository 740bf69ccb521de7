"""Immediate-reinforcement worlds for RL survey §4.1–4.2: an n-armed Bernoulli bandit and an
associative task with a binary action.

Both are finite MDPs written as :class:`~fuzzyrl.envs.tabular.TransitionTables` and stepped
by :class:`~fuzzyrl.envs.tabular.TabularEnv`'s rule: **one** ``u = np_random.random()`` per
step (and per reset) picks the outcome.  For the bandit the outcomes of arm ``k`` are
"success" (reward 1, probability ``p_k``) then "failure" (reward 0), so a pull succeeds
exactly when ``u < p_k``.  For the associative task the outcome fixes the reward and the next
input pattern jointly.

Episodes are *continuing*: neither world ever terminates; both are registered with
``max_episode_steps=1000`` (Gymnasium's TimeLimit truncates), and one episode is one run of
1000 pulls / trials.  A reset starts a run afresh: the bandit's pull counter (which drives the
optional nonstationary switch) goes back to 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from fuzzyrl import validation as v
from fuzzyrl.envs.state_checks import COUNT, Int, Maybe, Real, Record, Seq, checked
from fuzzyrl.envs.tabular import Outcome, TabularEnv, TransitionTables
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.loadcheck import Loaded

BAR_W, BAR_H = 24, 96  # pixels of one arm's bar in rgb_array pictures
CELL = 24  # pixels of one input component in the associative task's pictures


def _probabilities(name: str, values: Any, where: str, shape_last: int | None = None) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}: {name}={values!r} is not an array of numbers") from None
    if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr > 1.0):
        raise ConfigError(f"{where}: {name}={values!r} must be probabilities in [0, 1]")
    if shape_last is not None and (arr.ndim != 2 or arr.shape[1] != shape_last):
        raise ConfigError(f"{where}: {name} has shape {arr.shape}, expected (n_patterns, {shape_last})")
    return arr


def _bandit_tables(probs: np.ndarray) -> TransitionTables:
    arms: list[list[Outcome]] = [[(float(p), 0, 1.0, False), (1.0 - float(p), 0, 0.0, False)] for p in probs]
    return TransitionTables.from_outcomes([arms], [1.0])


class BernoulliBandit(TabularEnv):
    """
    The n-armed Bernoulli bandit: the world of the learning automata of RL survey §4.1
    (L_RP, L_RI, Interval Estimation), where the only input from the world is the
    reinforcement.

    ## Description
    One pull of arm `k` succeeds (reward 1) with probability `probs[k]` and fails (reward 0)
    otherwise, independently of everything before.  With `switch_at=T` the world is
    nonstationary: from the `T`-th pull after a reset on (pulls are counted from 0), the
    success probabilities are `probs_after`.

    ## Action Space
    `Discrete(n_arms)`: the arm to pull.

    ## Observation Space
    `Discrete(1)`: the single dummy observation 0 (the world has no state the agent sees).

    ## Starting State
    Always 0.  A reset draws one number from the generator (the tabular worlds' contract) and
    sets the pull counter to 0.

    ## Rewards
    | event | reward |
    |-------|--------|
    | success (`u < p_k` for the step's one draw `u`) | 1 |
    | failure | 0 |

    ## Episode End
    Never terminated (a continuing task).  Registered with `max_episode_steps=1000`, so one
    episode is a run of 1000 pulls.

    ## Information
    `step()` and `reset()` return `{"prob": p, "best_arm": k}`: the probability of the outcome
    that happened (1.0 at reset) and the lowest-index arm with the highest success
    probability for the pull just made (at reset: for the first pull), so
    `action == info["best_arm"]` says whether that pull was optimal.

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `probs` | `(0.8, 0.6)` | success probability of each arm (at least 2 arms) |
    | `switch_at` | `None` | the pull from which `probs_after` hold (`None`: stationary) |
    | `probs_after` | `None` | success probabilities after the switch (same length) |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    ## References
    *Reinforcement Learning: Architectures and Algorithms* (survey) §4.1.
    K. Narendra and M. Thathachar, *Learning Automata: An Introduction*, 1989.
    L. P. Kaelbling, *Learning in Embedded Systems*, MIT Press, 1993, ch. 4.

    ## Version History
    - v0: initial version.
    """

    info_keys = ("prob", "best_arm")

    def __init__(
        self,
        probs: Sequence[float] = (0.8, 0.6),
        switch_at: int | None = None,
        probs_after: Sequence[float] | None = None,
        render_mode: str | None = None,
    ) -> None:
        where = type(self).__name__
        before = _probabilities("probs", probs, where)
        if before.ndim != 1 or before.size < 2:
            raise ConfigError(f"{where}: probs={probs!r} must be a flat sequence of at least 2 probabilities")
        if (switch_at is None) != (probs_after is None):
            raise ConfigError(f"{where}: give switch_at and probs_after together (or neither)")
        after = before
        if switch_at is not None:
            v.check_int("switch_at", switch_at, 0, where=where)
            after = _probabilities("probs_after", probs_after, where)
            if after.shape != before.shape:
                raise ConfigError(f"{where}: probs_after has {after.size} arms, probs has {before.size}")
        self.probs = before
        self.probs_after = after
        self.switch_at = None if switch_at is None else int(switch_at)
        self._tables_before = _bandit_tables(before)
        self._tables_after = _bandit_tables(after) if switch_at is not None else self._tables_before
        super().__init__(self._tables_before, render_mode)
        self.pulls = 0
        self.counts = np.zeros(before.size, dtype=np.int64)
        self.successes = np.zeros(before.size, dtype=np.int64)
        self.last_reward: float | None = None

    @property
    def n_arms(self) -> int:
        return int(self.probs.size)

    def current_probs(self) -> np.ndarray:
        """The success probabilities in force for the next pull."""
        switched = self.switch_at is not None and self.pulls >= self.switch_at
        return self.probs_after if switched else self.probs

    @property
    def best_arm(self) -> int:
        """The lowest-index arm with the highest success probability for the next pull."""
        return int(np.argmax(self.current_probs()))

    def _use(self, tables: TransitionTables) -> None:
        if tables is not self.tables:
            self._use_tables(tables)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[int, dict[str, Any]]:
        self.pulls = 0
        self._use(self._tables_before)
        obs, info = super().reset(seed=seed, options=options)
        self.counts[:] = 0
        self.successes[:] = 0
        self.last_reward = None
        return obs, {**info, "best_arm": self.best_arm}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        if self.switch_at is not None and self.pulls >= self.switch_at:
            self._use(self._tables_after)
        best = self.best_arm
        obs, r, term, trunc, info = super().step(action)
        a = int(action)
        self.pulls += 1
        self.counts[a] += 1
        self.successes[a] += int(r > 0)
        self.last_reward = float(r)
        return obs, r, term, trunc, {**info, "best_arm": best}

    # ------------------------------------------------------------------ checkpoints
    def get_state(self) -> dict[str, Any]:
        """Everything but the generator, JSON-ready (see :mod:`fuzzyrl.persistence.checkpoint`)."""
        return {
            "pulls": self.pulls,
            "lastaction": self.lastaction,
            "last_reward": self.last_reward,
            "counts": self.counts.tolist(),
            "successes": self.successes.tolist(),
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`get_state` returned (every value checked first: a SaveFileError)."""
        where = f"{type(self).__name__} state"
        n = self.n_arms
        d = checked(where, state, Record({
            "pulls": COUNT, "lastaction": Maybe(Int(0, n - 1)), "last_reward": Maybe(Real(0.0, 1.0)),
            "counts": Seq(COUNT, length=n), "successes": Seq(COUNT, length=n)}))  # fmt: skip
        counts, wins = d["counts"], d["successes"]
        for k in range(n):
            if wins[k] > counts[k]:
                raise Loaded(where).fail(f"'successes[{k}]' = {wins[k]} is more than 'counts[{k}]' = {counts[k]}")
        if sum(counts) != d["pulls"]:
            raise Loaded(where).fail(f"'counts' add up to {sum(counts)} pulls, 'pulls' = {d['pulls']}")
        self.pulls = d["pulls"]
        switched = self.switch_at is not None and self.pulls >= self.switch_at
        self._use(self._tables_after if switched else self._tables_before)
        self.lastaction, self.last_reward = d["lastaction"], d["last_reward"]
        self.counts[:] = counts
        self.successes[:] = wins

    # ------------------------------------------------------------------ pictures
    def render(self) -> Any:
        if self.render_mode is None:
            return None
        probs = self.current_probs()
        if self.render_mode == "ansi":
            lines = [f"pull {self.pulls}"]
            for k, p in enumerate(probs):
                mark = "@" if k == self.lastaction else " "
                lines.append(f"{mark} arm {k}: p={p:.3f}  pulls={self.counts[k]}  successes={self.successes[k]}")
            return "\n".join(lines) + "\n"
        img = np.full((BAR_H, BAR_W * self.n_arms, 3), 245, dtype=np.uint8)
        for k, p in enumerate(probs):
            h = int(round(float(p) * (BAR_H - 4)))
            colour = (214, 96, 77) if k == self.lastaction else (67, 147, 195)
            img[BAR_H - h :, k * BAR_W + 3 : (k + 1) * BAR_W - 3] = colour
        return self.present(img)


def _associative_tables(success: np.ndarray, pattern_probs: np.ndarray) -> TransitionTables:
    outcomes: list[list[list[Outcome]]] = []
    for k in range(success.shape[0]):
        row: list[list[Outcome]] = []
        for y in range(2):
            p = float(success[k, y])
            outs: list[Outcome] = []
            for k2, q in enumerate(pattern_probs):
                outs.append((p * float(q), k2, 1.0, False))
                outs.append(((1.0 - p) * float(q), k2, 0.0, False))
            row.append(outs)
        outcomes.append(row)
    return TransitionTables.from_outcomes(outcomes, pattern_probs)


DEFAULT_PATTERNS = ((1, 0, 0), (0, 1, 0), (1, 1, 0), (0, 0, 1))
#: the most input patterns an associative bandit may have (its tables grow as their square)
MAX_PATTERNS = 1024
DEFAULT_SUCCESS = ((0.2, 0.8), (0.9, 0.1), (0.3, 0.7), (0.6, 0.4))


class AssociativeBandit(TabularEnv):
    """
    An associative reinforcement task for LARC (RL survey §4.2): the reward for the binary
    action depends on the input pattern, so a learner must associate actions with inputs.

    ## Description
    At each trial the world shows one of `n_patterns` input vectors `i` (drawn independently
    with probabilities `pattern_probs`, uniform by default).  The agent answers `y ∈ {0, 1}`
    and receives 1 with probability `success[pattern][y]`, else 0; then the next pattern is
    drawn.  Default patterns and success probabilities:

    | pattern | i | P(r=1 given y=0) | P(r=1 given y=1) |
    |---------|---|------------------|------------------|
    | 0 | (1, 0, 0) | 0.2 | 0.8 |
    | 1 | (0, 1, 0) | 0.9 | 0.1 |
    | 2 | (1, 1, 0) | 0.3 | 0.7 |
    | 3 | (0, 0, 1) | 0.6 | 0.4 |

    The best answer is `y = i₀` (linearly separable), worth 0.75 on average; either fixed
    answer is worth 0.5, the best a non-associative learner can do.

    ## Action Space
    `Discrete(2)`: the answer `y`.

    ## Observation Space
    `Box(0, 1, (n_inputs,), float64)`: the input pattern `i`.

    ## Starting State
    A pattern drawn with `pattern_probs` (one generator draw per reset).

    ## Rewards
    1 with probability `success[pattern][y]`, else 0 (one generator draw per step decides the
    reward and the next pattern).

    ## Episode End
    Never terminated (a continuing task).  Registered with `max_episode_steps=1000`.

    ## Information
    `step()` and `reset()` return `{"prob": p, "pattern": k, "best_answer": y}`: the
    probability of the outcome that happened (1.0 at reset), the index of the pattern in the
    returned observation, and the best answer (lowest among ties) to the pattern the step's
    action answered (at reset: to the pattern shown), so `action == info["best_answer"]` says
    whether the answer was optimal.

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `patterns` | see the table | the input vectors, components in [0, 1] |
    | `success` | see the table | `success[k][y]`, the reward probability of answer `y` to pattern `k` |
    | `pattern_probs` | uniform | how often each pattern is shown |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    ## References
    *Reinforcement Learning: Architectures and Algorithms* (survey) §4.2.
    R. S. Sutton, *Temporal Credit Assignment in Reinforcement Learning*, PhD thesis, 1984.

    ## Version History
    - v0: initial version.
    """

    info_keys = ("prob", "pattern", "best_answer")

    def __init__(
        self,
        patterns: Sequence[Sequence[float]] = DEFAULT_PATTERNS,
        success: Sequence[Sequence[float]] = DEFAULT_SUCCESS,
        pattern_probs: Sequence[float] | None = None,
        render_mode: str | None = None,
    ) -> None:
        where = type(self).__name__
        pats = _probabilities("patterns", patterns, where)
        if pats.ndim != 2 or pats.shape[0] < 1:
            raise ConfigError(f"{where}: patterns must be a list of equal-length vectors; got shape {pats.shape}")
        if pats.shape[0] > MAX_PATTERNS:  # the tables hold patterns × 2 × 2·patterns outcomes
            raise ConfigError(f"{where}: {pats.shape[0]:,} patterns; at most {MAX_PATTERNS:,} are allowed")
        succ = _probabilities("success", success, where, shape_last=2)
        if succ.shape[0] != pats.shape[0]:
            raise ConfigError(f"{where}: success has {succ.shape[0]} rows, there are {pats.shape[0]} patterns")
        n = pats.shape[0]
        q = np.full(n, 1.0 / n) if pattern_probs is None else _probabilities("pattern_probs", pattern_probs, where)
        if q.shape != (n,) or abs(float(q.sum()) - 1.0) > 1e-9:
            raise ConfigError(f"{where}: pattern_probs={pattern_probs!r} must be {n} probabilities summing to 1")
        super().__init__(_associative_tables(succ, q), render_mode)
        self.patterns = pats
        self.success = succ
        self.pattern_probs = q
        self.observation_space = spaces.Box(0.0, 1.0, (pats.shape[1],), np.float64)  # type: ignore[assignment]
        self.last_reward: float | None = None

    @property
    def n_inputs(self) -> int:
        return int(self.patterns.shape[1])

    def best_success_rate(self) -> float:
        """The expected reward per trial of the best associative answer, ``Σ_k q_k max_y P(k, y)``."""
        return float(self.pattern_probs @ self.success.max(axis=1))

    def best_fixed_success_rate(self) -> float:
        """The best a non-associative learner can do: ``max_y Σ_k q_k P(k, y)``."""
        return float((self.pattern_probs @ self.success).max())

    def _obs(self) -> np.ndarray:
        return self.patterns[self.s].copy()

    def reset(  # type: ignore[override]
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        _, info = super().reset(seed=seed, options=options)
        self.last_reward = None
        return self._obs(), {**info, "pattern": int(self.s), "best_answer": self._best_answer(self.s)}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:  # type: ignore[override]
        best = self._best_answer(self.s)
        _, r, term, trunc, info = super().step(action)
        self.last_reward = float(r)
        return self._obs(), r, term, trunc, {**info, "pattern": int(self.s), "best_answer": best}

    def _best_answer(self, k: int) -> int:
        return int(np.argmax(self.success[k]))

    def get_state(self) -> dict[str, Any]:
        """Everything but the generator, JSON-ready."""
        return {"s": int(self.s), "lastaction": self.lastaction, "last_reward": self.last_reward}

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`get_state` returned (every value checked first: a SaveFileError)."""
        d = checked(f"{type(self).__name__} state", state, Record({
            "s": Int(0, self.patterns.shape[0] - 1), "lastaction": Maybe(Int(0, int(self.success.shape[1]) - 1)),
            "last_reward": Maybe(Real(0.0, 1.0))}))  # fmt: skip
        self.s, self.lastaction, self.last_reward = d["s"], d["lastaction"], d["last_reward"]

    def render(self) -> Any:
        if self.render_mode is None:
            return None
        i = self.patterns[self.s]
        if self.render_mode == "ansi":
            last = "-" if self.lastaction is None else str(self.lastaction)
            shown = tuple(float(x) for x in i)
            return f"pattern {self.s}: i = {shown}  last answer {last}  last reward {self.last_reward}\n"
        img = np.full((CELL, CELL * (self.n_inputs + 1), 3), 245, dtype=np.uint8)
        for j, x in enumerate(i):
            shade = int(round(245 * (1.0 - float(x))))
            img[2:-2, j * CELL + 2 : (j + 1) * CELL - 2] = shade
        if self.lastaction is not None:
            colour = (214, 96, 77) if self.lastaction == 1 else (67, 147, 195)
            img[2:-2, self.n_inputs * CELL + 2 : -2] = colour
        return self.present(img)

