"""Policy evaluation, policy iteration and the value loss of a greedy policy, against hand
solutions and value iteration."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.envs.grid.cliff import CliffWorld
from fuzzyrl.envs.grid.maze import MazeWorld
from fuzzyrl.envs.grid.poole import PooleGridWorld
from fuzzyrl.errors import ConfigError
from fuzzyrl.planning.policy_iteration import (
    greedy_actions,
    policy_evaluation,
    policy_iteration,
    q_from_values,
    value_loss,
)
from fuzzyrl.planning.value_iteration import value_iteration

# The tiny MDP of test_value_iteration, gamma = 0.5:
#   state 0: a0 stays (r 0); a1 goes to state 1 (r 1)
#   state 1: a0 stays (r 2); a1 ends the episode with r 5
# Optimal by hand: V = (3.5, 5), policy (a1, a1).
TINY = {
    0: {0: [(1.0, 0, 0.0, False)], 1: [(1.0, 1, 1.0, False)]},
    1: {0: [(1.0, 1, 2.0, False)], 1: [(1.0, 0, 5.0, True)]},
}


def test_policy_evaluation_by_hand() -> None:
    # (a0, a0): V0 = 0 (stays forever with 0); V1 = 2 / (1 - 0.5) = 4.
    assert policy_evaluation(TINY, [0, 0], 0.5) == pytest.approx([0.0, 4.0])
    # (a1, a0): V1 = 4, V0 = 1 + 0.5 * 4 = 3.
    assert policy_evaluation(TINY, [1, 0], 0.5) == pytest.approx([3.0, 4.0])
    # (a1, a1): V1 = 5 (ends), V0 = 1 + 2.5.
    assert policy_evaluation(TINY, [1, 1], 0.5) == pytest.approx([3.5, 5.0])


def test_policy_iteration_by_hand_and_against_value_iteration() -> None:
    v, q, pi = policy_iteration(TINY, 0.5)
    assert v == pytest.approx([3.5, 5.0])
    assert q == pytest.approx(np.array([[1.75, 3.5], [4.5, 5.0]]))
    assert pi.tolist() == [1, 1]
    for env, gamma in ((PooleGridWorld(), 0.9), (PooleGridWorld(noise=0.0, random_restarts=False), 0.9),
                       (MazeWorld(), 0.9), (CliffWorld(is_slippery=True), 0.95)):  # fmt: skip
        v_pi, q_pi, _ = policy_iteration(env, gamma)
        v_vi, q_vi = value_iteration(env, gamma)
        assert v_pi == pytest.approx(v_vi, abs=1e-7)
        assert q_pi == pytest.approx(q_vi, abs=1e-7)


def test_undiscounted_cliff_by_policy_evaluation() -> None:
    # the greedy policy of the undiscounted optimum walks the cliff edge: -13 from the start
    env = CliffWorld()
    _, q = value_iteration(env, 1.0)
    v = policy_evaluation(env, greedy_actions(q), 1.0)
    assert v[env.start_state_index] == pytest.approx(-13.0)
    # a policy that never ends the episode has no finite undiscounted value
    with pytest.raises(ConfigError, match="unbounded"):
        policy_evaluation(env, np.zeros(env.tables.n_states, dtype=np.int64), 1.0)


def test_value_loss_by_hand() -> None:
    # Q whose greedy policy is (a0, a1): state 0 stays forever (V^π = 0 vs V* = 3.5),
    # state 1 is optimal (5 vs 5).
    q = np.array([[2.0, 1.0], [0.0, 1.0]])
    assert value_loss(TINY, q, 0.5) == pytest.approx([3.5, 0.0])
    # the optimal Q loses nothing; ties go to the lowest index (a0 in state 0 here loses 3.5)
    assert value_loss(TINY, np.array([[0.0, 3.5], [4.5, 5.0]]), 0.5) == pytest.approx([0.0, 0.0])
    assert value_loss(TINY, np.array([[1.0, 1.0], [0.0, 1.0]]), 0.5) == pytest.approx([3.5, 0.0])


def test_value_loss_of_a_one_step_mistake_on_poole() -> None:
    # a policy optimal except in state s, where it takes the worst action: since V^π ≤ V*,
    # V^π(s) = r + γ E V^π(s') ≤ Q*(s, π(s)), so the loss at s is at least V*(s) − Q*(s, π(s)).
    env, gamma = PooleGridWorld(), 0.9
    v_star, q_star = value_iteration(env, gamma)
    q = q_star.copy()
    s = 55
    worst = int(np.argmin(q_star[s]))
    q[s, worst] = q_star[s].max() + 1.0
    loss = value_loss(env, q, gamma, v_star=v_star)
    assert loss[s] >= v_star[s] - q_star[s, worst] - 1e-9
    assert loss.min() >= -1e-9
    assert np.flatnonzero(loss > 1e-9).size >= 1
    assert value_loss(env, q_star, gamma) == pytest.approx(np.zeros(100), abs=1e-7)


def test_q_from_values_is_one_backup() -> None:
    v = np.array([3.5, 5.0])
    assert q_from_values(TINY, v, 0.5) == pytest.approx(np.array([[1.75, 3.5], [4.5, 5.0]]))


def test_bad_input_is_refused() -> None:
    with pytest.raises(ConfigError, match="policy must be 2 action indices"):
        policy_evaluation(TINY, [0], 0.5)
    with pytest.raises(ConfigError, match=r"policy\[1\] = 2 is not an action"):
        policy_evaluation(TINY, [0, 2], 0.5)
    with pytest.raises(ConfigError, match="gamma"):
        policy_iteration(TINY, 1.5)
    with pytest.raises(ConfigError, match="max_iterations"):
        policy_iteration(TINY, 0.5, max_iterations=0)
    with pytest.raises(ConfigError, match="shape"):
        greedy_actions(np.zeros(3))
