"""Multiple non-parametric models (RL survey §4.4, Fig. 5): a database of plant behaviours.

The learner's internal state x is the database ``Q = {Q_1, …, Q_n}`` of transition
instances ``q = <s0, sτ, τ, a, P_i>``; each block ``Q_i`` describes one qualitative
behaviour of a plant whose dynamics switch.  The survey's three functions, as built here:

* **evaluation** — the *working model* is the block that best predicts the recent
  transitions.  A block's prediction error on a transition ``(s, a, s')`` is
  ``1 − p̂_i(s' | s, a)``, one minus the probability its instances give to what happened
  (``p̂_i = N_i[s, a, s'] / N_i[s, a]``); it has an opinion only where it holds at least
  ``min_count`` instances of ``(s, a)``.  A block's error on a window is the mean over the
  window's transitions it has an opinion on (``min_evidence`` of them at least).
* **update** — each real transition is added to the working block ("adding more
  transition instances to the model").  When the working block's error on the last
  ``window`` transitions exceeds ``threshold`` it no longer fits: the learner *searches*.
  It opens a provisional block, collects ``window`` fresh transitions into it, and then
  asks every stored block how it predicts them.  The best one whose error is within
  ``threshold`` is **reused** (the fresh instances are merged into it, and a false alarm
  simply resumes the old block); if none fits, the provisional block is kept as a **new**
  model.  ``reuse=False`` forgets the old block instead of storing it (a learner that
  relearns every behaviour); ``max_blocks=1`` is a single model that never searches.
* **control** — from the working model: value iteration (RL survey §4.3's DP) on the
  block's empirical MDP (``p̂_i``, mean reward ``R̂_i``), warm-started from the block's own
  values, ``planning_sweeps`` sweeps per step.  A pair with fewer than ``min_count``
  instances is optimistic (worth ``r_opt / (1 − γ)``, ``r_opt`` the largest reward seen),
  so a fresh model explores what it does not know.  Each block keeps its values, so a
  reused behaviour brings its policy back with it.

**Pruning by interpolation** (``interpolation_tolerance=tol``; off by default).  The survey:
"only some of the transitions are stored; transitions which can be recovered through
interpolation are discarded".  The observation and action indices are taken as ordered (a
discretised continuous quantity, as the switching plant's output and control levels are).
For a pair ``(s, a)`` a block holds no instance of, its *interpolated* prediction is the
straight line between the mean next states (and mean rewards) of the nearest pairs it knows
(``min_count`` instances) on either side, ``(s_lo, a)`` and ``(s_hi, a)``; failing that,
``(s, a_lo)`` and ``(s, a_hi)``.  A transition of such a pair whose next state lies within
``tol`` of the interpolated mean is discarded; any other is stored (so a stored pair keeps
counting all its instances).  With pruning on, a block also predicts and plans from the
interpolation where it has no instances: the interpolated mean ``m`` stands for the
distribution ``p(⌊m⌋) = ⌈m⌉ − m``, ``p(⌈m⌉) = m − ⌊m⌋``, so the prediction error of a
next state ``s'`` is ``min(1, |m − s'|)``.  :attr:`MultipleModels.pruned` counts the
transitions discarded.

Where the survey is silent the choices are ours: the error measure and thresholds above;
``τ = 1`` step (the plant is sampled every step); on a finite observation set identical
instances are interchangeable, so a block stores the *counts* of its instances
``N_i[s0, a, sτ]`` (:meth:`MultipleModels.block_instances` lists them as ``<s0, sτ, τ, a,
i>`` rows); ``P_i`` is the block's index.  We plan on the model (the survey: "utilizing the
learned models to select appropriate actions") rather than keep one Q-table per block.
"""

from __future__ import annotations

from collections import deque
from typing import Any, ClassVar

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.agents.exploration import Exploration, make_exploration
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.agents.tabular import FiniteSpaces, TabularAgent
from fuzzyrl.envs.state_checks import COUNT, FINITE, Flag, Int, Items, Maybe, Seq, Spec
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.learners import Persistent, one_of
from fuzzyrl.persistence.loadcheck import Loaded, SavedArray
from fuzzyrl.planning.value_iteration import backup
from fuzzyrl.training.interaction import InteractiveAgent

