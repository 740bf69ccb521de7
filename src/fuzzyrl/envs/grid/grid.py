"""The shared base of the grid worlds: cells, moves, and the overlay of learned values.

A grid world is a :class:`~fuzzyrl.envs.tabular.TabularEnv` whose states are the cells of a
``rows × cols`` grid, ``state = row * cols + col`` (row 0 at the top).  Each subclass gives
the cell labels (for pictures) and the effect of each action as a ``(d_row, d_col)`` move.
``set_overlay(q_table)`` makes the renderers draw state values and greedy arrows.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from fuzzyrl.envs.grid import render as _render
from fuzzyrl.envs.tabular import TabularEnv, TransitionTables
from fuzzyrl.errors import ConfigError


class GridWorldEnv(TabularEnv):
    """A tabular env laid out on a grid; see the module docstring."""

    #: ``(d_row, d_col)`` of each action, in action order.
    action_moves: ClassVar[tuple[tuple[int, int], ...]] = ((-1, 0), (0, 1), (1, 0), (0, -1))
    #: one-character names of the actions, for text pictures.
    action_arrows: ClassVar[tuple[str, ...]] = ("^", ">", "v", "<")

    def __init__(
        self, tables: TransitionTables, labels: np.ndarray, render_mode: str | None = None
    ) -> None:
        super().__init__(tables, render_mode)
        self.labels = labels
        self.shape = (int(labels.shape[0]), int(labels.shape[1]))
        self._overlay: np.ndarray | None = None

    def set_overlay(self, q_table: np.ndarray | None) -> None:
        """Draw state values ``max_a Q`` and greedy arrows from ``q_table`` (``None`` clears)."""
        if q_table is None:
            self._overlay = None
            return
        q = np.asarray(q_table, dtype=np.float64)
        if q.shape != (self.tables.n_states, self.tables.n_actions):
            raise ConfigError(
                f"{type(self).__name__}.set_overlay: q_table has shape {q.shape}, "
                f"expected {(self.tables.n_states, self.tables.n_actions)}"
            )
        self._overlay = q.copy()

    def render(self) -> Any:
        if self.render_mode is None:
            return None
        agent = divmod(int(self.s), self.shape[1])
        if self.render_mode == "ansi":
            return _render.ansi(self.labels, agent, self._overlay, self.action_arrows)
        return self.present(_render.rgb_array(self.labels, agent, self._overlay, self.action_moves))

    def cell(self, state: int) -> tuple[int, int]:
        """``(row, col)`` of ``state``."""
        r, c = divmod(int(state), self.shape[1])
        return r, c

    def state(self, row: int, col: int) -> int:
        """The state index of cell ``(row, col)``."""
        return int(row) * self.shape[1] + int(col)
