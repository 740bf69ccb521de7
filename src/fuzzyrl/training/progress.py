"""Progress bars for ``learn()`` (rich), cut into chunks so compiled loops can report too.

:func:`run_in_chunks` drives a learner's budget: with ``progress_bar=True`` the bar counts
steps when a step budget is given and episodes when only ``total_episodes`` is, as
Stable-Baselines3's ``progress_bar=True`` shows a bar either way.  The bar advances by what
each chunk actually did (read from the agent's ``num_timesteps`` and ``episode_returns``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

N_CHUNKS = 100

#: ``chunk(n_steps, max_episodes) -> go on``: one piece of a learn() call (False: stop)
Chunk = Callable[[int, int], bool]


def run_in_chunks(agent: Any, n_steps: int, max_episodes: int, bar: str | None, chunk: Chunk) -> None:
    """Run up to ``n_steps`` steps and ``max_episodes`` episodes (``-1``: no episode limit)
    through ``chunk``.  ``bar``: ``None`` (no bar, one chunk), ``"steps"`` or ``"episodes"``
    (a bar over that budget in about :data:`N_CHUNKS` chunks).  Stops early when a chunk says
    not to go on (a callback asked to stop)."""
    by_episodes = bar == "episodes" and max_episodes > 0
    total = max_episodes if by_episodes else n_steps
    size = max(1, -(-total // N_CHUNKS)) if bar is not None else max(total, 1)
    t0, e0 = agent.num_timesteps, len(agent.episode_returns)
    unit = "episodes" if by_episodes else "steps"
    with _Bar(total, bar is not None, type(agent).__name__, unit) as shown:
        while True:
            steps, episodes = agent.num_timesteps - t0, len(agent.episode_returns) - e0
            left_steps = n_steps - steps
            left_eps = -1 if max_episodes < 0 else max_episodes - episodes
            if left_steps <= 0 or left_eps == 0:
                break
            if by_episodes:
                go_on = chunk(left_steps, min(size, left_eps))
            else:
                go_on = chunk(min(size, left_steps), left_eps)
            now = (len(agent.episode_returns) - e0) if by_episodes else (agent.num_timesteps - t0)
            shown.update(now)
            if not go_on:
                break


class _Bar:
    """A rich progress bar (or nothing when not shown); ``update(done)`` sets its position."""

    def __init__(self, total: int, show: bool, label: str, unit: str) -> None:
        self.total, self.show, self.label, self.unit = total, show and total > 0, label, unit
        self._bar: Any = None

    def __enter__(self) -> _Bar:
        if self.show:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                ProgressColumn,
                TextColumn,
                TimeRemainingColumn,
            )
            from rich.text import Text

            unit = self.unit

            class RateColumn(ProgressColumn):
                def render(self, task: Any) -> Text:
                    speed = task.finished_speed or task.speed
                    return Text("" if speed is None else f"{speed:,.0f} {unit}/s")

            columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), RateColumn(),
                       TimeRemainingColumn())  # fmt: skip
            self._bar = Progress(*columns, transient=False)
            self._bar.__enter__()
            self._task = self._bar.add_task(self.label, total=self.total)
        return self

    def update(self, done: int) -> None:
        if self._bar is not None:
            self._bar.update(self._task, completed=done)

    def __exit__(self, *exc: Any) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)
