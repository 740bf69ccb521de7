"""The shared core of the tabular TD learners (RL survey §3, Costello 2007 §3.1).

A behaviour is ``(x, u, e)``: internal state ``x`` (the Q-table and the visit counts), an
update function ``u`` and an evaluation function ``e`` (action selection, from
:mod:`fuzzyrl.agents.exploration`).  Algorithms differ only in the value they bootstrap
from at the next state; each is a small subclass overriding :meth:`TabularAgent._bootstrap`:

    Q(s,a) ← Q(s,a) + α [r + γ·B(s', a') − Q(s,a)]

with ``B = max_a' Q(s',a')`` for Q-learning, ``Q(s',a')`` for Sarsa and ``Σ π(a'|s') Q(s',a')``
for Expected Sarsa; terminal transitions bootstrap from nothing; truncated ones do.

The user's shape is the learner contract (:mod:`fuzzyrl.agents.contract`, Stable-Baselines3's
shape): ``Agent(env, ...)``, ``learn(total_timesteps, callback, progress_bar)``,
``predict(obs, deterministic)``, ``update`` (the "td" family), ``save``/``load`` (the one
template of :mod:`fuzzyrl.persistence.learners`), ``set_env``/``get_env``.  ``learn`` takes the
compiled path of :mod:`fuzzyrl.agents.compiled.tabular` when the env is a built-in tabular world and no
callback is given; both paths give the same numbers for the same seed.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.agents.compiled import tabular as fast
from fuzzyrl.agents.exploration import Exploration, make_exploration
from fuzzyrl.agents.inputs import DiscreteIndexer, discrete_indexer
from fuzzyrl.agents.step_size import StepSize, VisitCountStepSize, make_step_size
from fuzzyrl.envs.state_checks import Int, Maybe, Record, Spec
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.learners import Persistent
from fuzzyrl.persistence.loadcheck import Loaded, SavedArray
from fuzzyrl.training.callbacks import BaseCallback
from fuzzyrl.training.interaction import CompiledLoopAgent
from fuzzyrl.training.streams import UniformBlock


def _defined_in(cls: type, name: str) -> type:
    """The class of ``cls``'s MRO whose body defines ``name``."""
    return next(c for c in cls.__mro__ if name in c.__dict__)


class FiniteSpaces:
    """The spaces of a learner over finite observations and Discrete actions (held as
    ``_obs_indexer`` / ``_act_indexer``): what it refuses, and an env that does not match."""

    _obs_indexer: DiscreteIndexer
    _act_indexer: DiscreteIndexer

    @classmethod
    def _space_refusal(cls, observation_space: Any, action_space: Any) -> str | None:
        return finite_space_refusal(observation_space, action_space)

    def _env_mismatch(self, env: Any) -> str | None:
        obs, act = TabularAgent._spaces(env, None, None, type(self).__name__)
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


