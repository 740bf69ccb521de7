"""LARC, the linear-associator reinforcement-comparison learner (RL survey §4.2)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from scipy import stats

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import LARC, LinearRewardInaction, ScriptedStream
from fuzzyrl.agents.larc import noise_from_uniform
from fuzzyrl.errors import ConfigError


def task() -> gym.Env:
    return gym.make("fuzzyrl/AssociativeBandit-v0")


def test_update_by_hand() -> None:
    agent = LARC(None, alpha=0.5, beta=0.2, n_inputs=3)
    agent.w[:] = [0.1, -0.2, 0.3, 0.0]
    agent.v[:] = [0.2, 0.1, 0.0, 0.3]
    i = np.array([1.0, 0.0, 1.0])
    delta = agent.update(i, 1, 1.0)
    # p = v·(1, 0, 1, 1) = 0.5; r − p = 0.5
    assert delta == pytest.approx(0.5)
    assert agent.w.tolist() == pytest.approx([0.1 + 0.125, -0.2, 0.3 + 0.125, 0.125])
    assert agent.v.tolist() == pytest.approx([0.3, 0.1, 0.1, 0.4])
    delta = agent.update(i, 0, 0.0)  # p = 0.8, r − p = −0.8, y − ½ = −½
    assert delta == pytest.approx(-0.8)
    assert agent.w.tolist() == pytest.approx([0.425, -0.2, 0.625, 0.325])
    assert agent.v.tolist() == pytest.approx([0.14, 0.1, -0.06, 0.24])


def test_without_bias_the_input_is_the_observation() -> None:
    agent = LARC(None, alpha=1.0, beta=1.0, bias=False, n_inputs=2)
    agent.update([1.0, 0.5], 1, 1.0)
    assert agent.w.tolist() == [0.5, 0.25] and agent.v.tolist() == [1.0, 0.5]
    assert agent.prediction([1.0, 0.5]) == 1.25


def test_noise_distributions_from_one_uniform() -> None:
    for u in (0.01, 0.3, 0.5, 0.975):
        assert noise_from_uniform(u, "gaussian", 0.3) == pytest.approx(0.3 * stats.norm.ppf(u), abs=1e-9)
        assert noise_from_uniform(u, "logistic", 2.0) == pytest.approx(2.0 * stats.logistic.ppf(u), abs=1e-9)
    assert np.isfinite(noise_from_uniform(0.0, "gaussian", 1.0))


def test_action_is_threshold_of_weights_plus_noise() -> None:
    agent = LARC(None, theta=0.2, noise_scale=0.1, n_inputs=1)
    agent.w[:] = [0.25, 0.0]
    agent.rng = ScriptedStream([0.5, 0.2, 0.4, 0.31])
    # w·i = 0.25; noise 0 → 1; 0.1·Φ⁻¹(0.2) = −0.084 → 0; 0.1·Φ⁻¹(0.4) = −0.025 → 1; Φ⁻¹(0.31) → −0.0496 → 1
    assert [agent.predict([1.0], deterministic=False)[0] for _ in range(4)] == [1, 0, 1, 1]
    assert agent.predict([1.0])[0] == 1 and agent.rng.draws == 4
    agent.theta = 0.3
    assert agent.predict([1.0])[0] == 0


def test_logistic_noise_gives_the_sigmoid_choice_probability() -> None:
    agent = LARC(None, noise="logistic", noise_scale=0.5, n_inputs=1, seed=0)
    agent.w[:] = [0.4, 0.0]
    ys = [agent.predict([1.0], deterministic=False)[0] for _ in range(20000)]
    assert np.mean(ys) == pytest.approx(1 / (1 + np.exp(-0.8)), abs=0.01)


def test_golden_run_seed3() -> None:
    agent = LARC(task(), seed=3).learn(500)
    assert agent.w.tolist() == pytest.approx([4.06010851, -2.97590923, -0.2109681, -0.55361905], abs=1e-7)
    assert agent._ep_return == 335.0


def test_larc_learns_the_association_a_single_automaton_cannot() -> None:
    larc = LARC(task(), seed=1).learn(3000)
    automaton = LinearRewardInaction(task(), a=0.05, seed=1).learn(3000)
    assert larc.episode_returns[-1] / 1000 > 0.7
    assert automaton.episode_returns[-1] / 1000 < 0.6
    env = task().unwrapped
    greedy = [larc.predict(p)[0] for p in env.patterns]
    assert greedy == env.success.argmax(axis=1).tolist()


def test_save_load_continues_identically(tmp_path) -> None:
    env_a, env_b = task(), task()
    a = LARC(env_a, alpha=0.3, noise="logistic", seed=6).learn(1200)
    path = a.save(tmp_path / "larc.zip")
    a.learn(700)
    LARC(env_b, alpha=0.3, noise="logistic", seed=6).learn(1200)
    b = LARC.load(path, env=env_b).learn(700)
    assert np.array_equal(a.w, b.w) and np.array_equal(a.v, b.v)
    assert a.episode_returns == b.episode_returns and a._ep_return == b._ep_return


@pytest.mark.parametrize(
    "kwargs",
    [
        {"alpha": 0.0},
        {"beta": -1.0},
        {"noise": "uniform"},
        {"noise_scale": 0.0},
        {"theta": float("inf")},
        {"bias": "yes"},
        {"n_inputs": 5},
    ],
)
def test_bad_parameters_raise_at_construction(kwargs: dict) -> None:
    with pytest.raises(ConfigError):
        LARC(task(), **kwargs)


def test_unsuitable_spaces_are_refused() -> None:
    with pytest.raises(ConfigError, match=r"larc cannot learn here: the action space Discrete\(3\) is not Discrete"):
        LARC(gym.make("fuzzyrl/BernoulliBandit-v0", probs=[0.1, 0.2, 0.3]))
    with pytest.raises(ConfigError, match=r"observation space Discrete\(1\) is not a Box or MultiBinary.*larc accepts"):
        LARC(gym.make("fuzzyrl/BernoulliBandit-v0"))
    with pytest.raises(ConfigError, match="n_inputs"):
        LARC(None)
    with pytest.raises(ConfigError, match="size"):
        LARC(None, n_inputs=2).predict([1.0, 0.0, 1.0])
