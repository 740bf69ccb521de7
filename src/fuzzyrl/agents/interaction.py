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

from typing import Any, ClassVar, Self

import gymnasium as gym
from gymnasium.wrappers import OrderEnforcing

from fuzzyrl import validation as v
from fuzzyrl.agents.callbacks import BaseCallback, make_callback
from fuzzyrl.agents.exploration import RandomStream
from fuzzyrl.agents.progress import run_in_chunks
from fuzzyrl.agents.seeding import AgentSeeds, make_seeds
from fuzzyrl.errors import ConfigError

UNLIMITED = 2**62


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

    def _init_interaction(self, env: Any, seed: int | None, where: str) -> None:
        """The state every learner starts from: the env (checked against :attr:`accepts`),
        the seeds and the agent's generator, the counters and the loop position."""
        if env is not None:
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
        if cb is not None:
            cb.init_callback(self)
            cb.on_training_start()

        def chunk(n_steps: int, max_episodes: int) -> bool:
            self._stop_requested = False
            self._learn_chunk(n_steps, max_episodes, cb)
            return not self._stop_requested

        run_in_chunks(self, n, max_eps, bar, chunk)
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
        go_on = bool(cb.on_step({"obs": obs, "action": action, "reward": reward, "info": info, "agent": self}))
        self._stop_requested = not go_on
        return go_on

    def _reset_env(self) -> None:
        """Reset the env (seeded from the learner's seed the first time) and take its observation."""
        obs, _ = self.env.reset(seed=None if self._env_seeded else self.seeds.env_seed)
        self._env_seeded = True
        self._ep_return, self._ep_len = 0.0, 0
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
