"""The shared core of the tabular TD learners (RL survey §3, Costello 2007 §3.1).

A behaviour is ``(x, u, e)``: internal state ``x`` (the Q-table and the visit counts), an
update function ``u`` and an evaluation function ``e`` (action selection, from
:mod:`fuzzyrl.agents.exploration`).  Algorithms differ only in the value they bootstrap
from at the next state:

    Q(s,a) ← Q(s,a) + α [r + γ·B(s', a') − Q(s,a)]

with ``B = max_a' Q(s',a')`` for Q-learning, ``Q(s',a')`` for Sarsa and ``Σ π(a'|s') Q(s',a')``
for Expected Sarsa; terminal transitions bootstrap from nothing; truncated ones do.  Each
learner names its algorithm (``algorithm``); the arithmetic is written once, compiled
(:func:`fuzzyrl.agents.compiled.tabular.td_learn`), and :meth:`TabularAgent.update` calls it as the
compiled loops do.  A subclass may still write ``_bootstrap`` (``B``) or ``_update_index``
in Python: :meth:`update` and the per-step loop then use it, and the compiled loops refuse
it (``learn(fast_path=True)`` says so, naming the method).

The user's shape is the learner contract (:mod:`fuzzyrl.agents.contract`, Stable-Baselines3's
shape): ``Agent(env, ...)``, ``learn(total_timesteps, callback, progress_bar)``,
``predict(obs, deterministic)``, ``update`` (the "td" family), ``save``/``load``,
``set_env``/``get_env``.  The loop ``learn`` runs is chosen by :mod:`fuzzyrl.training.loops`
(the compiled world loop on a built-in tabular world without a callback); every loop gives
the same numbers for the same seed.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.agents.compiled import tabular as fast
from fuzzyrl.agents.exploration import Exploration, make_exploration, select_from
from fuzzyrl.agents.inputs import DiscreteIndexer, discrete_indexer
from fuzzyrl.agents.step_size import StepSize, VisitCountStepSize, make_step_size
from fuzzyrl.agents.tabular_state import TabularState
from fuzzyrl.errors import ConfigError
from fuzzyrl.training import loops
from fuzzyrl.training.callbacks import BaseCallback
from fuzzyrl.training.interaction import CompiledLoopAgent

#: the pieces of the update a subclass may write in Python (then run per step only)
UPDATE_HOOKS: tuple[str, ...] = ("_bootstrap", "_update_index")


def finite_indexers(
    env: Any, n_states: int | None, n_actions: int | None, where: str
) -> tuple[DiscreteIndexer, DiscreteIndexer]:
    """The observation and action indexers of ``env`` (or of the given sizes)."""
    if env is None:
        if n_states is None or n_actions is None:
            raise ConfigError(f"{where}: give an env, or both n_states and n_actions")
        n_s = v.check_int("n_states", n_states, 1, where=where)
        n_a = v.check_int("n_actions", n_actions, 1, where=where)
        return DiscreteIndexer(n_s, (0,), (n_s,)), DiscreteIndexer(n_a, (0,), (n_a,))
    obs = discrete_indexer(env.observation_space, "observation", where)
    from gymnasium import spaces

    if not isinstance(env.action_space, spaces.Discrete):
        raise ConfigError(
            f"{where}: the action space {env.action_space} is not Discrete; tabular learners "
            "need a Discrete action space"
        )
    return obs, discrete_indexer(env.action_space, "action", where)


class FiniteSpaces:
    """The spaces of a learner over finite observations and Discrete actions (held as
    ``_obs_indexer`` / ``_act_indexer``): what it refuses, and an env that does not match."""

    _obs_indexer: DiscreteIndexer
    _act_indexer: DiscreteIndexer

    @classmethod
    def _space_refusal(cls, observation_space: Any, action_space: Any) -> str | None:
        return finite_space_refusal(observation_space, action_space)

    def _env_mismatch(self, env: Any) -> str | None:
        obs, act = finite_indexers(env, None, None, type(self).__name__)
        if (obs, act) != (self._obs_indexer, self._act_indexer):
            return (f"the env's spaces {env.observation_space} / {env.action_space} are not the "
                    f"{self.n_states} states × {self.n_actions} actions this learner was built for")
        return None

    @property
    def n_states(self) -> int:
        return self._obs_indexer.size

    @property
    def n_actions(self) -> int:
        return self._act_indexer.size


class TabularAgent(FiniteSpaces, CompiledLoopAgent, TabularState):
    """Base class of the tabular TD learners; see the module docstring.

    Args:
        env: a Gymnasium env with finite observation and Discrete action spaces, or ``None``
            when ``n_states`` and ``n_actions`` are given (drive it with :meth:`update`).
        alpha: step size: a float in (0, 1], a schedule, ``"1/n"`` or a step-size object.
        gamma: discount factor in [0, 1].
        exploration: ``EpsilonGreedy(...)``, ``Boltzmann(...)``, ``"greedy"`` or a float ε.
        q_init: initial value of every Q(s, a).
        seed: seeds the agent's generator and (for ``learn``) the env's first reset.
    """

    name: ClassVar[str] = "tabular"
    family: ClassVar[str] = "td"
    loop_family: ClassVar[str] = "tabular_td"
    accepts: ClassVar[str] = (
        "finite observations (Discrete, MultiDiscrete, Tuple of Discrete) and Discrete actions"
    )
    algorithm: ClassVar[int] = -1
    on_policy: ClassVar[bool] = False
    #: the :data:`UPDATE_HOOKS` this class or a base below the built-in learners writes in Python
    python_hooks: ClassVar[tuple[str, ...]] = ()
    _spaces = staticmethod(finite_indexers)

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        own = tuple(h for h in UPDATE_HOOKS if h in cls.__dict__)
        cls.python_hooks = tuple(dict.fromkeys(cls.python_hooks + own))

    def __init__(
        self,
        env: Any = None,
        alpha: Any = 0.1,
        gamma: float = 0.99,
        exploration: Any = 0.1,
        q_init: float = 0.0,
        seed: int | None = None,
        n_states: int | None = None,
        n_actions: int | None = None,
    ) -> None:
        where = type(self).__name__
        self._init_interaction(env, seed, where)
        self._obs_indexer, self._act_indexer = finite_indexers(env, n_states, n_actions, where)
        self.alpha: StepSize = make_step_size(alpha, where)
        self.gamma = v.check_range("gamma", gamma, 0.0, 1.0, where=where)
        self.exploration: Exploration = make_exploration(exploration, where)
        self.q_init = v.as_finite_float("q_init", q_init, where)
        n_s, n_a = self._obs_indexer.size, self._act_indexer.size
        self.q_table = np.full((n_s, n_a), self.q_init, dtype=np.float64)
        self.visits = np.zeros((n_s, n_a), dtype=np.int64)
        self._state: int | None = None  # current state index during learn(), None before reset
        self._pending: int = -1  # Sarsa's already chosen next action
        self._loop: Any = None  # the loop (and world) of the learn() call in progress
        self._packed: tuple[tuple[Any, ...], np.ndarray] | None = None  # see _packed_now()

    def obs_index(self, obs: Any) -> int:
        """The learner's state index of an observation (the input function I)."""
        return self._obs_indexer(obs)

    # ------------------------------------------------------------------ behaviour
    def select_action(self, state: int, t: int | None = None) -> int:
        """The exploration policy's action at state index ``state`` (draws from ``self.rng``)."""
        e = self.exploration
        self._contiguous()
        return select_from(self.q_table, state, e.code, e.param(self.num_timesteps if t is None else t), e.tie,
                           self.rng)  # fmt: skip

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[Any, None]:
        """``(action, None)`` like Stable-Baselines3.  Deterministic: the greedy action, lowest
        index among ties (no random draw); otherwise the exploration policy's choice.  A batch
        of observations (array of shape (n,) for Discrete obs) gives an array of actions."""
        obs = np.asarray(observation)
        if obs.ndim > (0 if len(self._obs_indexer.radices) == 1 else 1):
            return np.asarray([self._act(self._checked_index(o), deterministic) for o in obs], dtype=np.int64), None
        return self._act(self._checked_index(observation), deterministic), None

    def _act(self, s: int, deterministic: bool) -> int:
        a = int(np.argmax(self.q_table[s])) if deterministic else self.select_action(s)
        return a + self._act_indexer.starts[0]

    def _checked_index(self, obs: Any) -> int:
        index = self._obs_indexer
        s = int(obs) - index.starts[0] if len(index.radices) == 1 else index(obs)
        if not 0 <= s < index.size:
            raise ConfigError(f"{type(self).__name__}: observation {obs!r} is outside the observation space")
        return s

    def update(
        self, obs: Any, action: Any, reward: float, next_obs: Any, terminated: bool, truncated: bool = False,
        next_action: Any = None,
    ) -> float:  # fmt: skip
        """One TD update from a transition; returns the TD error.  ``next_action`` is the action
        the behaviour will take at ``next_obs`` (required by Sarsa unless terminated).  Advances
        ``num_timesteps`` by one, as a step of ``learn()`` does (schedules read it)."""
        s, s2 = self._checked_index(obs), self._checked_index(next_obs)
        start, where = self._act_indexer.starts[0], f"{type(self).__name__}.update"
        a = int(action) - start
        if not 0 <= a < self._act_indexer.size:
            raise ConfigError(f"{where}: action {action!r} is outside Discrete({self.n_actions})")
        if next_action is None and self.on_policy and not terminated:
            raise ConfigError(f"{where}: next_action is required unless terminated=True "
                              "(Sarsa bootstraps from Q(s', a'))")  # fmt: skip
        a2 = None if next_action is None else int(next_action) - start
        td = self._update_index(s, a, float(reward), s2, bool(terminated), a2)
        self.num_timesteps += 1  # one learning step, as in learn()
        return td

    def _update_index(self, s: int, a: int, r: float, s2: int, terminated: bool, next_action: int | None) -> float:
        """The compiled TD update (:func:`fuzzyrl.agents.compiled.tabular.update_step`), or, when a subclass
        writes ``_bootstrap``, the target from it and the compiled step towards it."""
        p, t = self._packed_now(), self.num_timesteps
        if "_bootstrap" in self.python_hooks:
            target = r if terminated else r + self.gamma * self._bootstrap(s2, next_action)
            return float(fast.apply_target(self.q_table, self.visits, p, s, a, target, t))
        a2 = -1 if next_action is None else next_action
        td = fast.update_step(self.q_table, self.visits, p, self.algorithm, self.exploration.code, s, a, r, s2, a2,
                              terminated, t)  # fmt: skip
        self._set_rho_value(float(p[fast.P_RHO]))
        return float(td)

    def _bootstrap(self, s2: int, next_action: int | None) -> float:
        """B(s', a') of this learner's algorithm (compiled; a subclass may write its own)."""
        a2 = -1 if next_action is None else next_action
        return float(fast.bootstrap_value(self.q_table, self._packed_now(), self.algorithm, self.exploration.code,
                                          s2, a2, self.num_timesteps))  # fmt: skip

    def _contiguous(self) -> None:
        """The tables C-contiguous, of the compiled code's types (a user may have replaced them)."""
        if not (self.q_table.flags.c_contiguous and self.q_table.dtype == np.float64):
            self.q_table = np.ascontiguousarray(self.q_table, dtype=np.float64)
        if not (self.visits.flags.c_contiguous and self.visits.dtype == np.int64):
            self.visits = np.ascontiguousarray(self.visits, dtype=np.int64)

    # ------------------------------------------------------------------ the packed form
    def packed_parameters(self) -> np.ndarray:
        """The hyperparameters packed as the compiled kernels read them (the ``P_*`` layout of
        :func:`fuzzyrl.agents.compiled.tabular.pack_parameters`: exploration and step-size
        schedules, γ, ρ and its schedule, the tie-break), for a loop of your own over
        :func:`~fuzzyrl.agents.compiled.tabular.draw_choice` and ``update_step``; a new array
        each call."""
        alpha_kind = 1 if isinstance(self.alpha, VisitCountStepSize) else 0
        return fast.pack_parameters(self.exploration.params(), alpha_kind, self.alpha.params(), self._rho_params(),
                                    self.gamma, self._rho_value(), self.exploration.tie)  # fmt: skip

    def _packed_now(self) -> np.ndarray:
        """:meth:`packed_parameters`, kept while the hyperparameters stay equal (ρ refreshed)."""
        self._contiguous()
        key = (self.alpha, self.exploration, self.gamma, *self._rho_key())
        old = self._packed
        if old is None or old[0] != key:
            old = self._packed = key, self.packed_parameters()
        p = old[1]
        p[fast.P_RHO] = self._rho_value()
        return p

    # Average-reward learners keep ρ; the others carry nothing here.
    def _rho_value(self) -> float:
        return 0.0

    def _set_rho_value(self, value: float) -> None:
        pass

    def _rho_params(self) -> np.ndarray:
        return np.zeros(5)

    def _rho_key(self) -> tuple[Any, ...]:
        return ()

    # ------------------------------------------------------------------ learning (see fuzzyrl.training.loops)
    def _pick_path(self, cb: BaseCallback | None, fast_path: bool | None) -> None:
        self._loop = loops.pick(self, cb, fast_path)

    def _learn_chunk(self, n_steps: int, max_episodes: int, cb: BaseCallback | None) -> bool:
        loop, world = self._loop if self._loop is not None else loops.pick(self, cb, None)
        return loop.run(self, n_steps, max_episodes, cb, world)

    def _needs_reset(self) -> bool:
        return self._state is None

    def _enter(self, obs: Any) -> None:
        self._state = self._obs_indexer(obs)
        self._pending = -1

    def _leave(self) -> None:
        self._state, self._pending = None, -1

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(n_states={self.n_states}, n_actions={self.n_actions}, "
            f"gamma={self.gamma}, num_timesteps={self.num_timesteps})"
        )


def finite_space_refusal(observation_space: Any, action_space: Any) -> str | None:
    """Why a tabular learner cannot use these spaces (``None``: it can): the observations
    must have a finite flat index, the actions must be Discrete."""
    from gymnasium import spaces

    try:
        discrete_indexer(observation_space, "observation", "")
    except ConfigError:
        return f"the observation space {observation_space} is not finite"
    if not isinstance(action_space, spaces.Discrete):
        return f"the action space {action_space} is not Discrete"
    return None
