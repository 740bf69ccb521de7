"""The interaction loop every learner shares, and the env it acts in.

:class:`InteractiveAgent` owns ``learn()``: the budgets (``total_timesteps``,
``total_episodes``, or both, whichever ends first), the callback protocol, the progress bar,
the step and episode bookkeeping (``num_timesteps``, ``episode_returns``,
``episode_lengths``) and continuing where the last call stopped.  It also owns the env:
the first reset is seeded from the learner's seed, ``set_env``/``get_env`` swap it (a
fresh env, one never reset, is treated as ``set_env`` would: see :func:`env_needs_reset`), and
:meth:`~InteractiveAgent.check_spaces` refuses a world the learner cannot handle, naming
the space and what the learner :attr:`~InteractiveAgent.accepts`.  A learner supplies:

* :meth:`_transition` — one step: choose, act in the env, learn, remember the new current
  observation; returns ``(next_obs, env_action, reward, terminated, truncated, info)``;
* :meth:`_enter` — take the observation of a reset as the current one;
* :meth:`_needs_reset` / :meth:`_leave` — whether there is no current observation / forget it;
* :meth:`_space_refusal` — why a pair of spaces cannot be handled (``None``: they can).

A learner with a compiled loop beside the per-step one (the tabular learners, fuzzy
Q-learning) derives from :class:`CompiledLoopAgent`: its ``learn`` takes ``fast_path``, and
:meth:`CompiledLoopAgent._pick_path` chooses the loop that :meth:`_learn_chunk` then runs; the
rest is shared.
"""

from __future__ import annotations

import functools
import inspect
from typing import Any, ClassVar, Self

import gymnasium as gym
from gymnasium.wrappers import OrderEnforcing

from fuzzyrl import validation as v
from fuzzyrl.errors import ConfigError
from fuzzyrl.policies import RandomStream
from fuzzyrl.training.callbacks import BaseCallback, make_callback, step_locals
from fuzzyrl.training.log import Logger, check_logging
from fuzzyrl.training.progress import run_in_chunks
from fuzzyrl.training.seeding import AgentSeeds, make_seeds

UNLIMITED = 2**62


def vector_env_refusal(env: Any, where: str) -> None:
    """Refuse a Stable-Baselines3 ``VecEnv`` or a Gymnasium ``VectorEnv``: a learner acts in one env."""
    sb3_like = all(callable(getattr(env, m, None)) for m in ("step_async", "step_wait"))
    is_vec = isinstance(env, gym.vector.VectorEnv) or (hasattr(env, "num_envs") and sb3_like)
    if is_vec:
        raise ConfigError(
            f"{where}: env {type(env).__name__} is a vector env ({getattr(env, 'num_envs', '?')} copies); fuzzyrl "
            "learners act in one env: pass a single gymnasium.Env, e.g. gymnasium.make(ID)"
        )


def env_needs_reset(env: Any) -> bool:
    """Whether ``env`` has never been reset, so it cannot continue an episode: an
    ``OrderEnforcing`` wrapper in its chain (``gym.make`` adds one) says it has not been
    reset, or, without one, the unwrapped Gymnasium env has not created its random
    generator yet (``reset`` creates it).  A learner loaded with such an env starts a fresh
    episode instead of stepping an env that is in no state."""
    e = env
    for _ in range(64):  # a wrapper chain, not a cycle
        if isinstance(e, OrderEnforcing):
            return not e.has_reset
        inner = getattr(e, "env", None)
        if inner is None or inner is e:
            break
        e = inner
    base = getattr(env, "unwrapped", None)
    return isinstance(base, gym.Env) and getattr(base, "_np_random", None) is None


def bar_kind(progress_bar: bool, total_timesteps: int | None) -> str | None:
    """What ``progress_bar=True`` counts: steps when a step budget is given, else episodes."""
    if not progress_bar:
        return None
    return "steps" if total_timesteps is not None else "episodes"


