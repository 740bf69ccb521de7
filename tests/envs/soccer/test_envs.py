"""The Gymnasium and PettingZoo faces: checkers, rewards, the thesis's learner set-up."""

from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

import fuzzyrl
from fuzzyrl.agents import QLearning
from fuzzyrl.envs.soccer import DEFAULT_ACTIONS, parallel_env
from fuzzyrl.envs.soccer.decision import default_four_action
from fuzzyrl.envs.soccer.env import SimpleSoccerEnv
from fuzzyrl.errors import ConfigError


def test_check_env_four_actions() -> None:
    env = gymnasium.make("fuzzyrl/SimpleSoccer-v0", actions=4, render_mode="rgb_array").unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=False)
    assert env.action_space.n == 4 and env.observation_space.n == 128
    img = env.render()
    assert img.shape == (400, 700, 3) and img.dtype == np.uint8


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ConfigError, match="actions"):
        SimpleSoccerEnv(actions=5)
    with pytest.raises(ConfigError, match="learners"):
        SimpleSoccerEnv(learners=0)


def test_rewards_and_info_follow_the_score() -> None:
    env = fuzzyrl.make("fuzzyrl/SimpleSoccer-v0").unwrapped
    obs, info = env.reset(seed=3)
    assert info["goals_scored"] == info["goals_conceded"] == 0 and 0 <= obs < 128 and not info["stalled"]
    total, steps = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(int(DEFAULT_ACTIONS[obs]))
        total += r
        steps += 1
        if term or trunc or info["goals_conceded"] >= 1:
            break
    assert info["goals_scored"] + info["goals_conceded"] >= 1
    assert term == (info["goals_scored"] == 1)
    assert total == info["goals_scored"] - info["goals_conceded"]


def test_q_learning_trains_unchanged() -> None:
    env = gymnasium.make("fuzzyrl/SimpleSoccer-v0", actions=4)
    agent = QLearning(env, alpha="1/n", gamma=0.9, exploration=0.1, seed=0)
    agent.learn(total_timesteps=120)
    assert np.asarray(agent.q_table).shape == (128, 4)
    assert int(np.asarray(agent.visits).sum()) == 120  # every decision was one 1/n update
    assert env.unwrapped.game.tick_count > 0


def test_parallel_api() -> None:
    parallel_api_test(parallel_env(red="team", blue=[1, 2]), num_cycles=30)


def test_parallel_rewards_are_zero_sum_across_teams() -> None:
    env = parallel_env(red=[1], blue=[1])
    obs, infos = env.reset(seed=0)
    for _ in range(2000):
        if not env.agents:
            break
        obs, rew, term, trunc, infos = env.step({a: 0 for a in env.agents})
        assert rew["red_1"] == -rew["blue_1"]


@pytest.mark.parametrize("engine", ["compiled", "python"])
@pytest.mark.parametrize("actions", [4, 128])
def test_check_env_both_engines(engine: str, actions: int) -> None:
    env = SimpleSoccerEnv(actions=actions, engine=engine, render_mode="ansi")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    assert isinstance(obs, np.integer) and int(obs) & 15  # a real decision: one message bit


def test_aec_api_after_parallel_to_aec() -> None:
    """Issue 9 item 10: PettingZoo's AEC checker wants NumPy observations, not Python ints."""
    from pettingzoo.test import api_test
    from pettingzoo.utils.conversions import parallel_to_aec

    api_test(parallel_to_aec(parallel_env(red=[1, 3], blue=[2])), num_cycles=40)


def test_compiled_and_python_engines_give_the_same_episodes() -> None:
    runs = []
    for engine in ("compiled", "python"):
        env = SimpleSoccerEnv(actions=4, engine=engine)
        rng = np.random.default_rng(5)
        trace = []
        obs, _ = env.reset(seed=9)
        for _ in range(300):
            obs, r, term, trunc, info = env.step(int(rng.integers(4)))
            trace.append((int(obs), r, term, trunc, info["ticks"]))
            if term or trunc:
                obs, _ = env.reset()
        runs.append((trace, env.game.get_state()))
    assert runs[0][0] == runs[1][0]
    assert runs[0][1] == runs[1][1]


