"""Verification mode (Costello 2007 §3.3.2): one scripted stream, two implementations, equal tables.

Costello fed his C++ learner and Poole's Java learner the same fixed random sequence, on
GridWorld without control noise or random restarts, and compared Q-tables.  Here the
reference is a minimal Q-learner written below from the published rules alone (Poole's
world with its four reward cells, the 1/n(s,a) step size, 90% exploitation, the documented
order of draws), independent of fuzzyrl's code.
"""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.agents import EpsilonGreedy, QLearning, ScriptedStream
from fuzzyrl.envs.grid.poole import PooleGridWorld

GAMMA = 0.9
EPSILON = 0.1
STEPS = 1000


def _stream_values(n: int, seed: int) -> list[float]:
    # a fixed script, like the thesis's 800 actions, made once from a seeded generator
    return np.random.default_rng(seed).random(n).tolist()


class ReferencePoole:
    """Poole's GridWorld, noise and restarts off: x across, y down, actions left/up/right/down."""

    rewards = {(9, 8): 10.0, (8, 3): 3.0, (4, 5): -5.0, (4, 8): -10.0}
    moves = [(-1, 0), (0, -1), (1, 0), (0, 1)]

    def __init__(self) -> None:
        self.x, self.y = 0, 0

    def act(self, action: int) -> float:
        r = self.rewards.get((self.x, self.y), 0.0)
        if r > 0:  # positive cells send the agent to a corner (the fixed one without restarts)
            self.x, self.y = 0, 0
            return r
        nx, ny = self.x + self.moves[action][0], self.y + self.moves[action][1]
        if 0 <= nx < 10 and 0 <= ny < 10:
            self.x, self.y = nx, ny
        else:
            r += -1.0
        return r

    @property
    def state(self) -> int:
        return self.y * 10 + self.x


class ReferenceLearner:
    def __init__(self, stream: list[float]) -> None:
        self.q = [[0.0] * 4 for _ in range(100)]
        self.n = [[0] * 4 for _ in range(100)]
        self.stream = iter(stream)

    def draw(self) -> float:
        return next(self.stream)

    def choose(self, s: int) -> int:
        if self.draw() < EPSILON:
            return min(int(self.draw() * 4), 3)
        row = self.q[s]
        best = max(row)
        tied = [a for a in range(4) if row[a] == best]
        if len(tied) == 1:
            return tied[0]
        return tied[min(int(self.draw() * len(tied)), len(tied) - 1)]

    def run(self, world: ReferencePoole, steps: int) -> None:
        for _ in range(steps):
            s = world.state
            a = self.choose(s)
            r = world.act(a)
            s2 = world.state
            self.n[s][a] += 1
            self.q[s][a] += (1.0 / self.n[s][a]) * (r + GAMMA * max(self.q[s2]) - self.q[s][a])


def test_scripted_stream_gives_identical_q_tables():
    values = _stream_values(4000, seed=2007)
    env = PooleGridWorld(noise=0.0, random_restarts=False)
    ours = QLearning(env, alpha="1/n", gamma=GAMMA, exploration=EpsilonGreedy(EPSILON), seed=0)
    ours.rng = ScriptedStream(values)
    ours.learn(STEPS)
    ref = ReferenceLearner(values)
    ref.run(ReferencePoole(), STEPS)
    assert np.array_equal(ours.q_table, np.array(ref.q))
    assert np.array_equal(ours.visits, np.array(ref.n))
    # the run really explored and really reached reward cells
    assert (ours.visits > 0).sum() > 50
    assert ours.q_table.max() > 0 and ours.q_table.min() < 0


def test_a_different_stream_gives_a_different_table():
    env_a = PooleGridWorld(noise=0.0, random_restarts=False)
    env_b = PooleGridWorld(noise=0.0, random_restarts=False)
    a = QLearning(env_a, alpha="1/n", gamma=GAMMA, exploration=EPSILON, seed=0)
    b = QLearning(env_b, alpha="1/n", gamma=GAMMA, exploration=EPSILON, seed=0)
    a.rng = ScriptedStream(_stream_values(4000, 1))
    b.rng = ScriptedStream(_stream_values(4000, 2))
    a.learn(STEPS)
    b.learn(STEPS)
    assert not np.array_equal(a.q_table, b.q_table)


def test_scripted_stream_cycles_or_refuses_when_exhausted():
    import pytest

    from fuzzyrl.errors import ConfigError

    s = ScriptedStream([0.5, 0.25], cycle=True)
    assert [s.random() for _ in range(5)] == [0.5, 0.25, 0.5, 0.25, 0.5]
    t = ScriptedStream([0.5])
    t.random()
    with pytest.raises(ConfigError, match="ran out after 1 draws"):
        t.random()
    with pytest.raises(ConfigError, match=r"value 1.0 at index 1 is outside \[0, 1\)"):
        ScriptedStream([0.1, 1.0])