class TabularAgent(FiniteSpaces, CompiledLoopAgent, Persistent):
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
    accepts: ClassVar[str] = (
        "finite observations (Discrete, MultiDiscrete, Tuple of Discrete) and Discrete actions"
    )
    saved_arrays: ClassVar[dict[str, SavedArray]] = {
        "q_table": SavedArray("float64", ("S", "A"), "finite"),
        "visits": SavedArray("int64", ("S", "A"), "counts"),
    }
    algorithm: ClassVar[int] = -1
    on_policy: ClassVar[bool] = False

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
        self._obs_indexer, self._act_indexer = self._spaces(env, n_states, n_actions, where)
        self.alpha: StepSize = make_step_size(alpha, where)
        self.gamma = v.check_range("gamma", gamma, 0.0, 1.0, where=where)
        self.exploration: Exploration = make_exploration(exploration, where)
        self.q_init = v.as_finite_float("q_init", q_init, where)
        n_s, n_a = self._obs_indexer.size, self._act_indexer.size
        self.q_table = np.full((n_s, n_a), self.q_init, dtype=np.float64)
        self.visits = np.zeros((n_s, n_a), dtype=np.int64)
        self._state: int | None = None  # current state index during learn(), None before reset
        self._pending: int = -1  # Sarsa's already chosen next action
        self._world: Any = None  # the compiled world of the learn() call in progress
        self._views: tuple[Any, Any, Any, Any] = (None, None, None, None)  # see _flat()

    # ------------------------------------------------------------------ spaces
    @staticmethod
    def _spaces(
        env: Any, n_states: int | None, n_actions: int | None, where: str
    ) -> tuple[DiscreteIndexer, DiscreteIndexer]:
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


    def obs_index(self, obs: Any) -> int:
        """The learner's state index of an observation (the input function I)."""
        return self._obs_indexer(obs)

    # ------------------------------------------------------------------ behaviour
    def _bootstrap(self, s2: int, next_action: int | None) -> float:
        raise NotImplementedError

    def select_action(self, state: int, t: int | None = None) -> int:
        """The exploration policy's action at state index ``state`` (draws from ``self.rng``)."""
        tt = self.num_timesteps if t is None else t
        return self.exploration.select(self._row(state), tt, self.rng)

    def _flat(self) -> tuple[Any, Any]:
        """Flat views of ``q_table`` and ``visits`` sharing their memory: reading and writing
        one element through them costs a fraction of NumPy's scalar indexing, and gives the
        same Python floats and ints.  Rebuilt when the arrays are replaced."""
        q, vis, qf, vf = self._views
        if q is not self.q_table or vis is not self.visits:
            if not (self.q_table.flags.c_contiguous and self.q_table.dtype == np.float64):
                self.q_table = np.ascontiguousarray(self.q_table, dtype=np.float64)
            if not (self.visits.flags.c_contiguous and self.visits.dtype == np.int64):
                self.visits = np.ascontiguousarray(self.visits, dtype=np.int64)
            q, vis = self.q_table, self.visits
            qf, vf = q.reshape(-1).data, vis.reshape(-1).data  # memoryviews of the same memory
            self._views = (q, vis, qf, vf)
        return qf, vf

    def _row(self, s: int) -> list[float]:
        n = self._act_indexer.size
        return self._flat()[0][s * n:(s + 1) * n].tolist()

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[Any, None]:
        """``(action, None)`` like Stable-Baselines3.  Deterministic: the greedy action, lowest
        index among ties (no random draw); otherwise the exploration policy's choice.  A batch
        of observations (array of shape (n,) for Discrete obs) gives an array of actions."""
        if isinstance(observation, int | np.integer) and len(self._obs_indexer.radices) == 1:
            return self._act(self._checked_index(observation), deterministic), None
        obs = np.asarray(observation)
        batch = obs.ndim > (0 if len(self._obs_indexer.radices) == 1 else 1)
        if not batch:
            return self._act(self._checked_index(observation), deterministic), None
        acts = [self._act(self._checked_index(o), deterministic) for o in obs]
        return np.asarray(acts, dtype=np.int64), None

    def _act(self, s: int, deterministic: bool) -> int:
        if deterministic:
            row = self._row(s)
            return row.index(max(row)) + self._act_indexer.starts[0]
        return self.select_action(s) + self._act_indexer.starts[0]

    def _checked_index(self, obs: Any) -> int:
        index = self._obs_indexer
        s = int(obs) - index.starts[0] if len(index.radices) == 1 else index(obs)
        if not 0 <= s < index.size:
            raise ConfigError(f"{type(self).__name__}: observation {obs!r} is outside the observation space")
        return s

    def update(
        self,
        obs: Any,
        action: Any,
        reward: float,
        next_obs: Any,
        terminated: bool,
        truncated: bool = False,
        next_action: Any = None,
    ) -> float:
        """One TD update from a transition; returns the TD error.  ``next_action`` is the action
        the behaviour will take at ``next_obs`` (required by Sarsa unless terminated).  Advances
        ``num_timesteps`` by one, as a step of ``learn()`` does (schedules read it)."""
        s = self._checked_index(obs)
        s2 = self._checked_index(next_obs)
        start = self._act_indexer.starts[0]
        a = int(action) - start
        if not 0 <= a < self._act_indexer.size:
            raise ConfigError(f"{type(self).__name__}.update: action {action!r} is outside Discrete({self.n_actions})")
        a2 = None if next_action is None else int(next_action) - start
        td = self._update_index(s, a, float(reward), s2, bool(terminated), a2)
        self.num_timesteps += 1  # one learning step, as in learn()
        return td

    def _update_index(self, s: int, a: int, r: float, s2: int, terminated: bool, next_action: int | None) -> float:
        qf, vf = self._flat()
        i = s * self._act_indexer.size + a
        n = vf[i] + 1
        vf[i] = n
        alpha = self.alpha.value(self.num_timesteps, n)
        target = r if terminated else r + self.gamma * self._bootstrap(s2, next_action)
        q_sa = qf[i]
        td = target - q_sa
        qf[i] = q_sa + alpha * td
        return td

    # ------------------------------------------------------------------ learning
    def _pick_path(self, cb: BaseCallback | None, fast_path: bool | None) -> None:
        """The compiled loop applies on a built-in tabular world, without a callback, with a
        NumPy generator and a compiled exploration (:meth:`_fast_refusal` says why not)."""
        world = self._compiled_world()
        reason = self._fast_refusal(world, cb)
        use_fast = reason is None if fast_path is None else bool(fast_path)
        if use_fast and reason is not None:
            raise ConfigError(f"{type(self).__name__}.learn: fast_path=True is not possible: {reason}")
        self._world = world if use_fast else None

    def _learn_chunk(self, n_steps: int, max_episodes: int, cb: BaseCallback | None) -> bool:
        if self._world is not None:
            self._learn_fast(n_steps, max_episodes, *self._world)
            return True
        return self._learn_generic(n_steps, max_episodes, cb)

    def _needs_reset(self) -> bool:
        return self._state is None

    def _compiled_world(self) -> Any:
        """``(unwrapped env, time limit)`` when the compiled loop can run ``self.env``, else None."""
        return fast.compiled_world(self.env)

    def _fast_refusal(self, world: Any, cb: BaseCallback | None) -> str | None:
        if world is None:
            return "the env is not a built-in tabular world (or is wrapped by a wrapper that changes its data)"
        if cb is not None:
            return "callbacks run on the per-step path"
        if not isinstance(self.rng, np.random.Generator):
            return "the agent's random stream is scripted (verification mode runs per step)"
        if not self.exploration.compiled:
            return f"the exploration {self.exploration.to_dict()} (the thesis tie-break) runs per step only"
        return None

    def _enter(self, obs: Any) -> None:
        self._state = self._obs_indexer(obs)
        self._pending = -1

    def _leave(self) -> None:
        self._state, self._pending = None, -1

    def _learn_generic(self, n_steps: int, max_episodes: int, cb: BaseCallback | None) -> bool:
        if cb is None and self._compiled_steps():
            return self._learn_steps(n_steps, max_episodes)
        env, on_policy, rng = self.env, self.on_policy, self.rng
        index = self._obs_indexer
        s_off = index.starts[0] if len(index.radices) == 1 else None
        a_off = self._act_indexer.starts[0]
        n_a = self._act_indexer.size
        select, update, qf = self.exploration.select, self._update_index, self._flat()[0]
        s = self._state
        assert s is not None
        episodes = 0
        for _ in range(n_steps):
            if episodes == max_episodes:
                return False
            t = self.num_timesteps
            a = self._pending if self._pending >= 0 else select(qf[s * n_a:(s + 1) * n_a].tolist(), t, rng)
            obs2, r, term, trunc, info = env.step(a + a_off)
            s2 = int(obs2) - s_off if s_off is not None else index(obs2)
            a2 = select(qf[s2 * n_a:(s2 + 1) * n_a].tolist(), t + 1, rng) if on_policy and not term else None
            r = float(r)
            update(s, a, r, s2, bool(term), a2)
            self.num_timesteps = t + 1
            self._ep_return += r
            self._ep_len += 1
            if term or trunc:
                episodes += 1
                self._end_episode(cb)
                obs, _ = env.reset()
                s = index(obs)
                self._reset_obs = obs
                self._pending = -1
            else:
                s = s2
                self._pending = -1 if a2 is None else a2
            self._state = s
            if cb is not None and not self._callback_step(cb, obs2, a, r, info):
                return False
        return True

    def _compiled_steps(self) -> bool:
        """Whether :meth:`_learn_steps` gives this learner's numbers: a NumPy generator, an
        exploration and schedules the compiled code implements, and the update and bootstrap
        of the built-in class that names the algorithm (not a subclass's own)."""
        if not isinstance(self.rng, np.random.Generator) or not self.exploration.compiled:
            return False
        p = self._parameters()
        kinds = [p[fast.P_EXPL], p[fast.P_RHO_STEP]] + ([] if p[fast.P_ALPHA_KIND] == 1 else [p[fast.P_ALPHA]])
        if not all(k in fast.SCHEDULE_KINDS for k in kinds):
            return False
        owner = _defined_in(type(self), "algorithm")
        return _defined_in(type(self), "_bootstrap") is owner and _defined_in(type(self), "_update_index") in (
            TabularAgent, owner)

    def _learn_steps(self, n_steps: int, max_episodes: int) -> bool:
        """:meth:`_learn_generic` without a callback, with the agent's half of each step
        compiled (``fast.choose_step``/``learn_step``: the compiled trainer's choice and update,
        reading the agent's uniforms from a block); the env is stepped by Python as on the
        generic path, any Gymnasium env.  The same numbers as the per-step Python code."""
        env, index = self.env, self._obs_indexer
        s_off = index.starts[0] if len(index.radices) == 1 else None
        a_off = self._act_indexer.starts[0]
        self._flat()  # the tables contiguous, of the kernels' types
        q, vis, p = self.q_table, self.visits, self._parameters()
        assert isinstance(self.rng, np.random.Generator)
        block = UniformBlock(self.rng, min(fast.BLOCK, fast.AGENT_DRAWS * n_steps, fast.AGENT_DRAWS * fast.FIRST_STEPS))
        u = block.draw(block.buf.size)
        upos = np.zeros(1, dtype=np.int64)
        choose, learn = fast.step_entry_points(q, vis, p, u, upos)
        alg, expl = self.algorithm, self.exploration.code
        s, a, t = self._state, self._pending, self.num_timesteps
        assert s is not None
        ep_ret, ep_len = self._ep_return, self._ep_len
        returns, lengths = self.episode_returns, self.episode_lengths
        left = block.buf.size // fast.AGENT_DRAWS  # steps before the block must be looked at
        episodes, last = 0, n_steps - 1
        try:
            for i in range(n_steps):
                if left == 0:
                    u = block.refill(int(upos[0]), fast.BLOCK)
                    upos[0] = 0
                    left = u.size // fast.AGENT_DRAWS
                left -= 1
                if a < 0:
                    a = choose(q, p, u, upos, expl, s, t)
                obs2, r, term, trunc, _ = env.step(a + a_off)
                s2 = int(obs2) - s_off if s_off is not None else index(obs2)
                r, term = float(r), bool(term)
                end = term or bool(trunc)
                a = learn(q, vis, p, u, upos, alg, expl, s, a, r, s2, term, end, t, i != last)
                t += 1
                ep_ret += r
                ep_len += 1
                if end:
                    returns.append(ep_ret)
                    lengths.append(ep_len)
                    ep_ret, ep_len = 0.0, 0
                    episodes += 1
                    obs, _ = env.reset()
                    s = index(obs)
                    if episodes == max_episodes:
                        break
                else:
                    s = s2
        finally:  # the learner's state as the per-step code leaves it, even if the env raised
            block.settle(int(upos[0]))
            self._state, self._pending, self.num_timesteps = s, a if self.on_policy else -1, t
            self._ep_return, self._ep_len = ep_ret, ep_len
            self._set_rho_value(float(p[fast.P_RHO]))
        return episodes != max_episodes

    def _parameters(self) -> np.ndarray:
        """The packed parameters the compiled loops read (``fast.P_*``)."""
        alpha_kind = 1 if isinstance(self.alpha, VisitCountStepSize) else 0
        return fast.pack_parameters(self.exploration.params(), alpha_kind, self.alpha.params(), self._rho_params(),
                                    self.gamma, self._rho_value())

    def _learn_fast(self, n_steps: int, max_episodes: int, world: Any, limit: Any) -> None:
        t = world.tables
        chunk = min(n_steps, fast.BLOCK)  # steps per kernel call at most: bounds the episode buffers
        loop, ep_ret, out_r, out_l, max_steps = self._fast_buffers(chunk, max_episodes, limit)
        p = self._parameters()
        p[fast.P_RETURN] = ep_ret[0]
        # A deterministic world never looks at its outcome draws: its generator only skips ahead.
        det = bool(t.n_out.max() == 1 and t.init_states.size == 1)
        kernel = fast.tabular_kernel(self.algorithm, det)
        env_u = UniformBlock(world.np_random, min(fast.BLOCK, fast.ENV_DRAWS * chunk))
        assert isinstance(self.rng, np.random.Generator)  # _fast_refusal checked it
        agent_u = UniformBlock(self.rng, min(fast.BLOCK, fast.AGENT_DRAWS * chunk))
        upos = np.zeros(2, dtype=np.int64)
        n_done, left = 0, n_steps
        while left > 0 and n_done != max_episodes:  # one block of uniforms per round
            upos[:] = 0
            t0 = int(loop[fast.ST_T])
            m = min(left, chunk)
            done = kernel(
                self.exploration.code, m, self.q_table, self.visits,
                t.n_out, t.next_state, t.cum_prob, t.reward, t.terminal, t.init_states, t.init_cum,
                p, max_steps, loop, env_u.draw(min(env_u.buf.size, fast.ENV_DRAWS * m), not det),
                agent_u.draw(min(agent_u.buf.size, fast.AGENT_DRAWS * m)),
                upos, out_r, out_l, max_episodes - n_done if max_episodes >= 0 else -1,
            )  # fmt: skip
            env_u.settle(int(upos[0]))
            agent_u.settle(int(upos[1]))
            self.episode_returns.extend(out_r[:done].tolist())
            self.episode_lengths.extend(out_l[:done].tolist())
            n_done += done
            left -= int(loop[fast.ST_T]) - t0
        ep_ret[:] = p[fast.P_RETURN], p[fast.P_RHO]
        self._fast_done(0, loop, ep_ret, out_r, out_l, world, limit)

    def _fast_buffers(
        self, n_steps: int, max_episodes: int, limit: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
        """The loop-state vector (see ``fast.ST_*``), the episode return, the output buffers
        and the episode step limit a compiled loop starts from."""
        assert self._state is not None
        loop = np.array([self._state, self._pending, self._ep_len, self.num_timesteps, 0], dtype=np.int64)
        ep_ret = np.array([self._ep_return, self._rho_value()])  # [episode return, ρ]
        max_steps = -1 if limit is None else int(limit._max_episode_steps)
        cap = min(n_steps, max_episodes if max_episodes > 0 else n_steps) + 1
        return loop, ep_ret, np.empty(cap), np.empty(cap, dtype=np.int64), max_steps

    def _fast_done(
        self, n_done: int, loop: np.ndarray, ep_ret: np.ndarray, out_r: np.ndarray, out_l: np.ndarray,
        world: Any, limit: Any,
    ) -> None:  # fmt: skip
        """Take the agent and env state back from a compiled loop's buffers."""
        self.episode_returns.extend(out_r[:n_done].tolist())
        self.episode_lengths.extend(out_l[:n_done].tolist())
        self._state, self._pending, self._ep_len = int(loop[0]), int(loop[1]), int(loop[2])
        self.num_timesteps = int(loop[3])
        self._ep_return = float(ep_ret[0])
        self._set_rho_value(float(ep_ret[1]))
        world.s = self._state  # keep the env object in step with the compiled loop
        if limit is not None:
            limit._elapsed_steps = self._ep_len

    # Average-reward learners keep ρ; the others carry nothing here.
    def _rho_value(self) -> float:
        return 0.0

    def _set_rho_value(self, value: float) -> None:
        pass

    def _rho_params(self) -> np.ndarray:
        return np.zeros(5)

    # ------------------------------------------------------------------ persistence
    def extra_state(self) -> dict[str, Any]:
        """Learner state beyond the tables and counters, JSON numbers (saved as ``state.extra``)."""
        return {}

    def set_extra_state(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`extra_state` returned."""

    def extra_entries(self) -> dict[str, Spec]:
        """The entries of :meth:`extra_state`, declared (see :meth:`saved_entries`)."""
        return {}

    def get_parameters(self) -> dict[str, Any]:
        """The constructor arguments as JSON-ready values (schedules as dicts)."""
        return {
            "alpha": self.alpha.to_dict(),
            "gamma": self.gamma,
            "exploration": self.exploration.to_dict(),
            "q_init": self.q_init,
            "n_states": self.n_states,
            "n_actions": self.n_actions,
        }

    def _state_entries(self) -> dict[str, Any]:
        return {"state": self._state, "pending": self._pending, "extra": self.extra_state()}

    def _state_arrays(self) -> dict[str, np.ndarray]:
        return {"q_table": self.q_table, "visits": self.visits}

    def saved_sizes(self) -> dict[str, int]:
        return {"S": self.n_states, "A": self.n_actions}

    def saved_entries(self) -> dict[str, Spec]:
        """The current state (``None``: between episodes), the pending action (``-1``: none)
        and :meth:`extra_state`."""
        return {"state": Maybe(Int(0, self.n_states - 1)), "pending": Int(-1, self.n_actions - 1),
                "extra": Record(self.extra_entries())}  # fmt: skip

    @classmethod
    def _upgrade_parameters(cls, params: dict[str, Any], version: int) -> dict[str, Any]:
        """Saved parameters in this version's naming (R-learning renamed its step sizes)."""
        return params

    @classmethod
    def _rebuild(
        cls, chk: Loaded, params: dict[str, Any], arrays: dict[str, np.ndarray], seed: int, env: Any, version: int,
        **build: Any,
    ) -> Any:
        params = cls._upgrade_parameters(params, version)
        n_s = chk.integer("parameters.n_states", chk.entry(params, "n_states", "parameters."), 1)
        n_a = chk.integer("parameters.n_actions", chk.entry(params, "n_actions", "parameters."), 1)
        chk.cells("the Q-table", n_s, n_a)
        kwargs = {k: val for k, val in params.items() if k not in ("n_states", "n_actions")}
        sizes = {} if env is not None else {"n_states": n_s, "n_actions": n_a}
        agent = chk.build(lambda: cls(env, seed=seed, **kwargs, **sizes, **build), cls.__name__)
        if agent.q_table.shape != (n_s, n_a):
            raise chk.fail(f"saved for {n_s} states × {n_a} actions, the env has "
                           f"{agent.q_table.shape[0]} × {agent.q_table.shape[1]}")  # fmt: skip
        return agent

    def _restore_state(self, chk: Loaded, state: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        q, visits = arrays["q_table"], arrays["visits"]  # checked against saved_arrays
        current, pending, extra = state["state"], state["pending"], state["extra"]  # checked: saved_entries
        self.q_table[...] = q
        self.visits[...] = visits
        self._state = None if env is None else current
        self._pending = pending if self._state is not None and pending is not None else -1
        try:
            self.set_extra_state(extra)
        except (KeyError, TypeError, ValueError) as exc:
            raise chk.fail(f"the learner's extra state is malformed ({exc})") from None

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
