"""The maze world of the survey's Figure 1 (§2): barriers, one destination,
relocation on arrival, delayed or immediate reinforcement."""

from __future__ import annotations

import textwrap
from collections import deque
from pathlib import Path

import numpy as np

from fuzzyrl.envs.grid.grid import GridWorldEnv
from fuzzyrl.envs.tabular import Outcome, TransitionTables
from fuzzyrl.errors import ConfigError
from fuzzyrl.validation import check_choice

MAPS_DIR = Path(__file__).with_name("maps")
DEFAULT_MAP = "survey"
FREE, BARRIER, DEST, START = ".", "X", "D", "S"
MAP_CHARS = (FREE, BARRIER, DEST, START)
UP, DOWN, RIGHT, LEFT = 0, 1, 2, 3
MOVES = ((-1, 0), (1, 0), (0, 1), (0, -1))
REWARD_SCHEMES = ("delayed", "immediate")
#: what reaching D does: relocate to a random free cell (the survey's continuing task) or end
#: the episode (Sutton & Barto's episodic Dyna mazes; the next episode starts at S).
GOAL_MODES = ("relocate", "terminate")
#: the most outcome slots (states × 4 × free cells) the relocation tables may take.
MAX_TABLE_SLOTS = 4_000_000


def shipped_maps() -> list[str]:
    """The names of the maps shipped in ``fuzzyrl/envs/grid/maps/``, sorted."""
    return sorted(p.stem for p in MAPS_DIR.glob("*.txt"))


def load_map_text(map_: str) -> str:
    """The text of ``map_``: a shipped map's file when ``map_`` names one, else ``map_``."""
    if not isinstance(map_, str):
        raise ConfigError(f"MazeWorld: map={map_!r} is not a string; give a map name or text")
    if map_ in shipped_maps():
        return (MAPS_DIR / f"{map_}.txt").read_text(encoding="utf-8")
    if "\n" not in map_.strip() and not set(map_.strip()) <= set(MAP_CHARS):
        raise ConfigError(
            f"MazeWorld: map={map_!r} is neither a shipped map ({', '.join(shipped_maps())}) "
            f"nor map text (rows of {' '.join(MAP_CHARS)})"
        )
    return map_


def parse_map(text: str) -> np.ndarray:
    """The ``<U1[rows, cols]`` label grid of map ``text``, checked.

    Rows are lines (common indentation and surrounding blank lines are removed, trailing
    spaces ignored); each character is a cell: ``.`` free, ``X`` barrier, ``D`` the
    destination (exactly one), ``S`` an optional fixed start (at most one).  Every free cell
    must be able to reach ``D``.  Any violation raises a ConfigError naming the row, column
    and character.
    """
    lines = [ln.rstrip() for ln in textwrap.dedent(text).strip("\n").splitlines()]
    if not lines or not any(lines):
        raise ConfigError("MazeWorld: the map is empty; expected rows of . X D S")
    width = len(lines[0])
    for r, line in enumerate(lines):
        if len(line) != width:
            raise ConfigError(
                f"MazeWorld map: row {r} has {len(line)} cells but row 0 has {width} "
                f"(ragged rows); row {r} is {line!r}"
            )
        for c, ch in enumerate(line):
            if ch not in MAP_CHARS:
                raise ConfigError(
                    f"MazeWorld map: unknown character {ch!r} at row {r}, column {c}; "
                    f"allowed: {' '.join(repr(k) for k in MAP_CHARS)}"
                )
    labels = np.array([list(line) for line in lines], dtype="<U1")
    for ch, name, need_one in ((DEST, "destination", True), (START, "start", False)):
        cells = [tuple(int(i) for i in rc) for rc in np.argwhere(labels == ch)]
        if need_one and not cells:
            raise ConfigError(f"MazeWorld map: no destination {DEST!r}; put exactly one in the map")
        if len(cells) > 1:
            (r0, c0), (r1, c1) = cells[0], cells[1]
            raise ConfigError(
                f"MazeWorld map: a second {name} {ch!r} at row {r1}, column {c1} "
                f"(the first is at row {r0}, column {c0}); the map allows one"
            )
    dist = bfs_distances(labels)
    for r, c in np.argwhere((dist < 0) & (labels != BARRIER)):
        dr, dc = (int(i) for i in np.argwhere(labels == DEST)[0])
        raise ConfigError(
            f"MazeWorld map: the destination 'D' at row {dr}, column {dc} cannot be reached "
            f"from the {str(labels[r, c])!r} cell at row {r}, column {c}"
        )
    if not np.any((labels == FREE) | (labels == START)):
        raise ConfigError("MazeWorld map: no free cell besides 'D'; the robot has nowhere to be")
    return labels


