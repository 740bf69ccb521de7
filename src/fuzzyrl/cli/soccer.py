"""``fuzzyrl soccer replay|watch``: record a Simple Soccer match and look at it.

``replay --seed S --ticks N -o FILE`` plays ``N`` ticks of the match seeded ``S`` and writes
``FILE``: a self-contained ``.html`` page (:mod:`.replay`), a ``.gif`` or an ``.mp4``
(:mod:`.video`, the ``render`` extra).  ``watch`` shows the match in a pygame window as it is
played.  ``--red``/``--blue`` choose the teams' field-player handlers (``default``: Buckland's
scripted one, ``random``: uniform random decisions).  Wire into the main CLI with
:func:`add_parser`; bad input raises :class:`~fuzzyrl.errors.FuzzyRLError` before anything is
played or written.  ``--red PATH.zip`` (or ``--blue``) plays a learner's saved tables
(``reproduce soccer`` writes them; :func:`.learned.save_learner_tables`) greedily, under the
act semantics they were trained under.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from fuzzyrl.errors import ConfigError

REPLAY_SUFFIXES = (".html", ".gif", ".mp4")

__all__ = ["add_parser", "replay", "watch"]


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register the ``soccer`` command (``replay``, ``watch``) on argparse subparsers."""
    p: argparse.ArgumentParser = subparsers.add_parser(
        "soccer", help="record and watch Simple Soccer matches",
        description="Record a Simple Soccer match and look at it: 'fuzzyrl soccer replay' writes it to a file, "
        "'fuzzyrl soccer watch' shows it in a window.",
    )
    sub = p.add_subparsers(dest="soccer_command", metavar="SUBCOMMAND", required=True)
    rp = sub.add_parser("replay", help="write a match as an HTML replay, a GIF or an MP4",
                        description="Play a match and write it as a self-contained HTML replay (.html), "
                                    "a GIF (.gif) or an MP4 (.mp4), chosen by the output's suffix.")  # fmt: skip
    wp = sub.add_parser("watch", help="play a match in a pygame window",
                        description="Play a match in a pygame window (needs the 'render' extra).")  # fmt: skip
    for q in (rp, wp):
        q.add_argument("--seed", type=int, default=0, help="the match's seed (default 0)")
        q.add_argument("--ticks", type=int, default=3600, help="ticks to play, 60 a second (default 3600)")
        q.add_argument("--red", default="default",
                       help="red field players: default, random or a learner's tables file (.zip)")
        q.add_argument("--blue", default="default",
                       help="blue field players: default, random or a learner's tables file (.zip)")
        q.add_argument("--states", action="store_true", help="draw the players' states (GIF, MP4, window)")
    rp.add_argument("-o", "--out", required=True, help="output file: .html, .gif or .mp4")
    rp.add_argument("--every", type=int, default=1, help="keep one tick in this many (default 1: all)")
    rp.set_defaults(func=_run_replay)
    wp.add_argument("--speed", type=float, default=1.0, help="playback speed, 1 = real time (default 1)")
    wp.set_defaults(func=_run_watch)
    return p


def replay(out: str | Path, seed: int = 0, ticks: int = 3600, red: str = "default", blue: str = "default",
           every: int = 1, show_states: bool = False) -> Path:  # fmt: skip
    """Record the match and write ``out`` (format by suffix); returns the path written."""
    from fuzzyrl.envs.soccer.recording import match_params, record_match, team_handlers

    where = "soccer replay"

    path = Path(out)
    suffix = path.suffix.lower()
    if suffix not in REPLAY_SUFFIXES:
        raise ConfigError(f"{where}: -o {str(out)!r} must end in one of {', '.join(REPLAY_SUFFIXES)}")
    if not path.parent.is_dir():
        raise ConfigError(f"{where}: -o {str(out)!r}: the folder {str(path.parent)!r} does not exist")
    match_params([team_handlers(red, "red", where)[1], team_handlers(blue, "blue", where)[1]], None, where)
    if suffix != ".html":
        from fuzzyrl.envs.window import optional_import

        optional_import("imageio", f"writing {suffix} files")
    rec = record_match(ticks, seed=seed, red=red, blue=blue, every=every, where=where)
    if suffix == ".html":
        from fuzzyrl.envs.soccer.replay import write_replay

        return write_replay(rec, path)
    from fuzzyrl.envs.soccer.video import write_video

    return write_video(rec, path, show_states=show_states)


def watch(seed: int = 0, ticks: int = 3600, red: str = "default", blue: str = "default",
          show_states: bool = False, speed: float = 1.0) -> int:  # fmt: skip
    """Play the match in a window; returns the ticks shown (fewer if the window is closed)."""
    from fuzzyrl import validation as v
    from fuzzyrl.envs.soccer.params import TICKS_PER_SECOND
    from fuzzyrl.envs.soccer.recording import play_match
    from fuzzyrl.envs.soccer.render import draw_frame
    from fuzzyrl.envs.window import Window, optional_import

    speed = v.check_range("speed", speed, 0.0, 100.0, low_inclusive=False, where="soccer watch")
    frames = play_match(ticks, seed=seed, red=red, blue=blue, where="soccer watch")
    optional_import("pygame", "soccer watch")
    window = Window(f"Simple Soccer, seed {seed}")
    shown = 0
    try:
        for frame in frames:
            window.show(draw_frame(frame, show_states=show_states), fps=TICKS_PER_SECOND * speed)
            if window.closed_by_user:
                break
            shown = frame.tick
    finally:
        window.close()
    return shown


def _run_replay(args: argparse.Namespace) -> int:
    path = replay(args.out, seed=args.seed, ticks=args.ticks, red=args.red, blue=args.blue, every=args.every,
                  show_states=args.states)  # fmt: skip
    print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")
    return 0


def _run_watch(args: argparse.Namespace) -> int:
    watch(seed=args.seed, ticks=args.ticks, red=args.red, blue=args.blue, show_states=args.states, speed=args.speed)
    return 0