@pytest.mark.parametrize("goal_ends_episode", [True, False])
def test_no_reward_is_lost_and_every_observation_is_a_decision(goal_ends_episode: bool) -> None:
    """Rewards add up to goals for − against, with goals conceded between the learners' goal and
    their next decision carried into the next step; after resets and truncations the
    observation always has a message bit."""
    env = SimpleSoccerEnv(actions=4, max_episode_ticks=1_500, goal_ends_episode=goal_ends_episode)
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=4)
    paid, terms, truncs = 0.0, 0, 0
    assert info["carried_reward"] == info["goals_scored"] - info["goals_conceded"]
    while info["goals_scored"] + info["goals_conceded"] < 12:
        assert int(obs) & 15, obs
        a = default_four_action(int(obs)) if rng.random() < 0.8 else int(rng.integers(4))  # mostly the default
        obs, r, term, trunc, info = env.step(a)
        paid += r
        terms, truncs = terms + term, truncs + trunc
        assert not info["stalled"]
        if term or trunc:
            assert term or int(obs) & 15  # a truncation comes with the learners' next decision
            obs, info = env.reset()
            assert info["goals_scored"] - info["goals_conceded"] == paid + info["carried_reward"]
        else:
            assert info["goals_scored"] - info["goals_conceded"] == paid
    assert truncs > 0 and (terms > 0) == goal_ends_episode


def test_a_stalled_match_truncates_with_stalled_and_reset_starts_anew() -> None:
    import json
    from pathlib import Path

    from fuzzyrl.envs.soccer.params import SoccerParams

    state = json.loads((Path(__file__).parent / "fixtures" / "freeze_learner4_seed3.json").read_text())
    env = SimpleSoccerEnv(actions=4, learners=[1], max_episode_ticks=400,
                          params=SoccerParams(loose_ball_seconds=1e6))  # fmt: skip
    env.reset(seed=0)
    env.game.set_state(state)  # the first version's freeze, without the loose-ball rule
    obs, r, term, trunc, info = env.step(0)
    assert trunc and info["stalled"] and not int(obs) & 15
    obs, info = env.reset()
    assert not info["stalled"] and int(obs) & 15 and info["ticks"] < 2_000  # a new match


def test_the_env_plays_like_the_same_table_inside_the_kernel() -> None:
    """An action takes effect as if the handler had answered on delivery (the tick is replayed),
    so answering through the env is the same match as the same table run inside the kernel."""
    from fuzzyrl.envs.soccer import simulate, table_policy

    table = [default_four_action(s) for s in range(128)]
    env = SimpleSoccerEnv(actions=4, goal_ends_episode=False)
    obs, _ = env.reset(seed=2)
    while env.game.tick_count < 40_000:
        obs, *_ = env.step(table[int(obs)])
    inside = simulate(env.game.tick_count, seed=2, home=table_policy(np.array(table), actions=4))
    assert env.game.counts() == inside and inside["goals_home"] + inside["goals_away"] > 5


def test_the_env_reads_its_actions_with_the_act_semantics() -> None:
    from fuzzyrl.envs.soccer import decision as dp
    from fuzzyrl.envs.soccer.params import SoccerParams

    def trajectory(env: SimpleSoccerEnv, actions: list[int]) -> list[tuple[int, float, int]]:
        obs, _ = env.reset(seed=4)
        out = []
        for a in actions:
            obs, r, _, _, info = env.step(a)
            out.append((int(obs), r, info["ticks"]))
        return out

    thesis = SimpleSoccerEnv(params=SoccerParams(act_semantics="thesis"), goal_ends_episode=False)
    ours = SimpleSoccerEnv(goal_ends_episode=False)
    # toVect(1) = [1], toVect(3) = [1, 1], toVect(36) = [1, 0, 0, 1, 0, 0]: ReceiveBall (+ spot) (+ Wait)
    seq = [1, 3, 36, 0] * 8
    assert trajectory(thesis, seq) == trajectory(ours, [dp.thesis_components(a) for a in seq])
    assert trajectory(thesis, seq) != trajectory(ours, seq)
    macro = SimpleSoccerEnv(actions=4, macro_actions=(64, 96, 72, 0), goal_ends_episode=False)
    assert trajectory(macro, [0, 1, 2, 3] * 8) == trajectory(ours, [64, 96, 72, 0] * 8)
    for bad in ((1, 2, 3), (1, 2, 3, 128), (1.5, 2, 3, 4)):
        with pytest.raises(ConfigError, match="macro_actions"):
            SimpleSoccerEnv(actions=4, macro_actions=bad)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="macro_actions"):
        SimpleSoccerEnv(actions=128, macro_actions=(0, 1, 2, 3))
