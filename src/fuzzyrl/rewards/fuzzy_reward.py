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
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy.inference import infer
from fuzzyrl.fuzzy.systems import FuzzySystem
from fuzzyrl.validation import as_finite_float, check_choice, check_int

__all__ = ["FuzzyReward", "FuzzyRewardVectorWrapper", "FuzzyRewardWrapper"]

Features = Callable[[Any, Any], Mapping[str, Any]] | Mapping[str, int]
MODES = ("replace", "add")


class FuzzyReward:
    """``reward(obs, info=None)``: the fuzzy system's ``output`` at ``features(obs, info)``."""

    def __init__(self, system: FuzzySystem, features: Features, output: str | None = None):
        if not isinstance(system, FuzzySystem):
            raise ConfigError(f"FuzzyReward needs a fuzzy system, got {type(system).__name__}")
        self.system = system
        if output is None:
            if len(system.outputs) != 1:
                raise ConfigError(f"system {system.name!r} has outputs "
                                  f"{', '.join(system.output_names)}; pass output=")
            output = system.output_names[0]
        check_choice("output", output, system.output_names, "FuzzyReward")
        self.output = output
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
        """The fuzzy reward: a float for one observation, an array for a batch."""
        out = infer(self.system, self._features(obs, info))[self.output]
        return out if isinstance(out, float) else np.asarray(out, dtype=np.float64)


def _combine(mode: str, weight: float, env_reward: Any, fuzzy: Any) -> Any:
    return fuzzy if mode == "replace" else env_reward + weight * fuzzy


class FuzzyRewardWrapper(gym.Wrapper[Any, Any, Any, Any]):
    """Replace (``mode="replace"``) or add to (``mode="add"``) an env's reward with a fuzzy one.

    Args:
        env: any Gymnasium env.
        system: the fuzzy system (its output is the reward).
        features: callable ``(obs, info) -> inputs`` or mapping input name -> obs index.
        output: the output variable to use (default: the only one).
        mode: ``"replace"`` or ``"add"``.
        weight: multiplier of the fuzzy part in ``"add"`` mode.
    """

    def __init__(self, env: gym.Env[Any, Any], system: FuzzySystem, features: Features,
                 output: str | None = None, mode: str = "replace", weight: float = 1.0):
        super().__init__(env)
        self.reward_fn = FuzzyReward(system, features, output)
        self.mode = check_choice("mode", mode, MODES, "FuzzyRewardWrapper")
        self.weight = as_finite_float("weight", weight, "FuzzyRewardWrapper")

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """Step the env and compute the reward from the new observation."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        fuzzy = float(self.reward_fn(obs, info))
        info = dict(info)
        info["env_reward"] = float(reward)
        info["fuzzy_reward"] = fuzzy
        return obs, float(_combine(self.mode, self.weight, float(reward), fuzzy)), \
            terminated, truncated, info


class FuzzyRewardVectorWrapper(VectorWrapper):
    """The same for a Gymnasium ``VectorEnv``: one batched inference per step.

    With the default next-step autoreset, the step that only resets a finished
    sub-environment keeps the env's reward (no transition happened); with same-step
    autoreset the reward of a finished sub-environment is computed on
    ``info["final_obs"]``.
    """

    def __init__(self, env: VectorEnv, system: FuzzySystem, features: Features,
                 output: str | None = None, mode: str = "replace", weight: float = 1.0):
        super().__init__(env)
        self.reward_fn = FuzzyReward(system, features, output)
        self.mode = check_choice("mode", mode, MODES, "FuzzyRewardVectorWrapper")
        self.weight = as_finite_float("weight", weight, "FuzzyRewardVectorWrapper")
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
        rewards = np.asarray(rewards, dtype=np.float64)
        source = obs
        done = np.logical_or(terminated, truncated)
        if self._autoreset_mode == AutoresetMode.SAME_STEP and done.any() and "final_obs" in infos:
            source = np.array(obs, copy=True)
            for i in np.nonzero(done)[0]:
                source[i] = infos["final_obs"][i]
        fuzzy = np.broadcast_to(np.asarray(self.reward_fn(source, infos), dtype=np.float64),
                                rewards.shape).copy()
        mask: np.ndarray = np.zeros(rewards.shape, dtype=bool)
        if self._autoreset_mode == AutoresetMode.NEXT_STEP:
            mask = self._was_done
            self._was_done = done.copy()
        fuzzy[mask] = 0.0
        out = np.asarray(_combine(self.mode, self.weight, rewards, fuzzy), dtype=np.float64)
        out[mask] = rewards[mask]
        infos = dict(infos)
        infos["env_reward"] = rewards
        infos["fuzzy_reward"] = fuzzy
        return obs, out, terminated, truncated, infos
