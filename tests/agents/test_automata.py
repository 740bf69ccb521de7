"""Learning automata (RL survey §4.1): L_RP, L_RI, Interval Estimation."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import (
    IntervalEstimation,
    LinearRewardInaction,
    LinearRewardPenalty,
    ScriptedStream,
    make_agent,
)
from fuzzyrl.agents.automata import wilson_upper_bound
from fuzzyrl.errors import ConfigError, SaveFileError

PROBS = [0.3, 0.7, 0.5]


def bandit(probs: list[float] = PROBS) -> gym.Env:
    return gym.make("fuzzyrl/BernoulliBandit-v0", probs=probs)


# ---------------------------------------------------------------------- hand-computed steps
def test_l_rp_success_step_by_hand() -> None:
    agent = LinearRewardPenalty(None, a=0.1, b=0.2, p_init=[0.5, 0.3, 0.2], n_actions=3)
    agent.update(0, 1, 1.0)
    assert agent.p.tolist() == pytest.approx([0.45, 0.37, 0.18], abs=1e-15)


def test_l_rp_failure_step_by_hand() -> None:
    agent = LinearRewardPenalty(None, a=0.1, b=0.2, p_init=[0.5, 0.3, 0.2], n_actions=3)
    agent.update(0, 1, 0.0)
    # p_1 ← 0.8·0.3; p_j ← 0.2/2 + 0.8 p_j
    assert agent.p.tolist() == pytest.approx([0.5, 0.24, 0.26], abs=1e-15)


def test_l_ri_ignores_failures_and_moves_on_success() -> None:
    agent = LinearRewardInaction(None, a=0.25, p_init=[0.5, 0.5], n_actions=2)
    agent.update(0, 0, 0.0)
    assert agent.p.tolist() == [0.5, 0.5]
    agent.update(0, 0, 1.0)
    assert agent.p.tolist() == [0.625, 0.375]
    assert agent.b == 0.0 and "b" not in agent.get_parameters()


def test_action_sampling_takes_first_cumulative_above_u() -> None:
    agent = LinearRewardPenalty(None, p_init=[0.2, 0.5, 0.3], n_actions=3)
    agent.rng = ScriptedStream([0.1, 0.2, 0.69, 0.7, 0.99])
    assert [agent.predict(0, deterministic=False)[0] for _ in range(5)] == [0, 1, 1, 2, 2]
    assert agent.predict(0)[0] == 1 and agent.rng.draws == 5  # deterministic: no draw


class ReferenceLRP:
    """The Narendra–Thathachar equations in plain Python, independent of fuzzyrl."""

    def __init__(self, n: int, a: float, b: float) -> None:
        self.p, self.a, self.b = [1.0 / n] * n, a, b

    def act(self, u: float) -> int:
        acc = 0.0
        for k, pk in enumerate(self.p[:-1]):
            acc += pk
            if u < acc:
                return k
        return len(self.p) - 1

    def learn(self, i: int, success: bool) -> None:
        n = len(self.p)
        if success:
            self.p = [pj + self.a * (1 - pj) if j == i else (1 - self.a) * pj for j, pj in enumerate(self.p)]
        else:
            b = self.b
            self.p = [(1 - b) * pj if j == i else b / (n - 1) + (1 - b) * pj for j, pj in enumerate(self.p)]


def test_scripted_stream_run_matches_the_reference() -> None:
    script = np.random.default_rng(5).random(400).tolist()
    rewards = (np.random.default_rng(6).random(400) < 0.6).astype(float).tolist()
    agent = LinearRewardPenalty(None, a=0.15, b=0.05, n_actions=4)
    agent.rng = ScriptedStream(script)
    ref = ReferenceLRP(4, 0.15, 0.05)
    for u, r in zip(script, rewards, strict=True):
        a, _ = agent.predict(0, deterministic=False)
        assert a == ref.act(u)
        agent.update(0, a, r)
        ref.learn(a, r > 0)
        assert agent.p.tolist() == pytest.approx(ref.p, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(2, 6),
    a=st.floats(1e-6, 1.0),
    b=st.floats(0.0, 1.0),
    steps=st.lists(st.tuples(st.integers(0, 5), st.sampled_from([0.0, 1.0, -1.0, 0.5])), max_size=60),
    inaction=st.booleans(),
)
def test_probabilities_stay_on_the_simplex(n: int, a: float, b: float, steps: list, inaction: bool) -> None:
    if inaction:
        agent: LinearRewardPenalty = LinearRewardInaction(None, a=a, n_actions=n)
    else:
        agent = LinearRewardPenalty(None, a=a, b=b, n_actions=n)
    for act, r in steps:
        agent.update(0, act % n, r)
        assert np.all(agent.p >= 0.0) and np.all(agent.p <= 1.0)
        assert abs(agent.p.sum() - 1.0) < 1e-12


# ---------------------------------------------------------------------- interval estimation
@pytest.mark.parametrize("k,n,conf", [(0, 1, 0.95), (3, 10, 0.95), (10, 10, 0.9), (47, 80, 0.99), (1, 500, 0.95)])
def test_upper_bound_is_the_wilson_bound_of_scipy(k: int, n: int, conf: float) -> None:
    z = float(stats.norm.ppf(1 - (1 - conf) / 2))
    high = stats.binomtest(k, n).proportion_ci(confidence_level=conf, method="wilson").high
    assert wilson_upper_bound(k, n, z) == pytest.approx(high, abs=1e-12)


def test_upper_bound_by_hand_and_untried_actions() -> None:
    # x = 2, n = 4, z = 2: (0.5 + 0.5 + 2·sqrt(0.0625 + 0.0625)) / 2
    assert wilson_upper_bound(2, 4, 2.0) == pytest.approx((1.0 + 2 * np.sqrt(0.125)) / 2)
    assert wilson_upper_bound(0, 0, 1.96) == 1.0
    agent = IntervalEstimation(None, z=1.0, n_actions=3)
    agent.update(0, 0, 1.0)
    agent.update(0, 1, 0.0)
    assert agent.upper_bounds().tolist() == pytest.approx([1.0, wilson_upper_bound(0, 1, 1.0), 1.0])


def test_interval_estimation_takes_the_highest_bound_ties_at_random() -> None:
    agent = IntervalEstimation(None, z=1.96, n_actions=3)
    agent.rng = ScriptedStream([0.9, 0.1])
    assert agent.predict(0, deterministic=False)[0] == 2  # three untried: floor(0.9·3)
    agent.update(0, 2, 0.0)
    assert agent.predict(0, deterministic=False)[0] == 0  # two untried: floor(0.1·2)
    agent.update(0, 0, 0.0)
    assert agent.predict(0, deterministic=False)[0] == 1 and agent.rng.draws == 2  # one untried: no draw
    agent.update(0, 1, 1.0)  # ub(1, 1) = 1 stays the unique highest bound
    assert agent.predict(0, deterministic=False)[0] == 1 and agent.rng.draws == 2


def test_interval_estimation_refuses_rewards_outside_unit_interval() -> None:
    agent = IntervalEstimation(None, n_actions=2)
    with pytest.raises(ConfigError, match="outside"):
        agent.update(0, 0, 2.0)


# ---------------------------------------------------------------------- golden runs
def test_golden_runs_seed3() -> None:
    lrp = LinearRewardPenalty(bandit(), a=0.1, b=0.05, seed=3).learn(500)
    assert lrp.p.tolist() == pytest.approx([0.15663741, 0.5533977, 0.28996489], abs=1e-8)
    assert lrp._ep_return == 273.0
    lri = LinearRewardInaction(bandit(), a=0.1, seed=3).learn(500)
    assert int(np.argmax(lri.p)) == 1 and lri.p[1] > 1 - 1e-14 and lri._ep_return == 338.0
    ie = IntervalEstimation(bandit(), z=1.96, seed=3).learn(500)
    assert ie.trials.tolist() == [2, 480, 18] and ie._ep_return == 332.0


def test_learn_budgets_callbacks_and_registry() -> None:
    agent = make_agent("l_ri", bandit(), a=0.05, seed=0)
    assert isinstance(agent, LinearRewardInaction)
    agent.learn(total_episodes=2)
    assert agent.num_timesteps == 2000 and agent.episode_lengths == [1000, 1000]
    seen: list[int] = []
    agent.learn(100, callback=lambda info: seen.append(info["action"]) or len(seen) < 10)
    assert len(seen) == 10 and agent.num_timesteps == 2010


def test_chunked_learning_equals_one_call() -> None:
    one = IntervalEstimation(bandit(), seed=9).learn(1500)
    two = IntervalEstimation(bandit(), seed=9).learn(700).learn(800)
    assert one.trials.tolist() == two.trials.tolist() and one.episode_returns == two.episode_returns


# ---------------------------------------------------------------------- save / load
@pytest.mark.parametrize(
    "cls,kwargs",
    [
        (LinearRewardPenalty, {"a": 0.1, "b": 0.02}),
        (LinearRewardInaction, {"a": 0.03}),
        (IntervalEstimation, {"z": 1.5}),
    ],
)
def test_save_load_continues_identically(tmp_path, cls, kwargs) -> None:
    env_a, env_b = bandit(), bandit()
    a = cls(env_a, seed=4, **kwargs).learn(1300)
    path = a.save(tmp_path / "agent.zip")
    a.learn(900)
    cls(env_b, seed=4, **kwargs).learn(1300)  # brings env_b to env_a's saved state
    b = cls.load(path, env=env_b).learn(900)
    for name in cls.state_arrays:
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert a.episode_returns == b.episode_returns and a._ep_return == b._ep_return
    assert b.get_parameters() == a.get_parameters()


def test_save_load_with_a_scripted_stream_and_refusals(tmp_path) -> None:
    agent = LinearRewardPenalty(None, n_actions=2)
    agent.rng = ScriptedStream([0.25, 0.75], cycle=True)
    agent.predict(0, deterministic=False)
    path = agent.save(tmp_path / "s.zip")
    back = LinearRewardPenalty.load(path)
    assert isinstance(back.rng, ScriptedStream) and back.rng.position == 1
    with pytest.raises(SaveFileError, match="not a IntervalEstimation"):
        IntervalEstimation.load(path)
    (tmp_path / "junk.zip").write_bytes(b"nope")
    with pytest.raises(SaveFileError):
        LinearRewardPenalty.load(tmp_path / "junk.zip")


# ---------------------------------------------------------------------- bad parameters
@pytest.mark.parametrize(
    "make",
    [
        lambda: LinearRewardPenalty(None, a=0.0, n_actions=2),
        lambda: LinearRewardPenalty(None, a=1.5, n_actions=2),
        lambda: LinearRewardPenalty(None, b=-0.1, n_actions=2),
        lambda: LinearRewardPenalty(None, b=1.01, n_actions=2),
        lambda: LinearRewardPenalty(None, a=float("nan"), n_actions=2),
        lambda: LinearRewardPenalty(None, n_actions=1),
        lambda: LinearRewardPenalty(None, p_init=[0.5, 0.6], n_actions=2),
        lambda: LinearRewardPenalty(None),
        lambda: LinearRewardInaction(None, a=-1, n_actions=3),
        lambda: IntervalEstimation(None, z=-0.5, n_actions=2),
        lambda: IntervalEstimation(gym.make("Pendulum-v1")),
        lambda: LinearRewardPenalty(bandit(), n_actions=5),
        lambda: LinearRewardPenalty(bandit(), seed=-1),
    ],
)
def test_bad_parameters_raise_at_construction(make) -> None:
    with pytest.raises(ConfigError):
        make()


def test_learn_without_env_and_out_of_space_update() -> None:
    agent = IntervalEstimation(None, n_actions=2)
    with pytest.raises(ConfigError, match="without an env"):
        agent.learn(10)
    with pytest.raises(ConfigError, match="outside Discrete"):
        agent.update(0, 2, 1.0)
