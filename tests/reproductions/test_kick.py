"""The kick reproduction's pieces: short seeded learning runs beat a random kicker, the
recorder sees every episode, the expert kickers (and their tables), the goal-difference game,
the online match series and the reward optima."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.envs.kick import ExpertKicker, KickGame, RoboCupKickEnv, TablePolicy
from fuzzyrl.errors import ConfigError
from fuzzyrl.reproductions.kick import (
    KickRecorder,
    greedy_performance,
    make_learner,
    match_series,
    reward_optima,
    train,
)


def _random_kicker_performance() -> tuple[float, float]:
    return greedy_performance(np.zeros((241, 21)), 10, 123)  # all ties: uniformly random actions


@pytest.mark.parametrize("config", ["rlearning_fuzzy", "qlearning_sparse"])
def test_short_learning_run_beats_random(config: str) -> None:
    agent, base = make_learner(config, seed=0)
    rec = KickRecorder(base)
    agent.learn(total_episodes=800, callback=rec)
    assert len(rec.speed) == 800 == len(agent.episode_returns)
    speed, success = greedy_performance(agent.q_table, 10, 123)
    rand_speed, rand_success = _random_kicker_performance()
    assert speed > rand_speed + 1.0 and success > rand_success + 0.2
    if config == "rlearning_fuzzy":
        assert rec.rho[-1] == agent.rho


def test_greedy_curve_and_its_area() -> None:
    run = train("qlearning_sparse", seed=1, episodes=200)
    assert run.greedy_success.shape == (3,) and len(run.recorder.success) == 200
    assert run.auc == pytest.approx((run.greedy_success[0] + 2 * run.greedy_success[1] + run.greedy_success[2]) / 4)


def test_learning_run_is_reproducible() -> None:
    runs = []
    for _ in range(2):
        agent, base = make_learner("rlearning_fuzzy", seed=3)
        agent.learn(total_episodes=100)
        runs.append((agent.q_table.copy(), agent.rho))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    assert runs[0][1] == runs[1][1]


def test_expert_kickers() -> None:
    env = RoboCupKickEnv(noise=False)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    env.ball_pos = env.points[3].copy()  # behind-left
    assert ExpertKicker("direct").act(0, env, rng) == env.final_action
    assert ExpertKicker("two_kick").act(0, env, rng) == 2  # front-left, nearest
    env.ball_pos = env.points[1].copy()
    assert ExpertKicker("two_kick").act(0, env, rng) == env.final_action
    with pytest.raises(ConfigError, match="plan"):
        ExpertKicker("lob")
    table = np.zeros((241, 21))
    table[5, 7] = 1.0
    assert TablePolicy(table).act(5, env, rng) == 7


@pytest.mark.parametrize("plan", ["direct", "two_kick"])
def test_expert_table_plays_like_the_expert(plan: str) -> None:
    expert = ExpertKicker(plan)
    envs = (RoboCupKickEnv(), RoboCupKickEnv())
    table = TablePolicy(expert.table(envs[0].grid))
    rng = np.random.default_rng(0)
    for seed in range(40):  # the same noisy episodes: the expert and its table choose alike
        obs = [env.reset(seed=seed)[0] for env in envs]
        while True:
            a, b = expert.act(obs[0], envs[0], rng), table.act(obs[1], envs[1], rng)
            assert a == b
            steps = [env.step(a) for env in envs]
            obs = [s[0] for s in steps]
            if steps[0][2] or steps[0][3]:
                break


def test_match_series_starts_as_the_expert() -> None:
    game = KickGame(possessions=4)
    a = match_series(ExpertKicker("two_kick"), seed=0, matches=3, practice=5, game=game)
    assert a == match_series(ExpertKicker("two_kick"), seed=0, matches=3, practice=5, game=game)
    assert len(a) == 3 and all(-4 <= d <= 4 for d in a)
    first = KickGame(possessions=4).match(TablePolicy(ExpertKicker("two_kick").table(RoboCupKickEnv().grid)),
                                          ExpertKicker("two_kick"), np.random.default_rng(20_000))
    assert a[0] == first.difference  # the first match is played by the expert's own table


def test_game_scoring_and_determinism() -> None:
    game = KickGame()
    assert game.goal_probability(3.0, 0.0) == pytest.approx(0.8)
    assert game.goal_probability(1.5, 0.0) == 0.0 and game.goal_probability(3.0, 25.0) == 0.0
    assert game.goal_probability(2.25, 10.0) == pytest.approx(0.8 * 0.5 * 0.5)
    a = game.average_difference(ExpertKicker("two_kick"), ExpertKicker("direct"), 40, seed=1)
    assert a == game.average_difference(ExpertKicker("two_kick"), ExpertKicker("direct"), 40, seed=1)
    assert a > 1.0  # building up speed with a two-kick plan scores more
    with pytest.raises(ConfigError, match="keeper_speed"):
        KickGame(keeper_speed=3.0)


def test_reward_optima_and_first_kick_informativeness() -> None:
    out = reward_optima()
    info = out["first_kick_informativeness"]
    assert set(info) == {"fuzzy", "hand", "ablation", "sparse"}
    assert info["fuzzy"] > info["hand"] > info["sparse"] == 0.5  # the built table tells good first kicks apart
    assert out["fuzzy_reward_optimum_success"] == 1.0 and out["ablation_reward_optimum_success"] == pytest.approx(0.7)
    agent, _ = make_learner("rlearning_fuzzy_hand", seed=0)
    assert agent.env.reward_fn.system.name == "kick_reward_hand"