MAX_EVENTS = 10_000_000  # the longest event list a save file may hold
Transition = tuple[int, int, float, int]  # (s0, a, r, sτ)


def _lines(known: np.ndarray, ys: tuple[np.ndarray, ...]) -> tuple[np.ndarray, list[np.ndarray]]:
    """Along axis 0 of ``bool[N, M]``: for each cell not known, linear interpolation of each
    ``y`` between the nearest known cells before and after it; ``(ok, [interpolated y…])``."""
    n = known.shape[0]
    idx = np.arange(n)[:, None]
    before = np.maximum.accumulate(np.where(known, idx, -1), axis=0)
    after = np.minimum.accumulate(np.where(known, idx, n)[::-1], axis=0)[::-1]
    ok = ~known & (before >= 0) & (after < n)
    lo, hi = np.clip(before, 0, n - 1), np.clip(after, 0, n - 1)
    w = np.where(ok, (idx - lo) / np.maximum(hi - lo, 1), 0.0)
    cols = np.arange(known.shape[1])[None, :]
    return ok, [np.where(ok, y[lo, cols] + (y[hi, cols] - y[lo, cols]) * w, 0.0) for y in ys]


def interpolate_pairs(
    known: np.ndarray, next_mean: np.ndarray, reward_mean: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For every pair not ``known`` (``bool[S, A]``): the straight line between the nearest
    known pairs along the state axis (same action), else along the action axis (same
    state); ``(interpolable bool[S, A], next mean, reward mean)``, zero where not interpolable."""
    ok_s, (m_s, r_s) = _lines(known, (next_mean, reward_mean))
    ok_a, (m_a, r_a) = _lines(known.T, (next_mean.T, reward_mean.T))
    ok_a = ok_a.T & ~ok_s
    return ok_s | ok_a, np.where(ok_s, m_s, m_a.T * ok_a), np.where(ok_s, r_s, r_a.T * ok_a)


class Block:
    """One model ``Q_i``: instance counts ``N[s0, a, sτ]``, reward sums and planned values."""

    def __init__(self, n_states: int, n_actions: int) -> None:
        self.counts = np.zeros((n_states, n_actions, n_states), dtype=np.int64)
        self.reward_sum = np.zeros((n_states, n_actions))
        self.values = np.zeros(n_states)
        self._interp: tuple[tuple[int, int], tuple[np.ndarray, ...]] | None = None
        self._version = 0

    def add(self, s: int, a: int, r: float, s2: int) -> None:
        self.counts[s, a, s2] += 1
        self.reward_sum[s, a] += r
        self._version += 1

    def merge(self, other: Block) -> None:
        self.counts += other.counts
        self.reward_sum += other.reward_sum
        self._version += 1

    def restore(self, counts: np.ndarray, reward_sum: np.ndarray, values: np.ndarray) -> None:
        """Put saved arrays back (and forget the cached interpolation)."""
        self.counts[...], self.reward_sum[...], self.values[...] = counts, reward_sum, values
        self._version += 1

    def _interpolated(self, min_count: int) -> tuple[np.ndarray, ...]:
        key = (self._version, min_count)
        if self._interp is None or self._interp[0] != key:
            n = self.counts.sum(axis=2)
            safe = np.maximum(n, 1)
            top = self.counts.shape[2] - 1
            mean_next = (self.counts @ np.arange(top + 1)) / safe
            ok, m, r = interpolate_pairs(n >= min_count, mean_next, self.reward_sum / safe)
            lo = np.clip(np.floor(m), 0, top).astype(np.int64)
            hi = np.clip(np.ceil(m), 0, top).astype(np.int64)
            self._interp = (key, (ok, m, r, lo, hi, m - np.floor(m), ok & (n < min_count)))
        return self._interp[1]

    def interpolation(self, min_count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:func:`interpolate_pairs` over the pairs with at least ``min_count`` instances
        (cached until an instance is added)."""
        ok, m, r = self._interpolated(min_count)[:3]
        return ok, m, r

    def interpolated_backup(self, min_count: int, gamma: float) -> tuple[np.ndarray, np.ndarray]:
        """Where the interpolation stands in for the counts (``bool[S, A]``), and its backup
        ``r + γ V(m)`` with ``V`` between the two levels around ``m``."""
        _, _, r, lo, hi, frac, use = self._interpolated(min_count)
        return use, r + gamma * ((1.0 - frac) * self.values[lo] + frac * self.values[hi])

    def interpolated_next(self, s: int, a: int, min_count: int) -> float | None:
        """The interpolated mean next state of a pair the block holds no instance of."""
        if self.counts[s, a].any():
            return None
        ok, m, _ = self.interpolation(min_count)
        return float(m[s, a]) if ok[s, a] else None

    def error(self, s: int, a: int, s2: int, min_count: int, interpolate: bool = False) -> float | None:
        """``1 − p̂(s2 | s, a)``, or ``None`` with fewer than ``min_count`` instances of (s, a)
        (with ``interpolate``: ``min(1, |m − s2|)`` from the interpolated mean ``m`` there)."""
        row = self.counts[s, a]
        n = int(row.sum())
        if n < min_count:
            if interpolate:
                ok, m, _ = self.interpolation(min_count)
                if ok[s, a]:
                    return min(1.0, abs(float(m[s, a]) - s2))
            return None
        return 1.0 - float(row[s2]) / n

    def window_error(self, window: Any, min_count: int, interpolate: bool = False) -> tuple[float, int]:
        """Mean error over the transitions of ``window`` the block has an opinion on, and
        how many those are (``nan`` when none)."""
        errs = [e for (s, a, _, s2) in window if (e := self.error(s, a, s2, min_count, interpolate)) is not None]
        return (float(np.mean(errs)) if errs else float("nan")), len(errs)


@register_agent
class MultipleModels(FiniteSpaces, InteractiveAgent, Persistent):
    """Multiple non-parametric models of a switching plant (RL survey §4.4); see the module.

    Args:
        env: a Gymnasium env with finite observations and Discrete actions, or ``None`` with
            ``n_states``/``n_actions`` (drive it with :meth:`update`).
        gamma: discount factor in [0, 1).
        exploration: ε-greedy ε, ``EpsilonGreedy``/``Boltzmann``/``"greedy"`` over the
            working model's planned Q.
        window: transitions the prediction error is measured on (≥ 1).
        threshold: largest mean error at which a block still fits, in (0, 1).
        min_count: instances of (s, a) before a block predicts it (≥ 1).
        min_evidence: predicted transitions in the window before a verdict (1 … window).
        max_blocks: database size limit (``None``: unlimited; 1: a single model).
        reuse: keep stored blocks for reuse (``False``: forget the old one on a change).
        planning_sweeps: value-iteration sweeps of the working model per step (≥ 1).
        optimistic_reward: ``r_opt`` of unknown pairs; ``None``: the largest reward seen.
        interpolation_tolerance: prune transitions that interpolation recovers within this
            many observation levels (≥ 0), and predict and plan by interpolation where a
            block has no instances; ``None`` (default): no interpolation.
        seed: seeds the agent's generator and the env's first reset.
    """

    name: ClassVar[str] = "multiple_models"
    family: ClassVar[str] = "model"
    accepts: ClassVar[str] = TabularAgent.accepts

    def __init__(
        self,
        env: Any = None,
        gamma: float = 0.9,
        exploration: Any = 0.05,
        window: int = 8,
        threshold: float = 0.5,
        min_count: int = 2,
        min_evidence: int = 4,
        max_blocks: int | None = None,
        reuse: bool = True,
        planning_sweeps: int = 10,
        optimistic_reward: float | None = None,
        interpolation_tolerance: float | None = None,
        seed: int | None = None,
        n_states: int | None = None,
        n_actions: int | None = None,
    ) -> None:
        where = type(self).__name__
        self._init_interaction(env, seed, where)
        self._obs_indexer, self._act_indexer = TabularAgent._spaces(env, n_states, n_actions, where)
        self.gamma = v.check_range("gamma", gamma, 0.0, 1.0, high_inclusive=False, where=where)
        self.exploration: Exploration = make_exploration(exploration, where)
        self.window = v.check_int("window", window, 1, where=where)
        self.threshold = v.check_range(
            "threshold", threshold, 0.0, 1.0, low_inclusive=False, high_inclusive=False, where=where
        )
        self.min_count = v.check_int("min_count", min_count, 1, where=where)
        self.min_evidence = v.check_int("min_evidence", min_evidence, 1, self.window, where=where)
        self.max_blocks = None if max_blocks is None else v.check_int("max_blocks", max_blocks, 1, where=where)
        if not isinstance(reuse, bool):
            raise ConfigError(f"{where}: reuse={reuse!r} is not a bool")
        self.reuse = reuse
        self.planning_sweeps = v.check_int("planning_sweeps", planning_sweeps, 1, where=where)
        self.optimistic_reward = (
            None if optimistic_reward is None else v.as_finite_float("optimistic_reward", optimistic_reward, where)
        )
        self.interpolation_tolerance = (
            None
            if interpolation_tolerance is None
            else v.check_range("interpolation_tolerance", interpolation_tolerance, 0.0, None, where=where)
        )
        #: transitions discarded because interpolation recovered them
        self.pruned = 0
        self.blocks: list[Block] = [self._new_block()]
        self.working = 0
        self.provisional: Block | None = None  # the searching phase's fresh block
        self.recent: deque[Transition] = deque(maxlen=self.window)
        self.events: list[tuple[int, str, int]] = [(0, "created", 0)]  # (timestep, kind, block)
        self.blocks_created = 1
        self.max_reward = -np.inf
        self._state: int | None = None

    # ------------------------------------------------------------------ database
    @property
    def searching(self) -> bool:
        """True while the learner collects fresh transitions to choose a model."""
        return self.provisional is not None

    def _new_block(self) -> Block:
        return Block(self.n_states, self.n_actions)

    def block_instances(self, i: int) -> np.ndarray:
        """Block ``i``'s instances as rows ``(s0, sτ, τ, a, i, count)``."""
        s, a, s2 = np.nonzero(self.blocks[i].counts)
        n = self.blocks[i].counts[s, a, s2]
        return np.stack([s, s2, np.ones_like(s), a, np.full_like(s, i), n], axis=1)

    @property
    def interpolates(self) -> bool:
        """Whether blocks predict, plan and prune by interpolation."""
        return self.interpolation_tolerance is not None

    def stored_instances(self) -> int:
        """Transition instances held in the database (pruned ones are not)."""
        return int(sum(int(b.counts.sum()) for b in self.blocks))

    def stored_pairs(self) -> int:
        """``(block, s, a)`` entries holding at least one instance."""
        return int(sum(int(b.counts.sum(axis=2).astype(bool).sum()) for b in self.blocks))

    def window_errors(self) -> list[tuple[float, int]]:
        """Every stored block's ``(mean error, evidence)`` on the recent window."""
        return [self._window_error(b) for b in self.blocks]

    def _window_error(self, b: Block) -> tuple[float, int]:
        return b.window_error(self.recent, self.min_count, self.interpolates)

    def _store(self, b: Block, s: int, a: int, r: float, s2: int) -> None:
        """Add the instance to ``b`` unless interpolation recovers it (pruning)."""
        if self.interpolation_tolerance is not None:
            m = b.interpolated_next(s, a, self.min_count)
            if m is not None and abs(m - s2) <= self.interpolation_tolerance:
                self.pruned += 1
                return
        b.add(s, a, r, s2)

    def _fits(self, err: tuple[float, int]) -> bool:
        return err[1] >= self.min_evidence and err[0] <= self.threshold

    def observe(self, s: int, a: int, r: float, s2: int) -> None:
        """The update function u on one transition, by state and action index."""
        self.max_reward = max(self.max_reward, r)
        self.recent.append((s, a, r, s2))
        if self.max_blocks == 1:
            self._store(self.blocks[0], s, a, r, s2)
            return
        if self.provisional is not None:
            self.provisional.add(s, a, r, s2)  # a fresh block is kept whole until it is judged
            if len(self.recent) == self.window:
                self._choose_model()
            return
        self._store(self.blocks[self.working], s, a, r, s2)
        err = self._window_error(self.blocks[self.working])
        if err[1] >= self.min_evidence and err[0] > self.threshold:
            self.provisional = self._new_block()
            self.recent.clear()

    def _choose_model(self) -> None:
        """End of a search: reuse the best stored block that fits the fresh window, else keep
        the provisional block as a new model."""
        assert self.provisional is not None
        fresh = self.provisional
        self.provisional = None
        candidates = range(len(self.blocks)) if self.reuse else [self.working]
        errs = {i: self._window_error(self.blocks[i]) for i in candidates}
        fitting = [i for i in candidates if self._fits(errs[i])]
        full = self.max_blocks is not None and len(self.blocks) >= self.max_blocks
        if not fitting and full:
            fitting = [i for i in candidates if errs[i][1] > 0] or [self.working]
        if fitting:
            best = min(fitting, key=lambda i: (errs[i][0], i))
            self.blocks[best].merge(fresh)
            if best != self.working:
                self.events.append((self.num_timesteps, "reused", best))
            self.working = best
            return
        self.blocks_created += 1
        if self.reuse:
            self.blocks.append(fresh)
            self.working = len(self.blocks) - 1
        else:
            self.blocks[self.working] = fresh
        self.events.append((self.num_timesteps, "created", self.working))

    # ------------------------------------------------------------------ control
    def _control_block(self) -> Block:
        return self.provisional_control() if self.provisional is not None else self.blocks[self.working]

    def provisional_control(self) -> Block:
        """While searching, control from the stored block that best predicts the fresh
        transitions so far (the old working block when none predicts any)."""
        errs = self.window_errors() if self.reuse else [(0.0, 1)]
        known = [i for i, (_, n) in enumerate(errs) if n > 0]
        if not known or not self.reuse:
            return self.blocks[self.working]
        return self.blocks[min(known, key=lambda i: (errs[i][0], i))]

    def _model(self, b: Block) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Block ``b``'s empirical model: the expected rewards, the transition probabilities and
        which pairs are known (visited ``min_count`` times)."""
        n = b.counts.sum(axis=2)
        safe = np.maximum(n, 1)
        return b.reward_sum / safe, b.counts / safe[:, :, None], n >= self.min_count

    def _backup(self, b: Block, model: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """One Bellman backup of block ``b``'s empirical model (``model``: :meth:`_model` of it,
        made here if not given) from its current values (and, with interpolation, of its
        interpolated pairs)."""
        exp_r, prob, known_pairs = self._model(b) if model is None else model
        r_opt = self.optimistic_reward if self.optimistic_reward is not None else self.max_reward
        opt = 0.0 if not np.isfinite(r_opt) else r_opt / (1.0 - self.gamma)
        known = backup(exp_r, prob, None, b.values, self.gamma)
        q = np.where(known_pairs, known, opt)
        if self.interpolates:
            use, q_interp = b.interpolated_backup(self.min_count, self.gamma)
            q = np.where(use, q_interp, q)
        return q

    def planned_q(self, block: Block | None = None) -> np.ndarray:
        """Q of ``block`` (the working model by default) after ``planning_sweeps``
        warm-started value-iteration sweeps on its empirical model (made once: the sweeps do not
        change it); the block keeps its values."""
        b = self._control_block() if block is None else block
        model = self._model(b)
        q = self._backup(b, model)
        for _ in range(self.planning_sweeps - 1):
            b.values = q.max(axis=1)
            q = self._backup(b, model)
        b.values = q.max(axis=1)
        return q

    def select_action(self, state: int) -> int:
        """The evaluation function: exploration over the working model's planned Q."""
        q = self.planned_q()
        return self.exploration.select(q[state].tolist(), self.num_timesteps, self.rng)

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[Any, None]:
        """``(action, None)``: the working model's greedy action (one backup from its stored
        values, lowest index among ties; nothing changes) when deterministic, else the
        exploration policy's (which plans and draws)."""
        s = self._checked_index(observation)
        if deterministic:
            a = int(np.argmax(self._backup(self._control_block())[s]))
        else:
            a = self.select_action(s)
        return a + self._act_indexer.starts[0], None

    def _checked_index(self, obs: Any) -> int:
        s = self._obs_indexer(obs)
        if not 0 <= s < self.n_states:
            raise ConfigError(f"{type(self).__name__}: observation {obs!r} is outside the observation space")
        return s

    def update(
        self, obs: Any, action: Any, reward: float, next_obs: Any, terminated: bool = False, truncated: bool = False
    ) -> int:
        """Learn from one transition; returns the working block afterwards.  The flags are
        accepted for the contract's signature (the model is of the plant, episodes do not
        matter to it); advances ``num_timesteps`` by one, as a step of ``learn()`` does."""
        a = int(action) - self._act_indexer.starts[0]
        if not 0 <= a < self.n_actions:
            raise ConfigError(f"{type(self).__name__}.update: action {action!r} is outside Discrete({self.n_actions})")
        self.observe(self._checked_index(obs), a, float(reward), self._checked_index(next_obs))
        self.num_timesteps += 1
        return self.working

    # ------------------------------------------------------------------ learning
    def _transition(self) -> tuple[Any, Any, float, bool, bool, Any]:
        s = self._state
        assert s is not None
        a = self.select_action(s)
        obs2, r, term, trunc, info = self.env.step(a + self._act_indexer.starts[0])
        s2 = self._obs_indexer(obs2)
        self.observe(s, a, float(r), s2)
        self._state = s2
        return obs2, a, float(r), bool(term), bool(trunc), info

    def _needs_reset(self) -> bool:
        return self._state is None

    def _enter(self, obs: Any) -> None:
        self._state = self._obs_indexer(obs)

    def _leave(self) -> None:
        self._state = None

    # ------------------------------------------------------------------ persistence
    def get_parameters(self) -> dict[str, Any]:
        """The constructor arguments as JSON-ready values."""
        return {
            "gamma": self.gamma,
            "exploration": self.exploration.to_dict(),
            "window": self.window,
            "threshold": self.threshold,
            "min_count": self.min_count,
            "min_evidence": self.min_evidence,
            "max_blocks": self.max_blocks,
            "reuse": self.reuse,
            "planning_sweeps": self.planning_sweeps,
            "optimistic_reward": self.optimistic_reward,
            "interpolation_tolerance": self.interpolation_tolerance,
            "n_states": self.n_states,
            "n_actions": self.n_actions,
        }

    def _state_entries(self) -> dict[str, Any]:
        return {
            "state": self._state, "working": self.working, "searching": self.provisional is not None,
            "events": [list(e) for e in self.events], "blocks_created": self.blocks_created,
            "max_reward": None if not np.isfinite(self.max_reward) else self.max_reward, "pruned": self.pruned,
        }  # fmt: skip

    saved_arrays: ClassVar[dict[str, SavedArray]] = {  # K: the blocks saved (the database and a provisional one)
        "counts": SavedArray("int64", ("K", "S", "A", "S"), "counts"),
        "reward_sum": SavedArray("float64", ("K", "S", "A"), "finite"),
        "values": SavedArray("float64", ("K", "S"), "finite"),
        "recent": SavedArray("float64", (-1, 4), "finite"),  # the window: s, a, r, s' rows
    }

    def saved_sizes(self) -> dict[str, int]:
        return {"S": self.n_states, "A": self.n_actions}

    def saved_entries(self) -> dict[str, Spec]:
        """The current state, the working block, whether a provisional block is searched,
        the block events ``[timestep, "created" or "reused", block]``, the counters and the
        largest reward seen (``None``: none yet)."""
        event = Items((COUNT, one_of("created", "reused"), COUNT))
        return {"state": Maybe(Int(0, self.n_states - 1)), "working": COUNT, "searching": Flag(),
                "events": Seq(event, max_length=MAX_EVENTS), "blocks_created": Int(1), "max_reward": Maybe(FINITE),
                "pruned": COUNT}  # fmt: skip

    def _state_arrays(self) -> dict[str, np.ndarray]:
        blocks = self.blocks + ([self.provisional] if self.provisional is not None else [])
        return {
            "counts": np.stack([b.counts for b in blocks]),
            "reward_sum": np.stack([b.reward_sum for b in blocks]),
            "values": np.stack([b.values for b in blocks]),
            "recent": np.asarray([list(t) for t in self.recent], dtype=np.float64).reshape(-1, 4),
        }

    @classmethod
    def _rebuild(
        cls, chk: Loaded, params: dict[str, Any], arrays: dict[str, np.ndarray], seed: int, env: Any, version: int,
        **build: Any,
    ) -> Any:
        n_s = chk.integer("parameters.n_states", params.pop("n_states", None), 1)
        n_a = chk.integer("parameters.n_actions", params.pop("n_actions", None), 1)
        chk.cells("a model's instance counts", n_s, n_a, n_s)
        sizes: dict[str, Any] = {} if env is not None else {"n_states": n_s, "n_actions": n_a}
        return chk.build(lambda: cls(env, seed=seed, **params, **sizes, **build), cls.__name__)

    def _restore_state(self, chk: Loaded, st: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        """The database, the window, the events and the current state, every index checked."""
        get = lambda key: chk.entry(st, key, "state.")  # noqa: E731
        n_s, n_a = self.n_states, self.n_actions
        counts, rsum, vals = arrays["counts"], arrays["reward_sum"], arrays["values"]  # checked: saved_arrays
        k = counts.shape[0]
        searching = get("searching")  # the entries are checked against saved_entries, their relations here
        stored = k - int(searching)
        limit = self.max_blocks if self.max_blocks is not None else k
        if not 1 <= stored <= limit:
            raise chk.fail(f"holds {k} blocks (searching: {searching}); the database holds 1 to {limit}")
        working = chk.index("state.working", get("working"), stored)
        recent = arrays["recent"]
        if recent.shape[0] > self.window or not np.array_equal(recent[:, [0, 1, 3]], np.round(recent[:, [0, 1, 3]])):
            raise chk.fail(f"recent holds {recent.shape[0]} rows (window {self.window}) or non-integral indices")
        for col, n, what in ((0, n_s, "state"), (1, n_a, "action"), (3, n_s, "next state")):
            chk.within(f"recent ({what} column)", recent[:, col], 0, n - 1)
        events = get("events")
        for i, e in enumerate(events):
            chk.integer(f"state.events[{i}][2]", e[2], 0, k)
        blocks_created = get("blocks_created")
        max_reward = -np.inf if get("max_reward") is None else get("max_reward")
        current = get("state")
        pruned = get("pruned")
        blocks = []
        for i in range(k):
            b = self._new_block()
            b.restore(counts[i], rsum[i], vals[i])
            blocks.append(b)
        self.provisional = blocks.pop() if searching else None
        self.blocks = blocks
        self.working = int(working or 0)
        self.recent.clear()
        for row in recent:
            self.recent.append((int(row[0]), int(row[1]), float(row[2]), int(row[3])))
        self.events = [(int(t), str(kind), int(i)) for t, kind, i in events]
        self.blocks_created = blocks_created
        self.max_reward = max_reward
        self.pruned = pruned
        self._state = None if env is None else current

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(n_states={self.n_states}, n_actions={self.n_actions}, "
            f"blocks={len(self.blocks)}, working={self.working}, num_timesteps={self.num_timesteps})"
        )

