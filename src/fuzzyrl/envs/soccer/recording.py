"""A match as a list of frames: what the pictures, videos and the HTML replay draw.

:func:`snapshot` is the one place that reads a :class:`~fuzzyrl.envs.soccer.game.SoccerGame`
for the viewers: positions, headings, the ball, the score, the players' and teams' state
names and the pitch.  Everything that draws a match (:mod:`.render`, :mod:`.video`,
:mod:`.replay`) draws a :class:`Frame`, so a change of the game's inner layout is met here
alone.  :func:`play_match` plays a match with the scripted or random handlers (Buckland
2005, ch. 4; Costello 2007 §4) and yields one frame every ``every`` ticks;
:func:`record_match` keeps them as a :class:`Recording`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.codes import (
    ATTACKER,
    DEFENDER,
    KEEPER,
    N_PLAYERS,
    ROLES,
    STATE_NAMES,
    TEAM_SIZE,
    TEAM_STATE_NAMES,
)
from fuzzyrl.envs.soccer.game import Handler, SoccerGame
from fuzzyrl.envs.soccer.params import TICKS_PER_SECOND, SoccerParams
from fuzzyrl.errors import ConfigError

ROLE_NAMES = {KEEPER: "keeper", ATTACKER: "attacker", DEFENDER: "defender"}
TEAM_NAMES = ("red", "blue")
HANDLERS = ("default", "random")


@dataclass(frozen=True)
class Layout:
    """What does not change during a match: the window, the pitch, the players' teams, numbers
    (0 the keeper, 1–2 attackers, 3–4 defenders, as ``learners=`` counts them) and roles.
    Hashable, so pictures of the empty pitch can be kept per layout."""

    width: int
    height: int
    left: float
    top: float
    right: float
    bottom: float
    goal_top: float
    goal_bottom: float
    player_radius: float
    ball_radius: float
    regions: tuple[tuple[float, float, float, float], ...]  # 18 × (left, top, right, bottom)
    teams: tuple[int, ...]
    numbers: tuple[int, ...]
    roles: tuple[str, ...]

    @property
    def keepers(self) -> tuple[bool, ...]:
        return tuple(r == "keeper" for r in self.roles)


@dataclass(frozen=True)
class Frame:
    """The match at one tick.  ``pos``/``heading`` are ``float64[10, 2]`` (rows 0–4 red,
    5–9 blue), ``states`` the players' state names, ``team_states`` the teams'."""

    tick: int
    score: tuple[int, int]
    ball: tuple[float, float]
    pos: np.ndarray
    heading: np.ndarray
    states: tuple[str, ...]
    team_states: tuple[str, str]
    game_on: bool
    layout: Layout = field(repr=False)


def layout_of(game: SoccerGame) -> Layout:
    """The :class:`Layout` of ``game``."""
    p, pt = game.params, game.pitch
    return Layout(
        width=int(p.window_width), height=int(p.window_height), left=pt.left, top=pt.top, right=pt.right,
        bottom=pt.bottom, goal_top=pt.goal_top, goal_bottom=pt.goal_bottom, player_radius=p.player_radius,
        ball_radius=p.ball_radius, regions=tuple((a, b, c, d) for a, b, c, d in np.asarray(pt.region_rects).tolist()),
        teams=tuple(i // TEAM_SIZE for i in range(N_PLAYERS)), numbers=tuple(i % TEAM_SIZE for i in range(N_PLAYERS)),
        roles=tuple(ROLE_NAMES[ROLES[i % TEAM_SIZE]] for i in range(N_PLAYERS)),
    )  # fmt: skip


def snapshot(game: SoccerGame, layout: Layout | None = None) -> Frame:
    """The viewers' copy of ``game`` now (``layout`` saves recomputing it for every tick)."""
    return Frame(
        tick=int(game.tick_count),
        score=(int(game.score[0]), int(game.score[1])),
        ball=(float(game.ball[0]), float(game.ball[1])),
        pos=np.array(game.pos, dtype=np.float64),
        heading=np.array(game.heading, dtype=np.float64),
        states=tuple(STATE_NAMES.get(int(s), f"state {int(s)}") for s in game.state),
        team_states=(TEAM_STATE_NAMES[int(game.team_state[0])], TEAM_STATE_NAMES[int(game.team_state[1])]),
        game_on=bool(game.game_on),
        layout=layout_of(game) if layout is None else layout,
    )


