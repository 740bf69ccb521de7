"""Fuzzy reward function: a fuzzy system over state variables as the reinforcement function.

Zhai et al. (IMECS 2009 §II.A): "the state vector in reinforcement learning is
regarded as the input vector of the fuzzy inference system ... and the reward signal r is
seen as the output".  :class:`FuzzyReward` is that function as a plain callable
``reward(obs, info) -> float`` (or an array for a batch of observations);
:class:`FuzzyRewardWrapper` puts it into a Gymnasium env and
:class:`FuzzyRewardVectorWrapper` into a Gymnasium vector env.

``features`` says how an observation becomes the system's inputs: either a callable
``features(obs, info) -> {input name: value or array}`` or a mapping
``{input name: index}`` picking ``obs[..., index]`` (works for one observation and for a
batch alike).  The reward is evaluated on the observation *after* the transition.

``mode="replace"`` makes the fuzzy output the reward; ``mode="add"`` adds
``weight * fuzzy`` to the env's reward.  ``info["fuzzy_reward"]`` and
``info["env_reward"]`` record both parts.

Non-finite numbers are refused where they appear: a fuzzy output that is NaN or infinite
(a system whose ranges or terms overflow the arithmetic), or a combined reward that
overflows (``weight × output`` past the float range), raises
:class:`~fuzzyrl.errors.NonFiniteError` at that step, naming the step (counted in
:attr:`FuzzyRewardWrapper.steps`), the source and the numbers.  The check is one
``math.isfinite`` per step (one ``np.isfinite`` over the batch in the vector wrapper).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper

from fuzzyrl.errors import ConfigError, NonFiniteError
from fuzzyrl.fuzzy.inference import infer
from fuzzyrl.fuzzy.systems import FuzzySystem
from fuzzyrl.validation import as_finite_float, check_choice, check_int

__all__ = ["FuzzyReward", "FuzzyRewardVectorWrapper", "FuzzyRewardWrapper"]

Features = Callable[[Any, Any], Mapping[str, Any]] | Mapping[str, int]
MODES = ("replace", "add")


class FuzzyReward:
    """``reward(obs, info=None)``: the fuzzy system's ``output`` at ``features(obs, info)``."""

    def __init__(self, system: FuzzySystem, features: Features, output: str | None = None,
                 source: str | None = None):
        if not isinstance(system, FuzzySystem):
            raise ConfigError(f"FuzzyReward needs a fuzzy system, got {type(system).__name__}")
        self.system = system
        self.source = str(source) if source is not None else system.name
        if output is None:
            if len(system.outputs) != 1:
                raise ConfigError(f"system {system.name!r} has outputs "
                                  f"{', '.join(system.output_names)}; pass output=")
            output = system.output_names[0]
        check_choice("output", output, system.output_names, "FuzzyReward")
        self.output = output
        #: the ``features`` given (a callable or a mapping input name -> observation index)
        self.features = features
        if isinstance(features, Mapping):
            index = {str(k): check_int(f"features[{k!r}]", v, 0) for k, v in features.items()}
            missing = set(system.input_names) - set(index)
            if missing:
                raise ConfigError(f"FuzzyReward: features has no index for inputs "
                                  f"{', '.join(sorted(missing))}")
            self._features: Callable[[Any, Any], Mapping[str, Any]] = (
                lambda obs, info: {k: np.asarray(obs)[..., i] for k, i in index.items()}
            )
        elif callable(features):
            self._features = features
        else:
            raise ConfigError("features must be a callable (obs, info) -> inputs or a mapping "
                              "input name -> observation index")

    def __call__(self, obs: Any, info: Any = None) -> Any:
        """The fuzzy reward: a float for one observation, an array for a batch; a NaN or
        infinite output raises NonFiniteError naming the system and the inputs."""
        inputs = self._features(obs, info)
        out = infer(self.system, inputs)[self.output]
        if isinstance(out, float):
            if not math.isfinite(out):
                raise NonFiniteError(self._bad_output(out, inputs, None))
            return out
        arr = np.asarray(out, dtype=np.float64)
        if not np.isfinite(arr).all():
            bad = int(np.flatnonzero(~np.isfinite(arr))[0])
            raise NonFiniteError(self._bad_output(float(arr.flat[bad]), inputs, bad))
        return arr

    def _bad_output(self, value: float, inputs: Mapping[str, Any], index: int | None) -> str:
        def at(v: Any) -> str:
            a = np.asarray(v, dtype=np.float64)
            return f"{float(a.flat[index if a.size > 1 and index is not None else 0]):.6g}"

        where = ", ".join(f"{k} = {at(v)}" for k, v in inputs.items())
        item = "" if index is None else f" (batch item {index})"
        return (f"the fuzzy reward {self.source!r}: output {self.output!r} is {value} at {where}{item} "
                "(the system's ranges or terms overflow the float arithmetic)")


def _combine(mode: str, weight: float, env_reward: Any, fuzzy: Any) -> Any:
    return fuzzy if mode == "replace" else env_reward + weight * fuzzy


