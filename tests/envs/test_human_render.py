"""``render_mode="human"``: every world shows its ``rgb_array`` picture in a pygame window.

Run headless with SDL's dummy video driver: the window is a real pygame display surface
whose pixels are read back and compared with the same world's ``rgb_array`` picture.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from typing import Any

import gymnasium
import numpy as np
import pytest

import fuzzyrl
from fuzzyrl.envs.window import Window, WindowedEnv, enlargement, optional_import
from fuzzyrl.errors import ConfigError

IDS = fuzzyrl.registered_ids()
FAST = 10_000  # frames per second for the tests: no waiting between frames
SOCCER_KW = {"max_episode_ticks": 150}  # short steps (a kick comes before a stall): the soccer window shows every tick


@pytest.fixture
def pygame(monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    pg = pytest.importorskip("pygame")
    pg.display.quit()
    yield pg
    pg.display.quit()


def make(env_id: str, render_mode: str) -> Any:
    kwargs = SOCCER_KW if "Soccer" in env_id else {}
    env = gymnasium.make(env_id, render_mode=render_mode, **kwargs)
    env.unwrapped.metadata = {**env.unwrapped.metadata, "render_fps": FAST}
    return env


def window_pixels(pg: Any) -> np.ndarray:
    surface = pg.display.get_surface()
    assert surface is not None, "no window is open"
    return pg.surfarray.array3d(surface).swapaxes(0, 1)


def enlarged(frame: np.ndarray) -> np.ndarray:
    k = enlargement(frame.shape[0], frame.shape[1])
    return frame.repeat(k, axis=0).repeat(k, axis=1)


@pytest.mark.parametrize("env_id", IDS)
def test_every_world_with_pictures_offers_a_window(env_id: str) -> None:
    env = gymnasium.make(env_id).unwrapped
    modes = env.metadata["render_modes"]
    assert "rgb_array" in modes and "human" in modes
    assert isinstance(env, WindowedEnv)


@pytest.mark.parametrize("env_id", IDS)
def test_the_window_shows_the_rgb_picture_after_reset_and_each_step(pygame: Any, env_id: str) -> None:
    human, twin = make(env_id, "human"), make(env_id, "rgb_array")
    human.reset(seed=3)
    twin.reset(seed=3)
    assert human.render() is None
    assert np.array_equal(window_pixels(pygame), enlarged(twin.render()))
    human.action_space.seed(5)
    for _ in range(3):
        action = human.action_space.sample()
        out = human.step(action)
        twin.step(action)
        shown = window_pixels(pygame)
        assert np.array_equal(shown, enlarged(twin.render())), f"{env_id}: the window is not the rgb picture"
        if out[2] or out[3]:
            break
    assert pygame.display.get_caption()[0] == type(human.unwrapped).__name__
    human.close()
    assert not pygame.display.get_init() and pygame.display.get_surface() is None
    twin.close()


def test_small_pictures_are_enlarged_by_a_whole_factor(pygame: Any) -> None:
    env = make("fuzzyrl/RoboCupKick-v0", "human")  # 128 × 128 pictures
    env.reset(seed=0)
    assert pygame.display.get_surface().get_size() == (256, 256)
    assert enlargement(16, 176) == 5 and enlargement(400, 700) == 1
    env.close()


def test_soccer_window_shows_every_tick(pygame: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    env = make("fuzzyrl/SimpleSoccer-v0", "human")
    shown: list[int] = []
    real_show = Window.show

    def counting_show(self: Window, frame: np.ndarray, fps: float | None = None, caption: str | None = None) -> None:
        shown.append(env.unwrapped.game.tick_count)
        real_show(self, frame, fps, caption)

    monkeypatch.setattr(Window, "show", counting_show)
    env.reset(seed=0)
    start = env.unwrapped.game.tick_count
    for _ in range(50):  # several learners may decide in one tick: step until the match moves on
        env.step(0)
        if env.unwrapped.game.tick_count > start + 1:
            break
    ticks = list(range(1, env.unwrapped.game.tick_count + 1))
    # every tick shown once, in order (and again at the end of a step: a decision can change the picture)
    assert sorted(set(shown)) == ticks and shown == sorted(shown) and env.unwrapped.game.tick_count > start
    env.close()


def test_soccer_parallel_env_shows_every_tick_in_a_window(pygame: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    from fuzzyrl.envs.soccer import parallel_env

    human = parallel_env(render_mode="human", red=[1, 2], blue=[3], max_episode_ticks=150)
    twin = parallel_env(render_mode="rgb_array", red=[1, 2], blue=[3], max_episode_ticks=150)
    human.metadata = {**human.metadata, "render_fps": FAST}
    shown: list[int] = []
    real_show = Window.show

    def counting_show(self: Window, frame: np.ndarray, fps: float | None = None, caption: str | None = None) -> None:
        shown.append(human.game.tick_count)
        real_show(self, frame, fps, caption)

    monkeypatch.setattr(Window, "show", counting_show)
    human.reset(seed=4)
    twin.reset(seed=4)
    assert human.render() is None and np.array_equal(window_pixels(pygame), enlarged(twin.render()))
    for _ in range(20):
        actions = {a: 0 for a in human.agents}
        human.step(actions)
        twin.step(actions)
        assert np.array_equal(window_pixels(pygame), enlarged(twin.render()))
        if not human.agents:
            break
    assert human.game.tick_count > 0 and shown == sorted(shown)
    assert sorted(set(shown)) == list(range(1, human.game.tick_count + 1))
    assert pygame.display.get_caption()[0] == "SimpleSoccerParallelEnv"
    human.close()
    assert pygame.display.get_surface() is None
    with pytest.raises(ConfigError, match="render_mode"):
        parallel_env(render_mode="window")


def test_closing_the_window_by_hand_stops_the_showing(pygame: Any) -> None:
    env = make("fuzzyrl/CliffWorld-v0", "human")
    env.reset(seed=0)
    assert pygame.display.get_surface() is not None
    pygame.event.post(pygame.event.Event(pygame.QUIT))
    env.step(1)  # the window reads the close request and shuts
    assert pygame.display.get_surface() is None
    env.step(1)  # the episode goes on without a window
    assert pygame.display.get_surface() is None
    assert env.unwrapped._window.closed_by_user
    env.close()


def test_window_refuses_a_picture_that_is_not_rgb(pygame: Any) -> None:
    with pytest.raises(ConfigError, match="uint8"):
        Window("test").show(np.zeros((4, 4), dtype=np.uint8))
    with pytest.raises(ConfigError, match="uint8"):
        Window("test").show(np.zeros((4, 4, 3), dtype=np.float64))


def test_missing_pygame_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pygame", None)  # as if pygame were not installed
    with pytest.raises(ConfigError, match=r"fuzzyrl\[render\]"):
        optional_import("pygame", 'render_mode="human"')
    env = gymnasium.make("fuzzyrl/MazeWorld-v0", render_mode="human")
    with pytest.raises(ConfigError, match="pygame"):
        env.reset(seed=0)


def test_soccer_watch_plays_the_match_in_a_window(pygame: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    from fuzzyrl.cli.soccer import watch
    from fuzzyrl.envs.soccer.recording import record_match
    from fuzzyrl.envs.soccer.render import draw_frame

    last: list[np.ndarray] = []
    real_show = Window.show

    def keep_last(self: Window, frame: np.ndarray, fps: float | None = None, caption: str | None = None) -> None:
        real_show(self, frame, fps, caption)
        last[:] = [window_pixels(pygame)]

    monkeypatch.setattr(Window, "show", keep_last)
    assert watch(seed=2, ticks=30, show_states=True, speed=100.0) == 30
    expected = draw_frame(record_match(30, seed=2).frames[-1], show_states=True)
    assert np.array_equal(last[0], expected)  # the window's last picture is the match at tick 30
    assert pygame.display.get_surface() is None  # closed at the end
    with pytest.raises(ConfigError, match="speed"):
        watch(ticks=5, speed=0)


def test_the_window_shows_the_new_layout_on_the_step_that_changes_it(pygame: Any) -> None:
    human = gymnasium.make("fuzzyrl/BlockingMaze-v0", render_mode="human", change_step=3)
    twin = gymnasium.make("fuzzyrl/BlockingMaze-v0", render_mode="rgb_array", change_step=3)
    human.unwrapped.metadata = {**human.unwrapped.metadata, "render_fps": FAST}
    human.reset(seed=0)
    twin.reset(seed=0)
    layouts = []
    for action in (0, 0, 0, 0):
        info = human.step(action)[4]
        twin.step(action)
        layouts.append(info["layout"])
        assert np.array_equal(window_pixels(pygame), enlarged(twin.render())), f"layout {info['layout']}"
    assert layouts[0] == 0 and layouts[-1] == 1  # the change happened inside the loop
    human.close()
    twin.close()
