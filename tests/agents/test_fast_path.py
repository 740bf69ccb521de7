"""The compiled trainer gives the same numbers as the per-step path for the same seed."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import (
    Boltzmann,
    Constant,
    EpsilonGreedy,
    ExpectedSarsa,
    Exponential,
    Linear,
    QLearning,
    RLearning,
    Sarsa,
    train_batch,
)
from fuzzyrl.errors import ConfigError

ALGOS = [QLearning, Sarsa, ExpectedSarsa]
EXPLORATIONS = [
    EpsilonGreedy(0.1),
    EpsilonGreedy(Linear(1.0, 0.05, 3000)),
    Boltzmann(2.0),
    Boltzmann(Exponential(5.0, 0.5, 0.999)),
]
ALPHAS = [0.5, "1/n", Linear(0.9, 0.1, 4000)]


def _pair(cls, expl, alpha, env_id="fuzzyrl/CliffWorld-v0", steps=6000, **env_kwargs):
    fast = cls(gym.make(env_id, **env_kwargs), alpha=alpha, gamma=0.95, exploration=expl, seed=11)
    slow = cls(gym.make(env_id, **env_kwargs), alpha=alpha, gamma=0.95, exploration=expl, seed=11)
    fast.learn(steps, fast_path=True)
    slow.learn(steps, fast_path=False)
    return fast, slow


@pytest.mark.parametrize("cls", ALGOS)
@pytest.mark.parametrize("expl", EXPLORATIONS, ids=lambda e: repr(e)[:40])
def test_fast_equals_generic(cls, expl):
    fast, slow = _pair(cls, expl, 0.5)
    assert np.array_equal(fast.q_table, slow.q_table)
    assert np.array_equal(fast.visits, slow.visits)
    assert fast.episode_returns == slow.episode_returns
    assert fast.episode_lengths == slow.episode_lengths
    assert fast.num_timesteps == slow.num_timesteps == 6000
    # both left their env in the same place, and the generators at the same point
    assert fast.env.unwrapped.s == slow.env.unwrapped.s
    assert fast.rng.random() == slow.rng.random()
    assert fast.env.unwrapped.np_random.random() == slow.env.unwrapped.np_random.random()


@pytest.mark.parametrize("alpha", ALPHAS, ids=str)
def test_fast_equals_generic_step_sizes_and_slippery(alpha):
    fast, slow = _pair(QLearning, EpsilonGreedy(0.2), alpha, is_slippery=True)
    assert np.array_equal(fast.q_table, slow.q_table)


def test_truncation_is_the_same_on_both_paths():
    fast, slow = _pair(Sarsa, EpsilonGreedy(0.5), 0.5, max_episode_steps=7)
    assert max(fast.episode_lengths) == 7
    assert np.array_equal(fast.q_table, slow.q_table)
    assert fast.episode_lengths == slow.episode_lengths


def test_learning_in_chunks_equals_one_call():
    one = QLearning(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, seed=3).learn(5000)
    two = QLearning(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, seed=3)
    two.learn(1234)
    two.learn(5000 - 1234, fast_path=False)  # and mixing paths in between
    assert np.array_equal(one.q_table, two.q_table)
    assert one.episode_returns == two.episode_returns


def test_same_numbers_as_on_gymnasiums_own_cliffwalking():
    ours = QLearning(gym.make("fuzzyrl/CliffWorld-v0", is_slippery=True), alpha=0.5, seed=5).learn(8000)
    theirs = QLearning(gym.make("CliffWalking-v1", is_slippery=True, max_episode_steps=1000), alpha=0.5, seed=5).learn(
        8000
    )
    assert np.array_equal(ours.q_table, theirs.q_table)


def test_episode_budget_on_both_paths():
    fast = Sarsa(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, seed=2).learn(total_episodes=40)
    slow = Sarsa(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, seed=2).learn(total_episodes=40, fast_path=False)
    assert len(fast.episode_returns) == len(slow.episode_returns) == 40
    assert np.array_equal(fast.q_table, slow.q_table)


def test_batch_equals_single_runs():
    batch = train_batch(
        "q_learning", "fuzzyrl/CliffWorld-v0", seeds=[4, 5, 6], total_timesteps=3000, alpha=0.3, n_workers=2
    )
    for seed, agent in zip([4, 5, 6], batch, strict=True):
        alone = QLearning(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.3, seed=seed).learn(3000)
        assert np.array_equal(agent.q_table, alone.q_table)
    assert not np.array_equal(batch[0].q_table, batch[1].q_table)


def test_fast_path_refused_with_reason_on_foreign_env():
    agent = QLearning(gym.make("FrozenLake-v1"), seed=0)
    with pytest.raises(ConfigError, match="not a built-in tabular world"):
        agent.learn(10, fast_path=True)


def test_train_batch_bad_input():
    with pytest.raises(ConfigError, match="seeds is empty"):
        train_batch("q_learning", "fuzzyrl/CliffWorld-v0", seeds=[], total_timesteps=10)
    with pytest.raises(ConfigError, match="unknown env id"):
        train_batch("q_learning", "fuzzyrl/NoSuchWorld-v0", seeds=[1], total_timesteps=10)
    with pytest.raises(ConfigError, match="unknown agent"):
        train_batch("q_lerning", "fuzzyrl/CliffWorld-v0", seeds=[1], total_timesteps=10)


def test_golden_q_learning_cliff_seed0():
    """A short seeded run pinned to its values (changes here change every result)."""
    agent = QLearning(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, gamma=1.0, exploration=0.1, seed=0)
    agent.learn(2000)
    assert len(agent.episode_returns) == GOLDEN_EPISODES
    assert agent.q_table.sum() == pytest.approx(GOLDEN_SUM, abs=1e-9)
    assert agent.q_table[36].tolist() == pytest.approx(GOLDEN_START_ROW, abs=1e-9)


GOLDEN_EPISODES = 25
GOLDEN_SUM = -1714.9897709972397
GOLDEN_START_ROW = [-10.336397932428696, -104.87856419496916, -10.363243103027344, -10.75]


@settings(max_examples=200, deadline=None)
@given(
    start=st.floats(0.0, 10.0),
    end=st.floats(0.0, 10.0),
    rate=st.floats(0.5, 1.0, exclude_min=True),
    duration=st.integers(1, 10**6),
    t=st.integers(0, 10**8),
)
def test_compiled_schedules_equal_python_bit_for_bit(start, end, rate, duration, t):
    from fuzzyrl.agents.compiled.tabular import _schedule

    for sched in (Constant(start), Linear(start, end, duration), Exponential(start, end, rate)):
        packed = np.concatenate([[float(sched.code)], sched.params()])
        assert _schedule(packed, t) == sched.value(t)


# ---------------------------------------------------------------- blocks of uniforms


BIT_GENERATORS = [np.random.PCG64, np.random.PCG64DXSM, np.random.MT19937, np.random.Philox, np.random.SFC64]


def _same_state(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same_state(a[k], b[k]) for k in a)
    return np.array_equal(a, b)


@pytest.mark.parametrize("bitgen", BIT_GENERATORS, ids=lambda b: b.__name__)
def test_a_block_of_doubles_is_the_stream_of_single_draws(bitgen):
    from fuzzyrl.training.streams import UniformBlock

    single = np.random.Generator(bitgen(7))
    blocked = np.random.Generator(bitgen(7))
    single.integers(0, 2**32, dtype=np.uint32)  # leaves a cached 32-bit word on PCG64
    blocked.integers(0, 2**32, dtype=np.uint32)
    block = UniformBlock(blocked, 50)
    for used in (50, 0, 13, 1, 49):
        drawn = block.draw(50).copy()
        block.settle(used)
        expected = [single.random() for _ in range(used)]
        assert drawn[:used].tolist() == expected
    assert _same_state(blocked.bit_generator.state, single.bit_generator.state)
    assert blocked.integers(0, 2**32, dtype=np.uint32) == single.integers(0, 2**32, dtype=np.uint32)
    assert blocked.random() == single.random()


@pytest.mark.parametrize("cls", ALGOS)
@pytest.mark.parametrize("expl", [EpsilonGreedy(0.3), "greedy", Boltzmann(1.0)], ids=str)
def test_fast_equals_generic_across_many_small_blocks(cls, expl, monkeypatch):
    """Blocks of a few uniforms make the compiled loop stop and refill every few steps."""
    from fuzzyrl.agents.compiled import tabular as fast_module

    monkeypatch.setattr(fast_module, "BLOCK", 9)
    fast, slow = _pair(cls, expl, "1/n", steps=3000, is_slippery=True, max_episode_steps=40)
    assert np.array_equal(fast.q_table, slow.q_table)
    assert fast.episode_lengths == slow.episode_lengths
    assert fast.rng.random() == slow.rng.random()
    assert fast.env.unwrapped.np_random.random() == slow.env.unwrapped.np_random.random()


@pytest.mark.parametrize("bitgen", [np.random.MT19937, np.random.SFC64], ids=lambda b: b.__name__)
@pytest.mark.parametrize("slippery", [True, False])
def test_fast_equals_generic_with_other_bit_generators(bitgen, slippery):
    """Both generators replaced (the env's after its seeded reset); a deterministic world's
    outcome draws are skipped by advancing, or drawn again where the generator cannot."""
    agents = []
    for fast_path in (True, False):
        agent = Sarsa(gym.make("fuzzyrl/CliffWorld-v0", is_slippery=slippery), alpha=0.5, exploration=0.2, seed=4)
        agent.rng = np.random.Generator(bitgen(99))
        agent.learn(10, fast_path=fast_path)
        agent.env.unwrapped.np_random = np.random.Generator(bitgen(7))
        agent.learn(2500, fast_path=fast_path)
        agents.append(agent)
    assert np.array_equal(agents[0].q_table, agents[1].q_table)
    assert agents[0].rng.random() == agents[1].rng.random()
    assert agents[0].env.unwrapped.np_random.random() == agents[1].env.unwrapped.np_random.random()


def test_episode_budget_ends_inside_a_block_on_both_paths(monkeypatch):
    from fuzzyrl.agents.compiled import tabular as fast_module

    monkeypatch.setattr(fast_module, "BLOCK", 64)
    fast = QLearning(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, exploration=0.3, seed=8)
    slow = QLearning(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, exploration=0.3, seed=8)
    for budget in (3, 1, 5):
        fast.learn(total_episodes=budget)
        slow.learn(total_episodes=budget, fast_path=False)
        assert fast.num_timesteps == slow.num_timesteps
        assert np.array_equal(fast.q_table, slow.q_table)
    assert len(fast.episode_returns) == 9
    assert fast.rng.random() == slow.rng.random()


# ---------------------------------------------------------------- the per-step path, agent compiled


def _keep_going(_locals) -> bool:
    return True  # a callback: learn() then runs the agent's half of each step in Python


GYM_WORLDS = [("CliffWalking-v1", {"is_slippery": True, "max_episode_steps": 60}), ("FrozenLake-v1", {})]


@pytest.mark.parametrize("cls", [*ALGOS, RLearning])
@pytest.mark.parametrize(
    "expl", [EpsilonGreedy(Linear(0.5, 0.05, 2000)), "greedy", Boltzmann(Exponential(3.0, 0.5, 0.999))],
    ids=lambda e: repr(e)[:30],
)
@pytest.mark.parametrize("world", GYM_WORLDS, ids=lambda w: w[0])
def test_compiled_steps_equal_python_steps_on_gymnasium_envs(cls, expl, world):
    """Without a callback, the per-step path on any env runs the agent's choice and update
    compiled (fast.step_kernels); with one, in Python.  Same numbers, learning in pieces."""
    env_id, kw = world
    agents = []
    for callback in (None, _keep_going):
        step_size = {"alpha": "1/n", "beta": Linear(0.2, 0.01, 2000)} if cls is RLearning else {"alpha": "1/n"}
        agent = cls(gym.make(env_id, **kw), exploration=expl, seed=21, **step_size)
        for n in (1, 700, 1500):
            agent.learn(n, callback=callback, fast_path=False)
        agents.append(agent)
    steps, python = agents
    assert steps._compiled_steps() and np.array_equal(steps.q_table, python.q_table)
    assert np.array_equal(steps.visits, python.visits)
    assert steps.episode_returns == python.episode_returns and steps.episode_lengths == python.episode_lengths
    assert (steps._state, steps._pending, steps.num_timesteps) == (python._state, python._pending, python.num_timesteps)
    assert getattr(steps, "rho", 0.0) == getattr(python, "rho", 0.0)
    assert steps.rng.random() == python.rng.random()


def test_compiled_steps_settle_the_generator_when_the_env_raises():
    class Failing(gym.Wrapper):
        def __init__(self, env, at):
            super().__init__(env)
            self.left = at

        def step(self, action):
            self.left -= 1
            if self.left < 0:
                raise RuntimeError("env failed")
            return self.env.step(action)

    agents = []
    for callback in (None, _keep_going):
        agent = QLearning(Failing(gym.make("FrozenLake-v1"), 333), alpha=0.5, seed=2)
        with pytest.raises(RuntimeError, match="env failed"):
            agent.learn(1000, callback=callback, fast_path=False)
        agents.append(agent)
    assert agents[0].num_timesteps == agents[1].num_timesteps == 333
    assert np.array_equal(agents[0].q_table, agents[1].q_table)
    assert agents[0].rng.random() == agents[1].rng.random()


def test_subclasses_with_their_own_update_keep_the_python_steps():
    class Doubled(QLearning):
        def _bootstrap(self, s2, next_action):
            return 2.0 * super()._bootstrap(s2, next_action)

    from fuzzyrl.agents import DynaQ
    from fuzzyrl.agents.exploration import Greedy

    env = gym.make("FrozenLake-v1")
    assert QLearning(env, seed=0)._compiled_steps()
    assert not Doubled(env, seed=0)._compiled_steps()
    assert not DynaQ(env, seed=0)._compiled_steps()
    assert not QLearning(env, exploration=Greedy(tie_break="random_start"), seed=0)._compiled_steps()
