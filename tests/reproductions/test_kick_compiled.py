"""The kick reproduction's compiled episodes and greedy test give the per-step loop's numbers
(``agent.learn`` with the recorder, ``greedy_performance`` on a fresh env): the same Q-table,
visit counts, ρ, records, greedy curves and generator states, for every configuration."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.errors import ConfigError
from fuzzyrl.reproductions.kick import CONFIGS, KickRecorder, greedy_performance, make_learner, train
from fuzzyrl.reproductions.kick_episodes import CompiledTraining, compiled_greedy_performance


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_compiled_training_equals_the_per_step_loop(config: str) -> None:
    slow = train(config, seed=4, episodes=100, compiled=False)
    fast = train(config, seed=4, episodes=100, compiled=True)
    np.testing.assert_array_equal(fast.greedy_success, slow.greedy_success)
    np.testing.assert_array_equal(fast.greedy_speed, slow.greedy_speed)
    for name in ("speed", "success", "rho", "r_value"):
        assert getattr(fast.recorder, name) == getattr(slow.recorder, name), name
    assert len(fast.recorder.success) == 100


@pytest.mark.parametrize("config", ["rlearning_fuzzy", "qlearning_sparse", "rlearning_outcome"])
def test_the_learner_and_the_envs_are_left_in_the_same_state(config: str) -> None:
    (a1, b1), (a2, b2) = make_learner(config, 7), make_learner(config, 7)
    rec = KickRecorder(b1)
    for _ in range(3):  # three calls: each continues where the last one stopped
        a1.learn(total_episodes=37, callback=rec)
    compiled = CompiledTraining(a2, b2)
    for _ in range(3):
        compiled.learn(37)
    np.testing.assert_array_equal(a2.q_table, a1.q_table)
    np.testing.assert_array_equal(a2.visits, a1.visits)
    assert a2.num_timesteps == a1.num_timesteps and getattr(a2, "rho", 0.0) == getattr(a1, "rho", 0.0)
    assert a2.rng.random() == a1.rng.random() and b2.np_random.random() == b1.np_random.random()
    np.testing.assert_array_equal(b2.ball_pos, b1.ball_pos)
    assert b2.kicks == b1.kicks
    if hasattr(a1.env, "steps"):
        assert a2.env.steps == a1.env.steps


def test_greedy_test_with_ties_and_without() -> None:
    rng = np.random.default_rng(0)
    tables = [np.zeros((241, 21)), rng.random((241, 21)), np.round(rng.random((241, 21)), 1)]
    for table in tables:
        assert compiled_greedy_performance(table, 3, 55) == greedy_performance(table, 3, 55)


def test_other_starts_and_rewards_are_refused() -> None:
    from fuzzyrl.agents import QLearning
    from fuzzyrl.envs.kick import RoboCupKickEnv

    ring = RoboCupKickEnv(start="ring")
    with pytest.raises(ConfigError, match="start='ring'"):
        CompiledTraining(QLearning(ring, seed=0), ring)
    agent, _ = make_learner("qlearning_sparse", 0)
    with pytest.raises(ConfigError, match="kick env itself"):
        CompiledTraining(agent, RoboCupKickEnv())