@dataclass
class Recording:
    """Frames of one match, ``every`` ticks apart, with what made it."""

    frames: list[Frame]
    every: int = 1
    seed: int | None = None
    teams: tuple[str, str] = ("default", "default")
    ticks_per_second: int = TICKS_PER_SECOND

    @property
    def layout(self) -> Layout:
        return self.frames[0].layout

    @property
    def fps(self) -> float:
        """Frames per second of play."""
        return self.ticks_per_second / self.every


def team_handler(value: Any, name: str, where: str) -> Handler:
    """The field players' handler named ``"default"`` (Buckland's) or ``"random"``."""
    choice = v.check_choice(name, value, HANDLERS, where)
    return None if choice == "default" else dp.random_policy


def team_handlers(value: Any, name: str, where: str) -> tuple[list[Handler], str | None]:
    """A team's five handlers (keeper first) from ``"default"``, ``"random"`` or the path of a
    learner's tables (a ``.zip`` of :func:`.learned.save_learner_tables`: its greedy tables),
    and the act semantics a learner file was trained under (None for the names)."""
    if isinstance(value, (str, Path)) and str(value).lower().endswith(".zip"):
        from fuzzyrl.envs.soccer.learned import load_learner_tables

        learner = load_learner_tables(value)
        return [None, *learner.handlers()], learner.act_semantics
    return [team_handler(value, name, where)] * TEAM_SIZE, None


def match_params(semantics: list[str | None], params: SoccerParams | None, where: str) -> SoccerParams:
    """``params`` with the act semantics the learner files were trained under (they must agree)."""
    wanted = {s for s in semantics if s is not None}
    p = params or SoccerParams()
    if len(wanted) > 1:
        raise ConfigError(f"{where}: the two learner files were trained under different act semantics "
                          f"({' and '.join(sorted(wanted))}); one match has one")  # fmt: skip
    if wanted:
        sem = wanted.pop()
        if params is not None and params.act_semantics != sem:
            raise ConfigError(f"{where}: params.act_semantics={params.act_semantics!r}, but the learner file was "
                              f"trained under {sem!r}")  # fmt: skip
        p = replace(p, act_semantics=sem)
    return p


def play_match(ticks: int, seed: int = 0, red: str = "default", blue: str = "default", every: int = 1,
               params: SoccerParams | None = None, where: str = "play_match") -> Iterator[Frame]:  # fmt: skip
    """The frames of a new match from ``seed`` as it is played: the first, then one every
    ``every`` ticks up to tick ``ticks`` (``ticks // every + 1`` frames).  ``red``/``blue``:
    ``"default"``, ``"random"`` or a learner's tables file (``.zip``), played greedily under
    the act semantics stored in it.  The arguments are checked at once, before the first frame
    is asked for."""
    ticks = v.check_int("ticks", ticks, 1, where=where)
    seed = v.check_int("seed", seed, 0, where=where)
    every = v.check_int("every", every, 1, where=where)
    (red_h, red_sem), (blue_h, blue_sem) = team_handlers(red, "red", where), team_handlers(blue, "blue", where)
    game = SoccerGame(np.random.default_rng(seed), match_params([red_sem, blue_sem], params, where), red_h + blue_h)
    return _frames(game, ticks, every)


def _frames(game: SoccerGame, ticks: int, every: int) -> Iterator[Frame]:
    layout = layout_of(game)
    yield snapshot(game, layout)
    for t in range(1, ticks + 1):
        game.tick()
        if t % every == 0:
            yield snapshot(game, layout)


def record_match(ticks: int, seed: int = 0, red: str = "default", blue: str = "default", every: int = 1,
                 params: SoccerParams | None = None, where: str = "record_match") -> Recording:  # fmt: skip
    """:func:`play_match`'s frames, kept."""
    frames = list(play_match(ticks, seed, red, blue, every, params, where=where))
    return Recording(frames, every=every, seed=seed, teams=(red, blue))
