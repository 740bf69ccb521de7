"""Fuzzy Q-learning against golden trajectories: short seeded runs recorded before the
per-step path and the compiled robot loop were made to share one arithmetic (q-values,
episode returns and lengths, to the bit), on every robot world (both paths) and on two plain
Gymnasium envs (the per-step path, with ε-greedy and Boltzmann exploration)."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from test_fql_compiled import CASES

import fuzzyrl  # noqa: F401  (registers the envs)
from fuzzyrl.agents import Boltzmann, EpsilonGreedy, FuzzyQLearning

GOLDEN = json.loads((Path(__file__).parent / "data" / "fql_golden.json").read_text())


def _check(agent: FuzzyQLearning, want: dict) -> None:
    assert agent.num_timesteps == want["num_timesteps"]
    assert agent.episode_lengths == want["lengths"]
    assert agent.episode_returns == want["returns"]  # floats compared exactly
    for q, w in zip(agent.q, want["q"], strict=True):
        assert np.array_equal(q, np.array(w))


@pytest.mark.parametrize("fast_path", [None, False], ids=["compiled", "per step"])
@pytest.mark.parametrize("case", list(CASES))
def test_robot_worlds_give_the_golden_trajectory(case: str, fast_path: bool | None) -> None:
    agent = CASES[case](7)
    agent.learn(total_timesteps=1500, fast_path=fast_path)
    _check(agent, GOLDEN[case])


def test_gymnasium_envs_give_the_golden_trajectory() -> None:
    agent = FuzzyQLearning(gymnasium.make("MountainCarContinuous-v0"), "robot_goal_seeking", seed=11,
                           q_init="random", exploration=EpsilonGreedy(0.2))
    agent.learn(total_timesteps=1200)
    _check(agent, GOLDEN["gymnasium MountainCarContinuous"])
    agent = FuzzyQLearning(gymnasium.make("Pendulum-v1"), "robot_goal_seeking", seed=5, inputs=[2, 1],
                           candidates="labels", exploration=Boltzmann(0.3))
    agent.learn(total_timesteps=600)
    _check(agent, GOLDEN["gymnasium Pendulum, Boltzmann"])