def bfs_distances(labels: np.ndarray) -> np.ndarray:
    """``int64[rows, cols]``: the fewest moves from each cell to ``D`` (−1 for barriers and
    cells that cannot reach it).  Moves are reversible, so this is a BFS from ``D``."""
    rows, cols = labels.shape
    dist = np.full((rows, cols), -1, dtype=np.int64)
    start = tuple(int(i) for i in np.argwhere(labels == DEST)[0])
    dist[start] = 0
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        for dr, dc in MOVES:
            nr, nc = r + dr, c + dc
            if 0 <= nr < rows and 0 <= nc < cols and labels[nr, nc] != BARRIER and dist[nr, nc] < 0:
                dist[nr, nc] = dist[r, c] + 1
                queue.append((nr, nc))
    return dist


def maze_tables(labels: np.ndarray, scheme: str, goal_mode: str = "relocate") -> TransitionTables:
    """The transition tables of the maze ``labels`` (from :func:`parse_map`) under reward
    ``scheme``; ``goal_mode`` says what the move into D does (see :data:`GOAL_MODES`)."""
    rows, cols = labels.shape
    dist = bfs_distances(labels)
    free = [int(s) for s in np.flatnonzero((labels == FREE) | (labels == START))]
    if goal_mode == "relocate" and rows * cols * len(MOVES) * len(free) > MAX_TABLE_SLOTS:
        raise ConfigError(
            f"MazeWorld map: {rows} x {cols} with {len(free)} free cells needs "
            f"{rows * cols * len(MOVES) * len(free):,} outcome slots (the relocation into any "
            f"free cell is tabulated); at most {MAX_TABLE_SLOTS:,} are allowed — use a "
            "smaller map (about 30 x 30 at most)"
        )
    relocate = 1.0 / len(free)
    outcomes: list[list[list[Outcome]]] = []
    for s in range(rows * cols):
        r, c = divmod(s, cols)
        acts: list[list[Outcome]] = []
        for dr, dc in MOVES:
            nr, nc = r + dr, c + dc
            if labels[r, c] == BARRIER or not (0 <= nr < rows and 0 <= nc < cols):
                nr, nc = r, c
            elif labels[nr, nc] == BARRIER:
                nr, nc = r, c
            if labels[nr, nc] == DEST and (nr, nc) != (r, c):
                if goal_mode == "terminate":
                    acts.append([(1.0, nr * cols + nc, 1.0, True)])
                else:
                    acts.append([(relocate, f, 1.0, False) for f in free])
                continue
            shorter = dist[r, c] >= 0 and dist[nr, nc] == dist[r, c] - 1
            rew = 1.0 if scheme == "immediate" and shorter else 0.0
            acts.append([(1.0, nr * cols + nc, rew, False)])
        outcomes.append(acts)
    initial = np.zeros(rows * cols)
    starts = np.flatnonzero(labels == START)
    initial[starts if starts.size else free] = 1.0 / (starts.size or len(free))
    return TransitionTables.from_outcomes(outcomes, initial)


