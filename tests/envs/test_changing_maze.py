"""Changing mazes (Sutton & Barto's blocking and shortcut mazes) and MazeWorld's episodic mode."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fuzzyrl  # noqa: F401
from fuzzyrl.envs.grid.changing_maze import BlockingMaze, ChangingMaze, ShortcutMaze
from fuzzyrl.envs.grid.maze import DOWN, LEFT, RIGHT, UP, MazeWorld
from fuzzyrl.errors import ConfigError, SaveFileError
from fuzzyrl.persistence.checkpoint import env_state, restore_env_state


def _walk(env: ChangingMaze, actions: list[int]) -> list[tuple[int, float, bool, int]]:
    out = []
    for a in actions:
        s2, r, term, _, info = env.step(a)
        out.append((s2, r, term, info["layout"]))
    return out


def test_layouts_are_sutton_and_bartos() -> None:
    b, s = BlockingMaze(), ShortcutMaze()
    for env in (b, s):
        assert env.shape == (6, 9) and env.destination == 8
        assert env.reset(seed=0)[0] == env.state(5, 3) == 48
    assert "".join(b.layouts[0][3]) == "XXXXXXXX." and "".join(b.layouts[1][3]) == ".XXXXXXXX"
    assert "".join(s.layouts[0][3]) == ".XXXXXXXX" and "".join(s.layouts[1][3]) == ".XXXXXXX."
    assert b.change_steps == (1000,) and s.change_steps == (3000,)


def test_the_change_happens_after_the_given_step_count_across_episodes() -> None:
    env = ShortcutMaze(change_step=7)
    env.reset(seed=0)
    env.s = env.state(4, 8)  # just below the right end of the wall
    assert _walk(env, [UP, UP]) == [(env.state(4, 8), 0.0, False, 0)] * 2  # the wall: no move
    env.reset()  # a new episode does not rewind the clock
    assert env.total_steps == 2
    env.s = env.state(4, 8)
    assert [lay for *_, lay in _walk(env, [UP, UP, UP, UP])] == [0, 0, 0, 0]
    assert env.total_steps == 6 and env.s == env.state(4, 8)
    assert _walk(env, [UP]) == [(env.state(4, 8), 0.0, False, 1)]  # step 7 still in layout 0; now 1
    assert _walk(env, [UP]) == [(env.state(3, 8), 0.0, False, 1)]  # the shortcut is open
    assert _walk(env, [UP, UP, UP]) == [(26, 0.0, False, 1), (17, 0.0, False, 1), (8, 1.0, True, 1)]
    assert env.reset()[1] == {"prob": 1.0, "layout": 1}


def test_the_blocking_change_waits_while_the_robot_stands_in_the_gap() -> None:
    env = BlockingMaze(change_step=2)
    env.reset(seed=0)
    env.s = env.state(4, 8)
    assert _walk(env, [UP, UP]) == [(env.state(3, 8), 0.0, False, 0), (env.state(2, 8), 0.0, False, 1)]
    env = BlockingMaze(change_step=1)
    env.reset(seed=0)
    env.s = env.state(4, 8)
    assert _walk(env, [UP, DOWN]) == [(env.state(3, 8), 0.0, False, 0), (env.state(4, 8), 0.0, False, 1)]
    assert _walk(env, [UP]) == [(env.state(4, 8), 0.0, False, 1)]  # blocked now
    env.s = env.state(4, 0)
    assert _walk(env, [UP]) == [(env.state(3, 0), 0.0, False, 1)]  # the new gap
    assert env.optimal_steps(env.state(5, 3)) == 16 and env.labels[3, 8] == "X"


def test_state_round_trip_and_checkpoint() -> None:
    env = gym.make("fuzzyrl/BlockingMaze-v0", change_step=5)
    env.reset(seed=3)
    for a in [RIGHT, RIGHT, UP, LEFT, RIGHT, RIGHT]:
        env.step(a)
    snap = env_state(env)
    assert snap["custom"]["total_steps"] == 6 and snap["custom"]["layout"] == 1
    other = gym.make("fuzzyrl/BlockingMaze-v0", change_step=5)
    restore_env_state(other, snap)
    u, v = env.unwrapped, other.unwrapped
    assert (v.s, v.total_steps, v.layout) == (u.s, u.total_steps, u.layout)
    assert np.array_equal(v.tables.next_state, u.layout_tables[1].next_state)
    assert [env.step(a)[0] for a in [LEFT] * 5] == [other.step(a)[0] for a in [LEFT] * 5]
    with pytest.raises(SaveFileError, match="'lastaction' is missing"):
        v.set_state({"s": 0})
    with pytest.raises(SaveFileError, match=r"'layout' = 2 is outside \[0, 1\]"):
        v.set_state({"s": 0, "lastaction": None, "total_steps": 0, "layout": 2})


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"maps": ("blocking_before",), "change_steps": (5,)}, "1 maps need 0"),
        ({"change_steps": (0,)}, r"change_steps\[0\]"),
        ({"maps": ("blocking_before", "blocking_after", "shortcut_after"), "change_steps": (5, 5)}, "strictly"),
        ({"maps": ("blocking_before", "D........\n" + ".........\n" * 5), "change_steps": (5,)}, "D elsewhere"),
        ({"maps": ("blocking_before", "survey"), "change_steps": (5,)}, "7 x 9"),
        ({"goal_mode": "sometimes"}, "goal_mode"),
    ],
)
def test_bad_arguments(kwargs: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        ChangingMaze(**kwargs)


def test_maze_world_terminate_mode() -> None:
    env = MazeWorld(map="dyna", goal_mode="terminate")
    assert env.reset(seed=0)[0] == env.state(2, 0)
    env.s = env.state(1, 8)
    s2, r, term, trunc, info = env.step(UP)
    assert (s2, r, term, trunc, info) == (env.destination, 1.0, True, False, {"prob": 1.0})
    assert env.reset()[0] == env.state(2, 0)
    relocating = MazeWorld(map="dyna")
    relocating.reset(seed=0)
    relocating.s = relocating.state(1, 8)
    assert relocating.step(UP)[2] is False  # the default is unchanged: relocation, no end
