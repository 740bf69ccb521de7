"""Value iteration against hand solutions, CliffWorld's known optimum, and the Bellman
equation on Poole's world."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
import pytest

import fuzzyrl  # noqa: F401 - registers the worlds
from fuzzyrl.envs.grid.cliff import CliffWorld
from fuzzyrl.envs.grid.maze import MazeWorld
from fuzzyrl.envs.grid.poole import PooleGridWorld
from fuzzyrl.errors import ConfigError
from fuzzyrl.planning.value_iteration import backup, bellman_terms, greedy_policy, outcome_arrays, value_iteration

# Two states, two actions, gamma = 0.5:
#   state 0: a0 stays (r 0); a1 goes to state 1 (r 1)
#   state 1: a0 stays (r 2); a1 ends the episode with r 5
# By hand: V1 = max(2 + V1/2, 5) = 5 (staying forever is worth only 4), Q1 = (4.5, 5);
#          V0 = max(V0/2, 1 + 5/2) = 3.5, Q0 = (1.75, 3.5).
TINY = {
    0: {0: [(1.0, 0, 0.0, False)], 1: [(1.0, 1, 1.0, False)]},
    1: {0: [(1.0, 1, 2.0, False)], 1: [(1.0, 0, 5.0, True)]},
}


def test_tiny_mdp_by_hand() -> None:
    v, q = value_iteration(TINY, gamma=0.5)
    assert v == pytest.approx([3.5, 5.0], abs=1e-9)
    assert q == pytest.approx(np.array([[1.75, 3.5], [4.5, 5.0]]), abs=1e-9)
    assert greedy_policy(q) == [{1}, {1}]


def test_tiny_stochastic_mdp_by_hand() -> None:
    # state 0, a0: r 1, then 0 or 1 with 1/2 each; a1: r 0 to state 1.  State 1 absorbs (r 0).
    # V1 = 0; V0 = max(1 + 0.9 (V0 + V1) / 2, 0.9 V1) -> V0 = 1 / (1 - 0.45).
    model = {
        0: {0: [(0.5, 0, 1.0, False), (0.5, 1, 1.0, False)], 1: [(1.0, 1, 0.0, False)]},
        1: {0: [(1.0, 1, 0.0, False)], 1: [(1.0, 1, 0.0, False)]},
    }
    v, q = value_iteration(model, gamma=0.9)
    assert v == pytest.approx([1 / 0.55, 0.0], abs=1e-8)
    assert greedy_policy(q) == [{0}, {0, 1}]


def test_cliff_undiscounted_optimum_is_minus_13() -> None:
    env = CliffWorld()
    v, q = value_iteration(env, gamma=1.0)
    assert v[env.start_state_index] == pytest.approx(-13.0)
    assert v[env.goal_state_index - 1] == pytest.approx(-1.0)
    policy = greedy_policy(q)
    # the optimal path: up, right along the cliff edge, down into the goal
    assert 0 in policy[36]
    assert all(1 in policy[24 + c] for c in range(11))
    assert 2 in policy[35]


def test_model_forms_agree() -> None:
    env = PooleGridWorld()
    ref = value_iteration(env.tables, 0.9)[1]
    for model in (env, gymnasium.make("fuzzyrl/PooleGridWorld-v0"), env.P):
        assert value_iteration(model, 0.9)[1] == pytest.approx(ref, abs=1e-9)
    ours = value_iteration(CliffWorld(is_slippery=True), 1.0)[0]
    theirs = value_iteration(gymnasium.make("CliffWalking-v1", is_slippery=True).unwrapped, 1.0)[0]
    assert ours == pytest.approx(theirs, abs=1e-8)


def test_poole_values_satisfy_bellman() -> None:
    env = PooleGridWorld()
    gamma = 0.9
    v, q = value_iteration(env, gamma)
    for s, acts in env.P.items():
        for a, outs in acts.items():
            backup = sum(p * (r + (0.0 if t else gamma * v[s2])) for p, s2, r, t in outs)
            assert abs(q[s, a] - backup) < 1e-8, (s, a)
        assert v[s] == max(q[s])
    # the +10 cell is the best place to be; acting anywhere near it heads for it
    assert int(np.argmax(v)) == 89


def test_maze_greedy_policy_is_the_shortest_paths() -> None:
    env = MazeWorld()
    _, q = value_iteration(env, 0.9)
    policy = greedy_policy(q)
    dist = env.shortest_distance
    for s in env.free_states:
        r, c = env.cell(int(s))
        shorter = set()
        for a, (dr, dc) in enumerate(env.action_moves):
            nr, nc = r + dr, c + dc
            if 0 <= nr < dist.shape[0] and 0 <= nc < dist.shape[1]:
                if dist[nr, nc] == dist[r, c] - 1:
                    shorter.add(a)
        assert policy[int(s)] == shorter, (r, c)


def test_continuing_task_with_gamma_one_does_not_converge() -> None:
    with pytest.raises(ConfigError, match="not converged after max_iterations=200"):
        value_iteration(PooleGridWorld(), 1.0, max_iterations=200)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"gamma": -0.1}, "gamma"),
        ({"gamma": 1.01}, "gamma"),
        ({"gamma": 0.9, "theta": 0.0}, "theta"),
        ({"gamma": 0.9, "max_iterations": 0}, "max_iterations"),
    ],
)
def test_arguments_are_validated(kwargs: dict[str, Any], pattern: str) -> None:
    with pytest.raises(ConfigError, match=pattern):
        value_iteration(TINY, **kwargs)


def test_bad_models_are_refused() -> None:
    with pytest.raises(ConfigError, match="not TransitionTables"):
        outcome_arrays(42)
    with pytest.raises(ConfigError, match="every state"):
        value_iteration({0: {0: [(1.0, 0, 0.0, False)]}, 2: {0: []}}, 0.9)
    with pytest.raises(ConfigError, match="not in"):
        value_iteration({0: {0: [(1.0, 3, 0.0, False)]}}, 0.9)


def test_greedy_policy_ties_and_shape() -> None:
    q = np.array([[1.0, 1.0 + 1e-9, 0.5], [0.0, -1.0, -2.0]])
    assert greedy_policy(q) == [{0, 1}, {0}]
    assert greedy_policy(q, atol=0.0) == [{1}, {0}]
    with pytest.raises(ConfigError, match="shape"):
        greedy_policy(np.zeros(3))


def test_the_backup_of_a_dense_model_is_that_of_its_outcomes() -> None:
    """The multiple-model learner backs up a dense model ``c[S, A, S]``; value iteration the
    outcome arrays: one backup, the same numbers (Poole's world written both ways)."""
    prob, nxt, rew, term = outcome_arrays(PooleGridWorld())
    exp_r, cont = bellman_terms(prob, rew, term)
    n_s, n_a, k = prob.shape
    dense = np.zeros((n_s, n_a, n_s))
    for s in range(n_s):
        for a in range(n_a):
            np.add.at(dense[s, a], nxt[s, a], cont[s, a])
    v = np.random.default_rng(0).normal(size=n_s)
    np.testing.assert_allclose(backup(exp_r, dense, None, v, 0.9), backup(exp_r, cont, nxt, v, 0.9), rtol=1e-12)
    v_star, q_star = value_iteration(PooleGridWorld(), 0.9)
    np.testing.assert_allclose(backup(exp_r, dense, None, v_star, 0.9), q_star, atol=1e-9)
