"""Drawing a match: an RGB raster with NumPy (no window, no matplotlib) and a text picture.

:func:`draw_frame` draws a :class:`~fuzzyrl.envs.soccer.recording.Frame`; :func:`render_rgb`
and :func:`render_ansi` draw a game through :func:`~fuzzyrl.envs.soccer.recording.snapshot`.
The picture is the game's 700 × 400 window: the pitch with its halfway line, centre circle
and the two goals (red defends the left one); each player a disc in the team's colour (a
keeper with a yellow centre), a dark stroke from the disc along the heading, the player's
number above it (0 the keeper, 1–2 attackers, 3–4 defenders) and, with
``show_states=True``, a short name of its state below it (:data:`SHORT_STATES`) and the team
states under the pitch; the ball; the score and the clock in the top margin.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from fuzzyrl.envs.pixel_font import draw_text
from fuzzyrl.envs.soccer.params import TICKS_PER_SECOND
from fuzzyrl.envs.soccer.recording import TEAM_NAMES, Frame, Layout, snapshot

if TYPE_CHECKING:
    from fuzzyrl.envs.soccer.game import SoccerGame

GRASS, LINE, RED_KIT, BLUE_KIT, KEEPER_KIT, BALL = (
    (40, 120, 40), (230, 230, 230), (220, 40, 40), (40, 80, 220), (240, 200, 40), (255, 255, 255),
)  # fmt: skip
HEADING, NUMBER, STATE_TEXT, REGION = (20, 20, 20), (255, 255, 255), (255, 255, 160), (70, 150, 70)
KITS = (RED_KIT, BLUE_KIT)
CENTRE_CIRCLE = 45.0  # px, radius

#: the labels drawn under the players with ``show_states=True``
SHORT_STATES = {
    "Wait": "WAIT", "ReturnToHomeRegion": "HOME", "ChaseBall": "CHASE", "KickBall": "KICK", "Dribble": "DRIB",
    "ReceiveBall": "RECV", "SupportAttacker": "SUPP", "TendGoal": "TEND", "ReturnHome": "HOME",
    "InterceptBall": "INTCP", "PutBallBackInPlay": "PUTBK",
    "Defending": "DEFENDING", "Attacking": "ATTACKING", "PrepareForKickOff": "KICK-OFF",
}  # fmt: skip


def short_state(name: str) -> str:
    """The label of state ``name`` (its first five letters when it has none)."""
    return SHORT_STATES.get(name, name[:5].upper())


def _disc(img: np.ndarray, x: float, y: float, r: float, colour: tuple[int, int, int]) -> None:
    h, w, _ = img.shape
    x0, x1 = max(int(x - r), 0), min(int(x + r) + 1, w)
    y0, y1 = max(int(y - r), 0), min(int(y + r) + 1, h)
    if x0 >= x1 or y0 >= y1:
        return
    yy, xx = np.ogrid[y0:y1, x0:x1]
    inside = (xx - x) ** 2 + (yy - y) ** 2 <= r * r
    img[y0:y1, x0:x1][inside] = colour


def _segment(img: np.ndarray, x0: float, y0: float, x1: float, y1: float, colour: tuple[int, int, int],
             thick: int = 2) -> None:  # fmt: skip
    n = int(max(abs(x1 - x0), abs(y1 - y0))) + 2
    t = np.arange(n) / (n - 1)
    xs = np.round(x0 + t * (x1 - x0)).astype(int)
    ys = np.round(y0 + t * (y1 - y0)).astype(int)
    h, w, _ = img.shape
    for d in range(thick):
        ok = (xs + d >= 0) & (xs + d < w) & (ys >= 0) & (ys < h)
        img[ys[ok], xs[ok] + d] = colour
        ok = (xs >= 0) & (xs < w) & (ys + d >= 0) & (ys + d < h)
        img[ys[ok] + d, xs[ok]] = colour


def _circle(img: np.ndarray, x: float, y: float, r: float, colour: tuple[int, int, int]) -> None:
    t = np.linspace(0.0, 2.0 * math.pi, int(2 * math.pi * r) + 8)
    cols, rows = np.round(x + r * np.cos(t)).astype(int), np.round(y + r * np.sin(t)).astype(int)
    img[rows, cols] = colour


@lru_cache(maxsize=8)
def _pitch(lay: Layout, show_regions: bool) -> np.ndarray:
    """The empty pitch (kept: every frame of a match starts from a copy)."""
    img = np.zeros((lay.height, lay.width, 3), dtype=np.uint8)
    img[:] = GRASS
    x0, t, r, b = int(lay.left), int(lay.top), int(lay.right), int(lay.bottom)
    img[t, x0 : r + 1] = img[b, x0 : r + 1] = LINE
    img[t : b + 1, x0] = img[t : b + 1, r] = LINE
    cx, cy = (x0 + r) // 2, (t + b) // 2
    img[t : b + 1, cx] = LINE
    _circle(img, cx, cy, CENTRE_CIRCLE, LINE)
    _disc(img, cx, cy, 2, LINE)
    gt, gb = int(lay.goal_top), int(lay.goal_bottom)
    img[gt : gb + 1, max(x0 - 6, 0) : x0] = RED_KIT
    img[gt : gb + 1, r + 1 : r + 7] = BLUE_KIT
    if show_regions:
        for rl, rt, rr, rb in np.array(lay.regions, dtype=int):
            img[rt:rb, rl] = img[rt, rl:rr] = REGION
    img.flags.writeable = False
    return img


def _scoreboard(img: np.ndarray, frame: Frame, show_states: bool) -> None:
    lay = frame.layout
    mid = lay.width // 2
    y = max(int(lay.top) // 2 - 5, 0)
    draw_text(img, f"{frame.score[0]} : {frame.score[1]}", mid, y, NUMBER, scale=2, anchor="centre")
    draw_text(img, TEAM_NAMES[0], mid - 40, y, RED_KIT, scale=2, anchor="centre")
    draw_text(img, TEAM_NAMES[1], mid + 44, y, BLUE_KIT, scale=2, anchor="centre")
    seconds = frame.tick // TICKS_PER_SECOND
    draw_text(img, f"{seconds // 60:02d}:{seconds % 60:02d}", int(lay.right) - 40, y, NUMBER, scale=2)
    draw_text(img, f"TICK {frame.tick}", int(lay.left), y + 2, NUMBER)
    if show_states:
        yb = int(lay.bottom) + 6
        quarter = (lay.right - lay.left) / 4
        for team, name in enumerate(frame.team_states):
            x = int(lay.left + quarter * (1 + 2 * team))
            draw_text(img, f"{TEAM_NAMES[team]} {short_state(name)}", x, yb, STATE_TEXT, anchor="centre")


def draw_frame(frame: Frame, show_states: bool = False, show_regions: bool = False) -> np.ndarray:
    """The ``uint8[height, width, 3]`` picture of ``frame``; see the module docstring."""
    lay = frame.layout
    img = _pitch(lay, show_regions).copy()
    _scoreboard(img, frame, show_states)
    r = lay.player_radius
    for i in range(len(frame.pos)):
        x, y = frame.pos[i]
        hx, hy = frame.heading[i]
        _disc(img, x, y, r, KITS[lay.teams[i]])
        if lay.keepers[i]:
            _disc(img, x, y, r / 2, KEEPER_KIT)
        _segment(img, x + 0.5 * r * hx, y + 0.5 * r * hy, x + 1.6 * r * hx, y + 1.6 * r * hy, HEADING)
        draw_text(img, str(lay.numbers[i]), int(round(x)), int(round(y - r)) - 7, NUMBER, anchor="centre")
        if show_states:
            draw_text(img, short_state(frame.states[i]), int(round(x)), int(round(y + r)) + 3, STATE_TEXT,
                      anchor="centre")  # fmt: skip
    _disc(img, frame.ball[0], frame.ball[1], lay.ball_radius, BALL)
    return img


def render_rgb(game: SoccerGame, show_regions: bool = False, show_states: bool = False) -> np.ndarray:
    """:func:`draw_frame` of the game now."""
    return draw_frame(snapshot(game), show_states=show_states, show_regions=show_regions)


def render_ansi(game: SoccerGame, cols: int = 70, rows: int = 20) -> str:
    """A text picture: ``R``/``B`` field players, ``r``/``b`` keepers, ``o`` the ball."""
    frame = snapshot(game)
    lay = frame.layout
    grid = [["." for _ in range(cols)] for _ in range(rows)]

    def cell(x: float, y: float) -> tuple[int, int]:
        c = int((x - lay.left) / (lay.right - lay.left) * (cols - 1) + 0.5)
        r = int((y - lay.top) / (lay.bottom - lay.top) * (rows - 1) + 0.5)
        return min(max(r, 0), rows - 1), min(max(c, 0), cols - 1)

    for i in range(len(frame.pos)):
        r, c = cell(*frame.pos[i])
        ch = "RB"[lay.teams[i]]
        grid[r][c] = ch.lower() if lay.keepers[i] else ch
    r, c = cell(*frame.ball)
    grid[r][c] = "o"
    head = f"red {frame.score[0]} : {frame.score[1]} blue   tick {frame.tick}"
    return "\n".join([head, *("".join(row) for row in grid)]) + "\n"
