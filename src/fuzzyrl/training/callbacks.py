"""Callbacks for ``learn()``, in the shape Stable-Baselines3 users know.

As in SB3, subclass :class:`BaseCallback` and override ``_on_step(self) -> bool`` (return
``False`` to stop training); ``self.model`` (the agent), ``self.training_env``,
``self.num_timesteps``, ``self.n_calls`` and ``self.logger`` are set for you.
``_init_callback``, ``_on_training_start``, ``_on_rollout_start``, ``_on_rollout_end`` and
``_on_training_end`` are the other SB3 hooks.  Overriding the public ``on_step(locals)``
works too, and a plain function ``f(locals_dict) -> bool | None`` is accepted (``None`` means
go on, here and for ``_on_step``).

``self.locals`` holds, after every step, fuzzyrl's names ``obs`` (the step's next
observation), ``action``, ``reward``, ``info`` and ``agent``, and beside them SB3's names with
SB3's shapes for one env: ``new_obs`` (the observation with a leading axis of 1; after an
episode's last step it is the next episode's first observation and ``infos[0]`` holds
``terminal_observation``, as SB3's ``DummyVecEnv`` does), ``actions`` (leading axis of 1),
``rewards`` (float32, shape ``(1,)``), ``dones`` (bool, shape ``(1,)``), ``infos`` (a list of
one dict) and ``self`` (the agent).

Stable-Baselines3's own callback objects (``EvalCallback``, ``CheckpointCallback``,
``StopTrainingOnMaxEpisodes``, ``CallbackList``, or any object with SB3's
``init_callback`` / ``on_training_start`` / ``on_step`` / ``on_rollout_start`` /
``on_rollout_end`` / ``on_training_end`` methods) are accepted without importing SB3; they are
driven in SB3's order (``init_callback(model)``, ``on_training_start(locals, globals)``, then
per rollout ``on_rollout_start()``, per step ``update_locals(locals)`` and ``on_step()``, and
``on_rollout_end()``, finally ``on_training_end()``; a rollout is one chunk of ``learn()``:
the whole call, or 1% of it with a progress bar).  Their ``self.model`` is an
:class:`SB3Model`: the agent's attributes and methods, with ``get_env()`` giving the env as a
vector env of one (:class:`OneEnvVec`), since SB3's callbacks read ``training_env.num_envs``;
``self.model.learner`` is the agent itself.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

#: the methods an object needs to be driven as a Stable-Baselines3 callback
SB3_HOOKS = ("init_callback", "on_training_start", "on_step", "on_rollout_start", "on_rollout_end", "on_training_end")


class BaseCallback:
    """Override ``_on_step`` (SB3's way) or ``on_step(locals)``; see the module docstring."""

    def __init__(self, verbose: int = 0) -> None:
        self.verbose = verbose
        self.agent: Any = None
        self.model: Any = None
        self.training_env: Any = None
        self.num_timesteps = 0
        self.n_calls = 0
        self.locals: dict[str, Any] = {}
        self.globals: dict[str, Any] = {}
        self.parent: Any = None

    @property
    def logger(self) -> Any:
        """The agent's logger (SB3's ``record(key, value)`` / ``dump(step)``)."""
        return getattr(self.model, "logger", None)

    def init_callback(self, agent: Any) -> None:
        self.agent = self.model = agent
        self.training_env = getattr(agent, "env", None)
        self._init_callback()

    def on_training_start(self, locals_: dict[str, Any] | None = None, globals_: dict[str, Any] | None = None) -> None:
        """Called once before the first step of ``learn()``."""
        if locals_ is not None:
            self.locals = locals_
        if globals_ is not None:
            self.globals = globals_
        self._on_training_start()

    def on_rollout_start(self) -> None:
        """Called before each chunk of steps (see the module docstring)."""
        self._on_rollout_start()

    def on_step(self, info: dict[str, Any]) -> bool:
        """Called after every update; returns False to stop (calls :meth:`_on_step`)."""
        self.n_calls += 1
        self.locals = info
        return self._on_step() is not False

    def update_locals(self, locals_: dict[str, Any]) -> None:
        """SB3's: merge ``locals_`` into ``self.locals``."""
        self.locals.update(locals_)

    def on_episode_end(self, episode_return: float, episode_length: int) -> None:
        """Called when an episode ends (terminated or truncated)."""

    def on_rollout_end(self) -> None:
        """Called after each chunk of steps unless training stops in it (as in SB3)."""
        self._on_rollout_end()

    def on_training_end(self) -> None:
        """Called once when ``learn()`` returns."""
        self._on_training_end()

    # SB3's hooks: override these
    def _init_callback(self) -> None:
        """Called when the callback is bound to the agent."""

    def _on_training_start(self) -> None:
        """Called once before the first step."""

    def _on_rollout_start(self) -> None:
        """Called before each chunk of steps."""

    def _on_step(self) -> bool:
        """Called after every update (``self.locals`` holds the step); False stops training."""
        return True

    def _on_rollout_end(self) -> None:
        """Called after each chunk of steps."""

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

    def on_training_start(self, locals_: dict[str, Any] | None = None, globals_: dict[str, Any] | None = None) -> None:
        for c in self.callbacks:
            c.on_training_start(locals_, globals_)

    def on_rollout_start(self) -> None:
        for c in self.callbacks:
            c.on_rollout_start()

    def on_step(self, info: dict[str, Any]) -> bool:
        go_on = True
        for c in self.callbacks:
            c.num_timesteps = self.num_timesteps
            go_on = c.on_step(info) and go_on
        return go_on

    def on_episode_end(self, episode_return: float, episode_length: int) -> None:
        for c in self.callbacks:
            c.on_episode_end(episode_return, episode_length)

    def on_rollout_end(self) -> None:
        for c in self.callbacks:
            c.on_rollout_end()

    def on_training_end(self) -> None:
        for c in self.callbacks:
            c.on_training_end()


class OneEnvVec:
    """A Gymnasium env seen as Stable-Baselines3's vector env of one, for SB3 callbacks that read
    ``training_env``: ``num_envs == 1``, the spaces, ``envs``, ``get_attr``, ``set_attr``,
    ``env_method`` and ``env_is_wrapped`` (each returns a list of one).  It has no ``reset`` or
    ``step``: the learner owns the env's episodes."""

    num_envs = 1

    def __init__(self, env: Any) -> None:
        self.env = env
        self.envs = [env]
        self.observation_space = env.observation_space
        self.action_space = env.action_space
        self.render_mode = getattr(env, "render_mode", None)

    @property
    def unwrapped(self) -> Any:
        return self.env.unwrapped

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [self.env.get_wrapper_attr(attr_name)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        self.env.set_wrapper_attr(attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any) -> list[Any]:
        return [self.env.get_wrapper_attr(method_name)(*args, **kwargs)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        env = self.env
        while env is not None:
            if isinstance(env, wrapper_class):
                return [True]
            env = getattr(env, "env", None)
        return [False]

    def __repr__(self) -> str:
        return f"OneEnvVec({self.env!r})"


class SB3Model:
    """What an SB3 callback sees as ``self.model``: every attribute and method of the learner
    (reads and writes go to it; ``learner`` is the learner itself), with ``get_env()`` giving
    :class:`OneEnvVec` of its env and ``get_vec_normalize_env()`` giving ``None``."""

    def __init__(self, learner: Any) -> None:
        object.__setattr__(self, "learner", learner)
        object.__setattr__(self, "_vec", None if learner.env is None else OneEnvVec(learner.env))

    def get_env(self) -> OneEnvVec | None:
        return self._vec

    def get_vec_normalize_env(self) -> None:
        return None

    def __getattr__(self, name: str) -> Any:
        return getattr(self.learner, name)

    def __setattr__(self, name: str, value: Any) -> None:
        setattr(self.learner, name, value)

    def __repr__(self) -> str:
        return f"SB3Model({self.learner!r})"


class SB3Callback(BaseCallback):
    """Drives a Stable-Baselines3 callback object (duck-typed, see the module docstring)."""

    def __init__(self, inner: Any) -> None:
        super().__init__()
        self.inner = inner
        self._sb3_locals: dict[str, Any] = {}

    def init_callback(self, agent: Any) -> None:
        super().init_callback(agent)
        self.inner.init_callback(SB3Model(agent))

    def on_training_start(self, locals_: dict[str, Any] | None = None, globals_: dict[str, Any] | None = None) -> None:
        self._sb3_locals = dict(locals_ or {})
        self.inner.on_training_start(self._sb3_locals, dict(globals_ or {}))

    def on_rollout_start(self) -> None:
        self.inner.on_rollout_start()

    def on_step(self, info: dict[str, Any]) -> bool:
        self.n_calls += 1
        update = getattr(self.inner, "update_locals", None)
        if callable(update):
            update(info)
        else:
            self._sb3_locals.update(info)
        return self.inner.on_step() is not False

    def on_rollout_end(self) -> None:
        self.inner.on_rollout_end()

    def on_training_end(self) -> None:
        self.inner.on_training_end()


def is_sb3_callback(obj: Any) -> bool:
    """Whether ``obj`` has Stable-Baselines3's callback methods (:data:`SB3_HOOKS`)."""
    return not isinstance(obj, BaseCallback) and all(callable(getattr(obj, n, None)) for n in SB3_HOOKS)


def _batched(x: Any) -> Any:
    """``x`` with a leading axis of 1, as a vector env of one gives it (dicts and tuples by entry)."""
    if isinstance(x, dict):
        return {k: _batched(v) for k, v in x.items()}
    if isinstance(x, tuple):
        return tuple(_batched(v) for v in x)
    return np.asarray(x)[None]


def step_locals(agent: Any, obs: Any, action: Any, reward: float, info: Any, reset_obs: Any) -> dict[str, Any]:
    """``self.locals`` of one step: fuzzyrl's names and SB3's (see the module docstring).  The
    step ended an episode when the agent's episode length is back at 0."""
    done = agent._ep_len == 0
    info_d = info if isinstance(info, dict) else {}
    return {
        "obs": obs, "action": action, "reward": reward, "info": info, "agent": agent, "self": agent,
        "new_obs": _batched(reset_obs if done else obs),
        "actions": _batched(action),
        "rewards": np.array([reward], dtype=np.float32),
        "dones": np.array([done]),
        "infos": [{**info_d, "terminal_observation": obs} if done else info_d],
    }  # fmt: skip


def make_callback(callback: Any) -> BaseCallback | None:
    """Normalize the ``callback`` argument of ``learn()``."""
    if callback is None:
        return None
    if isinstance(callback, BaseCallback):
        return callback
    if is_sb3_callback(callback):
        return SB3Callback(callback)
    if isinstance(callback, list | tuple):
        return CallbackList([c for c in (make_callback(x) for x in callback) if c is not None])
    if callable(callback):
        return FunctionCallback(callback)
    missing = [n for n in SB3_HOOKS if not callable(getattr(callback, n, None))]
    raise TypeError(
        f"callback={callback!r} is not a callback: give a fuzzyrl.agents.BaseCallback, an object with "
        f"Stable-Baselines3's callback methods ({', '.join(SB3_HOOKS)}; this one lacks {', '.join(missing)}), "
        "a list of them, or a function f(locals) -> bool | None"
    )
