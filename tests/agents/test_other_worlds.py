"""Tabular learners on Gymnasium's own envs and on every built-in world."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fuzzyrl
from fuzzyrl.agents import Boltzmann, ExpectedSarsa, QLearning, Sarsa
from fuzzyrl.agents.compiled.tabular import compiled_world
from fuzzyrl.envs.grid.poole import PooleGridWorld

TAXI = "Taxi-v4" if "Taxi-v4" in gym.registry else "Taxi-v3"


# Worlds with their own dynamics (changing mazes, bandits, plants, ...) run per step; the
# compiled TD kernel serves every world that is fully described by its transition tables.
COMPILED_IDS = [i for i in fuzzyrl.registered_ids() if compiled_world(gym.make(i)) is not None]


def test_the_grid_worlds_take_the_td_kernel():
    assert {"fuzzyrl/CliffWorld-v0", "fuzzyrl/MazeWorld-v0", "fuzzyrl/PooleGridWorld-v0"} <= set(COMPILED_IDS)


@pytest.mark.parametrize("env_id", COMPILED_IDS)
@pytest.mark.parametrize("cls", [QLearning, Sarsa, ExpectedSarsa])
def test_fast_equals_generic_on_every_builtin(env_id, cls):
    runs = []
    for fast in (True, False):
        agent = cls(gym.make(env_id), alpha="1/n", gamma=0.9, exploration=0.2, seed=8)
        runs.append(agent.learn(4000, fast_path=fast))
    assert np.array_equal(runs[0].q_table, runs[1].q_table)
    assert runs[0].episode_returns == runs[1].episode_returns


def test_continuing_env_without_time_limit_never_resets():
    agent = QLearning(PooleGridWorld(), alpha="1/n", gamma=0.9, seed=1).learn(5000)
    assert agent.episode_returns == []
    assert agent.num_timesteps == 5000
    assert agent.visits.sum() == 5000


@pytest.mark.parametrize("env_id", ["FrozenLake-v1", TAXI])
def test_learns_on_gymnasium_envs(env_id):
    env = gym.make(env_id)
    agent = QLearning(env, alpha=0.5, gamma=0.95, exploration=0.2, seed=0)
    agent.learn(30_000)
    assert agent.q_table.shape == (env.observation_space.n, env.action_space.n)
    assert agent.visits.sum() == 30_000
    action, state = agent.predict(env.reset(seed=0)[0])
    assert state is None and env.action_space.contains(action)


def test_taxi_greedy_policy_solves_after_training():
    env = gym.make(TAXI)
    agent = QLearning(env, alpha=0.5, gamma=0.95, exploration=0.1, seed=0).learn(200_000)
    returns = []
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            a, _ = agent.predict(obs)
            obs, r, term, trunc, _ = env.step(a)
            total += float(r)
            done = term or trunc
        returns.append(total)
    assert np.mean(returns) > 0  # a solved Taxi episode scores about +8; random play about −770


def test_tuple_observations_blackjack_are_flattened():
    env = gym.make("Blackjack-v1")
    agent = Sarsa(env, alpha=0.1, gamma=1.0, exploration=Boltzmann(1.0), seed=0)
    assert agent.n_states == 32 * 11 * 2
    agent.learn(5000)
    assert agent.visits.sum() == 5000
    obs, _ = env.reset(seed=1)
    idx = agent.obs_index(obs)
    assert agent._obs_indexer.unflatten(idx) == tuple(int(o) for o in obs)
    a, _ = agent.predict(obs)
    assert a in (0, 1)


def test_multidiscrete_observations_with_start():
    from gymnasium import spaces

    class Walk(gym.Env):
        observation_space = spaces.MultiDiscrete([3, 4], start=[1, -2])
        action_space = spaces.Discrete(2)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            self.pos = np.array([1, -2])
            return self.pos.copy(), {}

        def step(self, a):
            self.pos[1] = min(self.pos[1] + int(a), 1)
            return self.pos.copy(), float(a), bool(self.pos[1] == 1), False, {}

    agent = QLearning(Walk(), alpha=0.5, seed=0)
    assert agent.n_states == 12
    agent.learn(300)
    assert agent.visits.sum() == 300
    assert agent.obs_index(np.array([3, 1])) == 11


def test_predict_batches_and_stochastic_predict_draws():
    agent = QLearning(gym.make("fuzzyrl/CliffWorld-v0"), seed=0)
    agent.q_table[:, 1] = 1.0
    actions, _ = agent.predict(np.array([0, 5, 36]))
    assert actions.tolist() == [1, 1, 1]
    before = agent.rng.bit_generator.state
    agent.predict(3, deterministic=False)
    assert agent.rng.bit_generator.state != before
