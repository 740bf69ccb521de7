"""FQL's compiled loop (agents/compiled/fql.py) gives the per-step path's numbers bit for bit on
every robot world: q-values, episode returns and lengths, step counts, both generators' states
and the env's state afterwards; in pieces and mixing paths; with schedules, ties, Boltzmann, the
goal-seeking blend and an episode-watching callback; the greedy rollout equals the policy run per
step; what it refuses and why."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest

import fuzzyrl  # noqa: F401  (registers the envs)
from fuzzyrl.agents import Boltzmann, EpsilonGreedy, FuzzyQLearning, Linear
from fuzzyrl.agents.compiled.fql import GreedyController, refusal, total, weighted_sum
from fuzzyrl.envs.robot import RobotGoalSeeking, RobotWallFollowing
from fuzzyrl.errors import ConfigError
from fuzzyrl.reproductions import robot_obstacle_avoidance as avoid
from fuzzyrl.reproductions import robot_wall_following as wall
from fuzzyrl.reproductions.robot_common import rollout
from fuzzyrl.training.callbacks import BaseCallback


def _goal(seed: int, **kw: object) -> FuzzyQLearning:
    return FuzzyQLearning(gymnasium.make("fuzzyrl/RobotGoalSeeking-v0"), "robot_goal_seeking", seed=seed, **kw)


def _wall(seed: int) -> FuzzyQLearning:
    return wall.controller(seed, "random", gymnasium.wrappers.TimeLimit(wall.ShapeCycle(wall.SHAPES), 120))


def _avoid(seed: int, credit: str | None = None) -> FuzzyQLearning:
    return avoid.learner(avoid.make_env("obstacle_field"), seed, credit=credit)


def _robot(agent: FuzzyQLearning) -> object:
    u = agent.env.unwrapped
    return getattr(u, "robot_env", u)


def _same(a: FuzzyQLearning, b: FuzzyQLearning) -> None:
    assert all(np.array_equal(x, y) for x, y in zip(a.q, b.q, strict=True))
    assert a.episode_returns == b.episode_returns and a.episode_lengths == b.episode_lengths
    assert a.num_timesteps == b.num_timesteps and a._ep_return == b._ep_return and a._ep_len == b._ep_len
    assert np.array_equal(a._obs, b._obs)
    assert a.rng.bit_generator.state == b.rng.bit_generator.state  # the agent's generator
    ra, rb = _robot(a), _robot(b)
    assert ra.np_random.bit_generator.state == rb.np_random.bit_generator.state  # the env's (resets)
    assert ra.get_state() == rb.get_state()


CASES = {
    "goal, 3 candidates, random q": lambda s: _goal(s, candidates="around", spread=math.pi / 16, q_init="random"),
    "goal, labels, q = 0 (ties), schedules": lambda s: _goal(
        s, candidates="labels", alpha=Linear(0.5, 0.05, 800), exploration=EpsilonGreedy(Linear(0.5, 0.0, 600))),
    "goal, Boltzmann": lambda s: _goal(s, candidates="labels", exploration=Boltzmann(0.5)),
    "wall following, shapes in turn": _wall,
    "obstacles, goal-seeking blend": _avoid,
    "obstacles, blend, credit by the learned share": lambda s: _avoid(s, "learned_share"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_compiled_equals_per_step(case: str) -> None:
    a, b = CASES[case](3), CASES[case](3)
    a.learn(1200, fast_path=True)
    b.learn(1200, fast_path=False)
    assert len(a.episode_returns) >= 2
    _same(a, b)


def test_in_pieces_and_mixed_paths_with_an_episode_callback() -> None:
    class Ends(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.seen: list[tuple[float, int, int]] = []

        def on_episode_end(self, episode_return: float, episode_length: int) -> None:
            self.seen.append((episode_return, episode_length, self.agent.env.unwrapped.collisions))

    a, b = _avoid(1), _avoid(1)
    ca, cb = Ends(), Ends()
    a.learn(300, fast_path=True)
    a.learn(450, fast_path=False)
    a.learn(total_episodes=2, callback=ca, fast_path=True)
    b.learn(750, fast_path=False)
    b.learn(total_episodes=2, callback=cb, fast_path=False)
    _same(a, b)
    assert ca.seen == cb.seen and len(ca.seen) == 2
    assert a.env.full_control_collisions == b.env.full_control_collisions


def test_episode_budget_and_kernel_resets() -> None:
    a, b = _goal(5, candidates="labels"), _goal(5, candidates="labels")
    a.learn(total_episodes=40, fast_path=True)  # one start box: reset inside the kernel
    b.learn(total_episodes=40, fast_path=False)
    assert len(a.episode_returns) == 40
    _same(a, b)


def test_greedy_rollout_equals_the_policy_per_step() -> None:
    agent = _wall(2).learn(600)
    for shape in ("wall_corner", "wall_room"):
        fast = rollout(RobotWallFollowing(shape), GreedyController(agent), seed=11, max_steps=150)
        slow = rollout(RobotWallFollowing(shape), lambda o: agent.predict(o)[0], seed=11, max_steps=150)
        assert (fast.ret, fast.steps, fast.collisions, fast.reached) == (slow.ret, slow.steps, slow.collisions,
                                                                         slow.reached)
        assert np.array_equal(fast.path, slow.path) and np.array_equal(fast.distances, slow.distances)
    env = avoid.make_env("corridor")
    agent2 = _avoid(4)
    fast = rollout(env, GreedyController(agent2), seed=3, max_steps=80)
    slow = rollout(avoid.make_env("corridor"), lambda o: agent2.predict(o)[0], seed=3, max_steps=80)
    assert (fast.ret, fast.steps) == (slow.ret, slow.steps) and np.array_equal(fast.path, slow.path)


def test_refusals_name_the_reason() -> None:
    agent = _goal(0)
    with pytest.raises(ConfigError, match="watches every step"):
        agent.learn(10, callback=lambda info: None, fast_path=True)
    assert refusal(agent, None, FuzzyQLearning) is None
    human = FuzzyQLearning(gymnasium.wrappers.TimeLimit(RobotGoalSeeking(render_mode="ansi"), 50), seed=0)
    assert "render_mode" in str(refusal(human, None, FuzzyQLearning))
    wrapped = FuzzyQLearning(gymnasium.wrappers.TransformReward(RobotGoalSeeking(), lambda r: 2 * r), seed=0)
    assert "TransformReward" in str(refusal(wrapped, None, FuzzyQLearning))
    thesis = _goal(0, exploration=EpsilonGreedy(0.1, tie_break="random_start"))
    assert "per step" in str(refusal(thesis, None, FuzzyQLearning))

    class Mine(FuzzyQLearning):
        def _update_raw(self, *args: object, **kwargs: object) -> list[float]:
            return super()._update_raw(*args, **kwargs)  # type: ignore[arg-type]

    assert "overrides" in str(refusal(Mine(gymnasium.make("fuzzyrl/RobotGoalSeeking-v0")), None, FuzzyQLearning))


def test_the_shared_reductions_sum_in_index_order() -> None:
    w = np.array([1e16, 1.0, -1e16, 1.0])
    assert total(w) == ((1e16 + 1.0) - 1e16) + 1.0  # = 1.0, not a pairwise or compensated 2.0
    assert weighted_sum(w, np.ones(4)) == total(w)


def test_credit_weights_the_update_by_the_learned_share() -> None:
    a, b = _avoid(2, "learned_share"), _avoid(2)
    a.learn(800, fast_path=False)
    b.learn(800, fast_path=False)
    assert not all(np.array_equal(x, y) for x, y in zip(a.q, b.q, strict=True))  # the weighting changes learning
    agent = _avoid(0, "learned_share")
    w = [np.full(agent.m, 1.0 / agent.m) for _ in agent.a]
    c = [np.zeros(agent.m, dtype=np.int64) for _ in agent.a]
    q0 = agent.q[0].copy()
    agent._update_raw(c, w, -4.0, None, agent._credit_of({"learned_share": 0.0}))  # goal seeking steered alone
    assert np.array_equal(agent.q[0], q0)
    agent._update_raw(c, w, -4.0, None, agent._credit_of({"learned_share": 0.5}))
    half = agent.q[0] - q0
    agent.q[0][:] = q0
    agent._update_raw(c, w, -4.0, None, agent._credit_of({}))  # no share reported: full credit
    assert np.allclose(2.0 * half, agent.q[0] - q0) and half[:, 0].min() < 0.0
    with pytest.raises(ConfigError, match="credit"):
        agent._credit_of({"learned_share": 1.5})


def test_credit_survives_save_and_load(tmp_path: object) -> None:
    agent = _avoid(1, "learned_share")
    agent.learn(200)
    path = agent.save(tmp_path / "fql.zip")  # type: ignore[operator]
    back = FuzzyQLearning.load(path, env=avoid.make_env("obstacle_field"))
    assert back.credit == "learned_share" and all(np.array_equal(x, y) for x, y in zip(back.q, agent.q, strict=True))
    with pytest.raises(ConfigError, match="credit"):
        FuzzyQLearning(None, "robot_obstacle_avoidance", credit="")
