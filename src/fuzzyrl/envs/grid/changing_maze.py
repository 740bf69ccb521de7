"""Mazes that change while the agent learns: Sutton & Barto's blocking and shortcut mazes.

The survey (§4.3) says Dyna-Q+'s exploration bonus "renders the algorithm
sensitive to possible structural changes taking place in the world"; Sutton (1990) showed
it on two 6 × 9 mazes whose wall moves after a fixed number of steps (Sutton & Barto 1998
§9.3, Figs. 9.6–9.7; 2018 §8.3, Examples 8.2–8.3).  :class:`ChangingMaze` is a
:class:`~fuzzyrl.envs.grid.maze.MazeWorld` (same maps, same table builder) that holds one
table set per layout and swaps them when its step clock reaches each change step.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.envs.grid.maze import BARRIER, DEST, FREE, START, MazeWorld, bfs_distances, load_map_text, maze_tables
from fuzzyrl.envs.grid.maze import parse_map as _parse_map
from fuzzyrl.envs.state_checks import COUNT, Int, Maybe, Record, checked
from fuzzyrl.envs.tabular import TransitionTables
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.loadcheck import Loaded

BLOCKING_MAPS = ("blocking_before", "blocking_after")
SHORTCUT_MAPS = ("shortcut_before", "shortcut_after")
BLOCKING_CHANGE_STEP = 1000
SHORTCUT_CHANGE_STEP = 3000


class ChangingMaze(MazeWorld):
    """
    A maze whose layout changes after given numbers of steps (Sutton 1990; Sutton & Barto
    1998 §9.3, 2018 §8.3).

    ## Description
    A sequence of ASCII maps of the same size, read like MazeWorld's (`X` barrier, `D` the
    destination — Sutton & Barto's `G` —, `S` the start, `.` free), with `D` in the same
    cell in every map.  Layout 0 is in force first; layout `k + 1` replaces layout `k` once
    the env's step clock `total_steps` reaches `change_steps[k]`: steps 1 … `change_steps[0]`
    move in layout 0, the next step in layout 1.  The clock counts every `step()` since the
    env was made, **across episodes**: `reset()` does not rewind it (`set_state` does).  If
    the robot stands on a cell the next layout walls off, the change waits until it has
    stepped off (the blocking maze's gap cell; never happens in the shortcut maze).  The
    agent keeps its cell when the layout changes.

    ## Action Space
    `Discrete(4)`: 0 UP, 1 DOWN, 2 RIGHT, 3 LEFT (MazeWorld's order).

    ## Observation Space
    `Discrete(rows * cols)`: `row * cols + col`, row 0 at the top.

    ## Starting State
    The `S` cell of the layout in force (uniform over its free cells if it has none).

    ## Rewards
    MazeWorld's: 1 for the move into `D`, else 0 (`reward_scheme="delayed"`).

    ## Episode End
    Terminated by the move into `D` with `goal_mode="terminate"` (default); with
    `"relocate"` a continuing task as MazeWorld.  Not truncated (registered without a
    time limit).

    ## Information
    `step()` and `reset()` return `{"prob": p, "layout": k}`: the probability of the
    outcome that happened (1.0 at reset) and the index of the layout in force after it.

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `maps` | blocking maze | shipped map names or map texts, one per layout |
    | `change_steps` | `(1000,)` | increasing step counts, one fewer than `maps` |
    | `reward_scheme` | `"delayed"` | `"delayed"` or `"immediate"` |
    | `goal_mode` | `"terminate"` | `"terminate"` (episodic) or `"relocate"` |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    `total_steps` and `layout` are attributes; `layout_tables[k]` are layout k's tables.
    `get_state()`/`set_state()` (JSON-ready) carry the cell, the clock and the layout for
    checkpoints.

    ## References
    R. Sutton, *Integrated architectures for learning, planning and reacting based on
    approximating dynamic programming*, ICML 1990.  R. Sutton and A. Barto, *Reinforcement
    Learning: An Introduction*, 1998 §9.3 Figs. 9.6–9.7; 2018 §8.3 Examples 8.2–8.3.
    RL survey §4.3 (Dyna-Q+).

    ## Version History
    - v0: initial version.
    """

    def __init__(
        self,
        maps: Sequence[str] = BLOCKING_MAPS,
        change_steps: Sequence[int] = (BLOCKING_CHANGE_STEP,),
        reward_scheme: str = "delayed",
        goal_mode: str = "terminate",
        render_mode: str | None = None,
    ) -> None:
        where = type(self).__name__
        if isinstance(maps, str) or len(maps) < 1:
            raise ConfigError(f"{where}: maps={maps!r} must be a sequence of one or more maps")
        steps = [v.check_int(f"change_steps[{i}]", x, 1, where=where) for i, x in enumerate(change_steps)]
        if len(steps) != len(maps) - 1:
            raise ConfigError(
                f"{where}: {len(maps)} maps need {len(maps) - 1} change steps; got change_steps={list(change_steps)}"
            )
        if any(b <= a for a, b in zip(steps, steps[1:], strict=False)):
            raise ConfigError(f"{where}: change_steps={steps} must increase strictly")
        super().__init__(maps[0], reward_scheme, render_mode, goal_mode=goal_mode)
        layouts = [self.labels] + [_parse_map(load_map_text(m)) for m in maps[1:]]
        for k, lab in enumerate(layouts[1:], start=1):
            if lab.shape != layouts[0].shape:
                raise ConfigError(
                    f"{where}: map {k} is {lab.shape[0]} x {lab.shape[1]}, map 0 is {self.shape[0]} x {self.shape[1]}"
                )
            if int(np.flatnonzero(lab == DEST)[0]) != self.destination:
                raise ConfigError(f"{where}: map {k} puts D elsewhere than map 0; the destination must stay")
        self.maps = tuple(maps)
        self.layouts: tuple[np.ndarray, ...] = tuple(layouts)
        self.layout_tables: tuple[TransitionTables, ...] = (self.tables,) + tuple(
            maze_tables(lab, self.reward_scheme, self.goal_mode) for lab in layouts[1:]
        )
        self.change_steps: tuple[int, ...] = tuple(steps)
        #: ``bool[layouts, states]``: the cells each layout walls off.
        self.walled = np.array([lab.ravel() == BARRIER for lab in layouts])
        self.total_steps = 0
        self.layout = 0

    # ------------------------------------------------------------------ dynamics
    def set_layout(self, k: int) -> None:
        """Put layout ``k`` in force (its tables, map, distances and free cells); the step
        clock is not touched (see :class:`~fuzzyrl.envs.tabular.ChangingLayouts`)."""
        self.layout = k
        labels = self.layouts[k]
        self._use_tables(self.layout_tables[k])
        self.labels = labels
        self.shortest_distance = bfs_distances(labels)
        self.free_states = np.flatnonzero((labels == FREE) | (labels == START)).astype(np.int64)

    def _advance_clock(self) -> None:
        self.total_steps += 1
        k, changes = self.layout, self.change_steps
        while k < len(changes) and self.total_steps >= changes[k] and not self.walled[k + 1, self.s]:
            k += 1
        if k != self.layout:
            self.set_layout(k)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[int, dict[str, Any]]:
        s, info = super().reset(seed=seed, options=options)
        return s, {**info, "layout": self.layout}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        s2, r, term, trunc, info = super().step(action)
        before = self.layout
        self._advance_clock()
        if self.layout != before:
            self.render_if_human()  # the step's picture was drawn in the old layout
        return s2, r, term, trunc, {**info, "layout": self.layout}

    # ------------------------------------------------------------------ checkpoints
    def get_state(self) -> dict[str, Any]:
        """The env's state apart from ``np_random``, JSON-ready."""
        last = self.lastaction
        return {"s": int(self.s), "lastaction": None if last is None else int(last),
                "total_steps": int(self.total_steps), "layout": int(self.layout)}  # fmt: skip

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`get_state` returned (every value checked first: a SaveFileError
        naming it): the cell is not walled off in the layout, the layout is one the clock has
        reached."""
        where = f"{type(self).__name__} state"
        d = checked(where, state, Record({
            "s": Int(0, self.tables.n_states - 1), "lastaction": Maybe(Int(0, self.tables.n_actions - 1)),
            "total_steps": COUNT, "layout": Int(0, len(self.layouts) - 1)}))  # fmt: skip
        k, s = d["layout"], d["s"]
        if self.walled[k, s]:
            raise Loaded(where).fail(f"'s' = {s} is a wall in layout {k}")
        if k > 0 and d["total_steps"] < self.change_steps[k - 1]:
            raise Loaded(where).fail(f"'layout' = {k} comes at step {self.change_steps[k - 1]}; "
                                     f"'total_steps' = {d['total_steps']}")  # fmt: skip
        self.set_layout(k)
        self.s, self.total_steps, self.lastaction = s, d["total_steps"], d["lastaction"]

class BlockingMaze(ChangingMaze):
    """
    Sutton & Barto's blocking maze (1998 Fig. 9.6; 2018 Example 8.2, Fig. 8.4): the short
    way round the wall is blocked after 1000 steps and a longer one opens.

    ## Description
    6 × 9.  Start `S` at row 5, column 3; the destination (their `G`) at row 0, column 8.
    A wall fills row 3 except for a gap at the right end (column 8); after `change_step`
    steps (counted across episodes) the gap moves to the left end (column 0).  Shipped as
    `maps/blocking_before.txt` and `maps/blocking_after.txt`:

    ```
    ........D        ........D
    .........        .........
    .........        .........
    XXXXXXXX.   ->   .XXXXXXXX
    .........        .........
    ...S.....        ...S.....
    ```

    See :class:`ChangingMaze` for the clock (never rewound by `reset()`) and for a change
    while the robot stands in the gap (it waits until the robot steps off).

    ## Action Space
    `Discrete(4)`: 0 UP, 1 DOWN, 2 RIGHT, 3 LEFT.

    ## Observation Space
    `Discrete(54)`: `row * 9 + col`.  The start is 48, the destination 8.

    ## Starting State
    Always 48 (`S`).

    ## Rewards
    1 for the move into the destination, else 0.

    ## Episode End
    Terminated on reaching the destination; the next episode starts at `S`.  No time limit.

    ## Information
    `step()` and `reset()` return `{"prob": 1.0, "layout": k}`, `k` the layout in force
    (0 before the change, 1 after).

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `change_step` | `1000` | the step after which the gap moves |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    ## References
    R. Sutton, ICML 1990; Sutton & Barto 1998 §9.3 Fig. 9.6, 2018 §8.3 Example 8.2.

    ## Version History
    - v0: initial version.
    """

    def __init__(self, change_step: int = BLOCKING_CHANGE_STEP, render_mode: str | None = None) -> None:
        super().__init__(BLOCKING_MAPS, (change_step,), render_mode=render_mode)


class ShortcutMaze(ChangingMaze):
    """
    Sutton & Barto's shortcut maze (1998 Fig. 9.7; 2018 Example 8.3, Fig. 8.5): a shorter
    path opens after 3000 steps, the long one stays open.

    ## Description
    6 × 9.  Start `S` at row 5, column 3; the destination (their `G`) at row 0, column 8.
    A wall fills row 3 except for a gap at the left end (column 0: 16 steps to `D`); after
    `change_step` steps (counted across episodes) a second gap opens at the right end
    (column 8: 10 steps).  Shipped as `maps/shortcut_before.txt` and
    `maps/shortcut_after.txt`:

    ```
    ........D        ........D
    .........        .........
    .........        .........
    .XXXXXXXX   ->   .XXXXXXX.
    .........        .........
    ...S.....        ...S.....
    ```

    See :class:`ChangingMaze` for the clock (never rewound by `reset()`).

    ## Action Space
    `Discrete(4)`: 0 UP, 1 DOWN, 2 RIGHT, 3 LEFT.

    ## Observation Space
    `Discrete(54)`: `row * 9 + col`.  The start is 48, the destination 8.

    ## Starting State
    Always 48 (`S`).

    ## Rewards
    1 for the move into the destination, else 0.

    ## Episode End
    Terminated on reaching the destination; the next episode starts at `S`.  No time limit.

    ## Information
    `step()` and `reset()` return `{"prob": 1.0, "layout": k}`, `k` the layout in force
    (0 before the shortcut opens, 1 after).

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `change_step` | `3000` | the step after which the shortcut opens |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    ## References
    R. Sutton, ICML 1990; Sutton & Barto 1998 §9.3 Fig. 9.7, 2018 §8.3 Example 8.3.

    ## Version History
    - v0: initial version.
    """

    def __init__(self, change_step: int = SHORTCUT_CHANGE_STEP, render_mode: str | None = None) -> None:
        super().__init__(SHORTCUT_MAPS, (change_step,), render_mode=render_mode)
