"""The learner contract: what every learner listed by ``fuzzyrl agents`` offers.

:class:`Learner` is the shape, in Stable-Baselines3's terms (``docs/API.md`` is the page for
users):

* ``Agent(env, ..., seed=...)`` — a Gymnasium env (or ``None`` and the sizes, to drive the
  learner by hand); the constructor refuses an env it cannot handle, naming the space and
  what the learner :attr:`~Learner.accepts`.
* ``learn(total_timesteps=None, callback=None, progress_bar=False, *, total_episodes=None)``
  — act in ``env`` and learn, until either budget ends; a later call continues where this
  one stopped (the episode in progress included).  The loop is
  :class:`fuzzyrl.training.interaction.InteractiveAgent`'s, the same for every learner.
* ``predict(observation, state=None, episode_start=None, deterministic=True)`` —
  ``(action, None)``; deterministic draws nothing.
* ``update(...)`` — the learner's update function on one transition the caller produced; the
  signature is one per family (:data:`UPDATE_SIGNATURES`).  Like one step of ``learn()`` it
  advances ``num_timesteps`` by one, so a hand-written loop sees the same schedules.
* ``save(path)`` / ``Agent.load(path, env=None, limits=None)`` — one save template for every
  learner (:mod:`fuzzyrl.persistence.learners`); a loaded learner given the env in its saved state
  continues exactly as the saved one would have.
* ``set_env(env)`` / ``get_env()`` — attach another env with the same spaces (the episode in
  progress is dropped; the new env's first reset is seeded from the learner's seed).
* ``get_parameters()`` — the constructor's keyword arguments, JSON-ready:
  ``type(agent)(env, seed=..., **agent.get_parameters())`` rebuilds it (the size entries a
  learner adds, such as ``n_states``, are for an agent built without an env).

Every learner also has ``num_timesteps``, ``episode_returns``, ``episode_lengths``, ``rng``
(its one generator) and ``seeds``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar, Protocol, runtime_checkable

__all__ = ["FAMILIES", "UPDATE_SIGNATURES", "Learner"]


@runtime_checkable
class Learner(Protocol):
    """The contract (see the module docstring)."""

    name: ClassVar[str]
    #: which :data:`UPDATE_SIGNATURES` entry ``update`` follows
    family: ClassVar[str]
    #: the worlds the learner can handle, in words (error messages and ``fuzzyrl agents``)
    accepts: ClassVar[str]
    env: Any
    num_timesteps: int
    episode_returns: list[float]
    episode_lengths: list[int]

    def learn(
        self,
        total_timesteps: int | None = None,
        callback: Any = None,
        progress_bar: bool = False,
        *,
        total_episodes: int | None = None,
    ) -> Any: ...

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[Any, Any]: ...

    def update(self, *args: Any, **kwargs: Any) -> Any: ...

    def save(self, path: str | Path) -> Path: ...

    @classmethod
    def load(cls, path: str | Path, env: Any = None, limits: Any = None) -> Any: ...

    @classmethod
    def check_spaces(cls, observation_space: Any, action_space: Any, where: str | None = None) -> None: ...

    def set_env(self, env: Any) -> None: ...

    def get_env(self) -> Any: ...

    def get_parameters(self) -> dict[str, Any]: ...


#: family → (the parameters of ``update``, what it returns)
UPDATE_SIGNATURES: dict[str, tuple[tuple[str, ...], str]] = {
    "td": (
        ("obs", "action", "reward", "next_obs", "terminated", "truncated", "next_action"),
        "the TD error; next_action is the action the behaviour takes at next_obs (Sarsa needs it)",
    ),
    "immediate": (
        ("obs", "action", "reward", "next_obs", "terminated", "truncated"),
        "the learner's signal (LARC: r − p; the automata: None); next_obs and the flags are ignored",
    ),
    "fuzzy": (
        ("choices", "weights", "reward", "next_obs", "terminated", "truncated"),
        "the TD error per output; choices and weights are what act(obs) returned with the action",
    ),
    "model": (
        ("obs", "action", "reward", "next_obs", "terminated", "truncated"),
        "the working model's index after the transition",
    ),
    "perception": (
        ("obs", "action", "reward", "next_obs", "terminated", "truncated", "lion"),
        "the target y; lion is the internal state that chose the action (act(obs) returns it)",
    ),
}
FAMILIES: tuple[str, ...] = tuple(UPDATE_SIGNATURES)
