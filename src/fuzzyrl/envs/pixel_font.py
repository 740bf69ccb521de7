"""Text on NumPy pictures without a font library: a 3 × 5 pixel font, enlarged by whole factors.

Each glyph is five rows of three bits (``"111"`` = all three pixels on); a character takes
``4 * scale`` pixels across (one blank column) and ``5 * scale`` down.  Lower-case letters are
drawn as capitals; a character without a glyph is drawn as ``?``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

GLYPH_W, GLYPH_H = 3, 5

_ROWS = {
    "0": "111 101 101 101 111", "1": "010 110 010 010 111", "2": "111 001 111 100 111",
    "3": "111 001 111 001 111", "4": "101 101 111 001 001", "5": "111 100 111 001 111",
    "6": "111 100 111 101 111", "7": "111 001 001 010 010", "8": "111 101 111 101 111",
    "9": "111 101 111 001 111", "A": "010 101 111 101 101", "B": "110 101 110 101 110",
    "C": "011 100 100 100 011", "D": "110 101 101 101 110", "E": "111 100 110 100 111",
    "F": "111 100 110 100 100", "G": "011 100 101 101 011", "H": "101 101 111 101 101",
    "I": "111 010 010 010 111", "J": "001 001 001 101 010", "K": "101 101 110 101 101",
    "L": "100 100 100 100 111", "M": "101 111 111 101 101", "N": "110 101 101 101 101",
    "O": "010 101 101 101 010", "P": "110 101 110 100 100", "Q": "010 101 101 110 011",
    "R": "110 101 110 101 101", "S": "011 100 010 001 110", "T": "111 010 010 010 010",
    "U": "101 101 101 101 111", "V": "101 101 101 101 010", "W": "101 101 111 111 101",
    "X": "101 101 010 101 101", "Y": "101 101 010 010 010", "Z": "111 001 010 100 111",
    " ": "000 000 000 000 000", ":": "000 010 000 010 000", "-": "000 000 111 000 000",
    ".": "000 000 000 000 010", "/": "001 001 010 100 100", "?": "111 001 010 000 010",
}  # fmt: skip

GLYPHS: dict[str, np.ndarray] = {
    ch: np.array([[c == "1" for c in row] for row in rows.split()], dtype=bool) for ch, rows in _ROWS.items()
}


def text_size(text: str, scale: int = 1) -> tuple[int, int]:
    """``(width, height)`` in pixels of ``text`` drawn at ``scale``."""
    return max(len(text) * (GLYPH_W + 1) - 1, 0) * scale, GLYPH_H * scale


@lru_cache(maxsize=512)
def text_mask(text: str, scale: int = 1) -> np.ndarray:
    """``bool[height, width]``: the pixels ``text`` lights (read-only; kept for reuse)."""
    w, h = text_size(text, 1)
    out = np.zeros((h, max(w, 0)), dtype=bool)
    for k, ch in enumerate(text.upper()):
        out[:, k * (GLYPH_W + 1) : k * (GLYPH_W + 1) + GLYPH_W] = GLYPHS.get(ch, GLYPHS["?"])
    out = out.repeat(scale, axis=0).repeat(scale, axis=1)
    out.flags.writeable = False
    return out


def draw_text(img: np.ndarray, text: str, x: int, y: int, colour: tuple[int, int, int], scale: int = 1,
              anchor: str = "left") -> None:  # fmt: skip
    """Draw ``text`` with its top edge at row ``y``; ``x`` is its left edge, or its centre with
    ``anchor="centre"``.  Pixels off the picture are dropped."""
    mask = text_mask(text, scale)
    h, w = mask.shape
    if anchor == "centre":
        x -= w // 2
    x0, y0 = max(x, 0), max(y, 0)
    x1, y1 = min(x + w, img.shape[1]), min(y + h, img.shape[0])
    if x0 >= x1 or y0 >= y1:
        return
    img[y0:y1, x0:x1][mask[y0 - y : y1 - y, x0 - x : x1 - x]] = colour
