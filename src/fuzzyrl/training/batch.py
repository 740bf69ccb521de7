"""Batched training: B independent learners (one per seed) in one call.

Each learner gets its own env and its own seeded generators, exactly as if it had been
built and trained alone, so ``train_batch(..., seeds=[s])[0]`` equals a single run with
seed ``s``.  On the built-in worlds each run takes the compiled path, which releases the
GIL, so runs spread over threads (``n_workers``, default: the machine's cores).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from fuzzyrl.agents.registry import agent_class
from fuzzyrl.errors import ConfigError
from fuzzyrl.validation import check_int


def _env_factory(env: str | Callable[[], Any], env_kwargs: dict[str, Any]) -> Callable[[], Any]:
    if isinstance(env, str):
        from fuzzyrl.envs.registration import make

        make(env, **env_kwargs).close()  # an unknown id fails here, before any thread starts
        return lambda: make(env, **env_kwargs)
    if callable(env):
        return env
    raise ConfigError(f"train_batch: env={env!r} is neither an env id nor a function returning an env")


def train_batch(
    agent: str | type,
    env: str | Callable[[], Any],
    seeds: Sequence[int],
    total_timesteps: int | None = None,
    *,
    total_episodes: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    n_workers: int | None = None,
    **agent_kwargs: Any,
) -> list[Any]:
    """Train one ``agent`` per seed on a fresh ``env`` each; returns the trained agents in
    seed order.  ``agent`` is a class or a registered name; ``env`` an id or a factory;
    the budget is ``total_timesteps``, ``total_episodes`` or both (whichever ends first)."""
    cls = agent_class(agent) if isinstance(agent, str) else agent
    seeds = list(seeds)
    if not seeds:
        raise ConfigError("train_batch: seeds is empty; give at least one seed")
    if total_timesteps is None and total_episodes is None:
        raise ConfigError("train_batch: give total_timesteps, total_episodes or both")
    steps = None if total_timesteps is None else check_int("total_timesteps", total_timesteps, 1, where="train_batch")
    episodes = None if total_episodes is None else check_int("total_episodes", total_episodes, 1, where="train_batch")
    factory = _env_factory(env, dict(env_kwargs or {}))
    learners = [cls(factory(), seed=s, **agent_kwargs) for s in seeds]
    workers = n_workers if n_workers is not None else min(len(seeds), os.cpu_count() or 1)
    workers = check_int("n_workers", workers, 1, where="train_batch")
    if workers == 1:
        for a in learners:
            a.learn(steps, total_episodes=episodes)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            list(pool.map(lambda a: a.learn(steps, total_episodes=episodes), learners))
    return learners
