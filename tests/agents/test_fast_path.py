"""Every loop of the tabular learners gives a seed's golden numbers (the compiled world loop,
the step-compiled loop on any env, the per-step loop with a callback), and the compiled rules
match outside references (Gymnasium's CliffWalking, the schedules' formulas)."""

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
from fuzzyrl.agents.exploration import Greedy
from fuzzyrl.errors import ConfigError
from fuzzyrl.training import loops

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


GOLDEN_EXPLORATIONS = {
    "eps": EpsilonGreedy(0.1),
    "eps_linear": EpsilonGreedy(Linear(1.0, 0.05, 3000)),
    "boltzmann": Boltzmann(2.0),
    "boltzmann_exp": Boltzmann(Exponential(5.0, 0.5, 0.999)),
    "eps_random_start": EpsilonGreedy(0.2, tie_break="random_start"),
    "greedy_random_start": Greedy(tie_break="random_start"),
}
#: ``(episodes, ΣQ, ρ, the agent generator's next draw)`` after 4000 steps on the slippery
#: cliff (200-step episodes), seed 11: recorded from the per-step learner written in plain
#: Python before the update and the selection were compiled (the thesis tie-break included)
GOLDEN = {
    ("QLearning", "eps"): (21, -2570.6469739250156, 0.0, 0.9553075111228154),
    ("QLearning", "eps_linear"): (21, -2185.288132876957, 0.0, 0.974703179603836),
    ("QLearning", "boltzmann"): (21, -2348.798095963354, 0.0, 0.5843419809749913),
    ("QLearning", "boltzmann_exp"): (22, -2533.437162113615, 0.0, 0.5843419809749913),
    ("QLearning", "eps_random_start"): (21, -2589.241270720757, 0.0, 0.9277271834195953),
    ("QLearning", "greedy_random_start"): (22, -2761.0661462244752, 0.0, 0.5843419809749913),
    ("Sarsa", "eps"): (21, -3633.0227229289176, 0.0, 0.362467241570156),
    ("Sarsa", "eps_linear"): (21, -5597.830400784309, 0.0, 0.953850221096598),
    ("Sarsa", "boltzmann"): (20, -2772.7861025411744, 0.0, 0.5074809967631077),
    ("Sarsa", "boltzmann_exp"): (20, -2790.1729159225233, 0.0, 0.22223234231530264),
    ("Sarsa", "eps_random_start"): (20, -4617.007982905292, 0.0, 0.3852688558292735),
    ("Sarsa", "greedy_random_start"): (22, -2826.316578693695, 0.0, 0.9325265606509898),
    ("ExpectedSarsa", "eps"): (20, -3228.8729392174396, 0.0, 0.47637285392358697),
    ("ExpectedSarsa", "eps_linear"): (22, -4501.1439940984255, 0.0, 0.5281626574418875),
    ("ExpectedSarsa", "boltzmann"): (20, -2713.66423994396, 0.0, 0.5843419809749913),
    ("ExpectedSarsa", "boltzmann_exp"): (20, -2808.914772839178, 0.0, 0.5843419809749913),
    ("ExpectedSarsa", "eps_random_start"): (20, -3633.0408127418905, 0.0, 0.9277271834195953),
    ("ExpectedSarsa", "greedy_random_start"): (22, -2761.0661462244752, 0.0, 0.5843419809749913),
    ("RLearning", "eps"): (21, 923.6200315879045, -1.0582929311193319, 0.7621392590244179),
    ("RLearning", "eps_linear"): (20, 1343.302731722588, -1.1070807539448504, 0.7078119845609798),
    ("RLearning", "boltzmann"): (20, -439.30930936678465, -1.1656433215201758, 0.5843419809749913),
    ("RLearning", "boltzmann_exp"): (20, 51.32014666475061, -0.8210905159472291, 0.5843419809749913),
    ("RLearning", "eps_random_start"): (20, 358.65036711848506, -2.086322619646476, 0.9277271834195953),
    ("RLearning", "greedy_random_start"): (20, -201.51319208380494, -1.8308355161218106, 0.5843419809749913),
}
LOOPS = {
    "world": {"fast_path": True},
    "steps": {"fast_path": False},
    "per_step": {"callback": lambda _locals: True},
}


