"""A native Gymnasium ``VectorEnv`` for the built-in tabular worlds: B copies stepped as arrays.

The B sub-environments share one :class:`~fuzzyrl.envs.tabular.TransitionTables`; each has
its own seeded generator and draws exactly as the single env does (one ``random()`` per step
and per reset, the outcome rule of :mod:`fuzzyrl.envs.tabular`), so a ``TabularVectorEnv``
with seed ``s`` gives the same observations, rewards, terminations and truncations as
Gymnasium's ``SyncVectorEnv`` over the single envs with seeds ``s, s+1, …`` (tested), in every
autoreset mode.  Everything after the B uniform draws (outcome choice, next states, rewards,
time limits, autoresets) is array code.

``gymnasium.make_vec("fuzzyrl/CliffWorld-v0", num_envs=B)`` builds one (the worlds register
this class as their ``vector_entry_point``); ``vectorization_mode="sync"`` still gives the
reference ``SyncVectorEnv``.
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from fuzzyrl.envs.actions import _show, need_reset
from fuzzyrl.envs.tabular import TabularEnv
from fuzzyrl.errors import ActionError, ConfigError
from fuzzyrl.validation import check_int


class TabularVectorEnv(VectorEnv[Any, Any, Any]):
    """``num_envs`` copies of a tabular world (see the module docstring).

    Args:
        env: a :class:`TabularEnv` instance whose tables all copies share.
        num_envs: how many copies.
        max_episode_steps: Gymnasium ``TimeLimit`` per copy (``None``: none).
        autoreset_mode: ``NEXT_STEP`` (Gymnasium's default), ``SAME_STEP`` or ``DISABLED``.
    """

    def __init__(
        self,
        env: TabularEnv,
        num_envs: int,
        max_episode_steps: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
    ) -> None:
        if not isinstance(env, TabularEnv):
            raise ConfigError(f"TabularVectorEnv: env must be a fuzzyrl TabularEnv, got {type(env).__name__}")
        self.num_envs = check_int("num_envs", num_envs, 1, where="TabularVectorEnv")
        self.max_episode_steps = (
            None
            if max_episode_steps is None
            else check_int("max_episode_steps", max_episode_steps, 1, where="TabularVectorEnv")
        )
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.single_env = env
        self.tables = env.tables
        self.single_observation_space = env.observation_space
        self.single_action_space = env.action_space
        self.observation_space = batch_space(env.observation_space, self.num_envs)
        self.action_space = batch_space(env.action_space, self.num_envs)
        self.metadata = {**env.metadata, "autoreset_mode": self.autoreset_mode}
        self.render_mode = None
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._ready = False  # every sub-env has been reset once
        self._s = np.zeros(self.num_envs, dtype=np.int64)
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)

    # ------------------------------------------------------------------ draws
    def _uniforms(self, which: np.ndarray) -> np.ndarray:
        rngs = self._rngs
        out = np.empty(which.size)
        for j, i in enumerate(which.tolist()):
            rng = rngs[i]
            if rng is None:
                rng, _ = seeding.np_random(None)
                rngs[i] = rng
            out[j] = rng.random()
        return out

    def _start_states(self, which: np.ndarray) -> np.ndarray:
        t = self.tables
        u = self._uniforms(which)
        k = np.minimum((u[:, None] >= t.init_cum[None, :]).sum(axis=1), t.init_states.size - 1)
        return t.init_states[k]

    # ------------------------------------------------------------------ API
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        seeds: list[int | None]
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, int | np.integer):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ConfigError(f"TabularVectorEnv.reset: {len(seeds)} seeds for num_envs={self.num_envs}")
        mask = np.ones(self.num_envs, dtype=np.bool_)
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=np.bool_)
            if mask.shape != (self.num_envs,) or not mask.any():
                raise ConfigError(
                    "TabularVectorEnv.reset: reset_mask must be a bool array of shape (num_envs,), not all False"
                )
        for i in np.flatnonzero(mask).tolist():
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
        which = np.flatnonzero(mask)
        self._ready = all(r is not None for r in self._rngs)
        self._s[which] = self._start_states(which)
        self._elapsed[which] = 0
        self._autoreset[which] = False
        info = {"prob": np.where(mask, 1.0, 0.0), "_prob": mask.copy()}
        return self._s.copy(), info

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._ready:
            raise need_reset("TabularVectorEnv")
        a = np.asarray(actions)
        if a.dtype.kind not in "iu" or a.shape != (self.num_envs,):
            raise ActionError(f"TabularVectorEnv.step: actions {_show(actions)} are not {self.num_envs} integers "
                              f"(dtype {a.dtype}, shape {a.shape}) of Discrete({self.tables.n_actions})")
        if np.any((a < 0) | (a >= self.tables.n_actions)):
            raise ActionError(
                f"TabularVectorEnv.step: actions {a.tolist()} must lie in Discrete({self.tables.n_actions})"
            )
        a = a.astype(np.int64, copy=False)
        t = self.tables
        rewards = np.zeros(self.num_envs)
        terms = np.zeros(self.num_envs, dtype=np.bool_)
        truncs = np.zeros(self.num_envs, dtype=np.bool_)
        probs = np.ones(self.num_envs)
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            resetting = self._autoreset.copy()
        else:
            if self.autoreset_mode == AutoresetMode.DISABLED and self._autoreset.any():
                raise ConfigError("TabularVectorEnv.step: autoreset is disabled; reset the done sub-envs first")
            resetting = np.zeros(self.num_envs, dtype=np.bool_)
        stepping = np.flatnonzero(~resetting)
        if resetting.any():
            which = np.flatnonzero(resetting)
            self._s[which] = self._start_states(which)
            self._elapsed[which] = 0
        if stepping.size:
            s, act = self._s[stepping], a[stepping]
            u = self._uniforms(stepping)
            k = np.minimum((u[:, None] >= t.cum_prob[s, act]).sum(axis=1), t.n_out[s, act] - 1)
            self._s[stepping] = t.next_state[s, act, k]
            rewards[stepping] = t.reward[s, act, k]
            terms[stepping] = t.terminal[s, act, k]
            probs[stepping] = t.prob[s, act, k]
            self._elapsed[stepping] += 1
            if self.max_episode_steps is not None:
                truncs[stepping] = self._elapsed[stepping] >= self.max_episode_steps
        infos: dict[str, Any] = {"prob": probs, "_prob": np.ones(self.num_envs, dtype=np.bool_)}
        done = terms | truncs
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            which = np.flatnonzero(done)
            final_obs = np.zeros(self.num_envs, dtype=np.int64)
            final_obs[which] = self._s[which]
            final_prob = np.zeros(self.num_envs)
            final_prob[which] = probs[which]
            infos["final_obs"], infos["_final_obs"] = final_obs, done.copy()
            infos["final_info"] = {"prob": final_prob, "_prob": done.copy()}
            infos["_final_info"] = done.copy()
            self._s[which] = self._start_states(which)
            self._elapsed[which] = 0
            probs[which] = 1.0
        self._autoreset = done
        return self._s.copy(), rewards, terms, truncs, infos


def vector_entry_point(env_class: str) -> Any:
    """A ``vector_entry_point`` for Gymnasium's registry building :class:`TabularVectorEnv`
    over ``env_class`` (``"module:Class"``)."""

    def make(
        num_envs: int = 1,
        max_episode_steps: int | None = None,
        autoreset_mode: Any = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ) -> TabularVectorEnv:
        module, name = env_class.split(":")
        cls = getattr(importlib.import_module(module), name)
        return TabularVectorEnv(cls(**kwargs), num_envs, max_episode_steps, autoreset_mode)

    return make
