"""GIF and MP4 files of a recorded match, written through imageio (the ``render`` extra).

The pictures are :func:`~fuzzyrl.envs.soccer.render.draw_frame`'s.  A GIF stores each
frame's palette indices against one fixed palette (the renderer's colours, which are the
only colours it draws), so it keeps the exact colours and needs no colour quantisation; its
frame times are whole hundredths of a second, so by default it keeps one frame in
``ceil(fps / 25)``.  An MP4 (H.264 through imageio-ffmpeg) keeps every frame.  The file is
written under a temporary name and renamed when complete: a failed export leaves nothing.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.envs.soccer import render as rd
from fuzzyrl.envs.soccer.recording import Recording
from fuzzyrl.envs.window import optional_import
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.safefs import temporary_beside

VIDEO_SUFFIXES = (".gif", ".mp4")
GIF_MAX_FPS = 25.0
PALETTE = (rd.GRASS, rd.LINE, rd.RED_KIT, rd.BLUE_KIT, rd.KEEPER_KIT, rd.BALL, rd.HEADING, rd.NUMBER,
           rd.STATE_TEXT, rd.REGION)  # fmt: skip


def _packed(rgb: np.ndarray) -> np.ndarray:
    c = rgb.astype(np.uint32)
    return (c[..., 0] << 16) | (c[..., 1] << 8) | c[..., 2]


_KEYS = _packed(np.array(PALETTE, dtype=np.uint8))
_ORDER = np.argsort(_KEYS)
_SORTED_KEYS = _KEYS[_ORDER]
_PALETTE_BYTES = bytes(np.array(PALETTE, dtype=np.uint8)[_ORDER].ravel())


def palette_indices(img: np.ndarray) -> np.ndarray:
    """``uint8[h, w]``: each pixel's index in the GIF palette (every pixel must be a
    renderer colour)."""
    keys = _packed(img)
    idx = np.minimum(np.searchsorted(_SORTED_KEYS, keys), len(_SORTED_KEYS) - 1)
    if not np.array_equal(_SORTED_KEYS[idx], keys):
        raise ConfigError("write_video: the picture has a colour outside the renderer's palette")
    return idx.astype(np.uint8)


def default_every(recording: Recording, suffix: str) -> int:
    """Keep one recorded frame in this many: all for MP4, ≤ 25 per second for GIF."""
    return max(1, math.ceil(recording.fps / GIF_MAX_FPS)) if suffix == ".gif" else 1


def _pictures(recording: Recording, every: int, show_states: bool) -> Iterator[np.ndarray]:
    for frame in recording.frames[::every]:
        yield rd.draw_frame(frame, show_states=show_states)


def write_video(recording: Recording, path: str | Path, every: int | None = None, show_states: bool = False) -> Path:
    """Write ``recording`` as a ``.gif`` or ``.mp4`` (by ``path``'s suffix), one picture for
    every ``every`` recorded frames; returns the path."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in VIDEO_SUFFIXES:
        raise ConfigError(f"write_video: {str(path)!r} must end in one of {', '.join(VIDEO_SUFFIXES)}")
    every = default_every(recording, suffix) if every is None else v.check_int("every", every, 1, where="write_video")
    iio = optional_import("imageio.v3" if suffix == ".gif" else "imageio.v2", f"writing {suffix} files")
    fps = recording.fps / every
    partial = temporary_beside(path, suffix)  # a fresh name (O_EXCL): a planted link is never written through
    try:
        if suffix == ".gif":
            frames = np.stack([palette_indices(img) for img in _pictures(recording, every, show_states)])
            iio.imwrite(partial, frames, plugin="pillow", is_batch=True, palette=_PALETTE_BYTES,
                        duration=round(1000 / fps), loop=0)  # fmt: skip
        else:
            optional_import("imageio_ffmpeg", "writing .mp4 files")
            with iio.get_writer(partial, format="FFMPEG", fps=fps, codec="libx264", pixelformat="yuv420p",
                                macro_block_size=2) as writer:  # fmt: skip
                for img in _pictures(recording, every, show_states):
                    writer.append_data(img)
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)
    return path


@functools.lru_cache(maxsize=1)
def record_every_tick_class() -> type:
    """:class:`RecordEveryTick`, built on first use (Gymnasium's RecordVideo needs moviepy)."""
    from gymnasium.wrappers import RecordVideo

    class RecordEveryTick(RecordVideo):
        """Gymnasium's ``RecordVideo`` keeping every frame of an ``rgb_array_list`` env's
        ``render()`` (``RecordVideo`` itself keeps the last one per step): over
        ``SimpleSoccer-v0`` with ``render_mode="rgb_array_list"`` the video has every tick of
        play, not one frame per decision, at the env's 60 frames per second."""

        def _capture_frame(self) -> None:
            frames = self.env.render()
            if isinstance(frames, list):
                self.recorded_frames += frames
            elif isinstance(frames, np.ndarray):
                self.recorded_frames.append(frames)

    return RecordEveryTick


def __getattr__(name: str) -> type:
    if name == "RecordEveryTick":
        return record_every_tick_class()
    raise AttributeError(name)