@pytest.mark.parametrize("loop", LOOPS)
@pytest.mark.parametrize("key", GOLDEN, ids="-".join)
def test_golden_trajectories_on_every_loop(key, loop):
    name, expl = key
    cls = {c.__name__: c for c in (QLearning, Sarsa, ExpectedSarsa, RLearning)}[name]
    kw = {"alpha": "1/n", "beta": 0.05} if cls is RLearning else {"alpha": 0.5, "gamma": 0.95}
    env = gym.make("fuzzyrl/CliffWorld-v0", is_slippery=True, max_episode_steps=200)
    agent = cls(env, exploration=GOLDEN_EXPLORATIONS[expl], seed=11, **kw)
    agent.learn(4000, **LOOPS[loop])
    rho = float(getattr(agent, "rho", 0.0))
    got = (len(agent.episode_returns), float(agent.q_table.sum()), rho, agent.rng.random())
    assert got == GOLDEN[key]
    assert agent.num_timesteps == 4000


@pytest.mark.parametrize("cls", ALGOS)
@pytest.mark.parametrize("expl", EXPLORATIONS, ids=lambda e: repr(e)[:40])
def test_world_and_step_loops_leave_the_same_state(cls, expl):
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
def test_compiled_schedules_follow_their_formulas(start, end, rate, duration, t):
    """The one compiled formula (read packed, as the loops do, and through ``value``) against
    the documented formulas written in Python."""
    import math

    from fuzzyrl.agents.compiled.tabular import _schedule

    formulas = {
        Constant(start): start,
        Linear(start, end, duration): start + (end - start) * min(t / duration, 1.0),
        Exponential(start, end, rate): end + (start - end) * math.pow(rate, t),
    }
    for sched, expected in formulas.items():
        packed = np.concatenate([[float(sched.code)], sched.params()])
        assert _schedule(packed, t) == sched.value(t) == expected


def test_a_schedule_without_a_compiled_form_is_refused():
    from fuzzyrl.agents.schedules import Schedule

    class Wobbly(Linear):
        def value(self, t):
            return 0.1 + 0.01 * (t % 2)

    with pytest.raises(ConfigError, match="has no compiled form"):
        QLearning(n_states=2, n_actions=2, exploration=EpsilonGreedy(Wobbly(0.1, 0.1, 10)))
    assert isinstance(Linear(0.1, 0.2, 5), Schedule)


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
    assert loops.pick(steps, None, False)[0].run is loops.learn_steps
    assert np.array_equal(steps.q_table, python.q_table)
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


class Doubled(QLearning):
    """A user's Q-learning bootstrapping from twice the best next value."""

    def _bootstrap(self, s2, next_action):
        return 2.0 * super()._bootstrap(s2, next_action)


def test_a_subclass_with_its_own_bootstrap_gets_its_update():
    agent = Doubled(n_states=2, n_actions=2, alpha=0.5, gamma=0.9, exploration=0.0, seed=0)
    agent.q_table[1] = [1.0, 3.0]
    td = agent.update(0, 1, 1.0, 1, terminated=False)
    assert td == 1.0 + 0.9 * 2.0 * 3.0  # r + γ·2·max Q(s') − 0
    assert agent.q_table[0, 1] == 0.5 * td
    plain = QLearning(n_states=2, n_actions=2, alpha=0.5, gamma=0.9, exploration=0.0, seed=0)
    plain.q_table[1] = [1.0, 3.0]
    assert plain.update(0, 1, 1.0, 1, terminated=False) == 1.0 + 0.9 * 3.0


def test_a_subclass_with_its_own_bootstrap_is_refused_the_compiled_loops():
    env = gym.make("fuzzyrl/CliffWorld-v0")
    with pytest.raises(ConfigError, match="Doubled writes _bootstrap in Python"):
        Doubled(env, seed=0).learn(10, fast_path=True)
    auto = Doubled(env, alpha=0.5, seed=0)
    assert loops.pick(auto, None, None)[0].run is loops.learn_generic
    auto.learn(300)  # per step, through its own _bootstrap: the same as stepping it by hand
    by_hand = Doubled(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, seed=0)
    by_hand.learn(300, callback=lambda _locals: True)
    assert np.array_equal(auto.q_table, by_hand.q_table)
    assert auto.q_table.min() < QLearning(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, seed=0).learn(300).q_table.min()