class MazeWorld(GridWorldEnv):
    """
    The maze world of Figure 1 of the survey (§2): a robot on a grid learns the
    shortest paths to a destination under delayed or immediate reinforcement.

    ## Description
    A grid read from an ASCII map: `X` barrier, `D` the destination (exactly one), `.` free,
    and optionally `S`, a free cell that is the fixed start.  A move into a barrier or off
    the grid leaves the state unchanged.  Whenever the robot reaches `D` it is relocated to
    a free cell (not `D`) chosen uniformly at random, so the task goes on forever; in the
    tables the relocation is the outcome of the move into `D`, `n_free` outcomes of
    probability `1 / n_free` each, and the robot is never observed on `D`.  The tables
    therefore grow as `rows × cols × 4 × n_free`; maps up to about 30 × 30 are accepted.
    With `goal_mode="terminate"` the move into `D` instead ends the episode (observed on
    `D`), as in Sutton & Barto's episodic Dyna mazes; the next episode starts at `S`.

    The default map, `"survey"` (7 × 9, shipped as `maps/survey.txt`), puts `D` behind a
    wall so that the robot must learn to go round it, over the top or under the bottom;
    the other barriers make dead ends where a random walk loses time:

    ```
    .........
    .XX...X..
    ..X.X.X..
    ..X.X.XD.
    ....X.X..
    .XX.X....
    .........
    ```

    Also shipped: `"dyna"`, Sutton's (1990) 6 × 9 Dyna maze with `S` and `D` (the survey's
    Dyna-Q+ discussion, RL survey §4.3).  `map` may also be the text of a map.

    ## Action Space
    `Discrete(4)`, in the survey's order:

    | Num | Action |
    |-----|--------|
    | 0   | UP     |
    | 1   | DOWN   |
    | 2   | RIGHT  |
    | 3   | LEFT   |

    ## Observation Space
    `Discrete(rows * cols)`: `row * cols + col`, row 0 at the top (63 for the default map).
    Barrier cells never occur; `D` occurs only as the last observation of an episode under
    `goal_mode="terminate"`.

    ## Starting State
    The `S` cell if the map has one, else a free cell (not `D`) uniformly at random — the
    same distribution as the relocation.

    ## Rewards
    | `reward_scheme` | reward |
    |-----------------|--------|
    | `"delayed"` (default) | 1 for the move into `D`, else 0 |
    | `"immediate"` | 1 if the move lies on a shortest path to `D`, else 0 |

    "On a shortest path" means the move decreases the BFS distance to `D` by one; the move
    into `D` counts, so it earns 1 under both schemes.

    ## Episode End
    With `goal_mode="relocate"` (default) a continuing task: never terminated.  With
    `goal_mode="terminate"`, terminated by the move into `D`.  Registered with `max_episode_steps=1000`
    (truncation).  `shortest_distance[row, col]` (BFS distances to `D`, −1 on barriers) and
    `optimal_steps(state)` give the fewest steps to `D`, for steps-to-goal curves.

    ## Information
    `step()` and `reset()` return `{"prob": p}`, the probability of the outcome that
    happened (`1 / n_free` for a move into `D` under relocation, else 1.0; 1.0 at reset).

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `map` | `"survey"` | a shipped map's name or the map's text |
    | `reward_scheme` | `"delayed"` | `"delayed"` or `"immediate"` |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |
    | `goal_mode` | `"relocate"` | `"relocate"` (continuing) or `"terminate"` (episodic) |

    ## References
    *Reinforcement Learning: Architectures and Algorithms* (survey), §2 and Figure 1;
    delayed reinforcement and dynamic programming, §4.3.  R. Sutton, *Integrated
    architectures for learning, planning and reacting based on approximating dynamic
    programming*, ICML 1990 (the Dyna maze).

    ## Version History
    - v0: initial version; `goal_mode` added (default unchanged).
    """

    action_moves = MOVES
    action_arrows = ("^", "v", ">", "<")

    def __init__(
        self,
        map: str = DEFAULT_MAP,  # noqa: A002 - the documented argument name
        reward_scheme: str = "delayed",
        render_mode: str | None = None,
        goal_mode: str = "relocate",
    ) -> None:
        self.reward_scheme = check_choice(
            "reward_scheme", reward_scheme, REWARD_SCHEMES, where="MazeWorld"
        )
        self.goal_mode = check_choice("goal_mode", goal_mode, GOAL_MODES, where="MazeWorld")
        labels = parse_map(load_map_text(map))
        super().__init__(maze_tables(labels, self.reward_scheme, self.goal_mode), labels, render_mode)
        self.map_name = map if map in shipped_maps() else None
        self.shortest_distance = bfs_distances(labels)
        self.destination = int(np.flatnonzero(labels == DEST)[0])
        self.free_states = np.flatnonzero((labels == FREE) | (labels == START)).astype(np.int64)

    def optimal_steps(self, state: int) -> int:
        """The fewest steps from ``state`` to ``D`` (0 for ``D``); barriers raise."""
        if not 0 <= int(state) < self.tables.n_states:
            raise ConfigError(
                f"MazeWorld.optimal_steps: state {state!r} is not in [0, {self.tables.n_states})"
            )
        r, c = self.cell(state)
        d = int(self.shortest_distance[r, c])
        if d < 0:
            raise ConfigError(
                f"MazeWorld.optimal_steps: state {state} (row {r}, column {c}) is a barrier"
            )
        return d
