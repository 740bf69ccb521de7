"""Pictures of the grid worlds: text, RGB arrays, and the value/arrow overlay."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
import pytest

import fuzzyrl
from fuzzyrl.envs.grid import render
from fuzzyrl.envs.grid.grid import GridWorldEnv
from fuzzyrl.envs.grid.poole import PooleGridWorld
from fuzzyrl.errors import ConfigError

# The grid worlds (other worlds' pictures are checked by test_registry's check_env).
IDS = [i for i in fuzzyrl.registered_ids() if isinstance(gymnasium.make(i).unwrapped, GridWorldEnv)]


def make_env(env_id: str, **kwargs: Any) -> Any:
    """The unwrapped world (typed ``Any``: the tests use the grid worlds' own attributes)."""
    return gymnasium.make(env_id, **kwargs).unwrapped


@pytest.mark.parametrize("env_id", IDS)
def test_ansi_names_the_agent(env_id: str) -> None:
    env = make_env(env_id, render_mode="ansi")
    env.reset(seed=0)
    text = env.render()
    assert isinstance(text, str)
    assert text.count("@") == 1
    rows, cols = env.shape
    lines = text.strip("\n").splitlines()
    assert len(lines) == rows and all(len(line.split()) == cols for line in lines)
    r, c = env.cell(env.s)
    assert lines[r].split()[c] == "@"


@pytest.mark.parametrize("env_id", IDS)
def test_rgb_array_shape_and_dtype(env_id: str) -> None:
    env = make_env(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    rows, cols = env.shape
    assert isinstance(img, np.ndarray)
    assert img.dtype == np.uint8 and img.shape == (rows * render.CELL, cols * render.CELL, 3)


@pytest.mark.parametrize("env_id", IDS)
def test_overlay_shows_arrows_and_values(env_id: str) -> None:
    env = make_env(env_id, render_mode="ansi")
    env.reset(seed=0)
    n_s, n_a = env.observation_space.n, env.action_space.n
    arrows = env.action_arrows
    q = np.zeros((n_s, n_a))
    q[:, 1] = np.linspace(1.0, 2.0, n_s)  # every greedy action is action 1
    env.set_overlay(q)
    text = env.render()
    assert "greedy actions:" in text and "state values:" in text
    arrow_grid = text.split("greedy actions:\n")[1].split("\n\n")[0]
    assert set(arrow_grid.split()) <= {arrows[1], "X"}
    assert arrows[1] in arrow_grid
    picture = make_env(env_id, render_mode="rgb_array")
    picture.reset(seed=0)
    plain = picture.render()
    picture.set_overlay(q)
    overlaid = picture.render()
    assert overlaid.shape == plain.shape and not np.array_equal(overlaid, plain)
    env.set_overlay(None)
    assert "greedy actions:" not in env.render()


def test_overlay_shape_is_checked() -> None:
    env = make_env("fuzzyrl/PooleGridWorld-v0", render_mode="ansi")
    with pytest.raises(ConfigError, match="shape"):
        env.set_overlay(np.zeros((3, 4)))


def test_no_render_mode_renders_nothing() -> None:
    env = make_env("fuzzyrl/MazeWorld-v0")
    env.reset(seed=0)
    assert env.render() is None


def test_unknown_render_mode_is_refused() -> None:
    with pytest.raises(ConfigError, match="render_mode"):
        PooleGridWorld(render_mode="video")
