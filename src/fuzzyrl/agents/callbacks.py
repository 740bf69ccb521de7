"""Callbacks for ``learn()``, in the shape Stable-Baselines3 users know.

As in SB3, subclass :class:`BaseCallback` and override ``_on_step(self) -> bool`` (return
``False`` to stop training); ``self.locals`` holds the step's ``obs``, ``action``,
``reward``, ``info`` and ``agent``, and ``self.model`` (the agent), ``self.training_env``,
``self.num_timesteps`` and ``self.n_calls`` are set for you.  ``_init_callback``,
``_on_training_start`` and ``_on_training_end`` are the other SB3 hooks.  Overriding the
public ``on_step(info)`` works too, and a plain function ``f(locals_dict) -> bool | None`` is
accepted (``None`` means go on, here and for ``_on_step``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any


class BaseCallback:
    """Override ``_on_step`` (SB3's way) or ``on_step(info)``; see the module docstring."""

    def __init__(self, verbose: int = 0) -> None:
        self.verbose = verbose
        self.agent: Any = None
        self.model: Any = None
        self.training_env: Any = None
        self.num_timesteps = 0
        self.n_calls = 0
        self.locals: dict[str, Any] = {}
        self.globals: dict[str, Any] = {}

    def init_callback(self, agent: Any) -> None:
        self.agent = self.model = agent
        self.training_env = getattr(agent, "env", None)
        self._init_callback()

    def on_training_start(self) -> None:
        """Called once before the first step of ``learn()``."""
        self._on_training_start()

    def on_step(self, info: dict[str, Any]) -> bool:
        """Called after every update; returns False to stop (calls :meth:`_on_step`)."""
        self.n_calls += 1
        self.locals = info
        return self._on_step() is not False

    def on_episode_end(self, episode_return: float, episode_length: int) -> None:
        """Called when an episode ends (terminated or truncated)."""

    def on_training_end(self) -> None:
        """Called once when ``learn()`` returns."""
        self._on_training_end()

    # SB3's hooks: override these
    def _init_callback(self) -> None:
        """Called when the callback is bound to the agent."""

    def _on_training_start(self) -> None:
        """Called once before the first step."""

    def _on_step(self) -> bool:
        """Called after every update (``self.locals`` holds the step); False stops training."""
        return True

    def _on_training_end(self) -> None:
        """Called once when ``learn()`` returns."""


class FunctionCallback(BaseCallback):
    """Wraps ``f(info) -> bool | None``."""

    def __init__(self, fn: Callable[[dict[str, Any]], bool | None]) -> None:
        super().__init__()
        self.fn = fn

    def on_step(self, info: dict[str, Any]) -> bool:
        return self.fn(info) is not False


class CallbackList(BaseCallback):
    """Runs several callbacks in order; stops when any asks to."""

    def __init__(self, callbacks: Sequence[BaseCallback]) -> None:
        super().__init__()
        self.callbacks = list(callbacks)

    def init_callback(self, agent: Any) -> None:
        super().init_callback(agent)
        for c in self.callbacks:
            c.init_callback(agent)

    def on_training_start(self) -> None:
        for c in self.callbacks:
            c.on_training_start()

    def on_step(self, info: dict[str, Any]) -> bool:
        go_on = True
        for c in self.callbacks:
            c.num_timesteps = self.num_timesteps
            go_on = c.on_step(info) and go_on
        return go_on

    def on_episode_end(self, episode_return: float, episode_length: int) -> None:
        for c in self.callbacks:
            c.on_episode_end(episode_return, episode_length)

    def on_training_end(self) -> None:
        for c in self.callbacks:
            c.on_training_end()


def make_callback(callback: Any) -> BaseCallback | None:
    """Normalize the ``callback`` argument of ``learn()``."""
    if callback is None:
        return None
    if isinstance(callback, BaseCallback):
        return callback
    if isinstance(callback, list | tuple):
        return CallbackList([c for c in (make_callback(x) for x in callback) if c is not None])
    if callable(callback):
        return FunctionCallback(callback)
    raise TypeError(f"callback={callback!r} is not a BaseCallback, a list of them, or a function")
