"""Pictures shared by the grid-world reproductions: a greedy policy over its value map."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.experiments.plots import figure_axes
from fuzzyrl.persistence.store import save_figure


def policy_panel(ax: Any, env: Any, q: np.ndarray, title: str, mismatched: set[int] | None = None) -> None:
    """Draw ``max_a Q`` as a heat map with greedy arrows (lowest index among ties) on ``ax``;
    cells in ``mismatched`` get a red frame."""
    rows, cols = env.shape
    values = q.max(axis=1).reshape(rows, cols)
    best = q.argmax(axis=1)
    labels = env.labels
    masked = np.ma.masked_where(labels == "X", values)
    im = ax.imshow(masked, cmap="viridis")
    for s in range(rows * cols):
        r, c = divmod(s, cols)
        if labels[r, c] == "X":
            ax.add_patch(_rect(c, r, "black", fill=True))
            continue
        dr, dc = env.action_moves[int(best[s])]
        ax.arrow(
            c - 0.25 * dc, r - 0.25 * dr, 0.4 * dc, 0.4 * dr, head_width=0.18, color="white", length_includes_head=True
        )
        ax.text(c, r + 0.38, f"{values[r, c]:.1f}", ha="center", va="center", fontsize=5, color="white")
        if labels[r, c] not in (".", "S"):
            ax.text(c - 0.38, r - 0.32, labels[r, c], fontsize=6, color="orange", weight="bold")
        if mismatched and s in mismatched:
            ax.add_patch(_rect(c, r, "red", fill=False))
    ax.set_xticks(range(cols))
    ax.set_yticks(range(rows))
    ax.set_title(title, fontsize=9)
    ax.figure.colorbar(im, ax=ax, fraction=0.046, pad=0.04)


def _rect(c: int, r: int, colour: str, fill: bool) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle(
        (c - 0.5, r - 0.5), 1, 1, fill=fill, edgecolor=colour, facecolor=colour if fill else "none", lw=1.5
    )


def policy_figure(env: Any, panels: list[tuple[np.ndarray, str, set[int] | None]], path: Path) -> Path:
    """Side-by-side policy panels saved as one PNG."""
    fig, axes = figure_axes(ncols=len(panels), figsize=(5.2 * len(panels), 4.6))
    for ax, (q, title, bad) in zip(np.atleast_1d(axes), panels, strict=True):
        policy_panel(ax, env, q, title, bad)
    return save_figure(fig, path)
