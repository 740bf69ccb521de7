"""Fuzzy reward function: callable, Gymnasium wrapper, vector-env wrapper."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy import CenterAverageSystem, LinguisticVariable, infer
from fuzzyrl.rewards import FuzzyReward, FuzzyRewardVectorWrapper, FuzzyRewardWrapper


def _upright_system(top: float = 1.0) -> CenterAverageSystem:
    """Reward high when the pole angle (CartPole obs[2]) is near zero."""
    ang = LinguisticVariable.uniform("angle", -0.21, 0.21, ("neg", "zero", "pos"))
    vel = LinguisticVariable.uniform("ang_vel", -2.0, 2.0, ("neg", "zero", "pos"))
    r = LinguisticVariable.uniform("reward", 0.0, top, ("low", "mid", "high"))
    rules = [f"IF angle IS {a} AND ang_vel IS {v} THEN reward IS "
             f"{'high' if a == 'zero' and v == 'zero' else 'mid' if 'zero' in (a, v) else 'low'}"
             for a in ("neg", "zero", "pos") for v in ("neg", "zero", "pos")]
    return CenterAverageSystem((ang, vel), (r,), tuple(rules))


def test_callable_with_index_features_and_batches() -> None:
    system = _upright_system()
    fr = FuzzyReward(system, {"angle": 2, "ang_vel": 3})
    obs = np.array([0.0, 0.0, 0.05, -0.3])
    assert fr(obs) == infer(system, {"angle": 0.05, "ang_vel": -0.3})["reward"]
    batch = np.stack([obs, np.zeros(4), np.array([0, 0, 0.2, 1.9])])
    got = fr(batch)
    assert got.shape == (3,) and got[1] == pytest.approx(1.0) and got[2] < got[0] < 1.0
    fr2 = FuzzyReward(system, lambda o, info: {"angle": o[2], "ang_vel": info["w"]})
    assert fr2(obs, {"w": -0.3}) == fr(obs)
    with pytest.raises(ConfigError, match="no index for inputs ang_vel"):
        FuzzyReward(system, {"angle": 2})
    with pytest.raises(ConfigError, match="output"):
        FuzzyReward(system, {"angle": 2, "ang_vel": 3}, output="nope")


@pytest.mark.parametrize("mode", ["replace", "add"])
def test_wrapper_replaces_or_adds(mode: str) -> None:
    system = _upright_system()
    env = FuzzyRewardWrapper(gym.make("CartPole-v1"), system, {"angle": 2, "ang_vel": 3},
                             mode=mode, weight=0.5)
    obs, _ = env.reset(seed=3)
    env.action_space.seed(3)
    for _ in range(20):
        obs, reward, term, trunc, info = env.step(env.action_space.sample())
        fuzzy = infer(system, {"angle": float(obs[2]), "ang_vel": float(obs[3])})["reward"]
        assert info["fuzzy_reward"] == pytest.approx(fuzzy)
        assert info["env_reward"] == 1.0
        expect = fuzzy if mode == "replace" else 1.0 + 0.5 * fuzzy
        assert reward == pytest.approx(expect)
        if term or trunc:
            break
    with pytest.raises(ConfigError, match="mode"):
        FuzzyRewardWrapper(gym.make("CartPole-v1"), system, {"angle": 2, "ang_vel": 3},
                           mode="mul")


def test_vector_wrapper_batched_and_autoreset() -> None:
    system = _upright_system()
    venv = gym.make_vec("CartPole-v1", num_envs=3, vectorization_mode="sync")
    env = FuzzyRewardVectorWrapper(venv, system, {"angle": 2, "ang_vel": 3})
    env.reset(seed=1)
    prev_done = np.zeros(3, dtype=bool)
    saw_reset_step = False
    for _ in range(60):
        obs, rewards, term, trunc, info = env.step(np.ones(3, dtype=np.int64))
        expect = FuzzyReward(system, {"angle": 2, "ang_vel": 3})(obs)
        assert rewards.shape == (3,)
        for i in range(3):
            if prev_done[i]:  # next-step autoreset: no transition, keep the env's reward
                assert rewards[i] == info["env_reward"][i] == 0.0
                saw_reset_step = True
            else:
                assert rewards[i] == pytest.approx(expect[i])
        prev_done = np.logical_or(term, trunc)
    assert saw_reset_step


def test_an_overflowing_reward_stops_at_the_step_it_appears() -> None:
    """Before: weight × output past the float range was returned as inf, silently."""
    from fuzzyrl.errors import NonFiniteError

    env = FuzzyRewardWrapper(gym.make("CartPole-v1"), _upright_system(10.0), {"angle": 2, "ang_vel": 3},
                             mode="add", weight=1e308, source="upright.fcl")
    env.reset(seed=0)
    env.steps = 41
    with pytest.raises(NonFiniteError, match=r"^step 42: reward from the fuzzy reward 'upright.fcl' is inf "
                                             r"\(env reward 1 \+ weight 1e\+308 × output .* overflowed\)"):
        env.step(0)
    venv = FuzzyRewardVectorWrapper(gym.make_vec("CartPole-v1", num_envs=2), _upright_system(10.0),
                                    {"angle": 2, "ang_vel": 3}, mode="add", weight=1e308)
    venv.reset(seed=0)
    with pytest.raises(NonFiniteError, match=r"^step 1, sub-env 0: reward from the fuzzy reward"):
        venv.step(np.zeros(2, dtype=np.int64))

