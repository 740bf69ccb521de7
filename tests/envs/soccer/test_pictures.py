"""Simple Soccer's pictures and recordings: pixels where the players, headings, numbers,
states and the score must be, and frames that copy the game."""

from __future__ import annotations

import dataclasses

import gymnasium
import numpy as np
import pytest

import fuzzyrl  # noqa: F401  (registers the worlds)
from fuzzyrl.envs.pixel_font import GLYPHS, text_mask, text_size
from fuzzyrl.envs.soccer import SoccerGame
from fuzzyrl.envs.soccer import render as rd
from fuzzyrl.envs.soccer.recording import Frame, play_match, record_match, snapshot
from fuzzyrl.errors import ConfigError


@pytest.fixture(scope="module")
def match() -> list[Frame]:
    return record_match(600, seed=4, every=100).frames


def clear_players(frame: Frame, margin: float) -> list[int]:
    """Players with no other player or the ball within ``margin`` pixels of their centre."""
    out = []
    for i, p in enumerate(frame.pos):
        others = np.delete(frame.pos, i, axis=0)
        near_player = np.hypot(*(others - p).T).min() < margin
        near_ball = np.hypot(p[0] - frame.ball[0], p[1] - frame.ball[1]) < margin
        if not near_player and not near_ball:
            out.append(i)
    return out


def lit(img: np.ndarray, colour: tuple[int, int, int]) -> np.ndarray:
    return np.all(img == np.array(colour, dtype=np.uint8), axis=-1)


def test_players_ball_and_grass_are_where_the_frame_says(match: list[Frame]) -> None:
    for frame in match:
        img = rd.draw_frame(frame)
        assert img.shape == (400, 700, 3) and img.dtype == np.uint8
        lay = frame.layout
        checked = clear_players(frame, 3 * lay.player_radius)
        assert len(checked) >= 5
        for i in checked:
            x, y = np.round(frame.pos[i]).astype(int)
            kit = rd.KEEPER_KIT if lay.keepers[i] else rd.KITS[lay.teams[i]]
            assert tuple(img[y, x]) == kit, (frame.tick, i)
            # on the disc's rim, away from the heading stroke: the team's colour
            hx, hy = frame.heading[i]
            rx, ry = np.round(frame.pos[i] + 0.8 * lay.player_radius * np.array([-hx, -hy])).astype(int)
            assert tuple(img[ry, rx]) == rd.KITS[lay.teams[i]]
            # the heading stroke runs out to 1.6 radii along the heading, not behind the player
            for side, expected in ((1, True), (-1, False)):
                sx, sy = np.round(frame.pos[i] + side * 1.3 * lay.player_radius * np.array([hx, hy])).astype(int)
                assert lit(img[sy - 1 : sy + 2, sx - 1 : sx + 2], rd.HEADING).any() == expected, (frame.tick, i)
        bx, by = np.round(frame.ball).astype(int)
        assert tuple(img[by, bx]) == rd.BALL
        # grass wherever no player, ball or line is near
        ys, xs = np.mgrid[int(lay.top) + 40 : int(lay.bottom) - 10 : 23, int(lay.left) + 10 : int(lay.right) - 10 : 29]
        spots = np.column_stack([xs.ravel(), ys.ravel()]).astype(float)
        things = np.vstack([frame.pos, [frame.ball]])
        free = np.hypot(*(spots[:, None, :] - things[None, :, :]).transpose(2, 0, 1)).min(axis=1) > 30
        free &= np.abs(spots[:, 0] - (lay.left + lay.right) / 2) > 60  # the halfway line and centre circle
        assert free.sum() > 50
        for x, y in spots[free].astype(int):
            assert tuple(img[y, x]) == rd.GRASS, (frame.tick, x, y)


