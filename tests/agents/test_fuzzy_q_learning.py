"""Fuzzy Q-learning (Cherroun & Boumehraz 2012 Table II): eqs. 10-11 and the TD update on a 2-rule system by
hand, the untrained controller equals the rule base, learning, save/load, determinism."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest

import fuzzyrl  # noqa: F401  (registers the envs)
from fuzzyrl.agents import EpsilonGreedy, FuzzyQLearning, make_agent
from fuzzyrl.envs.robot import RobotGoalSeeking
from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy import LinguisticVariable, SugenoSystem, Term, infer, load_builtin, read_fcl, write_fcl
from fuzzyrl.reproductions.robot_common import GOAL_TEST_STARTS, success_rate


def _tiny() -> SugenoSystem:
    x = LinguisticVariable("x", 0.0, 1.0, (Term("lo", "triangle", (0, 0, 1)), Term("hi", "triangle", (0, 1, 1))))
    y = LinguisticVariable("y", -1.0, 1.0, (Term("neg", "singleton", (-0.5,)), Term("pos", "singleton", (0.5,))))
    return SugenoSystem((x,), (y,), ("IF x IS lo THEN y IS neg", "IF x IS hi THEN y IS pos"), name="tiny")


def test_eqs_10_11_and_td_update_by_hand() -> None:
    agent = FuzzyQLearning(None, _tiny(), alpha=0.5, gamma=0.9, exploration="greedy", spread=0.25, seed=0)
    # candidates around each rule's conclusion, the rule's own first: -0.5, -0.75, -0.25 / 0.5, 0.25, 0.75
    assert agent.a[0] == pytest.approx(np.array([[-0.5, -0.75, -0.25], [0.5, 0.25, 0.75]]))
    agent.q[0][:] = [[0.0, 1.0, 0.5], [2.0, 0.0, 3.0]]
    action, choices, ws = agent.act(np.array([0.25]))
    w = np.array([0.75, 0.25])  # triangles at x = 0.25, already summing to 1
    assert ws[0] == pytest.approx(w)
    assert choices[0].tolist() == [1, 2]  # greedy per rule
    assert action[0] == pytest.approx(0.75 * -0.75 + 0.25 * 0.75)  # eq. 10
    q_sa = 0.75 * 1.0 + 0.25 * 3.0  # eq. 11
    assert agent.quality(ws[0], choices[0]) == pytest.approx(q_sa)
    v_next = 0.4 * 1.0 + 0.6 * 3.0  # V(s') at x = 0.6: w = (0.4, 0.6), max_j q = (1, 3)
    td = 2.0 + 0.9 * v_next - q_sa
    (got,) = agent.update(choices, ws, 2.0, np.array([0.6]), terminated=False)
    assert got == pytest.approx(td)
    assert agent.q[0] == pytest.approx(np.array([[0.0, 1.0 + 0.5 * td * 0.75, 0.5], [2.0, 0.0, 3.0 + 0.5 * td * 0.25]]))
    q_now = agent.quality(ws[0], choices[0])
    (term_td,) = agent.update(choices, ws, 1.0, np.array([0.6]), terminated=True)  # no bootstrap at a terminal state
    assert term_td == pytest.approx(1.0 - q_now)


def test_untrained_greedy_controller_is_the_rule_base() -> None:
    system = load_builtin("robot_wall_following")
    agent = FuzzyQLearning(None, system, learn_outputs=("steering",), seed=0)
    rng = np.random.default_rng(1)
    for d in rng.uniform(0, 2, (20, 3)):
        want = infer(system, dict(zip(system.input_names, d.tolist(), strict=True)))
        got = agent.predict(d)[0]
        assert got == pytest.approx([want["steering"], want["velocity"]])
    assert agent.a[1].shape == (8, 1)  # velocity is not learned


def test_policy_system_keeps_the_best_conclusions() -> None:
    agent = FuzzyQLearning(None, _tiny(), exploration="greedy", spread=0.25, seed=0)
    agent.q[0][:] = [[0.0, 1.0, 0.5], [2.0, 0.0, 1.0]]
    sys2 = agent.policy_system()
    assert read_fcl(write_fcl(sys2)) == sys2
    for x in (0.0, 0.3, 1.0):
        w = np.array([1 - x, x])
        want = float(w @ np.array([-0.75, 0.5]))
        assert infer(sys2, {"x": x})["y"] == pytest.approx(want)
        assert agent.predict(np.array([x]))[0][0] == pytest.approx(want)


def _greedy_success(agent: FuzzyQLearning) -> float:
    return success_rate(RobotGoalSeeking(), lambda o: agent.predict(o)[0], GOAL_TEST_STARTS[::4], 200)


def test_learns_goal_seeking_without_prior() -> None:
    env = gymnasium.make("fuzzyrl/RobotGoalSeeking-v0")
    agent = FuzzyQLearning(env, "robot_goal_seeking", candidates="labels", exploration=EpsilonGreedy(0.1), seed=3)
    before = _greedy_success(agent)
    agent.learn(total_episodes=30)
    after = _greedy_success(agent)
    assert before == 0.0 and after >= 0.75
    assert len(agent.episode_returns) == 30


def test_same_seed_same_numbers_and_save_load(tmp_path: object) -> None:
    def run(seed: int) -> FuzzyQLearning:
        env = gymnasium.make("fuzzyrl/RobotGoalSeeking-v0")
        return FuzzyQLearning(env, exploration=0.2, q_init="random", seed=seed).learn(total_timesteps=400)

    a, b, c = run(5), run(5), run(6)
    assert np.array_equal(a.q[0], b.q[0]) and a.episode_returns == b.episode_returns
    assert not np.array_equal(a.q[0], c.q[0])
    path = a.save(tmp_path / "fql.zip")  # type: ignore[operator]
    env = gymnasium.make("fuzzyrl/RobotGoalSeeking-v0")
    loaded = FuzzyQLearning.load(path, env=env)
    assert np.array_equal(loaded.q[0], a.q[0]) and np.array_equal(loaded.a[0], a.a[0])
    assert loaded.num_timesteps == 400 and loaded.episode_returns == a.episode_returns
    assert loaded.rng.random() == a.rng.random()  # the generator continues where it was
    assert loaded.system == a.system


def test_registry_and_bad_input() -> None:
    env = gymnasium.make("fuzzyrl/RobotGoalSeeking-v0")
    assert isinstance(make_agent("fuzzy_q_learning", env, seed=0), FuzzyQLearning)
    with pytest.raises(ConfigError, match="learn_outputs"):
        FuzzyQLearning(None, "robot_goal_seeking", learn_outputs=("speed",))
    with pytest.raises(ConfigError, match="action space"):
        FuzzyQLearning(gymnasium.make("fuzzyrl/RobotWallFollowing-v0"), "robot_goal_seeking")
    with pytest.raises(ConfigError, match="q_init"):
        FuzzyQLearning(None, q_init="ones")
    assert math.isfinite(FuzzyQLearning(None).value(np.array([3.0, 0.1]))[0])


def test_non_finite_inputs_and_td_errors_are_refused_before_q_changes() -> None:
    """Before: a NaN observation fired no rule and silently acted on the default, and an
    overflowing reward put inf/NaN into q (the agent could then not be saved and loaded)."""
    from fuzzyrl.errors import NonFiniteError

    agent = FuzzyQLearning(None, _tiny(), alpha=0.5, gamma=0.9, exploration="greedy", spread=0.25, seed=0)
    with pytest.raises(NonFiniteError, match=r"^step 1: fuzzy Q-learning's inputs \[nan\] from the observation"):
        agent.act(np.array([np.nan]))
    _, choices, ws = agent.act(np.array([0.25]))
    agent.update(choices, ws, 1e308, np.array([0.6]), terminated=False)
    before = agent.q[0].copy()
    with pytest.raises(NonFiniteError, match=r"^step 2: fuzzy Q-learning's TD error for output 'y' is inf"):
        agent.update(choices, ws, 1.7e308, np.array([0.6]), terminated=False)
    assert np.array_equal(agent.q[0], before) and np.isfinite(agent.q[0]).all()
