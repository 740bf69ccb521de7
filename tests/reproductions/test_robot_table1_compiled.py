"""robot_table1's compiled episodes and greedy test give the per-step loop's numbers: the
same Q-table, visit counts, rewards per step, episodes to learn and final success."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzyrl.reproductions.robot_table1 import SENSITIVITY, train_and_evaluate


@pytest.mark.parametrize(("n_states", "n_actions", "seed", "episodes", "exploration", "world"), [
    (9, 3, 0, 30, "epsilon", {}),
    (19, 5, 1, 40, "decaying", {}),
    (11, 3, 2, 25, "epsilon", SENSITIVITY["turn π/16"]),
    (13, 3, 3, 25, "epsilon", SENSITIVITY["reward at the end only"]),
    (11, 3, 4, 25, "decaying", SENSITIVITY["target 0.2 m"]),
])
def test_compiled_episodes_equal_the_per_step_loop(n_states, n_actions, seed, episodes, exploration, world) -> None:
    slow = train_and_evaluate(n_states, n_actions, seed, episodes, exploration, compiled=False, **world)
    fast = train_and_evaluate(n_states, n_actions, seed, episodes, exploration, compiled=True, **world)
    assert np.array_equal(fast.agent.q_table, slow.agent.q_table)
    assert np.array_equal(fast.agent.visits, slow.agent.visits)
    assert fast.agent.num_timesteps == slow.agent.num_timesteps
    assert np.array_equal(fast.reward_per_step, slow.reward_per_step)
    assert fast.greedy_episodes == slow.greedy_episodes or (math.isinf(fast.greedy_episodes)
                                                           and math.isinf(slow.greedy_episodes))
    assert fast.final_success == slow.final_success
    # the generators are left in the same state too
    assert fast.agent.rng.random() == slow.agent.rng.random()


def test_until_learned_stops_at_the_same_episode() -> None:
    slow = train_and_evaluate(9, 3, 5, 60, "epsilon", True, compiled=False)
    fast = train_and_evaluate(9, 3, 5, 60, "epsilon", True, compiled=True)
    assert len(fast.reward_per_step) == len(slow.reward_per_step)
    assert fast.greedy_episodes == slow.greedy_episodes