def test_the_loop_registry_picks_by_family_and_world():
    from fuzzyrl.agents import DynaQ

    cliff, lake = gym.make("fuzzyrl/CliffWorld-v0"), gym.make("FrozenLake-v1")
    assert loops.pick(QLearning(cliff, seed=0), None, None)[0].run is loops.learn_world
    assert loops.pick(QLearning(lake, seed=0), None, None)[0].run is loops.learn_steps
    assert loops.pick(QLearning(lake, seed=0), lambda _l: True, None)[0].run is loops.learn_generic
    thesis = QLearning(cliff, exploration=Greedy(tie_break="random_start"), seed=0)
    assert loops.pick(thesis, None, None)[0].run is loops.learn_world  # the thesis tie-break is compiled
    assert loops.pick(DynaQ(lake, seed=0), None, None)[0].run is loops.learn_generic
    with pytest.raises(ConfigError, match="not a built-in tabular world"):
        loops.pick(QLearning(lake, seed=0), None, True)


def test_random_start_is_the_same_on_every_loop_and_follows_the_thesis_rule():
    """The thesis tie-break on the three loops (golden values above), and each choice the
    cyclic max search from ``floor(u·n)`` written here by hand."""
    from fuzzyrl.training.streams import ScriptedStream

    q = np.array([[0.0, 2.0, 2.0, 1.0]])
    for u, expected in ((0.0, 1), (0.3, 1), (0.5, 2), (0.8, 1)):  # starts 0, 1, 2, 3
        stream = ScriptedStream([u])
        assert Greedy(tie_break="random_start").select(q[0], 0, stream) == expected and stream.draws == 1
    runs = []
    for kw in LOOPS.values():
        agent = Sarsa(gym.make("fuzzyrl/CliffWorld-v0"), exploration=EpsilonGreedy(0.1, tie_break="random_start"),
                      alpha=0.5, seed=6)
        agent.learn(2500, **kw)
        runs.append((agent.q_table.tobytes(), agent.episode_lengths, agent.rng.random()))
    assert runs[0] == runs[1] == runs[2]


def test_env_step_after_learn_truncates_at_the_right_step_and_no_private_attribute_is_written():
    """The compiled world loop behind a TimeLimit: the user's own env.step() after learn()
    truncates where the per-step loop's env does, and Gymnasium's private step count is only
    ever written by Gymnasium itself."""
    from crafted import WatchedTimeLimit as Watched

    left = []
    for kw in ({"fast_path": True}, {"callback": lambda _locals: True}):
        env = Watched(gym.make("fuzzyrl/CliffWorld-v0", max_episode_steps=None).unwrapped, 37)
        agent = QLearning(env, alpha=0.5, exploration=0.5, seed=1).learn(1000, **kw)
        steps = 0
        while True:
            steps += 1
            _, _, term, trunc, _ = env.step(0)  # left: never the goal, the cliff only from the start row
            if term or trunc:
                break
        left.append((steps, trunc, agent._ep_len, agent.q_table.tobytes()))
    assert left[0] == left[1]
    assert left[0][0] == 37 - left[0][2] and left[0][1]
    assert Watched.writers == []


def test_hyperparameters_changed_after_construction_reach_the_compiled_update():
    """The packed parameters are cached between updates; a new γ, α or exploration is seen."""
    agent = QLearning(n_states=2, n_actions=2, alpha=0.5, gamma=0.9, exploration=0.0, seed=0)
    agent.q_table[1] = [1.0, 3.0]
    assert agent.update(0, 1, 1.0, 1, terminated=False) == 1.0 + 0.9 * 3.0
    agent.gamma = 0.5
    agent.q_table[0, 1] = 0.0
    assert agent.update(0, 1, 1.0, 1, terminated=False) == 1.0 + 0.5 * 3.0
    agent.alpha = QLearning(n_states=2, n_actions=2, alpha=1.0).alpha
    agent.q_table[0, 1] = 0.0
    agent.update(0, 1, 1.0, 1, terminated=False)
    assert agent.q_table[0, 1] == 1.0 + 0.5 * 3.0