def _overflow(source: str, total: float, env_reward: float, weight: float, fuzzy: float) -> str:
    """Why a combined reward is not finite (the parts were: the fuzzy part is checked first)."""
    if not math.isfinite(env_reward):
        return f"reward from the env is {env_reward} (before the fuzzy reward {source!r} was added)"
    return (f"reward from the fuzzy reward {source!r} is {total} (env reward {env_reward:.6g} + "
            f"weight {weight:.6g} × output {fuzzy:.6g} overflowed)")


class FuzzyRewardWrapper(gym.Wrapper[Any, Any, Any, Any]):
    """Replace (``mode="replace"``) or add to (``mode="add"``) an env's reward with a fuzzy one.

    Args:
        env: any Gymnasium env.
        system: the fuzzy system (its output is the reward).
        features: callable ``(obs, info) -> inputs`` or mapping input name -> obs index.
        output: the output variable to use (default: the only one).
        mode: ``"replace"`` or ``"add"``.
        weight: multiplier of the fuzzy part in ``"add"`` mode.
        source: how errors name the reward (default: the system's name; the experiment
            runner passes the FCL file's name).

    ``steps`` counts the steps taken through the wrapper (a NonFiniteError names it; set it
    to continue a count, as a resumed run does).
    """

    def __init__(self, env: gym.Env[Any, Any], system: FuzzySystem, features: Features,
                 output: str | None = None, mode: str = "replace", weight: float = 1.0,
                 source: str | None = None):
        super().__init__(env)
        self.reward_fn = FuzzyReward(system, features, output, source)
        self.mode = check_choice("mode", mode, MODES, "FuzzyRewardWrapper")
        self.weight = as_finite_float("weight", weight, "FuzzyRewardWrapper")
        self.steps = 0

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """Step the env and compute the reward from the new observation."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        env_reward = float(reward)
        try:
            fuzzy = float(self.reward_fn(obs, info))
        except ConfigError as exc:  # NonFiniteError included: name the step
            raise type(exc)(f"step {self.steps:,}: {exc}") from None
        total = float(_combine(self.mode, self.weight, env_reward, fuzzy))
        if not math.isfinite(total):
            raise NonFiniteError(f"step {self.steps:,}: "
                                 f"{_overflow(self.reward_fn.source, total, env_reward, self.weight, fuzzy)}")
        info = dict(info)
        info["env_reward"] = env_reward
        info["fuzzy_reward"] = fuzzy
        return obs, total, terminated, truncated, info


class FuzzyRewardVectorWrapper(VectorWrapper):
    """The same for a Gymnasium ``VectorEnv``: one batched inference per step.

    With the default next-step autoreset, the step that only resets a finished
    sub-environment keeps the env's reward (no transition happened); with same-step
    autoreset the reward of a finished sub-environment is computed on
    ``info["final_obs"]``.
    """

    def __init__(self, env: VectorEnv, system: FuzzySystem, features: Features,
                 output: str | None = None, mode: str = "replace", weight: float = 1.0,
                 source: str | None = None):
        super().__init__(env)
        self.reward_fn = FuzzyReward(system, features, output, source)
        self.mode = check_choice("mode", mode, MODES, "FuzzyRewardVectorWrapper")
        self.weight = as_finite_float("weight", weight, "FuzzyRewardVectorWrapper")
        self.steps = 0
        self._autoreset_mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
        self._was_done = np.zeros(env.num_envs, dtype=bool)

    def reset(self, *, seed: int | list[int] | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset all sub-environments."""
        self._was_done[:] = False
        return self.env.reset(seed=seed, options=options)  # type: ignore[arg-type]

    def step(self, actions: Any) -> tuple[Any, Any, Any, Any, dict[str, Any]]:
        """Step all sub-environments and compute their rewards in one batch."""
        obs, rewards, terminated, truncated, infos = self.env.step(actions)
        self.steps += 1
        rewards = np.asarray(rewards, dtype=np.float64)
        source = obs
        done = np.logical_or(terminated, truncated)
        if self._autoreset_mode == AutoresetMode.SAME_STEP and done.any() and "final_obs" in infos:
            source = np.array(obs, copy=True)
            for i in np.nonzero(done)[0]:
                source[i] = infos["final_obs"][i]
        try:
            raw = self.reward_fn(source, infos)
        except ConfigError as exc:  # NonFiniteError included: name the step
            raise type(exc)(f"step {self.steps:,}: {exc}") from None
        fuzzy = np.broadcast_to(np.asarray(raw, dtype=np.float64), rewards.shape).copy()
        mask: np.ndarray = np.zeros(rewards.shape, dtype=bool)
        if self._autoreset_mode == AutoresetMode.NEXT_STEP:
            mask = self._was_done
            self._was_done = done.copy()
        fuzzy[mask] = 0.0
        with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused below
            out = np.asarray(_combine(self.mode, self.weight, rewards, fuzzy), dtype=np.float64)
        out[mask] = rewards[mask]
        if not np.isfinite(out).all():
            k = int(np.flatnonzero(~np.isfinite(out))[0])
            why = _overflow(self.reward_fn.source, float(out[k]), float(rewards[k]), self.weight, float(fuzzy[k]))
            raise NonFiniteError(f"step {self.steps:,}, sub-env {k}: {why}")
        infos = dict(infos)
        infos["env_reward"] = rewards
        infos["fuzzy_reward"] = fuzzy
        return obs, out, terminated, truncated, infos
