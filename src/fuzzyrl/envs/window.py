"""``render_mode="human"``: the worlds' RGB pictures shown in a pygame window.

Every world draws its ``rgb_array`` picture with NumPy alone; this module puts those
pictures on the screen.  :class:`Window` is one pygame window (pygame is imported when the
first frame is shown, so it is only needed by who asks for a window: ``pip install
fuzzyrl[render]``).  :class:`WindowedEnv` is the Gymnasium base class of the worlds that offer
the mode: ``render()`` hands its picture to :meth:`WindowedEnv.present`, which shows it in
human mode (and returns ``None``, as Gymnasium asks) or returns it otherwise; ``reset()`` and
``step()`` call :meth:`WindowedEnv.render_if_human` so the window follows the episode without
explicit ``render()`` calls, as in Gymnasium's own worlds.

Small pictures (a bandit's bars, the kick world) are enlarged by a whole factor so that the
shorter side is at least :data:`MIN_SIDE` pixels.  The window keeps to the world's
``metadata["render_fps"]`` (read at each frame, so a user may change it on the instance).
Closing the window by hand stops the showing; the episode goes on.  pygame has one window
per process: the world shown last owns it.  Headless machines and tests use SDL's dummy video
driver (``SDL_VIDEODRIVER=dummy``).
"""

from __future__ import annotations

import importlib
import math
import os
from types import ModuleType
from typing import Any, Generic, TypeVar

import gymnasium
import numpy as np

from fuzzyrl.errors import ConfigError

MIN_SIDE = 256  # smaller pictures are enlarged to at least this many pixels on their short side
MAX_SIDE = 1024  # ... but never beyond this on their long side

ObsT = TypeVar("ObsT")
ActT = TypeVar("ActT")


def optional_import(name: str, purpose: str) -> ModuleType:
    """Import the optional package ``name`` or say which extra brings it."""
    if name == "pygame":
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        return importlib.import_module(name)
    except ImportError:
        raise ConfigError(
            f"{purpose} needs the optional package {name!r}: pip install 'fuzzyrl[render]'"
        ) from None


def enlargement(height: int, width: int) -> int:
    """The whole factor a ``height × width`` picture is enlarged by in a window."""
    short, long = min(height, width), max(height, width)
    if short <= 0 or short >= MIN_SIDE:
        return 1
    return max(1, min(math.ceil(MIN_SIDE / short), MAX_SIDE // long))


class Window:
    """One pygame window showing ``uint8[h, w, 3]`` frames, opened at the first frame."""

    def __init__(self, title: str) -> None:
        self.title = title
        self.closed_by_user = False
        self._pygame: Any = None
        self._screen: Any = None
        self._clock: Any = None
        self._size: tuple[int, int] | None = None

    @property
    def is_open(self) -> bool:
        return self._screen is not None

    def show(self, frame: np.ndarray, fps: float | None = None, caption: str | None = None) -> None:
        """Draw ``frame`` (enlarged by :func:`enlargement`) and wait to keep to ``fps``."""
        if self.closed_by_user:
            return
        img = np.asarray(frame)
        if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
            raise ConfigError(f"Window.show: expected a uint8[h, w, 3] frame, got {img.dtype}{list(img.shape)}")
        k = enlargement(img.shape[0], img.shape[1])
        if k > 1:
            img = img.repeat(k, axis=0).repeat(k, axis=1)
        pg = self._open((img.shape[1], img.shape[0]))
        for event in pg.event.get():
            if event.type == pg.QUIT:
                self.close()
                self.closed_by_user = True
                return
        pg.surfarray.blit_array(self._screen, img.swapaxes(0, 1))
        pg.display.set_caption(self.title if caption is None else f"{self.title} — {caption}")
        pg.display.flip()
        if fps:
            self._clock.tick(fps)

    def _open(self, size: tuple[int, int]) -> Any:
        if self._pygame is None:
            self._pygame = optional_import("pygame", 'render_mode="human"')
        pg = self._pygame
        if self._screen is None or self._size != size:
            pg.display.init()
            self._screen = pg.display.set_mode(size)
            self._clock = pg.time.Clock()
            self._size = size
        return pg

    def close(self) -> None:
        """Close the window (pygame's display is shut down; the next frame reopens it)."""
        if self._screen is not None:
            self._pygame.display.quit()
        self._screen = self._size = None


class HumanWindow:
    """``render_mode="human"`` for any env class with ``render_mode``, ``metadata`` and a
    ``render()`` that passes its picture to :meth:`present` (Gymnasium's :class:`WindowedEnv`,
    PettingZoo's parallel soccer env); see the module docstring."""

    render_mode: str | None
    metadata: dict[str, Any]
    _window: Window | None = None

    def render(self) -> Any:  # pragma: no cover - each env draws its own picture
        raise NotImplementedError

    def present(self, frame: np.ndarray) -> np.ndarray | None:
        """What ``render()`` returns for the picture ``frame``: the frame itself, or ``None``
        after showing it when ``render_mode == "human"``."""
        if self.render_mode != "human":
            return frame
        if self._window is None:
            self._window = Window(type(self).__name__)
        self._window.show(frame, fps=self.metadata.get("render_fps"))
        return None

    def render_if_human(self) -> None:
        """Show the current picture when ``render_mode == "human"`` (end of reset and step)."""
        if self.render_mode == "human":
            self.render()

    def close_window(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None


class WindowedEnv(HumanWindow, gymnasium.Env[ObsT, ActT], Generic[ObsT, ActT]):
    """A Gymnasium env whose ``rgb_array`` pictures can also be shown in a window; see the
    module docstring.  ``_was_reset`` says whether ``reset()`` has run (a ``step()`` before
    it is refused: :func:`fuzzyrl.envs.actions.need_reset`)."""

    _was_reset = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        self._was_reset = True
        return super().reset(seed=seed, options=options)

    def close(self) -> None:
        self.close_window()
        super().close()