class InteractiveAgent:
    """Base of every learner: ``learn()`` over :meth:`_transition` and the env it acts in;
    see the module docstring."""

    name: ClassVar[str] = "interactive"
    family: ClassVar[str] = ""
    accepts: ClassVar[str] = "any Gymnasium env"

    env: Any
    seeds: AgentSeeds
    rng: RandomStream
    num_timesteps: int
    episode_returns: list[float]
    episode_lengths: list[int]
    _ep_return: float
    _ep_len: int
    _env_seeded: bool
    _stop_requested: bool = False  # the callback asked to stop during the last chunk
    _reset_obs: Any = None  # the observation of the last reset (SB3's ``new_obs`` after an episode's end)
    #: ``tensorboard_log=`` and ``verbose=`` of the constructor (:mod:`fuzzyrl.training.log`)
    tensorboard_log: Any = None
    verbose: int = 0
    _logger: Logger | None = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Give every learner's constructor the keyword arguments ``tensorboard_log=None`` and
        ``verbose=0`` (SB3's), checked and applied after the learner's own ``__init__``."""
        super().__init_subclass__(**kwargs)
        init = cls.__dict__.get("__init__")
        if init is None or getattr(init, "_logging_kwargs", False):
            return

        @functools.wraps(init)
        def wrapped(self: Any, *args: Any, tensorboard_log: Any = None, verbose: int = 0, **kw: Any) -> None:
            init(self, *args, **kw)
            self.tensorboard_log, self.verbose = check_logging(tensorboard_log, verbose, type(self).__name__)
            self._logger = None

        sig = inspect.signature(init)
        params = [p for p in sig.parameters.values() if p.kind is not inspect.Parameter.VAR_KEYWORD]
        extra = [inspect.Parameter("tensorboard_log", inspect.Parameter.KEYWORD_ONLY, default=None),
                 inspect.Parameter("verbose", inspect.Parameter.KEYWORD_ONLY, default=0)]  # fmt: skip
        rest = [p for p in sig.parameters.values() if p.kind is inspect.Parameter.VAR_KEYWORD]
        names = {p.name for p in params}
        wrapped.__signature__ = sig.replace(parameters=params + [p for p in extra if p.name not in names] + rest)  # type: ignore[attr-defined]
        wrapped._logging_kwargs = True  # type: ignore[attr-defined]
        cls.__init__ = wrapped  # type: ignore[method-assign]

    @property
    def logger(self) -> Logger:
        """SB3's ``model.logger``: ``record(key, value)`` / ``dump(step)`` (see :mod:`fuzzyrl.training.log`)."""
        if self._logger is None:
            self._logger = Logger(self.tensorboard_log, self.verbose, type(self).__name__)
        return self._logger

    def _init_interaction(self, env: Any, seed: int | None, where: str) -> None:
        """The state every learner starts from: the env (checked against :attr:`accepts`),
        the seeds and the agent's generator, the counters and the loop position."""
        if env is not None:
            vector_env_refusal(env, where)
            self.check_spaces(env.observation_space, env.action_space, where)
        self.env = env
        self.seeds = make_seeds(seed, where)
        self.rng = self.seeds.agent_generator()
        self.num_timesteps = 0
        self.episode_returns = []
        self.episode_lengths = []
        self._ep_return = 0.0
        self._ep_len = 0
        self._env_seeded = False

    # ------------------------------------------------------------------ the world
    @classmethod
    def check_spaces(cls, observation_space: Any, action_space: Any, where: str | None = None) -> None:
        """Raise a ConfigError naming the learner, the space and what it accepts when it
        cannot learn with these spaces (the experiment runner calls this when a config is read)."""
        reason = cls._space_refusal(observation_space, action_space)
        if reason is not None:
            raise ConfigError(f"{where or cls.__name__}: {cls.name} cannot learn here: {reason}; "
                              f"{cls.name} accepts {cls.accepts}")  # fmt: skip

    @classmethod
    def _space_refusal(cls, observation_space: Any, action_space: Any) -> str | None:
        return None

    def get_env(self) -> Any:
        """The env ``learn()`` acts in (``None`` when driven by :meth:`update` only)."""
        return self.env

    def set_env(self, env: Any) -> None:
        """Act in ``env`` from now on.  Its spaces must be the ones the learner was built for
        (a ConfigError says which differs).  The episode in progress is dropped, and the next
        ``learn()`` starts with a reset of ``env`` seeded from the learner's seed."""
        if env is not None:
            where = f"{type(self).__name__}.set_env"
            vector_env_refusal(env, where)
            self.check_spaces(env.observation_space, env.action_space, where)
            reason = self._env_mismatch(env)
            if reason is not None:
                raise ConfigError(f"{where}: {reason}")
        self.env = env
        self._drop_episode()

    def _drop_episode(self) -> None:
        """Forget the episode in progress; the next reset is seeded from the learner's seed."""
        self._leave()
        self._env_seeded = False
        self._ep_return, self._ep_len = 0.0, 0

    def _env_mismatch(self, env: Any) -> str | None:
        """Why ``env`` differs from the env the learner was built for (``None``: it does not)."""
        return None

    # ------------------------------------------------------------------ learning
    def learn(
        self,
        total_timesteps: int | None = None,
        callback: Any = None,
        progress_bar: bool = False,
        *,
        total_episodes: int | None = None,
    ) -> Any:
        """Interact with ``self.env`` for ``total_timesteps`` steps, learning after each;
        ``total_episodes`` stops earlier, when that many episodes have ended in this call.
        A later call continues where this one stopped (the episode in progress included)."""
        n, max_eps, cb = self._start_learning(total_timesteps, total_episodes, callback)
        self._run_chunks(n, max_eps, cb, bar_kind(progress_bar, total_timesteps))
        return self

    def _start_learning(
        self, total_timesteps: int | None, total_episodes: int | None, callback: Any
    ) -> tuple[int, int, BaseCallback | None]:
        where = f"{type(self).__name__}.learn"
        if total_timesteps is None and total_episodes is None:
            raise ConfigError(f"{where}: give total_timesteps, total_episodes or both")
        n = UNLIMITED if total_timesteps is None else v.check_int("total_timesteps", total_timesteps, 0, where=where)
        max_eps = -1 if total_episodes is None else v.check_int("total_episodes", total_episodes, 1, where=where)
        if self.env is None:
            raise ConfigError(f"{where}: this agent was built without an env; use update() instead")
        return n, max_eps, make_callback(callback)

    def _run_chunks(self, n: int, max_eps: int, cb: BaseCallback | None, bar: str | None) -> None:
        if not self._needs_reset() and env_needs_reset(self.env):
            self._drop_episode()  # e.g. load(path, env=gym.make(...)): as set_env(env) would
        if self._needs_reset():
            self._reset_env()
        log = self.logger if self.tensorboard_log is not None or self.verbose else None
        if log is not None:
            log.start(self)
        if cb is not None:
            cb.init_callback(self)
            total = self.num_timesteps + n if n < UNLIMITED else UNLIMITED
            cb.on_training_start({"self": self, "total_timesteps": total, "callback": cb}, {})

        def chunk(n_steps: int, max_episodes: int) -> bool:
            self._stop_requested = False
            if cb is not None:
                cb.on_rollout_start()
            self._learn_chunk(n_steps, max_episodes, cb)
            if cb is not None and not self._stop_requested:
                cb.on_rollout_end()
            if log is not None:
                log.learner_chunk(self)
            return not self._stop_requested

        try:
            run_in_chunks(self, n, max_eps, bar, chunk)
        finally:
            self._reset_obs = None  # only for this call's callbacks: not part of the learner's state
            if log is not None:
                log.close()
        if cb is not None:
            cb.on_training_end()

    def _learn_chunk(self, n_steps: int, max_episodes: int, cb: BaseCallback | None) -> bool:
        """Up to ``n_steps`` steps or ``max_episodes`` ended episodes (``-1``: no limit);
        returns False when training must stop (episode budget reached, callback said so)."""
        episodes = 0
        for _ in range(n_steps):
            if episodes == max_episodes:
                return False
            obs2, action, r, term, trunc, info = self._transition()
            self.num_timesteps += 1
            self._ep_return += r
            self._ep_len += 1
            if term or trunc:
                episodes += 1
                self._end_episode(cb)
                self._reset_env()
            if cb is not None and not self._callback_step(cb, obs2, action, r, info):
                return False
        return True

    def _end_episode(self, cb: BaseCallback | None) -> None:
        self.episode_returns.append(self._ep_return)
        self.episode_lengths.append(self._ep_len)
        if cb is not None:
            cb.on_episode_end(self._ep_return, self._ep_len)
        self._ep_return, self._ep_len = 0.0, 0

    def _callback_step(self, cb: BaseCallback, obs: Any, action: Any, reward: float, info: Any) -> bool:
        cb.num_timesteps = self.num_timesteps
        go_on = bool(cb.on_step(step_locals(self, obs, action, reward, info, self._reset_obs)))
        self._stop_requested = not go_on
        return go_on

    def _reset_env(self) -> None:
        """Reset the env (seeded from the learner's seed the first time) and take its observation."""
        obs, _ = self.env.reset(seed=None if self._env_seeded else self.seeds.env_seed)
        self._env_seeded = True
        self._ep_return, self._ep_len = 0.0, 0
        self._reset_obs = obs
        self._enter(obs)

    # ------------------------------------------------------------------ to supply
    def _transition(self) -> tuple[Any, Any, float, bool, bool, Any]:
        raise NotImplementedError

    def _enter(self, obs: Any) -> None:
        """Take ``obs`` (just reset) as the current observation."""
        self._obs = obs

    def _needs_reset(self) -> bool:
        return getattr(self, "_obs", None) is None

    def _leave(self) -> None:
        """Forget the current observation (the next ``learn()`` resets the env)."""
        self._obs = None


class CompiledLoopAgent(InteractiveAgent):
    """A learner with a compiled loop as well as the per-step one (the same numbers on both);
    see the module docstring."""

    def learn(
        self,
        total_timesteps: int | None = None,
        callback: Any = None,
        progress_bar: bool = False,
        fast_path: bool | None = None,
        *,
        total_episodes: int | None = None,
    ) -> Self:
        """:meth:`InteractiveAgent.learn`, on the compiled loop or per step: ``fast_path=None``
        picks the compiled loop when it applies (the learner's docstring says when), ``True``
        insists (a ConfigError says why it cannot), ``False`` runs per step."""
        n, max_eps, cb = self._start_learning(total_timesteps, total_episodes, callback)
        self._pick_path(cb, fast_path)
        self._run_chunks(n, max_eps, cb, bar_kind(progress_bar, total_timesteps))
        return self

    def _pick_path(self, cb: BaseCallback | None, fast_path: bool | None) -> None:
        """Choose the loop of this ``learn()`` call (remembered for :meth:`_learn_chunk`)."""
        raise NotImplementedError