# ---------------------------------------------------------------- the thesis's tie-break rule
def test_random_start_max_search_by_hand() -> None:
    from fuzzyrl.agents.exploration import greedy_action_random_start

    # ties between actions 0 and 1: a search starting at 0, 2 or 3 meets action 0 first
    q = [1.0, 1.0, 0.0, 0.0]
    picks = [greedy_action_random_start(q, ScriptedStream([u])) for u in (0.0, 0.25, 0.5, 0.75)]
    assert picks == [0, 1, 0, 0]
    # a draw is taken even without ties, and the unique maximum wins from any start
    stream = ScriptedStream([0.9])
    assert greedy_action_random_start([0.0, 0.0, 5.0, 1.0], stream) == 2
    assert stream.draws == 1


def test_random_start_probabilities_are_the_share_of_starts() -> None:
    from fuzzyrl.agents import Greedy
    from fuzzyrl.agents.exploration import greedy_action_random_start

    rule = EpsilonGreedy(0.2, tie_break="random_start")
    for q in ([1.0, 1.0, 0.0, 0.0], [0.0, 2.0, 0.0, 2.0], [3.0, 3.0, 3.0, 3.0], [0.0, 1.0, 0.0, 0.0]):
        row = np.asarray(q)
        counts = np.zeros(4)
        for u in (0.0, 0.25, 0.5, 0.75):
            counts[greedy_action_random_start(q, ScriptedStream([u]))] += 0.25
        assert Greedy(tie_break="random_start").probabilities(row, 0) == pytest.approx(counts)
        assert rule.probabilities(row, 0) == pytest.approx(0.05 + 0.8 * counts)
    assert Greedy().probabilities(np.array([1.0, 1.0, 0.0, 0.0]), 0) == pytest.approx([0.5, 0.5, 0, 0])


def test_tie_break_option_round_trips_and_is_validated(tmp_path) -> None:
    from fuzzyrl.agents import Greedy
    from fuzzyrl.agents.exploration import make_exploration
    from fuzzyrl.errors import ConfigError

    for rule in (Greedy(tie_break="random_start"), EpsilonGreedy(0.1, tie_break="random_start")):
        assert make_exploration(rule.to_dict(), "test") == rule
        assert not rule.compiled
    assert EpsilonGreedy(0.1).to_dict() == {"kind": "epsilon_greedy", "epsilon": EpsilonGreedy(0.1).epsilon.to_dict()}
    with pytest.raises(ConfigError, match="tie_break='first' is not one of uniform, random_start"):
        EpsilonGreedy(0.1, tie_break="first")
    with pytest.raises(ConfigError, match="tie_break"):
        make_exploration({"kind": "greedy", "tie_break": 3}, "test")
    env = PooleGridWorld(noise=0.0, random_restarts=False)
    agent = QLearning(env, alpha="1/n", gamma=GAMMA, exploration=EpsilonGreedy(0.1, tie_break="random_start"), seed=3)
    agent.learn(200)
    back = QLearning.load(agent.save(tmp_path / "a.zip"), env=PooleGridWorld(noise=0.0, random_restarts=False))
    assert back.exploration == agent.exploration
    assert np.array_equal(back.q_table, agent.q_table)


def test_the_thesis_tie_break_runs_on_every_loop() -> None:
    def make() -> QLearning:
        env = PooleGridWorld(noise=0.0, random_restarts=False)
        rule = EpsilonGreedy(EPSILON, tie_break="random_start")
        return QLearning(env, alpha="1/n", gamma=GAMMA, exploration=rule, seed=5)

    compiled, steps = make().learn(500, fast_path=True), make().learn(500, fast_path=False)
    generic = make().learn(500, callback=lambda _locals: True)
    assert np.array_equal(compiled.q_table, generic.q_table) and np.array_equal(steps.q_table, generic.q_table)
    # the rule changes the run: with Q = 0 everywhere at the start the ties go another way
    uniform = QLearning(PooleGridWorld(noise=0.0, random_restarts=False), alpha="1/n", gamma=GAMMA,
                        exploration=EpsilonGreedy(EPSILON), seed=5).learn(500, fast_path=False)  # fmt: skip
    assert not np.array_equal(uniform.q_table, generic.q_table)


def test_expected_sarsa_uses_the_rules_own_tie_probabilities() -> None:
    from fuzzyrl.agents import ExpectedSarsa

    rule = EpsilonGreedy(0.2, tie_break="random_start")
    agent = ExpectedSarsa(n_states=2, n_actions=4, alpha=1.0, gamma=1.0, exploration=rule, seed=0)
    agent.q_table[1] = [1.0, 1.0, 0.0, 0.0]
    # π(·|1) = 0.05 + 0.8 · (3/4, 1/4, 0, 0); E Q = 0.65 + 0.25
    agent.update(0, 0, 0.0, 1, False)
    assert agent.q_table[0, 0] == pytest.approx(0.9)
