"""Relative value iteration: the gain of small unichain models by hand, Poole's world checked
against the stationary distribution of its optimal policy."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.envs.grid.cliff import CliffWorld
from fuzzyrl.envs.grid.poole import PooleGridWorld
from fuzzyrl.errors import ConfigError
from fuzzyrl.planning.policy_iteration import greedy_actions
from fuzzyrl.planning.relative_value_iteration import policy_gain, relative_value_iteration
from fuzzyrl.planning.value_iteration import outcome_arrays

# Two states, two actions; every action reaches both states, so every policy is unichain.
#   state 0: a0 r 1, next 0 or 1 with 1/2 each;   a1 r 0, next 0 w.p. 0.1, 1 w.p. 0.9
#   state 1: a0 r 3, next 0 w.p. 0.8, 1 w.p. 0.2; a1 r 2, next 0 w.p. 0.4, 1 w.p. 0.6
# A two-state chain with p(0→1) = x, p(1→0) = y spends y/(x+y) of its time in state 0.
# By hand, the gains of the four policies:
#   (a0, a0): x .5, y .8 -> (0.8·1 + 0.5·3) / 1.3 = 23/13 ≈ 1.769   <- optimal
#   (a0, a1): x .5, y .4 -> (0.4·1 + 0.5·2) / 0.9 = 14/9  ≈ 1.556
#   (a1, a0): x .9, y .8 -> (0.8·0 + 0.9·3) / 1.7 = 27/17 ≈ 1.588
#   (a1, a1): x .9, y .4 -> (0.4·0 + 0.9·2) / 1.3 = 18/13 ≈ 1.385
# Bias with h(0) = 0: ρ + h(0) = 1 + 0.5 h(1)  ->  h(1) = 2 (ρ - 1) = 20/13.
UNICHAIN = {
    0: {0: [(0.5, 0, 1.0, False), (0.5, 1, 1.0, False)], 1: [(0.1, 0, 0.0, False), (0.9, 1, 0.0, False)]},
    1: {0: [(0.8, 0, 3.0, False), (0.2, 1, 3.0, False)], 1: [(0.4, 0, 2.0, False), (0.6, 1, 2.0, False)]},
}


def test_gain_and_bias_by_hand() -> None:
    gain, h, q = relative_value_iteration(UNICHAIN)
    assert gain == pytest.approx(23 / 13, abs=1e-9)
    assert h == pytest.approx([0.0, 20 / 13], abs=1e-8)
    assert greedy_actions(q).tolist() == [0, 0]
    assert q.max(axis=1) == pytest.approx(h, abs=1e-8)
    # the other reference state shifts h, not the gain
    gain1, h1, _ = relative_value_iteration(UNICHAIN, reference_state=1)
    assert gain1 == pytest.approx(gain, abs=1e-9)
    assert h1 == pytest.approx(h - h[1], abs=1e-8)


def test_periodic_chain_needs_the_aperiodic_transform() -> None:
    # a deterministic 2-cycle: r 1 then r 0, forever; gain 1/2.  The plain sweep (τ = 1)
    # oscillates, the transform converges.
    cycle = {0: {0: [(1.0, 1, 1.0, False)]}, 1: {0: [(1.0, 0, 0.0, False)]}}
    assert relative_value_iteration(cycle)[0] == pytest.approx(0.5, abs=1e-9)
    with pytest.raises(ConfigError, match="not converged after max_iterations=500"):
        relative_value_iteration(cycle, aperiodicity=1.0, max_iterations=500)


def test_poole_gain_is_the_stationary_average_of_its_optimal_policy() -> None:
    env = PooleGridWorld()
    gain, _, q = relative_value_iteration(env)
    prob, nxt, rew, _ = outcome_arrays(env)
    pi = greedy_actions(q)
    rows = np.arange(100)
    chain = np.zeros((100, 100))
    np.add.at(chain, (np.repeat(rows, prob.shape[2]), nxt[rows, pi].ravel()), prob[rows, pi].ravel())
    w, vecs = np.linalg.eig(chain.T)
    stat = np.real(vecs[:, np.argmin(np.abs(w - 1.0))])
    stat /= stat.sum()
    assert gain == pytest.approx(float(stat @ (prob[rows, pi] * rew[rows, pi]).sum(axis=1)), abs=1e-8)
    assert policy_gain(env, pi) == pytest.approx(gain, abs=1e-8)
    assert 0.3 < gain < 1.0  # +10 every ~20 steps at best
    # without noise or restarts: (0,0) → (9,8) is 17 moves, then +10 on the 18th step
    assert relative_value_iteration(PooleGridWorld(noise=0.0, random_restarts=False))[0] == pytest.approx(10 / 18)


def test_policy_gain_of_every_policy_by_hand() -> None:
    hand = {(0, 0): 23 / 13, (0, 1): 14 / 9, (1, 0): 27 / 17, (1, 1): 18 / 13}
    for pi, gain in hand.items():
        assert policy_gain(UNICHAIN, np.array(pi)) == pytest.approx(gain, abs=1e-12)
    with pytest.raises(ConfigError, match="policy_gain: policy must be 2 action indices"):
        policy_gain(UNICHAIN, np.array([0, 2]))


def test_episodes_restart_from_the_start_distribution() -> None:
    # CliffWorld as a continuing task: every step costs 1 (the cliff 100), so the best gain is −1
    env = CliffWorld()
    gain, _, q = relative_value_iteration(env)
    assert gain == pytest.approx(-1.0, abs=1e-9)
    assert policy_gain(env, greedy_actions(q)) == pytest.approx(-1.0)
    # the same policy but right, into the cliff, from the start: −100 and back, forever
    walk_in = greedy_actions(q)
    walk_in[env.start_state_index] = 1
    assert policy_gain(env, walk_in) == pytest.approx(-100.0)
    ends = {0: {0: [(1.0, 0, 1.0, True)]}}
    with pytest.raises(ConfigError, match="no start distribution"):
        relative_value_iteration(ends)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [({"reference_state": 2}, "reference_state"), ({"aperiodicity": 0.0}, "aperiodicity"),
     ({"theta": 0.0}, "theta"), ({"max_iterations": 0}, "max_iterations")],
)  # fmt: skip
def test_arguments_are_validated(kwargs: dict, pattern: str) -> None:
    with pytest.raises(ConfigError, match=pattern):
        relative_value_iteration(UNICHAIN, **kwargs)