def test_pitch_lines_and_goals() -> None:
    frame = record_match(1, seed=0).frames[0]
    img = rd.draw_frame(frame)
    lay = frame.layout
    assert tuple(img[int(lay.top), 200]) == rd.LINE and tuple(img[300, int(lay.left)]) == rd.LINE
    assert tuple(img[100, (int(lay.left) + int(lay.right)) // 2]) == rd.LINE  # halfway line
    mid_goal = int((lay.goal_top + lay.goal_bottom) / 2)
    assert tuple(img[mid_goal, int(lay.left) - 3]) == rd.RED_KIT
    assert tuple(img[mid_goal, int(lay.right) + 3]) == rd.BLUE_KIT
    assert tuple(img[int(lay.top) - 1, 5]) == rd.GRASS


def test_numbers_are_drawn_above_the_players(match: list[Frame]) -> None:
    frame = match[-1]
    img = rd.draw_frame(frame)
    r = frame.layout.player_radius
    for i in clear_players(frame, 4 * r):
        x, y = (int(round(c)) for c in frame.pos[i])
        mask = text_mask(str(frame.layout.numbers[i]))
        h, w = mask.shape
        top, left = int(round(y - r)) - 7, x - w // 2
        region = lit(img[top : top + h, left : left + w], rd.NUMBER)
        assert np.array_equal(region, mask), f"player {i}'s number"


def test_states_are_drawn_only_when_asked(match: list[Frame]) -> None:
    frame = match[-1]
    plain, with_states = rd.draw_frame(frame), rd.draw_frame(frame, show_states=True)
    assert not lit(plain, rd.STATE_TEXT).any()
    r = frame.layout.player_radius
    for i in clear_players(frame, 5 * r):
        x, y = (int(round(c)) for c in frame.pos[i])
        mask = text_mask(rd.short_state(frame.states[i]))
        h, w = mask.shape
        top, left = int(round(y + r)) + 3, x - w // 2
        assert np.array_equal(lit(with_states[top : top + h, left : left + w], rd.STATE_TEXT), mask), i
    assert rd.short_state("ChaseBall") == "CHASE" and rd.short_state("SomethingNew") == "SOMET"


def test_the_score_is_drawn_in_the_top_margin(match: list[Frame]) -> None:
    frame = dataclasses.replace(match[0], score=(3, 1))
    img = rd.draw_frame(frame)
    mask = text_mask("3 : 1", 2)
    h, w = mask.shape
    top, left = max(int(frame.layout.top) // 2 - 5, 0), frame.layout.width // 2 - w // 2
    assert np.array_equal(lit(img[top : top + h, left : left + w], rd.NUMBER), mask)
    other = rd.draw_frame(dataclasses.replace(match[0], score=(0, 0)))
    assert not np.array_equal(img[: int(frame.layout.top)], other[: int(frame.layout.top)])
    assert np.array_equal(img[int(frame.layout.top) :], other[int(frame.layout.top) :])


def test_env_picture_is_the_frame_of_its_game() -> None:
    env = gymnasium.make("fuzzyrl/SimpleSoccer-v0", render_mode="rgb_array").unwrapped
    env.reset(seed=2)
    env.step(0)
    assert np.array_equal(env.render(), rd.draw_frame(snapshot(env.game)))
    assert "tick" in rd.render_ansi(env.game)


def test_snapshot_copies_the_game() -> None:
    game = SoccerGame(np.random.default_rng(0))
    game.run(50)
    frame = snapshot(game)
    assert frame.tick == 50 and frame.score == tuple(game.score)
    assert np.array_equal(frame.pos, game.pos) and np.array_equal(frame.heading, game.heading)
    assert frame.ball == (game.ball[0], game.ball[1])
    assert frame.states[0] == "TendGoal" and frame.layout.roles[:3] == ("keeper", "attacker", "attacker")
    before = frame.pos.copy()
    game.run(50)
    assert np.array_equal(frame.pos, before) and not np.array_equal(frame.pos, game.pos)


def test_record_match_keeps_one_frame_every_k_ticks() -> None:
    rec = record_match(25, seed=1, every=10)
    assert [f.tick for f in rec.frames] == [0, 10, 20]
    assert rec.fps == 6.0
    again = record_match(25, seed=1, every=10)
    assert all(np.array_equal(a.pos, b.pos) for a, b in zip(rec.frames, again.frames, strict=True))
    one, two = record_match(400, seed=1, every=400), record_match(400, seed=2, every=400)
    assert not np.array_equal(one.frames[-1].pos, two.frames[-1].pos)
    game = SoccerGame(np.random.default_rng(1))
    game.run(20)
    assert np.array_equal(rec.frames[-1].pos, game.pos)  # the recorder plays the plain match


def test_random_teams_play_a_different_match() -> None:
    default = record_match(300, seed=0).frames[-1]
    random = record_match(300, seed=0, red="random", blue="random").frames[-1]
    assert not np.array_equal(default.pos, random.pos)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"ticks": 0}, "ticks"), ({"ticks": 5, "seed": -1}, "seed"), ({"ticks": 5, "every": 0}, "every"),
    ({"ticks": 5, "red": "scripted"}, "red"), ({"ticks": 5, "blue": 3}, "blue"), ({"ticks": 2.5}, "ticks"),
])  # fmt: skip
def test_bad_recording_arguments_are_refused_before_playing(kwargs: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        play_match(**kwargs)


def test_font_glyphs_are_distinct_and_sized() -> None:
    patterns = {g.tobytes() for g in GLYPHS.values()}
    assert len(patterns) == len(GLYPHS)
    assert text_mask("AB12", 3).shape == (15, 45) == text_size("AB12", 3)[::-1]
    assert np.array_equal(text_mask("a"), text_mask("A"))
    assert np.array_equal(text_mask("~"), GLYPHS["?"])
