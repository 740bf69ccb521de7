"""Policies over value tables, shared by the learners and the worlds.

:func:`greedy_action` is the greedy rule every learner and every table-driven player uses:
the index of the largest value, ties broken uniformly at random — the tied maxima are
counted, and only when there are two or more is one ``u = rng.random()`` drawn and the
``floor(u · n_ties)``-th tied index (in index order) taken.  :class:`TablePolicy` acts
greedily in a fixed table (a learned Q-table handed to a game, such as the kick task's
:class:`~fuzzyrl.envs.kick.game.KickGame`).  Nothing here depends on the learners or the
worlds, so both can import it.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

__all__ = ["RandomStream", "TablePolicy", "greedy_action"]


class RandomStream(Protocol):
    """Anything with ``random() -> float`` in ``[0, 1)`` (a NumPy generator, a scripted stream)."""

    def random(self) -> float: ...


def greedy_action(q_row: Any, rng: RandomStream) -> int:
    """Index of the largest value, ties broken uniformly at random (see the module docstring)."""
    best = q_row[0]
    n_ties = 1
    n = len(q_row)
    for a in range(1, n):
        v = q_row[a]
        if v > best:
            best, n_ties = v, 1
        elif v == best:
            n_ties += 1
    if n_ties == 1:
        for a in range(n):
            if q_row[a] == best:
                return a
    pick = min(int(rng.random() * n_ties), n_ties - 1)
    for a in range(n):
        if q_row[a] == best:
            if pick == 0:
                return a
            pick -= 1
    raise AssertionError("unreachable")  # pragma: no cover


class TablePolicy:
    """Greedy in ``table`` (n_states × n_actions), ties at random from the caller's ``rng``
    (so an untrained all-zero table acts uniformly at random).  ``act(obs, env, rng)`` is the
    shape the kick task's players have; ``env`` is not looked at."""

    def __init__(self, table: Any) -> None:
        self.table = np.array(table, dtype=np.float64)

    def act(self, obs: int, env: Any, rng: RandomStream) -> int:
        return greedy_action(self.table[int(obs)].tolist(), rng)
