"""Checkpoints of any Gymnasium env at episode boundaries.

An env whose unwrapped object offers neither ``get_state()``/``set_state()`` nor the tabular
worlds' ``s`` attribute (CartPole, MountainCar, any user env) cannot be snapshotted in the
middle of an episode: its physical state is private.  At the start of an episode, though,
everything that follows is a function of the env's generator: Gymnasium's ``reset()`` draws
the initial state from ``env.unwrapped.np_random``.  So the runner wraps such an env in
:class:`EpisodeStart`, which records the generator's state just before each reset, and takes
a checkpoint only right after a reset (the step the previous episode ended on).  The
checkpoint holds that generator state (the numpy bit generator's state, JSON, no pickle) and
the reset's seed; resuming puts the generator back and repeats the reset, so the env is in
the very state it was and every later draw is the same number.

This assumes ``reset()`` depends on nothing but its seed and ``np_random`` (true of every
Gymnasium env that follows the seeding rules).  An env that can save its state in the middle
of an episode implements ``get_state() -> dict`` (JSON-ready data) and ``set_state(dict)`` on
its unwrapped object; the checkpoint then uses those instead
(:func:`fuzzyrl.persistence.checkpoint.env_state`).
"""

from __future__ import annotations

import copy
from typing import Any, SupportsFloat

import gymnasium as gym

from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.loadcheck import Loaded

__all__ = ["EpisodeStart", "at_episode_start", "episode_state", "needs_episode_start", "restore_episode_state"]


def needs_episode_start(env: Any) -> bool:
    """Whether ``env`` can only be checkpointed at the start of an episode (its unwrapped
    object has no ``get_state()``/``set_state()`` and no ``s`` attribute)."""
    u = env.unwrapped
    return not (hasattr(u, "get_state") and hasattr(u, "set_state")) and not hasattr(u, "s")


class EpisodeStart(gym.Wrapper[Any, Any, Any, Any]):
    """Records the env's generator state before each ``reset()`` and counts the steps since
    (see the module docstring); changes nothing the env returns."""

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        super().__init__(env)
        self.before_reset: dict[str, Any] | None = None
        self.reset_seed: int | None = None
        self.steps_since_reset: int | None = None  # None: never reset

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        gen = getattr(self.env.unwrapped, "_np_random", None)
        self.before_reset = None if gen is None else copy.deepcopy(gen.bit_generator.state)
        self.reset_seed = None if seed is None else int(seed)
        self.steps_since_reset = None if options else 0  # a reset with options cannot be repeated
        return self.env.reset(seed=seed, options=options)

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        if self.steps_since_reset is not None:
            self.steps_since_reset += 1
        return self.env.step(action)


def _recorder(env: Any) -> EpisodeStart | None:
    e = env
    while e is not None:
        if isinstance(e, EpisodeStart):
            return e
        e = getattr(e, "env", None)
    return None


def at_episode_start(env: Any) -> bool:
    """Whether ``env`` can be checkpointed now: it has a state of its own, or it is wrapped in
    :class:`EpisodeStart` and no step was taken since its last reset."""
    if not needs_episode_start(env):
        return True
    rec = _recorder(env)
    return rec is not None and rec.steps_since_reset == 0


def episode_state(env: Any) -> dict[str, Any]:
    """The checkpoint of ``env`` at the start of an episode: the generator state before the
    reset and its seed (a ConfigError when ``env`` is not at the start of an episode)."""
    rec = _recorder(env)
    u = env.unwrapped
    if rec is None:
        raise ConfigError(
            f"cannot checkpoint env {type(u).__name__}: it has no get_state()/set_state() (nor an 's' "
            "attribute); wrap it in fuzzyrl.persistence.gym_checkpoint.EpisodeStart to checkpoint it "
            "between episodes, or add get_state()/set_state() to checkpoint it at any step"
        )
    if rec.steps_since_reset != 0:
        raise ConfigError(
            f"cannot checkpoint env {type(u).__name__} in the middle of an episode: it has no "
            "get_state()/set_state(); checkpoints are taken when an episode ends"
        )
    return {"episode_start": {"np_random_before_reset": rec.before_reset, "seed": rec.reset_seed}}


def restore_episode_state(env: Any, state: dict[str, Any], chk: Loaded) -> None:
    """Repeat the recorded reset: the generator put back in its state before the reset,
    then ``reset(seed=...)`` as it was called.  Every value is checked (SaveFileError)."""
    rec = _recorder(env)
    if rec is None:
        raise chk.fail(f"the checkpoint was taken between episodes; env {type(env.unwrapped).__name__} "
                       "is not wrapped in EpisodeStart")  # fmt: skip
    start = chk.table("env.episode_start", state["episode_start"], {"np_random_before_reset", "seed"})
    seed = start["seed"]
    if seed is not None:
        seed = chk.integer("env.episode_start.seed", seed, 0, 2**64 - 1)
    before = start["np_random_before_reset"]
    if before is not None:
        gen = chk.generator(before, "env.episode_start.np_random_before_reset")
        try:
            env.unwrapped.np_random.bit_generator.state = gen.bit_generator.state
        except (TypeError, ValueError) as exc:
            raise chk.fail(f"'env.episode_start.np_random_before_reset' does not fit the env's generator "
                           f"({exc})") from None  # fmt: skip
    elif seed is None:
        raise chk.fail("'env.episode_start' holds neither a generator state nor a seed")
    env.reset(seed=seed)
