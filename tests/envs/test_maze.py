"""MazeWorld (RL survey Fig. 1): reward schemes, relocation, maps and their validation."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from fuzzyrl.envs.grid.maze import DOWN, LEFT, RIGHT, UP, MazeWorld, shipped_maps
from fuzzyrl.errors import ConfigError

# The default map, "survey"; D is at row 3, column 7.
SURVEY = """\
.........
.XX...X..
..X.X.X..
..X.X.XD.
....X.X..
.XX.X....
.........
"""


def step_from(env: MazeWorld, cell: tuple[int, int], action: int) -> tuple[int, float]:
    env.s = env.state(*cell)
    s2, r, term, trunc, _ = env.step(action)
    assert not term and not trunc
    return int(s2), float(r)


def test_default_map_is_the_shipped_survey_map() -> None:
    env = MazeWorld()
    assert env.shape == (7, 9)
    assert "\n".join("".join(row) for row in env.labels) + "\n" == SURVEY
    assert env.destination == env.state(3, 7)
    assert len(env.free_states) == 63 - 14 - 1
    assert {"survey", "dyna"} <= set(shipped_maps())


def test_action_order_is_up_down_right_left() -> None:
    assert (UP, DOWN, RIGHT, LEFT) == (0, 1, 2, 3)
    assert MazeWorld.action_moves == ((-1, 0), (1, 0), (0, 1), (0, -1))


def test_shortest_distances_by_hand() -> None:
    env = MazeWorld()
    d = env.shortest_distance
    assert d[3, 7] == 0 and d[2, 7] == 1 and d[0, 7] == 3 and d[0, 8] == 4
    assert d[3, 5] == 6  # down the corridor and round the wall's bottom end
    assert d[2, 1] == 13 and d[3, 0] == 13  # the far dead end
    assert d[1, 1] == -1  # a barrier
    assert env.optimal_steps(env.state(3, 5)) == 6
    with pytest.raises(ConfigError, match="barrier"):
        env.optimal_steps(env.state(1, 1))


def test_moves_blocked_by_barriers_and_edges() -> None:
    env = MazeWorld()
    here = env.state(3, 5)
    assert step_from(env, (3, 5), LEFT)[0] == here  # (3, 4) is X
    assert step_from(env, (3, 5), RIGHT)[0] == here  # (3, 6) is X
    assert step_from(env, (3, 5), UP)[0] == env.state(2, 5)
    assert step_from(env, (0, 0), UP)[0] == env.state(0, 0)
    assert step_from(env, (0, 0), LEFT)[0] == env.state(0, 0)
    assert step_from(env, (6, 8), DOWN)[0] == env.state(6, 8)


def test_delayed_rewards() -> None:
    env = MazeWorld(reward_scheme="delayed")
    env.reset(seed=0)
    assert step_from(env, (3, 5), DOWN)[1] == 0.0
    assert step_from(env, (0, 8), DOWN)[1] == 0.0
    assert step_from(env, (2, 7), DOWN)[1] == 1.0
    assert step_from(env, (3, 8), LEFT)[1] == 1.0
    rewards = env.tables.reward
    into_d = {(env.state(2, 7), DOWN), (env.state(4, 7), UP), (env.state(3, 8), LEFT)}
    for s in range(env.tables.n_states):
        for a in range(4):
            expected = 1.0 if (s, a) in into_d else 0.0
            assert np.all(rewards[s, a, : env.tables.n_out[s, a]] == expected), (s, a)


def test_immediate_rewards() -> None:
    env = MazeWorld(reward_scheme="immediate")
    env.reset(seed=0)
    assert step_from(env, (3, 5), DOWN)[1] == 1.0  # 6 -> 5
    assert step_from(env, (3, 5), UP)[1] == 0.0  # 6 -> 7
    assert step_from(env, (3, 5), LEFT)[1] == 0.0  # blocked: stays at 6
    assert step_from(env, (0, 8), DOWN)[1] == 1.0  # 4 -> 3
    assert step_from(env, (0, 8), LEFT)[1] == 1.0  # 4 -> 3, a second shortest path
    assert step_from(env, (0, 8), UP)[1] == 0.0  # off the grid
    assert step_from(env, (3, 0), UP)[1] == 1.0  # 13 -> 12
    assert step_from(env, (3, 0), DOWN)[1] == 1.0  # 13 -> 12
    assert step_from(env, (2, 7), DOWN)[1] == 1.0  # into D


def test_relocation_on_reaching_d() -> None:
    env = MazeWorld()
    env.reset(seed=11)
    n_free = len(env.free_states)
    outs = env.P[env.state(2, 7)][DOWN]
    assert len(outs) == n_free
    assert {s2 for _, s2, _, _ in outs} == set(env.free_states.tolist())
    assert all(p == pytest.approx(1 / n_free) and r == 1.0 and not t for p, _, r, t in outs)
    landed: Counter[int] = Counter()
    for _ in range(5_000):
        env.s = env.state(2, 7)
        s2, r, term, _, info = env.step(DOWN)
        assert s2 != env.destination and r == 1.0 and not term
        assert info["prob"] == pytest.approx(1 / n_free)
        landed[s2] += 1
    assert set(landed) == set(env.free_states.tolist())
    assert max(landed.values()) / 5_000 < 3 / n_free


def test_reset_is_uniform_over_free_cells_or_the_fixed_start() -> None:
    env = MazeWorld()
    env.reset(seed=2)
    starts = Counter(env.reset()[0] for _ in range(5_000))
    assert set(starts) == set(env.free_states.tolist())
    dyna = MazeWorld(map="dyna")
    assert {dyna.reset(seed=s)[0] for s in range(20)} == {dyna.state(2, 0)}
    assert dyna.destination == dyna.state(0, 8) and dyna.shape == (6, 9)


def test_never_terminates_and_never_sits_on_d() -> None:
    env = MazeWorld()
    env.reset(seed=0)
    for a in np.random.default_rng(0).integers(0, 4, 3_000):
        s2, _, term, _, _ = env.step(int(a))
        assert not term and s2 != env.destination
        assert env.labels[env.cell(s2)] != "X"


def test_map_text() -> None:
    env = MazeWorld(map="S.X\n..D\n", reward_scheme="immediate")
    assert env.shape == (2, 3) and env.reset(seed=0)[0] == 0
    assert env.shortest_distance.tolist() == [[3, 2, -1], [2, 1, 0]]
    indented = MazeWorld(map="""
        ...
        .XD
    """)
    assert indented.shape == (2, 3)


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("...\n..\n..D", r"row 1 has 2 cells but row 0 has 3"),
        ("...\n.#.\n..D", r"unknown character '#' at row 1, column 1"),
        ("...\n...\n...", r"no destination 'D'"),
        ("D..\n...\n..D", r"second destination 'D' at row 2, column 2 .*row 0, column 0"),
        ("S..\n...\n.SD", r"second start 'S' at row 2, column 1"),
        ("..X\n.XD\nXX.", r"'D' at row 1, column 2 cannot be reached from the '\.' cell at row 0"),
        ("D.X.\n..X.", r"cannot be reached .* row 0, column 3"),
        ("", r"empty"),
        ("DX", r"no free cell"),
        ("nosuchmap", r"neither a shipped map"),
    ],
)
def test_map_validation(text: str, pattern: str) -> None:
    with pytest.raises(ConfigError, match=pattern):
        MazeWorld(map=text)


def test_too_large_a_map_is_refused() -> None:
    big = "\n".join(["." * 40] * 39 + ["." * 39 + "D"])
    with pytest.raises(ConfigError, match="outcome slots"):
        MazeWorld(map=big)


def test_bad_reward_scheme() -> None:
    with pytest.raises(ConfigError, match="reward_scheme"):
        MazeWorld(reward_scheme="sometimes")


@pytest.mark.parametrize("name", shipped_maps())
def test_every_shipped_map_loads(name: str) -> None:
    env = MazeWorld(map=name)
    assert env.map_name == name
    assert (env.shortest_distance[env.labels != "X"] >= 0).all()


def test_the_surveys_worked_example_halves_the_value_at_each_step_back() -> None:
    # Seed 002 §2: the robot reaches D from A and gets 1; it "divides the received
    # reinforcement by 2" at each step back: <A, RIGHT> 1/2, then (reaching A from C)
    # <C, DOWN> 1/4, then (reaching C from B) <B, LEFT> 1/8; exploring B -> D directly is
    # worth 1/2 > 1/8, so B's best step becomes the move to D.  On this 2 x 2 world
    #     C B
    #     A D
    # Q-learning with γ = 0.5 and α = 1 backs up exactly these values, one factor γ apart:
    # Q counts the reward of the move into D itself (1, 1/2, 1/4); the survey counts the
    # value from the state reached, γ·Q (1/2, 1/4, 1/8).
    from fuzzyrl.agents import QLearning

    env = MazeWorld(map="..\n.D\n", goal_mode="terminate")
    c, b, a = env.state(0, 0), env.state(0, 1), env.state(1, 0)
    agent = QLearning(env, alpha=1.0, gamma=0.5, exploration="greedy", seed=0)

    def trial(cell: int, action: int) -> None:
        env.s = cell
        s2, r, term, _, _ = env.step(action)
        agent.update(cell, action, r, s2, term)

    trial(a, RIGHT)  # A -> D, reinforcement 1
    trial(c, DOWN)  # C -> A
    trial(b, LEFT)  # B -> C
    q = agent.q_table
    assert [q[a, RIGHT], q[c, DOWN], q[b, LEFT]] == [1.0, 0.5, 0.25]
    assert [0.5 * q[a, RIGHT], 0.5 * q[c, DOWN], 0.5 * q[b, LEFT]] == [1 / 2, 1 / 4, 1 / 8]
    assert int(np.argmax(q[b])) == LEFT  # greedy: the known path B -> C -> A -> D
    trial(b, DOWN)  # exploring: B -> D
    assert 0.5 * q[b, DOWN] == 1 / 2 > 0.5 * q[b, LEFT]
    assert int(np.argmax(q[b])) == DOWN
