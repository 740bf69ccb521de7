"""The interaction loop shared by learners that act in ``self.env`` step by step.

:class:`InteractiveAgent` owns ``learn()``: the budgets (``total_timesteps``,
``total_episodes``, or both, whichever ends first), the callback protocol, the progress bar,
the step and episode bookkeeping (``num_timesteps``, ``episode_returns``,
``episode_lengths``) and continuing where the last call stopped.  A learner supplies:

* :meth:`_transition` — one step: choose, act in the env, learn, remember the new current
  observation; returns ``(next_obs, env_action, reward, terminated, truncated, info)``;
* :meth:`_reset_env` — reset the env (seeded the first time) and take its observation;
* :meth:`_needs_reset` — whether there is no current observation yet.

The tabular learners keep their own (compiled and per-step) loops inside
:meth:`_learn_chunk` but share the rest.
"""

from __future__ import annotations

from typing import Any

from fuzzyrl import _validation as v
from fuzzyrl.agents.callbacks import BaseCallback, make_callback
from fuzzyrl.agents.progress import run_in_chunks
from fuzzyrl.errors import ConfigError

UNLIMITED = 2**62


def bar_kind(progress_bar: bool, total_timesteps: int | None) -> str | None:
    """What ``progress_bar=True`` counts: steps when a step budget is given, else episodes."""
    if not progress_bar:
        return None
    return "steps" if total_timesteps is not None else "episodes"


class InteractiveAgent:
    """Mixin: ``learn()`` over :meth:`_transition`; see the module docstring."""

    env: Any
    num_timesteps: int
    episode_returns: list[float]
    episode_lengths: list[int]
    _ep_return: float
    _ep_len: int
    _stop_requested: bool = False  # the callback asked to stop during the last chunk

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

    # ------------------------------------------------------------------ pieces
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

    # ------------------------------------------------------------------ to supply
    def _transition(self) -> tuple[Any, Any, float, bool, bool, Any]:
        raise NotImplementedError

    def _reset_env(self) -> None:
        raise NotImplementedError

    def _needs_reset(self) -> bool:
        return getattr(self, "_obs", None) is None
