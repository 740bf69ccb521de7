"""Fuzzy Q-learning (Cherroun & Boumehraz 2012 §III, Table II; Glorennec & Jouffe 1997).

A zero-order Takagi–Sugeno controller whose conclusions are learned.  The premises (input
partitions and rule antecedents) come from a ``fuzzyrl.fuzzy`` system — the shipped
``robot_goal_seeking`` / ``robot_wall_following`` / ``robot_obstacle_avoidance`` rule bases
or any user system.  Each of the m rules gets, for every output o, N candidate conclusions
``a_o[i, j]`` with qualities ``q_o[i, j]`` (eq. 9)::

    if s is S_i then y = a[i,1] with q[i,1]  or  ...  or  y = a[i,N] with q[i,N]

At every step (Table II): the normalized firing strengths ``w_i(s)`` come from the fuzzy
engine's compiled firing kernel; each rule picks a candidate ``c_i`` with the exploration
strategy (ε-greedy by default, ties at random; only rules that fire draw); then

* action (eq. 10)   ``A(s) = Σ_i w_i(s) a[i, c_i]``
* its quality (11)  ``Q(s, A) = Σ_i w_i(s) q[i, c_i]``
* after the step    ``V(s') = Σ_i w_i(s') max_j q[i, j]`` (0 when s' is terminal)
* TD error          ``δ = r + γ V(s') − Q(s, A)``
* update            ``q[i, c_i] += α δ κ w_i(s)``

``κ`` is the credit of the learned rules for the action taken: 1 by default; with
``credit=KEY`` it is ``info[KEY]`` of the step (in ``[0, 1]``; missing: 1).  When the learned
controller's output is only part of the action the env executes — the obstacle-avoidance blend
of Cherroun & Boumehraz 2012 §III.C (:class:`~fuzzyrl.envs.robot.GoalSeekingBlend`) steers with
``f·goal + (1 − f)·learned`` and reports ``info["learned_share"] = 1 − f`` — ``credit=
"learned_share"`` updates the learned rules in proportion to their part in the action: with
``f = 1`` they did not act and learn nothing from that step's reward.  This weighting is
fuzzyrl's (the paper's Table II has none).

With several outputs (steering and velocity) each output has its own candidates, choices
and q table, all updated with the same reward.  After training :meth:`policy_system`
returns a Sugeno system where every rule keeps its best conclusion (``argmax_j q[i, j]``),
ready for :func:`fuzzyrl.fuzzy.write_fcl`.

Candidates (``candidates=``): ``"around"`` (default) — N values centred on the rule's own
conclusion, ``z + spread·k`` for ``k`` in ``0, −1, +1, −2, …`` (N values, ``z`` first, so the
untrained greedy controller — lowest index among tied q — is the rule base itself), clipped
to the output's range, with ``spread`` an eighth of the range unless given: the paper's
"three numeric interpretations per output label"; ``"labels"`` — every rule may take any
of the output's term values ("without prior knowledge", §III.C); or a mapping output →
array ``(N,)`` (the same for all rules) or ``(m, N)``.  Outputs not in ``learn_outputs``
keep the rule base's conclusion (N = 1).
A rule base conclusion that is not a singleton is reduced to where its set peaks.

Observations map to the system's inputs in order, or through ``inputs`` (observation index
per input).  The learner contract (:mod:`fuzzyrl.agents.contract`) is the other learners':
``learn`` (the shared loop of :class:`~fuzzyrl.training.interaction.InteractiveAgent`),
``predict``, ``update`` (the "fuzzy" family: the choices and weights :meth:`act` returned),
``save``/``load`` (the one template, the system saved as FCL text); one seeded generator per
agent.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar, cast

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.agents.compiled import fql as fql_compiled
from fuzzyrl.agents.compiled.fql import Tables, weighted_sum
from fuzzyrl.agents.exploration import Exploration, make_exploration
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.agents.schedules import Schedule, as_schedule, schedule_from_dict
from fuzzyrl.errors import ConfigError, FuzzyRLError, NonFiniteError
from fuzzyrl.fuzzy import FuzzySystem, LinguisticVariable, SugenoSystem, Term, compile_system, load_builtin
from fuzzyrl.fuzzy import membership as _mf
from fuzzyrl.fuzzy.rules import Rule
from fuzzyrl.persistence.learners import Persistent
from fuzzyrl.persistence.loadcheck import Loaded, SavedArray
from fuzzyrl.training.callbacks import BaseCallback
from fuzzyrl.training.interaction import CompiledLoopAgent
from fuzzyrl.training.streams import UniformBlock

__all__ = ["FuzzyQLearning"]

MAX_FCL_CHARS = 4 * 2**20  # the longest FCL text a save file may hold


def _as_system(system: Any, where: str) -> FuzzySystem:
    """A fuzzy system, a builtin rule-base name, or the path of an FCL file with one
    function block (``*.fcl``; an experiment config names its rule base this way)."""
    if isinstance(system, FuzzySystem):
        return system
    if isinstance(system, os.PathLike) or (isinstance(system, str) and system.endswith((".fcl", ".fll"))):
        from fuzzyrl.fuzzy.fll import read_system_file

        try:
            read = read_system_file(Path(system))
        except (FuzzyRLError, OSError) as exc:
            raise ConfigError(f"{where}: system={str(system)!r}: {exc}") from None
        if not isinstance(read, FuzzySystem):
            raise ConfigError(f"{where}: system={str(system)!r} holds {len(read)} function blocks; use a file with one")
        return read
    if isinstance(system, str):
        try:
            return load_builtin(system)
        except ConfigError as exc:
            raise ConfigError(f"{where}: system={system!r}: {exc}") from None
    raise ConfigError(f"{where}: system={system!r} must be a fuzzy system, a builtin rule-base name or an FCL file")


def _term_value(var: LinguisticVariable, term: str, where: str) -> float:
    t = var.term(term)
    if t.shape == "linear":
        raise ConfigError(f"{where}: output {var.name!r} term {term!r} is linear; fuzzy Q-learning "
                          "needs zero-order (constant) conclusions")
    if t.shape == "singleton":
        return float(t.params[0])
    return float(_mf.peak(t.shape, t.params, var.low, var.high))


class FuzzyInputs:
    """The system's premises, compiled once: ``strengths(x)`` writes the raw firing
    strengths of every rule into a preallocated buffer (:func:`fql_compiled.strengths`, the
    compiled loop's own: the engine's ``fire_strengths`` kernel)."""

    def __init__(self, system: FuzzySystem) -> None:
        comp = compile_system(system)
        self.ints, self.floats = comp.ints, comp.floats
        self.lo, self.hi = comp.lo, comp.hi
        self.n_inputs = len(comp.input_names)
        self.n_rules = comp.n_rules
        self._x = np.zeros(self.n_inputs)
        self._mu = np.zeros(comp.n_terms)
        self._stack = np.zeros(comp.stack_depth)
        self._lo, self._hi = np.asarray(self.lo, dtype=np.float64), np.asarray(self.hi, dtype=np.float64)
        self._all = np.arange(self.n_inputs, dtype=np.int64)

    def strengths(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        fql_compiled.strengths(np.ascontiguousarray(x, dtype=np.float64), self._all, self._lo, self._hi, self.ints,
                               self.floats, self._x, self._mu, self._stack, out)
        return out


@register_agent
class FuzzyQLearning(CompiledLoopAgent, Persistent):
    """Fuzzy Q-learning: a zero-order Takagi–Sugeno controller whose rule conclusions are
    chosen by Q-learning (Cherroun & Boumehraz 2012 Table II); see the module docstring.

    Args:
        env: a Gymnasium env whose observations hold the system's inputs and whose action is
            a Box of the system's outputs in order (or ``None``; drive it with :meth:`act` /
            :meth:`update`).
        system: a fuzzy system, a builtin name (default ``"robot_goal_seeking"``) or the
            path of an FCL file (``*.fcl``) with one function block.
        alpha: step size, a float in (0, 1] or a schedule over steps.
        gamma: discount factor in [0, 1].
        exploration: per-rule choice: ``EpsilonGreedy(...)``, ``Boltzmann(...)``,
            ``"greedy"`` or a float ε.
        n_candidates: N for ``candidates="around"``.
        spread: the spacing of ``"around"`` candidates: a float or output → float
            (default: an eighth of each output's range).
        candidates: ``"around"``, ``"labels"`` or output → array (see the module docstring).
        learn_outputs: outputs whose conclusions are learned (default all).
        q_init: initial q (a float), or ``"random"`` for U(0, 0.01) draws.
        inputs: observation index of each system input (default 0, 1, …).
        credit: an info key whose value (in [0, 1]) weights each step's update, e.g.
            ``"learned_share"`` (see the module docstring), or None (full credit).
        seed: seeds the agent's generator and the env's first reset.
    """

    name: ClassVar[str] = "fuzzy_q_learning"
    family: ClassVar[str] = "fuzzy"
    accepts: ClassVar[str] = (
        "Box observations holding the rule base's inputs and a Box action of the rule base's outputs, in order"
    )

    def __init__(
        self,
        env: Any = None,
        system: Any = "robot_goal_seeking",
        alpha: float | Schedule = 0.1,
        gamma: float = 0.9,
        exploration: Any = 0.1,
        n_candidates: int = 3,
        spread: float | Mapping[str, float] | None = None,
        candidates: str | Mapping[str, Any] = "around",
        learn_outputs: Sequence[str] | None = None,
        q_init: float | str = 0.0,
        inputs: Sequence[int] | None = None,
        seed: int | None = None,
        credit: str | None = None,
    ) -> None:
        where = type(self).__name__
        self._init_interaction(env, seed, where)
        self.system = _as_system(system, where)
        self.alpha: Schedule = as_schedule(alpha, "alpha", where)
        self.alpha.check_within("alpha", 0.0, 1.0, where, low_open=True)
        self.gamma = v.check_range("gamma", gamma, 0.0, 1.0, where=where)
        self.exploration: Exploration = make_exploration(exploration, where)
        self.n_candidates = v.check_int("n_candidates", n_candidates, 1, 1000, where=where)
        self.spread = spread
        self.candidates_spec = candidates
        outs = self.system.output_names
        self.learn_outputs = tuple(outs if learn_outputs is None else learn_outputs)
        for o in self.learn_outputs:
            if o not in outs:
                raise ConfigError(f"{where}: learn_outputs names {o!r}; the system's outputs are {', '.join(outs)}")
        if isinstance(q_init, str) and q_init != "random":
            raise ConfigError(f"{where}: q_init={q_init!r}; use a number or 'random'")
        self.q_init: float | str = q_init if isinstance(q_init, str) else v.as_finite_float("q_init", q_init, where)
        if credit is not None and (not isinstance(credit, str) or not credit):
            raise ConfigError(f"{where}: credit={credit!r}; use None or the name of an info key (e.g. 'learned_share')")
        self.credit = credit
        self.fis = FuzzyInputs(self.system)
        self.m = self.fis.n_rules
        self.inputs = self._input_map(inputs, where)
        a = [self._candidates(o, where) for o in outs]  # per output: float64[m, N_o]
        self.concludes = np.array([[any(var == o for var, _ in r.consequents) for r in self.system.rules]
                                   for o in outs], dtype=bool)  # [n_out, m]
        #: the candidates and q tables in the compiled pieces' layout; a[o], q[o] are views
        self.tables = Tables(a, [self._initial_q(x.shape) for x in a])
        self.a, self.q = self.tables.a, self.tables.q
        self._conc = self.concludes.astype(np.float64)
        self._defaults = np.array([0.0 if o.default is None else float(o.default) for o in self.system.outputs])
        self._packed_expl: tuple[Any, np.ndarray | None] | None = None  # (exploration, its packed form)
        self._block: UniformBlock | None = None  # uniforms of the agent's generator for a step's choices
        self._obs: np.ndarray | None = None  # the current observation during learn()
        self._raw_now = np.zeros(self.m)  # its raw firing strengths
        self._fast: Any = None  # the compiled chunk of the learn() call in progress (fql_compiled)
        if env is not None:
            reason = self._env_mismatch(env)
            if reason is not None:
                raise ConfigError(f"{where}: {reason}")

    # ------------------------------------------------------------------ construction
    def _input_map(self, inputs: Sequence[int] | None, where: str) -> np.ndarray:
        n = self.fis.n_inputs
        idx = np.arange(n) if inputs is None else np.asarray([int(i) for i in inputs], dtype=np.int64)
        if idx.shape != (n,) or np.any(idx < 0):
            raise ConfigError(f"{where}: inputs={inputs!r} must give one non-negative observation index for each "
                              f"of the system's {n} inputs ({', '.join(self.system.input_names)})")
        return idx

    @classmethod
    def _space_refusal(cls, observation_space: Any, action_space: Any) -> str | None:
        from gymnasium import spaces

        if not isinstance(observation_space, spaces.Box):
            return f"the observation space {observation_space} is not a Box"
        if not isinstance(action_space, spaces.Box):
            return f"the action space {action_space} is not a Box"
        return None

    def _env_mismatch(self, env: Any) -> str | None:
        obs_space, act_space = env.observation_space, env.action_space
        if int(np.max(self.inputs)) >= int(np.prod(obs_space.shape)):
            return (f"the observation space {obs_space} must be a Box holding the system's inputs at indices "
                    f"{self.inputs.tolist()}")  # fmt: skip
        n_out = len(self.system.outputs)
        if act_space.shape != (n_out,):
            return (f"the action space {act_space} must be a Box of shape ({n_out},): the system's outputs "
                    f"{', '.join(self.system.output_names)}")  # fmt: skip
        return None

    def _candidates(self, output: str, where: str) -> np.ndarray:
        var = self.system.variable(output)
        base = np.full(self.m, var.default)
        for i, r in enumerate(self.system.rules):
            for name, term in r.consequents:
                if name == output:
                    base[i] = _term_value(var, term, f"{where}, rule #{i + 1}")
        if output not in self.learn_outputs:
            return base[:, None].copy()
        spec = self.candidates_spec
        if isinstance(spec, Mapping):
            if output not in spec:
                return base[:, None].copy()
            arr = np.asarray(spec[output], dtype=np.float64)
            if arr.ndim == 1:
                arr = np.tile(arr, (self.m, 1))
            if arr.ndim != 2 or arr.shape[0] != self.m or arr.shape[1] < 1 or not np.all(np.isfinite(arr)):
                raise ConfigError(f"{where}: candidates[{output!r}] must be finite, shape (N,) or ({self.m}, N)")
            return np.ascontiguousarray(arr)
        if spec == "labels":
            vals = np.array([_term_value(var, t.name, where) for t in var.terms])
            return np.tile(vals, (self.m, 1))
        if spec != "around":
            raise ConfigError(f"{where}: candidates={spec!r}; use 'around', 'labels' or a mapping output -> values")
        sp = self.spread
        step = (sp.get(output) if isinstance(sp, Mapping) else sp)
        step = (var.high - var.low) / 8.0 if step is None else v.check_range("spread", step, 0.0, where=where)
        # the rule base's own conclusion first (so the untrained greedy controller is the rule
        # base itself), then the others by distance from it, the lower one first
        grid = step * (np.arange(self.n_candidates) - (self.n_candidates - 1) / 2.0)
        offsets = grid[np.lexsort((grid, np.abs(grid)))]
        return np.clip(base[:, None] + offsets[None, :], var.low, var.high)

    def _initial_q(self, shape: tuple[int, ...]) -> np.ndarray:
        if self.q_init == "random":
            gen = self.rng
            return np.array([[gen.random() * 0.01 for _ in range(shape[1])] for _ in range(shape[0])])
        return np.full(shape, float(self.q_init))

    # ------------------------------------------------------------------ behaviour
    def strengths(self, obs: Any) -> np.ndarray:
        """Raw rule firing strengths at observation ``obs`` (a new ``float64[m]``)."""
        x = np.asarray(obs, dtype=np.float64).reshape(-1)[self.inputs]
        if not np.isfinite(x).all():  # NaN would fire nothing and silently become the default
            raise NonFiniteError(f"step {self.num_timesteps + 1:,}: fuzzy Q-learning's inputs "
                                 f"{np.array2string(x, threshold=8)} from the observation are not finite")
        return self.fis.strengths(x, np.zeros(self.m)).copy()

    def _weights(self, raw: np.ndarray) -> list[np.ndarray]:
        """Normalized strengths per output (rules concluding that output), eq. 10's w_i
        (:func:`fql_compiled.weights`)."""
        w = np.empty((len(self.a), self.m))
        fql_compiled.weights(raw, self._conc, w)
        return list(w)

    def _choose(self, w: np.ndarray, o: int, greedy: bool) -> np.ndarray:
        """One output's choices by the exploration's own ``select`` (scripted streams and
        explorations the compiled pieces do not know)."""
        q = self.q[o]
        c = np.zeros(self.m, dtype=np.int64)
        if q.shape[1] == 1:
            return c
        for i in np.flatnonzero(w > 0.0):
            row = q[i].tolist()
            c[i] = int(np.argmax(q[i])) if greedy else self.exploration.select(row, self.num_timesteps, self.rng)
        return c

    def act(self, obs: Any, deterministic: bool = False) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
        """Eq. 10 at ``obs``: ``(action, choices per output, normalized strengths per output)``.
        ``deterministic`` takes each rule's best candidate (lowest index among ties)."""
        return self._act_raw(self.strengths(obs), deterministic)

    def _act_raw(self, raw: np.ndarray, deterministic: bool) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
        """The compiled loop's pieces (:func:`fql_compiled.choose`, :func:`fql_compiled.action`)
        at one step, reading the agent's uniforms from a block of its generator (left where as
        many ``rng.random()`` calls would leave it)."""
        n_out = len(self.a)
        w = np.empty((n_out, self.m))
        fql_compiled.weights(raw, self._conc, w)
        c = np.zeros((n_out, self.m), dtype=np.int64)
        expl = self._compiled_exploration()
        if deterministic or expl is not None:
            t = self.num_timesteps
            if deterministic:
                fql_compiled.choose(w, self.tables.Q, self.tables.ncand, False, np.zeros(6), t, np.zeros(1), 0, c)
            else:
                block = self._uniforms()
                u = block.draw(block.buf.size)
                block.settle(fql_compiled.choose(w, self.tables.Q, self.tables.ncand, True, expl, t, u, 0, c))
        else:
            for o in range(n_out):
                c[o] = self._choose(w[o], o, False)
        action = np.empty(n_out)
        fql_compiled.action(w, self.tables.A, c, self._defaults, action)
        return action, list(c), list(w)

    def _compiled_exploration(self) -> np.ndarray | None:
        """The exploration packed for :func:`fql_compiled.choose`, or None when it runs by its
        own ``select`` (a scripted stream, an exploration or schedule the pieces do not know)."""
        ex = self.exploration
        if not isinstance(self.rng, np.random.Generator) or not ex.compiled:
            return None
        if self._packed_expl is None or self._packed_expl[0] is not ex:
            kind = ex.params()[0]
            packed = np.zeros(6)
            packed[:5] = ex.params()
            packed[5] = ex.code
            self._packed_expl = (ex, packed if kind in fql_compiled.SCHEDULE_KINDS else None)
        return self._packed_expl[1]

    def _uniforms(self) -> UniformBlock:
        if self._block is None or self._block.rng is not self.rng:
            draws = 2 * self.m * int(np.sum(self.tables.ncand > 1))  # at most two per rule and output
            self._block = UniformBlock(cast(np.random.Generator, self.rng), max(draws, 1))
        return self._block

    def quality(self, w: np.ndarray, c: np.ndarray, o: int = 0) -> float:
        """Eq. 11: ``Σ_i w_i q[i, c_i]`` for output ``o``."""
        return weighted_sum(w, self.q[o][np.arange(self.m), c])

    def value(self, obs: Any) -> list[float]:
        """``V(s) = Σ_i w_i(s) max_j q[i, j]`` per output."""
        ws = self._weights(self.strengths(obs))
        return [weighted_sum(w, self.q[o].max(axis=1)) for o, w in enumerate(ws)]

    def update(self, choices: list[np.ndarray], weights: list[np.ndarray], reward: float, next_obs: Any,
               terminated: bool, truncated: bool = False) -> list[float]:
        """The TD update of Table II steps 9–11 after acting with ``choices`` at strengths
        ``weights`` (from :meth:`act`); returns the TD error per output.  A truncated step
        bootstraps like any other.  Advances ``num_timesteps`` by one, as a step of
        ``learn()`` does."""
        tds = self._update_raw(choices, weights, reward, None if terminated else self.strengths(next_obs))
        self.num_timesteps += 1
        return tds

    def _update_raw(self, choices: list[np.ndarray], weights: list[np.ndarray], reward: float,
                    raw_next: np.ndarray | None, credit: float = 1.0) -> list[float]:
        """:func:`fql_compiled.td_update`, the compiled loop's own."""
        w_next = np.zeros((len(self.a), self.m))
        if raw_next is not None:
            fql_compiled.weights(raw_next, self._conc, w_next)
        tds = np.empty(len(self.a))
        bad = fql_compiled.td_update(self.tables.Q, self.tables.ncand, np.array(weights, dtype=np.float64),
                                     np.array(choices, dtype=np.int64), w_next, raw_next is None, float(reward),
                                     self.gamma, self.alpha.value(self.num_timesteps), credit, tds)
        if bad >= 0:  # refused before it reaches q, which stays loadable
            raise NonFiniteError(f"step {self.num_timesteps + 1:,}: fuzzy Q-learning's TD error for output "
                                 f"{self.system.output_names[bad]!r} is {tds[bad]} (reward {float(reward):.6g}): "
                                 "the rewards' scale overflows the float range")
        return tds.tolist()

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        """``(action, None)`` like Stable-Baselines3; a 2-D batch of observations gives a
        batch of actions."""
        obs = np.asarray(observation, dtype=np.float64)
        if obs.ndim > 1:
            return np.stack([self.act(o, deterministic)[0] for o in obs]), None
        return self.act(obs, deterministic)[0], None

    # ------------------------------------------------------------------ learning
    def _pick_path(self, cb: BaseCallback | None, fast_path: bool | None) -> None:
        """The compiled loop of :mod:`fuzzyrl.agents.compiled.fql` applies on a robot world,
        without a callback or with one that only watches episodes."""
        self._fast = fql_compiled.fast_chunk(self, cb, fast_path, FuzzyQLearning)

    def _learn_chunk(self, n_steps: int, max_episodes: int, cb: BaseCallback | None) -> bool:
        if self._fast is None:
            return super()._learn_chunk(n_steps, max_episodes, cb)
        go_on = bool(self._fast(n_steps, max_episodes))
        self._enter(self._obs)  # the kernel moved the observation on: its strengths
        return go_on

    def _enter(self, obs: Any) -> None:
        self._obs = np.asarray(obs, dtype=np.float64)
        self._raw_now = self.strengths(self._obs)

    def _transition(self) -> tuple[Any, Any, float, bool, bool, Any]:
        action, choices, ws = self._act_raw(self._raw_now, False)
        obs2, r, term, trunc, info = self.env.step(action)
        raw = self.strengths(obs2)
        self._update_raw(choices, ws, float(r), None if term else raw, self._credit_of(info))
        self._obs, self._raw_now = np.asarray(obs2, dtype=np.float64), raw
        return obs2, action, float(r), bool(term), bool(trunc), info

    def _credit_of(self, info: Any) -> float:
        """κ of a step (see the module docstring) from its info."""
        if self.credit is None or not isinstance(info, Mapping) or self.credit not in info:
            return 1.0
        k = float(info[self.credit])
        if not 0.0 <= k <= 1.0:
            raise ConfigError(f"{type(self).__name__}: info[{self.credit!r}] = {k!r} is not a credit in [0, 1]")
        return k

    # ------------------------------------------------------------------ the learned controller
    def best_conclusions(self) -> list[np.ndarray]:
        """Per output, each rule's best candidate value (``argmax_j q[i, j]``, lowest index
        among ties)."""
        rows = np.arange(self.m)
        return [a[rows, q.argmax(axis=1)] for a, q in zip(self.a, self.q, strict=True)]

    def policy_system(self, name: str | None = None) -> SugenoSystem:
        """The learned controller: the premises of :attr:`system`, each rule concluding its
        best candidate (a singleton term per distinct value, named after the rule base's
        label when it keeps that label's value, else ``<label>_<j>``)."""
        best = self.best_conclusions()
        outputs = []
        term_of: list[dict[int, str]] = []
        for o, var in enumerate(self.system.outputs):
            names: dict[float, str] = {}
            per_rule: dict[int, str] = {}
            idx = self.q[o].argmax(axis=1)
            for i, r in enumerate(self.system.rules):
                if not self.concludes[o, i]:
                    continue
                label = next(t for vname, t in r.consequents if vname == var.name)
                val = float(best[o][i])
                if val not in names:
                    keeps = abs(val - _term_value(var, label, "policy_system")) < 1e-12
                    cand = label if keeps else f"{label}_{int(idx[i])}"
                    while cand in names.values():
                        cand = f"{cand}_r{i + 1}"
                    names[val] = cand
                per_rule[i] = names[val]
            lo = min([var.low, *names]) if names else var.low
            hi = max([var.high, *names]) if names else var.high
            terms = tuple(Term(n, "singleton", (val,)) for val, n in sorted(names.items()))
            outputs.append(LinguisticVariable(var.name, lo, hi, terms or var.terms, var.default))
            term_of.append(per_rule)
        rules = []
        for i, r in enumerate(self.system.rules):
            cons = tuple((var.name, term_of[o][i]) for o, var in enumerate(self.system.outputs) if i in term_of[o])
            rules.append(Rule(r.antecedent, cons, r.weight))
        return SugenoSystem(self.system.inputs, tuple(outputs), tuple(rules), name=name or f"{self.system.name}_fql",
                            and_method=self.system.and_method, or_method=self.system.or_method,
                            out_of_range=self.system.out_of_range)

    # ------------------------------------------------------------------ persistence
    def get_parameters(self) -> dict[str, Any]:
        """The constructor arguments as JSON-ready values (the system as FCL text; the
        candidates are saved as arrays)."""
        from fuzzyrl.fuzzy import write_fcl

        return {
            "system_fcl": write_fcl(self.system),
            "alpha": self.alpha.to_dict(),
            "gamma": self.gamma,
            "exploration": self.exploration.to_dict(),
            "learn_outputs": list(self.learn_outputs),
            "q_init": self.q_init,
            "inputs": self.inputs.tolist(),
            "credit": self.credit,
        }

    saved_arrays: ClassVar[dict[str, SavedArray]] = {  # per output k: its candidates and their q-values
        "candidates_{k}": SavedArray(None, ("rules", -1), "finite", each="outputs"),
        "q_{k}": SavedArray(None, ("rules", -1), "finite", each="outputs"),
        "obs": SavedArray(None, None, "finite", optional=True),  # the observation of the step in progress
    }

    def saved_sizes(self) -> dict[str, int]:
        return {"rules": int(self.m), "outputs": len(self.a)}

    def _state_arrays(self) -> dict[str, np.ndarray]:
        arrays: dict[str, np.ndarray] = {}
        for o in range(len(self.a)):
            arrays[f"candidates_{o}"] = self.a[o]
            arrays[f"q_{o}"] = self.q[o]
        if self._obs is not None:
            arrays["obs"] = self._obs
        return arrays

    @classmethod
    def _rebuild(
        cls, chk: Loaded, params: dict[str, Any], arrays: dict[str, np.ndarray], seed: int, env: Any, version: int,
        **build: Any,
    ) -> Any:
        """The system from its saved FCL text (bounded, parsed as untrusted input), the
        candidates from their arrays."""
        from fuzzyrl.fuzzy.fcl import parse_fcl

        get = lambda key: chk.entry(params, key, "parameters.")  # noqa: E731
        text = chk.text("parameters.system_fcl", get("system_fcl"))
        if len(text) > MAX_FCL_CHARS:
            raise chk.fail(f"parameters.system_fcl holds {len(text):,} characters, over the limit of {MAX_FCL_CHARS:,}")
        try:
            system = parse_fcl(text, source=f"{chk.path}: parameters.system_fcl")
        except FuzzyRLError as exc:
            raise chk.fail(f"the saved FCL is refused: {exc}") from None
        if not isinstance(system, FuzzySystem):
            raise chk.fail("the saved FCL holds several function blocks")
        cands = {o.name: chk.finite(f"candidates_{k}", chk.array(arrays, f"candidates_{k}"))
                 for k, o in enumerate(system.outputs)}  # fmt: skip
        alpha = chk.table("parameters.alpha", get("alpha"))
        return chk.build(lambda: cls(env, system=system, alpha=schedule_from_dict(alpha, str(chk.path)),
                                     gamma=get("gamma"), exploration=get("exploration"), candidates=cands,
                                     learn_outputs=get("learn_outputs"), q_init=get("q_init"), inputs=get("inputs"),
                                     seed=seed, credit=params.get("credit"), **build), cls.__name__)  # fmt: skip

    def _restore_state(self, chk: Loaded, state: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        qs = [chk.array(arrays, f"q_{k}", self.a[k].shape) for k in range(len(self.a))]  # finite: saved_arrays
        for k, q in enumerate(qs):
            self.q[k][...] = q  # the table's view: the compiled pieces read the table
        self._obs = None
        if "obs" in arrays and env is not None:
            obs = chk.array(arrays, "obs", env.observation_space.shape)  # finite: saved_arrays
            self._enter(obs)

    def __repr__(self) -> str:
        sizes = ", ".join(f"{o.name}: {a.shape[1]}" for o, a in zip(self.system.outputs, self.a, strict=True))
        return (f"FuzzyQLearning(system={self.system.name!r}, rules={self.m}, candidates=({sizes}), "
                f"gamma={self.gamma}, num_timesteps={self.num_timesteps})")

