"""A recorded match as one self-contained HTML page: a canvas that plays it back.

The page (``replay_template.html`` beside this module) holds the match as JSON in a
``<script type="application/json">`` element and a short script that draws it on a canvas
the size of the game's window (the same layout and colours as
:func:`~fuzzyrl.envs.soccer.render.draw_frame`); it loads nothing from anywhere.
Controls: play/pause (button or space bar), a seek slider (or ← →, Home, End), the speed
(¼× to 16× real time), the players' states on the pitch (checkbox), and a player's team,
number, role and state when the pointer rests on it.  ``window.replay`` exposes the same for
scripts: ``count``, ``frame()``, ``seek(k)``, ``play()``, ``pause()``, ``playing()``,
``setSpeed(x)``, ``advance(ms)`` (the clock step the animation uses), ``playerAt(x, y)``.

Encoding: per frame, positions and the ball in tenths of a pixel, headings in whole
degrees, states as indices into one list of names (about 0.2 kB a frame).
"""

from __future__ import annotations

import html
import json
import math
import re
from importlib import resources
from pathlib import Path
from typing import Any

from fuzzyrl.envs.soccer import render as rd
from fuzzyrl.envs.soccer.recording import TEAM_NAMES, Recording

SPEEDS = (0.25, 0.5, 1, 2, 4, 8, 16)
TEMPLATE = "replay_template.html"  # the page and its script, beside this module


def replay_data(recording: Recording) -> dict[str, Any]:
    """The JSON the page plays (see the module docstring)."""
    lay = recording.layout
    names: list[str] = []
    index: dict[str, int] = {}

    def code(name: str) -> int:
        if name not in index:
            index[name] = len(names)
            names.append(name)
        return index[name]

    frames = recording.frames
    return {
        "version": 1,
        "seed": recording.seed,
        "teams": list(recording.teams),
        "ticks_per_second": recording.ticks_per_second,
        "every": recording.every,
        "layout": {k: getattr(lay, k) for k in ("width", "height", "left", "top", "right", "bottom", "goal_top",
                                                 "goal_bottom", "player_radius", "ball_radius")},  # fmt: skip
        "players": [{"team": TEAM_NAMES[t], "side": t, "number": n, "role": r}
                    for t, n, r in zip(lay.teams, lay.numbers, lay.roles, strict=True)],  # fmt: skip
        "colours": {k: list(getattr(rd, k)) for k in ("GRASS", "LINE", "RED_KIT", "BLUE_KIT", "KEEPER_KIT", "BALL",
                                                       "HEADING", "NUMBER", "STATE_TEXT")},  # fmt: skip
        "centre_circle": rd.CENTRE_CIRCLE,
        "short_states": dict(rd.SHORT_STATES),
        "frames": {
            "tick": [f.tick for f in frames],
            "score": [list(f.score) for f in frames],
            "ball": [[round(f.ball[0] * 10), round(f.ball[1] * 10)] for f in frames],
            "x": [[round(float(x) * 10) for x in f.pos[:, 0]] for f in frames],
            "y": [[round(float(y) * 10) for y in f.pos[:, 1]] for f in frames],
            "heading": [[round(math.degrees(math.atan2(hy, hx))) for hx, hy in f.heading] for f in frames],
            "state": [[code(s) for s in f.states] for f in frames],
            "team_state": [[code(s) for s in f.team_states] for f in frames],
        },
        "state_names": names,
    }


def replay_html(recording: Recording, title: str | None = None) -> str:
    """The page as a string."""
    data = json.dumps(replay_data(recording), separators=(",", ":"))
    data = data.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    if title is None:
        red, blue = recording.teams
        title = f"Simple Soccer replay: seed {recording.seed}, red {red} vs blue {blue}"
    speeds = "".join(f'<option value="{s}"{" selected" if s == 1 else ""}>{s}×</option>' for s in SPEEDS)
    page = resources.files("fuzzyrl.envs.soccer").joinpath(TEMPLATE).read_text(encoding="utf-8")
    values = {"TITLE": html.escape(title), "SPEEDS": speeds, "W": str(recording.layout.width),
              "H": str(recording.layout.height), "DATA": data}  # fmt: skip
    return re.sub(r"@(TITLE|SPEEDS|W|H|DATA)@", lambda m: values[m.group(1)], page)


def write_replay(recording: Recording, path: str | Path, title: str | None = None) -> Path:
    """Write the page to ``path`` (under a temporary name first); returns the path."""
    from fuzzyrl.persistence.savefile import atomic_write_bytes

    return atomic_write_bytes(path, replay_html(recording, title).encode("utf-8"))  # a fresh temporary name
