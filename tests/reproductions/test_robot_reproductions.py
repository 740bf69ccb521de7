"""The robot reproductions (Cherroun & Boumehraz 2012): registered; their pieces on tiny budgets — Table I's
loop, explorations and criteria, the cached greedy test, FQL vs Q-learning runs, the
wall-following shape cycle and the Table III rules' behaviour under each sensor, the
obstacle-avoidance learner and its rule check; the interval helpers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzyrl.envs.robot import GoalSeekingBlend, RobotObstacleAvoidance, RobotWallFollowing
from fuzzyrl.envs.robot.goal_seeking import RobotGoalSeekingDiscrete
from fuzzyrl.reproductions import REPRODUCTIONS
from fuzzyrl.reproductions import robot_fql_goal as fql_goal
from fuzzyrl.reproductions import robot_obstacle_avoidance as avoid
from fuzzyrl.reproductions import robot_table1 as table1
from fuzzyrl.reproductions import robot_wall_following as wall
from fuzzyrl.reproductions.intervals import above, mean_ci, median_ci
from fuzzyrl.reproductions.robot_common import GOAL_TEST_STARTS, GreedySuccess, plateau_episode, rollout, success_rate
from fuzzyrl.studies import get_study


def test_registered() -> None:
    for name in ("robot_table1", "robot_fql_goal", "robot_wall_following", "robot_obstacle_avoidance"):
        assert REPRODUCTIONS[name].study == "cherroun2012"
    assert get_study("cherroun2012").file == "001_cb19c0bb2a8fe72a.txt"


def test_table1_run_and_its_criteria() -> None:
    run = table1.train_and_evaluate(9, 3, seed=0, episodes=20)
    assert run.greedy_episodes == 4.0 and run.final_success == 1.0  # golden, seed 0
    assert len(run.reward_per_step) == 20 and run.agent.visits.sum() > 0
    again = table1.train_and_evaluate(9, 3, seed=0, episodes=20)
    assert np.array_equal(again.agent.q_table, run.agent.q_table)
    short = table1.train_and_evaluate(9, 3, seed=0, episodes=20, until_learned=True)
    assert short.greedy_episodes == 4.0 and len(short.reward_per_step) == 4
    eps = table1.epsilon_of("decaying", run.agent)
    s = int(np.argmax(run.agent.visits.sum(axis=1)))
    assert eps(s) == pytest.approx(table1.DECAY_K / (table1.DECAY_K + run.agent.visits[s].sum()))
    assert table1.epsilon_of("epsilon", run.agent)(s) == table1.EPSILON


def test_plateau_criterion() -> None:
    values = [0.0] * 10 + [1.0] * 40  # the 20-episode moving average reaches 0.95 of 1 at episode 29
    assert plateau_episode(values) == 29
    assert plateau_episode([1.0] * 30) == 1
    assert math.isinf(plateau_episode(list(range(-20, 20))))  # still rising: plateau never within 5%


def test_greedy_success_cache_and_early_stop() -> None:
    env = RobotGoalSeekingDiscrete(9, 3)
    test = GreedySuccess(env, GOAL_TEST_STARTS[:8], 150)
    policies = {"advance": np.zeros(9, dtype=int), "left": np.full(9, 2)}
    for key in policies.values():
        rate = success_rate(env, lambda obs, k=key: int(k[int(obs)]), GOAL_TEST_STARTS[:8], 150)
        for level in (0.0, 0.5, 0.9, 1.0):
            assert test.passes(key, lambda obs, k=key: int(k[int(obs)]), level) == (rate >= level)
        assert test(key, lambda obs: 0) == rate  # cached by key: the policy is not run again


def test_fql_goal_runs_are_seeded() -> None:
    a = fql_goal.train("qlearning", seed=1, episodes=6)
    b = fql_goal.train("qlearning", seed=1, episodes=6)
    assert a.episodes_to_learn == b.episodes_to_learn and np.array_equal(a.agent.q_table, b.agent.q_table)
    paper = fql_goal.make_learner("fql_paper", 0)
    assert paper.a[0].shape == (15, 3) and not np.all(paper.q[0] == paper.q[0][0, 0])  # 3 candidates, random q
    assert fql_goal.greedy_key(paper).shape == (15,)


def test_table_iii_rules_under_each_sensor() -> None:
    rules = wall.controller(0)
    one_ray = rollout(RobotWallFollowing("wall_straight", robot=wall.beam_params(0)), lambda o: rules.predict(o)[0],
                      seed=1000, max_steps=400)
    beam = rollout(RobotWallFollowing("wall_straight"), lambda o: rules.predict(o)[0], seed=1000, max_steps=400)
    # one ray drifts into the wall (nothing turns it back) and stays pressed on it: one contact event
    assert one_ray.collisions == 1 and one_ray.steps == 400 and one_ray.path[-1, 0] > 15.0
    assert beam.collisions == 0 and beam.steps == 400 and np.mean(beam.distances[:, 2] < 1.0) == 1.0


def test_default_beam_rule_follows_the_premises() -> None:
    both = {0.0: (False, True), 20.0: (True, True), 30.0: (True, False)}
    assert wall.choose_beam(both) == 20.0  # both premises hold
    assert wall.choose_beam({0.0: (False, True), 30.0: (True, False), 45.0: (True, False)}) == 30.0
    assert wall.choose_beam({0.0: (False, True)}) is None
    assert wall.default_beam_deg() == 30.0


def test_training_goes_on_after_a_collision() -> None:
    env = wall.ShapeCycle(("wall_straight",), wall.beam_params(0))
    env.reset(seed=0, options={"pose": (5.0, 2.25, -math.pi / 2)})
    for _ in range(3):
        *_, term, _, info = env.step(np.array([0.0, 0.4]))
    assert info["collision"] and not term and info["collisions"] == 1
    ended = wall.ShapeCycle(("wall_straight",), wall.beam_params(0), terminate_on_collision=True)
    ended.reset(seed=0, options={"pose": (5.0, 2.25, -math.pi / 2)})
    assert ended.step(np.array([0.0, 0.4]))[2]  # the ablation: the episode ends there


def test_shape_cycle_takes_the_next_shape_at_each_reset() -> None:
    env = wall.ShapeCycle(("wall_straight", "wall_room"))
    env.reset(seed=0)
    assert env.current == 0
    env.reset()
    assert env.current == 1 and env.envs[1].world.name == "wall_room"
    agent = wall.train(seed=0, episodes=2)
    assert len(agent.episode_returns) == 2


def test_obstacle_learner_and_its_rule_check() -> None:
    agent = avoid.learner(avoid.make_env("obstacle_field"), seed=0)
    assert agent.credit == "learned_share" and avoid.learner(None, 0, credit=None).credit is None
    assert np.array_equal(agent.a[0], np.tile(avoid.CONCLUSIONS, (8, 1)))  # right, ahead, left for every rule
    assert agent.a[1].shape == (8, 1) and np.all((agent.q[0] > 0) & (agent.q[0] < 0.01))
    rule = avoid.front_near_rule(agent)
    agent.q[0][rule] = [1.0, 0.0, -0.5]
    assert avoid.learned_turn(agent, avoid.FRONT_NEAR_SIDES_FREE) == "right" and avoid.q_gap(agent) == 1.0


def test_obstacle_study_counts_contact_events() -> None:
    m = avoid.study([0, 1], avoid.FIG9_EPISODES + 2, 1)
    assert m["collisions"].shape == (2, avoid.FIG9_EPISODES) and m["last_episodes"] == 2 * avoid.LAST
    assert m["fig10_episodes"] == avoid.FIG9_EPISODES + 2 and len(m["front_near_sides_free_turn"]) == 2
    assert m["avoid_collision_rate_first"][0] == np.mean(m["collisions_episode_1_per_seed"])
    # a contact event is at most one per blocked stretch: far fewer than the 400 steps of an episode
    assert m["collisions"].max() < 50 and 0 <= m["corridor_after_good"] <= m["corridor_after_runs"] == 2


def test_goal_seeking_blend_looks_where_it_goes() -> None:
    blend = GoalSeekingBlend(RobotObstacleAvoidance("corridor"))
    corridor = np.array([2.0, 0.6, 0.6])  # walls 0.6 m either side, the way ahead free
    assert blend.share(corridor, 0.0, math.pi / 4) == 1.0  # going straight: goal seeking steers
    assert blend.share(corridor, math.pi / 4, math.pi / 4) == pytest.approx(1 / 3)  # turning into the left wall
    assert blend.share(np.array([0.3, 2.0, 2.0]), 0.0, math.pi / 4) == 0.0  # blocked ahead: avoidance steers


def test_interval_helpers() -> None:
    m = mean_ci([1.0, 2.0, 3.0, 4.0])
    assert m[0] == 2.5 and 1.0 <= m[1] < 2.5 < m[2] <= 4.0
    med = median_ci([1.0, 1.0, 2.0, math.inf, math.inf])
    assert med[0] == 2.0 and med[1] == 1.0 and math.isinf(med[2])
    assert above((5.0, 4.0, 6.0), (2.0, 1.0, 3.0)) and not above((5.0, 2.5, 6.0), (2.0, 1.0, 3.0))
